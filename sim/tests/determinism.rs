//! Same scenario, same bytes: the simulation is bit-for-bit repeatable.

use scenario::{ScenarioFile, Setup};
use sim::CsvRecorder;
use std::path::PathBuf;

fn record(impaired: bool) -> Vec<u8> {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper_passivity_printed.toml");
    let text = std::fs::read_to_string(&path).expect("read");
    let mut file = ScenarioFile::parse(&text, &path).expect("parse");
    file.duration_s = 3.0;
    if impaired {
        // On the slow loop only: the heavily damped 1 kHz arm loop does not tolerate
        // milliseconds of delay (kd 300 N s/m on a few kg), which is physics, not a bug.
        let c = &mut file.channels;
        c.seed = 7;
        c.state_to_base.delay_s = 0.005;
        c.base_to_plant.delay_s = 0.007;
        c.base_to_plant.jitter_s = 0.003;
        c.base_to_plant.drop_probability = 0.2;
        c.pc_to_plant.delay_s = 0.001;
        c.pc_to_plant.drop_probability = 0.01;
    }
    let setup = Setup::new(file, &path).expect("valid");
    let mut rec = CsvRecorder::new(Vec::new(), 1, setup.model().nj()).expect("header");
    let outcome = sim::run(&setup, |t| rec.record(t)).expect("run");
    assert!(outcome.trip.is_none(), "{:?}", outcome.trip);
    assert_eq!(outcome.ticks, 3000);
    rec.finish().expect("flush")
}

#[test]
fn repeat_runs_are_bit_identical() {
    for impaired in [false, true] {
        let a = record(impaired);
        let b = record(impaired);
        assert!(a.len() > 100_000, "{} bytes", a.len());
        assert!(a == b, "runs differ (impaired {impaired})");
    }
    // And impairments change the run, so the comparison above is not vacuous.
    assert!(record(false) != record(true));
}
