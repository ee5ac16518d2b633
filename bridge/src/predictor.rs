//! Delay compensation: the state on which the controllers' next command will act, predicted
//! from the newest measurement and the commands still on their way to the robot (a Smith
//! predictor whose model is the plant's own, [`PlantUnit`]).
//!
//! Why: with the paper's arm gains the 1 kHz Cartesian PD (eq. 15) has less than one period of
//! margin for added loop delay (at the wrist `K_d T_m / I` is about 1), so a link that delays
//! state and command by 5 ms each diverges within 0.04 s when the controllers see raw
//! measurements. Rolled forward over the round trip, the measurement becomes the state the
//! next command meets, and the loop is the undelayed one again, up to the model's error and
//! the link's jitter (both measured: [`PredictionStats`]).
//!
//! Timeline. The robot applies one command per period, the newest that arrived, and reports
//! after each step the `send_ns` of that command (the header's echo stamp, `wire`). The bridge
//! keeps what it sent with the period of its own grid it was sent in. A state of tick `k` whose
//! echo names a command of bridge period `p_e`, which had acted `h` steps before the last one
//! (the header's receipt stamp, [`crate::wire::Header::echo_age_periods`]), tells that the
//! command of bridge period `p` acts from tick `k - 1 - h + (p - p_e)` on. So the robot will
//! apply, at its ticks `k, k+1, ...`, the newest command of each bridge period
//! `p_e + 1 + h, p_e + 2 + h, ...` (the previous one where a period sent nothing). The next
//! command the controllers compute goes out in bridge period `n`, so the prediction rolls
//! `n - 1 - h - p_e` steps and is labelled with the tick from which that command will act.
//! With no delay the count is 0 and the prediction is the measurement itself, bit for bit.
//!
//! Frames, units and conventions are those of `messages::PlantState` (world frame, SI).

use crate::emulator::actuate;
use crate::wire::CommandMsg;
use messages::PlantState;
use plant::PlantUnit;
use serde::Serialize;

/// Measured states compared against their predictions: a ring over the labels.
const CHECK_RING: usize = 256;

/// A check whose largest joint error exceeds this is counted as off (rad). The robot's own
/// model predicts to rounding (1e-12 rad); a command applied one period other than predicted,
/// as after the robot pauses its clock, moves a joint at 0.01 rad/s by this much.
pub const OFF_JOINT_ERROR_RAD: f64 = 1e-5;

/// Why no prediction could be made.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PredictError {
    #[error(
        "the round trip is {steps} periods, more than the predictor rolls (`[bridge] max_prediction_periods` = {max})"
    )]
    TooLong { steps: u64, max: u64 },
}

/// One command packet sent, and the bridge period it was sent in.
#[derive(Clone, Copy, Debug, Default)]
struct Sent {
    send_ns: u64,
    period: u64,
    cmd: CommandMsg,
}

/// A prediction kept until the measurement of its tick arrives.
#[derive(Clone, Copy, Debug, Default)]
struct Check {
    tick: u64,
    q: [f64; crate::wire::MAX_JOINTS],
    base_pos: [f64; 3],
    valid: bool,
}

/// How far and how well the predictor saw ahead (the `"prediction"` entry of the bridge's
/// timing report).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct PredictionStats {
    /// States published as predictions (horizon of at least one period).
    pub predicted: u64,
    /// States published as measured: no command in flight (horizon 0), or the robot not
    /// following commands (waiting or in its safe state).
    pub measured: u64,
    /// Measurements not published: their prediction named a tick already published (two
    /// states in one wake-up of a late bridge, or a round trip that shrank).
    pub skipped: u64,
    /// Predictions refused for a round trip beyond `max_prediction_periods`.
    pub too_long: u64,
    /// Horizon in periods: mean and largest over the predictions.
    pub horizon_mean_periods: f64,
    pub horizon_max_periods: u64,
    /// Predictions whose tick was later measured, and the error of those: largest joint-angle
    /// error (rad), its root mean square over joints and checks (rad), largest base-position
    /// error (m). Zero model error and no jitter give 0 to rounding.
    pub checked: u64,
    pub joint_error_max_rad: f64,
    pub joint_error_rms_rad: f64,
    pub base_pos_error_max_m: f64,
    /// Checks whose largest joint error exceeded [`OFF_JOINT_ERROR_RAD`]: how often the
    /// prediction, not just how far at worst, missed.
    pub off_checks: u64,
    #[serde(skip)]
    horizon_sum: u64,
    #[serde(skip)]
    joint_sq_sum: f64,
}

