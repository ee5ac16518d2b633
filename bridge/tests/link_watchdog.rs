//! The emulator's link watchdog, in process: commands stop, and within the configured number of
//! periods the robot is under its safe state; commands resume, and it obeys them again.

#![allow(clippy::unwrap_used)]

use bridge::wire::{STATUS_SAFE, STATUS_STOPPED, STATUS_WAITING};
use bridge::{CommandMsg, Emulator, LinkHealth, StopMsg, StopReason};
use model::{Model, ModelOptions};
use plant::{RobotState, SafeState};

const TIMEOUT: u32 = 5;

/// The plant's default gains: the ones the emulator node uses.
fn safe() -> SafeState {
    SafeState::default()
}

fn emulator() -> Emulator {
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/satellite_lwr.urdf");
    let options = ModelOptions {
        ee_link: Some("lwr_ee".into()),
        ..ModelOptions::accepting(&[model::PAPER_LINK_4])
    };
    let model = Model::from_urdf_file(std::path::Path::new(urdf), &options).unwrap();
    let initial = RobotState::rest(&model);
    Emulator::new(model, initial, 1e-3, safe(), TIMEOUT)
}

#[test]
fn holds_still_until_the_first_command() {
    let mut e = emulator();
    for _ in 0..10 {
        assert_eq!(e.period(None), LinkHealth::Waiting);
    }
    assert_eq!(e.state().tick, 0);
    assert_eq!(e.state().status, STATUS_WAITING);
}

#[test]
fn stops_obeying_within_the_timeout_and_resumes_on_commands() {
    let mut e = emulator();
    let cmd = CommandMsg {
        n_joints: 7,
        tau: messages::joint_array(&[2.0, -1.0, 0.5, 1.0, 0.0, 0.3, -0.2]),
        base_wrench: [5.0, 0.0, 0.0, 0.0, 0.0, 1.0],
        ..CommandMsg::default()
    };
    for _ in 0..50 {
        assert_eq!(e.period(Some(&cmd)), LinkHealth::Alive);
        assert_eq!(e.applied(), &cmd);
    }
    assert_eq!(e.state().tick, 50);
    assert_eq!(e.state().status, 0);
    // Commands stop: the held one acts for TIMEOUT - 1 periods, then the safe state.
    for _ in 1..TIMEOUT {
        assert_eq!(e.period(None), LinkHealth::Alive);
        assert_eq!(e.applied(), &cmd);
    }
    let before = e.plant().message();
    assert_eq!(e.period(None), LinkHealth::Lost);
    let safe = safe();
    assert_eq!(e.applied().tau, safe.arm_command(&before).tau);
    assert_eq!(e.applied().base_wrench, safe.base_command(&before).f_b);
    assert_eq!(e.applied().pc_wrench, [0.0; 6]);
    assert_eq!(e.state().status, STATUS_SAFE);
    assert_eq!(e.watchdog().trips(), 1);
    // Under the damping the arm slows down.
    let speed = |s: &messages::PlantState| s.dq.iter().map(|x| x * x).sum::<f64>();
    let v0 = speed(&e.plant().message());
    for _ in 0..2000 {
        assert_eq!(e.period(None), LinkHealth::Lost);
    }
    let v1 = speed(&e.plant().message());
    assert!(v1 < 0.5 * v0, "joint speed^2 {v0} -> {v1}");
    // Commands resume.
    assert_eq!(e.period(Some(&cmd)), LinkHealth::Alive);
    assert_eq!(e.applied(), &cmd);
    assert_eq!(e.state().status, 0);
}

#[test]
fn a_stop_packet_is_obeyed_at_once_and_for_good() {
    let mut e = emulator();
    let cmd = CommandMsg {
        n_joints: 7,
        tau: messages::joint_array(&[2.0, -1.0, 0.5, 1.0, 0.0, 0.3, -0.2]),
        base_wrench: [5.0, 0.0, 0.0, 0.0, 0.0, 1.0],
        ..CommandMsg::default()
    };
    for _ in 0..20 {
        e.period(Some(&cmd));
    }
    let stop = StopMsg {
        reason: StopReason::Guard.code(),
        last_tick: 19,
    };
    e.stop(&stop);
    // The very next period applies the safe state, although a command came in it, and so do
    // all later ones (ignored commands count as silence for the watchdog).
    for _ in 0..10 {
        let before = e.plant().message();
        e.period(Some(&cmd));
        assert_eq!(e.applied().tau, safe().arm_command(&before).tau);
        assert_eq!(e.applied().base_wrench, safe().base_command(&before).f_b);
        assert_eq!(e.state().status, STATUS_SAFE | STATUS_STOPPED);
    }
    assert_eq!(e.stopped(), Some((stop, 20)));
    // A second stop keeps the first.
    e.stop(&StopMsg::default());
    assert_eq!(e.stopped().map(|(s, _)| s), Some(stop));
}

#[test]
fn a_stop_before_the_first_command_keeps_the_robot_still() {
    let mut e = emulator();
    e.stop(&StopMsg {
        reason: StopReason::Failed.code(),
        last_tick: 0,
    });
    let cmd = CommandMsg {
        n_joints: 7,
        tau: messages::joint_array(&[5.0; 7]),
        ..CommandMsg::default()
    };
    for _ in 0..10 {
        assert_eq!(e.period(Some(&cmd)), LinkHealth::Waiting);
    }
    assert_eq!(e.state().tick, 0);
    assert_eq!(e.state().status, STATUS_WAITING | STATUS_STOPPED);
    assert_eq!(e.max_abs_tau(), [0.0; 7]);
}
