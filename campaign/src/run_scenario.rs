//! Run `i` of a campaign: its draws, from the seed and `i` alone, applied to the base scenario.

use crate::dispersion::round_to;
use crate::draw::{Stream, mix};
use crate::key_path::number;
use crate::{Campaign, CampaignError, ChannelSeed};
use scenario::{ScenarioError, ScenarioFile, Setup};

/// One run's scenario and what was drawn for it.
#[derive(Clone, Debug)]
pub struct RunScenario {
    pub run: u64,
    pub file: ScenarioFile,
    pub setup: Setup,
    /// The drawn values as applied (after `apply` and `step`), in [`Campaign::columns`] order.
    pub values: Vec<f64>,
    /// Draws refused before this one (an inertia no rigid body has).
    pub redraws: u32,
}

/// Whether a scenario error is a drawn inertia that no rigid body has (redrawn, not refused).
fn nonphysical_draw(e: &ScenarioError) -> bool {
    matches!(e, ScenarioError::Invalid { field, .. }
        if field.key.starts_with("model.link[") && field.key.ends_with(".inertia_kgm2"))
}

impl Campaign {
    /// Run `run`'s scenario; errors name the campaign file, the run and the scenario key.
    pub fn run_scenario(&self, run: u64) -> Result<RunScenario, CampaignError> {
        if run >= self.file.runs {
            return Err(CampaignError::invalid(
                &self.path,
                "runs",
                format!(
                    "run {run} asked for; the campaign has runs 0 to {}",
                    self.file.runs - 1
                ),
            ));
        }
        let mut last = None;
        for attempt in 0..=self.file.max_redraws {
            let (value, values) = self.draw(run, u64::from(attempt))?;
            let mut file: ScenarioFile = value.try_into().map_err(|e| {
                CampaignError::invalid(&self.path, "disperse", format!("run {run}: {e}"))
            })?;
            file.name = format!("{}_run{run}", self.file.name);
            file.description = format!(
                "run {run} of campaign `{}` (seed {}), drawn by `launcher campaign show`",
                self.file.name, self.file.seed
            );
            match Setup::new(file.clone(), self.scenario_path()) {
                Ok(setup) => {
                    return Ok(RunScenario {
                        run,
                        file,
                        setup,
                        values,
                        redraws: attempt,
                    });
                }
                Err(e) if nonphysical_draw(&e) => last = Some(e),
                Err(error) => {
                    return Err(CampaignError::Scenario {
                        context: format!(
                            "{}: run {run}: the drawn scenario (keys {})",
                            self.path.display(),
                            self.file
                                .disperse
                                .iter()
                                .map(|d| d.key.as_str())
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                        error: Box::new(error),
                    });
                }
            }
        }
        Err(CampaignError::invalid(
            &self.path,
            "max_redraws",
            format!(
                "run {run}: {} draws in a row gave an inertia no rigid body has; the last: {}",
                self.file.max_redraws + 1,
                last.map_or_else(String::new, |e| e.to_string())
            ),
        ))
    }

    /// The base scenario with attempt `attempt` of run `run`'s draws applied, and the values.
    fn draw(&self, run: u64, attempt: u64) -> Result<(toml::Value, Vec<f64>), CampaignError> {
        let mut v = self.base_value.clone();
        let mut values = Vec::new();
        for (k, d) in self.dispersions.iter().enumerate() {
            let mut s = Stream::new(self.file.seed, run, k as u64, attempt);
            let bad = |reason: String| {
                CampaignError::invalid(
                    &self.path,
                    format!("disperse[{k}]"),
                    format!("run {run}: {reason}"),
                )
            };
            let target = d
                .path
                .get_mut(&mut v)
                .ok_or_else(|| bad(format!("`{}` vanished", d.key)))?;
            let elements: Vec<&mut toml::Value> = match target {
                toml::Value::Array(a) => a.iter_mut().collect(),
                x => vec![x],
            };
            for e in elements {
                let (nominal, integer) = number(e).ok_or_else(|| bad("not a number".into()))?;
                let x = d.dist.sample(&mut s).map_err(&bad)?;
                let mut y = d.spec.apply.apply(nominal, x);
                if let Some(step) = d.spec.step {
                    y = round_to(y, step);
                }
                if !y.is_finite() {
                    return Err(bad(format!("`{}`: drew {y}", d.key)));
                }
                *e = if integer {
                    toml::Value::Integer(y.round() as i64)
                } else {
                    toml::Value::Float(y)
                };
                values.push(if integer { y.round() } else { y });
            }
        }
        if self.file.channel_seed == ChannelSeed::PerRun
            && let Some(t) = v.get_mut("channels").and_then(|c| c.as_table_mut())
        {
            // 63 bits: a TOML integer is signed.
            let seed = mix(self.file.seed ^ mix(run ^ 0x5eed)) >> 1;
            t.insert("seed".into(), toml::Value::Integer(seed as i64));
        }
        Ok((v, values))
    }

    /// Run `run`'s scenario as a TOML file `launcher sim` runs: the robot's path made absolute
    /// (the file is written elsewhere than the base scenario).
    pub fn run_toml(&self, r: &RunScenario) -> Result<String, CampaignError> {
        let mut f = r.file.clone();
        let dir = self
            .scenario_path()
            .parent()
            .unwrap_or(std::path::Path::new("."));
        let robot = dir.join(&f.robot);
        f.robot = std::fs::canonicalize(&robot).unwrap_or(robot);
        let body = toml::to_string(&f).map_err(|e| {
            CampaignError::invalid(
                &self.path,
                "scenario",
                format!("run {}: cannot write TOML: {e}", r.run),
            )
        })?;
        let keys: Vec<String> = self
            .columns()
            .iter()
            .zip(&r.values)
            .map(|(k, v)| format!("#   {k} = {v:?}"))
            .collect();
        Ok(format!(
            "# Run {} of campaign `{}` ({}), seed {}, drawn by `launcher campaign show`; \
             redraws: {}.\n# Drawn values:\n{}\n{body}",
            r.run,
            self.file.name,
            self.path.display(),
            self.file.seed,
            r.redraws,
            keys.join("\n")
        ))
    }
}
