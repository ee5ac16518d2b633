//! No panic reachable from a scenario file: random text, and random mutations of the paper
//! scenario (values replaced by random numbers, NaN, infinities, negative or huge ones; lines
//! deleted; junk inserted), go through `ScenarioFile::parse` and `Setup::new`. Errors are fine;
//! a panic fails the test.
#![allow(clippy::unwrap_used)]

use proptest::prelude::*;
use scenario::{ScenarioFile, Setup};
use std::path::PathBuf;

fn paper() -> (PathBuf, String) {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper_passivity_printed.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    (path, text)
}

/// A number as TOML writes it, weighted towards the values that break things.
fn number() -> impl Strategy<Value = String> {
    let text = |v: f64| {
        if v.is_nan() {
            "nan".to_string()
        } else if v.is_infinite() {
            if v > 0.0 { "inf" } else { "-inf" }.to_string()
        } else {
            format!("{v:?}")
        }
    };
    prop_oneof![
        any::<f64>().prop_map(text),
        prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
            Just(0.0),
            Just(-0.0),
            Just(-1.0),
            Just(1e308),
            Just(-1e308),
            Just(1e-308),
            Just(5e-324),
            Just(1e-12),
            Just(1e12),
        ]
        .prop_map(text),
        (-1e6f64..1e6).prop_map(text),
        any::<i64>().prop_map(|i| i.to_string()),
        any::<u32>().prop_map(|i| i.to_string()),
        Just("\"text\"".to_string()),
        Just("true".to_string()),
        Just("[]".to_string()),
    ]
}

/// One edit of the scenario's lines.
#[derive(Clone, Debug)]
enum Edit {
    /// Replace the value of the `line`-th `key = value` line (element `elem` if an array).
    Value {
        line: usize,
        elem: usize,
        to: String,
    },
    Delete {
        line: usize,
    },
    Insert {
        line: usize,
        junk: String,
    },
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        6 => (any::<usize>(), any::<usize>(), number())
            .prop_map(|(line, elem, to)| Edit::Value { line, elem, to }),
        1 => any::<usize>().prop_map(|line| Edit::Delete { line }),
        1 => (any::<usize>(), "[a-z_\\[\\]=\". 0-9,-]{0,30}")
            .prop_map(|(line, junk)| Edit::Insert { line, junk }),
    ]
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for e in edits {
        let values: Vec<usize> = (0..lines.len())
            .filter(|&i| lines[i].contains(" = ") && !lines[i].starts_with('#'))
            .collect();
        match e {
            Edit::Value { line, elem, to } if !values.is_empty() => {
                let i = values[line % values.len()];
                let (key, value) = lines[i].split_once(" = ").unwrap();
                let value = value.trim();
                let new = if let Some(inner) =
                    value.strip_prefix('[').and_then(|v| v.strip_suffix(']'))
                {
                    let mut parts: Vec<String> =
                        inner.split(',').map(|s| s.trim().to_string()).collect();
                    let j = elem % parts.len();
                    parts[j] = to.clone();
                    format!("[{}]", parts.join(", "))
                } else {
                    to.clone()
                };
                lines[i] = format!("{key} = {new}");
            }
            Edit::Delete { line } if !lines.is_empty() => {
                lines.remove(line % lines.len());
            }
            Edit::Insert { line, junk } => {
                let at = line % (lines.len() + 1);
                lines.insert(at, junk.clone());
            }
            _ => {}
        }
    }
    lines.join("\n")
}

/// `PROPTEST_CASES` overrides the case counts (kept small for CI).
fn cases(n: u32) -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(n)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(200), ..ProptestConfig::default() })]

    #[test]
    fn random_text_never_panics(text in "\\PC{0,200}") {
        let path = PathBuf::from("random.toml");
        if let Ok(file) = ScenarioFile::parse(&text, &path) {
            let _ = Setup::new(file, &path);
        }
    }

    #[test]
    fn toml_like_text_never_panics(text in "([a-z_]{1,12} = [0-9.e+-]{1,8}\n|\\[[a-z]{1,9}\\]\n){0,12}") {
        let path = PathBuf::from("random.toml");
        if let Ok(file) = ScenarioFile::parse(&text, &path) {
            let _ = Setup::new(file, &path);
        }
    }
}

proptest! {
    // Each case that parses loads the URDF: keep the count to a second or two.
    #![proptest_config(ProptestConfig { cases: cases(300), ..ProptestConfig::default() })]

    #[test]
    fn mutated_paper_scenarios_never_panic(edits in prop::collection::vec(edit(), 1..4)) {
        let (path, text) = paper();
        let broken = apply(&text, &edits);
        if let Ok(file) = ScenarioFile::parse(&broken, &path)
            && let Ok(setup) = Setup::new(file, &path)
        {
            // What a valid setup promises the rest of the stack.
            prop_assert!(setup.ticks() >= 1 && setup.ratio() >= 1);
            prop_assert!(setup.t_m_s().is_finite() && setup.t_m_s() >= scenario::MIN_T_M_S);
            // Each channel's queue is allocated up front: what it must hold stays bounded.
            for c in [scenario::Channel::StateToArm, scenario::Channel::BaseToPlant,
                      scenario::Channel::PcToBase] {
                let held_back = setup.latency_ticks(c) as usize + 2;
                prop_assert!(held_back <= impairment::MAX_BUFFER, "{c:?}: {held_back} periods");
            }
            let _ = (setup.arm_unit(), setup.base_unit(), setup.passivity_unit(), setup.plant_unit());
            // A few periods of the units the setup builds, however wild its numbers.
            let mut file = setup.file().clone();
            file.duration_s = file.duration_s.min(10.0 * file.t_m_s);
            if let Ok(short) = Setup::new(file, &path) {
                run_a_few_periods(&short);
            }
        }
    }
}

/// The units a setup builds, stepped in the schedule's order for its (short) duration.
fn run_a_few_periods(setup: &Setup) {
    let mut plant = setup.plant_unit();
    let mut arm = setup.arm_unit();
    let mut base = setup.base_unit();
    let mut pc = setup.passivity_unit();
    let (mut b, mut p) = (
        messages::BaseCommand::default(),
        messages::PcCommand::default(),
    );
    for k in 0..setup.ticks() {
        let s = plant.message();
        let a = arm.step(&s);
        if base.is_update_tick(k) {
            b = base.step(k, &s, &a, &p);
        }
        if let Ok(out) = pc.step(&s, &b) {
            p = out;
        }
        plant.set_arm(&a);
        plant.set_base(&b);
        plant.set_pc(&p);
        plant.step();
    }
}

/// The mutation machinery does touch the file (a test that cannot fail is no test).
#[test]
fn a_replaced_value_reaches_the_parser() {
    let (path, text) = paper();
    let t = apply(
        &text,
        &[Edit::Value {
            line: 0,
            elem: 0,
            to: "nan".into(),
        }],
    );
    assert_ne!(t, text);
    let e = Edit::Value {
        line: 4,
        elem: 0,
        to: "-1.0".into(),
    };
    let broken = apply(&text, &[e]);
    let file = ScenarioFile::parse(&broken, &path).unwrap();
    assert!(Setup::new(file, &path).is_err(), "{broken}");
}
