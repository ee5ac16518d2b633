use nalgebra::{Quaternion, UnitQuaternion};

/// The base orientation of a state message (`PlantState::base_quat`, `[w, x, y, z]`, body to
/// world) as a unit quaternion: the one conversion every reader of a state uses (plant,
/// bridge, controllers), so that all see the same rotation to the last bit.
///
/// A unit quaternion (as the plant sends it, normalised after each RK4 step) is kept bit for
/// bit; anything else (a hand-written or corrupted message) is normalised.
pub fn message_quaternion(wxyz: [f64; 4]) -> UnitQuaternion<f64> {
    let [w, x, y, z] = wxyz;
    let q = Quaternion::new(w, x, y, z);
    if (q.norm_squared() - 1.0).abs() < 1e-12 {
        UnitQuaternion::new_unchecked(q)
    } else {
        UnitQuaternion::new_normalize(q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_unit_quaternion_is_kept_bit_for_bit_and_others_are_normalised() {
        let q = UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1);
        let c = q.coords;
        let back = message_quaternion([c.w, c.x, c.y, c.z]);
        assert_eq!(back.coords, q.coords);
        let scaled = message_quaternion([2.0 * c.w, 2.0 * c.x, 2.0 * c.y, 2.0 * c.z]);
        assert!((scaled.coords - q.coords).norm() < 1e-15);
        assert!((scaled.norm() - 1.0).abs() < 1e-15);
    }
}
