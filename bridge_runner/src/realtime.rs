//! The bridge in real time: on the bus's `T_m` grid, whatever the robot's own clock does, it
//! publishes at the start of each period (where the plant node publishes) the state from which
//! this period's command will act, and sends the controllers' latest commands at the send
//! points (module `bridge_runner`).

use crate::bridge_node::{Bridge, Ending, MAX_REUSE, SEND_EARLY, SEND_LATE, TOO_LONG_LIMIT};
use anyhow::{Result, anyhow};
use bridge::{Payload, wire};
use messages::PlantState;
use runtime::node::Trigger;
use runtime::plant_handover::PlantHandover;
use runtime::plant_inputs::Taken;
use transport::{Publish, Transport, deadline};

/// The loop's state between wake-ups.
struct Realtime<B: Transport> {
    period: u64,
    timeout_ns: u64,
    send_phases: [u64; 3],
    /// The current bus period's start, the point within it (0 publishes, 1.. send) and the
    /// deadline of that point.
    period_start: u64,
    point: usize,
    next: u64,
    last_state_ns: u64,
    /// The newest measurement (with its status and header) and how often it was used.
    newest: (PlantState, u32, wire::Header),
    uses: u32,
    /// The state not yet recorded.
    pending: Option<PlantState>,
    status: u32,
    /// The state the controllers see, for the input watchdog and the safe state's damping.
    current: Option<PlantState>,
    /// What the last send point took (recorded with the state of its period).
    sent: Taken,
    events: Option<PlantHandover<B>>,
    too_long: u32,
    predictor: Option<bridge::Predictor>,
}

impl<B: Transport> Realtime<B> {
    /// Offset of point `i` in the period (ns).
    fn point_ns(&self, i: usize) -> u64 {
        if i == 0 {
            0
        } else {
            self.send_phases[i - 1] * self.period / 100
        }
    }
}

