//! `launcher init ROBOT.urdf --ee LINK ...`: writes a scenario for that robot
//! (`robot_init::generate`) and runs it as `launcher sim` does (`sim_command::sim`).

use anyhow::Result;
use robot_init::{ArmFrequencies, BaseFlags, InitError, InitRequest, Regime, RobotSource};
use runtime::usage::UsageError;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Clone, Debug, clap::Args)]
pub struct InitArgs {
    /// The arm's URDF; with no base flags, a URDF whose root link is the floating base.
    pub robot: PathBuf,
    /// The end-effector link (a link of the URDF).
    #[arg(long, value_name = "LINK")]
    pub ee: String,
    /// The base as one rigid body: its mass (kg), with --base-inertia.
    #[arg(long, value_name = "KG", allow_negative_numbers = true)]
    pub base_mass: Option<f64>,
    /// The base's principal inertia about its centre of mass (kg m^2), in the base frame.
    #[arg(long, value_name = "IXX,IYY,IZZ", allow_negative_numbers = true)]
    pub base_inertia: Option<String>,
    /// The base's centre of mass in the base frame (m); default the origin.
    #[arg(long, value_name = "X,Y,Z", allow_negative_numbers = true)]
    pub base_com: Option<String>,
    /// The base as a URDF of its own (its root link floats), in place of --base-mass.
    #[arg(long, value_name = "FILE")]
    pub base_urdf: Option<PathBuf>,
    /// The link of --base-urdf the arm is mounted on (default its root link).
    #[arg(long, value_name = "LINK")]
    pub base_link: Option<String>,
    /// The arm's root link in the base frame (m); default the paper's LWR mount, 0.25,0,0.
    #[arg(long, value_name = "X,Y,Z", allow_negative_numbers = true)]
    pub mount_xyz: Option<String>,
    /// Roll, pitch, yaw of the arm's root link about fixed x, y, z (rad); default the paper's
    /// LWR mount, 0,1.5707963267948966,0 (the arm pointing along the base's +x).
    #[arg(long, value_name = "R,P,Y", allow_negative_numbers = true)]
    pub mount_rpy: Option<String>,
    /// A link whose inertia no rigid body has, loaded anyway (repeatable).
    #[arg(long, value_name = "LINK")]
    pub accept_nonphysical_inertia: Vec<String>,
    /// A joint held at zero and merged as a fixed joint, written as `locked_joints`
    /// (repeatable; a gripper's fingers, e.g. the Panda's `panda_finger_joint1` and `2`).
    #[arg(long = "lock-joint", value_name = "JOINT")]
    pub lock_joint: Vec<String>,
    /// The scenario file to write; default `<ROBOT's file stem>.toml` here.
    #[arg(long, short, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Overwrite the scenario file (and, with --sim-out, the run's files there).
    #[arg(long)]
    pub force: bool,
    /// Write the robot's path absolute, not relative to the scenario's folder.
    #[arg(long)]
    pub absolute_paths: bool,
    /// The arm controller's period T_m (s).
    #[arg(
        long,
        value_name = "S",
        default_value_t = 0.001,
        allow_negative_numbers = true
    )]
    pub t_m: f64,
    /// The base controller's period T_b (s) that its gains are made for.
    #[arg(
        long,
        value_name = "S",
        default_value_t = 0.5,
        allow_negative_numbers = true
    )]
    pub t_b: f64,
    /// single-rate (T_b = T_m, PC off), multi-rate (PC off) or multi-rate-pc.
    #[arg(long, default_value = "multi-rate-pc", value_parser = clap::builder::PossibleValuesParser::new(Regime::NAMES))]
    pub regime: String,
    /// Natural frequency of the arm's translation (rad/s): kp = wn^2 Lambda_ii.
    #[arg(long, value_name = "RAD_S", default_value_t = robot_init::DEFAULT_WN_LINEAR, allow_negative_numbers = true)]
    pub arm_wn_linear: f64,
    /// Natural frequency of the arm's rotation (rad/s).
    #[arg(long, value_name = "RAD_S", default_value_t = robot_init::DEFAULT_WN_ANGULAR, allow_negative_numbers = true)]
    pub arm_wn_angular: f64,
    /// The scenario's simulated time (s).
    #[arg(
        long,
        value_name = "S",
        default_value_t = 60.0,
        allow_negative_numbers = true
    )]
    pub duration: f64,
    /// Write the scenario only; do not run it.
    #[arg(long)]
    pub no_sim: bool,
    /// The run's output folder, as `launcher sim --out`.
    #[arg(long, value_name = "DIR")]
    pub sim_out: Option<PathBuf>,
    /// Skip drawing the run's figures.
    #[arg(long)]
    pub no_figures: bool,
}

impl InitArgs {
    fn base_flags(&self) -> BaseFlags<'_> {
        BaseFlags {
            mass_kg: self.base_mass,
            inertia: self.base_inertia.as_deref(),
            com: self.base_com.as_deref(),
            urdf: self.base_urdf.as_deref(),
            link: self.base_link.as_deref(),
            mount_xyz: self.mount_xyz.as_deref(),
            mount_rpy: self.mount_rpy.as_deref(),
        }
    }

    fn request(&self) -> Result<InitRequest, UsageError> {
        let usage = |e: InitError| UsageError(e.to_string());
        let flags = self.base_flags();
        let mount = flags.mount().map_err(usage)?;
        let base = flags.base().map_err(usage)?;
        let output = self.output.clone().unwrap_or_else(|| {
            let stem = self.robot.file_stem().unwrap_or_default();
            PathBuf::from(stem).with_extension("toml")
        });
        let command_line = std::iter::once("launcher".to_string())
            .chain(std::env::args().skip(1))
            .collect::<Vec<_>>()
            .join(" ");
        Ok(InitRequest {
            source: RobotSource {
                urdf: self.robot.clone(),
                ee_link: self.ee.clone(),
                base,
                mount,
                accept_nonphysical_inertia: self.accept_nonphysical_inertia.clone(),
                locked_joints: self.lock_joint.clone(),
            },
            output,
            force: self.force,
            absolute_paths: self.absolute_paths,
            t_m_s: self.t_m,
            t_b_s: self.t_b,
            regime: Regime::parse(&self.regime).unwrap_or_default(),
            wn: ArmFrequencies {
                linear: self.arm_wn_linear,
                angular: self.arm_wn_angular,
            },
            duration_s: self.duration,
            command_line,
        })
    }
}

/// Writes the scenario, says what it chose, and runs it (unless `--no-sim`).
pub fn init(args: &InitArgs) -> Result<ExitCode> {
    let req = args.request()?;
    let made = robot_init::generate(&req).map_err(|e| match e {
        InitError::Argument { .. } | InitError::Robot { .. } => {
            anyhow::Error::new(UsageError(e.to_string()))
        }
        other => anyhow::Error::new(other),
    })?;
    for line in robot_init::chosen_lines(&made) {
        eprintln!("launcher: init: {line}");
    }
    if args.no_sim {
        return Ok(ExitCode::SUCCESS);
    }
    crate::sim_command::sim(&crate::sim_command::SimOptions {
        scenario: &made.path,
        out: args.sim_out.as_deref(),
        force: args.force,
        figures: !args.no_figures,
        overrides: scenario::Overrides::default(),
        view: crate::view_args::View {
            live: None,
            pace: None,
            live_wait: None,
        },
    })
}
