/// A transport operation failed: `via` names the transport (`iceoryx2`, `memory`, `zenoh`),
/// `what` the operation, with the service or topic name.
#[derive(Debug, thiserror::Error)]
#[error("{via}: {what}: {detail}")]
pub struct TransportError {
    pub via: &'static str,
    pub what: String,
    pub detail: String,
}

/// An iceoryx2 operation failed.
pub(crate) fn err(what: impl Into<String>, e: impl std::fmt::Debug) -> TransportError {
    TransportError {
        via: "iceoryx2",
        what: what.into(),
        detail: format!("{e:?}"),
    }
}
