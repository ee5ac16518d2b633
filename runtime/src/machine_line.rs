//! The lines a node writes on stdout for the launcher that started it (`ready NAME`,
//! `timing {...}`, `done N`, the progress lines): a protocol over a pipe, not text for a
//! person. A node started by hand on a terminal leaves them out (its log on stderr says what a
//! person needs); a pipe or a file gets them, so a script can still read them.

use std::io::IsTerminal;
use std::sync::OnceLock;

/// Whether stdout is a terminal, found once (a node's stdout does not change).
fn to_terminal() -> bool {
    static TERMINAL: OnceLock<bool> = OnceLock::new();
    *TERMINAL.get_or_init(|| std::io::stdout().is_terminal())
}

/// `line` on stdout unless stdout is a terminal.
pub fn emit(line: std::fmt::Arguments<'_>) {
    if !to_terminal() {
        println!("{line}");
    }
}

/// The start of the line that names who refused a node's start, before its `ready`: `failed
/// WHO REASON` (WHO `hardware` for the robot behind the bridge, `base_link` for the Zenoh link),
/// so that the launcher's `failure.node` names them, not itself.
pub const FAILED: &str = "failed ";

/// Says that `who` refused this node's start, for `reason` (on one line).
pub fn start_refused(who: &str, reason: &anyhow::Error) {
    let reason = format!("{reason:#}")
        .lines()
        .map(str::trim)
        .collect::<Vec<_>>()
        .join("; ")
        .replace(":; ", ": ");
    emit(format_args!("{FAILED}{who} {reason}"));
}

/// `(who, reason)` of a [`start_refused`] line.
pub fn parse_start_refused(line: &str) -> Option<(&str, &str)> {
    line.strip_prefix(FAILED)?.split_once(' ')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_refused_start_reads_back() {
        assert_eq!(
            parse_start_refused("failed hardware the robot at 1.2.3.4:5 is silent"),
            Some(("hardware", "the robot at 1.2.3.4:5 is silent"))
        );
        assert_eq!(parse_start_refused("ready bridge"), None);
    }
}
