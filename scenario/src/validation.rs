//! The checks of a parsed scenario that need no robot: periods, gains, the passivity
//! configuration, initial values, the verdict rule, channels, watchdogs, recording and the
//! bridge. Each error names the key in the file; the first one found is reported.

use crate::file::MCAP_EXACT_BITS;
use crate::{FieldError, Initial, ScenarioFile, VerdictRule, Watchdog};
use arm_ctrl::PdGains;
use base_ctrl::rate_ratio;
use nalgebra::Vector3;
use passivity::PortPassivity;

/// The shortest fast period accepted (s).
pub const MIN_T_M_S: f64 = 1e-6;

/// What the checks make on the way, so that it is made once.
pub(crate) struct Checked {
    /// `n = T_b / T_m`.
    pub ratio: u32,
    /// Number of fast periods to run.
    pub ticks: u64,
    /// `K_Pb`, `K_Db` of eq. (16).
    pub base_gains: PdGains,
    pub port: PortPassivity,
}

/// Every check of `file` that needs no robot, in the order the keys are reported.
pub(crate) fn validate(file: &ScenarioFile) -> Result<Checked, FieldError> {
    name(&file.name)?;
    let (ratio, ticks) = periods(file)?;
    // Checked here, made once the robot is loaded (a damping ratio needs its inertia).
    file.arm
        .damping()
        .map_err(|e| FieldError::from(e).within("arm"))?;
    let base_gains = file
        .base
        .to_gains()
        .map_err(|e| FieldError::from(e).within("base"))?;
    let in_passivity = |e| FieldError::from(e).within("passivity");
    file.passivity.validate().map_err(in_passivity)?;
    let port = PortPassivity::new(&file.passivity, file.t_m_s).map_err(in_passivity)?;
    initial_values(&file.initial)?;
    verdict(&file.verdict)?;
    channels(file)?;
    watchdog(&file.watchdog)?;
    if file.record.every == 0 {
        return Err(FieldError::new("record.every", "must be at least 1"));
    }
    if !(1..=MCAP_EXACT_BITS).contains(&file.record.mcap_mantissa_bits) {
        return Err(FieldError::new(
            "record.mcap_mantissa_bits",
            format!("must be 1 to {MCAP_EXACT_BITS} ({MCAP_EXACT_BITS} keeps every bit)"),
        ));
    }
    file.bridge
        .validate(file.t_m_s)
        .map_err(|e| e.within("bridge"))?;
    Ok(Checked {
        ratio,
        ticks,
        base_gains,
        port,
    })
}

/// `name`: it becomes one component of the output folder's path (`out/<name>-<time>/`), so it
/// must be one, and a harmless one: not empty, no separator, no leading dot (`..`, hidden
/// folders), no control character.
fn name(name: &str) -> Result<(), FieldError> {
    let why = if name.is_empty() {
        Some("must not be empty")
    } else if name.contains(['/', '\\']) {
        Some("must not contain a path separator (`/` or `\\`)")
    } else if name.starts_with('.') {
        Some("must not start with a dot")
    } else if name.chars().any(char::is_control) {
        Some("must not contain a control character")
    } else if name.len() > 100 {
        Some("must be at most 100 bytes")
    } else {
        None
    };
    match why {
        Some(why) => Err(FieldError::new(
            "name",
            format!(
                "{why}, got {name:?}: the name is one component of the output folder's path \
                 (letters, digits, `_`, `-`)"
            ),
        )),
        None => Ok(()),
    }
}

/// `duration_s`, `t_m_s`, `t_b_s`: the rate ratio `n = T_b / T_m` and the number of fast
/// periods.
fn periods(file: &ScenarioFile) -> Result<(u32, u64), FieldError> {
    for (key, v) in [
        ("duration_s", file.duration_s),
        ("t_m_s", file.t_m_s),
        ("t_b_s", file.t_b_s),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(FieldError::new(
                key,
                format!("must be a positive number of seconds, got {v}"),
            ));
        }
    }
    // The nodes keep time in whole nanoseconds (a period of 0 ns would divide by zero) and
    // no clock of this kind of machine ticks faster than a microsecond.
    if file.t_m_s < MIN_T_M_S {
        return Err(FieldError::new(
            "t_m_s",
            format!("must be at least {MIN_T_M_S} s (1 us), got {}", file.t_m_s),
        ));
    }
    let ratio = rate_ratio(file.t_m_s, file.t_b_s).map_err(|e| {
        FieldError::new(
            "t_b_s",
            format!("{e} (t_m_s = {}, t_b_s = {})", file.t_m_s, file.t_b_s),
        )
    })?;
    let ticks = (file.duration_s / file.t_m_s).round();
    if !(1.0..=1e10).contains(&ticks) {
        return Err(FieldError::new(
            "duration_s",
            format!("gives {ticks} periods of t_m_s; need 1 to 1e10"),
        ));
    }
    Ok((ratio, ticks as u64))
}

