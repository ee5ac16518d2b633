//! End-to-end tests: write synthetic recordings / sweeps, render, decode the PNGs.

#![allow(clippy::unwrap_used)]

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use report::{
    ReportError, SweepCell, SweepGrid, Verdict, render_run, render_run_titled, render_sweep,
    required_columns,
};

fn unique_dir(name: &str) -> PathBuf {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    let dir =
        std::env::temp_dir().join(format!("report_test_{name}_{}_{nanos}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Synthetic recording: decaying sines for errors, ramps for energies, a 2 Hz
/// staircase for the PC wrench, extra unknown columns, one all-NaN row and one
/// row of infinities.
fn write_recording(dir: &Path, rows: usize, skip: Option<&str>) {
    let mut cols: Vec<&str> = vec!["q_1", "tau_1"];
    cols.extend(required_columns().into_iter().rev());
    cols.push("f_b_x_N");
    cols.retain(|c| Some(*c) != skip);
    let mut body = cols.join(",");
    body.push('\n');
    for r in 0..rows {
        let t = r as f64 * 1e-3;
        for (k, c) in cols.iter().enumerate() {
            if k > 0 {
                body.push(',');
            }
            let kf = k as f64;
            let v = if r == rows / 2 {
                f64::NAN
            } else if r == rows / 2 + 7 && *c != "t_s" {
                f64::INFINITY
            } else if *c == "t_s" {
                t
            } else if c.starts_with("e_obs") {
                (1.0 + kf) * (1.0 - (-t / 3.0).exp()) - 0.2 * t + 0.05 * (7.0 * t).sin()
            } else if c.starts_with("f_pc") {
                let hold = (t * 2.0).floor() / 2.0;
                3.0 * (-hold / 4.0).exp() * (hold * (1.0 + kf)).cos()
            } else {
                0.1 * (-t / 5.0).exp() * (t * (0.5 + 0.3 * kf)).sin()
            };
            write!(body, "{v}").unwrap();
        }
        body.push('\n');
    }
    std::fs::write(dir.join("recording.csv"), body).unwrap();
}

/// What a decoded PNG looks like.
struct Inspection {
    size: (u32, u32),
    /// Fraction of pixels that are not pure white.
    ink: f64,
    /// Pixels with clearly saturated colour (lines, cells), not grey text.
    coloured: usize,
    pixels: Vec<[u8; 3]>,
}

impl Inspection {
    fn has(&self, rgb: [u8; 3]) -> bool {
        self.pixels.contains(&rgb)
    }
}

fn inspect(path: &Path) -> Inspection {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let frame = reader.next_frame(&mut buf).unwrap();
    assert_eq!(
        (frame.color_type, frame.bit_depth),
        (png::ColorType::Rgb, png::BitDepth::Eight),
        "{}",
        path.display()
    );
    let (w, h) = (frame.width, frame.height);
    let img: Vec<[u8; 3]> = buf[..frame.buffer_size()]
        .chunks_exact(3)
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    let mut non_white = 0usize;
    let mut coloured = 0usize;
    for p in &img {
        let [r, g, b] = *p;
        if (r, g, b) != (255, 255, 255) {
            non_white += 1;
        }
        let (mx, mn) = (r.max(g).max(b), r.min(g).min(b));
        if mx - mn > 80 {
            coloured += 1;
        }
    }
    Inspection {
        size: (w, h),
        ink: non_white as f64 / f64::from(w * h),
        coloured,
        pixels: img,
    }
}

#[test]
fn renders_the_three_run_figures() {
    let dir = unique_dir("run");
    write_recording(&dir, 20_000, None);
    let paths = render_run_titled(&dir, "synthetic run").unwrap();
    let names: Vec<_> = paths
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["fig_errors.png", "fig_energy.png", "fig_pc.png"]);
    let sizes = [(1600, 1900), (1600, 1300), (1200, 900)];
    for (path, size) in paths.iter().zip(sizes) {
        assert_eq!(path.parent(), Some(dir.as_path()));
        let png = inspect(path);
        assert_eq!(png.size, size, "{}", path.display());
        assert!(
            png.ink > 0.03,
            "{} looks blank: {}",
            path.display(),
            png.ink
        );
        assert!(
            png.coloured > 5_000,
            "{}: {} coloured",
            path.display(),
            png.coloured
        );
        // The three component colours are all drawn.
        for rgb in [[214, 39, 40], [44, 160, 44], [31, 119, 180]] {
            assert!(png.has(rgb), "{} lacks {rgb:?}", path.display());
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The log-scale half of `fig_errors.png` (its lower two rows) has the error lines drawn;
/// a recording without the true energy (a run through the hardware bridge) gets
/// `fig_energy.png` without the four panels that would say "no finite data" (one row left).
#[test]
fn errors_on_a_log_scale_and_no_empty_panels_for_a_bridge_run() {
    let dir = unique_dir("bridge");
    write_recording(&dir, 5_000, None);
    // The true energy not measured: NaN in every row, as the bridge records it.
    let text = std::fs::read_to_string(dir.join("recording.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let mut out = header.join(",");
    for l in lines {
        out.push('\n');
        let row: Vec<&str> = l
            .split(',')
            .zip(&header)
            .map(|(v, c)| if c.starts_with("e_true") { "NaN" } else { v })
            .collect();
        out.push_str(&row.join(","));
    }
    out.push('\n');
    std::fs::write(dir.join("recording.csv"), out).unwrap();
    let paths = render_run_titled(&dir, "bridge run").unwrap();
    let errors = inspect(&paths[0]);
    let (w, h) = errors.size;
    let lower: Vec<&[u8; 3]> = errors.pixels[(w * h / 2) as usize..].iter().collect();
    for rgb in [[214, 39, 40], [44, 160, 44], [31, 119, 180]] {
        assert!(
            lower.iter().any(|p| **p == rgb),
            "the log panels lack {rgb:?}"
        );
    }
    let energy = inspect(&paths[1]);
    assert_eq!(
        energy.size,
        (1600, 60 + (1300 - 60) / 3),
        "one row of panels"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn header_only_and_truncated_recordings_are_refused_with_file_and_line() {
    let dir = unique_dir("empty");
    write_recording(&dir, 0, None);
    let err = render_run(&dir).unwrap_err();
    assert!(matches!(err, ReportError::NoRows { .. }), "{err:?}");
    assert!(
        err.to_string()
            .contains("recording.csv has a header and no data rows"),
        "{err}"
    );
    // A recording cut inside its last row, as a killed plant leaves it.
    write_recording(&dir, 50, None);
    let csv = dir.join("recording.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    std::fs::write(&csv, &text[..text.len() - 9]).unwrap();
    let err = render_run(&dir).unwrap_err();
    assert!(
        matches!(err, ReportError::Truncated { line: 51, .. }),
        "{err:?}"
    );
    assert!(err.to_string().contains("line 51 of"), "{err}");
    assert!(!dir.join("fig_errors.png").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn huge_values_do_not_break_drawing() {
    let dir = unique_dir("huge");
    let cols = required_columns();
    let mut body = cols.join(",");
    body.push('\n');
    for r in 0..100 {
        let v = if r % 2 == 0 { 1e300 } else { -f64::MAX };
        let row: Vec<String> = cols
            .iter()
            .map(|c| {
                if *c == "t_s" {
                    format!("{}", r as f64)
                } else {
                    format!("{v}")
                }
            })
            .collect();
        body.push_str(&row.join(","));
        body.push('\n');
    }
    std::fs::write(dir.join("recording.csv"), body).unwrap();
    assert_eq!(render_run(&dir).unwrap().len(), 3);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn missing_column_is_named() {
    let dir = unique_dir("missing");
    write_recording(&dir, 10, Some("e_obs_x_J"));
    let err = render_run(&dir).unwrap_err();
    assert!(matches!(err, ReportError::MissingColumn { .. }), "{err:?}");
    let msg = err.to_string();
    let csv = dir.join("recording.csv");
    assert_eq!(
        msg,
        format!("missing column `e_obs_x_J` in {}", csv.display())
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_number_is_located() {
    let dir = unique_dir("bad");
    write_recording(&dir, 30, None);
    let csv = dir.join("recording.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    let header = text.lines().next().unwrap();
    let t_index = header.split(',').position(|c| c == "t_s").unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut fields: Vec<String> = lines[16].split(',').map(str::to_string).collect();
    fields[t_index] = "0.01x".to_string();
    lines[16] = fields.join(","); // line 17 counting the header as line 1
    std::fs::write(&csv, lines.join("\n")).unwrap();
    let err = render_run(&dir).unwrap_err();
    let msg = err.to_string();
    assert!(
        matches!(err, ReportError::BadNumber { line: 17, .. }),
        "{err:?}"
    );
    assert!(msg.contains("at line 17 column `t_s`"), "{msg}");
    assert!(msg.contains(&csv.display().to_string()), "{msg}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn missing_recording_is_an_io_error() {
    let dir = unique_dir("nofile");
    let err = render_run(&dir).unwrap_err();
    assert!(matches!(err, ReportError::Io { .. }), "{err:?}");
    assert!(err.to_string().contains("recording.csv"));
    std::fs::remove_dir_all(&dir).unwrap();
}

fn demo_grid() -> SweepGrid {
    let x = vec![1e-3, 1e-2, 1e-1, 1.0, 10.0, 100.0];
    let y = vec![0.5, 1.0, 1.5, 2.0, 2.5];
    let mut cells = Vec::new();
    for (j, _) in y.iter().enumerate() {
        for (i, _) in x.iter().enumerate() {
            let s = i + j;
            let verdict = match s {
                0..=3 => Verdict::Converged,
                4..=5 => Verdict::Bounded,
                _ => Verdict::Diverged,
            };
            let final_error = match (i, j) {
                (5, 4) => f64::NAN,
                (4, 4) => f64::INFINITY,
                _ => 10f64.powi(s as i32 - 6),
            };
            cells.push(SweepCell {
                x: x[i],
                y: y[j],
                verdict: Some(verdict),
                settled_error_ratio: Some(final_error),
                max_error_ratio: Some(final_error),
            });
        }
    }
    SweepGrid {
        x_label: "T_b [s]".to_string(),
        y_label: "K_b scale [-]".to_string(),
        x,
        y,
        cells,
    }
}

#[test]
fn renders_a_sweep_heat_map() {
    let dir = unique_dir("sweep");
    let path = dir.join("sweep.png");
    render_sweep(&demo_grid(), "demo sweep", &path).unwrap();
    let png = inspect(&path);
    assert_eq!(png.size, report::SWEEP_SIZE);
    assert!(png.ink > 0.2, "{}", png.ink);
    assert!(png.coloured > 50_000, "{}", png.coloured);
    // Verdict colours, the non-finite grey, and both ends of the colour map.
    for rgb in [
        [44, 160, 44],
        [240, 170, 30],
        [200, 35, 35],
        [185, 185, 185],
        [68, 1, 84],
        [253, 231, 37],
    ] {
        assert!(png.has(rgb), "missing {rgb:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sweep_grid_is_validated_and_serialisable() {
    let dir = unique_dir("sweep_bad");
    let path = dir.join("sweep.png");
    let mut grid = demo_grid();
    let json = serde_json::to_string(&grid).unwrap();
    let back: SweepGrid = serde_json::from_str(&json).unwrap();
    assert_eq!(back.cells.len(), 30);
    // NaN is written as JSON null: not measured.
    assert_eq!(back.cells[29].settled_error_ratio, None);
    grid.cells.pop();
    let err = render_sweep(&grid, "", &path).unwrap_err();
    assert!(matches!(err, ReportError::InvalidGrid { .. }), "{err:?}");
    assert!(
        err.to_string()
            .contains("29 cells for 6 x values by 5 y values"),
        "{err}"
    );
    let mut grid = demo_grid();
    grid.x.swap(0, 1);
    assert!(render_sweep(&grid, "", &path).is_err());
    assert!(!path.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Two maps on one colour scale: the range spans both maps' errors, and a map drawn on it
/// differs from the same map on its own range (its colours moved).
#[test]
fn sweep_maps_can_share_one_colour_scale() {
    let a = demo_grid();
    let mut b = demo_grid();
    for c in &mut b.cells {
        c.settled_error_ratio = c.settled_error_ratio.map(|v| v * 1e3);
    }
    let own = |g: &SweepGrid| report::shared_error_range([g]).unwrap();
    let (lo_a, hi_a) = own(&a);
    let (lo_b, hi_b) = own(&b);
    assert_eq!(
        report::shared_error_range([&a, &b]),
        Some((lo_a.min(lo_b), hi_a.max(hi_b)))
    );
    let dir = unique_dir("shared");
    let (p_own, p_shared) = (dir.join("own.png"), dir.join("shared.png"));
    render_sweep(&a, "own", &p_own).unwrap();
    let range = report::shared_error_range([&a, &b]);
    report::render_sweep_scaled(&a, "own", &p_shared, range).unwrap();
    assert_ne!(inspect(&p_own).pixels, inspect(&p_shared).pixels);
    std::fs::remove_dir_all(&dir).unwrap();
}
