//! What the MCAP recording costs a run: `launcher sim scenarios/paper_passivity.toml
//! --no-figures` with the recording on (the scenario as it is) against the same scenario with
//! `[record] mcap = false`, as whole processes, in turn (on, off, on, off ...), so that a drift
//! of the host's speed hits both alike. Prints each pair, then min / median / max of the wall
//! and CPU seconds of each and of their ratio, and the file's size. It measures, it does not
//! judge: the figures depend on the host (README, "Speed").
//!
//! ```sh
//! cargo bench -p launcher --bench recording_cost            # 15 pairs
//! cargo bench -p launcher --bench recording_cost -- 31      # 31 pairs
//! ```
#![allow(clippy::print_stdout)]

use anyhow::{Context, Result, bail, ensure};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

/// Pairs when the command line does not say.
const DEFAULT_PAIRS: usize = 15;

fn main() -> Result<()> {
    // `cargo bench` passes `--bench`; a number is the pairs.
    let pairs = std::env::args()
        .skip(1)
        .find(|a| !a.starts_with('-'))
        .map(|a| a.parse::<usize>().with_context(|| format!("pairs: `{a}`")))
        .transpose()?
        .unwrap_or(DEFAULT_PAIRS);
    ensure!(pairs >= 1, "pairs: at least 1");
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let launcher = PathBuf::from(env!("CARGO_BIN_EXE_launcher"));
    let dir = std::env::temp_dir().join(format!("recording-cost-{}", std::process::id()));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let result = measure(&root, &launcher, &dir, pairs);
    let _ = std::fs::remove_dir_all(&dir);
    result
}

/// One figure of a pair (on, off).
type Figure = fn(&(Run, Run)) -> f64;

/// One run's whole-process figures.
#[derive(Clone, Copy)]
struct Run {
    wall_s: f64,
    cpu_s: f64,
}

fn measure(root: &Path, launcher: &Path, dir: &Path, pairs: usize) -> Result<()> {
    let on = scenario_copy(root, dir, "on", |t| t.to_string())?;
    let off = scenario_copy(root, dir, "off", |t| {
        t.replace("\nmcap = true\n", "\nmcap = false\n")
    })?;
    println!(
        "recording cost: {} sim scenarios/paper_passivity.toml --no-figures, MCAP on against \
         off, {pairs} pairs in turn (one warm-up each, not counted)",
        launcher.display()
    );
    run(launcher, &on, &dir.join("out_on"))?;
    run(launcher, &off, &dir.join("out_off"))?;
    let mut runs = Vec::with_capacity(pairs);
    println!(
        "{:>5} {:>9} {:>9} {:>9} {:>9} {:>7}",
        "pair", "on wall", "on cpu", "off wall", "off cpu", "wall"
    );
    for k in 0..pairs {
        let a = run(launcher, &on, &dir.join("out_on"))?;
        let b = run(launcher, &off, &dir.join("out_off"))?;
        println!(
            "{k:>5} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>7.3}",
            a.wall_s,
            a.cpu_s,
            b.wall_s,
            b.cpu_s,
            a.wall_s / b.wall_s
        );
        runs.push((a, b));
    }
    let file = dir.join("out_on").join("recording.mcap");
    let bytes = std::fs::metadata(&file)
        .with_context(|| format!("reading {}", file.display()))?
        .len();
    ensure!(
        !dir.join("out_off").join("recording.mcap").exists(),
        "the run with `mcap = false` wrote a recording"
    );
    println!("{:<14} {:>9} {:>9} {:>9}", "", "min", "median", "max");
    let rows: [(&str, Figure); 6] = [
        ("on wall s", |p| p.0.wall_s),
        ("off wall s", |p| p.1.wall_s),
        ("on cpu s", |p| p.0.cpu_s),
        ("off cpu s", |p| p.1.cpu_s),
        ("wall on/off", |p| p.0.wall_s / p.1.wall_s),
        ("cpu on/off", |p| p.0.cpu_s / p.1.cpu_s),
    ];
    for (name, f) in rows {
        let (min, median, max) = spread(runs.iter().map(f).collect());
        println!("{name:<14} {min:>9.3} {median:>9.3} {max:>9.3}");
    }
    println!(
        "recording.mcap: {bytes} bytes ({:.1} MB)",
        bytes as f64 / 1e6
    );
    Ok(())
}

/// The paper scenario, changed by `edit`, written into `dir` with its robot path made
/// absolute (the file's own path is relative to `scenarios/`).
fn scenario_copy(
    root: &Path,
    dir: &Path,
    tag: &str,
    edit: impl Fn(&str) -> String,
) -> Result<PathBuf> {
    let path = root.join("scenarios/paper_passivity.toml");
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let robots = root.join("robots");
    let relative = "robot = \"../robots/";
    ensure!(
        text.contains(relative) && text.contains("\nmcap = true\n"),
        "{}: expected `{relative}...` and `mcap = true`",
        path.display()
    );
    let text = edit(&text).replace(relative, &format!("robot = \"{}/", robots.display()));
    let out = dir.join(format!("paper_passivity_{tag}.toml"));
    std::fs::write(&out, text).with_context(|| format!("writing {}", out.display()))?;
    Ok(out)
}

/// Runs `launcher sim` once into `out` (an earlier run's files replaced) and times it: wall
/// clock around the child, CPU from the kernel's account of the waited-for child.
fn run(launcher: &Path, scenario: &Path, out: &Path) -> Result<Run> {
    let before = children_cpu_s();
    let start = Instant::now();
    let status = Command::new(launcher)
        .arg("sim")
        .arg(scenario)
        .args(["--no-figures", "--force", "--out"])
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .with_context(|| format!("starting {}", launcher.display()))?;
    let wall_s = start.elapsed().as_secs_f64();
    if !status.success() {
        bail!(
            "{} sim {}: {status}",
            launcher.display(),
            scenario.display()
        );
    }
    Ok(Run {
        wall_s,
        cpu_s: children_cpu_s() - before,
    })
}

/// User and system seconds of every child waited for so far.
fn children_cpu_s() -> f64 {
    // SAFETY: getrusage writes the struct it is given and nothing else.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: RUSAGE_CHILDREN with a valid pointer.
    unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut u) };
    let t = |v: libc::timeval| v.tv_sec as f64 + v.tv_usec as f64 * 1e-6;
    t(u.ru_utime) + t(u.ru_stime)
}

/// Min, median (the mean of the middle two for an even count) and max.
fn spread(mut v: Vec<f64>) -> (f64, f64, f64) {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let median = if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    };
    (v[0], median, v[n - 1])
}
