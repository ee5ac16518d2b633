//! `launcher init` end to end, without the command line: load the robot, pick the start pose,
//! make the gains, write the scenario, load it back as `launcher sim` will and analyse its arm
//! loop, then write the file with the analysis in its header.

use crate::scenario_writer::{ArmAnalysis, MountTable, ScenarioPlan, scenario_text};
use crate::{
    ArmFrequencies, BaseInput, InitError, Regime, RobotSource, arm_stiffness, base_body,
    base_gains, floating_base_lambda, start_pose, written_path,
};
use scenario::{ScenarioFile, Setup};
use std::path::{Path, PathBuf};

/// The search limit of the delay margin (periods of `T_m`).
pub const MARGIN_LIMIT: usize = 200;

/// What `launcher init` was asked for.
#[derive(Clone, Debug)]
pub struct InitRequest {
    pub source: RobotSource,
    /// The scenario file to write.
    pub output: PathBuf,
    /// Overwrite `output` if it exists.
    pub force: bool,
    /// Write absolute paths instead of paths relative to the scenario's folder.
    pub absolute_paths: bool,
    pub t_m_s: f64,
    /// The base controller's slow period, which its gains are made for.
    pub t_b_s: f64,
    pub regime: Regime,
    pub wn: ArmFrequencies,
    pub duration_s: f64,
    /// The command as typed, for the header.
    pub command_line: String,
}

/// What was written.
#[derive(Clone, Debug)]
pub struct Generated {
    pub path: PathBuf,
    pub plan: ScenarioPlan,
    pub analysis: ArmAnalysis,
}

fn positive(arg: &str, v: f64) -> Result<(), InitError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(InitError::argument(
            format!("{arg} {v}"),
            "must be positive and finite",
        ))
    }
}

/// Makes the scenario and writes it to `req.output`.
pub fn generate(req: &InitRequest) -> Result<Generated, InitError> {
    positive("--arm-wn-linear", req.wn.linear)?;
    positive("--arm-wn-angular", req.wn.angular)?;
    positive("--duration", req.duration_s)?;
    positive("--t-m", req.t_m_s)?;
    positive("--t-b", req.t_b_s)?;
    if req.output.exists() && !req.force {
        return Err(InitError::argument(
            format!("--output {}", req.output.display()),
            "exists; --force overwrites it",
        ));
    }
    let name = req
        .output
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let model = req.source.load()?;
    let start = start_pose(&model);
    let lambda = floating_base_lambda(&model, &start.q_rad).map_err(|e| {
        InitError::StartPose(format!(
            "{e} at the most manipulable pose found, {:?} (w = {})",
            start.q_rad, start.manipulability
        ))
    })?;
    let base = base_body(&model);
    let dir = match req.output.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir).map_err(|e| InitError::Write {
        path: req.output.clone(),
        message: e.to_string(),
    })?;
    let robot = written_path("ROBOT", &req.source.urdf, &dir, req.absolute_paths)?;
    let mount = match &req.source.base {
        BaseInput::InUrdf => None,
        BaseInput::Body {
            mass_kg,
            inertia_kgm2,
            com_m,
        } => Some(MountTable::Body {
            mass_kg: *mass_kg,
            inertia_kgm2: *inertia_kgm2,
            com_m: *com_m,
        }),
        BaseInput::Urdf { path, link } => Some(MountTable::Urdf {
            path: written_path("--base-urdf", path, &dir, req.absolute_paths)?,
            link: link.clone(),
        }),
    }
    .map(|t| (t, req.source.mount));
    let mut plan = ScenarioPlan {
        name,
        command_line: req.command_line.clone(),
        robot,
        ee_link: req.source.ee_link.clone(),
        mount,
        accept_nonphysical_inertia: req.source.accept_nonphysical_inertia.clone(),
        locked_joints: req.source.locked_joints.clone(),
        t_m_s: req.t_m_s,
        t_b_s: req.t_b_s,
        regime: req.regime,
        duration_s: req.duration_s,
        joint_names: model.bodies[1..]
            .iter()
            .map(|b| b.joint_name.clone())
            .collect(),
        arm_kp: arm_stiffness(&lambda, req.wn).ok_or_else(|| {
            InitError::StartPose("the operational-space inertia is singular".into())
        })?,
        start,
        lambda,
        wn: req.wn,
        base_gains: base_gains(&base, req.t_b_s),
        base,
        analysis: None,
    };
    let draft = load(&scenario_text(&plan), &req.output)?;
    let report = scenario::analyse_arm_loop(&draft, MARGIN_LIMIT).map_err(|e| {
        InitError::StartPose(format!("{e} at the start pose {:?}", plan.start.q_rad))
    })?;
    let analysis = ArmAnalysis {
        modes: report.modes,
        margin_base_controlled: report.margin_base_controlled,
        margin_base_floating: report.margin_base_floating,
        limit: report.limit,
    };
    plan.analysis = Some(analysis.clone());
    let text = scenario_text(&plan);
    load(&text, &req.output)?;
    std::fs::write(&req.output, &text).map_err(|e| InitError::Write {
        path: req.output.clone(),
        message: e.to_string(),
    })?;
    // The file as `launcher sim` reads it (with the checks that need the file).
    Setup::load(&req.output).map_err(|error| InitError::Scenario {
        path: req.output.clone(),
        error: Box::new(error),
    })?;
    Ok(Generated {
        path: req.output.clone(),
        plan,
        analysis,
    })
}

/// `text` loaded as if it were the file at `path`.
fn load(text: &str, path: &Path) -> Result<Setup, InitError> {
    let err = |error| InitError::Scenario {
        path: path.to_path_buf(),
        error: Box::new(error),
    };
    let file = ScenarioFile::parse(text, path).map_err(err)?;
    Setup::new(file, path).map_err(err)
}
