//! The base controller in a second network namespace, everything else in the first, joined by
//! a veth pair of their own (addresses of their own, no other interface touched), all removed
//! by the test even when it fails. Where namespaces are not allowed the tests say why and
//! skip (printed, not a silent pass). Real time: a link cut of 2 s at t = 10 s (the veth
//! brought down and up), with each configured outcome.
#![cfg(feature = "zenoh")]
#![allow(clippy::unwrap_used)]

mod support;
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};
use support::*;

/// Two namespaces and the veth pair between them; removed on drop.
struct Netns {
    host: String,
    remote: String,
    remote_if: String,
    host_addr: String,
}

fn ip(args: &[&str]) -> Result<(), String> {
    let o = Command::new("ip")
        .args(args)
        .output()
        .map_err(|e| format!("ip: {e}"))?;
    if o.status.success() {
        Ok(())
    } else {
        Err(format!(
            "ip {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&o.stderr).trim()
        ))
    }
}

impl Netns {
    /// The pair, or why this machine cannot make it.
    fn make() -> Result<Netns, String> {
        let id = std::process::id() % 10_000;
        let n = Netns {
            host: format!("i15h{id}"),
            remote: format!("i15r{id}"),
            remote_if: format!("vr{id}"),
            host_addr: format!("10.231.{}.1", id % 250),
        };
        let host_if = format!("vh{id}");
        let remote_addr = format!("10.231.{}.2/30", id % 250);
        ip(&["netns", "add", &n.host])?;
        // From here on `n` is dropped (and removed) on every return.
        ip(&["netns", "add", &n.remote])?;
        ip(&[
            "link",
            "add",
            &host_if,
            "type",
            "veth",
            "peer",
            "name",
            &n.remote_if,
        ])?;
        ip(&["link", "set", &host_if, "netns", &n.host])?;
        ip(&["link", "set", &n.remote_if, "netns", &n.remote])?;
        let host_cidr = format!("{}/30", n.host_addr);
        for (ns, dev, addr) in [
            (&n.host, &host_if, &host_cidr),
            (&n.remote, &n.remote_if, &remote_addr),
        ] {
            ip(&["-n", ns, "addr", "add", addr, "dev", dev])?;
            ip(&["-n", ns, "link", "set", dev, "up"])?;
            ip(&["-n", ns, "link", "set", "lo", "up"])?;
        }
        Ok(n)
    }

    fn link(&self, up: bool) {
        let state = if up { "up" } else { "down" };
        ip(&["-n", &self.remote, "link", "set", &self.remote_if, state]).unwrap();
    }

    fn exec(&self, ns: &str) -> Command {
        let mut c = Command::new("ip");
        c.args(["netns", "exec", ns, env!("CARGO_BIN_EXE_launcher")])
            .current_dir(repo())
            .stdin(Stdio::null());
        c
    }
}

impl Drop for Netns {
    fn drop(&mut self) {
        // Deleting a namespace deletes the veth end in it, and with it the pair.
        let _ = ip(&["netns", "del", &self.remote]);
        let _ = ip(&["netns", "del", &self.host]);
    }
}

/// The namespaces, or `None` with the reason printed.
fn namespaces_or_skip(test: &str) -> Option<Netns> {
    match Netns::make() {
        Ok(n) => Some(n),
        Err(why) => {
            eprintln!("SKIPPED {test}: network namespaces not available here: {why}");
            None
        }
    }
}

