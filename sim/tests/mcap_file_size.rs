//! The MCAP file does not grow back: bytes per simulated second of a short run of the paper
//! scenario, against the figure measured when the recording was last made smaller (README,
//! "Speed"), with a margin small enough that any cut undone would show on this run (every
//! mantissa bit kept again, `mcap_mantissa_bits = 52`: +79 %; zstd level 1 again: +2.0 %; the
//! simulated time again as a field of `/plant/state`, `/errors` and `/references`: +1.7 %;
//! the last two measured on this 2 s run before the rounding, where they weigh less than over
//! 60 s: 6.0 % and 3.2 %). The file
//! depends on the periods only (no wall clock), so the figure is the same on every run of the
//! same code; a change of the scenario or the control laws changes it too: measure it again
//! (`cargo run --release -p sim --example mcap_size`) and say why in the commit.
#![allow(clippy::unwrap_used)]

use scenario::{ScenarioFile, Setup};
use sim::RunFiles;
use std::path::PathBuf;

/// Simulated seconds of the run.
const DURATION_S: f64 = 2.0;
/// Bytes per simulated second measured for this run (`paper_passivity`, 2 s, every period).
const MEASURED_BYTES_PER_S: f64 = 385_776.0;
/// Allowed growth over [`MEASURED_BYTES_PER_S`].
const MARGIN: f64 = 0.01;

#[test]
fn the_mcap_file_stays_as_small_per_simulated_second() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper_passivity.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("duration_s = 60.0") && text.contains("\nevery = 1\n"));
    let text = text.replace("duration_s = 60.0", &format!("duration_s = {DURATION_S:?}"));
    let setup = Setup::new(ScenarioFile::parse(&text, &path).unwrap(), &path).unwrap();
    let dir = std::env::temp_dir().join(format!("sim-mcap-size-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut files = RunFiles::create(&dir, &setup).unwrap();
    let outcome = sim::run(&setup, |t| files.add(t)).unwrap();
    files.finish(&setup, outcome.trip, 0.0, None).unwrap();
    let bytes = std::fs::metadata(dir.join("recording.mcap")).unwrap().len();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(outcome.ticks, 2000);
    let per_s = bytes as f64 / DURATION_S;
    let bound = MEASURED_BYTES_PER_S * (1.0 + MARGIN);
    assert!(
        per_s <= bound,
        "recording.mcap: {per_s:.0} bytes per simulated second, more than {bound:.0} \
         ({MEASURED_BYTES_PER_S:.0} measured + {:.0} %)",
        100.0 * MARGIN
    );
    // Not so far below either that the figure says nothing any more (a channel lost).
    assert!(
        per_s >= MEASURED_BYTES_PER_S * (1.0 - MARGIN),
        "recording.mcap: {per_s:.0} bytes per simulated second, well below the \
         {MEASURED_BYTES_PER_S:.0} measured: measure again and lower the figure"
    );
}
