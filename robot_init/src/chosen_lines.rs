//! What `launcher init` chose, in three lines for the person who ran it: the start pose and
//! its manipulability, the arm's gains and delay margin, the base's gains and the regime.

use crate::Generated;

/// The three lines (without a prefix).
pub fn chosen_lines(made: &Generated) -> [String; 3] {
    let (p, a) = (&made.plan, &made.analysis);
    let margin = |m: Option<usize>| match m {
        None => "unstable without added delay".to_string(),
        Some(d) if d == a.limit => format!(">= {} ms", d as f64 * p.t_m_s * 1e3),
        Some(d) => format!("{} ms", d as f64 * p.t_m_s * 1e3),
    };
    [
        format!(
            "{}: start pose q = {:?} rad, manipulability w = {:.6}",
            made.path.display(),
            p.start.q_rad,
            p.start.manipulability
        ),
        format!(
            "arm kp {:?}, damping ratio 1; delay margin {} (base under its PD), {} (base floating)",
            p.arm_kp,
            margin(a.margin_base_controlled),
            margin(a.margin_base_floating)
        ),
        format!(
            "base ({} kg, diag {:?} kg m^2) kp {:?} kd {:?}; regime {}",
            p.base.mass_kg,
            p.base.inertia_kgm2,
            p.base_gains.kp,
            p.base_gains.kd,
            p.regime.name()
        ),
    ]
}
