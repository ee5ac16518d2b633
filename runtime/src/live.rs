//! `--live`: Foxglove's WebSocket server on the recording's channels, in the node that writes
//! the recording. [`view`] is what a run knows of it in every build; the server ([`server`])
//! and the per-viewer queues ([`proxy`]) are compiled with the `live` feature only;
//! [`node_hook`] starts and ends it around a node's loop.

pub mod node_hook;
#[cfg(feature = "live")]
pub mod proxy;
#[cfg(feature = "live")]
pub mod server;
pub mod view;
