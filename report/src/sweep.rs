//! Data model of a parameter sweep, as exchanged with the sweep runner (serde).

use serde::{Deserialize, Deserializer, Serialize};

/// Outcome class of one sweep run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// The errors went to (near) zero.
    Converged,
    /// The errors stayed bounded without converging.
    Bounded,
    /// Not converged, and the error envelope grows (the run's verdict rule).
    Growing,
    /// The errors grew without bound (or became non-finite).
    Diverged,
    /// The run was shorter than its settle window: not judged.
    #[serde(rename = "too_short")]
    TooShort,
}

impl Verdict {
    /// All verdicts, in legend order.
    pub const ALL: [Verdict; 5] = [
        Verdict::Converged,
        Verdict::Bounded,
        Verdict::Growing,
        Verdict::Diverged,
        Verdict::TooShort,
    ];

    /// The serde name: `"converged"`, `"bounded"`, `"growing"`, `"diverged"` or `"too_short"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Converged => "converged",
            Verdict::Bounded => "bounded",
            Verdict::Growing => "growing",
            Verdict::Diverged => "diverged",
            Verdict::TooShort => "too_short",
        }
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Result of one run of the sweep (one cell of `sweep.json`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepCell {
    /// The cell's x and y parameter values.
    pub x: f64,
    pub y: f64,
    /// Outcome class; `None` (JSON `null`) for a cell that was not run (an interrupted sweep).
    pub verdict: Option<Verdict>,
    /// The worst settled error relative to its initial value: the largest of the base's and
    /// the end effector's position and rotation errors over the settle window, each divided by
    /// its (floored) initial value, as the verdict rule judges it. `None` where not measured
    /// (the divergence guard stopped the run before its settle window, or the cell was not
    /// run). JSON has no NaN: a non-finite value is written `null` too.
    #[serde(deserialize_with = "opt_f64")]
    pub settled_error_ratio: Option<f64>,
    /// The worst error over the whole run relative to its initial value, likewise.
    #[serde(deserialize_with = "opt_f64")]
    pub max_error_ratio: Option<f64>,
}

impl SweepCell {
    /// A cell of an interrupted sweep that was not run.
    pub fn not_run(x: f64, y: f64) -> Self {
        SweepCell {
            x,
            y,
            verdict: None,
            settled_error_ratio: None,
            max_error_ratio: None,
        }
    }
}

/// A two-parameter sweep: `cells[j * x.len() + i]` is the run at `(x[i], y[j])`
/// (row-major, y outer, x inner). `x` and `y` must be finite and strictly increasing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepGrid {
    /// Name (and unit) of the x parameter.
    pub x_label: String,
    /// Name (and unit) of the y parameter.
    pub y_label: String,
    /// x grid values.
    pub x: Vec<f64>,
    /// y grid values.
    pub y: Vec<f64>,
    /// One cell per (y, x) pair, y outer.
    pub cells: Vec<SweepCell>,
}

fn opt_f64<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    Option::<f64>::deserialize(d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serde_names_and_null_round_trip() {
        let cell = SweepCell {
            x: 0.5,
            y: 2.0,
            verdict: Some(Verdict::Diverged),
            settled_error_ratio: None,
            max_error_ratio: Some(f64::NAN),
        };
        let json = serde_json::to_string(&cell).unwrap();
        assert_eq!(
            json,
            r#"{"x":0.5,"y":2.0,"verdict":"diverged","settled_error_ratio":null,"max_error_ratio":null}"#
        );
        let back: SweepCell = serde_json::from_str(&json).unwrap();
        assert_eq!(
            (back.verdict, back.settled_error_ratio),
            (Some(Verdict::Diverged), None)
        );
        let v: Vec<Verdict> = serde_json::from_str(r#"["converged","bounded"]"#).unwrap();
        assert_eq!(v, [Verdict::Converged, Verdict::Bounded]);
        assert_eq!(Verdict::Bounded.to_string(), "bounded");
        for v in Verdict::ALL {
            let json = serde_json::to_string(&v).unwrap();
            assert_eq!(json, format!("\"{v}\""));
            assert_eq!(serde_json::from_str::<Verdict>(&json).unwrap(), v);
        }
        assert_eq!(SweepCell::not_run(1.0, 2.0).verdict, None);
    }
}
