//! The four node processes over iceoryx2, as `launcher run` starts them. Each test uses its own
//! iceoryx2 prefix, so the tests run in parallel without sharing a service.
#![allow(clippy::unwrap_used)]

mod support;
use std::time::{Duration, Instant};
use support::*;

#[test]
fn lockstep_run_records_exactly_what_the_simulation_records() {
    let _machine = beside_others();
    let (sim_out, run_out, p) = (temp_dir("sim"), temp_dir("lock"), prefix("ls"));
    let scenario = "scenarios/paper_passivity.toml";
    let s = launcher()
        .args(["sim", scenario, "--no-figures", "--out"])
        .arg(&sim_out)
        .output()
        .expect("sim");
    assert!(s.status.success(), "{}", String::from_utf8_lossy(&s.stderr));
    let mut c = launcher();
    run_args(&mut c, scenario, "lockstep", &run_out, &p);
    let r = c.output().expect("run");
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let a = std::fs::read(sim_out.join("recording.csv")).expect("sim csv");
    let b = std::fs::read(run_out.join("recording.csv")).expect("run csv");
    assert_eq!(a.len(), b.len());
    assert!(
        a == b,
        "the lock-step recording differs from the simulation's"
    );
    let a = std::fs::read(sim_out.join("recording.mcap")).expect("sim mcap");
    let b = std::fs::read(run_out.join("recording.mcap")).expect("run mcap");
    assert!(
        a == b,
        "the lock-step MCAP file differs from the simulation's"
    );
    let sa: serde_json::Value =
        serde_json::from_slice(&std::fs::read(sim_out.join("summary.json")).expect("s"))
            .expect("json");
    let sb: serde_json::Value =
        serde_json::from_slice(&std::fs::read(run_out.join("summary.json")).expect("s"))
            .expect("json");
    assert_eq!(sa["verdict"], sb["verdict"]);
    assert_eq!(sa["base_error"], sb["base_error"]);
    assert_eq!(sa["ee_error"], sb["ee_error"]);
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    assert!(live_nodes(&p).is_empty());
    let _ = std::fs::remove_dir_all(&sim_out);
    let _ = std::fs::remove_dir_all(&run_out);
}

#[test]
fn sigterm_stops_every_node_within_a_second_and_keeps_the_recording() {
    let _machine = beside_others();
    let (out, p) = (temp_dir("term"), prefix("tm"));
    let mut child = start_lockstep_run(&out, &p);
    // Let it run a little, so there is something to record.
    std::thread::sleep(Duration::from_millis(1000));
    let t0 = Instant::now();
    kill(&child, 15);
    assert!(
        wait_for(|| live_nodes(&p).is_empty(), Duration::from_secs(1)),
        "nodes alive 1 s after SIGTERM: {:?}",
        live_nodes(&p)
    );
    let stopped_in = t0.elapsed();
    let status = child.wait().expect("wait");
    assert_eq!(
        status.code(),
        Some(143),
        "an interrupted run exits 128 + SIGTERM: {status}"
    );
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).expect("summary"))
            .expect("json");
    assert_eq!(summary["verdict"], "interrupted");
    assert_eq!(summary["interrupted"]["signal"], "SIGTERM");
    let ticks = summary["ticks"].as_u64().expect("ticks");
    let rows = std::fs::read_to_string(out.join("recording.csv"))
        .expect("csv")
        .lines()
        .count() as u64;
    assert!(
        ticks > 0 && rows == ticks + 1,
        "{ticks} ticks, {rows} lines"
    );
    // The MCAP file was finished on the way out: summary, statistics and chunk index
    // present, one message per channel per recorded period.
    let mcap = std::fs::read(out.join("recording.mcap")).expect("mcap");
    let s = mcap::read::Summary::read(&mcap)
        .expect("readable")
        .expect("a summary section: the file was finished");
    let stats = s.stats.as_ref().expect("statistics");
    assert!(!s.chunk_indexes.is_empty(), "chunk index");
    assert_eq!(s.channels.len(), sim::mcap_topics().len());
    assert_eq!(
        stats.message_count,
        sim::recording_channels::messages_for(rows - 1)
    );
    for c in s.channels.values() {
        let every = sim::recording_channels::CHANNELS
            .iter()
            .find(|e| e.topic == c.topic)
            .expect("a channel of the table")
            .every;
        assert_eq!(
            stats.channel_message_counts[&c.id],
            (rows - 1).div_ceil(every)
        );
    }
    let mut streamed = 0u64;
    for m in mcap::MessageStream::new(&mcap).expect("stream") {
        m.expect("a readable message");
        streamed += 1;
    }
    assert_eq!(streamed, stats.message_count);
    eprintln!("stopped in {stopped_in:?} after {ticks} periods");
    remove_run(&out);
}

