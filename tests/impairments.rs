//! What delays, losses and outages do, asked of the real processes: lock-step runs of the paper
//! scenario with impaired channels (deterministic: every draw is a hash of the seed and the
//! message), and one real-time smoke run.
//!
//! The delays are put on every link of the base controller (`--impair base:...`: its state,
//! arm and PC inputs and its commands to the plant and to the observer), as when the base
//! controller runs on the satellite's bus computer and the arm and observer beside the arm.
#![allow(clippy::unwrap_used)]

mod support;
use support::*;

/// A lock-step run of `paper_passivity` (the PC that converges, "Energy budget") or of
/// `paper_passivity_printed` with the PC off, with every base link delayed by `delay_s` and losing 1 %
/// of its messages.
fn base_links(tag: &str, pc: bool, delay_s: f64) -> serde_json::Value {
    let out = temp_dir(tag);
    std::fs::create_dir_all(&out).unwrap();
    let name = if pc {
        "paper_passivity"
    } else {
        "paper_passivity_printed"
    };
    let scenario = edited_scenario(name, &out.join("s.toml"), |t| {
        if pc {
            t
        } else {
            t.replace("enabled = true", "enabled = false")
        }
    });
    let impair = format!("base:delay_s={delay_s},drop_probability=0.01");
    let p = prefix(tag);
    let r = run_to_end(&scenario, "lockstep", &out, &p, &["--impair", &impair]);
    assert!(
        r.status.success(),
        "{tag}: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    let s = summary(&out);
    remove_run(&out);
    s
}

fn settled_ratio(s: &serde_json::Value) -> (f64, f64) {
    let b = &s["base_error"];
    let r = |k: &str, i: &str| b[k].as_f64().unwrap() / b[i].as_f64().unwrap();
    (
        r("settled_pos", "initial_pos"),
        r("settled_rot", "initial_rot"),
    )
}

#[test]
fn with_the_pc_base_link_delays_of_0_10_and_50_ms_and_1_percent_losses_converge() {
    let _machine = beside_others();
    let runs: Vec<_> = [0.0, 0.010, 0.050]
        .into_iter()
        .enumerate()
        .map(|(i, d)| std::thread::spawn(move || (d, base_links(&format!("pc{i}"), true, d))))
        .collect();
    for h in runs {
        let (d, s) = h.join().unwrap();
        eprintln!(
            "PC on, base links {d} s: {} {:?}",
            s["verdict"],
            settled_ratio(&s)
        );
        assert_eq!(s["verdict"], "converged", "delay {d} s: {s}");
        // The losses happened: the base controller lost some of its 60 000 state messages.
        let lost = s["timing"]["base_ctrl"]["channels"]["state_to_base"]["lost"]
            .as_u64()
            .unwrap();
        assert!((300..=900).contains(&lost), "{lost} of 60 000 lost");
        assert!(s["inputs"]["safe_state"].as_array().unwrap().is_empty());
    }
}

/// At 100 ms on every base link the PC with its budget and its damping limit converges (up to
/// 120 ms, bounded from 130 ms on, `sim/tests/delay_margin.rs`); without the PC the same delay
/// diverges.
#[test]
fn at_100_ms_the_limited_pc_with_its_budget_converges_and_without_it_the_loop_diverges() {
    let _machine = beside_others();
    let with = std::thread::spawn(|| base_links("pc100", true, 0.100));
    let without = base_links("nopc100", false, 0.100);
    let with = with.join().unwrap();
    eprintln!(
        "PC on, 100 ms: {} {:?}",
        with["verdict"],
        settled_ratio(&with)
    );
    eprintln!(
        "PC off, 100 ms: {} stopped {}",
        without["verdict"], without["stopped"]
    );
    assert_eq!(with["verdict"], "converged", "{with}");
    assert_eq!(without["verdict"], "diverged", "{without}");
}

#[test]
fn an_outage_of_the_arm_commands_puts_the_arm_in_its_safe_state() {
    let _machine = beside_others();
    let out = temp_dir("outage");
    std::fs::create_dir_all(&out).unwrap();
    let scenario = short_scenario("paper_passivity_printed", 2.0, &out.join("s"));
    let p = prefix("og");
    let r = run_to_end(
        &scenario,
        "lockstep",
        &out,
        &p,
        &[
            "--impair",
            "arm_to_plant:outage_start_s=1.0,outage_duration_s=0.2",
        ],
    );
    // A latched safe state fails the run (README, "Verdict"): exit 1, the input named.
    assert_eq!(
        r.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let s = summary(&out);
    assert_eq!(s["verdict"], "failed", "{s}");
    assert_eq!(s["failure"]["node"], "arm_ctrl");
    assert_eq!(s["failure"]["reason"], "stale");
    assert_eq!(s["failure"]["t_s"], 1.08);
    let events = s["inputs"]["safe_state"].as_array().unwrap();
    assert_eq!(events.len(), 1, "{events:?}");
    let e = &events[0];
    assert_eq!(e["input"], "arm");
    assert_eq!(e["reason"], "stale");
    // The last message before the outage was sent in period 999; stale after 80 periods
    // without news: the safe state acts from period 1080.
    assert_eq!(e["tick"], 1080);
    assert_eq!(
        s["inputs"]["channels"]["arm_to_plant"]["in_outage"].as_u64(),
        Some(200)
    );
    // The recording marks it: the held arm command ages through the outage, and the safe
    // state is set from then on.
    let csv = std::fs::read_to_string(out.join("recording.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (age, mask) = (col("arm_cmd_age_ticks"), col("safe_state_mask"));
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows[1079][mask], "0");
    assert_eq!(rows[1080][mask], "1");
    assert_eq!(rows[1079][age], "80");
    assert_eq!(rows.last().unwrap()[mask], "1", "latched");
    remove_run(&out);
}

#[test]
fn realtime_run_with_impaired_base_links_delays_and_drops_on_wall_time() {
    let _machine = realtime_alone();
    let out = temp_dir("rtimp");
    std::fs::create_dir_all(&out).unwrap();
    let scenario = short_scenario("paper_passivity_printed", 3.0, &out.join("s"));
    let p = prefix("ri");
    let r = run_to_end(
        &scenario,
        "realtime",
        &out,
        &p,
        &[
            "--impair",
            "base:delay_s=0.05,jitter_s=0.005",
            "--impair",
            "pc_to_plant:delay_s=0.002,drop_probability=0.02",
        ],
    );
    let s = assert_ran_to_its_end(&r, &out);
    assert!(s["stopped"].is_null(), "{s}");
    // The plant takes every PC command off the transport; 2 % of them are lost. (How many
    // the observer publishes depends on how often it found a fresh state in time: wall time,
    // so only the loss ratio is asserted.)
    let ch = &s["inputs"]["channels"]["pc_to_plant"];
    let (sent, lost) = (ch["sent"].as_u64().unwrap(), ch["lost"].as_u64().unwrap());
    let ratio = lost as f64 / sent as f64;
    assert!(sent > 1000 && (0.005..0.05).contains(&ratio), "{ch}");
    // The plant holds base commands 50 ms old once they flow.
    let csv = std::fs::read_to_string(out.join("recording.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let age = header
        .iter()
        .position(|h| *h == "base_cmd_age_ticks")
        .unwrap();
    let ages: Vec<i64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(age).unwrap().parse().unwrap())
        .filter(|&a| a >= 0)
        .collect();
    assert!(!ages.is_empty());
    // Ages count the plant's periods; a plant that fell behind the wall clock and catches up
    // counts fewer than 50 in 50 ms, so most, not all, are asserted.
    let old_enough = ages.iter().filter(|&&a| a >= 50).count();
    assert!(
        old_enough * 10 >= ages.len() * 9,
        "{old_enough} of {}",
        ages.len()
    );
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    remove_run(&out);
}

/// Impaired channels keep the lock-step processes and the simulation identical: every draw
/// is a hash of (seed, channel, message), not a random stream consumed in some order.
#[test]
fn impaired_lockstep_run_records_exactly_what_the_impaired_simulation_records() {
    let _machine = beside_others();
    let (sim_out, run_out, p) = (temp_dir("isim"), temp_dir("ilock"), prefix("il"));
    std::fs::create_dir_all(&run_out).unwrap();
    let scenario = short_scenario("paper_passivity_printed", 10.0, &run_out.join("s"));
    let impair = [
        "--impair",
        "base:delay_s=0.05,jitter_s=0.01,drop_probability=0.05",
        "--impair",
        "pc_to_plant:delay_s=0.001,drop_probability=0.02",
        "--impair",
        "state_to_arm:outage_start_s=2.0,outage_duration_s=0.005",
    ];
    let s = launcher()
        .arg("sim")
        .arg(&scenario)
        .args(["--no-figures", "--out"])
        .arg(&sim_out)
        .args(impair)
        .output()
        .unwrap();
    assert!(s.status.success(), "{}", String::from_utf8_lossy(&s.stderr));
    let r = run_to_end(&scenario, "lockstep", &run_out, &p, &impair);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let a = std::fs::read(sim_out.join("recording.csv")).unwrap();
    let b = std::fs::read(run_out.join("recording.csv")).unwrap();
    assert!(
        a == b,
        "the impaired lock-step recording differs from the simulation's"
    );
    let (sa, sb) = (summary(&sim_out), summary(&run_out));
    // The channels the plant reads did the same in both (the other nodes report theirs in
    // their timing lines).
    for ch in ["arm_to_plant", "base_to_plant", "pc_to_plant"] {
        assert_eq!(
            sa["inputs"]["channels"][ch], sb["inputs"]["channels"][ch],
            "{ch}"
        );
    }
    assert!(
        sa["inputs"]["channels"]["pc_to_plant"]["lost"]
            .as_u64()
            .unwrap()
            > 100
    );
    let _ = std::fs::remove_dir_all(&sim_out);
    let _ = std::fs::remove_dir_all(&run_out);
}
