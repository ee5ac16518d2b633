//! The counts kept while a campaign's runs go (finished, converged), for its progress.

use crate::Row;
use std::sync::atomic::{AtomicU64, Ordering};

#[derive(Default)]
pub struct Tally {
    done: AtomicU64,
    converged: AtomicU64,
}

impl Tally {
    pub fn add(&self, r: &Row) {
        self.done.fetch_add(1, Ordering::Relaxed);
        if r.verdict == "converged" {
            self.converged.fetch_add(1, Ordering::Relaxed);
        }
    }

    /// Runs finished.
    pub fn done(&self) -> u64 {
        self.done.load(Ordering::Relaxed)
    }

    /// E.g. `converged 7/10 (70.0 %)`.
    pub fn text(&self) -> String {
        let (d, c) = (
            self.done.load(Ordering::Relaxed),
            self.converged.load(Ordering::Relaxed),
        );
        if d == 0 {
            return "converged: none done yet".into();
        }
        format!("converged {c}/{d} ({:.1} %)", 100.0 * c as f64 / d as f64)
    }
}
