//! The per-period CSV recording: one header row, SI units in the column names.

use crate::Tick;
use crate::reference_columns::{reference_header, reference_values};
use std::io::Write;
use trajectory::Reference;

const AXES6: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];

/// The header, built once. Column groups (world frame, `[linear; angular]`):
/// time; base and end-effector pose errors (eq. 4 and yaw/pitch/roll of `R_d R^T`); observed
/// energy per dof (eq. 19); the true energy absorbed through the base port per dof (the
/// plant's RK4 integral of `−F'_b · ẋ_b`, same sign as `E_obs`; `NaN` = not measured, the
/// hardware bridge); PC wrench applied; base controller wrench `F_b` (eq. 16, held);
/// arm wrench `F_m` (eq. 15); joint torques (eq. 7); the plant state; PC damping `beta`
/// (eq. 20); the end effector's and the base's reference poses (`crate::reference_columns`);
/// kinetic energy; the age (periods) of the arm, base and PC command the plant holds
/// (-1 before the first; delays show as a steady age, losses and outages as a rising one);
/// the inputs in the safe state (bit 0 arm, 1 base, 2 passivity), last.
pub fn csv_header(nj: usize) -> String {
    let mut cols: Vec<String> = vec!["t_s".into()];
    for who in ["base", "ee"] {
        for a in ["x_m", "y_m", "z_m", "yaw_rad", "pitch_rad", "roll_rad"] {
            cols.push(format!("{who}_err_{a}"));
        }
    }
    let wrench_units = |i: usize| if i < 3 { "N" } else { "Nm" };
    cols.extend(AXES6.iter().map(|a| format!("e_obs_{a}_J")));
    cols.extend(AXES6.iter().map(|a| format!("e_true_{a}_J")));
    for name in ["f_pc", "f_b", "f_m"] {
        cols.extend(
            AXES6
                .iter()
                .enumerate()
                .map(|(i, a)| format!("{name}_{a}_{}", wrench_units(i))),
        );
    }
    cols.extend((1..=nj).map(|j| format!("tau_{j}_Nm")));
    cols.extend(["x", "y", "z"].iter().map(|a| format!("base_pos_{a}_m")));
    cols.extend(
        ["w", "x", "y", "z"]
            .iter()
            .map(|a| format!("base_quat_{a}")),
    );
    cols.extend((1..=nj).map(|j| format!("q_{j}_rad")));
    cols.extend(["x", "y", "z"].iter().map(|a| format!("base_vel_{a}_mps")));
    cols.extend(
        ["x", "y", "z"]
            .iter()
            .map(|a| format!("base_omega_{a}_radps")),
    );
    cols.extend((1..=nj).map(|j| format!("dq_{j}_radps")));
    cols.extend(
        AXES6
            .iter()
            .enumerate()
            .map(|(i, a)| format!("beta_{a}_{}", if i < 3 { "Nspm" } else { "Nmsprad" })),
    );
    cols.extend(reference_header());
    cols.push("kinetic_energy_J".into());
    cols.extend(
        ["arm", "base", "pc"]
            .iter()
            .map(|w| format!("{w}_cmd_age_ticks")),
    );
    cols.push("safe_state_mask".into());
    cols.join(",")
}

/// Writes ticks as CSV rows, every `every`-th period.
pub struct CsvRecorder<W: Write> {
    out: W,
    every: u64,
    /// The robot's joints: the joint columns of every row (a command not yet received, whose
    /// `n_joints` is 0, still fills them, with its zeros).
    nj: usize,
    /// The end effector's and the base's references, for the reference columns.
    references: Option<[Reference; 2]>,
}

impl<W: Write> CsvRecorder<W> {
    /// A recorder for a robot of `nj` actuated joints (the joint columns `tau_j`, `q_j`, `dq_j`
    /// for `j = 1..=nj`; a prismatic joint's are in N, m, m/s under the same names).
    pub fn new(mut out: W, every: u32, nj: usize) -> std::io::Result<Self> {
        writeln!(out, "{}", csv_header(nj))?;
        Ok(Self {
            out,
            every: u64::from(every.max(1)),
            nj: nj.min(messages::MAX_JOINTS),
            references: None,
        })
    }

    /// Writes the end effector's (`ee`) and the base's reference in the reference columns
    /// (else `NaN`: not known to this recorder).
    pub fn with_references(mut self, ee: Reference, base: Reference) -> Self {
        self.references = Some([ee, base]);
        self
    }

    pub fn record(&mut self, t: &Tick) -> std::io::Result<()> {
        if !t.state.tick.is_multiple_of(self.every) {
            return Ok(());
        }
        let s = &t.state;
        let nj = self.nj;
        let refs = reference_values(self.references.as_ref(), s.t_s);
        let o = &mut self.out;
        // ryu: shortest round-trip text, several times faster than `{}` (the recording is most
        // of `launcher sim`'s time), and the same bytes for the same number on every run.
        let mut buf = ryu::Buffer::new();
        o.write_all(buf.format(s.t_s).as_bytes())?;
        let mut put = |vals: &[f64]| -> std::io::Result<()> {
            for &v in vals {
                o.write_all(b",")?;
                o.write_all(buf.format(v).as_bytes())?;
            }
            Ok(())
        };
        for e in [&t.base_err, &t.ee_err] {
            put(e.pos.as_slice())?;
            put(&e.ypr)?;
        }
        put(&t.pc.e_obs)?;
        put(&t.e_true.unwrap_or([f64::NAN; 6]))?;
        put(&t.pc_applied)?;
        put(&t.base.f_b)?;
        put(&t.arm.f_m)?;
        put(&t.arm.tau[..nj])?;
        put(&s.base_pos)?;
        put(&s.base_quat)?;
        put(&s.q[..nj])?;
        put(&s.base_vel)?;
        put(&s.base_omega)?;
        put(&s.dq[..nj])?;
        put(&t.pc.beta)?;
        put(&refs)?;
        put(&[t.kinetic_energy])?;
        let [a, b, c] = t.cmd_age;
        writeln!(o, ",{a},{b},{c},{}", t.safe_mask)
    }

    pub fn finish(mut self) -> std::io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}
