//! The tracking case (README, "Tracking") from the scenario files users run, in process:
//! with both controllers at 1 ms the end effector tracks within 1 mm / 1 mrad RMS after the
//! first second on both scenarios; with the base at 2 Hz and no PC the slew shows the
//! multi-rate activity (negative observed energy trend) and its errors grow; with the PC
//! (observing the port relative to the base's reference) it tracks.

use scenario::Setup;
use sim::{Summary, Verdict, summarize};
use std::path::PathBuf;

fn simulate(name: &str) -> Summary {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../scenarios/{name}.toml"));
    let setup = Setup::load(&path).expect("scenario loads");
    let s = summarize(&setup);
    eprintln!("{name}: {}", serde_json::to_string(&s).unwrap_or_default());
    s
}

/// The end effector's RMS position (m) and rotation (rad) error after the first second.
fn ee_rms(s: &Summary) -> (f64, f64) {
    let e = &s.tracking.ee;
    (
        e.rms_pos_m.expect("measured"),
        e.rms_rot_rad.expect("measured"),
    )
}

#[test]
fn both_scenarios_track_at_1_ms() {
    for name in ["tracking_approach", "tracking_slew"] {
        let s = simulate(name);
        let (p, r) = ee_rms(&s);
        assert!(p < 1e-3 && r < 1e-3, "{name}: {p} m, {r} rad RMS");
        assert_eq!(s.verdict, Verdict::Converged, "{name}");
        assert_eq!(s.pc.periods_active, 0, "{name}: no PC in these files");
    }
}

#[test]
fn the_slew_at_2_hz_is_active_and_grows_without_the_pc_and_tracks_with_it() {
    let without = simulate("tracking_slew_multirate");
    assert!(
        without.energy.trend_j_per_s < 0.0,
        "{}",
        without.energy.trend_j_per_s
    );
    assert_eq!(without.verdict, Verdict::Diverged);
    // Grows: from the sub-millimetre errors of the 1 ms run to decimetres and radians.
    let peak = |s: &Summary| s.tracking.ee.peak_rot_rad.expect("measured");
    assert!(peak(&without) > 0.1, "{}", peak(&without));
    let with = simulate("tracking_slew_passivity");
    let (p, r) = ee_rms(&with);
    assert!(p < 1e-3 && r < 1e-3, "{p} m, {r} rad RMS");
    assert_eq!(with.verdict, Verdict::Converged);
    assert!(with.pc.periods_active > 0, "the PC acted");
}

/// The tracking code paths with references that do not move (zero-length moves on both
/// targets) run the paper's regulation scenario as the regulation paths do: the laws reduce to
/// eqs. (15), (16) and (19) (the PC and the spring budget on).
#[test]
fn references_at_rest_reduce_to_regulation() {
    use trajectory::{MinJerkConfig, TrajectoryConfig};
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper_passivity.toml");
    let text = std::fs::read_to_string(&path).expect("read");
    let mut file = scenario::ScenarioFile::parse(&text, &path).expect("parse");
    file.duration_s = 10.0;
    let regulation = summarize(&Setup::new(file.clone(), &path).expect("loads"));
    let at_rest = TrajectoryConfig::MinJerk(MinJerkConfig {
        start_s: 1.0,
        duration_s: 5.0,
        displacement_m: [0.0; 3],
        rotation_rad: [0.0; 3],
    });
    file.tracking.ee = Some(at_rest.clone());
    file.tracking.base = Some(at_rest);
    let tracking = summarize(&Setup::new(file, &path).expect("loads"));
    assert!(regulation.pc.periods_active > 0, "the PC acts in this run");
    assert_eq!(tracking.base_error, regulation.base_error);
    assert_eq!(tracking.ee_error, regulation.ee_error);
    assert_eq!(tracking.energy, regulation.energy);
    assert_eq!(tracking.pc, regulation.pc);
}
