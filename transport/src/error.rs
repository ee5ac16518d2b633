/// An iceoryx2 operation failed; `what` says which, with the service name.
#[derive(Debug, thiserror::Error)]
#[error("iceoryx2: {what}: {detail}")]
pub struct TransportError {
    pub what: String,
    pub detail: String,
}

pub(crate) fn err(what: impl Into<String>, e: impl std::fmt::Debug) -> TransportError {
    TransportError {
        what: what.into(),
        detail: format!("{e:?}"),
    }
}