/// The predictor: its own copy of the plant, the commands sent, the pending checks.
pub struct Predictor {
    plant: PlantUnit,
    /// Ring of the commands sent, oldest first from `head`.
    sent: Vec<Sent>,
    head: usize,
    len: usize,
    max_steps: u64,
    checks: Vec<Check>,
    stats: PredictionStats,
    /// The newest tick published.
    last_label: Option<u64>,
    t_m: f64,
}

impl Predictor {
    /// A predictor with the robot's `model`, period `t_m` (s), rolling at most `max_steps`
    /// periods. Allocates here, never afterwards.
    pub fn new(model: model::Model, t_m: f64, max_steps: u64) -> Self {
        let initial = plant::RobotState::rest(&model);
        // Every send point of every period of the longest round trip, with room to spare.
        let cap = (max_steps as usize + 4) * crate::SEND_PHASES.len() + 16;
        Self {
            plant: PlantUnit::new(model, initial, t_m, true),
            sent: vec![Sent::default(); cap],
            head: 0,
            len: 0,
            max_steps,
            checks: vec![Check::default(); CHECK_RING],
            stats: PredictionStats::default(),
            last_label: None,
            t_m,
        }
    }

    /// A command packet stamped `send_ns` went out in bridge period `period`.
    pub fn sent(&mut self, send_ns: u64, period: u64, cmd: CommandMsg) {
        let cap = self.sent.len();
        let slot = (self.head + self.len) % cap;
        self.sent[slot] = Sent {
            send_ns,
            period,
            cmd,
        };
        if self.len == cap {
            self.head = (self.head + 1) % cap;
        } else {
            self.len += 1;
        }
    }

    fn at(&self, i: usize) -> &Sent {
        &self.sent[(self.head + i) % self.sent.len()]
    }

    /// A measurement published as it is, the robot not following commands (waiting, or in
    /// its safe state): only its tick moves on past the last label, if it must.
    pub fn pass(&mut self, measured: &PlantState) -> PlantState {
        self.check(measured);
        self.stats.measured += 1;
        let tick = self.next_label(measured.tick);
        // Before the first prediction (the robot waiting for its first command, frozen at
        // tick 0) the labels stay the robot's own.
        if self.last_label.is_some() {
            self.last_label = Some(tick);
        }
        PlantState {
            tick,
            t_s: tick as f64 * self.t_m,
            ..*measured
        }
    }

    /// The smallest label at or after `tick` that is newer than every label published.
    fn next_label(&self, tick: u64) -> u64 {
        self.last_label.map_or(tick, |l| tick.max(l + 1))
    }

