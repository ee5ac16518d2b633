//! Channel impairments: what a real link does to a message stream (a fixed delay, a random
//! jitter, random losses, a burst outage), applied on the receiving side of a channel, outside
//! the control laws.
//!
//! Every draw is a hash of (seed, channel, the message's send period), not a sequential random
//! stream: the same message meets the same fate whichever process receives it, in which order,
//! or how often it polls. So the in-process simulation, the lock-step processes and the
//! real-time processes drop and jitter exactly the same messages, and a run repeats bit for bit.
//!
//! Time: on virtual time (simulation, lock-step) `now` and release times are fast periods
//! `T_m` (a delay is rounded to whole periods); on wall time (real-time mode) they are
//! nanoseconds of the monotonic clock, and a message is released `delay + jitter` after the
//! publisher's stamp. Outages are windows of send time `tick * T_m`, so on both clocks the same
//! messages fall into them.

use messages::Stamped;
use serde::{Deserialize, Serialize};

/// One channel's impairment, as written in a scenario (`[channels.<name>]`).
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Impairment {
    /// Fixed transport delay (s).
    pub delay_s: f64,
    /// Extra delay drawn uniformly from `[0, jitter_s]` per message (s). Messages overtaken by
    /// a newer one are discarded (latest-value semantics).
    pub jitter_s: f64,
    /// Probability that a message is lost (0 to 1).
    pub drop_probability: f64,
    /// A burst outage: every message sent in `[outage_start_s, outage_start_s +
    /// outage_duration_s)` is lost (s of run time; duration 0 = none).
    pub outage_start_s: f64,
    pub outage_duration_s: f64,
}

impl Impairment {
    /// Whether this changes anything at all.
    pub fn is_none(&self) -> bool {
        *self == Impairment::default()
    }

    /// The longest time a delivered message can take (s).
    pub fn max_latency_s(&self) -> f64 {
        self.delay_s + self.jitter_s
    }

    /// Checks every field; the error names the field (the caller adds file and table).
    pub fn validate(&self) -> Result<(), InvalidImpairment> {
        for (field, v) in [
            ("delay_s", self.delay_s),
            ("jitter_s", self.jitter_s),
            ("outage_start_s", self.outage_start_s),
            ("outage_duration_s", self.outage_duration_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(InvalidImpairment {
                    field,
                    reason: format!("must be a finite number of seconds >= 0, got {v}"),
                });
            }
        }
        let p = self.drop_probability;
        if !(0.0..=1.0).contains(&p) {
            return Err(InvalidImpairment {
                field: "drop_probability",
                reason: format!("must be between 0 and 1, got {p}"),
            });
        }
        if self.max_latency_s() > MAX_LATENCY_S {
            return Err(InvalidImpairment {
                field: "delay_s",
                reason: format!(
                    "`delay_s` + `jitter_s` = {} s exceeds the {MAX_LATENCY_S} s a receiver can buffer",
                    self.max_latency_s()
                ),
            });
        }
        Ok(())
    }
}

/// A refused [`Impairment`] field and why, as separate data (a scenario prefixes the field
/// with its table, `channels.<name>`).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("`{field}` {reason}")]
pub struct InvalidImpairment {
    pub field: &'static str,
    pub reason: String,
}

/// Longest delay plus jitter a channel supports: its queue is allocated once for this.
pub const MAX_LATENCY_S: f64 = 2.0;

/// Most samples a receiver can queue: two seconds of a 1 kHz topic, the longest delay plus
/// jitter an impaired channel may hold back ([`MAX_LATENCY_S`]). Every port of a topic must
/// agree on it (`transport` sizes its subscribers with it), so it is one constant.
pub const MAX_BUFFER: usize = 2048;

/// Which clock a channel's times are on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Clock {
    /// Fast periods `T_m` of the simulation and the lock-step processes.
    Virtual { t_m_s: f64 },
    /// Nanoseconds of the monotonic clock; `t_m_s` still maps send periods to outage windows.
    Wall { t_m_s: f64 },
}

/// What became of one message.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fate {
    Lost,
    InOutage,
    /// Released at this time (the channel's clock units).
    Release(u64),
}

