//! Stalls (issue 10, item 4): each node of a real-time run of the paper scenario is stopped
//! with SIGSTOP for 5, 20 and 100 ms and resumed with SIGCONT, 1 to 2 s into a 4 s run.
//!
//! * Up to 20 ms the run must go on converging: no safe state, exit 0, not diverged. A run of
//!   4 s does not converge in the verdict's sense (its settle window is 5 s), so "converges"
//!   means what each loop can show in 4 s:
//!   - the arm (1 kHz; its end-effector error is down to about 2 % of its initial value at
//!     4 s): neither end-effector error larger than what `launcher sim` of the same scenario
//!     ends with by more than 1 % of its initial value (the verdict's band, `converged_ratio`):
//!     the stall left nothing the verdict could resolve. One-sided: smaller is not a failure;
//!   - the base (2 Hz: 8 updates in the run, still at about 85 % of its initial error at
//!     4 s): both base errors still below their initial values. Its 4 s value is no measure
//!     of convergence to 1 %: on this loaded VM it ends up to 5 % of its initial error away
//!     from the simulation's with or without a stall (every period a host stall skips changes
//!     what the observer accounts, and the base loop sits at its stability limit), so the
//!     table prints that gap without judging it.
//! * At 100 ms the plant's watchdog (`[watchdog] stale_periods` = 80 periods) must latch the
//!   stalled input's safe state, `summary.json` must say so (`inputs.safe_state`) and the
//!   launcher must exit non-zero. The plant stalled is the same to its inputs: the robot moved
//!   on under the held commands, which the plant integrates when it resumes, watchdog included.
//!   A latch during the plant's own stall names the host, not the node, in `failure`
//!   (`plant_stall_ms`, how late the plant woke); a stalled controller's latch does not.
//!   The base controller is the exception, by design: its command is due every `T_b` = 0.5 s
//!   and a 100 ms late update is held (`base_stale_periods` = 20 `T_b`), not latched.
//! * Every stall is centred on an update instant of the base controller (a multiple of `T_b`
//!   on the shared monotonic grid), so the base's stall does delay an update.
//! * A stalled loop skips the periods it missed, counted in its timing (`skipped_periods`).
//!
//! Prints the table node x stall -> outcome (README, "Stalls and overruns").
#![allow(clippy::unwrap_used)]

mod support;
use std::process::Stdio;
use std::time::Duration;
use support::*;

const T_B_NS: u64 = 500_000_000;
/// The base controller's phase on its grid (`launcher::node::BASE_PHASE` % of `T_m`).
const BASE_PHASE_NS: u64 = 400_000;
const STALLS_MS: [u64; 3] = [5, 20, 100];
/// (binary, node, the plant input it feeds)
const NODES: [(&str, &str, &str); 4] = [
    ("arm_node", "arm_ctrl", "arm"),
    ("base_node", "base_ctrl", "base"),
    ("passivity_node", "passivity", "passivity"),
    ("plant_node", "plant", "-"),
];

fn sleep_until(ns: u64) {
    let ts = libc::timespec {
        tv_sec: (ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (ns % 1_000_000_000) as libc::c_long,
    };
    // SAFETY: valid timespec; absolute sleep on the monotonic clock.
    unsafe {
        libc::clock_nanosleep(
            libc::CLOCK_MONOTONIC,
            libc::TIMER_ABSTIME,
            &ts,
            std::ptr::null_mut(),
        )
    };
}

/// Stops `pid` for `stall_ns` centred on the first base update at least `after_ns` from now;
/// returns how long it really was stopped (between the two signals). The stopping thread runs
/// SCHED_FIFO 90 where permitted (above the stack's loops), so the stall lasts what it says.
fn stall(pid: u32, stall_ns: u64, after_ns: u64) -> u64 {
    let p = libc::sched_param { sched_priority: 90 };
    // SAFETY: on the calling thread; a refusal leaves it on the default scheduler.
    unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &p) };
    let update = (now_ns() + after_ns).div_ceil(T_B_NS) * T_B_NS + BASE_PHASE_NS;
    sleep_until(update - stall_ns / 2);
    let stopped = now_ns();
    kill_pid(pid, libc::SIGSTOP);
    sleep_until(stopped + stall_ns);
    kill_pid(pid, libc::SIGCONT);
    now_ns() - stopped
}

struct Case {
    node: &'static str,
    stall_ms: u64,
}

struct Outcome {
    success: bool,
    stderr: String,
    summary: serde_json::Value,
    stalled_ns: u64,
}

/// The earliest safe-state latch of a run that came before its stall could have started: the
/// stall starts 2 s after "all nodes ready" and the plant's period 0 within 1 s of it, so at
/// 1 s of simulated time or later. Such a latch is not the stall's doing.
fn latched_before_the_stall(summary: &serde_json::Value) -> Option<f64> {
    summary["inputs"]["safe_state"]
        .as_array()?
        .iter()
        .filter_map(|e| e["t_s"].as_f64())
        .filter(|&t| t < 1.0)
        .reduce(f64::min)
}

