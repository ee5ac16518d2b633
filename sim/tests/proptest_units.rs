//! No panic reachable from a message: the nodes read their inputs zero-copy from shared memory,
//! so a peer (or a bug) can hand them any bit pattern. Random bytes reinterpreted as
//! `PlantState`, `ArmCommand`, `BaseCommand` and `PcCommand` go through every unit; the
//! divergence guard must flag every non-finite value that reaches it.
#![allow(clippy::unwrap_used)]

use messages::{ArmCommand, BaseCommand, PcCommand, PlantState};
use nalgebra::Vector3;
use proptest::prelude::*;
use scenario::Setup;
use sim::{PoseErrors, Tick, guard};
use std::path::PathBuf;
use std::sync::LazyLock;

static SETUP: LazyLock<Setup> = LazyLock::new(|| {
    let p =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper_passivity_printed.toml");
    Setup::load(p).unwrap()
});

/// Message types made of `u64` and `f64` fields only, `#[repr(C)]`, no padding: every bit
/// pattern of their size is a valid value (what the zero-copy decode relies on).
fn from_words<T: Copy>(words: &[u64]) -> T {
    assert_eq!(std::mem::size_of::<T>(), words.len() * 8);
    assert_eq!(std::mem::align_of::<T>(), 8);
    // SAFETY: size checked; T is one of the message structs, whose fields are all u64 or f64
    // (any bits valid) in repr(C) with no padding; read_unaligned needs no alignment.
    unsafe { std::ptr::read_unaligned(words.as_ptr().cast::<T>()) }
}

const fn words<T>() -> usize {
    std::mem::size_of::<T>() / 8
}

/// 64-bit words that are often floats with meaning: NaN, infinities, huge, tiny, zero, and
/// ordinary magnitudes; the rest arbitrary bits.
fn word() -> impl Strategy<Value = u64> {
    prop_oneof![
        3 => any::<u64>(),
        2 => (-10.0f64..10.0).prop_map(f64::to_bits),
        1 => prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
            Just(f64::MAX),
            Just(-f64::MAX),
            Just(f64::MIN_POSITIVE),
            Just(0.0),
            Just(-0.0),
            Just(1e150),
        ]
        .prop_map(f64::to_bits),
        1 => prop_oneof![Just(0u64), Just(u64::MAX), Just(499), Just(500)],
    ]
}

fn message<T: Copy + std::fmt::Debug>() -> impl Strategy<Value = T> {
    prop::collection::vec(word(), words::<T>()).prop_map(|w| from_words::<T>(&w))
}

fn tick_of(state: PlantState, arm: ArmCommand, base: BaseCommand, pc: PcCommand) -> Tick {
    let err = PoseErrors {
        pos: Vector3::zeros(),
        ypr: [0.0; 3],
        angle: 0.0,
    };
    Tick {
        state,
        arm,
        base,
        pc,
        base_wrench: messages::base_actuation(&base, &pc, false).wrench,
        pc_applied: state.pc_applied,
        e_true: None,
        base_err: err,
        ee_err: err,
        kinetic_energy: 0.0,
        safe_mask: 0,
        cmd_age: [-1; 3],
    }
}

/// `PROPTEST_CASES` overrides the case counts (kept small for CI).
fn cases(n: u32) -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(n)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(400), ..ProptestConfig::default() })]

    #[test]
    fn random_messages_never_panic_a_unit(
        state in message::<PlantState>(),
        arm in message::<ArmCommand>(),
        base in message::<BaseCommand>(),
        pc in message::<PcCommand>(),
        k in any::<u64>(),
    ) {
        let setup = &*SETUP;
        let mut arm_unit = setup.arm_unit();
        let _ = arm_unit.step(&state);
        let mut base_unit = setup.base_unit();
        let _ = base_unit.is_update_tick(k);
        let _ = base_unit.step(k, &state, &arm, &pc);
        let _ = base_unit.update(&state, &arm, &pc);
        let mut passivity = setup.passivity_unit();
        let _ = passivity.step(&state, &base);
        // The plant takes the commands and integrates one period.
        let mut plant = setup.plant_unit();
        plant.set_arm(&arm);
        plant.set_base(&base);
        plant.set_pc(&pc);
        plant.step();
        let _ = plant.message();
    }

    #[test]
    fn the_guard_flags_every_non_finite_value(
        state in message::<PlantState>(),
        arm in message::<ArmCommand>(),
        base in message::<BaseCommand>(),
        pc in message::<PcCommand>(),
    ) {
        let setup = &*SETUP;
        let t = tick_of(state, arm, base, pc);
        let non_finite = !state.is_finite()
            || arm.tau.iter().chain(&base.f_b).chain(&pc.f_pc).any(|x| !x.is_finite());
        let trip = guard(setup, &t);
        if non_finite {
            prop_assert!(trip.is_some(), "{t:?}");
        }
        // Whatever the controllers make of the state, a non-finite output is caught too.
        let mut arm_unit = setup.arm_unit();
        let out = arm_unit.step(&state);
        let t2 = tick_of(PlantState { t_s: 0.0, ..PlantState::default() }, out, BaseCommand::default(), PcCommand::default());
        if out.tau.iter().any(|x| !x.is_finite()) {
            prop_assert!(guard(setup, &t2).is_some());
        }
    }
}

/// The generator does produce non-finite values and the guard does see them.
#[test]
fn a_nan_joint_rate_trips_the_guard() {
    let mut state = PlantState::default();
    state.dq[3] = f64::NAN;
    let t = tick_of(
        state,
        ArmCommand::default(),
        BaseCommand::default(),
        PcCommand::default(),
    );
    assert!(guard(&SETUP, &t).is_some());
    let t = tick_of(
        PlantState::default(),
        ArmCommand::default(),
        BaseCommand::default(),
        PcCommand::default(),
    );
    assert!(guard(&SETUP, &t).is_none());
}
