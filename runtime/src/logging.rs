//! Log lines on stderr as in cargo or uv: through the progress bar when one is shown (the bar is
//! cleared, the line written, the bar drawn again, so no frame is left in the scrollback), no
//! colour unless stderr is a terminal and `NO_COLOR` is unset, and `-v` / `-vv` raising this
//! project's crates only (a dependency's debug and trace lines stay out).

use std::io::{IsTerminal, Write};
use tracing_subscriber::filter::Targets;
use tracing_subscriber::fmt::MakeWriter;
use tracing_subscriber::layer::SubscriberExt;
use tracing_subscriber::util::SubscriberInitExt;

/// This project's crates and binaries (tracing targets).
const OURS: [&str; 18] = [
    "launcher",
    "sim",
    "scenario",
    "transport",
    "bridge",
    "plant",
    "model",
    "arm_ctrl",
    "base_ctrl",
    "passivity",
    "report",
    "messages",
    "arm_node",
    "base_node",
    "passivity_node",
    "plant_node",
    "bridge_node",
    "emulator_node",
];

/// The default: info, but Zenoh's own crates only from warnings up (their info lines are per
/// session), and not its warning that gossip is off (off on purpose: README, "Several hosts");
/// the Foxglove SDK's likewise (its "Started server on ADDR" names the address it bound, next
/// to the launcher's own `live at ws://...` line, which is the one to open).
const QUIET_ZENOH: &str = "info,zenoh=warn,zenoh::net::routing::hat::peer=error,foxglove=warn";

/// The filter for `verbose` (count of `-v`): `info` everywhere, and `debug` (`-v`) or `trace`
/// (`-vv`) for this project's crates.
pub fn filter_directives(verbose: u8) -> String {
    let level = match verbose {
        0 => return QUIET_ZENOH.to_string(),
        1 => "debug",
        _ => "trace",
    };
    let mut s = String::from(QUIET_ZENOH);
    for c in OURS {
        s.push_str(&format!(",{c}={level}"));
    }
    s
}

/// Set by the launcher for its nodes, whose stderr is a pipe to it: `1` when the launcher's
/// own stderr gets colour, `0` when not.
pub const COLOUR_ENV: &str = "SATBOT_LOG_COLOUR";

/// Whether log lines on stderr get ANSI colour: never with `NO_COLOR` set; in a node, as the
/// launcher says ([`COLOUR_ENV`]); else when stderr is a terminal.
pub fn colour() -> bool {
    if std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty()) {
        return false;
    }
    match std::env::var(COLOUR_ENV).as_deref() {
        Ok("1") => true,
        Ok("0") => false,
        _ => std::io::stderr().is_terminal(),
    }
}

/// Writes each log line to stderr, suspending the progress bar around it.
#[derive(Clone, Copy, Default)]
pub struct BarAwareStderr;

impl Write for BarAwareStderr {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        crate::progress::suspend(|| std::io::stderr().write_all(buf))?;
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        std::io::stderr().flush()
    }
}

impl<'a> MakeWriter<'a> for BarAwareStderr {
    type Writer = BarAwareStderr;
    fn make_writer(&'a self) -> Self::Writer {
        *self
    }
}

/// Sets up logging for a process; `RUST_LOG` overrides the filter. The filter is a list of
/// `target=level` and a bare `level` for the rest (`tracing_subscriber`'s `Targets`, not its
/// `EnvFilter`: that one's span and field matching pulls a regex engine into the build, about
/// 25 s of a clean one, and nothing here filters on spans).
pub fn init(verbose: u8) {
    let from_env = std::env::var("RUST_LOG").ok();
    let parsed = from_env.as_deref().map(str::parse::<Targets>);
    let filter = match &parsed {
        Some(Ok(t)) => t.clone(),
        _ => filter_directives(verbose)
            .parse::<Targets>()
            .unwrap_or_else(|_| Targets::new().with_default(tracing::Level::INFO))
            // For the watches only (crate::log_watch): not printed.
            .with_targets(crate::log_watch::WATCHED_TARGETS.map(|t| (t, tracing::Level::DEBUG))),
    };
    tracing_subscriber::fmt()
        // The builder's own filter is INFO: everything passes it, `filter` decides (`-v` showed
        // no debug line while it was left at its default).
        .with_max_level(tracing::Level::TRACE)
        .with_writer(BarAwareStderr)
        .with_ansi(colour())
        .with_target(false)
        .finish()
        .with(filter)
        .with(crate::log_watch::WatchLayer {
            user_filter: matches!(parsed, Some(Ok(_))),
        })
        .init();
    if let (Some(v), Some(Err(e))) = (from_env, parsed) {
        tracing::warn!("RUST_LOG={v:?}: not a filter of `target=level` items ({e}); ignored");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verbosity_raises_only_our_crates() {
        assert_eq!(filter_directives(0), QUIET_ZENOH);
        let v = filter_directives(2);
        assert!(v.starts_with("info,") && v.contains(",model=trace") && !v.contains("xml"));
        // Parses as a filter, and raises our crates only.
        let t: Targets = v.parse().expect("valid directives");
        assert!(t.would_enable("model", &tracing::Level::TRACE));
        assert!(!t.would_enable("zenoh", &tracing::Level::INFO));
        assert!(t.would_enable("quick_xml", &tracing::Level::INFO));
        assert!(!t.would_enable("quick_xml", &tracing::Level::DEBUG));
    }

    #[test]
    fn the_sdks_own_server_line_is_not_shown() {
        for v in [0, 1, 2] {
            let t: Targets = filter_directives(v).parse().expect("valid directives");
            assert!(
                !t.would_enable("foxglove::websocket::server", &tracing::Level::INFO),
                "-v x {v}"
            );
            assert!(t.would_enable("foxglove::websocket::server", &tracing::Level::WARN));
        }
    }
}
