//! The base controller on "another host" over the Zenoh link, on the loopback (every machine
//! runs these; the two-namespace variant is README "Several hosts", not done): `launcher node
//! base_ctrl` as one process, `launcher run --host base_ctrl=...` as the other.
#![cfg(feature = "zenoh")]
#![allow(clippy::unwrap_used)]

mod support;
use std::io::{BufRead, BufReader};
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};
use support::*;

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// `launcher node base_ctrl SCENARIO --connect tcp/127.0.0.1:PORT ...`, its stdout piped.
fn remote_base(scenario: &str, mode: &str, port: u16, extra: &[&str]) -> Child {
    launcher()
        .args(["node", "base_ctrl", scenario, "--mode", mode, "--connect"])
        .arg(format!("tcp/127.0.0.1:{port}"))
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("launcher node")
}

/// Waits for the remote node to end (killed after `limit`); its `timing` line.
fn finish(mut c: Child, limit: Duration) -> (Option<serde_json::Value>, bool) {
    let t0 = Instant::now();
    while t0.elapsed() < limit {
        if let Ok(Some(_)) = c.try_wait() {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let ended = matches!(c.try_wait(), Ok(Some(_)));
    if !ended {
        let _ = c.kill();
    }
    let status = c.wait().unwrap();
    let timing = BufReader::new(c.stdout.take().unwrap())
        .lines()
        .map_while(Result::ok)
        .find_map(|l| {
            l.strip_prefix("timing ")
                .and_then(|j| serde_json::from_str(j).ok())
        });
    (timing, ended && status.success())
}

fn summary(out: &std::path::Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(out.join("summary.json")).expect("summary")).unwrap()
}

/// Lock-step with the base across the link: the recording is `launcher sim`'s, byte for byte.
/// 30 s of the scenario's 60 (60 base updates, each hand-over across the link and back, and
/// every 1 kHz state across): about 6 s here with other builds running (the full 60 s took
/// 12 s), so it stays well under 40 s on a loaded host.
#[test]
fn lockstep_with_the_base_across_the_link_records_what_sim_records() {
    let _machine = beside_others();
    let (sim_out, run_out, p) = (temp_dir("zsim"), temp_dir("zlock"), prefix("zl"));
    let scenario = "scenarios/paper_passivity.toml";
    let duration = "30";
    let port = free_port();
    let remote = remote_base(scenario, "lockstep", port, &["--duration", duration]);
    let mut c = launcher();
    run_args(&mut c, scenario, "lockstep", &run_out, &p);
    c.args(["--duration", duration, "--host"])
        .arg(format!("base_ctrl=tcp/127.0.0.1:{port}"));
    let r = c.output().expect("run");
    let (remote_timing, remote_ok) = finish(remote, Duration::from_secs(10));
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(
        remote_ok,
        "the remote node did not end cleanly on the host's goodbye"
    );
    let s = launcher()
        .args([
            "sim",
            scenario,
            "--no-figures",
            "--duration",
            duration,
            "--out",
        ])
        .arg(&sim_out)
        .output()
        .expect("sim");
    assert!(s.status.success(), "{}", String::from_utf8_lossy(&s.stderr));
    for file in ["recording.csv", "recording.mcap"] {
        let a = std::fs::read(sim_out.join(file)).expect("sim");
        let b = std::fs::read(run_out.join(file)).expect("run");
        assert!(a.len() > 10_000, "{file}: {} bytes", a.len());
        assert!(
            a == b,
            "{file}: the run across the link differs from the simulation's"
        );
    }
    // The link carried every frame, dropped none, and says so from both ends.
    let link = &summary(&run_out)["timing"]["base_link"]["link"];
    assert!(link["received"].as_u64().unwrap() >= 60, "{link}");
    assert_eq!(link["lost"], 0, "{link}");
    assert_eq!(link["dropped_garbage"], 0, "{link}");
    let remote_link = &remote_timing.expect("remote timing line")["link"];
    assert_eq!(remote_link["lost"], 0, "{remote_link}");
    // The remote's report reached the host's summary too.
    let reported = &summary(&run_out)["timing"]["base_ctrl"]["link"];
    assert_eq!(reported["received"], remote_link["received"], "{reported}");
    // 30 s at 1 kHz: every state crossed (the base's queue keeps what it needs of them).
    assert!(
        remote_link["received"].as_u64().unwrap() >= 30_000,
        "{remote_link}"
    );
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    assert!(live_nodes(&p).is_empty());
    let _ = std::fs::remove_dir_all(&sim_out);
    let _ = std::fs::remove_dir_all(&run_out);
}

/// A remote node without the credentials is refused: the run waits for a peer that never
/// joins, starts no plant and fails naming the endpoint; nothing it sent was read.
#[test]
fn a_remote_node_without_the_credentials_never_joins_the_run() {
    let _machine = beside_others();
    let (out, p) = (temp_dir("zauth"), prefix("za"));
    let secret = out.with_extension("secret");
    std::fs::write(&secret, "host:7c1e9a4f0b3d6e2a\n").unwrap();
    let scenario = "scenarios/paper_passivity.toml";
    let port = free_port();
    let intruder = remote_base(scenario, "lockstep", port, &["--duration", "2"]);
    let mut c = launcher();
    run_args(&mut c, scenario, "lockstep", &out, &p);
    c.args(["--duration", "2", "--peer-wait", "3", "--link-auth"])
        .arg(&secret)
        .arg("--host")
        .arg(format!("base_ctrl=tcp/127.0.0.1:{port}"));
    let r = c.output().expect("run");
    let (_, _) = finish(intruder, Duration::from_millis(100));
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(1), "{err}");
    assert!(err.contains("no remote node connected"), "{err}");
    assert!(
        err.contains("the Zenoh link (base_link) refused the start"),
        "{err}"
    );
    let s = summary(&out);
    assert_eq!(s["verdict"], "failed", "{s}");
    assert_eq!(s["failure"]["node"], "base_link", "{s}");
    assert!(
        s["failure"]["reason"]
            .as_str()
            .is_some_and(|r| r.contains("no remote node connected")),
        "{s}"
    );
    assert!(
        s["ticks"].as_u64().unwrap_or(0) == 0,
        "the plant never ran: {}",
        s["ticks"]
    );
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    assert!(live_nodes(&p).is_empty());
    remove_run(&out);
    let _ = std::fs::remove_file(&secret);
}

