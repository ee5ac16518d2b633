//! The robot the emulator plays and its end of the link: the scenario's model (or one heavier
//! or lighter than the controllers' model), bound at the scenario's hardware address.

use anyhow::{Context, Result};
use bridge::{Emulator, Kind};

/// The robot's clock at power-up (ns): any epoch will do, the bridge never compares clocks;
/// not 0, which the header reserves for "nothing received yet".
pub(crate) const ROBOT_EPOCH_NS: u64 = 1_000_000_000;

/// The robot's end of the link, at `cfg`'s `hardware_addr`, for a period `t_m_s` (lock-step
/// has its delays in `[channels]`, on virtual time, so none on the link).
pub fn robot_link(cfg: &bridge::BridgeConfig, t_m_s: f64, lockstep: bool) -> Result<bridge::Link> {
    bridge::Link::bind(
        cfg.hardware_addr,
        cfg.bridge_addr,
        Kind::Command,
        if lockstep { 0 } else { cfg.link_delay_ns() },
        cfg.in_flight(t_m_s),
    )
    .with_context(|| format!("binding the hardware address {}", cfg.hardware_addr))
}

/// The robot the emulator plays: the scenario's, or one whose arm is heavier or lighter than
/// the model the controllers and the bridge's predictor use (`emulator_mass_scale`); its safe
/// state has the scenario's `[watchdog.safe_state]` gains.
pub fn robot(setup: &scenario::Setup) -> Emulator {
    let cfg = setup.bridge();
    let mut robot = setup.model().clone();
    if cfg.emulator_mass_scale != 1.0 {
        for body in robot.bodies.iter_mut().skip(1) {
            body.inertia.scale(cfg.emulator_mass_scale);
        }
        tracing::warn!(
            scale = cfg.emulator_mass_scale,
            "the emulated arm's masses and inertias differ from the model's"
        );
    }
    Emulator::new(
        robot,
        setup.initial().clone(),
        setup.t_m_s(),
        setup.watchdog().safe_state,
        cfg.command_timeout_periods,
    )
}

/// What the robot saw of the end, for the timing report: the stop obeyed and the largest
/// torques applied.
pub(crate) fn report_end(obj: &mut serde_json::Map<String, serde_json::Value>, emu: &Emulator) {
    obj.insert(
        "stop".into(),
        match emu.stopped() {
            Some((s, tick)) => serde_json::json!({
                "reason": bridge::StopReason::from_code(s.reason),
                "code": s.reason,
                "tick": tick,
            }),
            None => serde_json::Value::Null,
        },
    );
    obj.insert(
        "max_abs_tau_nm".into(),
        serde_json::json!(emu.max_abs_tau()),
    );
}
