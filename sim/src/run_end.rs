//! How a run ended, and what that makes of its verdict and of the exit status of the process
//! that reports it (README, "Verdict"). One function for `launcher sim`, the plant node, the
//! bridge node and `launcher run`, so that every path ends a run the same way.

use crate::{GuardTrip, Verdict};
use plant::{Input, SafeEvent, SafeReason};
use serde::Serialize;

/// A signal (SIGINT, SIGTERM) that stopped a run before its last period.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Interruption {
    /// `"SIGINT"` or `"SIGTERM"` (another name for any other signal).
    pub signal: String,
    /// Periods recorded before the stop.
    pub ticks: u64,
    /// Simulated time at the stop (s): the end of the last period recorded.
    pub t_s: f64,
}

/// Why a run failed: a node died, or the plant replaced one of its inputs by the safe state
/// (a stale or dead sender). The run is then no measurement of the controllers.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Failure {
    /// The node that failed (`arm_ctrl`, `base_ctrl`, `passivity`, `plant`, `bridge`, ...).
    pub node: String,
    /// `dead`, `stale`, `exited`, `silent`, ...
    pub reason: String,
    /// Simulated time (s) at which it was seen, where known.
    pub t_s: Option<f64>,
    /// The process's exit status, for a node that died.
    pub status: Option<String>,
    /// Real time: the input went stale while the plant's own loop was stalled (it woke this
    /// many ms after its deadline and published no state in between, so no controller could
    /// answer for that part of the input's silence): the plant's host stalled. Null
    /// otherwise, and on virtual time.
    pub plant_stall_ms: Option<f64>,
}

impl Failure {
    /// The first input the plant latched into its safe state, as a failure of its sender.
    pub fn from_safe_events<'a>(events: impl IntoIterator<Item = &'a SafeEvent>) -> Option<Self> {
        let first = events
            .into_iter()
            .min_by(|a, b| a.tick.cmp(&b.tick).then(a.stamp_ns.cmp(&b.stamp_ns)))?;
        Some(Failure {
            node: input_node(first.input).to_string(),
            reason: match first.reason {
                SafeReason::Stale => "stale".to_string(),
                SafeReason::Dead => "dead".to_string(),
            },
            t_s: Some(first.t_s),
            status: None,
            plant_stall_ms: None,
        })
    }

    /// The same failure, latched during a stall of the plant's own loop of `ms` (if any).
    pub fn during_plant_stall(self, ms: Option<f64>) -> Self {
        Self {
            plant_stall_ms: ms,
            ..self
        }
    }
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "node {} {}", self.node, self.reason)?;
        if let Some(s) = &self.status {
            write!(f, " ({s})")?;
        }
        if let Some(t) = self.t_s {
            write!(f, " at simulated t = {t:.3} s")?;
        }
        if let Some(ms) = self.plant_stall_ms {
            write!(f, ", {}", stall_words(ms))?;
        }
        Ok(())
    }
}

/// What a failure latched during a stall of the plant's own loop adds to its sentence.
pub fn stall_words(ms: f64) -> String {
    format!("while the plant itself stalled ({ms:.0} ms late, no state published): a host stall")
}

/// The node that sends input `i` to the plant.
pub fn input_node(i: Input) -> &'static str {
    match i {
        Input::Arm => "arm_ctrl",
        Input::Base => "base_ctrl",
        Input::Passivity => "passivity",
    }
}

/// What ended a run, as the process that recorded it saw it. Empty: the run reached its last
/// period on its own.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunEnd {
    /// The divergence guard stopped it.
    pub trip: Option<GuardTrip>,
    /// A signal stopped it before its last period.
    pub interrupted: Option<Interruption>,
    /// A node died or an input was latched into the safe state.
    pub failure: Option<Failure>,
}

impl From<Option<GuardTrip>> for RunEnd {
    fn from(trip: Option<GuardTrip>) -> Self {
        RunEnd {
            trip,
            ..RunEnd::default()
        }
    }
}

impl RunEnd {
    /// The verdict of a run that ended so, given whether its recording covers the whole
    /// settle window and, if so, the verdict of the error rule on it. In order: **failed** (a
    /// failure, whenever it happened); **diverged** if the guard stopped it; **interrupted** if
    /// a signal stopped it before its last period (whatever the errors did so far: the run was
    /// not judged); **failed** as well if the recording stops short of its last period with no
    /// reason given; otherwise the error rule.
    pub fn verdict(&self, complete: bool, rule: impl FnOnce() -> Verdict) -> Verdict {
        if self.failure.is_some() {
            Verdict::Failed
        } else if self.trip.is_some() {
            Verdict::Diverged
        } else if self.interrupted.is_some() {
            Verdict::Interrupted
        } else if !complete {
            Verdict::Failed
        } else {
            rule()
        }
    }
}

