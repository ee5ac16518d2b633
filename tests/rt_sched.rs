//! Real-time scheduling as the nodes got it (issue 10, item 2): by default SCHED_FIFO at
//! rate-monotonic priorities where the system permits it, one priority for all with
//! `--rt-priority`, the default scheduler with `--no-rt`; `summary.json` says what the kernel
//! reported for each loop. Where real time is not permitted, the default run must still run,
//! with one warning.
#![allow(clippy::unwrap_used)]

mod support;
use support::*;

fn run(tag: &str, extra: &[&str]) -> (serde_json::Value, String) {
    let out = temp_dir(tag);
    std::fs::create_dir_all(&out).unwrap();
    let scenario = short_scenario("paper_continuous", 1.0, &out.join("s"));
    let p = prefix(tag);
    let r = run_to_end(&scenario, "realtime", &out, &p, extra);
    let stderr = String::from_utf8_lossy(&r.stderr).into_owned();
    assert!(r.status.success(), "{tag}: {stderr}");
    assert!(leftovers(&p).is_empty(), "{tag}: {:?}", leftovers(&p));
    let s = summary(&out);
    remove_run(&out);
    (s, stderr)
}

/// (policy, priority) of each loop, as its node read it back from the kernel.
fn sched(s: &serde_json::Value, node: &str) -> (String, i64) {
    let v = &s["timing"][node]["sched"];
    (
        v["policy"].as_str().unwrap_or("?").to_string(),
        v["priority"].as_i64().unwrap_or(-1),
    )
}

const LOOPS: [&str; 5] = ["plant", "arm_ctrl", "passivity", "base_ctrl", "baseline"];

#[test]
fn loops_get_rate_monotonic_fifo_one_priority_or_none_as_asked() {
    let (rm, stderr) = run("rtrm", &[]);
    let permitted = rm["scheduling"]["max_priority"].as_i64().unwrap();
    assert_eq!(rm["scheduling"]["policy"], "rate_monotonic");
    assert!(
        rm["scheduling"]["host"]["sched_rt_runtime_us"].is_i64(),
        "{}",
        rm["scheduling"]
    );
    if permitted >= 80 {
        let p: Vec<(String, i64)> = LOOPS.iter().map(|n| sched(&rm, n)).collect();
        assert!(p.iter().all(|(pol, _)| pol == "fifo"), "{p:?}");
        let prio = |i: usize| p[i].1;
        // plant > arm > observer > base; the baseline at the arm's priority.
        assert!(
            prio(0) > prio(1) && prio(1) > prio(2) && prio(2) > prio(3),
            "{p:?}"
        );
        assert_eq!(prio(4), prio(1), "{p:?}");
        assert!(!stderr.contains("not fully permitted"), "{stderr}");
    } else {
        // Not permitted: one warning, naming what is missing, and the run went on.
        assert_eq!(stderr.matches("not fully permitted").count(), 1, "{stderr}");
        assert!(stderr.contains("SCHED_FIFO"), "{stderr}");
    }

    let (none, stderr) = run("rtno", &["--no-rt"]);
    assert_eq!(none["scheduling"]["policy"], "off");
    for n in LOOPS {
        assert_eq!(sched(&none, n).0, "other", "{n}");
    }
    assert!(!stderr.contains("not fully permitted"), "{stderr}");

    // Where this test may take the permission away (root with setpriv): the default run
    // warns once, names what is missing, and runs on the default scheduler.
    let setpriv = std::path::Path::new("/usr/bin/setpriv");
    if permitted >= 80 && setpriv.exists() {
        let out = temp_dir("rtnp");
        std::fs::create_dir_all(&out).unwrap();
        let scenario = short_scenario("paper_continuous", 1.0, &out.join("s"));
        let p = prefix("rtnp");
        let r = std::process::Command::new(setpriv)
            .arg("--bounding-set=-sys_nice,-ipc_lock")
            .arg(env!("CARGO_BIN_EXE_launcher"))
            .args(["run", &scenario.to_string_lossy(), "--mode", "realtime"])
            .args(["--no-figures", "--prefix", &p, "--out"])
            .arg(&out)
            .current_dir(repo())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&r.stderr);
        assert!(r.status.success(), "{stderr}");
        assert_eq!(stderr.matches("not fully permitted").count(), 1, "{stderr}");
        assert!(stderr.contains("without CAP_SYS_NICE"), "{stderr}");
        assert!(stderr.contains("mlockall: no CAP_IPC_LOCK"), "{stderr}");
        let s = summary(&out);
        assert_eq!(s["scheduling"]["max_priority"], 0);
        for n in LOOPS {
            assert_eq!(sched(&s, n).0, "other", "{n}");
        }
        assert!(leftovers(&p).is_empty());
        remove_run(&out);
    }

    if permitted >= 50 {
        let (u, _) = run("rtu", &["--rt-priority", "50"]);
        assert_eq!(u["scheduling"]["policy"], "uniform_50");
        for n in LOOPS {
            assert_eq!(sched(&u, n), ("fifo".to_string(), 50), "{n}");
        }
    }
}
