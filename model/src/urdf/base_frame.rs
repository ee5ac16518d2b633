//! The base frame moved to the centre of mass of the base and everything fixed to it
//! ([`crate::conventions`]: the floating base's pose is that of its centre of mass).

use crate::spatial::Se3;
use crate::{Body, Frame, ModelError};
use nalgebra::Matrix3;
use std::path::Path;

/// Re-expresses body 0 (the base), its children's joint placements and its frames about the
/// base's centre of mass; then marks each placement that is a pure translation.
pub(super) fn move_base_to_com(
    bodies: &mut [Body],
    frames: &mut [Frame],
    path: &Path,
) -> Result<(), ModelError> {
    let base = &bodies[0];
    let c0 = match base.inertia.com() {
        Some(c) => c,
        None => {
            return Err(ModelError::MasslessBase {
                path: path.to_path_buf(),
                link: base.name.clone(),
            });
        }
    };
    let shift = Se3::new(Matrix3::identity(), -c0);
    bodies[0].inertia = shift.act_inertia(&bodies[0].inertia);
    for b in bodies.iter_mut().skip(1) {
        if b.parent == Some(0) {
            b.placement = shift * b.placement;
        }
    }
    for f in frames.iter_mut().filter(|f| f.body == 0) {
        f.placement = shift * f.placement;
    }
    for b in bodies.iter_mut() {
        b.placement_is_translation = b.placement.rotation == Matrix3::identity();
    }
    Ok(())
}
