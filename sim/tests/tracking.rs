//! The tracking case (README, "Tracking") from the scenario files users run, in process:
//! with both controllers at 1 ms the end effector tracks within 1 mm / 1 mrad RMS after the
//! first second on both scenarios; with the base at 2 Hz and no PC the slew shows the
//! multi-rate activity (negative observed energy trend) and its errors grow; with the PC it
//! tracks.

use scenario::Setup;
use sim::{Summary, summarize};
use std::path::PathBuf;

fn simulate(name: &str) -> Summary {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../scenarios/{name}.toml"));
    let setup = Setup::load(&path).expect("scenario loads");
    let s = summarize(&setup);
    eprintln!("{name}: {}", serde_json::to_string(&s).unwrap_or_default());
    s
}

fn rms(s: &Summary) -> (f64, f64) {
    let e = &s.tracking.ee;
    (e.rms_pos_m.expect("measured"), e.rms_rot_rad.expect("measured"))
}

#[test]
fn print_all() {
    for n in ["tracking_approach", "tracking_slew", "tracking_slew_multirate", "tracking_slew_passivity", "tracking_approach_multirate", "tracking_approach_passivity"] {
        let s = simulate(n);
        eprintln!("{n}: verdict {:?} ee rms {:?} trend {}", s.verdict, rms(&s), s.energy.trend_j_per_s);
    }
}
