//! The scenario file `launcher init` writes: the keys of `scenario::ScenarioFile` in the order
//! and form of the paper scenarios (`scenarios/paper_passivity.toml`), each number with a
//! comment saying where it comes from. Pure text: the caller loads it back
//! (`scenario::Setup`) before anything is written to disk.

use crate::{ArmFrequencies, BaseBody, BaseGains, Regime, StartPose};
use nalgebra::Matrix6;
use std::fmt::Write as _;
use std::path::Path;

/// The base in the written `[mount]` table.
#[derive(Clone, Debug)]
pub enum MountTable {
    Body {
        mass_kg: f64,
        inertia_kgm2: [f64; 3],
        com_m: [f64; 3],
    },
    /// `base_urdf` as written (the path rule applied) and the link.
    Urdf {
        path: std::path::PathBuf,
        link: Option<String>,
    },
}

/// The arm loop's analysis at the start pose (`scenario::analyse_arm_loop`), once the
/// scenario loads; `None` in the first draft that is loaded to make it.
#[derive(Clone, Debug)]
pub struct ArmAnalysis {
    /// `(ω_n rad/s, ζ)` of the end-effector task with the loader's `K_Dm`.
    pub modes: Vec<(f64, f64)>,
    pub margin_base_controlled: Option<usize>,
    pub margin_base_floating: Option<usize>,
    pub limit: usize,
}

/// Everything the file says.
#[derive(Clone, Debug)]
pub struct ScenarioPlan {
    pub name: String,
    /// The command that made the file, as typed.
    pub command_line: String,
    /// `robot` as written (the path rule applied).
    pub robot: std::path::PathBuf,
    pub ee_link: String,
    /// `None`: the URDF's root link is the floating base.
    pub mount: Option<(MountTable, model::MountPose)>,
    pub accept_nonphysical_inertia: Vec<String>,
    pub locked_joints: Vec<String>,
    pub t_m_s: f64,
    /// The slow period the base gains are made for.
    pub t_b_s: f64,
    pub regime: Regime,
    pub duration_s: f64,
    pub joint_names: Vec<String>,
    pub start: StartPose,
    pub lambda: Matrix6<f64>,
    pub wn: ArmFrequencies,
    pub arm_kp: [f64; 6],
    pub base: BaseBody,
    pub base_gains: BaseGains,
    pub analysis: Option<ArmAnalysis>,
}

/// A TOML basic string.
fn toml_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn path_string(p: &Path) -> String {
    toml_string(&p.to_string_lossy())
}

/// Floats as Rust prints them (`Debug`: shortest text that reads back to the same bits,
/// `inf` for infinity): valid TOML.
fn list(v: &[f64]) -> String {
    format!("{v:?}")
}

fn margin_text(m: Option<usize>, limit: usize, t_m_s: f64) -> String {
    match m {
        None => "none: unstable without added delay".into(),
        Some(d) if d == limit => format!("at least {d} periods ({:.0} ms)", d as f64 * t_m_s * 1e3),
        Some(d) => format!("{d} periods ({:.0} ms)", d as f64 * t_m_s * 1e3),
    }
}

/// One header line (`#` alone for an empty one).
fn comment(s: &mut String, line: &str) {
    if line.is_empty() {
        s.push_str("#\n");
    } else {
        let _ = writeln!(s, "# {line}");
    }
}

