//! The answers of `docs/hardware_contract.md` (section 14) that the code can show, and the
//! packet table of its lock-step example (section 12): the bridge's and the robot's ends of the
//! link on loopback, the emulator's logic as the robot, every stamp chosen by the test (a
//! lock-step side has no clock: any increasing nanosecond count will do), each packet as the
//! other side received it. The table the document shows must be the one these packets make.

#![allow(clippy::unwrap_used)]

use bridge::wire::{STATUS_SAFE, STATUS_STOPPED, STATUS_WAITING};
use bridge::{Emulator, Kind, Link, Packet, Payload, StopExchange, StopReason, WireError};
use nalgebra::{Rotation3, UnitQuaternion, Vector3};
use std::net::{SocketAddr, UdpSocket};

fn doc() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../docs/hardware_contract.md"
    ))
    .unwrap()
}

fn paper() -> scenario::Setup {
    scenario::Setup::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenarios/paper_passivity_printed.toml"
    ))
    .unwrap()
}

/// Two free loopback addresses.
fn addrs() -> (SocketAddr, SocketAddr) {
    let a = UdpSocket::bind("127.0.0.1:0").unwrap();
    let b = UdpSocket::bind("127.0.0.1:0").unwrap();
    (a.local_addr().unwrap(), b.local_addr().unwrap())
}

/// The bridge's end (it takes states) and the robot's (commands and stops).
fn links() -> (Link, Link) {
    let (bridge_addr, robot_addr) = addrs();
    let bridge = Link::bind(bridge_addr, robot_addr, Kind::State, 0, 1).unwrap();
    let robot = Link::bind(robot_addr, bridge_addr, Kind::Command, 0, 1).unwrap();
    (bridge, robot)
}

/// The next valid packet at `link`, received at `now_ns` on its side's clock.
fn next(link: &mut Link, now_ns: u64) -> Packet {
    for _ in 0..200 {
        if let Some(p) = link.recv(now_ns) {
            return p;
        }
        link.wait_readable(10_000_000);
    }
    panic!("nothing arrived on loopback in 2 s");
}

/// A command for the paper's arm (the wire refuses a joint count outside 1..=16, so the
/// default's 0 would not decode).
fn seven_joints() -> bridge::CommandMsg {
    bridge::CommandMsg {
        n_joints: 7,
        ..bridge::CommandMsg::default()
    }
}

fn emulator(setup: &scenario::Setup) -> Emulator {
    Emulator::new(
        setup.model().clone(),
        setup.initial().clone(),
        setup.t_m_s(),
        setup.watchdog().safe_state,
        setup.bridge().command_timeout_periods,
    )
}

/// A row of the document's table: who sent it, and what the header and payload say.
fn row(n: usize, from: &str, p: &Packet) -> String {
    let h = p.header;
    let (kind, what) = match p.payload {
        Payload::State(s) => {
            let mut bits = vec![];
            for (bit, name) in [
                (STATUS_SAFE, "SAFE"),
                (STATUS_WAITING, "WAITING"),
                (STATUS_STOPPED, "STOPPED"),
            ] {
                if s.status & bit != 0 {
                    bits.push(name);
                }
            }
            let status = if bits.is_empty() {
                "status 0".to_string()
            } else {
                bits.join(" \\| ")
            };
            ("state", format!("tick {}, {status}", s.tick))
        }
        Payload::Command(c) => ("command", format!("from tick {}", c.arm_state_tick)),
        Payload::Stop(s) => (
            "stop",
            format!(
                "`last_tick` {}, reason {}",
                s.last_tick,
                StopReason::from_code(s.reason).map_or("?".into(), |r| format!("{r:?}"))
            ),
        ),
    };
    format!(
        "| {n} | {from} | {kind} | {} | {} | {} | {} | {what} |",
        h.seq, h.send_ns, h.echo_send_ns, h.echo_recv_ns
    )
}

