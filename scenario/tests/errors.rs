//! Broken scenarios are refused with the file, the key and what was expected.

use scenario::Setup;
use std::path::PathBuf;

fn paper() -> (PathBuf, String) {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper_passivity_printed.toml");
    let text = std::fs::read_to_string(&path).expect("read");
    (path, text)
}

/// The paper scenario with `from` replaced by `to`, written next to the original (so that the
/// robot path still resolves), loaded, and the error message returned.
fn error_of(from: &str, to: &str) -> String {
    let (path, text) = paper();
    assert!(
        text.contains(from),
        "test is stale: `{from}` not in the scenario"
    );
    let broken = text.replacen(from, to, 1);
    let dir = path.parent().expect("dir");
    // Unique within the process: the tests run side by side in it.
    static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let name = format!(
        ".broken-{}-{}-{}.toml",
        std::process::id(),
        from.len() * 31 + to.len(),
        NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
    );
    let p = dir.join(name);
    std::fs::write(&p, broken).expect("write");
    let r = Setup::load(&p);
    let _ = std::fs::remove_file(&p);
    match r {
        Ok(_) => panic!("`{from}` -> `{to}` was accepted"),
        Err(e) => {
            let msg = e.to_string();
            assert!(msg.contains(".broken-"), "message names the file: {msg}");
            msg
        }
    }
}

#[test]
fn the_paper_scenarios_load() {
    for name in [
        "paper_continuous",
        "paper_multirate",
        "paper_passivity_printed",
    ] {
        let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../scenarios/{name}.toml"));
        let s = Setup::load(&p).expect("loads");
        assert_eq!(s.ticks(), 60_000);
    }
}

