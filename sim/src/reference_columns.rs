//! The recording's reference columns (tracking case): the end effector's and the base's
//! reference pose at each period's state time, the pose the `*_err_*` columns are measured
//! against (the set-point when it does not move). `NaN` from a recorder that was given no
//! references (not known to it).

use trajectory::Reference;

/// `ee_ref_{x,y,z}_m`, `ee_ref_quat_{w,x,y,z}`, then the same for `base_ref`.
pub(crate) fn reference_header() -> Vec<String> {
    let mut cols = Vec::with_capacity(14);
    for who in ["ee", "base"] {
        cols.extend(["x", "y", "z"].iter().map(|a| format!("{who}_ref_{a}_m")));
        cols.extend(
            ["w", "x", "y", "z"]
                .iter()
                .map(|a| format!("{who}_ref_quat_{a}")),
        );
    }
    cols
}

/// The 14 values at `t_s` (allocation-free).
pub(crate) fn reference_values(refs: Option<&[Reference; 2]>, t_s: f64) -> [f64; 14] {
    let Some(refs) = refs else {
        return [f64::NAN; 14];
    };
    let mut out = [0.0; 14];
    for (i, r) in refs.iter().enumerate() {
        let (p, q) = r.pose(t_s);
        let q = q.into_inner();
        out[i * 7..(i + 1) * 7].copy_from_slice(&[p.x, p.y, p.z, q.w, q.i, q.j, q.k]);
    }
    out
}
