//! A link's inertia from its `<inertial>`, checked against what a rigid body can have.

use super::document::Link;
use super::{bad, pose};
use crate::ModelError;
use crate::spatial::Inertia;
use nalgebra::{Matrix3, SymmetricEigen};
use std::path::Path;

/// Relative slack of the physical checks on principal moments (rounding in a file's decimals).
const INERTIA_TOL: f64 = 1e-9;

/// The link's inertia in the link frame, checked: finite, non-negative mass; for a link with
/// mass, a positive definite rotational inertia about the centre of mass whose principal
/// moments satisfy the triangle inequality (`I_max <= I_a + I_b`: a rigid body's moments are
/// sums of `m (y^2 + z^2)` and alike, so one can never exceed the other two), unless the link is
/// in `accept` (then a warning). A massless link must have no inertia at all.
pub(super) fn link_inertia(
    path: &Path,
    link: &Link,
    accept: &[String],
    accepted: &mut Vec<String>,
) -> Result<Inertia, ModelError> {
    let inertial = &link.inertial;
    let m = inertial.mass;
    if !m.is_finite() || m < 0.0 {
        return Err(bad(
            path,
            "link",
            &link.name,
            format!("mass must be finite and >= 0, got {m}"),
        ));
    }
    let t = &inertial.inertia;
    let ic = Matrix3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    if ic.iter().any(|x| !x.is_finite()) {
        return Err(bad(
            path,
            "link",
            &link.name,
            "inertia has a non-finite entry",
        ));
    }
    let eig = SymmetricEigen::new(ic).eigenvalues;
    let mut moments = [eig[0], eig[1], eig[2]];
    moments.sort_by(f64::total_cmp);
    let scale = ic.abs().max();
    if m == 0.0 {
        if scale > 0.0 {
            return Err(bad(
                path,
                "link",
                &link.name,
                format!(
                    "a massless link must have zero inertia, got principal moments {moments:?} kg m^2"
                ),
            ));
        }
    } else if moments[0] <= INERTIA_TOL * scale {
        return Err(bad(
            path,
            "link",
            &link.name,
            format!(
                "inertia is not positive definite (principal moments {moments:?} kg m^2; a body of mass {m} kg has three positive ones)"
            ),
        ));
    } else if moments[2] > (moments[0] + moments[1]) * (1.0 + INERTIA_TOL) {
        let what = format!(
            "inertia violates the triangle inequality: principal moment {} > {} + {} kg m^2 (no rigid body has it)",
            moments[2], moments[0], moments[1]
        );
        if !accept.iter().any(|a| a == &link.name) {
            return Err(bad(
                path,
                "link",
                &link.name,
                format!("{what}; list the link in `accept_nonphysical_inertia` to load it anyway"),
            ));
        }
        accepted.push(format!("link `{}`: {what}", link.name));
    }
    let o = pose(path, "link", &link.name, &inertial.origin)?;
    let ic_link = o.rotation * ic * o.rotation.transpose();
    Ok(Inertia::from_com(m, o.translation, &ic_link))
}
