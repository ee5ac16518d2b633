//! Axis geometry of one sweep parameter: where cells sit and how ticks read.
//!
//! Sweeps often step a rate or gain geometrically, so an axis whose values are
//! all positive and span more than one decade is drawn in log10 space; cell
//! borders lie halfway between neighbouring values (in that space) so every
//! cell is centred on its grid value, and ticks print the grid values
//! themselves rather than round numbers.

use crate::tick_format::compact;

/// Cell layout along one axis, in drawing coordinates (`log10(v)` or `v`).
#[derive(Debug, Clone)]
pub(crate) struct GridAxis {
    /// Whether drawing coordinates are `log10` of the values.
    pub log: bool,
    values: Vec<f64>,
    centers: Vec<f64>,
    /// `values.len() + 1` cell borders.
    pub edges: Vec<f64>,
}

impl GridAxis {
    /// Builds the axis; values must be non-empty, finite and strictly increasing.
    pub(crate) fn new(values: &[f64]) -> Result<Self, String> {
        if values.is_empty() {
            return Err("no grid values".to_string());
        }
        if values.iter().any(|v| !v.is_finite()) {
            return Err("non-finite grid value".to_string());
        }
        if values.windows(2).any(|w| w[0] >= w[1]) {
            return Err("grid values must be strictly increasing".to_string());
        }
        let (first, last) = (values[0], values[values.len() - 1]);
        let log = first > 0.0 && last / first > 10.0;
        let centers: Vec<f64> = if log {
            values.iter().map(|v| v.log10()).collect()
        } else {
            values.to_vec()
        };
        let edges = if let [c] = centers[..] {
            let h = if log || c == 0.0 { 0.5 } else { 0.5 * c.abs() };
            vec![c - h, c + h]
        } else {
            let n = centers.len();
            let mut e = Vec::with_capacity(n + 1);
            e.push(centers[0] - 0.5 * (centers[1] - centers[0]));
            e.extend(centers.windows(2).map(|w| 0.5 * (w[0] + w[1])));
            e.push(centers[n - 1] + 0.5 * (centers[n - 1] - centers[n - 2]));
            e
        };
        Ok(Self {
            log,
            values: values.to_vec(),
            centers,
            edges,
        })
    }

    /// Drawing-coordinate range covering every cell.
    pub(crate) fn range(&self) -> std::ops::Range<f64> {
        self.edges[0]..self.edges[self.edges.len() - 1]
    }

    /// Tick positions: the cell centres, thinned to at most `max_ticks`.
    pub(crate) fn ticks(&self, max_ticks: usize) -> Vec<f64> {
        let step = self.centers.len().div_ceil(max_ticks.max(1)).max(1);
        self.centers.iter().copied().step_by(step).collect()
    }

    /// Label of the grid value nearest to drawing coordinate `u`.
    pub(crate) fn label(&self, u: f64) -> String {
        let nearest = self
            .centers
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - u).abs().total_cmp(&(b.1 - u).abs()))
            .map_or(f64::NAN, |(i, _)| self.values[i]);
        compact(nearest, 3)
    }

    /// Width of cell `i` in drawing coordinates.
    pub(crate) fn width(&self, i: usize) -> f64 {
        self.edges[i + 1] - self.edges[i]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_and_linear() {
        let a = GridAxis::new(&[0.001, 0.01, 0.1, 1.0]).unwrap();
        assert!(a.log);
        assert!((a.edges[0] + 3.5).abs() < 1e-12 && (a.edges[4] - 0.5).abs() < 1e-12);
        assert_eq!(a.label(-2.1), "0.01");
        let b = GridAxis::new(&[1.0, 2.0, 5.0]).unwrap();
        assert!(!b.log);
        assert_eq!(b.edges, vec![0.5, 1.5, 3.5, 6.5]);
        let c = GridAxis::new(&[-1.0, 100.0]).unwrap();
        assert!(!c.log);
        let d = GridAxis::new(&[3.0]).unwrap();
        assert_eq!(d.range(), 1.5..4.5);
        assert!(GridAxis::new(&[]).is_err());
        assert!(GridAxis::new(&[1.0, 1.0]).is_err());
        assert!(GridAxis::new(&[1.0, f64::NAN]).is_err());
        let many: Vec<f64> = (0..50).map(f64::from).collect();
        assert_eq!(GridAxis::new(&many).unwrap().ticks(10).len(), 10);
    }
}
