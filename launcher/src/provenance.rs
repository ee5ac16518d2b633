//! How a run was made, for its `summary.json`: the command line, every override of the
//! scenario, the scenario file's SHA-1 and the software version.

use std::path::Path;

/// The `"invocation"` entry of `summary.json`. `overrides` holds what the command line changed
/// (flag name to value, `null` where left at its default).
pub fn invocation(scenario: &Path, overrides: serde_json::Value) -> serde_json::Value {
    let sha1 = std::fs::read(scenario)
        .map(|bytes| sha1_smol::Sha1::from(bytes).digest().to_string())
        .ok();
    let argv: Vec<String> = std::env::args().collect();
    serde_json::json!({
        "command_line": argv.join(" "),
        "version": env!("CARGO_PKG_VERSION"),
        "scenario_file": scenario.display().to_string(),
        "scenario_sha1": sha1,
        "overrides": overrides,
    })
}
