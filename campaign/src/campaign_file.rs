//! The campaign file (`campaigns/*.toml`) and the validated campaign made from it.

use crate::distribution::Distribution;
use crate::key_path::{KeyPath, Seg, number};
use crate::{CampaignError, Dispersion};
use scenario::{LinkOverride, ScenarioFile, Setup};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// What a run's channel seed (`channels.seed`, the impairments' draws) is.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ChannelSeed {
    /// Drawn per run from the campaign's seed and the run index: each run loses other messages.
    #[default]
    PerRun,
    /// The scenario's own `channels.seed` in every run.
    Fixed,
}

/// A campaign, as written in TOML.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignFile {
    /// Short name (results header, figure titles).
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// The base scenario, relative to the campaign file.
    pub scenario: PathBuf,
    /// Number of runs, indices `0..runs`.
    pub runs: u64,
    /// The campaign's seed: run `i`'s draws depend on it and `i` only.
    pub seed: u64,
    /// Simulated time of every run in place of the scenario's (s).
    #[serde(default)]
    pub duration_s: Option<f64>,
    #[serde(default)]
    pub channel_seed: ChannelSeed,
    /// Redraws of a run whose drawn inertia no rigid body has, before the campaign is refused.
    #[serde(default = "default_max_redraws")]
    pub max_redraws: u32,
    /// Values set in every run, before the draws: `set = { "passivity.enabled" = false }`
    /// (any scenario key, of the type it has there).
    #[serde(default)]
    pub set: toml::Table,
    #[serde(default)]
    pub disperse: Vec<Dispersion>,
}

fn default_max_redraws() -> u32 {
    100
}

/// One dispersion, resolved against the base scenario.
#[derive(Clone, Debug)]
pub(crate) struct Resolved {
    /// The key as written (columns, messages).
    pub(crate) key: String,
    pub(crate) path: KeyPath,
    pub(crate) dist: Distribution,
    pub(crate) spec: Dispersion,
    /// `None`: one number; `Some(n)`: an array of `n`, each drawn on its own.
    pub(crate) len: Option<usize>,
}

/// A checked campaign: its file, the base scenario, and every dispersion resolved to a number
/// (or array of numbers) of it.
#[derive(Clone, Debug)]
pub struct Campaign {
    pub file: CampaignFile,
    pub path: PathBuf,
    /// The base scenario as loaded (path for errors and the robot).
    pub base: Setup,
    /// The base scenario as a TOML value, `[[model.link]]` entries filled in for every model
    /// key dispersed.
    pub(crate) base_value: toml::Value,
    pub(crate) dispersions: Vec<Resolved>,
    /// A digest of everything a run depends on (campaign, scenario, robot), in every results
    /// header: a results file of another campaign is refused.
    pub hash: String,
}

impl Campaign {
    /// Reads and checks a campaign file; errors name it and the key (`disperse[2].high`).
    pub fn load(path: impl AsRef<Path>) -> Result<Campaign, CampaignError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| CampaignError::Read {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let file: CampaignFile = toml::from_str(&text).map_err(|e| CampaignError::Parse {
            path: path.to_path_buf(),
            message: e.to_string().trim_end().to_string(),
        })?;
        Campaign::new(file, path, &text)
    }

