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
    /// The errors grew without bound (or became non-finite).
    Diverged,
}

impl Verdict {
    /// All verdicts, in legend order.
    pub const ALL: [Verdict; 3] = [Verdict::Converged, Verdict::Bounded, Verdict::Diverged];

    /// The serde name: `"converged"`, `"bounded"` or `"diverged"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Converged => "converged",
            Verdict::Bounded => "bounded",
            Verdict::Diverged => "diverged",
        }
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Result of one run of the sweep.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepCell {
    /// Outcome class.
    pub verdict: Verdict,
    /// Final error norm; may be non-finite. JSON has no NaN, so `null`
    /// (what `serde_json` writes for NaN/inf) is read back as NaN.
    #[serde(deserialize_with = "f64_or_nan")]
    pub final_error: f64,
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

fn f64_or_nan<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serde_names_and_nan_round_trip() {
        let cell = SweepCell {
            verdict: Verdict::Diverged,
            final_error: f64::NAN,
        };
        let json = serde_json::to_string(&cell).unwrap();
        assert_eq!(json, r#"{"verdict":"diverged","final_error":null}"#);
        let back: SweepCell = serde_json::from_str(&json).unwrap();
        assert!(back.final_error.is_nan());
        let v: Vec<Verdict> = serde_json::from_str(r#"["converged","bounded"]"#).unwrap();
        assert_eq!(v, [Verdict::Converged, Verdict::Bounded]);
        assert_eq!(Verdict::Bounded.to_string(), "bounded");
    }
}
