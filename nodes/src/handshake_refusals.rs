//! Zenoh's refused handshakes, in this stack's words.
//!
//! With user/password authentication (`--auth` / `--link-auth`, README "Several hosts"), a peer
//! whose credentials the other end's file does not accept is closed during the handshake, and
//! Zenoh retries every 0.5 s: the connecting end prints a raw `Received a close message ... in
//! response to an OpenSyn` each time, the accepting end a DEBUG line that is not shown. The
//! watches ([`runtime::log_watch`]) count those lines instead; the remote node and the gateway
//! say once what they mean and which file to look at.

use runtime::log_watch::Watch;
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};

static CLOSED_BY_PEER: AtomicU64 = AtomicU64::new(0);
static REFUSED_HERE: AtomicU64 = AtomicU64::new(0);

static WATCHES: [Watch; 3] = [
    // This end connected; the other closed the link before it was open (its authenticator
    // refused what this end presented, or this end presented nothing it wants).
    Watch {
        target_prefix: "zenoh_transport::unicast::establishment::open",
        contains: "Received a close message",
        count: &CLOSED_BY_PEER,
    },
    // A peer connected here with a user or password this end's file does not list, or none.
    Watch {
        target_prefix: "zenoh_transport::unicast::establishment::accept",
        contains: "UsrPwd extension - Recv",
        count: &REFUSED_HERE,
    },
    Watch {
        target_prefix: "zenoh_transport::unicast::establishment::accept",
        contains: "Auth extension - Recv",
        count: &REFUSED_HERE,
    },
];

/// Starts counting; call before the link opens.
pub fn watch() {
    runtime::log_watch::watch(&WATCHES);
}

/// Handshakes of this end that the peer closed, so far.
pub fn closed_by_peer() -> u64 {
    CLOSED_BY_PEER.load(Relaxed)
}

/// Peers refused here for their credentials, so far.
pub fn refused_here() -> u64 {
    REFUSED_HERE.load(Relaxed)
}
