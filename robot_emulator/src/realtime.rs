//! The emulator in real time: the robot's own clock (absolute `T_m` deadlines at a phase of
//! the host's grid, running fast or slow), one integration per cycle under the newest command,
//! the state sent at the end of the period (or, reporting first, at its start).

use crate::grace::Grace;
use crate::robot::{ROBOT_EPOCH_NS, report_end};
use anyhow::Result;
use bridge::{Emulator, LinkHealth, Payload};
use runtime::node::NodeShell;
use transport::{LoopStats, deadline};

/// The robot's clock against the host's.
#[derive(Clone, Copy, Debug)]
pub struct RobotClock {
    /// `T_m` (ns), the robot's own period in its own time.
    pub period: u64,
    /// Its period in host time: drifted by `drift_ppm`.
    host_period: f64,
    /// Host time of cycle 0.
    start: u64,
    /// A robot that reports the state of the last period first, then acts.
    pub report_first: bool,
    pub phase: f64,
    pub drift_ppm: f64,
}

impl RobotClock {
    /// A clock of period `t_m_s` starting at `phase` (a fraction of `T_m`) on the host's grid,
    /// `drift_ppm` fast.
    pub fn new(t_m_s: f64, phase: f64, drift_ppm: f64, report_first: bool) -> Self {
        let period = (t_m_s * 1e9) as u64;
        Self {
            period,
            host_period: period as f64 / (1.0 + drift_ppm * 1e-6),
            start: deadline::aligned_start(period, (phase * period as f64) as u64),
            report_first,
            phase,
            drift_ppm,
        }
    }

    /// Host time of the robot's cycle `n`.
    fn host_at(&self, n: u64) -> u64 {
        self.start + (n as f64 * self.host_period) as u64
    }

    /// The robot's own clock at cycle `n`: what it stamps its packets with.
    fn robot_at(&self, n: u64) -> u64 {
        ROBOT_EPOCH_NS + n * self.period
    }

    /// The stamp a command adopted at cycle `n` is received with (`echo_recv_ns`): `send_ns -
    /// echo_recv_ns` of a state must count the periods the echoed command acted before the
    /// period the state ends. Reporting at once, that is the adopting cycle; reporting first,
    /// the state that period ends goes out a cycle later, so the cycle after it.
    fn adopt_stamp(&self, n: u64) -> u64 {
        self.robot_at(if self.report_first { n + 1 } else { n })
    }
}

/// What the robot counts over a run, for its timing report.
struct Counts {
    health: LinkHealth,
    safe_periods: u64,
    /// Periods whose torque was computed from the state 0, 1, 2 and 3+ periods old.
    ages: [u64; 4],
    skipped: u64,
    stop_logged: bool,
}

/// Runs the robot's cycles until a signal and the stop's acknowledgement (or the grace).
pub(crate) fn realtime_loop(
    shell: &NodeShell,
    clock: RobotClock,
    link: &mut bridge::Link,
    emu: &mut Emulator,
) -> Result<()> {
    let mut stats = LoopStats::new("emulator")?;
    let mut n = 0u64;
    deadline::sleep_until(clock.host_at(n));
    link.send_stamped(
        Payload::State(emu.state()),
        clock.robot_at(n),
        clock.host_at(n),
    );
    let mut c = Counts {
        health: emu.watchdog().health(),
        safe_periods: 0,
        ages: [0; 4],
        skipped: 0,
        stop_logged: false,
    };
    let timeout = shell.setup.bridge().command_timeout_periods;
    let mut grace = Grace::default();
    while !grace.over(shell) {
        n += 1;
        let next = clock.host_at(n);
        deadline::sleep_until(next);
        let woke = deadline::now_ns();
        // Woken more than a period late (the host stalled, not the robot): the emulated
        // robot's dynamics pause with it (its clock goes on). Integrating the missed periods
        // back to back would run them all under a torque the controllers had no chance to
        // update.
        if woke as f64 >= next as f64 + clock.host_period {
            let missed = ((woke - next) as f64 / clock.host_period) as u64;
            n += missed;
            c.skipped += missed;
        }
        cycle(&clock, n, link, emu, &mut c, &mut grace, timeout);
        stats.cycle(next, woke, deadline::now_ns(), clock.period);
    }
    let mut timing = stats.to_json();
    if let Some(obj) = timing.as_object_mut() {
        obj.insert("link".into(), serde_json::to_value(link.counts())?);
        obj.insert("safe_state_periods".into(), c.safe_periods.into());
        obj.insert("watchdog_trips".into(), emu.watchdog().trips().into());
        obj.insert("torque_age_periods".into(), serde_json::json!(c.ages));
        obj.insert("skipped_periods".into(), c.skipped.into());
        obj.insert("phase".into(), clock.phase.into());
        obj.insert("drift_ppm".into(), clock.drift_ppm.into());
        obj.insert("report_first".into(), clock.report_first.into());
        report_end(obj, emu);
    }
    tracing::info!(ticks = emu.plant().tick(), "stopped");
    runtime::machine_line::emit(format_args!("timing {timing}"));
    runtime::machine_line::emit(format_args!("done {}", emu.plant().tick()));
    Ok(())
}