/// `[initial]`: every number finite, every rotation error below pi (a rotation vector of
/// angle pi or more names the same rotation as a shorter one the other way).
fn initial_values(ini: &Initial) -> Result<(), FieldError> {
    for (key, v) in [
        ("initial.q_rad", &ini.q_rad[..]),
        ("initial.dq_radps", &ini.dq_radps),
        ("initial.base_pos_m", &ini.base_pos_m),
        ("initial.base_rpy_rad", &ini.base_rpy_rad),
        ("initial.base_vel_mps", &ini.base_vel_mps),
        ("initial.base_omega_radps", &ini.base_omega_radps),
        ("initial.base_pos_error_m", &ini.base_pos_error_m),
        ("initial.base_rot_error_rad", &ini.base_rot_error_rad),
        ("initial.ee_pos_error_m", &ini.ee_pos_error_m),
        ("initial.ee_rot_error_rad", &ini.ee_rot_error_rad),
    ] {
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(FieldError::new(
                format!("{key}[{i}]"),
                format!("must be finite, got {}", v[i]),
            ));
        }
    }
    for (key, v) in [
        ("initial.base_rot_error_rad", &ini.base_rot_error_rad),
        ("initial.ee_rot_error_rad", &ini.ee_rot_error_rad),
    ] {
        let angle = Vector3::from(*v).norm();
        if angle >= std::f64::consts::PI {
            return Err(FieldError::new(
                key,
                format!("rotation angle {angle} rad must be below pi"),
            ));
        }
    }
    Ok(())
}

/// The file as written judges what it runs: a settle window longer than `duration_s` would
/// include the initial error. Checked on the file as read (`Setup::load`), not on a run
/// shortened by `--duration`, which is told "too short to judge" instead.
pub(crate) fn settle_window_within_run(file: &ScenarioFile) -> Result<(), FieldError> {
    let (w, d) = (file.verdict.settle_window_s, file.duration_s);
    if w > d {
        return Err(FieldError::new(
            "verdict.settle_window_s",
            format!("{w} s is longer than the run, `duration_s` = {d} s"),
        ));
    }
    Ok(())
}

/// `[verdict]`: positive finite numbers, `converged_ratio < 1 < diverged_ratio`.
fn verdict(v: &VerdictRule) -> Result<(), FieldError> {
    for (key, x) in [
        ("verdict.converged_ratio", v.converged_ratio),
        ("verdict.diverged_ratio", v.diverged_ratio),
        ("verdict.floor_pos_m", v.floor_pos_m),
        ("verdict.floor_rot_rad", v.floor_rot_rad),
        ("verdict.settle_window_s", v.settle_window_s),
        ("verdict.guard_pos_m", v.guard_pos_m),
        ("verdict.guard_rate_radps", v.guard_rate_radps),
    ] {
        if !(x.is_finite() && x > 0.0) {
            return Err(FieldError::new(
                key,
                format!("must be a positive finite number, got {x}"),
            ));
        }
    }
    if v.converged_ratio >= 1.0 {
        return Err(FieldError::new(
            "verdict.converged_ratio",
            format!("must be below 1, got {}", v.converged_ratio),
        ));
    }
    if v.diverged_ratio <= 1.0 {
        return Err(FieldError::new(
            "verdict.diverged_ratio",
            format!("must be above 1, got {}", v.diverged_ratio),
        ));
    }
    Ok(())
}

/// `[channels.<name>]`: each impairment valid, and what it holds back within the queue a
/// receiver allocates up front.
fn channels(file: &ScenarioFile) -> Result<(), FieldError> {
    for name in crate::CHANNEL_NAMES {
        let mut channels = file.channels;
        let Some(imp) = channels.by_name_mut(name) else {
            continue;
        };
        let table = format!("channels.{name}");
        imp.validate()
            .map_err(|e| FieldError::from(e).within(&table))?;
        let periods = (imp.max_latency_s() / file.t_m_s).ceil();
        let most = (impairment::MAX_BUFFER - 2) as f64;
        if periods > most {
            return Err(FieldError::new(
                format!("{table}.delay_s"),
                format!(
                    "delay_s + jitter_s = {} s is {periods} periods of t_m_s; at most {most}",
                    imp.max_latency_s()
                ),
            ));
        }
    }
    Ok(())
}

/// `[watchdog]`: at least one period before an input is stale, a passive safe state.
fn watchdog(w: &Watchdog) -> Result<(), FieldError> {
    if w.stale_periods == 0 {
        return Err(FieldError::new(
            "watchdog.stale_periods",
            "must be at least 1",
        ));
    }
    if w.base_stale_periods == 0 {
        return Err(FieldError::new(
            "watchdog.base_stale_periods",
            "must be at least 1",
        ));
    }
    w.safe_state
        .validate()
        .map_err(|e| FieldError::from(e).within("watchdog.safe_state"))
}