    fn new(file: CampaignFile, path: &Path, text: &str) -> Result<Campaign, CampaignError> {
        let bad = |key: &str, reason: String| CampaignError::invalid(path, key, reason);
        if file.runs == 0 {
            return Err(bad("runs", "must be at least 1".into()));
        }
        if let Some(d) = file.duration_s
            && !(d.is_finite() && d > 0.0)
        {
            return Err(bad(
                "duration_s",
                format!("must be finite and > 0, got {d}"),
            ));
        }
        let scenario_path = path.parent().unwrap_or(Path::new(".")).join(&file.scenario);
        let context = format!("{}: `scenario`", path.display());
        let mut base = Setup::load(&scenario_path).map_err(|error| CampaignError::Scenario {
            context: context.clone(),
            error: Box::new(error),
        })?;
        if let Some(d) = file.duration_s {
            let mut f = base.file().clone();
            f.duration_s = d;
            base = Setup::new(f, &scenario_path).map_err(|error| CampaignError::Scenario {
                context: format!("{}: `duration_s`", path.display()),
                error: Box::new(error),
            })?;
        }
        let mut base_file = base.file().clone();
        let mut dispersions = Vec::new();
        // Model keys first become keys of `[[model.link]]` entries, filled from the model.
        let mut keys = Vec::new();
        for (k, d) in file.disperse.iter().enumerate() {
            let key = format!("disperse[{k}].key");
            keys.push(model_key(&d.key, &mut base_file, &base).map_err(|r| bad(&key, r))?);
        }
        let mut base_value = toml::Value::try_from(&base_file).map_err(|e| {
            bad(
                "scenario",
                format!("the scenario cannot be written back as TOML: {e}"),
            )
        })?;
        for (key, value) in &file.set {
            let field = format!("set.\"{key}\"");
            let p = KeyPath::parse(key)
                .ok_or_else(|| bad(&field, format!("`{key}` is not a key of the form a.b[2].c")))?;
            let target = p.get_mut(&mut base_value).ok_or_else(|| {
                bad(
                    &field,
                    format!("`{key}`: the scenario has no such key (or it is not set there)"),
                )
            })?;
            let same = std::mem::discriminant(target) == std::mem::discriminant(value)
                || (number(target).is_some() && number(value).is_some());
            if !same {
                return Err(bad(
                    &field,
                    format!(
                        "`{key}` is a {} in the scenario, not a {}",
                        target.type_str(),
                        value.type_str()
                    ),
                ));
            }
            *target = match (&*target, value) {
                (toml::Value::Float(_), toml::Value::Integer(n)) => toml::Value::Float(*n as f64),
                _ => value.clone(),
            };
        }
        for (k, (d, resolved_key)) in file.disperse.iter().zip(keys).enumerate() {
            let field = |f: &str| format!("disperse[{k}].{f}");
            let dist = Distribution::from_fields(&d.fields())
                .map_err(|e| bad(&field(e.field), e.reason))?;
            if let Some(s) = d.step
                && !(s.is_finite() && s > 0.0)
            {
                return Err(bad(
                    &field("step"),
                    format!("must be finite and > 0, got {s}"),
                ));
            }
            let p = KeyPath::parse(&resolved_key).ok_or_else(|| {
                bad(
                    &field("key"),
                    format!("`{}` is not a key of the form a.b[2].c", d.key),
                )
            })?;
            let v = p.get(&base_value).ok_or_else(|| {
                bad(
                    &field("key"),
                    format!(
                        "`{}`: the scenario has no such key (or it is not set there)",
                        d.key
                    ),
                )
            })?;
            let len = match v {
                toml::Value::Array(a) => {
                    if a.iter().any(|x| number(x).is_none()) {
                        return Err(bad(
                            &field("key"),
                            format!("`{}` is not an array of numbers", d.key),
                        ));
                    }
                    Some(a.len())
                }
                x if number(x).is_some() => None,
                _ => {
                    return Err(bad(
                        &field("key"),
                        format!("`{}` is not a number or an array of numbers", d.key),
                    ));
                }
            };
            if dispersions.iter().any(|r: &Resolved| overlaps(&r.path, &p)) {
                return Err(bad(
                    &field("key"),
                    format!("`{}` is dispersed twice", d.key),
                ));
            }
            if p.0.first() == Some(&Seg::Key("channels".into()))
                && p.0.get(1) == Some(&Seg::Key("seed".into()))
                && file.channel_seed == ChannelSeed::PerRun
            {
                return Err(bad(
                    &field("key"),
                    "`channels.seed` is drawn per run (`channel_seed = \"per_run\"`); set `channel_seed = \"fixed\"` to disperse it".into(),
                ));
            }
            dispersions.push(Resolved {
                key: d.key.clone(),
                path: p,
                dist,
                spec: d.clone(),
                len,
            });
        }
        let hash = digest(text, &base_value, &base);
        let c = Campaign {
            file,
            path: path.to_path_buf(),
            base,
            base_value,
            dispersions,
            hash,
        };
        // The first run's scenario is checked now, so that a dispersion that makes an invalid
        // scenario (a drawn T_b that is no multiple of T_m, a negative delay) is refused before
        // any run starts, with the key named.
        c.run_scenario(0)?;
        Ok(c)
    }

    /// The column names of the drawn values, in row order: each key, arrays element by element
    /// (`key[0]`, `key[1]`, ...).
    pub fn columns(&self) -> Vec<String> {
        let mut c = Vec::new();
        for d in &self.dispersions {
            match d.len {
                None => c.push(d.key.clone()),
                Some(n) => c.extend((0..n).map(|j| format!("{}[{j}]", d.key))),
            }
        }
        c
    }

    /// The base scenario's file (where its robot is found from).
    pub fn scenario_path(&self) -> &Path {
        self.base.path()
    }
}

/// Whether one key is within the other (`a.b` and `a.b[1]`).
fn overlaps(a: &KeyPath, b: &KeyPath) -> bool {
    let n = a.0.len().min(b.0.len());
    a.0[..n] == b.0[..n]
}

/// `model.link.<name>.<field>...` as `model.link[k].<field>...`, with entry `k` of the
/// scenario's `[[model.link]]` filled from the loaded model (a nominal entry added if there is
/// none); any other key unchanged.
fn model_key(key: &str, file: &mut ScenarioFile, base: &Setup) -> Result<String, String> {
    let Some(rest) = key.strip_prefix("model.link.") else {
        return Ok(key.to_string());
    };
    let (name, field) = rest.split_once('.').ok_or_else(|| {
        format!("`{key}`: a model key is model.link.<link>.<mass_kg|com_m|inertia_kgm2>")
    })?;
    let field_name = field.split('[').next().unwrap_or(field);
    if !["mass_kg", "com_m", "inertia_kgm2"].contains(&field_name) {
        return Err(format!(
            "`{key}`: `{field_name}` is not a model parameter; one of mass_kg, com_m, inertia_kgm2"
        ));
    }
    let nominal = LinkOverride::nominal(base.model(), name).ok_or_else(|| {
        let bodies: Vec<&str> = base
            .model()
            .bodies
            .iter()
            .map(|b| b.name.as_str())
            .collect();
        format!(
            "`{key}`: the robot has no body `{name}`; its bodies: {}",
            bodies.join(", ")
        )
    })?;
    let k = match file.model.link.iter().position(|l| l.name == name) {
        Some(k) => {
            // The model as loaded already has this entry applied: its nominal is the entry.
            file.model.link[k] = nominal;
            k
        }
        None => {
            file.model.link.push(nominal);
            file.model.link.len() - 1
        }
    };
    Ok(format!("model.link[{k}].{field}"))
}

/// SHA-1 of the campaign text, the base scenario as resolved and the robot's URDF text.
fn digest(campaign_text: &str, base: &toml::Value, setup: &Setup) -> String {
    let mut h = sha1_smol::Sha1::new();
    h.update(campaign_text.as_bytes());
    h.update(base.to_string().as_bytes());
    let robot = setup
        .path()
        .parent()
        .unwrap_or(Path::new("."))
        .join(&setup.file().robot);
    if let Ok(bytes) = std::fs::read(robot) {
        h.update(&bytes);
    }
    h.digest().to_string()
}