/// One robot cycle `n`: report (first, or after), take the newest valid command, integrate.
fn cycle(
    clock: &RobotClock,
    n: u64,
    link: &mut bridge::Link,
    emu: &mut Emulator,
    c: &mut Counts,
    grace: &mut Grace,
    timeout_periods: u32,
) {
    let send = |link: &mut bridge::Link, emu: &Emulator, grace: &mut Grace| {
        // Released on the host's grid when the link has an added delay.
        link.send_stamped(
            Payload::State(emu.state()),
            clock.robot_at(n),
            clock.host_at(n),
        );
        grace.sent(emu);
    };
    if clock.report_first {
        // The end of the period the last cycle began.
        send(link, emu, grace);
    }
    // Every valid packet since the last cycle: the newest command counts, a stop for good.
    let mut newest = None;
    while let Some(p) = link.recv(clock.adopt_stamp(n)) {
        match p.payload {
            Payload::Command(cmd) => newest = Some(cmd),
            Payload::Stop(s) => emu.stop(&s),
            Payload::State(_) => {}
        }
    }
    if let (Some((s, tick)), false) = (emu.stopped(), c.stop_logged) {
        crate::grace::log_stop(tick, s.reason);
        c.stop_logged = true;
    }
    // Age of the torque about to act: 0 when computed from the state sent last period.
    if emu.stopped().is_none()
        && (emu.watchdog().health() != LinkHealth::Waiting || newest.is_some())
    {
        let held = newest.map_or(emu.applied().arm_state_tick, |cmd| cmd.arm_state_tick);
        let age = emu.plant().tick().saturating_sub(held) as usize;
        c.ages[age.min(c.ages.len() - 1)] += 1;
    }
    let h = emu.period(newest.as_ref());
    if h != c.health {
        match h {
            LinkHealth::Lost => tracing::warn!(
                tick = emu.plant().tick(),
                "no valid command for {timeout_periods} periods: safe state"
            ),
            _ => tracing::info!(
                tick = emu.plant().tick(),
                "commands received: following them"
            ),
        }
        c.health = h;
    }
    if h == LinkHealth::Lost {
        c.safe_periods += 1;
    }
    if !clock.report_first {
        send(link, emu, grace);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `--drift-ppm` positive is a fast clock: its own periods take less host time, its stamps
    /// count its own periods all the same.
    #[test]
    fn positive_drift_is_a_fast_clock() {
        let span = |ppm: f64| {
            let c = RobotClock::new(1e-3, 0.0, ppm, false);
            (
                c.host_at(20_000) - c.host_at(0),
                c.robot_at(20_000) - c.robot_at(0),
            )
        };
        let (fast, own) = span(50.0);
        let (slow, _) = span(-50.0);
        assert_eq!(own, 20_000_000_000);
        // 20 s of its own at +50 ppm: 1 ms less host time; at -50 ppm, 1 ms more.
        assert!(
            (999_000..1_001_000).contains(&(20_000_000_000 - fast)),
            "{fast}"
        );
        assert!(
            (999_000..1_001_000).contains(&(slow - 20_000_000_000)),
            "{slow}"
        );
    }
}
