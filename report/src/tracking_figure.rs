//! `fig_tracking.png` — the tracking case: the end effector's and the base's reference against
//! the actual motion (world), drawn only when a reference moves (the recording's `*_ref_*`
//! columns vary), and the tracking error between them (`fig_errors.png` has the errors on a
//! log scale too).

use std::path::{Path, PathBuf};

use crate::csv_reader::read_columns;
use crate::decimate::MinMaxDecimator;
use crate::error::ReportError;
use crate::run_figures::{
    FigureSpec, PanelSpec, RECORDING_FILE,
    Source::{Column, Difference},
    columns_of, draw_figure, heading, line_sources_of, time_range,
};

const MAX_BUCKETS: usize = 2048;

const TRACKING: [FigureSpec; 1] = [FigureSpec {
    file: "fig_tracking.png",
    heading: "Reference, actual and tracking error",
    size: (1600, 1450),
    grid: (3, 2),
    panels: &[
        PanelSpec {
            caption: "End-effector position, reference",
            y_desc: "position [m]",
            log: false,
            series: [
                (Column("ee_ref_x_m"), "x"),
                (Column("ee_ref_y_m"), "y"),
                (Column("ee_ref_z_m"), "z"),
            ],
        },
        PanelSpec {
            caption: "End-effector position, actual (reference - error)",
            y_desc: "position [m]",
            log: false,
            series: [
                (Difference("ee_ref_x_m", "ee_err_x_m"), "x"),
                (Difference("ee_ref_y_m", "ee_err_y_m"), "y"),
                (Difference("ee_ref_z_m", "ee_err_z_m"), "z"),
            ],
        },
        PanelSpec {
            caption: "Base orientation quaternion, reference",
            y_desc: "quaternion",
            log: false,
            series: [
                (Column("base_ref_quat_x"), "x"),
                (Column("base_ref_quat_y"), "y"),
                (Column("base_ref_quat_z"), "z"),
            ],
        },
        PanelSpec {
            caption: "Base orientation quaternion, actual",
            y_desc: "quaternion",
            log: false,
            series: [
                (Column("base_quat_x"), "x"),
                (Column("base_quat_y"), "y"),
                (Column("base_quat_z"), "z"),
            ],
        },
        PanelSpec {
            caption: "End-effector position error (reference - actual)",
            y_desc: "error [m]",
            log: false,
            series: [
                (Column("ee_err_x_m"), "x"),
                (Column("ee_err_y_m"), "y"),
                (Column("ee_err_z_m"), "z"),
            ],
        },
        PanelSpec {
            caption: "Base orientation error",
            y_desc: "error [rad]",
            log: false,
            series: [
                (Column("base_err_yaw_rad"), "yaw"),
                (Column("base_err_pitch_rad"), "pitch"),
                (Column("base_err_roll_rad"), "roll"),
            ],
        },
    ],
}];

/// The reference columns whose change over the run means a reference moves.
const MOVING: [&str; 14] = [
    "ee_ref_x_m",
    "ee_ref_y_m",
    "ee_ref_z_m",
    "ee_ref_quat_w",
    "ee_ref_quat_x",
    "ee_ref_quat_y",
    "ee_ref_quat_z",
    "base_ref_x_m",
    "base_ref_y_m",
    "base_ref_z_m",
    "base_ref_quat_w",
    "base_ref_quat_x",
    "base_ref_quat_y",
    "base_ref_quat_z",
];

/// Writes `dir/fig_tracking.png` from `dir/recording.csv` when a reference moves and returns
/// its path; `None` for a recording whose references are constant or that has no reference
/// columns (older recordings). Non-finite samples are skipped as in `render_run_titled`.
///
/// # Errors
/// As `render_run_titled`: a CSV problem or a drawing failure.
pub fn render_tracking_titled(dir: &Path, title: &str) -> Result<Option<PathBuf>, ReportError> {
    let csv = dir.join(RECORDING_FILE);
    let mut columns = columns_of(&TRACKING);
    for c in MOVING {
        if !columns.contains(&c) {
            columns.push(c);
        }
    }
    // Where each reference column is in a row (each name is read once).
    let moving_at: Vec<usize> = MOVING
        .iter()
        .filter_map(|c| columns.iter().position(|x| x == c))
        .collect();
    let lines = line_sources_of(&TRACKING, &columns);
    let mut decimator = MinMaxDecimator::new(lines.len(), MAX_BUCKETS);
    let mut values = vec![0.0; lines.len()];
    let mut start: Option<Vec<f64>> = None;
    let mut moving = false;
    let read = read_columns(&csv, &columns, |row| {
        for (v, line) in values.iter_mut().zip(&lines) {
            *v = line.value(row);
        }
        decimator.push(row[0], &values);
        match &start {
            None => start = Some(moving_at.iter().map(|&i| row[i]).collect()),
            Some(s) => {
                moving |= s
                    .iter()
                    .zip(&moving_at)
                    .any(|(a, &i)| *a != row[i] && row[i].is_finite())
            }
        }
    });
    match read {
        Err(ReportError::MissingColumn { .. }) => return Ok(None),
        Err(e) => return Err(e),
        Ok(_) if !moving => return Ok(None),
        Ok(_) => {}
    }
    let t_range = time_range(&decimator);
    let path = dir.join(TRACKING[0].file);
    let heading = heading(title, TRACKING[0].heading, None);
    draw_figure(&TRACKING[0], &path, &decimator, 0, t_range, &heading)?;
    Ok(Some(path))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fmt::Write;

    fn recording(dir: &Path, moving: bool) {
        let mut cols = columns_of(&TRACKING);
        for c in MOVING {
            if !cols.contains(&c) {
                cols.push(c);
            }
        }
        let mut text = cols.join(",");
        for k in 0..50 {
            let t = k as f64 * 0.1;
            text.push('\n');
            let row: Vec<String> = cols
                .iter()
                .map(|c| match *c {
                    "t_s" => t.to_string(),
                    "ee_ref_x_m" if moving => (0.3 * t).to_string(),
                    _ => "0.5".into(),
                })
                .collect();
            write!(text, "{}", row.join(",")).unwrap();
        }
        text.push('\n');
        std::fs::write(dir.join(RECORDING_FILE), text).unwrap();
    }

    #[test]
    fn drawn_only_when_a_reference_moves() {
        let dir = std::env::temp_dir().join(format!("i17_tracking_fig_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        recording(&dir, true);
        let p = render_tracking_titled(&dir, "t").unwrap().expect("drawn");
        assert!(std::fs::metadata(&p).unwrap().len() > 1000);
        std::fs::remove_file(&p).unwrap();
        recording(&dir, false);
        assert_eq!(render_tracking_titled(&dir, "t").unwrap(), None);
        std::fs::write(dir.join(RECORDING_FILE), "t_s,ee_err_x_m\n0,0\n").unwrap();
        assert_eq!(render_tracking_titled(&dir, "t").unwrap(), None);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