#[test]
fn the_lockstep_example_is_what_the_code_does() {
    let setup = paper();
    let (mut bridge, mut robot) = links();
    let mut emu = emulator(&setup);
    let mut rows = vec![];
    let mut log = |from: &str, p: &Packet| {
        let n = rows.len() + 1;
        rows.push(row(n, from, p));
    };

    // The robot's first state, and a repeat of it (no answer within 100 ms): a new packet, a
    // new `seq` and a new `send_ns`, the same tick. Nothing received yet: both echoes 0.
    let sent_at = 1_000_000_000;
    robot.send_stamped(Payload::State(emu.state()), sent_at, sent_at);
    robot.send_stamped(Payload::State(emu.state()), 1_100_000_000, 1_100_000_000);
    let s0 = next(&mut bridge, 5_000_100_000);
    let s0r = next(&mut bridge, 5_000_100_000);
    log("robot", &s0);
    log("robot", &s0r);
    for p in [&s0, &s0r] {
        assert_eq!((p.header.echo_send_ns, p.header.echo_recv_ns), (0, 0));
    }
    assert_eq!((s0.header.seq, s0r.header.seq), (1, 2));
    // A copy of a packet (the same `seq`) is dropped as a duplicate: a repeat must be new.
    let mut gate = bridge::Gate::new(Kind::State, robot.local_addr().unwrap());
    let mut buf = [0u8; bridge::wire::MAX_LEN];
    let n = bridge::wire::encode(&s0, &mut buf).unwrap();
    let from = robot.local_addr().unwrap();
    assert!(gate.accept(&buf[..n], from, 1).is_ok());
    assert_eq!(
        gate.accept(&buf[..n], from, 2),
        Err(WireError::Duplicate { seq: 1 })
    );

    // The bridge's command: its echo names the newest state it accepted (the repeat).
    bridge.send_stamped(
        Payload::Command(seven_joints()),
        5_000_200_000,
        5_000_200_000,
    );
    let c0 = next(&mut robot, 1_150_000_000);
    log("bridge", &c0);
    assert_eq!(c0.header.echo_send_ns, s0r.header.send_ns);
    assert_eq!(c0.header.echo_recv_ns, 5_000_100_000);
    // An answer (its echo is at least the stepped state's `send_ns`): one step, and the new
    // state at once, its `echo_recv_ns` the stamp it took the command at (h = 0).
    assert!(c0.header.echo_send_ns >= sent_at);
    let Payload::Command(c) = c0.payload else {
        unreachable!()
    };
    emu.period(Some(&c));
    robot.send_stamped(Payload::State(emu.state()), 1_150_000_000, 1_150_000_000);
    let s1 = next(&mut bridge, 5_000_300_000);
    log("robot", &s1);
    assert_eq!(s1.header.echo_send_ns, c0.header.send_ns);
    assert_eq!(s1.header.echo_recv_ns, s1.header.send_ns);

    // The run's last period: the bridge sends its command and then the stop, on one counter.
    let Payload::State(last) = s1.payload else {
        unreachable!()
    };
    bridge.send_stamped(
        Payload::Command(bridge::CommandMsg {
            n_joints: 7,
            arm_state_tick: last.tick,
            base_state_tick: last.tick,
            ..bridge::CommandMsg::default()
        }),
        5_000_400_000,
        5_000_400_000,
    );
    let mut stop = StopExchange::new(StopReason::Finished, last.tick);
    bridge.send_stamped(Payload::Stop(stop.message()), 5_000_400_100, 5_000_400_100);
    // The robot takes the command alone first, steps and reports ...
    let c1 = next(&mut robot, 1_200_000_000);
    log("bridge", &c1);
    let Payload::Command(c) = c1.payload else {
        unreachable!()
    };
    emu.period(Some(&c));
    robot.send_stamped(Payload::State(emu.state()), 1_200_000_000, 1_200_000_000);
    // ... then the stop: the safe state for good, answered at once with the stopped bit.
    let p = next(&mut robot, 1_205_300_000);
    log("bridge", &p);
    assert_eq!(
        p.header.seq,
        c1.header.seq + 1,
        "commands and stops: one counter"
    );
    let Payload::Stop(first_stop) = p.payload else {
        panic!("expected the stop: {p:?}")
    };
    assert_eq!(first_stop.last_tick, 1);
    emu.stop(&first_stop);
    robot.send_stamped(Payload::State(emu.state()), 1_205_300_000, 1_205_300_000);
    // The bridge: the stepped state (not an acknowledgement) ...
    let s2 = next(&mut bridge, 5_000_500_000);
    log("robot", &s2);
    let Payload::State(st) = s2.payload else {
        unreachable!()
    };
    assert!(!stop.state(&st));
    // ... and no acknowledgement within 5 ms: the resend says tick 2; then the acknowledgement,
    // of tick 2: one above the first stop's `last_tick`.
    bridge.send_stamped(Payload::Stop(stop.message()), 5_005_400_100, 5_005_400_100);
    let ack = next(&mut bridge, 5_005_500_000);
    log("robot", &ack);
    let Payload::State(a) = ack.payload else {
        unreachable!()
    };
    assert!(stop.state(&a));
    assert_eq!(stop.acknowledged(), Some(2));
    assert_eq!(a.status, STATUS_SAFE | STATUS_STOPPED);
    let resend = next(&mut robot, 1_206_000_000);
    log("bridge", &resend);
    let Payload::Stop(r) = resend.payload else {
        unreachable!()
    };
    assert_eq!(r.last_tick, 2);

    let doc = doc();
    let missing: Vec<&String> = rows.iter().filter(|r| !doc.contains(r.as_str())).collect();
    assert!(
        missing.is_empty(),
        "the document's lock-step table lacks these rows (the code's):\n{}",
        rows.join("\n")
    );
}