#[test]
fn table_of_broken_scenarios() {
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "t_b_s = 0.5",
            "t_b_s = 0.5005",
            &["t_b_s", "integer multiple"],
        ),
        ("t_b_s = 0.5", "t_b_s = 0.0", &["t_b_s", "positive"]),
        ("t_m_s = 0.001", "t_m_s = -0.001", &["t_m_s"]),
        ("duration_s = 60.0", "duration_s = nan", &["duration_s"]),
        (
            "kp = [500.0",
            "kp = [-500.0",
            &["base.kp[0]", "non-negative"],
        ),
        (
            "damping_ratio = 1.0",
            "kd = [300.0, 300.0, 300.0, 30.0, inf, 30.0]",
            &["arm.kd[4]", "finite"],
        ),
        (
            "damping_ratio = 1.0",
            "damping_ratio = -1.0",
            &["arm.damping_ratio", "positive"],
        ),
        (
            "damping_ratio = 1.0",
            "damping_ratio = 1.0\nkd = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]",
            &["arm.damping_ratio", "not both"],
        ),
        ("damping_ratio = 1.0", "", &["arm.kd", "missing"]),
        (
            "kp = [200.0, 200.0, 200.0, 10.0, 10.0, 10.0]",
            "kp = [300.0, 300.0]",
            &["kp"],
        ),
        (
            "ee_link = \"lwr_ee\"",
            "ee_link = \"tool\"",
            &["robot", "`tool`"],
        ),
        (
            "robot = \"../robots/satellite_lwr.urdf\"",
            "robot = \"missing.urdf\"",
            &["robot", "missing.urdf"],
        ),
        ("[verdict]", "[verdict]\nbogus_key = 1", &["bogus_key"]),
        (
            "accept_nonphysical_inertia = [\"lwr_link_4\"]",
            "",
            &[
                "lwr_link_4",
                "triangle inequality",
                "accept_nonphysical_inertia",
            ],
        ),
        (
            "name = \"paper_passivity_printed\"",
            "name = \"paper_passivity_printed\"\nspeed = 3",
            &["speed"],
        ),
        (
            "v_min_linear = 1e-3",
            "v_min_linear = 0.0",
            &["passivity.v_min_linear"],
        ),
        (
            "f_max_linear = inf",
            "f_max_linear = -1.0",
            &["passivity.f_max_linear"],
        ),
        (
            "beta_limit = inf",
            "beta_limit = 1.5",
            &["passivity.beta_limit", "above 0 and below 1", "1.5"],
        ),
        (
            "beta_limit = inf",
            "beta_limit = 0.0",
            &["passivity.beta_limit", "or inf for no limit"],
        ),
        ("beta_limit = inf", "beta_limit = \"none\"", &["beta_limit"]),
        (
            "application = \"fast_rate\"",
            "application = \"medium_rate\"",
            &["medium_rate"],
        ),
        ("every = 1", "every = 0", &["record.every"]),
        (
            "mcap_mantissa_bits = 28",
            "mcap_mantissa_bits = 53",
            &["record.mcap_mantissa_bits", "1 to 52"],
        ),
        (
            "mcap_mantissa_bits = 28",
            "mcap_mantissa_bits = 0",
            &["record.mcap_mantissa_bits"],
        ),
        (
            "mcap_mantissa_bits = 28",
            "mcap_mantissa_bits = -1",
            &["mcap_mantissa_bits"],
        ),
        (
            "base_rot_error_rad = [0.1, -0.05, 0.05]",
            "base_rot_error_rad = [3.2, 0.0, 0.0]",
            &["initial.base_rot_error_rad", "pi"],
        ),
        (
            "seed = 1\n",
            "seed = 1\nbase_to_plant = { delay_s = -0.01 }\n",
            &["channels.base_to_plant.delay_s", ">= 0"],
        ),
        (
            "seed = 1\n",
            "seed = 1\npc_to_plant = { drop_probability = 1.5 }\n",
            &["channels.pc_to_plant.drop_probability", "between 0 and 1"],
        ),
        (
            "seed = 1\n",
            "seed = 1\narm_to_base = { delay_s = 3.0 }\n",
            &[
                "`channels.arm_to_base.delay_s`: `delay_s` + `jitter_s` = 3 s exceeds",
                "buffer",
            ],
        ),
        (
            "seed = 1\n",
            "seed = 1\nstate_to_moon = { delay_s = 0.1 }\n",
            &["state_to_moon"],
        ),
        (
            "\nstale_periods = 80",
            "\nstale_periods = 0",
            &["watchdog.stale_periods", "at least 1"],
        ),
        (
            "base_stale_periods = 20",
            "base_stale_periods = 0",
            &["watchdog.base_stale_periods", "at least 1"],
        ),
        (
            "t_m_s = 0.001",
            "t_m_s = 1e-12",
            &["t_m_s", "at least 0.000001 s"],
        ),
        (
            "converged_ratio = 0.01",
            "converged_ratio = 2.0",
            &["verdict"],
        ),
        ("q_rad = [0.0, 0.6", "q_rad = [0.0, \"a\"", &["q_rad"]),
        (
            "[record]",
            "[bridge]\nlink_delay_s = 0.005\ncommand_timeout_periods = 5\n[record]",
            &["bridge.command_timeout_periods", "round trip"],
        ),
        (
            "[record]",
            "[bridge]\nlink_delay_s = -1.0\n[record]",
            &["bridge.link_delay_s"],
        ),
        (
            "[record]",
            "[bridge]\nbridge_addr = \"localhost\"\n[record]",
            &["bridge_addr"],
        ),
        (
            "[record]",
            "[bridge]\nhardware_addr = \"127.0.0.1:47210\"\n[record]",
            &["bridge.hardware_addr"],
        ),
    ];
    for (from, to, needles) in cases {
        let msg = error_of(from, to);
        for n in *needles {
            assert!(msg.contains(n), "`{to}`: message lacks `{n}`: {msg}");
        }
    }
}

#[test]
fn unreadable_file_names_the_path() {
    let msg = Setup::load("/nonexistent/scenario.toml")
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(
        msg.contains("/nonexistent/scenario.toml") && msg.contains("cannot read"),
        "{msg}"
    );
}

/// A settle window longer than the run it judges is refused, naming the key and the file; a
/// shorter run asked for on the command line (`--duration`) is not (its verdict says it is too
/// short to judge).
#[test]
fn a_settle_window_longer_than_the_run_is_refused() {
    let msg = error_of("duration_s = 60.0", "duration_s = 4.0");
    assert!(msg.contains("`verdict.settle_window_s`"), "{msg}");
    assert!(
        msg.contains("longer than the run") && msg.contains("4 s"),
        "{msg}"
    );
    let (path, _) = paper();
    let short = scenario::Overrides {
        impair: vec![],
        duration_s: Some(1.0),
    };
    Setup::load_with_overrides(&path, &short).expect("--duration 1 is accepted");
}
