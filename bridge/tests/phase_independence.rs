//! Phase independence on virtual time, exactly: the bridge's schedule (publish at 0 % of each
//! period, send at 45 %) against a robot on its own clock, at any phase, drifting, reporting in
//! either order of the contract's cycle, behind any link delay. The property that makes the
//! loop the undelayed one (the simulation's): **each command acts from the tick of the state
//! it was computed from, and that state is the robot's own at that tick**. Checked for every
//! command of a long run, with the predictor, the emulator's dynamics and the contract's echo
//! stamps; no wall clock, so no host load can blur it (the real-time acceptance is
//! `tests/bridge_phase.rs`).

#![allow(clippy::unwrap_used)]

use bridge::wire::{Header, StateMsg};
use bridge::{CommandMsg, Emulator, LinkHealth, Predictor};
use messages::PlantState;
use std::collections::{HashMap, VecDeque};

const T: u64 = 1_000_000;
/// One hop on the wire (ns), besides the added delay.
const TRANSIT: u64 = 40_000;
/// The robot's clock at power-up (its own epoch).
const EPOCH: u64 = 7_000_000_000;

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
    (model, s)
}

/// A joint-space PD towards a pose off the start: every command depends on the state it was
/// computed from, so a command acting from another tick than the one it was meant for, or a
/// published state that is not the robot's, shows.
fn controller(s: &PlantState, label: u64) -> CommandMsg {
    let target = [0.2, 0.4, -0.1, -1.0, 0.1, 0.6, 0.2];
    CommandMsg {
        arm_state_tick: label,
        base_state_tick: label,
        n_joints: 7,
        tau: messages::joint_array(&std::array::from_fn::<f64, 7, _>(|j| {
            8.0 * (target[j] - s.q[j]) - 0.5 * s.dq[j]
        })),
        base_wrench: [1.0, -0.5, 0.2, 0.05, 0.0, -0.02],
        pc_wrench: [0.0; 6],
    }
}

struct Case {
    phase: f64,
    drift_ppm: f64,
    report_first: bool,
    delay_ns: u64,
    periods: u64,
}

/// What a run showed: commands checked, those that acted from another tick than their state's
/// (or whose state was not the robot's), and the times the robot's cycle crossed the send point.
struct Outcome {
    checked: u64,
    wrong: u64,
    largest_gap_rad: f64,
}

