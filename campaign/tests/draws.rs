//! A campaign's draws: run i from the seed and i alone, kept physical, and bad dispersions
//! refused with the file, the key and the reason.

use campaign::{Campaign, CampaignError};
use std::path::PathBuf;

fn paper() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper_passivity.toml")
}

fn write(tag: &str, body: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("campaign-draws-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("dir");
    let p = d.join("c.toml");
    let text = format!(
        "name = \"t\"\nscenario = {:?}\nruns = 50\nseed = 9\nduration_s = 6.0\n{body}",
        paper().display().to_string()
    );
    std::fs::write(&p, text).expect("write");
    p
}

const DISPERSE: &str = r#"
[[disperse]]
key = "t_b_s"
dist = "uniform"
low = 0.4
high = 0.6
step = 0.001
[[disperse]]
key = "model.link.satellite.mass_kg"
dist = "uniform"
apply = "scale"
low = 0.9
high = 1.1
[[disperse]]
key = "model.link.satellite.inertia_kgm2"
dist = "uniform"
apply = "scale"
low = 0.9
high = 1.1
[[disperse]]
key = "initial.ee_pos_error_m"
dist = "normal"
apply = "scale"
mean = 1.0
std = 0.2
low = 0.5
high = 1.5
[[disperse]]
key = "channels.base_to_plant.delay_s"
dist = "choice"
values = [0.0, 0.005, 0.02]
"#;

#[test]
fn run_i_depends_on_the_seed_and_i_only() {
    let p = write("repro", DISPERSE);
    let c = Campaign::load(&p).expect("valid");
    assert_eq!(c.columns().len(), 1 + 1 + 6 + 3 + 1);
    let forward: Vec<Vec<f64>> = (0..10)
        .map(|i| c.run_scenario(i).expect("run").values)
        .collect();
    let backward: Vec<Vec<f64>> = (0..10)
        .rev()
        .map(|i| c.run_scenario(i).expect("run").values)
        .collect();
    let again = Campaign::load(&p).expect("valid");
    for i in 0..10u64 {
        assert_eq!(forward[i as usize], backward[9 - i as usize]);
        assert_eq!(
            forward[i as usize],
            again.run_scenario(i).expect("run").values
        );
    }
    assert_ne!(forward[0], forward[1]);
    let r = c.run_scenario(3).expect("run");
    // The drawn values are the scenario's.
    assert_eq!(r.file.t_b_s, r.values[0]);
    assert!((0.4..=0.6).contains(&r.file.t_b_s));
    assert_eq!(r.setup.model().bodies[0].inertia.mass, r.values[1]);
    assert!((150.0 * 0.9..=150.0 * 1.1).contains(&r.values[1]));
    assert_eq!(r.file.channels.base_to_plant.delay_s, r.values[11]);
    // The channel seed is drawn per run.
    assert_ne!(
        c.run_scenario(1).expect("run").file.channels.seed,
        c.run_scenario(2).expect("run").file.channels.seed
    );
    // A written run scenario parses back to the same scenario.
    let text = c.run_toml(&r).expect("toml");
    let back = scenario::ScenarioFile::parse(&text, &p).expect("parses");
    assert_eq!(back.t_b_s.to_bits(), r.file.t_b_s.to_bits());
    assert_eq!(back.model, r.file.model);
    assert_eq!(back.initial.ee_pos_error_m, r.file.initial.ee_pos_error_m);
    // Another seed, other draws.
    let text = std::fs::read_to_string(&p)
        .expect("read")
        .replace("seed = 9", "seed = 10");
    std::fs::write(&p, text).expect("write");
    let other = Campaign::load(&p).expect("valid");
    assert_ne!(other.run_scenario(0).expect("run").values, forward[0]);
}

#[test]
fn a_drawn_inertia_no_body_has_is_redrawn() {
    // Scale each principal moment of the base (38, 20, 23) by U(0.3, 1.7): often one
    // exceeds the sum of the others, which must be redrawn, never run.
    let p = write(
        "redraw",
        r#"
[[disperse]]
key = "model.link.satellite.inertia_kgm2"
dist = "uniform"
apply = "scale"
low = 0.3
high = 1.7
"#,
    );
    let c = Campaign::load(&p).expect("valid");
    let mut redraws = 0;
    for i in 0..50 {
        let r = c.run_scenario(i).expect("run");
        redraws += r.redraws;
        let v = &r.values;
        let (a, b, cc) = (v[0], v[1], v[2]);
        assert!(a <= b + cc && b <= a + cc && cc <= a + b, "run {i}: {v:?}");
    }
    assert!(redraws > 0, "no redraw in 50 runs: the test does not test");
    // Where no draw can be physical, the campaign says so.
    let p = write(
        "never",
        r#"
max_redraws = 3
[[disperse]]
key = "model.link.satellite.inertia_kgm2[0]"
dist = "uniform"
low = 100.0
high = 200.0
"#,
    );
    let e = Campaign::load(&p).expect_err("refused").to_string();
    assert!(
        e.contains("c.toml: `max_redraws`: run 0: 4 draws in a row"),
        "{e}"
    );
    assert!(e.contains("triangle inequality"), "{e}");
}

fn refused(tag: &str, body: &str) -> String {
    match Campaign::load(write(tag, body)) {
        Ok(_) => panic!("{tag}: accepted"),
        Err(e) => {
            let s = e.to_string();
            assert!(s.contains("c.toml"), "{tag}: the file is not named: {s}");
            if !matches!(e, CampaignError::Parse { .. }) {
                assert!(s.contains('`'), "{tag}: no key: {s}");
            }
            s
        }
    }
}

#[test]
fn bad_dispersions_name_the_file_the_key_and_why() {
    let one = |key: &str, rest: &str| format!("[[disperse]]\nkey = \"{key}\"\n{rest}\n");
    let cases = [
        (
            one("t_b_s", "dist = \"uniform\"\nlow = 0.6\nhigh = 0.4"),
            "`disperse[0].high`: 0.4 is below low = 0.6",
        ),
        (
            one("t_b_s", "dist = \"uniform\"\nlow = 0.4"),
            "`disperse[0].high`: `dist = \"uniform\"` needs it",
        ),
        (
            one("t_b_s", "dist = \"log_uniform\"\nlow = -1.0\nhigh = 1.0"),
            "`disperse[0].low`: a log-uniform needs low > 0",
        ),
        (
            one("t_b_s", "dist = \"normal\"\nmean = 0.5\nstd = -1.0"),
            "`disperse[0].std`: must be > 0",
        ),
        (
            one("t_b_s", "dist = \"beta\""),
            "`disperse[0].dist`: unknown distribution `beta`",
        ),
        (
            one("no_such_key", "dist = \"uniform\"\nlow = 0.0\nhigh = 1.0"),
            "`disperse[0].key`: `no_such_key`: the scenario has no such key",
        ),
        (
            one("name", "dist = \"uniform\"\nlow = 0.0\nhigh = 1.0"),
            "`disperse[0].key`: `name` is not a number",
        ),
        (
            one(
                "model.link.lwr_link_9.mass_kg",
                "dist = \"uniform\"\nlow = 1.0\nhigh = 2.0",
            ),
            "`disperse[0].key`: `model.link.lwr_link_9.mass_kg`: the robot has no body `lwr_link_9`",
        ),
        (
            one(
                "model.link.satellite.colour",
                "dist = \"uniform\"\nlow = 1.0\nhigh = 2.0",
            ),
            "is not a model parameter",
        ),
        (
            one(
                "t_b_s",
                "dist = \"uniform\"\nlow = 0.4\nhigh = 0.6\nstep = 0.0",
            ),
            "`disperse[0].step`: must be finite and > 0",
        ),
        (
            one("channels.seed", "dist = \"choice\"\nvalues = [1.0]"),
            "`channels.seed` is drawn per run",
        ),
        (
            format!(
                "{}{}",
                one(
                    "initial.ee_pos_error_m",
                    "dist = \"uniform\"\nlow = 0.0\nhigh = 1.0"
                ),
                one(
                    "initial.ee_pos_error_m[1]",
                    "dist = \"uniform\"\nlow = 0.0\nhigh = 1.0"
                )
            ),
            "`disperse[1].key`: `initial.ee_pos_error_m[1]` is dispersed twice",
        ),
        // A draw that makes an invalid scenario: T_b not a multiple of T_m (no `step`).
        (
            one("t_b_s", "dist = \"uniform\"\nlow = 0.4\nhigh = 0.6"),
            "run 0: the drawn scenario (keys t_b_s)",
        ),
        (
            one(
                "channels.base_to_plant.delay_s",
                "dist = \"uniform\"\nlow = -0.2\nhigh = -0.1",
            ),
            "`channels.base_to_plant.delay_s`",
        ),
        (
            one(
                "t_b_s",
                "dist = \"uniform\"\nlow = 0.4\nhigh = 0.6\nbogus = 1",
            ),
            "bogus",
        ),
    ];
    for (k, (body, want)) in cases.iter().enumerate() {
        let e = refused(&format!("bad{k}"), body);
        assert!(e.contains(want), "case {k}: want `{want}` in: {e}");
    }
    let e = refused("runs", "runs_extra = 1");
    assert!(e.contains("runs_extra"), "{e}");
}

#[test]
fn set_values_apply_to_every_run_and_bad_ones_are_named() {
    let p = write(
        "set",
        &format!("set = {{ \"passivity.enabled\" = false, \"arm.kp[0]\" = 150 }}\n{DISPERSE}"),
    );
    let c = Campaign::load(&p).expect("valid");
    for i in [0, 7] {
        let r = c.run_scenario(i).expect("run");
        assert!(!r.file.passivity.enabled);
        assert_eq!(r.file.arm.kp[0], 150.0);
    }
    let e = refused("set-bad", "set = { \"passivity.enabled\" = 1.0 }\n");
    assert!(e.contains("`set.\"passivity.enabled\"`: `passivity.enabled` is a boolean in the scenario, not a float"), "{e}");
    let e = refused("set-none", "set = { \"passivity.nope\" = 1.0 }\n");
    assert!(e.contains("the scenario has no such key"), "{e}");
}
