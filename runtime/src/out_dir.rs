//! One output folder per run, never mixed: a fresh `out/<scenario>-<UTC time>/` by default; a
//! folder given with `--out` that holds files of an earlier run is refused unless `--force`,
//! which removes those files (and nothing else) first.

use crate::usage::UsageError;
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

/// Every file `launcher sim`, `run` and `sweep` write into an output folder.
pub const RUN_FILES: [&str; 7] = [
    // The summary's room while a run goes on (`sim::summary_room`), left by a killed run.
    sim::summary_room::ROOM_FILE,
    "recording.csv",
    "recording.mcap",
    "summary.json",
    "fig_errors.png",
    "fig_energy.png",
    "fig_pc.png",
];
pub const SWEEP_FILES: [&str; 3] = ["sweep.json", "sweep_pc_off.png", "sweep_pc_on.png"];

/// The parent of the default output folders.
pub const DEFAULT_ROOT: &str = "out";

/// `YYYYMMDDTHHMMSSZ` of a Unix time (s), UTC.
pub fn utc_stamp(unix_s: u64) -> String {
    let (days, secs) = ((unix_s / 86_400) as i64, unix_s % 86_400);
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}{m:02}{d:02}T{:02}{:02}{:02}Z",
        secs / 3600,
        secs / 60 % 60,
        secs % 60
    )
}

/// Prepares the folder of a run: `out` as given (refused if it holds any of `ours` unless
/// `force`, which removes them), or a fresh `root/<name>-<time>` when `out` is `None`. The
/// folder exists and is writable on return.
pub fn prepare(out: Option<&Path>, name: &str, force: bool, ours: &[&str]) -> Result<PathBuf> {
    let dir = match out {
        Some(dir) => {
            let found: Vec<&str> = ours
                .iter()
                .copied()
                .filter(|f| dir.join(f).exists())
                .collect();
            if !found.is_empty() {
                if !force {
                    return Err(UsageError(format!(
                        "--out {}: holds an earlier run ({}); pass --force to replace its files, \
                         or leave out --out to write a fresh folder under {DEFAULT_ROOT}/",
                        dir.display(),
                        found.join(", ")
                    ))
                    .into());
                }
                for f in found {
                    let p = dir.join(f);
                    std::fs::remove_file(&p)
                        .with_context(|| format!("--force: cannot remove {}", p.display()))?;
                }
            }
            std::fs::create_dir_all(dir).map_err(|e| {
                UsageError(format!(
                    "--out {}: cannot create the output folder: {e}",
                    dir.display()
                ))
            })?;
            dir.to_path_buf()
        }
        None => fresh(Path::new(DEFAULT_ROOT), name)?,
    };
    let probe = dir.join(".launcher-write-check");
    std::fs::write(&probe, b"").map_err(|e| {
        UsageError(format!(
            "--out {}: cannot write in the output folder: {e}",
            dir.display()
        ))
    })?;
    let _ = std::fs::remove_file(&probe);
    Ok(dir)
}

/// A new folder `root/<name>-<time>` (`-2`, `-3`, ... appended if that second is taken).
fn fresh(root: &Path, name: &str) -> Result<PathBuf> {
    std::fs::create_dir_all(root).map_err(|e| {
        UsageError(format!(
            "{}: cannot create the output folder: {e}",
            root.display()
        ))
    })?;
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let base = format!("{name}-{}", utc_stamp(now));
    for n in 1..1000 {
        let dir = if n == 1 {
            root.join(&base)
        } else {
            root.join(format!("{base}-{n}"))
        };
        match std::fs::create_dir(&dir) {
            Ok(()) => return Ok(dir),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => {
                return Err(UsageError(format!(
                    "{}: cannot create the output folder: {e}",
                    dir.display()
                ))
                .into());
            }
        }
    }
    Err(UsageError(format!(
        "{}: no free folder name for {base}",
        root.display()
    ))
    .into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stamps_are_utc_calendar_times() {
        assert_eq!(utc_stamp(0), "19700101T000000Z");
        assert_eq!(utc_stamp(951_782_400), "20000229T000000Z");
        assert_eq!(utc_stamp(1_797_321_599), "20261215T075959Z");
    }

    #[test]
    fn a_folder_of_an_earlier_run_is_refused_or_cleared_of_our_files_only() {
        let dir = std::env::temp_dir().join(format!("out-dir-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("dir");
        std::fs::write(dir.join("summary.json"), "{}").expect("write");
        std::fs::write(dir.join("notes.txt"), "mine").expect("write");
        let e = prepare(Some(&dir), "x", false, &RUN_FILES).expect_err("refused");
        assert!(e.downcast_ref::<UsageError>().is_some());
        let text = e.to_string();
        assert!(text.contains("earlier run (summary.json)") && text.contains("--force"));
        prepare(Some(&dir), "x", true, &RUN_FILES).expect("forced");
        assert!(!dir.join("summary.json").exists() && dir.join("notes.txt").exists());
        // Fresh folders never collide.
        let root = dir.join("root");
        let a = fresh(&root, "paper").expect("a");
        let b = fresh(&root, "paper").expect("b");
        assert_ne!(a, b);
        assert!(
            a.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with("paper-20"))
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
