//! The passivity observer and controller as their node runs them, every `T_m`.

use crate::{PassivityError, PortPassivity};
use messages::{BaseCommand, PcCommand, PlantState};
use nalgebra::Vector6;

/// Eqs. (19)-(21) on messages: the port `(F_b, xdot_b)` with `F_b` the base controller's
/// latest (held) command and `xdot_b` from the plant state at the fast rate.
pub struct PassivityUnit {
    port: PortPassivity,
}

impl PassivityUnit {
    pub fn new(port: PortPassivity) -> Self {
        Self { port }
    }

    /// One period. The PC work of the previous period is taken from what the plant reports
    /// it applied (`state.pc_applied`), not from what was asked, so losses, delays and holds
    /// on the PC channel are accounted honestly. A non-finite input is an error (the
    /// divergence guard's business); the state is then left as it was.
    pub fn step(
        &mut self,
        state: &PlantState,
        base: &BaseCommand,
    ) -> Result<PcCommand, PassivityError> {
        let out = self.port.step(
            &Vector6::from(base.f_b),
            &Vector6::from(state.base_twist()),
            &Vector6::from(state.pc_applied),
        )?;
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
