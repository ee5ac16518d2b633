//! `[[disperse]]`: one parameter of the scenario and how it is drawn.

use serde::{Deserialize, Serialize};

/// How a draw `x` makes the parameter's value from its nominal `v`.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Apply {
    /// `x`.
    #[default]
    Set,
    /// `v * x` (relative dispersions: "within 10 %" is `uniform` 0.9 to 1.1).
    Scale,
    /// `v + x`.
    Add,
}

impl Apply {
    pub fn apply(self, nominal: f64, x: f64) -> f64 {
        match self {
            Apply::Set => x,
            Apply::Scale => nominal * x,
            Apply::Add => nominal + x,
        }
    }
}

/// One `[[disperse]]` entry as written.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Dispersion {
    /// The scenario key: `t_b_s`, `initial.ee_pos_error_m` (an array: each element drawn on
    /// its own), `initial.ee_pos_error_m[1]`, `channels.base_to_plant.delay_s`, or a model
    /// parameter `model.link.<link>.mass_kg` / `.com_m` / `.inertia_kgm2` (filled from the
    /// URDF where the scenario does not set it).
    pub key: String,
    /// `uniform` (`low`, `high`), `normal` (`mean`, `std`, optional `low`, `high`: truncated),
    /// `log_uniform` (`low`, `high`), `choice` (`values`).
    pub dist: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub low: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub high: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mean: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub std: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<f64>>,
    /// `set` (default), `scale` or `add`.
    #[serde(default)]
    pub apply: Apply,
    /// The value rounded to a multiple of this (same unit as the key), after `apply`; e.g.
    /// `t_b_s` with `step = 0.001` keeps `T_b` a multiple of `T_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<f64>,
}

impl Dispersion {
    pub(crate) fn fields(&self) -> crate::distribution::DistributionFields {
        crate::distribution::DistributionFields {
            dist: self.dist.clone(),
            low: self.low,
            high: self.high,
            mean: self.mean,
            std: self.std,
            values: self.values.clone(),
        }
    }
}

/// `x` rounded to a multiple of `step`; the division and product are exact for the decimal
/// steps in use only up to one rounding, which is why the result is taken from the integer.
pub(crate) fn round_to(x: f64, step: f64) -> f64 {
    let n = (x / step).round();
    // Print-and-parse of `n * step` would not be better; the scenario's own checks (`T_b` a
    // multiple of `T_m`) allow the product's last-bit error.
    n * step
}