#[test]
fn the_stop_shares_the_commands_counter_at_the_robot_too() {
    // A stop whose `seq` is not above the newest command the robot accepted is refused.
    let (bridge_addr, robot_addr) = addrs();
    let mut gate = bridge::Gate::new(Kind::Command, bridge_addr);
    let packet = |seq: u64, payload: Payload| -> Vec<u8> {
        let p = Packet {
            header: bridge::wire::Header {
                magic: bridge::wire::MAGIC,
                version: bridge::wire::VERSION,
                seq,
                send_ns: 1,
                echo_send_ns: 0,
                echo_recv_ns: 0,
            },
            payload,
        };
        let mut buf = [0u8; bridge::wire::MAX_LEN];
        let n = bridge::wire::encode(&p, &mut buf).unwrap();
        buf[..n].to_vec()
    };
    let command = packet(10, Payload::Command(seven_joints()));
    let stale_stop = packet(9, Payload::Stop(bridge::StopMsg::default()));
    let stop = packet(11, Payload::Stop(bridge::StopMsg::default()));
    assert!(gate.accept(&command, bridge_addr, 1).is_ok());
    assert!(matches!(
        gate.accept(&stale_stop, bridge_addr, 2),
        Err(WireError::OutOfOrder { .. })
    ));
    assert!(gate.accept(&stop, bridge_addr, 3).is_ok());
    // From anywhere but the bridge's address: refused, whatever it carries.
    assert_eq!(
        gate.accept(
            &packet(12, Payload::Stop(bridge::StopMsg::default())),
            robot_addr,
            4
        ),
        Err(WireError::WrongSource)
    );
}

#[test]
fn the_bridge_sends_from_the_address_it_listens_on() {
    // A plain socket as the robot sees each datagram's source: the bridge's `bridge_addr`.
    let robot = UdpSocket::bind("127.0.0.1:0").unwrap();
    let (bridge_addr, _) = addrs();
    let mut bridge =
        Link::bind(bridge_addr, robot.local_addr().unwrap(), Kind::State, 0, 1).unwrap();
    bridge.send(Payload::Command(seven_joints()), 1);
    robot
        .set_read_timeout(Some(std::time::Duration::from_secs(2)))
        .unwrap();
    let mut buf = [0u8; 512];
    let (_, from) = robot.recv_from(&mut buf).unwrap();
    assert_eq!(from, bridge_addr);
}

#[test]
fn before_the_first_command_and_in_the_safe_state() {
    let setup = paper();
    let mut emu = emulator(&setup);
    // Waiting: no time passes, tick 0, status WAITING.
    for _ in 0..5 {
        emu.period(None);
    }
    assert_eq!((emu.state().tick, emu.state().status), (0, STATUS_WAITING));
    let mut tau = [0.0; messages::MAX_JOINTS];
    tau[..7].fill(1.0);
    let cmd = bridge::CommandMsg {
        n_joints: 7,
        tau,
        ..bridge::CommandMsg::default()
    };
    emu.period(Some(&cmd));
    assert_eq!((emu.state().tick, emu.state().status), (1, 0));
    // Commands stop: after `command_timeout_periods` periods without one, the safe state, and
    // the tick goes on counting every period integrated (under the damping).
    let timeout = u64::from(setup.bridge().command_timeout_periods);
    for _ in 0..timeout + 10 {
        emu.period(None);
    }
    assert_eq!(emu.state().tick, 1 + timeout + 10);
    assert_eq!(emu.state().status, STATUS_SAFE);
    assert_eq!(emu.state().t_s, emu.state().tick as f64 * setup.t_m_s());
    // A stop in the same cycle as a command: that cycle's period is the first under the safe
    // state (the command ignored), and the state that ends it carries the stopped bit.
    emu.period(Some(&cmd));
    assert_eq!(emu.state().status, 0);
    let before = emu.plant().message();
    emu.stop(&bridge::StopMsg {
        reason: StopReason::Finished.code(),
        last_tick: before.tick,
    });
    emu.period(Some(&cmd));
    let safe = setup.watchdog().safe_state;
    assert_eq!(emu.applied().tau, safe.arm_command(&before).tau);
    assert_eq!(emu.state().tick, before.tick + 1);
    assert_eq!(emu.state().status, STATUS_SAFE | STATUS_STOPPED);
}

#[test]
fn base_rpy_rad_is_roll_pitch_yaw_about_fixed_world_axes() {
    // The document's example: `base_rpy_rad = [0.1, -0.2, 0.3]` is `Rz(0.3) Ry(-0.2) Rx(0.1)`,
    // and the `base_quat` the start check expects is the one written there.
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenarios/paper_passivity_printed.toml"
    );
    let text = std::fs::read_to_string(path).unwrap().replacen(
        "[initial]\n",
        "[initial]\nbase_rpy_rad = [0.1, -0.2, 0.3]\n",
        1,
    );
    let file = scenario::ScenarioFile::parse(&text, std::path::Path::new(path)).unwrap();
    let setup = scenario::Setup::new(file, std::path::Path::new(path)).unwrap();
    let q = setup.initial().cfg.base_quat;
    let r = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.3)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), -0.2)
        * Rotation3::from_axis_angle(&Vector3::x_axis(), 0.1);
    assert!(q.angle_to(&UnitQuaternion::from_rotation_matrix(&r)) < 1e-12);
    let sent = setup.plant_unit().message().base_quat;
    let written = format!(
        "`base_quat` = [{:.6}, {:.6}, {:.6}, {:.6}]",
        sent[0], sent[1], sent[2], sent[3]
    );
    assert!(doc().contains(&written), "the document lacks {written}");
}
