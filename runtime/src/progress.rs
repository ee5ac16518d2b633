//! The progress bar of `launcher run`: simulated time, fed by the plant's `progress K` lines
//! (one every [`PROGRESS_EVERY`] periods, so the loops do no per-period I/O for it). The bar
//! shown is registered here, so that log lines (ours and the nodes', forwarded) are written
//! around it ([`suspend`]) instead of through it. The runs of a campaign or a sweep count on a
//! bar of their own ([`count_bar`]), or, without a terminal, in a line every few seconds
//! ([`lines_while`]).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::sync::Mutex;

/// The plant reports every this many periods (1 s of simulated time at `T_m` = 1 ms).
pub const PROGRESS_EVERY: u64 = 1000;

/// The bar on screen, if any.
static SHOWN: Mutex<Option<ProgressBar>> = Mutex::new(None);

/// Runs `f` (a write to stderr) with the bar on screen cleared and drawn again after it.
pub fn suspend<R>(f: impl FnOnce() -> R) -> R {
    let bar = SHOWN.lock().ok().and_then(|b| b.clone());
    match bar {
        Some(bar) => bar.suspend(f),
        None => f(),
    }
}

/// Writes one line to stderr around the bar.
pub fn eprint_line(line: &str) {
    use std::io::Write;
    suspend(|| {
        let mut e = std::io::stderr().lock();
        let _ = writeln!(e, "{line}");
    });
}

/// Shows `bar` (log lines now go around it).
pub fn show(bar: &ProgressBar) {
    if let Ok(mut b) = SHOWN.lock() {
        *b = Some(bar.clone());
    }
}

/// Clears the bar from the screen and from the log writer.
pub fn clear(bar: &ProgressBar) {
    if let Ok(mut b) = SHOWN.lock() {
        *b = None;
    }
    bar.finish_and_clear();
}

/// The line the plant prints after period `k`, or `None` between reports.
pub fn progress_line(k: u64) -> Option<String> {
    k.is_multiple_of(PROGRESS_EVERY)
        .then(|| format!("progress {k}"))
}

/// A bar over the run's periods, labelled in simulated seconds; hidden unless stderr is a
/// terminal (logs and CI output stay clean).
pub fn run_bar(ticks: u64, t_m_s: f64) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(ticks), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {msg} simulated, {elapsed} elapsed, about {eta} left",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_message(label(0, ticks, t_m_s));
    show(&bar);
    bar
}

fn label(k: u64, ticks: u64, t_m_s: f64) -> String {
    format!("{:.1}/{:.1} s", k as f64 * t_m_s, ticks as f64 * t_m_s)
}

/// Moves the bar if `line` is a progress report; `false` for any other line.
pub fn update(bar: &ProgressBar, t_m_s: f64, line: &str) -> bool {
    let Some(k) = line
        .strip_prefix("progress ")
        .and_then(|k| k.trim().parse::<u64>().ok())
    else {
        return false;
    };
    // Label first: each call may redraw, and the bar should never show a stale label.
    bar.set_message(label(k, bar.length().unwrap_or(k), t_m_s));
    bar.set_position(k);
    true
}

/// A bar of `total` runs, `done` of them before this start, drawn from `template`; hidden when
/// stderr is not a `terminal`.
pub fn count_bar(total: u64, done: u64, template: &str, terminal: bool) -> ProgressBar {
    if !terminal {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(total);
    bar.set_position(done);
    bar.reset_eta();
    bar.set_style(
        ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    show(&bar);
    bar
}

/// Without a terminal: `say()` (a progress line) every `every` while `busy()`.
pub fn lines_while(busy: impl Fn() -> bool, every: std::time::Duration, say: impl Fn()) {
    let mut last = std::time::Instant::now();
    while busy() {
        std::thread::sleep(std::time::Duration::from_millis(50));
        if last.elapsed() >= every {
            last = std::time::Instant::now();
            say();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_lines_move_the_bar_and_others_pass() {
        let bar = ProgressBar::hidden();
        bar.set_length(5000);
        assert!(update(&bar, 1e-3, "progress 2000"));
        assert_eq!(bar.position(), 2000);
        assert!(!update(&bar, 1e-3, "timing {}"));
        assert!(!update(&bar, 1e-3, "progress x"));
        assert_eq!(progress_line(3000).as_deref(), Some("progress 3000"));
        assert_eq!(progress_line(3001), None);
    }
}
