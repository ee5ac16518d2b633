//! Log lines of a dependency that a node says in its own words: counted, and not printed.
//!
//! Zenoh reports a refused handshake with its own lines, and keeps retrying: the connecting end
//! prints a raw `Received a close message ... in response to an OpenSyn` at ERROR every 0.5 s,
//! the accepting end only a DEBUG line that nobody sees. A node that knows what they mean
//! registers [`Watch`]es ([`watch`]); each matching event bumps the watch's counter and is not
//! printed, and the node turns the counts into one line that names the cause and the file.
//!
//! The layer sits outside the filter, so it also sees the DEBUG lines of the targets that
//! [`crate::logging`] enables for it (`WATCHED_TARGETS`); those are vetoed from printing unless
//! `RUST_LOG` asks for them. No per-period path logs, so the work per event does not matter.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};
use tracing::field::{Field, Visit};
use tracing::{Event, Level, Subscriber};
use tracing_subscriber::layer::{Context, Layer};

/// One kind of dependency log line: its target's prefix, a fragment of its message, and the
/// count of those seen.
pub struct Watch {
    pub target_prefix: &'static str,
    pub contains: &'static str,
    pub count: &'static AtomicU64,
}

static WATCHES: OnceLock<&'static [Watch]> = OnceLock::new();

/// Registers this process's watches; only the first call counts (a node registers once).
pub fn watch(watches: &'static [Watch]) {
    let _ = WATCHES.set(watches);
}

/// Targets whose DEBUG lines the filter lets through for the watches only.
pub(crate) const WATCHED_TARGETS: [&str; 1] = ["zenoh_transport::unicast::establishment"];

/// The layer [`crate::logging::init`] installs outermost.
pub(crate) struct WatchLayer {
    /// `RUST_LOG` is set: what its filter lets through is printed as it asks.
    pub(crate) user_filter: bool,
}

struct Message<'a> {
    contains: &'a str,
    found: bool,
}

impl Visit for Message<'_> {
    fn record_debug(&mut self, field: &Field, value: &dyn std::fmt::Debug) {
        if field.name() == "message" && !self.found {
            self.found = format!("{value:?}").contains(self.contains);
        }
    }

    fn record_str(&mut self, field: &Field, value: &str) {
        if field.name() == "message" && !self.found {
            self.found = value.contains(self.contains);
        }
    }
}

/// Whether `event`'s message contains `fragment`.
fn mentions(event: &Event<'_>, fragment: &str) -> bool {
    let mut m = Message {
        contains: fragment,
        found: false,
    };
    event.record(&mut m);
    m.found
}

impl<S: Subscriber> Layer<S> for WatchLayer {
    fn event_enabled(&self, event: &Event<'_>, _ctx: Context<'_, S>) -> bool {
        let meta = event.metadata();
        let target = meta.target();
        let mut matched = false;
        for w in WATCHES.get().copied().unwrap_or(&[]) {
            if target.starts_with(w.target_prefix) && mentions(event, w.contains) {
                w.count.fetch_add(1, Relaxed);
                matched = true;
            }
        }
        let watched_only = !self.user_filter
            && *meta.level() > Level::WARN
            && WATCHED_TARGETS.iter().any(|t| target.starts_with(t));
        !matched && !watched_only
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tracing_subscriber::layer::SubscriberExt;

    static SEEN: AtomicU64 = AtomicU64::new(0);
    static LIST: [Watch; 1] = [Watch {
        target_prefix: "zenoh_transport",
        contains: "in response to an OpenSyn",
        count: &SEEN,
    }];

    /// Counts what reaches the printing layer.
    struct Printed(&'static AtomicU64);
    impl<S: Subscriber> Layer<S> for Printed {
        fn on_event(&self, _e: &Event<'_>, _c: Context<'_, S>) {
            self.0.fetch_add(1, Relaxed);
        }
    }

    #[test]
    fn a_watched_line_is_counted_and_not_printed_and_others_pass() {
        static PRINTED: AtomicU64 = AtomicU64::new(0);
        watch(&LIST);
        let sub = tracing_subscriber::registry()
            .with(Printed(&PRINTED))
            .with(WatchLayer { user_filter: false });
        tracing::subscriber::with_default(sub, || {
            tracing::error!(target: "zenoh_transport::unicast::establishment::open",
                "Received a close message (reason GENERIC) in response to an OpenSyn on: x");
            tracing::error!(target: "zenoh_transport::unicast::establishment::open", "other");
            tracing::debug!(target: "zenoh_transport::unicast::establishment::accept", "a step");
            tracing::debug!(target: "model", "ours");
        });
        assert_eq!(SEEN.load(Relaxed), 1);
        // The other error and our own debug line are printed; the watched target's debug
        // line is not.
        assert_eq!(PRINTED.load(Relaxed), 2);
    }
}
