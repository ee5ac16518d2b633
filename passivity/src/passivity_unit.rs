//! The passivity observer and controller as their node runs them, every `T_m`.

use crate::reference_flow::ReferencePoint;
use crate::{
    BaseMobility, BaseSpring, Budget, EnergySampling, PassivityError, PortPassivity, PortSample,
};
use messages::{BaseCommand, PcCommand, PlantState};
use nalgebra::{UnitQuaternion, Vector3, Vector6};

#[derive(Debug, Clone, Copy)]
struct Previous {
    t_s: f64,
    position: Vector3<f64>,
    orientation: UnitQuaternion<f64>,
    omega: Vector3<f64>,
}

/// Eqs. (19)-(21) on messages: the port `(F_b, ẋ_b)` with `F_b` the base controller's
/// latest (held) command and `ẋ_b` from the plant state at the fast rate.
pub struct PassivityUnit {
    port: PortPassivity,
    spring: BaseSpring,
    /// Time, base pose and angular velocity of the previous state received (for
    /// `sampling = "exact"`).
    previous: Option<Previous>,
    /// The base's moving reference (tracking case, `crate::reference_flow`) and its point at
    /// the previous state.
    reference: Option<(trajectory::Reference, Option<ReferencePoint>)>,
    /// The robot's mass matrix for the damping limit (`beta_limit`), `None` without one.
    mobility: Option<BaseMobility>,
}

impl PassivityUnit {
    /// `spring`: the base controller's stiffness and set-point (read by `budget = "spring"`).
    pub fn new(port: PortPassivity, spring: BaseSpring) -> Self {
        Self {
            port,
            spring,
            previous: None,
            reference: None,
            mobility: None,
        }
    }

    /// The robot whose mass matrix gives the damping limit (`beta_limit`,
    /// [`crate::damping_limit`]): without it a limited port's `step` is an error.
    pub fn with_model(mut self, model: model::Model) -> Self {
        self.mobility = Some(BaseMobility::new(model));
        self
    }

    /// Observes the port relative to the base's moving `reference` (module
    /// `reference_flow`): velocity and displacement relative to it, the PC damping that
    /// relative velocity, the spring budget against the reference at each state's time.
    pub fn with_reference(mut self, reference: trajectory::Reference) -> Self {
        self.reference = Some((reference, None));
        self
    }

    /// One period. The PC work of the previous period is taken from what the plant reports
    /// it applied (`state.pc_applied`), not from what was asked, so losses, delays and holds
    /// on the PC channel are accounted honestly; with `sampling = "exact"` so is the base
    /// controller's (`state.base_applied`), so that a base command lost or late on its way to
    /// the plant is not booked as if it had acted (which made a phantom deficit for the PC).
    /// The paper's sampling books `base.f_b`, the command received (eq. 19 as printed). The base displacement of the exact sampling
    /// is taken between consecutive states received (one period apart unless the state
    /// channel lost or delayed some). A non-finite input is an error (the divergence guard's
    /// business); the state is then left as it was.
    pub fn step(
        &mut self,
        state: &PlantState,
        base: &BaseCommand,
    ) -> Result<PcCommand, PassivityError> {
        let position = Vector3::from(state.base_pos);
        let orientation = state.base_orientation();
        let mut sample = PortSample {
            f_b: Vector6::from(base.f_b),
            xdot_b: Vector6::from(state.base_twist()),
            f_pc_applied_prev: Vector6::from(state.pc_applied),
            ..PortSample::default()
        };
        if self.port.sampling() == EnergySampling::Exact {
            sample.f_b_applied_prev = Some(Vector6::from(state.base_applied));
        }
        let omega = Vector3::from(state.base_omega);
        if self.port.sampling() == EnergySampling::Exact
            && let Some(p) = &self.previous
        {
            sample.dx_b = displacement(p, state.t_s, &position, &orientation, &omega);
        }
        let mut point = None;
        if let Some((reference, prev)) = &self.reference {
            let now = ReferencePoint::at(reference, state.t_s);
            sample.xdot_b -= now.twist;
            if self.port.sampling() == EnergySampling::Exact
                && let (Some(_), Some(r)) = (&self.previous, prev)
            {
                let p = Previous {
                    t_s: r.t_s,
                    position: r.position,
                    orientation: r.orientation,
                    omega: r.omega(),
                };
                sample.dx_b -=
                    displacement(&p, now.t_s, &now.position, &now.orientation, &now.omega());
            }
            self.spring.position = now.position;
            self.spring.orientation = now.orientation;
            point = Some(now);
        }
        if self.port.budget_kind() == Budget::Spring {
            sample.stored = self.spring.stored(&position, &orientation);
        }
        let mobility = &mut self.mobility;
        let out = self.port.step_with(&sample, || {
            let m = mobility.as_mut().ok_or(PassivityError::NoMobility {
                reason: "and the unit has no robot model",
            })?;
            m.at(state).ok_or(PassivityError::NoMobility {
                reason: "and H is not positive definite at this state",
            })
        })?;
        if let (Some((_, prev)), Some(now)) = (&mut self.reference, point) {
            *prev = Some(now);
        }
        self.previous = Some(Previous {
            t_s: state.t_s,
            position,
            orientation,
            omega,
        });
        Ok(PcCommand {
            tick: state.tick,
            state_tick: state.tick,
            stamp_ns: 0,
            f_pc: out.f_pc.into(),
            e_obs: out.e_obs.into(),
            beta: out.beta.into(),
        })
    }
}

