//! The bridge, the emulated robot and the controllers as threads of one process.
#![allow(clippy::unwrap_used)]

use nodes::threads::{controllers, shell, sim_recording};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Barrier};
use transport::MemoryBus;

/// The recording without the true port work, which only a plant that integrates the robot
/// knows (through the bridge it is "not measured", NaN); the number of rows of it.
fn without_true_work(csv: &[u8]) -> (String, usize) {
    let text = String::from_utf8_lossy(csv);
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let keep: Vec<bool> = header.iter().map(|h| !h.starts_with("e_true_")).collect();
    let mut out = String::new();
    let mut rows = 0;
    for line in std::iter::once(header.join(",")).chain(lines.map(str::to_string)) {
        let kept: Vec<&str> = line
            .split(',')
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|(f, _)| f)
            .collect();
        out.push_str(&kept.join(","));
        out.push('\n');
        rows += 1;
    }
    (out, rows)
}

/// The bridge's lock-step loop, the emulated robot's over real UDP sockets on the loopback,
/// and the three controllers, as threads of this process (the controllers and the bridge
/// over the in-process transport): the bridge's recording is `launcher sim`'s, byte for
/// byte but for the true port work. The process test (`tests/bridge.rs`) shows the
/// same with iceoryx2 and five processes.
#[test]
fn bridge_emulator_and_controllers_as_threads_record_what_launcher_sim_records() {
    let dir = std::env::temp_dir().join(format!("bridge_lockstep_{}", std::process::id()));
    let (sim_out, run_out) = (dir.join("sim"), dir.join("run"));
    let (stop, robot_stop) = (
        Arc::new(AtomicBool::new(false)),
        Arc::new(AtomicBool::new(false)),
    );
    // Two free loopback ports (bound and released; the race with another process for the
    // same port in between is the only way this test could fail for the host's sake).
    let free = || {
        std::net::UdpSocket::bind("127.0.0.1:0")
            .and_then(|s| s.local_addr())
            .unwrap()
    };
    let (bridge_addr, hardware_addr) = (free(), free());
    let a = sim_recording(&shell(&sim_out, &stop, &[], 1.2).unwrap(), &sim_out).unwrap();
    let robot = {
        let s = shell(&run_out, &robot_stop, &[], 1.2).unwrap();
        let cfg = bridge::BridgeConfig {
            bridge_addr,
            hardware_addr,
            ..*s.setup.bridge()
        };
        std::thread::spawn(move || {
            let t_m_s = s.setup.t_m_s();
            let mut link = robot_emulator::robot::robot_link(&cfg, t_m_s, true).unwrap();
            let mut emu = robot_emulator::robot::robot(&s.setup);
            robot_emulator::lockstep::lockstep_loop(&s, &mut link, &mut emu).unwrap();
        })
    };
    let bus = MemoryBus::new();
    let start = Arc::new(Barrier::new(4));
    let nodes = controllers(|| shell(&run_out, &stop, &[], 1.2), &bus, &start).unwrap();
    start.wait();
    let b = shell(&run_out, &stop, &[], 1.2).unwrap();
    let cfg = bridge::BridgeConfig {
        bridge_addr,
        hardware_addr,
        ..*b.setup.bridge()
    };
    bridge_runner::run_bridge(&b, cfg, bus).unwrap();
    stop.store(true, Ordering::Relaxed);
    robot_stop.store(true, Ordering::Relaxed);
    for n in nodes {
        n.join().unwrap().unwrap();
    }
    robot.join().unwrap();
    let b = std::fs::read(run_out.join("recording.csv")).unwrap();
    let ((a, rows), (b, _)) = (without_true_work(&a), without_true_work(&b));
    assert_eq!(rows, 1201, "header and 1200 periods");
    assert!(
        a == b,
        "the recording through the wire differs from the simulation's"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
