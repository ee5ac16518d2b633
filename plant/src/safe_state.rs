//! The plant's safe state: what replaces a command whose sender went stale or died.
//!
//! A damping law on the measured rates, computed by the plant itself every `T_m`, so it needs no
//! other process and is passive by construction (power `-xdot^T D xdot <= 0`). Applied at the
//! plant's fast rate there is no zero-order-hold limit to respect (`d T_m / m` is tiny).
//! Frames as in [`model::conventions`]: base wrench `[f; n]` in world at the base centre of mass,
//! base twist `[v; omega]` in world.

use messages::{ArmCommand, BaseCommand, PlantState};
use serde::{Deserialize, Serialize};

/// Gains of the damping laws (scenario table `[watchdog.safe_state]`).
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SafeState {
    /// Joint damping `tau = -d_q dq` (N m s/rad), the same for every joint.
    pub joint_damping_nmsprad: f64,
    /// Base damping hold `F_b = -D_b xdot_b`: `[N s/m x3, N m s/rad x3]`, world axes.
    pub base_damping: [f64; 6],
}

impl Default for SafeState {
    /// Joint damping well inside the sampling limit of the zero-order hold: a damper `d` held
    /// over `T_m` on a joint of inertia `I` is stable only for `d T_m / I < 2`, and the LWR's
    /// wrist joints have `I` of about 3e-3 kg m^2 about their axes (10 N m s/rad diverged to NaN
    /// at 1 kHz; test `link_watchdog` of the bridge). Base damping of the paper scenarios' base
    /// PD (`k_D`), which at 1 kHz is far from any sampling limit (150 kg, 20-38 kg m^2).
    fn default() -> Self {
        Self {
            joint_damping_nmsprad: 2.0,
            base_damping: [600.0, 600.0, 600.0, 152.0, 80.0, 92.0],
        }
    }
}

impl SafeState {
    /// Joint damping torques for the state `s` (replaces the arm command).
    pub fn arm_command(&self, s: &PlantState) -> ArmCommand {
        ArmCommand {
            tick: s.tick,
            state_tick: s.tick,
            n_joints: s.joints() as u64,
            tau: std::array::from_fn(|j| {
                if j < s.joints() {
                    -self.joint_damping_nmsprad * s.dq[j]
                } else {
                    0.0
                }
            }),
            ..ArmCommand::default()
        }
    }

    /// Base damping hold for the state `s` (replaces the base command, PC part zero: the
    /// damper is passive on its own).
    pub fn base_command(&self, s: &PlantState) -> BaseCommand {
        let xdot = s.base_twist();
        BaseCommand {
            tick: s.tick,
            state_tick: s.tick,
            f_b: std::array::from_fn(|i| -self.base_damping[i] * xdot[i]),
            ..BaseCommand::default()
        }
    }

    /// Gains must be finite and non-negative; the error names the key.
    pub fn validate(&self) -> Result<(), InvalidSafeState> {
        let d = self.joint_damping_nmsprad;
        if !(d.is_finite() && d >= 0.0) {
            return Err(InvalidSafeState {
                field: "joint_damping_nmsprad".into(),
                reason: format!("must be finite and >= 0, got {d}"),
            });
        }
        if let Some(i) = self
            .base_damping
            .iter()
            .position(|x| !(x.is_finite() && *x >= 0.0))
        {
            return Err(InvalidSafeState {
                field: format!("base_damping[{i}]"),
                reason: format!("must be finite and >= 0, got {}", self.base_damping[i]),
            });
        }
        Ok(())
    }
}

/// A refused [`SafeState`] gain and why, as separate data (a scenario prefixes the field with
/// its table, `watchdog.safe_state`).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("`{field}` {reason}")]
pub struct InvalidSafeState {
    pub field: String,
    pub reason: String,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn damping_only_takes_energy_out() {
        let s = PlantState {
            n_joints: 7,
            dq: messages::joint_array(&[1.0, -2.0, 0.5, 0.0, 3.0, -1.0, 0.2]),
            base_vel: [0.1, -0.2, 0.3],
            base_omega: [-0.4, 0.5, 0.6],
            ..PlantState::default()
        };
        let safe = SafeState::default();
        let a = safe.arm_command(&s);
        let p_arm: f64 = a.tau.iter().zip(&s.dq).map(|(t, w)| t * w).sum();
        assert!(p_arm < 0.0);
        let b = safe.base_command(&s);
        let p_base: f64 = b.f_b.iter().zip(s.base_twist()).map(|(f, v)| f * v).sum();
        assert!(p_base < 0.0);
        assert_eq!(b.f_pc, [0.0; 6]);
    }

    #[test]
    fn negative_gain_names_the_key() {
        let mut s = SafeState::default();
        s.base_damping[4] = -1.0;
        let e = s.validate().expect_err("rejected");
        assert_eq!(e.field, "base_damping[4]");
        assert!(
            e.to_string().contains("`base_damping[4]` must be finite"),
            "{e}"
        );
    }
}
