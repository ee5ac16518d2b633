//! No panic reachable from the `plant dynamics` tool's input: random lines, and random JSON
//! objects with the tool's fields (wrong lengths, huge, tiny and non-unit values), go through
//! the line parser and `parse_input`; a bad line is an error message, never a panic.
#![allow(clippy::unwrap_used)]

use model::{Model, ModelOptions};
use plant::{DynamicsInput, parse_input, run_dynamics_tool};
use proptest::prelude::*;
use std::sync::LazyLock;

static MODEL: LazyLock<Model> = LazyLock::new(|| {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/satellite_lwr.urdf");
    Model::from_urdf_file(p, &ModelOptions::accepting(&[model::PAPER_LINK_4])).unwrap()
});

fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => -10.0f64..10.0,
        1 => any::<f64>(),
        1 => prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::MAX), Just(-f64::MAX), Just(1e154), Just(0.0)],
    ]
}

fn vec_of(max: usize) -> impl Strategy<Value = Option<Vec<f64>>> {
    prop::option::of(prop::collection::vec(value(), 0..max))
}

fn arr<const N: usize>() -> impl Strategy<Value = Option<[f64; N]>> {
    prop::option::of(prop::collection::vec(value(), N).prop_map(|v| {
        let mut a = [0.0; N];
        a.copy_from_slice(&v);
        a
    }))
}

prop_compose! {
    fn input()(
        base_pos in arr::<3>(),
        base_quat in prop_oneof![
            arr::<4>(),
            (value(), value(), value(), value()).prop_map(|(w, x, y, z)| {
                // Often a unit quaternion, so that the evaluation runs past the check.
                let n = (w * w + x * x + y * y + z * z).sqrt();
                Some([w / n, x / n, y / n, z / n])
            }),
        ],
        q in prop_oneof![vec_of(10), prop::collection::vec(value(), 7).prop_map(Some)],
        base_vel in arr::<3>(),
        base_omega in arr::<3>(),
        dq in prop_oneof![vec_of(10), prop::collection::vec(value(), 7).prop_map(Some)],
        base_force in arr::<3>(),
        base_torque in arr::<3>(),
        tau in prop_oneof![vec_of(10), prop::collection::vec(value(), 7).prop_map(Some)],
    ) -> DynamicsInput {
        DynamicsInput { base_pos, base_quat, q, base_vel, base_omega, dq, base_force, base_torque, tau }
    }
}

/// The input as a JSON line (NaN and infinities become `null`, which the parser refuses).
fn line_of(i: &DynamicsInput) -> String {
    let mut m = serde_json::Map::new();
    let mut put = |k: &str, v: Option<&[f64]>| {
        if let Some(v) = v {
            m.insert(k.into(), serde_json::json!(v));
        }
    };
    put("base_pos", i.base_pos.as_ref().map(|a| &a[..]));
    put("base_quat", i.base_quat.as_ref().map(|a| &a[..]));
    put("q", i.q.as_deref());
    put("base_vel", i.base_vel.as_ref().map(|a| &a[..]));
    put("base_omega", i.base_omega.as_ref().map(|a| &a[..]));
    put("dq", i.dq.as_deref());
    put("base_force", i.base_force.as_ref().map(|a| &a[..]));
    put("base_torque", i.base_torque.as_ref().map(|a| &a[..]));
    put("tau", i.tau.as_deref());
    serde_json::Value::Object(m).to_string()
}

fn run_lines(text: &str) -> usize {
    let (mut out, mut err) = (Vec::new(), Vec::new());
    run_dynamics_tool(&MODEL, text.as_bytes(), &mut out, &mut err).unwrap()
}

/// `PROPTEST_CASES` overrides the case counts (kept small for CI).
fn cases(n: u32) -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(n)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(300), ..ProptestConfig::default() })]

    #[test]
    fn random_lines_never_panic(text in "\\PC{0,120}") {
        let bad = run_lines(&text);
        prop_assert!(bad <= 1);
    }

    #[test]
    fn json_like_lines_never_panic(text in "\\{(\"(q|dq|tau|base_quat|base_pos)\": ?\\[[0-9eE.,+-]{0,40}\\],?){0,3}\\}") {
        run_lines(&text);
    }

    #[test]
    fn random_inputs_never_panic(i in input()) {
        let checked = parse_input(&MODEL, &i);
        // Through the tool as well, which evaluates what passes the checks.
        let bad = run_lines(&line_of(&i));
        if checked.is_ok() {
            prop_assert_eq!(bad, 0);
        }
    }
}

/// A line that passes yields output; one that does not is counted: the property above can see
/// the difference.
#[test]
fn good_and_bad_lines_are_told_apart() {
    assert_eq!(run_lines("{}\n"), 0);
    assert_eq!(run_lines("{\"q\":[1,2]}\n"), 1);
    assert_eq!(run_lines("not json\n"), 1);
}
