/// A transport operation failed: `via` names the transport (`iceoryx2`, `memory`, `zenoh`),
/// `what` the operation, with the service or topic name.
#[derive(Debug, thiserror::Error)]
#[error("{via}: {what}: {detail}")]
pub struct TransportError {
    pub via: &'static str,
    pub what: String,
    pub detail: String,
}

/// An iceoryx2 operation failed; a permission error with the hint of its usual cause.
pub(crate) fn err(what: impl Into<String>, e: impl std::fmt::Debug) -> TransportError {
    let mut detail = format!("{e:?}");
    if let Some(hint) = permission_hint(&detail) {
        detail.push_str(&hint);
    }
    TransportError {
        via: "iceoryx2",
        what: what.into(),
        detail,
    }
}

/// iceoryx2 keeps its node and service files in one directory shared by every user
/// (`/tmp/iceoryx2/` by default); the first user to run creates it for themselves only, so
/// after root ran, any other user meets `InsufficientPermissions`. The hint names the
/// directory and the fix.
fn permission_hint(detail: &str) -> Option<String> {
    if !(detail.contains("InsufficientPermissions") || detail.contains("PermissionDenied")) {
        return None;
    }
    let root = iceoryx2::config::Config::global_config()
        .global
        .root_path()
        .to_string();
    Some(format!(
        " (hint: iceoryx2's shared directory {root} and its files in /dev/shm belong to \
         another user, often root from an earlier run; with no run active, remove them as \
         that user: `sudo rm -rf {root}`, or run as that user)"
    ))
}
