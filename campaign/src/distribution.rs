//! The distributions a parameter may be drawn from.

use crate::draw::Stream;

/// Tries of the truncated normal's rejection before it is refused (the load-time check keeps
/// the accepted share above 1e-3, so this is never reached by a valid campaign).
const MAX_REJECTIONS: u32 = 100_000;

#[derive(Clone, Debug, PartialEq)]
pub enum Distribution {
    /// U[low, high).
    Uniform { low: f64, high: f64 },
    /// N(mean, std^2) truncated to [low, high] (by rejection).
    Normal {
        mean: f64,
        std: f64,
        low: f64,
        high: f64,
    },
    /// exp(U[ln low, ln high)), 0 < low.
    LogUniform { low: f64, high: f64 },
    /// One of the values, each as likely.
    Choice { values: Vec<f64> },
}

/// A refused distribution: the field (`low`, `std`, ...) and why.
#[derive(Clone, Debug, PartialEq)]
pub struct BadDistribution {
    pub field: &'static str,
    pub reason: String,
}

fn bad(field: &'static str, reason: impl Into<String>) -> BadDistribution {
    BadDistribution {
        field,
        reason: reason.into(),
    }
}

/// The raw fields of a `[[disperse]]` entry that make its distribution.
#[derive(Clone, Debug, Default)]
pub struct DistributionFields {
    pub dist: String,
    pub low: Option<f64>,
    pub high: Option<f64>,
    pub mean: Option<f64>,
    pub std: Option<f64>,
    pub values: Option<Vec<f64>>,
}

impl Distribution {
    /// The distribution the fields describe, checked: bounds finite and ordered, `std > 0`,
    /// a log-uniform's bounds positive, a truncated normal's window not far in its tails.
    pub fn from_fields(f: &DistributionFields) -> Result<Distribution, BadDistribution> {
        let need = |v: Option<f64>, field: &'static str| -> Result<f64, BadDistribution> {
            let v = v.ok_or_else(|| bad(field, format!("`dist = \"{}\"` needs it", f.dist)))?;
            if !v.is_finite() {
                return Err(bad(field, format!("must be finite, got {v}")));
            }
            Ok(v)
        };
        let unused = |names: &[(&'static str, bool)]| -> Result<(), BadDistribution> {
            for &(n, present) in names {
                if present {
                    return Err(bad(
                        n,
                        format!("not a parameter of `dist = \"{}\"`", f.dist),
                    ));
                }
            }
            Ok(())
        };
        let ordered = |low: f64, high: f64| -> Result<(), BadDistribution> {
            if high < low {
                return Err(bad("high", format!("{high} is below low = {low}")));
            }
            Ok(())
        };
        match f.dist.as_str() {
            "uniform" | "log_uniform" => {
                unused(&[
                    ("mean", f.mean.is_some()),
                    ("std", f.std.is_some()),
                    ("values", f.values.is_some()),
                ])?;
                let (low, high) = (need(f.low, "low")?, need(f.high, "high")?);
                ordered(low, high)?;
                if f.dist == "uniform" {
                    Ok(Distribution::Uniform { low, high })
                } else if low <= 0.0 {
                    Err(bad(
                        "low",
                        format!("a log-uniform needs low > 0, got {low}"),
                    ))
                } else {
                    Ok(Distribution::LogUniform { low, high })
                }
            }
            "normal" => {
                unused(&[("values", f.values.is_some())])?;
                let mean = need(f.mean, "mean")?;
                let std = need(f.std, "std")?;
                if std <= 0.0 {
                    return Err(bad("std", format!("must be > 0, got {std}")));
                }
                let low = f.low.unwrap_or(f64::NEG_INFINITY);
                let high = f.high.unwrap_or(f64::INFINITY);
                if low.is_nan() || high.is_nan() {
                    return Err(bad("low", "bounds must be numbers"));
                }
                ordered(low, high)?;
                // The window holds at least 1e-3 of the mass when it reaches into mean +- 3 std.
                if high < mean - 3.0 * std || low > mean + 3.0 * std || high == low {
                    return Err(bad(
                        "low",
                        format!(
                            "the truncation window [{low}, {high}] lies in the far tail of N({mean}, {std}^2); \
                             it must reach into mean +- 3 std"
                        ),
                    ));
                }
                Ok(Distribution::Normal {
                    mean,
                    std,
                    low,
                    high,
                })
            }
            "choice" => {
                unused(&[
                    ("low", f.low.is_some()),
                    ("high", f.high.is_some()),
                    ("mean", f.mean.is_some()),
                    ("std", f.std.is_some()),
                ])?;
                let values = f
                    .values
                    .clone()
                    .ok_or_else(|| bad("values", "`dist = \"choice\"` needs it"))?;
                if values.is_empty() {
                    return Err(bad("values", "needs at least one value"));
                }
                if let Some(v) = values.iter().find(|v| !v.is_finite()) {
                    return Err(bad("values", format!("must be finite, got {v}")));
                }
                Ok(Distribution::Choice { values })
            }
            other => Err(bad(
                "dist",
                format!(
                    "unknown distribution `{other}`; one of uniform, normal, log_uniform, choice"
                ),
            )),
        }
    }

