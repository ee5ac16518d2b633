//! `plant dynamics`: the model evaluated state by state from JSON lines, the way people use
//! Pinocchio from a REPL to debug a model.

use model::{
    Configuration, Data, Model, aba, crba, jacobians, kinetic_energy, momentum, nonlinear_effects,
};
use nalgebra::{DVector, Quaternion, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use std::io::{BufRead, Write};

/// One input line. Every field is optional and defaults to zero (identity orientation).
/// Units and frames: [`model::conventions`].
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DynamicsInput {
    pub base_pos: Option<[f64; 3]>,
    /// `[w, x, y, z]`, base to world.
    pub base_quat: Option<[f64; 4]>,
    pub q: Option<Vec<f64>>,
    pub base_vel: Option<[f64; 3]>,
    pub base_omega: Option<[f64; 3]>,
    pub dq: Option<Vec<f64>>,
    pub base_force: Option<[f64; 3]>,
    pub base_torque: Option<[f64; 3]>,
    pub tau: Option<Vec<f64>>,
}

#[derive(Debug, Serialize)]
struct DynamicsOutput {
    line: usize,
    base_acc: [f64; 3],
    base_alpha: [f64; 3],
    ddq: Vec<f64>,
    #[serde(rename = "H")]
    h: Vec<f64>,
    c: Vec<f64>,
    ee_pos: [f64; 3],
    ee_quat: [f64; 4],
    ee_twist: [f64; 6],
    momentum: [f64; 6],
    kinetic_energy: f64,
}

fn joint_vec(field: &str, v: &Option<Vec<f64>>, nj: usize) -> Result<DVector<f64>, String> {
    match v {
        None => Ok(DVector::zeros(nj)),
        Some(v) if v.len() != nj => Err(format!(
            "`{field}` has {} entries, the model has {nj} joints",
            v.len()
        )),
        Some(v) => Ok(DVector::from_column_slice(v)),
    }
}

fn finite(field: &str, v: &[f64]) -> Result<(), String> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(format!("`{field}[{i}]` is not finite")),
        None => Ok(()),
    }
}

/// Builds configuration, velocity and force from one input, checking every field.
pub fn parse_input(
    model: &Model,
    input: &DynamicsInput,
) -> Result<(Configuration, DVector<f64>, DVector<f64>), String> {
    let nj = model.nj();
    let v3 = |f: &str, v: &Option<[f64; 3]>| -> Result<Vector3<f64>, String> {
        let a = v.unwrap_or([0.0; 3]);
        finite(f, &a)?;
        Ok(Vector3::from(a))
    };
    let quat = input.base_quat.unwrap_or([1.0, 0.0, 0.0, 0.0]);
    finite("base_quat", &quat)?;
    let qn = Quaternion::new(quat[0], quat[1], quat[2], quat[3]);
    let norm = qn.norm();
    if (norm - 1.0).abs() > 1e-3 {
        return Err(format!(
            "`base_quat` must be a unit quaternion [w, x, y, z], its norm is {norm}"
        ));
    }
    let q = joint_vec("q", &input.q, nj)?;
    let dq = joint_vec("dq", &input.dq, nj)?;
    let tau = joint_vec("tau", &input.tau, nj)?;
    finite("q", q.as_slice())?;
    finite("dq", dq.as_slice())?;
    finite("tau", tau.as_slice())?;
    let cfg = Configuration {
        base_pos: v3("base_pos", &input.base_pos)?,
        base_quat: UnitQuaternion::from_quaternion(qn),
        q,
    };
    let mut nu = DVector::zeros(model.nv());
    nu.fixed_rows_mut::<3>(0)
        .copy_from(&v3("base_vel", &input.base_vel)?);
    nu.fixed_rows_mut::<3>(3)
        .copy_from(&v3("base_omega", &input.base_omega)?);
    nu.rows_mut(6, nj).copy_from(&dq);
    let mut f = DVector::zeros(model.nv());
    f.fixed_rows_mut::<3>(0)
        .copy_from(&v3("base_force", &input.base_force)?);
    f.fixed_rows_mut::<3>(3)
        .copy_from(&v3("base_torque", &input.base_torque)?);
    f.rows_mut(6, nj).copy_from(&tau);
    Ok((cfg, nu, f))
}

fn evaluate(
    model: &Model,
    data: &mut Data,
    line: usize,
    input: &DynamicsInput,
) -> Result<DynamicsOutput, String> {
    let (cfg, nu, f) = parse_input(model, input)?;
    let ddq = aba(model, data, &cfg, &nu, &f).clone();
    let h = crba(model, data, &cfg);
    // Row-major; H is symmetric, but say what we mean.
    let h_rows: Vec<f64> = h.transpose().as_slice().to_vec();
    let c = nonlinear_effects(model, data, &cfg, &nu)
        .as_slice()
        .to_vec();
    jacobians(model, data, &cfg);
    let twist = model::ee_twist(data, &nu);
    let ee = data.ee;
    let ee_q = UnitQuaternion::from_matrix(&ee.rotation);
    let mom = momentum(model, data, &cfg, &nu);
    let ke = kinetic_energy(model, data, &cfg, &nu);
    let nj = model.nj();
    Ok(DynamicsOutput {
        line,
        base_acc: [ddq[0], ddq[1], ddq[2]],
        base_alpha: [ddq[3], ddq[4], ddq[5]],
        ddq: ddq.rows(6, nj).iter().copied().collect(),
        h: h_rows,
        c,
        ee_pos: ee.translation.into(),
        ee_quat: [ee_q.w, ee_q.i, ee_q.j, ee_q.k],
        ee_twist: twist.into(),
        momentum: mom.into(),
        kinetic_energy: ke,
    })
}

/// Reads JSON lines from `input`, writes one JSON line per good state to `output` and one
/// message per bad line to `errors` (naming the line number). Returns the number of bad lines.
pub fn run_dynamics_tool(
    model: &Model,
    input: impl BufRead,
    mut output: impl Write,
    mut errors: impl Write,
) -> std::io::Result<usize> {
    let mut data = Data::new(model);
    let mut bad = 0;
    for (i, line) in input.lines().enumerate() {
        let n = i + 1;
        let line = line?;
        if line.trim().is_empty() {
            continue;
        }
        let result = serde_json::from_str::<DynamicsInput>(&line)
            .map_err(|e| format!("{e}").replace(" at line 1 column", " at column"))
            .and_then(|inp| evaluate(model, &mut data, n, &inp));
        match result {
            Ok(out) => {
                serde_json::to_writer(&mut output, &out).map_err(std::io::Error::other)?;
                writeln!(output)?;
            }
            Err(e) => {
                bad += 1;
                writeln!(errors, "stdin line {n}: {e}")?;
            }
        }
    }
    output.flush()?;
    Ok(bad)
}