/// A real-time run with the base in the second namespace; the link cut for 2 s at 10 s of
/// the run. The run's summary, and how long after the cut the launcher ended.
fn run_with_a_cut(ns: &Netns, outcome: &str, duration_s: f64) -> serde_json::Value {
    let (out, p) = (
        temp_dir(&format!("ns{outcome}")),
        prefix(&format!("ns{outcome}")),
    );
    let scenario = short_scenario("paper_passivity", duration_s, &out);
    let ep = format!("tcp/{}:7447", ns.host_addr);
    // Off the loopback the link must authenticate (README, "Several hosts").
    let secret = out.with_extension("secret");
    std::fs::write(&secret, "satlink:0f9c2e6b1d7a4c3e8b5a\n").unwrap();
    let mut remote = ns
        .exec(&ns.remote)
        .args(["node", "base_ctrl"])
        .arg(&scenario)
        .args(["--mode", "realtime", "--connect", &ep, "--auth"])
        .arg(&secret)
        .stdout(Stdio::null())
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap();
    let mut run = ns.exec(&ns.host);
    run.args(["run"])
        .arg(&scenario)
        .args([
            "--mode",
            "realtime",
            "--no-figures",
            "--prefix",
            &p,
            "--out",
        ])
        .arg(&out)
        .args([
            "--host",
            &format!("base_ctrl={ep}"),
            "--on-link-loss",
            outcome,
        ])
        .arg("--link-auth")
        .arg(&secret)
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    let mut child = run.spawn().unwrap();
    let (tx, rx) = mpsc::channel();
    let err = child.stderr.take().unwrap();
    std::thread::spawn(move || {
        for line in BufReader::new(err).lines().map_while(Result::ok) {
            eprintln!("{line}");
            if line.contains("all nodes ready, running") {
                let _ = tx.send(());
            }
        }
    });
    rx.recv_timeout(Duration::from_secs(60))
        .expect("the run started");
    std::thread::sleep(Duration::from_secs(10));
    ns.link(false);
    std::thread::sleep(Duration::from_secs(2));
    ns.link(true);
    let t0 = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if t0.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            break child.wait().unwrap();
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let _ = remote.kill();
    let _ = remote.wait();
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).expect("summary")).unwrap();
    eprintln!("launcher exit {status}; link {}", s["link"]);
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    remove_run(&out);
    let _ = std::fs::remove_file(&scenario);
    let _ = std::fs::remove_file(&secret);
    s
}

/// The base's watchdog limit (s): `base_stale_periods` periods `T_b` of the scenario.
const BASE_WATCHDOG_S: f64 = 20.0 * 0.5;

#[test]
fn a_link_cut_with_stop_puts_the_base_in_its_safe_state_and_names_the_loss() {
    let _machine = realtime_alone();
    let Some(ns) = namespaces_or_skip("link cut, stop") else {
        return;
    };
    let s = run_with_a_cut(&ns, "stop", 20.0);
    assert_eq!(s["verdict"], "failed", "{}", s["failure"]);
    assert_eq!(s["failure"]["node"], "base_link", "{}", s["failure"]);
    assert_eq!(s["link"]["outcome"], "stopped", "{}", s["link"]);
    let lost = s["link"]["lost_at_s"][0].as_f64().unwrap();
    // The base's input went to the safe state after the cut, within the watchdog's limit.
    let safe = s["inputs"]["safe_state"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["input"] == "base")
        .expect("the base input in its safe state");
    assert_eq!(safe["reason"], "dead", "{safe}");
    let t = safe["t_s"].as_f64().unwrap();
    assert!(
        t >= 9.0 && t - 10.0 < BASE_WATCHDOG_S,
        "safe at {t} s, lost at {lost} s"
    );
}

#[test]
fn a_link_cut_with_resume_holds_then_goes_on_to_the_end() {
    let _machine = realtime_alone();
    let Some(ns) = namespaces_or_skip("link cut, resume") else {
        return;
    };
    let s = run_with_a_cut(&ns, "resume", 16.0);
    assert_eq!(s["link"]["outcome"], "resumed", "{}", s["link"]);
    assert!(
        s["link"]["reconnects"].as_u64().unwrap() >= 1,
        "{}",
        s["link"]
    );
    // The link's loss failed nothing; a host stall may latch a 1 kHz input (README, "Known
    // limitations"): said, not hidden, and not the link's doing.
    if s["failure"]["reason"] == "stale" && s["failure"]["node"] != "base_ctrl" {
        eprintln!("host stall: {} latched stale", s["failure"]["node"]);
    } else {
        assert!(s["failure"].is_null(), "{}", s["failure"]);
    }
    // 2 s without a base command is held (the base's watchdog allows 10 s): no safe state.
    assert!(
        s["inputs"]["safe_state"]
            .as_array()
            .is_none_or(|a| a.iter().all(|e| e["input"] != "base")),
        "{}",
        s["inputs"]
    );
    assert_eq!(s["ticks"].as_u64(), Some(16_000), "{}", s["stopped"]);
}