/// The base displacement `[Δp; ∫ω dt]` from the previous state to this one (world).
///
/// `R(k) = exp([φ]×) R(k−1)` gives the rotation vector `φ`; with `φ̇ = ω − ½ φ × ω + O(φ² ω)`
/// and `ω` linear over the period `h`, `∫ω dt = φ + (h²/12) ω(k−1) × ω(k)` up to third-order
/// terms, so the work of a held torque is booked as the plant does it.
fn displacement(
    p: &Previous,
    t_s: f64,
    position: &Vector3<f64>,
    orientation: &UnitQuaternion<f64>,
    omega: &Vector3<f64>,
) -> Vector6<f64> {
    let h = t_s - p.t_s;
    let phi = (orientation * p.orientation.inverse()).scaled_axis();
    let rot = phi + p.omega.cross(omega) * (h * h / 12.0);
    let dp = position - p.position;
    Vector6::new(dp.x, dp.y, dp.z, rot.x, rot.y, rot.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PassivityConfig;

    fn state(
        tick: u64,
        t_s: f64,
        pos: [f64; 3],
        q: UnitQuaternion<f64>,
        w: [f64; 3],
    ) -> PlantState {
        PlantState {
            tick,
            t_s,
            base_pos: pos,
            base_quat: [q.w, q.i, q.j, q.k],
            base_omega: w,
            ..PlantState::default()
        }
    }

    /// The observer alone (PC off) with `sampling`, `T_m` = 10 ms, no spring.
    fn observer(sampling: EnergySampling) -> PassivityUnit {
        let config = PassivityConfig {
            enabled: false,
            sampling,
            ..PassivityConfig::default()
        };
        let spring = BaseSpring {
            kp: [0.0; 6],
            position: Vector3::zeros(),
            orientation: UnitQuaternion::identity(),
        };
        PassivityUnit::new(PortPassivity::new(&config, 0.01).unwrap(), spring)
    }

    /// The exact observer books the held wrench times the displacement between two states.
    #[test]
    fn exact_sampling_uses_the_displacement_between_states() {
        let mut unit = observer(EnergySampling::Exact);
        let base = BaseCommand {
            f_b: [3.0, 0.0, 0.0, 0.0, 0.0, 2.0],
            ..BaseCommand::default()
        };
        let w = [0.0, 0.0, 0.5];
        let q0 = UnitQuaternion::identity();
        let out = unit.step(&state(0, 0.0, [0.0; 3], q0, w), &base).unwrap();
        assert_eq!(out.e_obs, [0.0; 6]);
        // 0.01 s later: 1 mm along x, 5 mrad about z.
        let q1 = UnitQuaternion::from_scaled_axis(Vector3::new(0.0, 0.0, 0.005));
        // The plant held the base command over that period and says so.
        let s1 = PlantState {
            base_applied: base.f_b,
            ..state(1, 0.01, [1e-3, 0.0, 0.0], q1, w)
        };
        let out = unit.step(&s1, &base).unwrap();
        assert!((out.e_obs[0] + 3e-3).abs() < 1e-15, "{:?}", out.e_obs);
        assert!((out.e_obs[5] + 1e-2).abs() < 1e-15, "{:?}", out.e_obs);
    }

    /// A new base command reached the observer but not the plant (lost on `base_to_plant`): the
    /// plant held the old one, 1 N, over the next millimetre; the observer books that, not the
    /// 3 N it received (which would be a phantom 2 mJ of energy delivered).
    #[test]
    fn exact_sampling_books_the_base_wrench_the_plant_held() {
        let mut unit = observer(EnergySampling::Exact);
        let q = UnitQuaternion::identity();
        let new = BaseCommand {
            f_b: [3.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            ..BaseCommand::default()
        };
        unit.step(&state(0, 0.0, [0.0; 3], q, [0.0; 3]), &new)
            .unwrap();
        let s1 = PlantState {
            base_applied: [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            ..state(1, 0.01, [1e-3, 0.0, 0.0], q, [0.0; 3])
        };
        let out = unit.step(&s1, &new).unwrap();
        assert!((out.e_obs[0] + 1e-3).abs() < 1e-15, "{:?}", out.e_obs);
        // The paper's sampling books the command it received, as eq. (19) is printed.
        let mut unit = observer(EnergySampling::Paper);
        let moving = |tick, t| PlantState {
            base_vel: [0.1, 0.0, 0.0],
            base_applied: [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            ..state(tick, t, [0.0; 3], q, [0.0; 3])
        };
        let out = unit.step(&moving(0, 0.0), &new).unwrap();
        assert!((out.e_obs[0] + 3e-3).abs() < 1e-15, "{:?}", out.e_obs);
    }
}
