//! The `plant` binary. `plant dynamics` evaluates the model on JSON lines from stdin.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use model::{BaseSpec, Model, ModelOptions, MountPose};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(version, about = "The satellite + arm plant")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Read states as JSON lines on stdin, write accelerations, H, c, end-effector pose,
    /// momentum and kinetic energy as JSON lines on stdout.
    Dynamics {
        /// URDF of the robot.
        #[arg(long, default_value = "robots/satellite_lwr.urdf")]
        model: PathBuf,
        /// End-effector link (default: the only leaf link).
        #[arg(long)]
        ee_link: Option<String>,
        /// A link whose inertia breaks the triangle inequality, loaded anyway (repeatable; the
        /// paper robot needs `lwr_link_4`, its Table I inertia).
        #[arg(long = "accept-nonphysical-inertia", value_name = "LINK")]
        accept_nonphysical_inertia: Vec<String>,
        /// A joint held at 0 (rad, or m) and merged as a fixed joint, as a scenario's
        /// `model.locked_joints` does (repeatable; a gripper's fingers).
        #[arg(long = "lock-joint", value_name = "JOINT")]
        lock_joint: Vec<String>,
        /// `--model` is an arm URDF mounted on a rigid-body base of this mass (kg), as a
        /// scenario's `[mount]` with `base_mass_kg` composes it; needs --base-inertia.
        #[arg(
            long,
            value_name = "KG",
            requires = "base_inertia",
            conflicts_with = "base_urdf"
        )]
        base_mass: Option<f64>,
        /// The base's inertia about its centre of mass, `IXX,IYY,IZZ` or
        /// `IXX,IXY,IXZ,IYY,IYZ,IZZ` (kg m^2, base frame).
        #[arg(long, value_name = "I", requires = "base_mass", value_delimiter = ',')]
        base_inertia: Option<Vec<f64>>,
        /// The base's centre of mass `X,Y,Z` in its frame (m); default the origin.
        #[arg(
            long,
            value_name = "X,Y,Z",
            value_delimiter = ',',
            allow_negative_numbers = true
        )]
        base_com: Option<Vec<f64>>,
        /// `--model` is an arm URDF mounted on the root link of this base URDF.
        #[arg(long, value_name = "FILE")]
        base_urdf: Option<PathBuf>,
        /// The arm's root in the base frame, `X,Y,Z` (m); with a base.
        #[arg(
            long,
            value_name = "X,Y,Z",
            value_delimiter = ',',
            allow_negative_numbers = true
        )]
        mount_xyz: Option<Vec<f64>>,
        /// The arm's orientation on the base, roll, pitch, yaw about fixed x, y, z (rad).
        #[arg(
            long,
            value_name = "R,P,Y",
            value_delimiter = ',',
            allow_negative_numbers = true
        )]
        mount_rpy: Option<Vec<f64>>,
    },
}

/// `values` of flag `flag` as exactly N numbers, finite.
fn numbers<const N: usize>(flag: &str, values: &[f64]) -> Result<[f64; N]> {
    let a: [f64; N] = values.try_into().map_err(|_| {
        anyhow::anyhow!(
            "--{flag}: {N} comma-separated numbers expected, got {}",
            values.len()
        )
    })?;
    if let Some(v) = a.iter().find(|v| !v.is_finite()) {
        anyhow::bail!("--{flag}: {v} is not a finite number");
    }
    Ok(a)
}

/// The base of a composition the flags ask for, if any.
fn base_of(
    mass: Option<f64>,
    inertia: Option<&[f64]>,
    com: Option<&[f64]>,
    urdf: Option<PathBuf>,
) -> Result<Option<BaseSpec>> {
    if let Some(path) = urdf {
        return Ok(Some(BaseSpec::Urdf { path, link: None }));
    }
    let (Some(mass_kg), Some(inertia)) = (mass, inertia) else {
        return Ok(None);
    };
    let inertia_kgm2 = match inertia.len() {
        3 => {
            let [ixx, iyy, izz] = numbers::<3>("base-inertia", inertia)?;
            [ixx, 0.0, 0.0, iyy, 0.0, izz]
        }
        6 => numbers::<6>("base-inertia", inertia)?,
        n => anyhow::bail!(
            "--base-inertia: IXX,IYY,IZZ or IXX,IXY,IXZ,IYY,IYZ,IZZ (kg m^2) expected, got {n} numbers"
        ),
    };
    let com_m = com.map_or(Ok([0.0; 3]), |c| numbers::<3>("base-com", c))?;
    Ok(Some(BaseSpec::Body {
        mass_kg,
        inertia_kgm2,
        com_m,
    }))
}

fn main() -> ExitCode {
    match run() {
        Ok(code) => code,
        Err(e) => {
            eprintln!("plant: error: {}", in_this_tools_words(&format!("{e:#}")));
            ExitCode::FAILURE
        }
    }
}

/// The model's error names the opt-in as a scenario spells it (`accept_nonphysical_inertia`,
/// the key); this tool takes it as a flag, so its hint names the flag, with the link.
fn in_this_tools_words(message: &str) -> String {
    const KEY_HINT: &str = "list the link in `accept_nonphysical_inertia` to load it anyway";
    if !message.contains(KEY_HINT) {
        return message.to_string();
    }
    let link = message
        .split_once("link `")
        .and_then(|(_, rest)| rest.split_once('`'))
        .map_or("LINK", |(name, _)| name);
    message.replace(
        KEY_HINT,
        &format!("pass `--accept-nonphysical-inertia {link}` to load it anyway"),
    )
}

fn run() -> Result<ExitCode> {
    let cli = Cli::parse();
    match cli.command {
        Command::Dynamics {
            model,
            ee_link,
            accept_nonphysical_inertia,
            lock_joint,
            base_mass,
            base_inertia,
            base_com,
            base_urdf,
            mount_xyz,
            mount_rpy,
        } => {
            let options = ModelOptions {
                ee_link,
                accept_nonphysical_inertia,
                locked_joints: lock_joint.into_iter().map(|j| (j, 0.0)).collect(),
                ..Default::default()
            };
            let base = base_of(
                base_mass,
                base_inertia.as_deref(),
                base_com.as_deref(),
                base_urdf,
            )?;
            let model = match base {
                Some(base) => {
                    let mount = MountPose {
                        xyz_m: mount_xyz.map_or(Ok([0.0; 3]), |v| numbers::<3>("mount-xyz", &v))?,
                        rpy_rad: mount_rpy
                            .map_or(Ok([0.0; 3]), |v| numbers::<3>("mount-rpy", &v))?,
                    };
                    Model::from_composition(&base, &model, &mount, &options)?
                }
                None if mount_xyz.is_some() || mount_rpy.is_some() || base_com.is_some() => {
                    anyhow::bail!(
                        "--mount-xyz, --mount-rpy and --base-com mount --model on a base: \
                         give --base-mass and --base-inertia, or --base-urdf"
                    )
                }
                None => Model::from_urdf_file(&model, &options)?,
            };
            for w in &model.nonphysical_inertia {
                eprintln!("plant: warning: {w}");
            }
            let stdin = std::io::stdin().lock();
            let stdout = std::io::stdout().lock();
            let bad = plant::run_dynamics_tool(&model, stdin, stdout, std::io::stderr())
                .context("reading stdin or writing stdout")?;
            Ok(if bad == 0 {
                ExitCode::SUCCESS
            } else {
                eprintln!("plant: {bad} bad line(s)");
                ExitCode::FAILURE
            })
        }
    }
}