/// A wrong password is named at both ends, once, with the file to look at: the remote gives up
/// after three refusals instead of repeating Zenoh's raw handshake error every 0.5 s, and the
/// host's failure says that attempts were refused for their credentials.
#[test]
fn a_wrong_password_is_named_at_both_ends() {
    let _machine = beside_others();
    let (out, p) = (temp_dir("zpass"), prefix("zp"));
    let (host_file, remote_file) = (out.with_extension("host"), out.with_extension("remote"));
    std::fs::write(&host_file, "host:7c1e9a4f0b3d6e2a\n").unwrap();
    std::fs::write(&remote_file, "host:not-the-password\n").unwrap();
    let scenario = "scenarios/paper_passivity.toml";
    let port = free_port();
    let remote = launcher()
        .args([
            "node",
            "base_ctrl",
            scenario,
            "--mode",
            "lockstep",
            "--connect",
        ])
        .arg(format!("tcp/127.0.0.1:{port}"))
        .arg("--auth")
        .arg(&remote_file)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("launcher node");
    let mut c = launcher();
    run_args(&mut c, scenario, "lockstep", &out, &p);
    c.args(["--duration", "2", "--peer-wait", "6", "--link-auth"])
        .arg(&host_file)
        .arg("--host")
        .arg(format!("base_ctrl=tcp/127.0.0.1:{port}"));
    let r = c.output().expect("run");
    let remote = remote.wait_with_output().expect("remote ends by itself");
    let (host_err, remote_err) = (
        String::from_utf8_lossy(&r.stderr),
        String::from_utf8_lossy(&remote.stderr),
    );
    assert_eq!(r.status.code(), Some(1), "{host_err}");
    assert!(
        host_err.contains("tried to join with credentials that")
            && host_err.contains("attempts to join were refused for their credentials"),
        "{host_err}"
    );
    assert!(!remote.status.success(), "{remote_err}");
    assert!(
        remote_err.contains("refused this node's credentials 3 times")
            && remote_err.contains(&remote_file.display().to_string()),
        "{remote_err}"
    );
    assert!(
        !remote_err.contains("Received a close message"),
        "Zenoh's raw line is not repeated: {remote_err}"
    );
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    for f in [&host_file, &remote_file] {
        let _ = std::fs::remove_file(f);
    }
    remove_run(&out);
}

#[test]
fn placement_flags_that_cannot_work_are_refused_with_the_flag_named() {
    let scenario = "scenarios/paper_passivity.toml";
    for (args, needle) in [
        (
            vec!["run", scenario, "--host", "arm_ctrl=tcp/127.0.0.1:7447"],
            "only base_ctrl",
        ),
        (
            vec!["run", scenario, "--host", "base_ctrl=tcp/10.9.9.9:7447"],
            "needs --link-auth FILE",
        ),
        (
            vec![
                "run",
                scenario,
                "--host",
                "base_ctrl=tcp/127.0.0.1:7447",
                "--link-auth",
                "/no/such",
            ],
            "--link-auth /no/such: no such file",
        ),
        (
            vec![
                "node",
                "arm_ctrl",
                scenario,
                "--connect",
                "tcp/127.0.0.1:7447",
            ],
            "only base_ctrl",
        ),
        (
            vec![
                "node",
                "base_ctrl",
                scenario,
                "--connect",
                "udp/127.0.0.1:7447",
            ],
            "--connect `udp/",
        ),
        (
            vec![
                "node",
                "base_ctrl",
                scenario,
                "--connect",
                "tcp/10.9.9.9:7447",
            ],
            "needs --auth FILE",
        ),
    ] {
        let o = launcher().args(&args).output().expect("launcher");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}
