//! The hardware bridge's settings: the scenario's optional `[bridge]` table. They live with the
//! scenario (which validates them with the rest of the file); the `bridge` crate uses them.

use crate::FieldError;
use serde::{Deserialize, Serialize};
use std::net::SocketAddr;

/// Addresses, the added link delay, and the two watchdog periods. The defaults keep the link
/// on loopback: nothing listens beyond this machine unless a scenario says so.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct BridgeConfig {
    /// Where the bridge listens; the hardware sends its state packets here.
    pub bridge_addr: SocketAddr,
    /// Where the hardware listens; the bridge sends its command packets here.
    pub hardware_addr: SocketAddr,
    /// Delay added to every datagram in each direction (s), for tests of a slow link; 0 in
    /// normal use. The launcher's `--link-delay-ms` overrides it.
    pub link_delay_s: f64,
    /// Hardware side: periods `T_m` without a valid command after which the robot goes to its
    /// safe state (plant `[watchdog.safe_state]` damping).
    pub command_timeout_periods: u32,
    /// Bridge side: without a valid state for this long (s) the bridge gives up and exits with
    /// an error, which stops the run.
    pub hardware_timeout_s: f64,
    /// What the bridge publishes as `plant/state` in real time: the measurement rolled forward
    /// over the commands in flight (`"model"`, the bridge's `Predictor`), or the raw measurement
    /// (`"off"`). Without delay on the link the two are the same message.
    pub prediction: Prediction,
    /// The longest round trip (periods `T_m`) the predictor rolls over; a longer one stops the
    /// run with an error. Each period costs one RK4 step (about 6-8 us here) per cycle.
    pub max_prediction_periods: u32,
    /// Emulator only: its robot's arm links are this many times as heavy (mass and inertia)
    /// as the scenario's model, which the controllers and the predictor use: a model error to
    /// test the prediction against. 1 in normal use.
    pub emulator_mass_scale: f64,
    /// How long the bridge waits for the robot's first state (s) before it gives up (the
    /// launcher waits 20 s for every node to report ready).
    pub startup_timeout_s: f64,
    /// How far the robot's first state may be from the scenario's `[initial]`: joint angles and
    /// the base's rotation angle (rad), base position (m), every rate (rad/s or m/s). Beyond, the
    /// bridge stops the robot and refuses to start, naming each difference.
    pub start_tolerance_rad: f64,
    pub start_tolerance_m: f64,
    pub start_tolerance_rate: f64,
}

/// The bridge's delay compensation ([`BridgeConfig::prediction`]).
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Prediction {
    /// Publish the state predicted for the moment the next command acts.
    Model,
    /// Publish each measurement as it arrives.
    Off,
}

impl Default for BridgeConfig {
    fn default() -> Self {
        Self {
            bridge_addr: SocketAddr::from(([127, 0, 0, 1], 47210)),
            hardware_addr: SocketAddr::from(([127, 0, 0, 1], 47211)),
            link_delay_s: 0.0,
            command_timeout_periods: 50,
            hardware_timeout_s: 1.0,
            prediction: Prediction::Model,
            max_prediction_periods: 50,
            emulator_mass_scale: 1.0,
            startup_timeout_s: 10.0,
            start_tolerance_rad: 0.01,
            start_tolerance_m: 0.01,
            start_tolerance_rate: 0.01,
        }
    }
}

/// How far the robot's first state may be from the scenario's (`[bridge] start_tolerance_*`);
/// the bridge's `start_differences` names what lies beyond.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StartTolerance {
    /// Joint angles and the base's rotation angle (rad).
    pub angle_rad: f64,
    /// Base position (m).
    pub position_m: f64,
    /// Every rate: joint rates (rad/s), base velocity (m/s) and angular velocity (rad/s).
    pub rate: f64,
}

/// Environment variable the launcher sets for `--link-delay-ms` (overrides `link_delay_s`).
pub const LINK_DELAY_ENV: &str = "SATBOT_LINK_DELAY_MS";