    /// The state from which the command of bridge period `next_period` will act, given the
    /// newest `measured` state, the echo stamp of the command that acted last (`echo_send_ns`,
    /// 0 before the first) and how many periods it had acted before that last step
    /// (`held_periods`, [`crate::wire::Header::echo_age_periods`]).
    ///
    /// `None` when a state for that tick was already published: the controllers' channels take
    /// a message only when its tick is newer than the last, and their command for that tick is
    /// already on its way. (Forcing the label on instead would leave every later prediction
    /// ahead of the tick its command meets.)
    pub fn predict(
        &mut self,
        measured: &PlantState,
        echo_send_ns: u64,
        held_periods: u64,
        next_period: u64,
    ) -> Result<Option<PlantState>, PredictError> {
        self.check(measured);
        // Newest first: the echoed command is normally a round trip's worth of packets back.
        let found = (0..self.len)
            .rev()
            .find(|&i| self.at(i).send_ns == echo_send_ns);
        if found.is_none() && echo_send_ns != 0 && self.len > 0 && echo_send_ns < self.at(0).send_ns
        {
            // Older than anything kept: the ring went round within one round trip.
            self.stats.too_long += 1;
            return Err(PredictError::TooLong {
                steps: next_period.saturating_sub(self.at(0).period),
                max: self.max_steps,
            });
        }
        // The command that acted last, the next one to look at, and the first period rolled.
        let (mut held, mut j, first, known) = match found {
            Some(e) => {
                // It began to act `held_periods` steps before the last: the command of each
                // later bridge period acts one step after the one before it.
                let s = *self.at(e);
                let first = s.period + 1 + held_periods;
                (s.cmd, e + 1, first, next_period.saturating_sub(first))
            }
            None if self.len > 0 => (self.at(self.len - 1).cmd, self.len, 0, 0),
            None => (CommandMsg::default(), 0, 0, 0),
        };
        let k = measured.tick;
        let (label, steps) = (k + known, known);
        if steps > self.max_steps {
            self.stats.too_long += 1;
            return Err(PredictError::TooLong {
                steps,
                max: self.max_steps,
            });
        }
        if self.last_label.is_some_and(|l| label <= l) {
            self.stats.skipped += 1;
            return Ok(None);
        }
        self.last_label = Some(label);
        if steps == 0 {
            self.stats.measured += 1;
            return Ok(Some(*measured));
        }
        self.plant.reset_to(measured);
        for m in first..first + steps {
            while j < self.len && self.at(j).period <= m {
                held = self.at(j).cmd;
                j += 1;
            }
            actuate(&mut self.plant, &held);
            self.plant.step();
        }
        let p = self.plant.message();
        let s = &mut self.stats;
        s.predicted += 1;
        s.horizon_sum += steps;
        s.horizon_max_periods = s.horizon_max_periods.max(steps);
        s.horizon_mean_periods = s.horizon_sum as f64 / s.predicted as f64;
        self.checks[p.tick as usize % CHECK_RING] = Check {
            tick: p.tick,
            q: p.q,
            base_pos: p.base_pos,
            valid: true,
        };
        Ok(Some(PlantState {
            stamp_ns: measured.stamp_ns,
            ..p
        }))
    }