/// [`run_case`] again (at most twice) when the run latched before its stall started; the
/// times of those early latches come back with the outcome, and the test prints them.
fn run_case_judged(
    c: &Case,
    scenario: &std::path::Path,
    dir: &std::path::Path,
) -> (Outcome, Vec<f64>) {
    let mut early = Vec::new();
    loop {
        let o = run_case(c, scenario, dir, early.len());
        match latched_before_the_stall(&o.summary) {
            Some(t) if early.len() < 2 => early.push(t),
            _ => return (o, early),
        }
    }
}

fn run_case(
    c: &Case,
    scenario: &std::path::Path,
    dir: &std::path::Path,
    attempt: usize,
) -> Outcome {
    let bin = NODES.iter().find(|n| n.1 == c.node).unwrap().0;
    let out = dir.join(format!("{}_{}_{attempt}", c.node, c.stall_ms));
    let p = prefix(&format!("st{}{}{attempt}", &c.node[..2], c.stall_ms));
    let mut cmd = launcher();
    run_args(&mut cmd, &scenario.to_string_lossy(), "realtime", &out, &p);
    let mut child = cmd
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The launcher says when every node is ready; the plant's period 0 follows within 1 s
    // (on the base's grid). Its stderr is read to the end by a thread.
    let (ready_tx, ready_rx) = std::sync::mpsc::channel();
    let stderr = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        use std::io::BufRead;
        let mut all = String::new();
        for line in std::io::BufReader::new(stderr)
            .lines()
            .map_while(Result::ok)
        {
            if line.contains("all nodes ready") {
                let _ = ready_tx.send(());
            }
            all.push_str(&line);
            all.push('\n');
        }
        all
    });
    assert!(
        ready_rx.recv_timeout(Duration::from_secs(40)).is_ok(),
        "{}: nodes did not start",
        c.node
    );
    let pid = node_pid(&p, bin).unwrap();
    // About 1.5 s into the run, centred on a base update.
    let stalled_ns = stall(pid, c.stall_ms * 1_000_000, 2_000_000_000);
    let status = child.wait().unwrap();
    let stderr = reader.join().unwrap();
    assert!(
        wait_for(|| live_nodes(&p).is_empty(), Duration::from_secs(2)),
        "{}: orphans",
        c.node
    );
    assert!(leftovers(&p).is_empty(), "{}: {:?}", c.node, leftovers(&p));
    Outcome {
        success: status.success(),
        stderr,
        summary: summary(&out),
        stalled_ns,
    }
}

/// The largest end-of-run excess over the simulation's errors among the position and rotation
/// errors of `which` (`ee_error` or `base_error`), in units of the initial error (raised to the
/// verdict's floors); negative if both ended below the simulation's.
fn excess(run: &serde_json::Value, sim: &serde_json::Value, which: &str) -> f64 {
    let mut worst = f64::NEG_INFINITY;
    for k in ["pos", "rot"] {
        let initial = sim[which][format!("initial_{k}")]
            .as_f64()
            .unwrap()
            .max(1e-3);
        let a = run[which][format!("final_{k}")].as_f64().unwrap();
        let b = sim[which][format!("final_{k}")].as_f64().unwrap();
        worst = worst.max((a - b) / initial);
    }
    worst
}

/// The largest end-of-run base error as a fraction of its initial value.
fn base_ratio(run: &serde_json::Value) -> f64 {
    let b = &run["base_error"];
    let r = |k: &str| {
        b[format!("final_{k}")].as_f64().unwrap() / b[format!("initial_{k}")].as_f64().unwrap()
    };
    r("pos").max(r("rot"))
}