    /// One draw from `s`.
    pub fn sample(&self, s: &mut Stream) -> Result<f64, String> {
        Ok(match self {
            Distribution::Uniform { low, high } => low + (high - low) * s.unit(),
            Distribution::LogUniform { low, high } => {
                (low.ln() + (high.ln() - low.ln()) * s.unit()).exp()
            }
            Distribution::Normal {
                mean,
                std,
                low,
                high,
            } => {
                let mut tries = 0;
                loop {
                    let x = mean + std * s.normal();
                    if (*low..=*high).contains(&x) {
                        break x;
                    }
                    tries += 1;
                    if tries >= MAX_REJECTIONS {
                        return Err(format!(
                            "no draw of N({mean}, {std}^2) fell in [{low}, {high}] in {MAX_REJECTIONS} tries"
                        ));
                    }
                }
            }
            Distribution::Choice { values } => {
                let k = (s.unit() * values.len() as f64) as usize;
                values[k.min(values.len() - 1)]
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fields(dist: &str) -> DistributionFields {
        DistributionFields {
            dist: dist.into(),
            ..Default::default()
        }
    }

    #[test]
    fn bad_fields_are_named() {
        let e = |f: DistributionFields| Distribution::from_fields(&f).unwrap_err();
        assert_eq!(e(fields("uniform")).field, "low");
        let f = DistributionFields {
            low: Some(2.0),
            high: Some(1.0),
            ..fields("uniform")
        };
        assert_eq!(e(f).field, "high");
        let f = DistributionFields {
            low: Some(0.0),
            high: Some(1.0),
            ..fields("log_uniform")
        };
        assert_eq!(e(f).field, "low");
        let f = DistributionFields {
            mean: Some(0.0),
            std: Some(0.0),
            ..fields("normal")
        };
        assert_eq!(e(f).field, "std");
        let f = DistributionFields {
            mean: Some(0.0),
            std: Some(1.0),
            low: Some(10.0),
            ..fields("normal")
        };
        assert_eq!(e(f).field, "low");
        assert_eq!(e(fields("gamma")).field, "dist");
        let f = DistributionFields {
            values: Some(vec![]),
            ..fields("choice")
        };
        assert_eq!(e(f).field, "values");
        let f = DistributionFields {
            low: Some(0.0),
            high: Some(1.0),
            std: Some(1.0),
            ..fields("uniform")
        };
        assert_eq!(e(f).field, "std");
    }

    #[test]
    fn draws_stay_in_their_support() {
        let mut s = Stream::new(3, 0, 0, 0);
        let dists = [
            Distribution::Uniform {
                low: -1.0,
                high: 2.0,
            },
            Distribution::LogUniform {
                low: 1e-3,
                high: 1.0,
            },
            Distribution::Normal {
                mean: 0.0,
                std: 1.0,
                low: -0.5,
                high: 3.0,
            },
        ];
        for d in &dists {
            for _ in 0..2000 {
                let x = d.sample(&mut s).unwrap();
                let (lo, hi) = match d {
                    Distribution::Uniform { low, high }
                    | Distribution::LogUniform { low, high }
                    | Distribution::Normal { low, high, .. } => (*low, *high),
                    Distribution::Choice { .. } => unreachable!(),
                };
                assert!(x >= lo && x <= hi, "{d:?}: {x}");
            }
        }
        let c = Distribution::Choice {
            values: vec![1.0, 2.0, 3.0],
        };
        let mut seen = [0usize; 3];
        for _ in 0..3000 {
            seen[c.sample(&mut s).unwrap() as usize - 1] += 1;
        }
        assert!(seen.iter().all(|&n| n > 900), "{seen:?}");
    }
}