#[test]
fn a_run_killed_with_sigkill_does_not_block_the_next() {
    let _machine = beside_others();
    let (out, p) = (temp_dir("kill"), prefix("kl"));
    let mut child = start_lockstep_run(&out, &p);
    std::thread::sleep(Duration::from_millis(300));
    kill(&child, 9);
    let _ = child.wait();
    // The nodes die with their parent (PR_SET_PDEATHSIG) and leave their files behind.
    assert!(
        wait_for(|| live_nodes(&p).is_empty(), Duration::from_secs(2)),
        "orphans: {:?}",
        live_nodes(&p)
    );
    // The next run on the same prefix cleans up and runs (into the same folder, replacing
    // the killed run's files: --force).
    let mut c = launcher();
    let scenario = short_scenario("paper_continuous", 1.0, &out);
    run_args(&mut c, &scenario.to_string_lossy(), "lockstep", &out, &p);
    c.arg("--force");
    let r = c.output().expect("second run");
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    remove_run(&out);
    let _ = std::fs::remove_file(&scenario);
}

#[test]
fn realtime_smoke_run_keeps_time_and_converges() {
    let _machine = realtime_alone();
    let (out, p) = (temp_dir("rt"), prefix("rt"));
    let scenario = short_scenario("paper_continuous", 3.0, &out);
    let mut c = launcher();
    run_args(&mut c, &scenario.to_string_lossy(), "realtime", &out, &p);
    // The free-running design (the default trigger is the state: the next test).
    c.args(["--trigger", "deadline"]);
    let t0 = Instant::now();
    let r = c.output().expect("run");
    let summary = assert_ran_to_its_end(&r, &out);
    assert_eq!(
        summary["ticks"].as_u64(),
        Some(3000),
        "{}",
        summary["stopped"]
    );
    // Free-running on the wall clock: 3 s of simulated time take about 3 s (no assert on
    // jitter here: the timing report measures it).
    assert!(t0.elapsed() >= Duration::from_millis(2900));
    assert!(summary["stopped"].is_null());
    assert_eq!(summary["mode"], "realtime");
    for node in ["plant", "arm_ctrl", "base_ctrl", "passivity", "baseline"] {
        let t = &summary["timing"][node];
        assert!(t["cycles"].as_u64().is_some_and(|c| c > 0), "{node}: {t}");
        assert!(t["wake_latency"]["p99_us"].is_f64(), "{node}: {t}");
    }
    assert!(summary["timing"]["plant"]["state_to_torque_latency"]["p99_us"].is_f64());
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    remove_run(&out);
    let _ = std::fs::remove_file(&scenario);
}

#[test]
fn realtime_run_with_the_arm_and_observer_woken_by_the_state() {
    let _machine = realtime_alone();
    let (out, p) = (temp_dir("rtst"), prefix("rs"));
    let scenario = short_scenario("paper_continuous", 2.0, &out);
    let mut c = launcher();
    run_args(&mut c, &scenario.to_string_lossy(), "realtime", &out, &p);
    let r = c.args(["--trigger", "state"]).output().expect("run");
    let summary = assert_ran_to_its_end(&r, &out);
    assert_eq!(summary["ticks"].as_u64(), Some(2000));
    assert!(summary["stopped"].is_null());
    // Woken by the plant's event: the arm answered most states (no assert on how fast: the
    // timing report measures it).
    let arm = summary["timing"]["arm_ctrl"]["cycles"]
        .as_u64()
        .expect("cycles");
    assert!(arm > 1000, "{arm} arm cycles");
    assert!(summary["timing"]["plant"]["state_to_torque_latency"]["p50_us"].is_f64());
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    remove_run(&out);
    let _ = std::fs::remove_file(&scenario);
}

/// `-v` shows this project's debug lines (each node's "ready"), and only with it: the log
/// builder's own INFO filter once hid them whatever the flag said.
#[test]
fn verbose_shows_the_debug_lines_and_the_default_does_not() {
    let _machine = beside_others();
    let scenario = "scenarios/paper_passivity.toml";
    for verbose in [false, true] {
        let (out, p) = (temp_dir(&format!("verb{verbose}")), prefix("vb"));
        let mut c = launcher();
        c.env_remove("RUST_LOG");
        if verbose {
            c.arg("-v");
        }
        run_args(&mut c, scenario, "lockstep", &out, &p);
        let r = c.args(["--duration", "0.2"]).output().expect("run");
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(r.status.success(), "{err}");
        let debug_lines = err
            .lines()
            .filter(|l| l.contains("DEBUG") && l.contains("ready"))
            .count();
        if verbose {
            assert!(debug_lines >= 4, "a ready line per node: {err}");
        } else {
            assert_eq!(debug_lines, 0, "{err}");
        }
        assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
        remove_run(&out);
    }
}