#[test]
fn stalls_up_to_20_ms_are_ridden_out_and_100_ms_latch_the_safe_state() {
    let dir = temp_dir("stall");
    std::fs::create_dir_all(&dir).unwrap();
    let scenario = short_scenario("paper_passivity", 4.0, &dir.join("s"));
    let sim_out = dir.join("sim");
    let s = launcher()
        .args(["sim", &scenario.to_string_lossy(), "--no-figures", "--out"])
        .arg(&sim_out)
        .output()
        .unwrap();
    assert!(s.status.success(), "{}", String::from_utf8_lossy(&s.stderr));
    let sim = summary(&sim_out);
    // The verdict's band (scenario `[verdict]`): 1 % of the initial error.
    let band = 0.01;

    let mut table = Vec::new();
    let mut failures = Vec::new();
    // The three stalls of one node run side by side (about 12 % of a CPU each); the nodes one
    // after the other.
    for &(_, node, input) in &NODES {
        let outcomes: Vec<(u64, (Outcome, Vec<f64>))> = std::thread::scope(|sc| {
            let handles: Vec<_> = STALLS_MS
                .iter()
                .map(|&stall_ms| {
                    let (scenario, dir) = (&scenario, &dir);
                    sc.spawn(move || {
                        let c = Case { node, stall_ms };
                        (stall_ms, run_case_judged(&c, scenario, dir))
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        for (stall_ms, (o, early)) in outcomes {
            if !early.is_empty() {
                // Seen on this shared VM: every 1 kHz input of the plant silent for 80 periods
                // about 0.3 s into a run, before any stall (README, "Stalls and overruns").
                eprintln!(
                    "{node} {stall_ms} ms: latched before the stall at t = {early:?} s; run again"
                );
            }
            let s = &o.summary;
            let events = s["inputs"]["safe_state"]
                .as_array()
                .cloned()
                .unwrap_or_default();
            let latched: Vec<String> = events
                .iter()
                .map(|e| {
                    format!(
                        "{} {} t={:.3}s",
                        e["input"].as_str().unwrap_or("?"),
                        e["reason"].as_str().unwrap_or("?"),
                        e["t_s"].as_f64().unwrap_or(f64::NAN)
                    )
                })
                .collect();
            let (ee, base) = (excess(s, &sim, "ee_error"), excess(s, &sim, "base_error"));
            let skipped = s["timing"][node]["skipped_periods"].as_u64();
            let stalled_ms = o.stalled_ns as f64 * 1e-6;
            table.push(format!(
                "| {node} | {stall_ms} ms ({stalled_ms:.1}) | {} | {} | {} | {:+.2} % | {:+.2} % | {} |",
                if o.success { "0" } else { "non-zero" },
                if latched.is_empty() {
                    "none".to_string()
                } else {
                    latched.join(", ")
                },
                s["verdict"].as_str().unwrap_or("?"),
                ee * 100.0,
                base * 100.0,
                skipped.map_or("-".into(), |n| n.to_string()),
            ));
            let mut fail = |why: String| failures.push(format!("{node} {stall_ms} ms: {why}"));
            // The stall must have been what it says (the stopping thread is SCHED_FIFO 90).
            if o.stalled_ns > (stall_ms + 10) * 1_000_000 {
                fail(format!("the stall lasted {stalled_ms:.1} ms"));
                continue;
            }
            let latches = stall_ms == 100 && node != "base_ctrl";
            // The base's 100 ms stall delays one update by 50 ms: held, not latched; judged
            // for that, not for convergence (not asked beyond 20 ms).
            let judged = stall_ms <= 20;
            if latches {
                // The stalled node's input (the plant's: every 1 kHz input) is latched stale.
                let expect: &[&str] = if node == "plant" {
                    &["arm", "passivity"]
                } else {
                    &[input]
                };
                for want in expect {
                    if !events
                        .iter()
                        .any(|e| e["input"] == *want && e["reason"] == "stale")
                    {
                        fail(format!("no stale safe state of `{want}`: {events:?}"));
                    }
                }
                if o.success {
                    fail("the launcher exited 0 with the safe state latched".into());
                }
                if !o.stderr.contains("failed: node") || !o.stderr.contains("stale at t =") {
                    fail(format!("not said: {}", o.stderr));
                }
                // Only the plant's own stall is the host's, said with how late it woke (at
                // least the watchdog's 80 periods, or nothing would have latched).
                let stall = s["failure"]["plant_stall_ms"].as_f64();
                match (node == "plant", stall) {
                    (true, Some(ms)) if ms >= 80.0 => {
                        if !o.stderr.contains("while the plant itself stalled") {
                            fail(format!("the plant's stall not said: {}", o.stderr));
                        }
                    }
                    (false, None) => {}
                    _ => fail(format!("plant_stall_ms {stall:?} for a stall of {node}")),
                }
            } else {
                if !events.is_empty() {
                    fail(format!("safe state latched: {events:?}"));
                }
                if !o.success {
                    fail(format!("the run failed: {}", o.stderr));
                }
                if s["verdict"] == "diverged" {
                    fail("diverged".into());
                }
                if judged && ee > band {
                    fail(format!(
                        "an end-effector error {:.2} % of its initial above the simulation's \
                         (band {} %)",
                        ee * 100.0,
                        band * 100.0
                    ));
                }
                if judged && base_ratio(s) >= 1.0 {
                    fail(format!(
                        "a base error ended at {:.2} of its initial value",
                        base_ratio(s)
                    ));
                }
            }
            // Missed periods are skipped and counted, not replayed: a 1 kHz loop stopped for
            // S ms skips about S periods (the base's 0.5 s period is not missed).
            if node != "base_ctrl" && stall_ms >= 20 {
                match skipped {
                    Some(n) if n + 3 >= stall_ms => {}
                    other => fail(format!(
                        "skipped periods {other:?}, expected about {stall_ms}"
                    )),
                }
            }
        }
    }
    eprintln!(
        "| node | stall (measured ms) | exit | safe state | verdict (4 s) | end-effector error above sim (% of initial) | base error above sim (not judged) | skipped periods |"
    );
    eprintln!("|---|---|---|---|---|---|---|---|");
    for row in &table {
        eprintln!("{row}");
    }
    assert!(failures.is_empty(), "{failures:#?}");
    let _ = std::fs::remove_dir_all(&dir);
}