/// The conventional name of signal `sig`.
pub fn signal_name(sig: i32) -> String {
    match sig {
        2 => "SIGINT".to_string(),
        15 => "SIGTERM".to_string(),
        9 => "SIGKILL".to_string(),
        n => format!("signal {n}"),
    }
}

/// The exit status of a process that reports a run with `verdict`, `signal` being the signal
/// that stopped it (if any): 0 for a finished run whatever its verdict (a diverging scenario
/// that diverges is a success; a signal that arrives after the last period, while the files
/// are written, changes nothing), 128 + the signal's number for an interrupted run (130 SIGINT,
/// 143 SIGTERM), 1 for a failed run. Bad usage (2) never reaches a verdict.
pub fn exit_status(verdict: Verdict, signal: Option<i32>) -> u8 {
    match verdict {
        Verdict::Failed => 1,
        Verdict::Interrupted => (128 + signal.unwrap_or(2).clamp(1, 127)) as u8,
        Verdict::Converged
        | Verdict::Bounded
        | Verdict::Growing
        | Verdict::Diverged
        | Verdict::TooShort => 0,
    }
}

/// The signal number of a name written by [`signal_name`].
pub fn signal_number(name: &str) -> Option<i32> {
    match name {
        "SIGINT" => Some(2),
        "SIGTERM" => Some(15),
        "SIGKILL" => Some(9),
        n => n.strip_prefix("signal ").and_then(|k| k.parse().ok()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trip() -> GuardTrip {
        GuardTrip {
            node: "plant".into(),
            signal: "joint or base angular rate".into(),
            tick: 7,
            t_s: 0.007,
            value: 101.0,
        }
    }

    #[test]
    fn every_way_a_run_ends_has_one_verdict_and_one_exit_status() {
        let stop = Interruption {
            signal: "SIGINT".into(),
            ticks: 2000,
            t_s: 2.0,
        };
        let dead = Failure {
            node: "arm_ctrl".into(),
            reason: "dead".into(),
            t_s: Some(1.5),
            status: None,
            plant_stall_ms: None,
        };
        let conv = || Verdict::Converged;
        let cases = [
            (RunEnd::default(), true, None, Verdict::Converged, 0),
            (
                RunEnd::from(Some(trip())),
                false,
                None,
                Verdict::Diverged,
                0,
            ),
            (
                RunEnd {
                    interrupted: Some(stop.clone()),
                    ..RunEnd::default()
                },
                false,
                Some(2),
                Verdict::Interrupted,
                130,
            ),
            (
                RunEnd {
                    interrupted: Some(stop.clone()),
                    ..RunEnd::default()
                },
                false,
                Some(15),
                Verdict::Interrupted,
                143,
            ),
            (
                RunEnd {
                    interrupted: Some(stop),
                    failure: Some(dead.clone()),
                    ..RunEnd::default()
                },
                false,
                Some(15),
                Verdict::Failed,
                1,
            ),
            (
                RunEnd {
                    failure: Some(dead),
                    ..RunEnd::default()
                },
                true,
                None,
                Verdict::Failed,
                1,
            ),
            // Short of its last period with no reason: never a judged verdict.
            (RunEnd::default(), false, None, Verdict::Failed, 1),
        ];
        for (end, complete, sig, verdict, code) in cases {
            let v = end.verdict(complete, conv);
            assert_eq!(v, verdict, "{end:?}");
            assert_eq!(exit_status(v, sig), code, "{end:?}");
        }
        // A signal that reaches the launcher after the last period: the run stands.
        assert_eq!(exit_status(Verdict::Converged, Some(2)), 0);
        assert_eq!(exit_status(Verdict::Interrupted, None), 130);
        assert_eq!(signal_number(&signal_name(15)), Some(15));
        assert_eq!(signal_name(2), "SIGINT");
        assert_eq!(signal_name(15), "SIGTERM");
    }

    #[test]
    fn the_first_safe_state_names_its_sender() {
        let ev = |input, reason, tick| SafeEvent {
            input,
            reason,
            tick,
            t_s: tick as f64 * 1e-3,
            stamp_ns: 0,
        };
        let events = [
            ev(Input::Passivity, SafeReason::Dead, 900),
            ev(Input::Base, SafeReason::Stale, 400),
        ];
        let f = Failure::from_safe_events(&events).expect("a failure");
        assert_eq!((f.node.as_str(), f.reason.as_str()), ("base_ctrl", "stale"));
        assert!(
            f.to_string()
                .contains("base_ctrl stale at simulated t = 0.400 s")
        );
        assert!(Failure::from_safe_events(&[]).is_none());
    }
}
