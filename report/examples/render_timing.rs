//! Writes a synthetic recording (default 300 000 rows = 300 s at 1 kHz, with
//! extra unknown columns), times `render_run` on it, and draws a demo sweep.
//!
//! `cargo run --release -p report --example render_timing [DIR] [ROWS]`
//! (ROWS = `existing` reuses `DIR/recording.csv`).

use std::fmt::Write as _;
use std::io::Write as _;
use std::time::Instant;

use report::{SweepCell, SweepGrid, Verdict, render_run_titled, render_sweep, required_columns};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let dir = args.next().map_or_else(
        || std::env::temp_dir().join(format!("report_timing_{}", std::process::id())),
        Into::into,
    );
    let rows_arg = args.next();
    std::fs::create_dir_all(&dir)?;
    if rows_arg.as_deref() != Some("existing") {
        let rows: usize = rows_arg.map_or(Ok(300_000), |s| s.parse())?;
        write_recording(&dir, rows)?;
    }
    let bytes = std::fs::metadata(dir.join("recording.csv"))?.len();

    time_render(&dir, bytes)?;
    render_demo_sweep(&dir)
}

fn write_recording(dir: &std::path::Path, rows: usize) -> Result<(), Box<dyn std::error::Error>> {
    let mut cols: Vec<String> = (1..=7).map(|i| format!("q_{i}")).collect();
    cols.extend((1..=7).map(|i| format!("tau_{i}")));
    cols.extend(required_columns().iter().map(|s| s.to_string()));
    cols.extend(["f_b_x_N", "f_b_y_N", "f_b_z_N"].map(String::from));
    let mut out = std::io::BufWriter::new(std::fs::File::create(dir.join("recording.csv"))?);
    writeln!(out, "{}", cols.join(","))?;
    let mut line = String::new();
    for r in 0..rows {
        line.clear();
        let t = r as f64 * 1e-3;
        for (k, c) in cols.iter().enumerate() {
            if k > 0 {
                line.push(',');
            }
            let kf = k as f64;
            let v = if c == "t_s" {
                t
            } else if r == rows / 3 {
                f64::NAN
            } else if c.starts_with("e_obs") {
                (0.5 + 0.1 * kf) * (1.0 - (-t / 20.0).exp()) - 0.01 * kf * t
                    + 0.05 * (3.0 * t).sin()
            } else if c.starts_with("f_pc") {
                let hold = (t * 2.0).floor() / 2.0;
                (-hold / 60.0).exp() * (hold * (0.2 + 0.05 * kf)).sin() * (1.0 + 0.5 * kf)
            } else {
                0.05 * (1.0 + 0.1 * kf) * (-t / 60.0).exp() * (t * (0.2 + 0.07 * kf)).sin()
            };
            write!(line, "{v}")?;
        }
        writeln!(out, "{line}")?;
    }
    out.flush()?;
    Ok(())
}

fn time_render(dir: &std::path::Path, bytes: u64) -> Result<(), Box<dyn std::error::Error>> {
    let start = Instant::now();
    let cols = required_columns();
    let mut sum = 0.0;
    let n = report::read_columns(&dir.join("recording.csv"), &cols, |row| sum += row[0])?;
    println!(
        "read_columns alone: {n} rows in {:.3} s (checksum {sum:.1})",
        start.elapsed().as_secs_f64()
    );

    let start = Instant::now();
    let written = render_run_titled(dir, "synthetic 300 s run")?;
    let elapsed = start.elapsed();
    println!(
        "render_run: {n} rows, {:.1} MB, {} figures in {:.3} s",
        bytes as f64 / 1e6,
        written.len(),
        elapsed.as_secs_f64()
    );
    Ok(())
}

fn render_demo_sweep(dir: &std::path::Path) -> Result<(), Box<dyn std::error::Error>> {
    let x = vec![0.001, 0.01, 0.1, 1.0, 10.0, 100.0];
    let y = vec![0.5, 1.0, 1.5, 2.0, 2.5];
    let mut cells = Vec::new();
    for (j, &yj) in y.iter().enumerate() {
        for (i, &xi) in x.iter().enumerate() {
            let s = i + j;
            let verdict = match s {
                0..=3 => Verdict::Converged,
                4..=5 => Verdict::Bounded,
                _ => Verdict::Diverged,
            };
            let final_error = if (i, j) == (5, 4) {
                f64::NAN
            } else {
                10f64.powi(s as i32 - 6) * (1.0 + 0.3 * i as f64)
            };
            cells.push(SweepCell {
                x: xi,
                y: yj,
                verdict: Some(verdict),
                settled_error_ratio: Some(final_error),
                max_error_ratio: Some(final_error),
            });
        }
    }
    let grid = SweepGrid {
        x_label: "T_b [s]".into(),
        y_label: "K_b scale [-]".into(),
        x,
        y,
        cells,
    };
    let start = Instant::now();
    render_sweep(&grid, "Sweep: base period vs. gain", &dir.join("sweep.png"))?;
    println!("render_sweep: {:.3} s", start.elapsed().as_secs_f64());
    println!("output in {}", dir.display());
    Ok(())
}