/// An [`Impairment`] resolved for one channel on one clock.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChannelPlan {
    key: u64,
    delay: u64,
    jitter: u64,
    wall: bool,
    drop_probability: f64,
    outage: (u64, u64),
}

fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl ChannelPlan {
    /// `channel` tells the channels of a run apart (any fixed number), `seed` the runs.
    pub fn new(imp: &Impairment, channel: u64, seed: u64, clock: Clock) -> Self {
        let (t_m, wall, unit) = match clock {
            Clock::Virtual { t_m_s } => (t_m_s, false, t_m_s),
            Clock::Wall { t_m_s } => (t_m_s, true, 1e-9),
        };
        let ticks = |s: f64| (s / t_m).round() as u64;
        let start = ticks(imp.outage_start_s);
        Self {
            key: splitmix(seed ^ splitmix(channel)),
            delay: (imp.delay_s / unit).round() as u64,
            jitter: (imp.jitter_s / unit).round() as u64,
            wall,
            drop_probability: imp.drop_probability,
            outage: (start, start + ticks(imp.outage_duration_s)),
        }
    }

    /// A uniform number in `[0, 1)` for (message, stream).
    fn uniform(&self, tick: u64, stream: u64) -> f64 {
        let h = splitmix(self.key ^ splitmix(tick.wrapping_mul(4).wrapping_add(stream)));
        (h >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    pub fn fate(&self, sent_tick: u64, sent_ns: u64) -> Fate {
        if (self.outage.0..self.outage.1).contains(&sent_tick) {
            return Fate::InOutage;
        }
        if self.drop_probability > 0.0 && self.uniform(sent_tick, 0) < self.drop_probability {
            return Fate::Lost;
        }
        let extra = match self.jitter {
            0 => 0,
            j if self.wall => (self.uniform(sent_tick, 1) * j as f64) as u64,
            j => (self.uniform(sent_tick, 1) * (j + 1) as f64) as u64,
        };
        let sent = if self.wall { sent_ns } else { sent_tick };
        Fate::Release(sent + self.delay + extra)
    }
}

/// What a channel did, for the run's summary.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct ChannelCounts {
    /// Messages the receiver took off the transport (each once; a receiver slower than its
    /// sender sees only the newest its queue holds).
    pub sent: u64,
    pub delivered: u64,
    pub lost: u64,
    pub in_outage: u64,
    /// Released together with or after a newer one (jitter reordering, or a receiver slower
    /// than the sender), so never seen: latest-value semantics.
    pub superseded: u64,
}

/// The receiving end of one impaired channel: messages wait in a queue (allocated once) until
/// their release time; the receiver sees the newest released one.
#[derive(Clone, Debug)]
pub struct ImpairedChannel<T: Stamped> {
    plan: ChannelPlan,
    /// Pass-through: no impairment configured, no queue.
    direct: bool,
    queue: Vec<(u64, T)>,
    capacity: usize,
    last_sent: Option<u64>,
    held: Option<T>,
    pub counts: ChannelCounts,
}

impl<T: Stamped> ImpairedChannel<T> {
    /// `in_flight` bounds how many messages can wait at once (e.g. latency / sender period + 2).
    pub fn new(imp: &Impairment, channel: u64, seed: u64, clock: Clock, in_flight: usize) -> Self {
        let capacity = in_flight.max(2);
        Self {
            plan: ChannelPlan::new(imp, channel, seed, clock),
            direct: imp.is_none(),
            queue: Vec::with_capacity(capacity),
            capacity,
            last_sent: None,
            held: None,
            counts: ChannelCounts::default(),
        }
    }

    /// A message as it came off the transport. A repeat of the last one (same send period) is
    /// ignored, so a receiver may offer whatever it reads each period.
    pub fn offer(&mut self, msg: T) {
        let tick = msg.sent_tick();
        if self.last_sent.is_some_and(|t| tick <= t) {
            return;
        }
        self.last_sent = Some(tick);
        self.counts.sent += 1;
        if self.direct {
            // One not yet polled is replaced unseen: counted, so sent = delivered + the rest.
            if !self.queue.is_empty() {
                self.counts.superseded += 1;
            }
            self.queue.clear();
            self.queue.push((0, msg));
            return;
        }
        match self.plan.fate(tick, msg.sent_ns()) {
            Fate::Lost => self.counts.lost += 1,
            Fate::InOutage => self.counts.in_outage += 1,
            Fate::Release(at) => {
                if self.queue.len() == self.capacity {
                    self.queue.remove(0);
                    self.counts.superseded += 1;
                }
                self.queue.push((at, msg));
            }
        }
    }

    /// The newest message released by `now`, if one was released since the last call; older
    /// released ones are superseded. `None`: nothing new (the receiver holds [`Self::held`]).
    /// One pass over the queue, no allocation.
    pub fn poll(&mut self, now: u64) -> Option<T> {
        let mut fresh: Option<T> = None;
        let mut released = 0u64;
        let held = self.held;
        self.queue.retain(|&(at, msg)| {
            if at > now {
                return true;
            }
            released += 1;
            let newest = fresh
                .or(held)
                .is_none_or(|h| msg.sent_tick() > h.sent_tick());
            if newest {
                fresh = Some(msg);
            }
            false
        });
        if fresh.is_some() {
            self.held = fresh;
            self.counts.delivered += 1;
            self.counts.superseded += released - 1;
        } else {
            self.counts.superseded += released;
        }
        fresh
    }

    /// The last message delivered.
    pub fn held(&self) -> Option<T> {
        self.held
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use messages::ArmCommand;

    fn msg(tick: u64) -> ArmCommand {
        ArmCommand {
            tick,
            stamp_ns: tick * 1_000_000,
            ..ArmCommand::default()
        }
    }

    const T_M: f64 = 1e-3;

    fn virtual_channel(imp: Impairment) -> ImpairedChannel<ArmCommand> {
        ImpairedChannel::new(&imp, 3, 42, Clock::Virtual { t_m_s: T_M }, 64)
    }

    #[test]
    fn no_impairment_delivers_at_once() {
        let mut c = virtual_channel(Impairment::default());
        assert_eq!(c.poll(0), None);
        c.offer(msg(0));
        assert_eq!(c.poll(0).map(|m| m.tick), Some(0));
        assert_eq!(c.poll(0), None, "a message is delivered once");
        c.offer(msg(0));
        assert_eq!(c.poll(1), None, "a repeat is not a new message");
        assert_eq!(c.held().map(|m| m.tick), Some(0));
    }

    #[test]
    fn fixed_delay_in_periods() {
        let mut c = virtual_channel(Impairment {
            delay_s: 0.005,
            ..Impairment::default()
        });
        let mut got = Vec::new();
        for k in 0..20 {
            c.offer(msg(k));
            if let Some(m) = c.poll(k) {
                got.push((k, m.tick));
            }
        }
        assert_eq!(got.first(), Some(&(5, 0)));
        assert!(got.iter().all(|(k, t)| k - t == 5));
        assert_eq!(got.len(), 15);
    }

    #[test]
    fn drops_match_the_probability_and_repeat_exactly() {
        let imp = Impairment {
            drop_probability: 0.1,
            ..Impairment::default()
        };
        let run = || {
            let mut c = virtual_channel(imp);
            let mut lost = Vec::new();
            for k in 0..20_000 {
                c.offer(msg(k));
                if c.poll(k).is_none() {
                    lost.push(k);
                }
            }
            (lost, c.counts)
        };
        let (a, counts) = run();
        let (b, _) = run();
        assert_eq!(a, b, "same seed, same losses");
        let rate = counts.lost as f64 / counts.sent as f64;
        assert!((rate - 0.1).abs() < 0.01, "loss rate {rate}");
        assert_eq!(counts.delivered + counts.lost, counts.sent);
    }

    #[test]
    fn the_same_messages_are_lost_on_both_clocks() {
        let imp = Impairment {
            drop_probability: 0.2,
            ..Impairment::default()
        };
        let v = ChannelPlan::new(&imp, 1, 7, Clock::Virtual { t_m_s: T_M });
        let w = ChannelPlan::new(&imp, 1, 7, Clock::Wall { t_m_s: T_M });
        for k in 0..5000 {
            let lost = |p: &ChannelPlan| p.fate(k, 123 + k * 999) == Fate::Lost;
            assert_eq!(lost(&v), lost(&w), "message {k}");
        }
        let other = ChannelPlan::new(&imp, 2, 7, Clock::Virtual { t_m_s: T_M });
        assert!(
            (0..5000).any(|k| (v.fate(k, 0) == Fate::Lost) != (other.fate(k, 0) == Fate::Lost)),
            "channels draw independently"
        );
    }

    #[test]
    fn outage_drops_a_window_of_send_times() {
        let mut c = virtual_channel(Impairment {
            outage_start_s: 0.010,
            outage_duration_s: 0.020,
            ..Impairment::default()
        });
        let mut delivered = Vec::new();
        for k in 0..50 {
            c.offer(msg(k));
            if let Some(m) = c.poll(k) {
                delivered.push(m.tick);
            }
        }
        assert!(delivered.iter().all(|t| !(10..30).contains(t)));
        assert_eq!(delivered.len(), 30);
        assert_eq!(c.counts.in_outage, 20);
    }

    #[test]
    fn jitter_never_goes_back_in_time() {
        let mut c = virtual_channel(Impairment {
            delay_s: 0.002,
            jitter_s: 0.010,
            ..Impairment::default()
        });
        let mut last = None;
        for k in 0..2000 {
            c.offer(msg(k));
            if let Some(m) = c.poll(k) {
                assert!(k >= m.tick + 2 && k <= m.tick + 12, "age {}", k - m.tick);
                assert!(last.is_none_or(|l| m.tick > l));
                last = Some(m.tick);
            }
        }
        assert!(c.counts.superseded > 0, "jitter of 10 periods reorders");
        assert_eq!(
            c.counts.delivered + c.counts.superseded + c.queue.len() as u64,
            c.counts.sent
        );
    }

    #[test]
    fn wall_clock_delay_is_from_the_publisher_stamp() {
        let mut c: ImpairedChannel<ArmCommand> = ImpairedChannel::new(
            &Impairment {
                delay_s: 0.050,
                ..Impairment::default()
            },
            0,
            0,
            Clock::Wall { t_m_s: T_M },
            128,
        );
        c.offer(msg(1));
        assert_eq!(c.poll(1_000_000 + 49_999_999), None);
        assert_eq!(c.poll(1_000_000 + 50_000_000).map(|m| m.tick), Some(1));
    }

    #[test]
    fn bad_fields_are_named() {
        let bad = [
            (
                Impairment {
                    delay_s: -1.0,
                    ..Impairment::default()
                },
                "delay_s",
            ),
            (
                Impairment {
                    jitter_s: f64::NAN,
                    ..Impairment::default()
                },
                "jitter_s",
            ),
            (
                Impairment {
                    drop_probability: 1.5,
                    ..Impairment::default()
                },
                "drop_probability",
            ),
            (
                Impairment {
                    delay_s: 5.0,
                    ..Impairment::default()
                },
                "delay_s",
            ),
        ];
        for (imp, key) in bad {
            let e = imp.validate().unwrap_err();
            assert_eq!(e.field, key, "{e}");
            assert!(e.to_string().starts_with(&format!("`{key}` ")), "{e}");
        }
        assert!(Impairment::default().validate().is_ok());
    }

    #[test]
    fn a_direct_channel_counts_what_it_replaced_unseen() {
        let mut c = ImpairedChannel::new(
            &Impairment::default(),
            3,
            42,
            Clock::Wall { t_m_s: T_M },
            64,
        );
        for tick in 1..=3 {
            c.offer(msg(tick));
        }
        assert_eq!(c.poll(0).map(|m| m.tick), Some(3));
        c.offer(msg(4));
        assert_eq!(c.poll(0).map(|m| m.tick), Some(4));
        let n = c.counts;
        assert_eq!((n.sent, n.delivered, n.superseded), (4, 2, 2));
    }
}
