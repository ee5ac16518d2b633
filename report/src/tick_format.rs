//! Short, readable axis numbers.
//!
//! plotters prints `f64` ticks with `{:?}`, which gives labels such as
//! `0.30000000000000004` or `0.000012`; errors of 1e-5 m and energies of 1e3 J
//! both occur here, so labels switch to scientific notation outside
//! [1e-2, 1e4) and otherwise use as many decimals as the axis span needs.

/// Formats a tick value `v` on an axis spanning `lo..hi`.
pub(crate) fn tick_label(v: f64, lo: f64, hi: f64) -> String {
    let span = (hi - lo).abs();
    let mag = lo.abs().max(hi.abs());
    if !v.is_finite() {
        return format!("{v}");
    }
    if span > 0.0 && v.abs() < span * 1e-9 {
        return "0".to_string();
    }
    if !(1e-2..1e4).contains(&mag) {
        // Mantissa digits enough to tell neighbouring ticks apart.
        let digits = if span > 0.0 && mag.is_finite() {
            ((mag / span).log10().ceil() as i64 + 1).clamp(1, 6) as usize
        } else {
            3
        };
        return scientific(v, digits);
    }
    let decimals = if span > 0.0 {
        (1 - (span / 6.0).log10().floor() as i64).clamp(0, 8) as usize
    } else {
        3
    };
    trim_zeros(format!("{v:.decimals$}"))
}

/// Formats a single value compactly (at most `sig` significant digits).
pub(crate) fn compact(v: f64, sig: usize) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".to_string();
    }
    let a = v.abs();
    if !(1e-3..1e4).contains(&a) {
        return scientific(v, sig.saturating_sub(1));
    }
    let int_digits = a.log10().floor() as i64 + 1;
    let decimals = (sig as i64 - int_digits).clamp(0, 8) as usize;
    trim_zeros(format!("{v:.decimals$}"))
}

fn scientific(v: f64, mantissa_decimals: usize) -> String {
    let s = format!("{v:.mantissa_decimals$e}");
    match s.split_once('e') {
        Some((m, e)) => format!("{}e{e}", trim_zeros(m.to_string())),
        None => s,
    }
}

fn trim_zeros(s: String) -> String {
    let out = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if out == "-0" { "0".to_string() } else { out }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels() {
        assert_eq!(tick_label(0.30000000000000004, 0.0, 0.5), "0.3");
        assert_eq!(tick_label(0.05, 0.0, 0.3), "0.05");
        assert_eq!(tick_label(20.0, 0.0, 60.0), "20");
        assert_eq!(tick_label(1.2e-5, 0.0, 5e-5), "1.2e-5");
        assert_eq!(tick_label(2000.0, 0.0, 5e4), "2e3");
        assert_eq!(tick_label(-1e-17, -1.0, 1.0), "0");
        assert_eq!(compact(0.001, 3), "0.001");
        assert_eq!(compact(12.3456, 3), "12.3");
        assert_eq!(compact(1e-5, 3), "1e-5");
        assert_eq!(compact(2.5e6, 3), "2.5e6");
        assert_eq!(compact(f64::NAN, 3), "NaN");
    }
}
