//! The port for a moving base reference: what the observer counts so that the reference's own
//! power flow is not booked as energy the loop generated.
//!
//! # Why the regulation observer is wrong here
//! With a moving reference the base controller's spring and damper hang between the base and
//! the reference: `F_pd = K_P Δx + K_D (ẋ_ref − ẋ_b)` (`base_ctrl::eq16_tracking`). Energy
//! then enters the controller through two ports, the base `(F_b, ẋ_b)` and the reference
//! `(F_pd, ẋ_ref)`: the reference, an ideal motion source, does work `F_pd · ẋ_ref` on it.
//! Eq. (19) sees only the first, so while the base is dragged along a perfectly tracked
//! slew it books `−∫ F_b ẋ_b dt = −ΔKE` — the kinetic energy the reference asked for — as
//! generated energy, and the PC would brake the commanded motion.
//!
//! # What is counted instead
//! The port's velocity relative to the reference, `v = ẋ_b − ẋ_ref(t)`, with `ẋ_ref` the
//! reference's own (continuous) velocity at each fast tick `t = k T_m`:
//! `E_obs(k) = E_obs(k−1) − F_b(k) v(k) T_m − F_pc,applied(k−1) v(k−1) T_m` (paper sampling),
//! `−(F_b(k−1) + F_pc,applied(k−1)) · (Δx_b − Δx_ref)` (exact sampling), i.e. eq. (19) plus the
//! reference's power `F_b · ẋ_ref`. In continuous time and with `F_b = F_pd` this is
//! `∫ F_pd (ẋ_ref − ẋ_b) dt = ½ Δxᵀ K_P Δx |₀ᵗ + ∫ ėᵀ K_D ė dt ≥ −E(0)`: passive, whatever the
//! reference does. The PC, eq. (21), then damps the same relative velocity,
//! `F_pc = −β (ẋ_b − ẋ_ref)`, so the energy it removes is counted on the same port and it
//! never brakes the reference's motion itself; the spring budget holds
//! `½ K_P Δx²` against the reference at `t`.
//!
//! # What is not exact
//! `F_b` includes eq. (16)'s coupling `J_bᵀ F_m`, which is not attached to the reference: its
//! share `J_bᵀ F_m · ẋ_ref` is credited to the reference too. Separating it would need
//! `J_bᵀ F_m(k_b)` at the observer (a field of `BaseCommand`, a `#[repr(C)]` message), left
//! undone. For a constant reference `ẋ_ref = 0` and this is eq. (19) exactly (the unit keeps
//! eq. (19)'s own code path then, bit for bit). The passivity of the multi-rate loop with a
//! moving reference is not proven here: the claim is only that the observer reads zero on a
//! perfectly tracked reference (`passivity/tests/tracking_1dof.rs`) and tells active from
//! passive as in regulation otherwise.

use nalgebra::{UnitQuaternion, Vector3, Vector6};
use trajectory::Reference;

/// The reference at one fast tick, as the observer uses it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ReferencePoint {
    pub t_s: f64,
    pub position: Vector3<f64>,
    pub orientation: UnitQuaternion<f64>,
    /// `[v_ref; ω_ref]` (world).
    pub twist: Vector6<f64>,
}

impl ReferencePoint {
    pub fn at(reference: &Reference, t_s: f64) -> Self {
        let r = reference.sample(t_s);
        Self {
            t_s,
            position: r.position,
            orientation: r.orientation,
            twist: r.twist,
        }
    }

    pub fn omega(&self) -> Vector3<f64> {
        Vector3::new(self.twist[3], self.twist[4], self.twist[5])
    }
}
