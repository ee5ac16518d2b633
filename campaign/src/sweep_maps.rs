//! A sweep's maps, as `sweep.json` holds them: the cells of each map (the passivity controller
//! off, on, and with `--budget` on the spring budget) over the grid's `x` (`T_b`) and `y`, in the
//! order they run; and each map as the `report` crate draws it.

use crate::PcVariant;
use report::{SweepCell, SweepGrid};
use serde::Serialize;

/// `sweep.json`.
#[derive(Serialize)]
pub struct SweepMaps {
    pub scenario: String,
    /// `true` when a signal stopped the sweep: cells not run have `verdict: null`.
    pub partial: bool,
    /// Runs done, of all runs of both maps.
    pub runs_done: usize,
    pub runs_total: usize,
    pub x_label: String,
    pub y_label: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// The order of the cell lists (each cell also carries its own `x` and `y`).
    pub order: &'static str,
    pub pc_off: Vec<SweepCell>,
    pub pc_on: Vec<SweepCell>,
    /// With `--budget`: the PC on the spring budget; `null` when not run.
    pub pc_budget: Option<Vec<SweepCell>>,
}

impl SweepMaps {
    /// Each map: its file name, its cells as a grid, its title.
    pub fn grids(&self) -> Vec<(&'static str, SweepGrid, &'static str)> {
        let mut maps = vec![
            ("sweep_pc_off.png", &self.pc_off, "passivity controller off"),
            ("sweep_pc_on.png", &self.pc_on, "passivity controller on"),
        ];
        if let Some(cells) = &self.pc_budget {
            maps.push((
                "sweep_pc_budget.png",
                cells,
                "passivity controller on, spring budget",
            ));
        }
        maps.into_iter()
            .map(|(file, cells, title)| {
                let grid = SweepGrid {
                    x_label: self.x_label.clone(),
                    y_label: self.y_label.clone(),
                    x: self.x.clone(),
                    y: self.y.clone(),
                    cells: cells.clone(),
                };
                (file, grid, title)
            })
            .collect()
    }
}

/// The runs, `(cell, PC variant)`: every cell PC off, then PC on, then (with `--budget`) on
/// the spring budget.
pub fn sweep_tasks(cells: usize, budget: bool) -> Vec<(usize, PcVariant)> {
    let mut variants = vec![PcVariant::Off, PcVariant::On];
    if budget {
        variants.push(PcVariant::Budget);
    }
    variants
        .into_iter()
        .flat_map(|pc| (0..cells).map(move |i| (i, pc)))
        .collect()
}

/// The cells of every map in run order (each map's cells row-major, the maps in the order of
/// `variants`), the ones a signal left undone as not run; the first failed cell's error.
pub fn gather<E>(
    results: Vec<Option<Result<SweepCell, E>>>,
    tasks: &[(usize, PcVariant)],
    at: impl Fn(usize) -> (f64, f64),
) -> Result<Vec<SweepCell>, E> {
    let mut cells = Vec::with_capacity(results.len());
    for (t, r) in results.into_iter().enumerate() {
        let (x, y) = at(tasks[t].0);
        cells.push(match r {
            Some(r) => r?,
            None => SweepCell::not_run(x, y),
        });
    }
    Ok(cells)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_maps_run_one_after_the_other_and_a_cell_not_run_is_said_so() {
        let tasks = sweep_tasks(2, true);
        assert_eq!(
            tasks,
            [
                (0, PcVariant::Off),
                (1, PcVariant::Off),
                (0, PcVariant::On),
                (1, PcVariant::On),
                (0, PcVariant::Budget),
                (1, PcVariant::Budget)
            ]
        );
        let ran = SweepCell::not_run(9.0, 9.0);
        let mut results: Vec<Option<Result<SweepCell, ()>>> = vec![None; 6];
        results[2] = Some(Ok(ran));
        let cells = gather(results, &tasks, |i| (i as f64, 0.5)).unwrap();
        assert_eq!(cells[2], ran);
        assert_eq!(cells[5], SweepCell::not_run(1.0, 0.5));
        let mut failed: Vec<Option<Result<SweepCell, ()>>> = vec![None; 6];
        failed[4] = Some(Err(()));
        assert!(gather(failed, &tasks, |i| (i as f64, 0.5)).is_err());
    }
}