/// The file's text.
pub fn scenario_text(p: &ScenarioPlan) -> String {
    let mut s = String::new();
    let run_t_b = p.regime.run_t_b(p.t_m_s, p.t_b_s);
    let regime_words = match p.regime {
        Regime::SingleRate => "T_b = T_m (single rate, Fig. 2's stand-in), PC off",
        Regime::MultiRate => "T_b slow, PC off (Fig. 3; the observer still records, Fig. 7)",
        Regime::MultiRatePc => "T_b slow, PC on (Figs. 8-10): exact observer, spring budget",
    };
    comment(&mut s, &format!("Made by `{}`.", p.command_line));
    comment(&mut s, &format!("Regime: {regime_words}."));
    comment(&mut s, "");
    comment(
        &mut s,
        "Start pose (`[initial] q_rad`): the joint angles that maximise Yoshikawa's",
    );
    comment(
        &mut s,
        "manipulability w = sqrt(det(J_m J_m^T)) (J_m the arm's end-effector Jacobian, eq. 2)",
    );
    comment(
        &mut s,
        &format!(
            "over {} seeded samples inside the joint limits less {:.0} % of each range at both ends",
            crate::start_pose::SAMPLES,
            crate::start_pose::MARGIN * 100.0
        ),
    );
    comment(
        &mut s,
        "(continuous joints: [-pi, pi] less the margin), then a coordinate search down to",
    );
    comment(
        &mut s,
        &format!(
            "{:e} rad; deterministic. w = {:.6} (best sample {:.6}). Collisions are not checked.",
            crate::start_pose::MIN_STEP_RAD,
            p.start.manipulability,
            p.start.sampled_manipulability
        ),
    );
    comment(&mut s, "");
    let d = p.lambda.diagonal();
    comment(
        &mut s,
        "Arm (eq. 15): Lambda = (J H^-1 J^T)^-1 at the start pose, J = [J_b J_m], base floating;",
    );
    comment(
        &mut s,
        &format!(
            "diagonal {:.4} {:.4} {:.4} kg, {:.5} {:.5} {:.5} kg m^2.",
            d[0], d[1], d[2], d[3], d[4], d[5]
        ),
    );
    comment(
        &mut s,
        "kp = wn^2 / lambda_max(M_block), M = Lambda^-1 (one stiffness per block): the fastest",
    );
    comment(
        &mut s,
        &format!(
            "mode of each block at wn = {} rad/s (translation), {} rad/s (rotation).",
            p.wn.linear, p.wn.angular
        ),
    );
    comment(
        &mut s,
        "K_D from Lambda with damping ratio 1 on every mode (damping_ratio = 1, the loader's",
    );
    comment(&mut s, "modal damping).");
    match &p.analysis {
        None => comment(&mut s, "(draft: the analysis follows once this loads)"),
        Some(a) => {
            let modes: Vec<String> = a
                .modes
                .iter()
                .map(|(w, z)| format!("{w:.2} rad/s zeta {z:.2}"))
                .collect();
            comment(&mut s, &format!("Task modes: {}.", modes.join(", ")));
            comment(
                &mut s,
                "Delay margin of the sampled arm loop at T_m, linearised at the start pose",
            );
            comment(
                &mut s,
                "(arm_ctrl::loop_margin; added delay on state_to_arm + arm_to_plant):",
            );
            comment(
                &mut s,
                &format!(
                    "  base under its PD at T_m: {};",
                    margin_text(a.margin_base_controlled, a.limit, p.t_m_s)
                ),
            );
            comment(
                &mut s,
                &format!(
                    "  base floating:            {}.",
                    margin_text(a.margin_base_floating, a.limit, p.t_m_s)
                ),
            );
        }
    }
    comment(&mut s, "");
    comment(
        &mut s,
        "Base (eq. 16): the paper scenario's gains (150 kg, diag(38, 20, 23) kg m^2, T_b = 0.5 s)",
    );
    comment(
        &mut s,
        "scaled per axis so that wn T_b and zeta stay the paper scenario's:",
    );
    comment(
        &mut s,
        "K_P,i = K_P,paper,i (M_i / M_paper,i) (0.5 s / T_b)^2, K_D,i = K_D,paper,i (M_i / M_paper,i)",
    );
    comment(
        &mut s,
        "(0.5 s / T_b); M_i the base body's mass (x, y, z) and inertia diagonal (rx, ry, rz):",
    );
    comment(
        &mut s,
        &format!(
            "m = {:.4} kg, I = diag({:.4}, {:.4}, {:.4}) kg m^2 (the base with the links fixed to it), T_b = {} s.",
            p.base.mass_kg,
            p.base.inertia_kgm2[0],
            p.base.inertia_kgm2[1],
            p.base.inertia_kgm2[2],
            p.t_b_s
        ),
    );
    comment(&mut s, "");
    comment(
        &mut s,
        "Paths (robot, mount.base_urdf): relative to this file's folder; absolute as written.",
    );
    let _ = writeln!(s, "name = {}", toml_string(&p.name));
    let _ = writeln!(
        s,
        "description = {}",
        toml_string(&format!(
            "{} made by launcher init ({})",
            p.name,
            p.regime.name()
        ))
    );
    let _ = writeln!(s, "robot = {}", path_string(&p.robot));
    let _ = writeln!(s, "ee_link = {}", toml_string(&p.ee_link));
    let _ = writeln!(s, "duration_s = {:?}", p.duration_s);
    let _ = writeln!(s, "t_m_s = {:?}", p.t_m_s);
    let _ = writeln!(s, "t_b_s = {:?}", run_t_b);
    if !p.accept_nonphysical_inertia.is_empty() {
        let names: Vec<String> = p
            .accept_nonphysical_inertia
            .iter()
            .map(|n| toml_string(n))
            .collect();
        let _ = writeln!(s, "accept_nonphysical_inertia = [{}]", names.join(", "));
    }
    if !p.locked_joints.is_empty() {
        let names: Vec<String> = p.locked_joints.iter().map(|n| toml_string(n)).collect();
        let _ = writeln!(
            s,
            "# Held at zero and merged as fixed joints: not joints of the robot."
        );
        let _ = writeln!(s, "locked_joints = [{}]", names.join(", "));
    }
    if let Some((table, pose)) = &p.mount {
        let _ = writeln!(s, "\n[mount]");
        match table {
            MountTable::Body {
                mass_kg,
                inertia_kgm2: [ixx, iyy, izz],
                com_m,
            } => {
                let _ = writeln!(s, "base_mass_kg = {mass_kg:?}");
                let _ = writeln!(
                    s,
                    "base_inertia_kgm2 = {}  # ixx ixy ixz iyy iyz izz, about the CoM",
                    list(&[*ixx, 0.0, 0.0, *iyy, 0.0, *izz])
                );
                let _ = writeln!(s, "base_com_m = {}", list(com_m));
            }
            MountTable::Urdf { path, link } => {
                let _ = writeln!(s, "base_urdf = {}", path_string(path));
                if let Some(l) = link {
                    let _ = writeln!(s, "base_link = {}", toml_string(l));
                }
            }
        }
        let _ = writeln!(
            s,
            "xyz_m = {}  # the arm's root link in the base frame",
            list(&pose.xyz_m)
        );
        let _ = writeln!(
            s,
            "rpy_rad = {}  # roll, pitch, yaw about fixed x, y, z",
            list(&pose.rpy_rad)
        );
    }
    let _ = writeln!(s, "\n[initial]");
    let _ = writeln!(s, "# {}", p.joint_names.join(", "));
    let _ = writeln!(s, "q_rad = {}", list(&p.start.q_rad));
    let _ = writeln!(
        s,
        "# The paper scenario's initial errors: about 0.1 m and 0.1 rad on every axis."
    );
    let _ = writeln!(s, "base_pos_error_m = [0.1, 0.05, -0.05]");
    let _ = writeln!(s, "base_rot_error_rad = [0.1, -0.05, 0.05]");
    let _ = writeln!(s, "ee_pos_error_m = [0.1, -0.05, 0.05]");
    let _ = writeln!(s, "ee_rot_error_rad = [0.05, 0.1, -0.05]");
    let _ = writeln!(s, "\n[arm]");
    let _ = writeln!(s, "kp = {}", list(&p.arm_kp));
    let _ = writeln!(s, "damping_ratio = 1.0");
    let _ = writeln!(s, "\n[base]");
    let _ = writeln!(s, "kp = {}", list(&p.base_gains.kp));
    let _ = writeln!(s, "kd = {}", list(&p.base_gains.kd));
    let _ = writeln!(s, "\n[passivity]");
    let _ = writeln!(
        s,
        "# The paper scenario's PC (scenarios/paper_passivity.toml): exact observer, spring budget"
    );
    let _ = writeln!(
        s,
        "# (E(0) from the base spring; e0 stays zero), threshold deficit, the PC force every T_m."
    );
    let _ = writeln!(s, "enabled = {}", p.regime.pc_enabled());
    let _ = writeln!(s, "e0 = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]");
    let _ = writeln!(s, "deficit = \"threshold\"");
    let _ = writeln!(s, "sampling = \"exact\"");
    let _ = writeln!(s, "budget = \"spring\"");
    let _ = writeln!(s, "application = \"fast_rate\"");
    let _ = writeln!(s, "v_min_linear = 1e-4");
    let _ = writeln!(s, "v_min_angular = 1e-4");
    let _ = writeln!(s, "f_max_linear = inf");
    let _ = writeln!(s, "f_max_angular = inf");
    let _ = writeln!(s, "beta_limit = 0.5");
    let _ = writeln!(s, "\n[channels]");
    let _ = writeln!(
        s,
        "# No impairments: every message arrives in the period it was sent."
    );
    let _ = writeln!(s, "seed = 1");
    let _ = writeln!(s, "\n[watchdog]");
    let _ = writeln!(s, "stale_periods = 80");
    let base_stale = if run_t_b > p.t_m_s { 20 } else { 80 };
    let _ = writeln!(
        s,
        "base_stale_periods = {base_stale}  # periods of T_b: {} s",
        f64::from(base_stale) * run_t_b
    );
    let _ = writeln!(s, "\n[verdict]");
    let _ = writeln!(s, "converged_ratio = 0.01");
    let _ = writeln!(s, "diverged_ratio = 10.0");
    let _ = writeln!(s, "floor_pos_m = 1e-3");
    let _ = writeln!(s, "floor_rot_rad = 1e-3");
    let _ = writeln!(s, "settle_window_s = 5.0");
    let _ = writeln!(s, "guard_pos_m = 100.0");
    let _ = writeln!(s, "guard_rate_radps = 100.0");
    let _ = writeln!(s, "\n[record]");
    let _ = writeln!(s, "every = 1");
    let _ = writeln!(s, "mcap = true");
    let _ = writeln!(s, "mcap_mantissa_bits = 28");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strings_are_escaped() {
        assert_eq!(toml_string(r#"a"b\c"#), r#""a\"b\\c""#);
        assert_eq!(toml_string("x\ny"), r#""x\u000Ay""#);
    }

    #[test]
    fn floats_read_back_to_the_same_bits() {
        let v = [0.1 + 0.2, 1e-17, 123456.789, f64::INFINITY, -0.0];
        let text = format!("v = {}", list(&v));
        let t: toml::Table = text.parse().unwrap();
        let back: Vec<f64> = t["v"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_float().unwrap())
            .collect();
        for (a, b) in v.iter().zip(&back) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
    }
}
