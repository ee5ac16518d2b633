//! The live view's decimated channels: the channels the layout's plot panels draw
//! (`foxglove/satbot_live_layout.json`), again at [`DECIMATED_HZ`], under [`DECIMATED_PREFIX`].
//!
//! Why: a viewer's plot panel keeps a bounded number of points per series of streamed data
//! (Lichtblick, as Foxglove Studio: 50 000, then it cuts a quarter), so a 1 kHz channel holds
//! only the last 40-50 s of a live run. At 50 Hz a series holds 1 000 s.
//!
//! What: every `step`-th recorded period's message of the full-rate channel, the same schema and
//! the same bytes (a sample, not an average or a min/max envelope): each point the plot draws is
//! a value the run had, at its own time, and the panels' paths need no other field names. What a
//! sample cannot show is a feature shorter than its 20 ms (a single-period spike of `F_pc`);
//! the full-rate channels are still served beside them, and the file holds every period.
//!
//! Live only: the MCAP writer's channel filter leaves them out, so the file is what it was
//! before, byte for byte (a file is loaded whole by the viewer, not kept as a bounded stream).

use crate::recording_channels::{CHANNELS, Channel};

/// The prefix of a decimated channel's topic (`/decimated/errors` is `/errors` decimated).
pub const DECIMATED_PREFIX: &str = "/decimated";

/// The full-rate channels decimated: those the layout's plot panels draw (the paper's figures:
/// the errors, `E_obs` and the true port energy, `F_pc` and `beta`).
pub const DECIMATED_TOPICS: [&str; 3] = ["/plant/state", "/passivity/command", "/errors"];

/// The decimated channels' rate of simulated time (Hz): 20 ms, the figures' finest feature
/// (the 1 Hz base oscillation, the errors' transient over seconds) drawn with 50 points a cycle.
pub const DECIMATED_HZ: f64 = 50.0;

/// Recorded periods per decimated message for periods of `t_m_s` recorded every
/// `record_every`-th: the nearest whole number to `1 / (DECIMATED_HZ t_m_s record_every)`, at
/// least 1 (20 at `T_m` = 1 ms, every period recorded).
pub fn decimation_step(t_m_s: f64, record_every: u32) -> u64 {
    let recorded_hz = 1.0 / (t_m_s * f64::from(record_every.max(1)));
    let step = (recorded_hz / DECIMATED_HZ).round();
    if step.is_finite() && step >= 1.0 {
        step as u64
    } else {
        1
    }
}

/// The decimated channels: (topic, the full-rate channel), in [`DECIMATED_TOPICS`] order.
pub fn decimated_channels() -> Vec<(String, &'static Channel)> {
    DECIMATED_TOPICS
        .iter()
        .filter_map(|t| CHANNELS.iter().find(|c| c.topic == *t))
        .map(|c| (format!("{DECIMATED_PREFIX}{}", c.topic), c))
        .collect()
}

/// Whether `topic` is one of the decimated channels (left out of the MCAP file).
pub fn is_decimated(topic: &str) -> bool {
    topic
        .strip_prefix(DECIMATED_PREFIX)
        .is_some_and(|t| DECIMATED_TOPICS.contains(&t))
}

/// Messages a decimated channel gets for `periods` recorded periods (from the first).
pub fn decimated_messages_for(periods: u64, step: u64) -> u64 {
    periods.div_ceil(step.max(1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_step_gives_fifty_hertz() {
        assert_eq!(decimation_step(1e-3, 1), 20);
        assert_eq!(decimation_step(1e-3, 10), 2);
        assert_eq!(decimation_step(1e-3, 100), 1, "never below one period");
        assert_eq!(decimation_step(0.5e-3, 1), 40);
    }

    #[test]
    fn every_decimated_topic_is_a_channel() {
        let d = decimated_channels();
        assert_eq!(d.len(), DECIMATED_TOPICS.len());
        assert!(d.iter().all(|(t, _)| is_decimated(t)));
        assert!(!is_decimated("/errors") && !is_decimated("/decimated/tf"));
    }
}
