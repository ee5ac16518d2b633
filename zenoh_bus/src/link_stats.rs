//! What the link did, as the receiving end saw it: frames taken and dropped (by reason), frames
//! lost (gaps in the sender's count), the peer lost and found, and per topic the latency from
//! the sender's stamp to receipt, measured only where both ends read the same monotonic clock
//! (the same kernel: one machine, or network namespaces of one); `null` otherwise.

use crate::frame::{Reject, TOPICS, type_id};
use serde::Serialize;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};

#[derive(Default)]
pub(crate) struct Counts {
    pub received: AtomicU64,
    pub dropped_garbage: AtomicU64,
    pub dropped_version: AtomicU64,
    pub dropped_unknown: AtomicU64,
    pub dropped_size: AtomicU64,
    pub unrouted: AtomicU64,
    pub lost: AtomicU64,
    pub peer_joins: AtomicU64,
    pub peer_losses: AtomicU64,
}

impl Counts {
    pub fn reject(&self, r: Reject) {
        match r {
            Reject::Garbage => &self.dropped_garbage,
            Reject::Version => &self.dropped_version,
            Reject::Unknown => &self.dropped_unknown,
            Reject::Size => &self.dropped_size,
        }
        .fetch_add(1, Relaxed);
    }
}

/// Latency histograms (ns), one per topic that may cross, in [`TOPICS`] order.
pub(crate) struct Latency {
    per_topic: Mutex<Vec<hdrhistogram::Histogram<u64>>>,
}

impl Latency {
    pub fn new() -> Self {
        let h = || hdrhistogram::Histogram::new_with_bounds(1, 60_000_000_000, 3);
        Self {
            per_topic: Mutex::new(TOPICS.iter().filter_map(|_| h().ok()).collect()),
        }
    }

    pub fn record(&self, id: u32, ns: u64) {
        let Some(i) = TOPICS.iter().position(|(n, _)| type_id(n) == id) else {
            return;
        };
        if let Ok(mut h) = self.per_topic.lock()
            && let Some(h) = h.get_mut(i)
        {
            h.saturating_record(ns.max(1));
        }
    }

    fn report(&self, measured: bool) -> Vec<TopicLatency> {
        let Ok(h) = self.per_topic.lock() else {
            return vec![];
        };
        TOPICS
            .iter()
            .zip(h.iter())
            .map(|(&(name, _), h)| {
                let us = |q: f64| {
                    (measured && !h.is_empty()).then(|| h.value_at_quantile(q) as f64 / 1e3)
                };
                TopicLatency {
                    topic: name,
                    frames: h.len(),
                    p50_us: us(0.5),
                    p99_us: us(0.99),
                    max_us: (measured && !h.is_empty()).then(|| h.max() as f64 / 1e3),
                }
            })
            .filter(|t| t.frames > 0)
            .collect()
    }
}

/// One topic's latency across the link (µs), `None` where not measured.
#[derive(Clone, Debug, Serialize)]
pub struct TopicLatency {
    pub topic: &'static str,
    pub frames: u64,
    pub p50_us: Option<f64>,
    pub p99_us: Option<f64>,
    pub max_us: Option<f64>,
}

/// The receiving end's account of the link.
#[derive(Clone, Debug, Serialize)]
pub struct LinkReport {
    pub received: u64,
    pub dropped_garbage: u64,
    pub dropped_version: u64,
    pub dropped_unknown: u64,
    pub dropped_size: u64,
    /// Well-formed frames of a topic nobody here reads.
    pub unrouted: u64,
    /// Frames the sender counted that never arrived (during a cut Zenoh drops them).
    pub lost: u64,
    /// Times the peer appeared (its liveliness token), the first time included.
    pub peer_joins: u64,
    /// Times it disappeared (a lost link or a stopped peer).
    pub peer_losses: u64,
    /// Times it came back after a loss.
    pub reconnects: u64,
    /// Whether both ends read one monotonic clock (same kernel), so latency is measured.
    pub shared_clock: bool,
    pub latency: Vec<TopicLatency>,
}

impl LinkReport {
    /// Every frame dropped unread, whatever the reason.
    pub fn dropped(&self) -> u64 {
        self.dropped_garbage + self.dropped_version + self.dropped_unknown + self.dropped_size
    }
}

pub(crate) fn report(c: &Counts, l: &Latency, shared_clock: bool) -> LinkReport {
    let g = |a: &AtomicU64| a.load(Relaxed);
    LinkReport {
        received: g(&c.received),
        dropped_garbage: g(&c.dropped_garbage),
        dropped_version: g(&c.dropped_version),
        dropped_unknown: g(&c.dropped_unknown),
        dropped_size: g(&c.dropped_size),
        unrouted: g(&c.unrouted),
        lost: g(&c.lost),
        peer_joins: g(&c.peer_joins),
        peer_losses: g(&c.peer_losses),
        reconnects: g(&c.peer_joins).saturating_sub(1),
        shared_clock,
        latency: l.report(shared_clock),
    }
}