impl<B: Transport> Bridge<'_, B> {
    /// Real time: publish at the start of each bus period, send at the send points.
    pub(crate) fn realtime(
        &mut self,
        first: wire::StateMsg,
        first_header: wire::Header,
    ) -> Result<Ending> {
        let (setup, cfg) = (self.setup, self.cfg);
        let period = (setup.t_m_s() * 1e9) as u64;
        let period_start = deadline::aligned_start(period, 0);
        let mut r = Realtime {
            period,
            timeout_ns: (cfg.hardware_timeout_s * 1e9) as u64,
            send_phases: SEND_EARLY,
            period_start,
            point: 0,
            next: period_start,
            last_state_ns: deadline::now_ns(),
            newest: (first.to_plant(), first.status, first_header),
            uses: 0,
            pending: Some(first.to_plant()),
            status: first.status,
            current: None,
            sent: Taken::default(),
            events: match self.shell.args.trigger {
                Trigger::State => Some(PlantHandover::state_event(setup, &self.bus)?),
                Trigger::Deadline => None,
            },
            too_long: 0,
            predictor: (cfg.prediction == bridge::Prediction::Model).then(|| {
                bridge::Predictor::new(
                    setup.model().clone(),
                    setup.t_m_s(),
                    u64::from(cfg.max_prediction_periods),
                )
            }),
        };
        let ending = self.realtime_loop(&mut r);
        self.prediction = r.predictor.map(|p| *p.stats());
        ending
    }

    fn realtime_loop(&mut self, r: &mut Realtime<B>) -> Result<Ending> {
        loop {
            if self.shell.stopped() {
                return Ok(Ending::Interrupted);
            }
            let wake = self.link.next_due().map_or(r.next, |d| d.min(r.next));
            let now = deadline::now_ns();
            if now < wake {
                self.link.wait_readable(wake - now);
            }
            let now = deadline::now_ns();
            self.link.flush(now);
            if self.receive(r, now)? {
                return Ok(self.finished());
            }
            if now < r.next {
                continue;
            }
            if let Some(ending) = self.point(r, now)? {
                return Ok(ending);
            }
        }
    }

    /// Every state that arrived is recorded; only the newest is published. True when the
    /// recording is over.
    fn receive(&mut self, r: &mut Realtime<B>, now: u64) -> Result<bool> {
        while let Some(p) = self.link.recv(now) {
            let Payload::State(s) = p.payload else {
                continue;
            };
            self.phase.arrival(now);
            r.last_state_ns = now;
            self.last_tick = s.tick;
            if s.status != r.status {
                if s.status & wire::STATUS_SAFE != 0 {
                    tracing::warn!(tick = s.tick, "the robot reports its safe state");
                } else {
                    tracing::info!(tick = s.tick, status = s.status, "robot status");
                }
                r.status = s.status;
            }
            if s.status == 0 && p.header.echo_send_ns != 0 {
                self.adoption(r, &s, &p.header);
            }
            let m = s.to_plant();
            r.newest = (m, s.status, p.header);
            r.uses = 0;
            let newer = r.pending.map_or(self.rec.last, |p| Some(p.tick));
            // A state the last send point did not record (the bridge woke late, or the
            // robot's clock is fast): record it now, with the commands sent so far.
            if newer.is_none_or(|t| s.tick > t)
                && let Some(old) = r.pending.replace(m)
                && self.rec.record(old, &self.inputs, &r.sent)?
            {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// Which bridge period's command the robot adopted, against its tick: where the robot's
    /// cycle sits on the send point, the send points move ([`bridge::RobotPhase`]).
    fn adoption(&mut self, r: &mut Realtime<B>, s: &wire::StateMsg, header: &wire::Header) {
        let offset = s.tick as i64
            - (header.echo_send_ns / r.period) as i64
            - header.echo_age_periods(r.period) as i64;
        if self.phase.offset(offset, r.period_start / r.period) {
            r.send_phases = if r.send_phases == SEND_EARLY {
                SEND_LATE
            } else {
                SEND_EARLY
            };
            tracing::info!(
                tick = s.tick,
                send_phase = r.send_phases[0],
                "the robot's cycle sits on the send point: moved it"
            );
        }
    }

    /// The point `r.point` of the period, due at `woke`; the ending if the run is over.
    fn point(&mut self, r: &mut Realtime<B>, woke: u64) -> Result<Option<Ending>> {
        if r.point == 0 {
            self.publish(r)?;
        } else if let Some(cur) = r.current {
            // A send point: whatever is new goes to the robot, through the channel
            // impairments and the input watchdog (a safe state is sent at every point: its
            // damping follows the state).
            let taken = self.inputs.take(&cur, woke, &mut self.stats)?;
            let safe = self.inputs.robot.guard.mask() != 0;
            if (taken.held.0.is_some() && taken.fresh) || safe {
                let dq = r.newest.0.dq;
                let c = self.send_command(&taken, &dq, r.next);
                if let Some(pr) = r.predictor.as_mut() {
                    pr.sent(r.next, r.period_start / r.period, c);
                }
            }
            r.sent = taken;
        }
        r.point += 1;
        if r.point <= r.send_phases.len() {
            r.next = r.period_start + r.point_ns(r.point);
            return Ok(None);
        }
        self.end_of_period(r, woke)
    }

    /// The publish point: the state from which this period's command will act.
    fn publish(&mut self, r: &mut Realtime<B>) -> Result<()> {
        if r.uses >= MAX_REUSE {
            return Ok(());
        }
        let (mut m, robot_status, header) = r.newest;
        m.stamp_ns = deadline::now_ns();
        let shown = match r.predictor.as_mut() {
            Some(pr) if robot_status == 0 => match pr.predict(
                &m,
                header.echo_send_ns,
                header.echo_age_periods(r.period),
                r.period_start / r.period,
            ) {
                Ok(shown) => {
                    r.too_long = 0;
                    shown
                }
                // Once (a stall, a burst) the measurement goes out as it is; a round trip
                // that stays too long stops the run.
                Err(e) => {
                    r.too_long += 1;
                    if r.too_long >= TOO_LONG_LIMIT {
                        return Err(anyhow::Error::new(e).context(format!(
                            "delay compensation, {TOO_LONG_LIMIT} states in a row"
                        )));
                    }
                    Some(pr.pass(&m))
                }
            },
            Some(pr) if r.uses == 0 => Some(pr.pass(&m)),
            Some(_) => None,
            None => (r.uses == 0).then_some(m),
        };
        r.uses += 1;
        if let Some(shown) = shown {
            self.state_out.send(&shown)?;
            if let Some(e) = &r.events {
                e.announce_state()?;
            }
            r.current = Some(shown);
        }
        Ok(())
    }

    /// The period's last send point: record the state it began with, watch the robot's
    /// silence, and move to the next period (skipping whole periods the host lost).
    fn end_of_period(&mut self, r: &mut Realtime<B>, woke: u64) -> Result<Option<Ending>> {
        if let Some(state) = r.pending.take()
            && self.rec.record(state, &self.inputs, &r.sent)?
        {
            return Ok(Some(self.finished()));
        }
        if woke.saturating_sub(r.last_state_ns) > r.timeout_ns {
            let cfg = self.cfg;
            return Ok(Some(Ending::Failed(anyhow!(
                "the robot at {} sent no valid state for {} s (`[bridge] hardware_timeout_s`; recording kept up to tick {})",
                cfg.hardware_addr,
                cfg.hardware_timeout_s,
                self.rec.last.map_or(0, |t| t + 1)
            ))));
        }
        self.stats.cycle(r.next, woke, deadline::now_ns(), r.period);
        r.period_start += r.period;
        // Woken a whole period late or more (the host stalled): go on from the current
        // period. Replaying the missed points back to back would send stale commands stamped
        // with past deadlines, and tell the predictor they went out on time.
        let late = deadline::now_ns().saturating_sub(r.period_start);
        if late >= r.period {
            let missed = late / r.period;
            r.period_start += missed * r.period;
            self.skipped_periods += missed;
        }
        r.point = 0;
        r.next = r.period_start;
        Ok(None)
    }
}
