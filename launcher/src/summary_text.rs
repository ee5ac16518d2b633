//! What `sim` and `run` print at their end. On a terminal a person reads it: a few lines of the
//! summary's figures, the JSON staying in `summary.json` (180-300 lines on a terminal would
//! scroll the timing table away). Elsewhere (a pipe, a file) a program reads it: the JSON, as
//! written to the file.

use serde_json::Value;
use std::io::IsTerminal;

/// The summary on stdout: the JSON `json` when stdout is not a terminal, the short text of
/// [`sim::short_summary`] when it is.
pub fn print(summary: &Value, json: &str, summary_path: &std::path::Path) {
    if std::io::stdout().is_terminal() {
        for line in sim::short_summary(summary, summary_path) {
            println!("{line}");
        }
    } else {
        println!("{json}");
    }
}