impl BridgeConfig {
    /// Checks the values against the fast period `t_m_s`; the error names the key within
    /// the table.
    pub fn validate(&self, t_m_s: f64) -> Result<(), FieldError> {
        let d = self.link_delay_s;
        if !(d.is_finite() && (0.0..=1.0).contains(&d)) {
            return Err(FieldError::new(
                "link_delay_s",
                format!("must be within 0 and 1 s, got {d}"),
            ));
        }
        let h = self.hardware_timeout_s;
        if !(h.is_finite() && h > 0.0) {
            return Err(FieldError::new(
                "hardware_timeout_s",
                format!("must be positive, got {h}"),
            ));
        }
        // A round trip must fit in the timeout, or the robot would never leave its safe state.
        let round_trip = (2.0 * d / t_m_s).ceil() as u64 + 2;
        if u64::from(self.command_timeout_periods) <= round_trip {
            return Err(FieldError::new(
                "command_timeout_periods",
                format!(
                    "must exceed the round trip of {round_trip} periods, got {}",
                    self.command_timeout_periods
                ),
            ));
        }
        let m = self.max_prediction_periods;
        if !(1..=1000).contains(&m) {
            return Err(FieldError::new(
                "max_prediction_periods",
                format!("must be within 1 and 1000, got {m}"),
            ));
        }
        if self.prediction == Prediction::Model && round_trip > u64::from(m) {
            return Err(FieldError::new(
                "max_prediction_periods",
                format!(
                    "must cover the round trip of {round_trip} periods that `link_delay_s` makes, got {m}"
                ),
            ));
        }
        let k = self.emulator_mass_scale;
        if !(k.is_finite() && k > 0.0) {
            return Err(FieldError::new(
                "emulator_mass_scale",
                format!("must be positive, got {k}"),
            ));
        }
        let s = self.startup_timeout_s;
        if !(s.is_finite() && s > 0.0 && s <= 15.0) {
            return Err(FieldError::new(
                "startup_timeout_s",
                format!(
                    "must be within 0 and 15 s (the launcher waits 20 s for the bridge), got {s}"
                ),
            ));
        }
        for (key, v) in [
            ("start_tolerance_rad", self.start_tolerance_rad),
            ("start_tolerance_m", self.start_tolerance_m),
            ("start_tolerance_rate", self.start_tolerance_rate),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(FieldError::new(
                    key,
                    format!("must be finite and >= 0, got {v}"),
                ));
            }
        }
        if self.bridge_addr == self.hardware_addr {
            return Err(FieldError::new(
                "hardware_addr",
                "must differ from `bridge_addr`",
            ));
        }
        Ok(())
    }

    /// `link_delay_s`, or the launcher's override from the environment, in ns.
    pub fn link_delay_ns(&self) -> u64 {
        let ms = std::env::var(LINK_DELAY_ENV)
            .ok()
            .and_then(|v| v.parse::<f64>().ok())
            .filter(|v| v.is_finite() && *v >= 0.0);
        match ms {
            Some(ms) => (ms * 1e6) as u64,
            None => (self.link_delay_s * 1e9) as u64,
        }
    }

    /// The start-state tolerances.
    pub fn start_tolerance(&self) -> StartTolerance {
        StartTolerance {
            angle_rad: self.start_tolerance_rad,
            position_m: self.start_tolerance_m,
            rate: self.start_tolerance_rate,
        }
    }

    /// Room for the datagrams in flight in the delay queue at one packet per `T_m`.
    pub fn in_flight(&self, t_m_s: f64) -> usize {
        (self.link_delay_ns() as f64 / (t_m_s * 1e9)).ceil() as usize * 4 + 16
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_on_loopback() {
        let c = BridgeConfig::default();
        assert!(c.validate(1e-3).is_ok());
        assert!(c.bridge_addr.ip().is_loopback() && c.hardware_addr.ip().is_loopback());
    }

    #[test]
    fn errors_name_the_key() {
        let c = BridgeConfig {
            link_delay_s: 0.1,
            ..BridgeConfig::default()
        };
        assert_eq!(c.validate(1e-3).unwrap_err().key, "command_timeout_periods");
        let c = BridgeConfig {
            link_delay_s: -1.0,
            ..BridgeConfig::default()
        };
        assert_eq!(c.validate(1e-3).unwrap_err().key, "link_delay_s");
    }
}