    /// Compares `measured` with the prediction of its tick, if one was made.
    fn check(&mut self, measured: &PlantState) {
        let c = &mut self.checks[measured.tick as usize % CHECK_RING];
        if !(c.valid && c.tick == measured.tick) {
            return;
        }
        c.valid = false;
        let s = &mut self.stats;
        s.checked += 1;
        let mut worst = 0.0_f64;
        let nj = measured.joints();
        for (a, b) in c.q[..nj].iter().zip(measured.joint_q()) {
            let d = (a - b).abs();
            worst = worst.max(d);
            s.joint_sq_sum += d * d;
        }
        s.joint_error_max_rad = s.joint_error_max_rad.max(worst);
        if worst > OFF_JOINT_ERROR_RAD {
            s.off_checks += 1;
        }
        s.joint_error_rms_rad = (s.joint_sq_sum / (nj.max(1) as u64 * s.checked) as f64).sqrt();
        let d = (0..3)
            .map(|i| (c.base_pos[i] - measured.base_pos[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        s.base_pos_error_max_m = s.base_pos_error_max_m.max(d);
    }

    pub fn stats(&self) -> &PredictionStats {
        &self.stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Emulator;
    use std::collections::VecDeque;

    fn robot() -> (model::Model, plant::RobotState) {
        let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/satellite_lwr.urdf");
        let model = model::Model::from_urdf_file(
            urdf,
            &model::ModelOptions::accepting(&[model::PAPER_LINK_4]),
        )
        .unwrap();
        let mut s = plant::RobotState::rest(&model);
        s.cfg
            .q
            .copy_from_slice(&[0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0]);
        s.nu[2] = 0.01;
        s.nu[4] = -0.02;
        s.nu[9] = 0.3;
        (model, s)
    }

    /// A command of period `m` that differs from period to period.
    fn command(m: u64) -> CommandMsg {
        let t = m as f64 * 1e-3;
        CommandMsg {
            arm_state_tick: m,
            base_state_tick: m,
            n_joints: 7,
            tau: std::array::from_fn(|j| {
                if j < 7 {
                    (t * (j + 1) as f64).sin()
                } else {
                    0.0
                }
            }),
            base_wrench: std::array::from_fn(|i| 5.0 * (t + i as f64).cos()),
            pc_wrench: std::array::from_fn(|i| if i == 1 { -2.0 * t } else { 0.0 }),
        }
    }

    /// Runs a robot behind a link that delays commands by `down` and states by `up` periods,
    /// with one command per bridge period (but every seventh) sent after the state of that
    /// period arrived, and
    /// returns the predictor after `periods` periods, with the largest gap between each
    /// prediction and the robot's state at the tick it names.
    fn run(down: usize, up: usize, periods: u64) -> (Predictor, f64) {
        run_with(down, up, periods, 1.0)
    }

    /// [`run`] with the robot's arm links `mass_scale` times as heavy as the predictor thinks.
    fn run_with(down: usize, up: usize, periods: u64, mass_scale: f64) -> (Predictor, f64) {
        let (model, initial) = robot();
        let mut real = model.clone();
        for b in real.bodies.iter_mut().skip(1) {
            b.inertia.scale(mass_scale);
        }
        let mut emu = Emulator::new(real, initial, 1e-3, plant::SafeState::default(), 1000);
        let mut pred = Predictor::new(model, 1e-3, 64);
        // A command sent in period n acts from the robot's period n + 1 + down on.
        let mut to_robot: VecDeque<Option<(u64, CommandMsg)>> = vec![None; down + 1].into();
        let mut to_bridge: VecDeque<Option<(PlantState, u64, u64, u32)>> = vec![None; up].into();
        let mut truth = std::collections::HashMap::new();
        let (mut echo, mut echo_at) = (0, 0);
        let mut worst: f64 = 0.0;
        for n in 0..periods {
            // The robot's period: the newest command that arrived, one step, its state out.
            let arrived = to_robot.pop_front().flatten();
            if let Some((stamp, _)) = arrived {
                (echo, echo_at) = (stamp, n);
            }
            emu.period(arrived.as_ref().map(|(_, c)| c));
            let status = emu.state().status;
            let s = emu.state().to_plant();
            truth.insert(s.tick, s);
            to_bridge.push_back(Some((s, echo, n - echo_at, status)));
            // The bridge's period: the state that arrived, predicted (passed while the robot
            // waits for its first command); then this period's send.
            if let Some((m, e, held, status)) = to_bridge.pop_front().flatten() {
                let p = if status == 0 {
                    pred.predict(&m, e, held, n).unwrap().unwrap()
                } else {
                    pred.pass(&m)
                };
                if let Some(t) = truth.get(&p.tick) {
                    worst = worst.max((0..7).map(|j| (t.q[j] - p.q[j]).abs()).fold(0.0, f64::max));
                }
            }
            // Every seventh period sends nothing (a controller that missed its period): the
            // robot holds the last command, as the predictor must know.
            let stamp = 1000 + n;
            if n % 7 == 3 {
                to_robot.push_back(None);
            } else {
                pred.sent(stamp, n, command(n));
                to_robot.push_back(Some((stamp, command(n))));
            }
        }
        (pred, worst)
    }

    #[test]
    fn without_delay_the_measurement_passes_unchanged() {
        let (pred, worst) = run(0, 0, 200);
        assert_eq!(pred.stats().predicted, 0);
        assert_eq!(worst, 0.0);
    }

    #[test]
    fn a_perfect_model_predicts_the_robot_exactly_over_the_round_trip() {
        for (down, up) in [(5, 5), (2, 7), (10, 0), (0, 10)] {
            let (pred, worst) = run(down, up, 400);
            let s = pred.stats();
            assert!(s.predicted > 300, "{s:?}");
            assert_eq!(s.horizon_max_periods, (down + up) as u64, "{down}/{up}");
            // Same model, same integrator, same commands in the same order: equal to rounding.
            assert!(s.checked > 300, "{s:?}");
            assert!(s.joint_error_max_rad < 1e-12, "{down}/{up}: {s:?}");
            assert_eq!(s.off_checks, 0, "{down}/{up}: {s:?}");
            assert!(worst < 1e-12, "{down}/{up}: {worst}");
        }
    }

    #[test]
    fn a_wrong_model_shows_in_the_prediction_error() {
        // The robot's arm 20 % heavier than the predictor's model: the checks must see it.
        let (exact, _) = run_with(5, 5, 400, 1.0);
        let (wrong, _) = run_with(5, 5, 400, 1.2);
        let (e, w) = (exact.stats(), wrong.stats());
        assert!(e.joint_error_max_rad < 1e-12, "{e:?}");
        assert!(w.joint_error_max_rad > 1e-6, "{w:?}");
        assert!(w.off_checks > 0, "{w:?}");
        assert!(w.joint_error_rms_rad > 0.0 && w.joint_error_rms_rad <= w.joint_error_max_rad);
    }

    #[test]
    fn a_tick_already_published_is_not_published_again() {
        let (model, initial) = robot();
        let mut pred = Predictor::new(model.clone(), 1e-3, 64);
        let emu = Emulator::new(model, initial, 1e-3, plant::SafeState::default(), 10);
        let mut m = emu.state().to_plant();
        for n in 0..30 {
            pred.sent(1000 + n, n, command(n));
        }
        // Round trip 10; then the next measurement with an echo newer by more than one
        // period (the link caught up): its tick is covered, nothing new to publish.
        m.tick = 100;
        let a = pred.predict(&m, 1019, 0, 30).unwrap().unwrap();
        assert_eq!(a.tick, 110);
        m.tick = 101;
        assert_eq!(pred.predict(&m, 1028, 0, 30).unwrap(), None);
        assert_eq!(pred.stats().skipped, 1);
        // The command of period 20 held two periods before the last step: 8 periods ahead.
        m.tick = 103;
        let b = pred.predict(&m, 1020, 2, 31).unwrap().unwrap();
        assert_eq!(b.tick, 111);
        assert!(b.q != m.q);
        // A passed measurement (robot in its safe state) keeps to the order: its label moves on.
        m.tick = 50;
        let c = pred.pass(&m);
        assert_eq!((c.tick, c.q), (112, m.q));
        assert!((c.t_s - 0.112).abs() < 1e-12);
    }

    #[test]
    fn a_round_trip_beyond_the_limit_is_an_error() {
        let (model, initial) = robot();
        let mut pred = Predictor::new(model, 1e-3, 8);
        let mut m = Emulator::new(
            pred.plant.model().clone(),
            initial,
            1e-3,
            plant::SafeState::default(),
            10,
        )
        .state()
        .to_plant();
        m.tick = 3;
        for n in 0..20 {
            pred.sent(1000 + n, n, command(n));
        }
        assert_eq!(
            pred.predict(&m, 1001, 0, 20),
            Err(PredictError::TooLong { steps: 18, max: 8 })
        );
        assert!(pred.predict(&m, 1015, 0, 20).unwrap().is_some());
    }
}