fn run(c: &Case) -> Outcome {
    let (model, initial) = robot();
    let mut emu = Emulator::new(
        model.clone(),
        initial,
        1e-3,
        plant::SafeState::default(),
        1_000_000,
    );
    let mut pred = Predictor::new(model, 1e-3, 50);
    let t_r = T as f64 / (1.0 + c.drift_ppm * 1e-6);
    let cycle_at = |n: u64| (c.phase * T as f64 + n as f64 * t_r) as u64 + 10 * T;
    // In flight: commands to the robot (arrival, send_ns, period, command), states to the bridge.
    let mut to_robot: VecDeque<(u64, u64, u64, CommandMsg)> = VecDeque::new();
    let mut to_bridge: VecDeque<(u64, StateMsg, Header)> = VecDeque::new();
    // The robot: the command held (send_ns, bridge period), the cycle that took it.
    let mut held: Option<(u64, u64, CommandMsg)> = None;
    let mut taken_at = 0u64;
    let mut produced_by: Option<(u64, u64)> = None; // (send_ns, cycle taken) of the last step's
    let mut truth: HashMap<u64, [f64; messages::MAX_JOINTS]> = HashMap::new();
    // Tick from which each bridge period's command first acted.
    let mut acted_from: HashMap<u64, u64> = HashMap::new();
    // The bridge: the newest state and its uses; what each period's command was computed from.
    let mut newest: Option<(StateMsg, Header)> = None;
    let mut uses = 0;
    let mut computed: HashMap<u64, (u64, [f64; messages::MAX_JOINTS])> = HashMap::new();
    let mut to_send: Option<CommandMsg> = None;
    // As the arm controller: a command only from a state newer than the last one used.
    let mut last_label: Option<u64> = None;
    let mut n = 0u64; // robot cycle
    let mut out = Outcome {
        checked: 0,
        wrong: 0,
        largest_gap_rad: 0.0,
    };
    let header = |send_ns, echo_send_ns, echo_recv_ns| Header {
        send_ns,
        echo_send_ns,
        echo_recv_ns,
        ..Header::default()
    };
    for p in 20..c.periods {
        // Bridge period p: publish at p T, send at p T + 0.45 T; the robot's cycles in between.
        for (at, publish) in [(p * T, true), (p * T + 45 * T / 100, false)] {
            while cycle_at(n) < at {
                let now = cycle_at(n);
                let stamp = EPOCH + n * T;
                let mut send = |emu: &Emulator, by: Option<(u64, u64)>, at_cycle: u64| {
                    let s = emu.state();
                    truth.insert(s.tick, s.q);
                    // h: periods the echoed command acted before the period this state ends.
                    let (echo, recv) = match by {
                        Some((send_ns, taken)) => {
                            let h = at_cycle.saturating_sub(taken + u64::from(c.report_first));
                            (send_ns, stamp - h * T)
                        }
                        None => (0, 0),
                    };
                    to_bridge.push_back((now + c.delay_ns + TRANSIT, s, header(stamp, echo, recv)));
                };
                if c.report_first {
                    send(&emu, produced_by, n);
                }
                let mut newest_cmd = None;
                while to_robot.front().is_some_and(|m| m.0 <= now) {
                    newest_cmd = to_robot.pop_front();
                }
                if let Some((_, send_ns, period, cmd)) = newest_cmd {
                    held = Some((send_ns, period, cmd));
                    taken_at = n;
                }
                let before = emu.plant().tick();
                let h = emu.period(
                    held.as_ref()
                        .map(|(_, _, c)| c)
                        .filter(|_| newest_cmd.is_some()),
                );
                if h != LinkHealth::Waiting
                    && let Some((send_ns, period, _)) = held
                {
                    acted_from.entry(period).or_insert(before);
                    produced_by = Some((send_ns, taken_at));
                }
                if !c.report_first {
                    send(&emu, produced_by, n);
                }
                n += 1;
            }
            if publish {
                while to_bridge.front().is_some_and(|m| m.0 <= at) {
                    let (_, s, h) = to_bridge.pop_front().unwrap();
                    newest = Some((s, h));
                    uses = 0;
                }
                let Some((s, h)) = newest else { continue };
                if uses >= 2 {
                    continue;
                }
                uses += 1;
                let m = s.to_plant();
                let shown = if s.status == 0 {
                    pred.predict(&m, h.echo_send_ns, h.echo_age_periods(T), p)
                        .unwrap()
                } else {
                    (uses == 1).then(|| pred.pass(&m))
                };
                if let Some(shown) = shown
                    && last_label.is_none_or(|l| shown.tick > l)
                {
                    last_label = Some(shown.tick);
                    to_send = Some(controller(&shown, shown.tick));
                    computed.insert(p, (shown.tick, shown.q));
                }
            } else if let Some(cmd) = to_send.take() {
                to_robot.push_back((at + c.delay_ns + TRANSIT, at, p, cmd));
                pred.sent(at, p, cmd);
            }
        }
    }
    for (p, (label, q)) in &computed {
        let (Some(from), Some(real)) = (acted_from.get(p), truth.get(label)) else {
            continue;
        };
        out.checked += 1;
        let gap = (0..7).map(|j| (q[j] - real[j]).abs()).fold(0.0, f64::max);
        out.largest_gap_rad = out.largest_gap_rad.max(gap);
        if from != label || gap > 1e-9 {
            out.wrong += 1;
        }
    }
    out
}

#[test]
fn every_command_acts_from_the_tick_of_its_state_at_any_phase_and_order() {
    for phase in [0.05, 0.3, 0.44, 0.6, 0.9] {
        for report_first in [false, true] {
            for delay_ns in [0, 5_000_000] {
                let o = run(&Case {
                    phase,
                    drift_ppm: 0.0,
                    report_first,
                    delay_ns,
                    periods: 2000,
                });
                let case =
                    format!("phase {phase}, report first {report_first}, delay {delay_ns} ns");
                assert!(o.checked > 1900, "{case}: {} checked", o.checked);
                assert_eq!(o.wrong, 0, "{case}: gap {}", o.largest_gap_rad);
            }
        }
    }
}

#[test]
fn with_drift_only_the_crossings_of_the_send_point_cost_a_command() {
    // 50 ppm fast over 40 s of virtual time: the robot's cycle sweeps the period twice and
    // crosses the send point twice; each crossing costs at most a command or two (the bridge
    // learns of the new mapping from the next echo), every other command acts from its tick.
    for (drift, report_first) in [(50.0, false), (-50.0, false), (50.0, true)] {
        let o = run(&Case {
            phase: 0.5,
            drift_ppm: drift,
            report_first,
            delay_ns: 0,
            periods: 40_000,
        });
        eprintln!(
            "drift {drift} ppm, report first {report_first}: {} of {} commands off their tick",
            o.wrong, o.checked
        );
        assert!(o.checked > 39_000, "{drift}: {} checked", o.checked);
        assert!(
            o.wrong <= 8,
            "{drift} ppm, report first {report_first}: {} wrong",
            o.wrong
        );
    }
}
