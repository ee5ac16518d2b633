//! Yoshikawa's manipulability of the arm, `w = sqrt(det(J_m J_mᵀ))`: the volume of the
//! end-effector twists a unit joint rate reaches, zero exactly at a kinematic singularity.
//!
//! `J_m` is the arm's part of the end-effector Jacobian of eq. (2) (`model::jacobians`, the
//! twist `[v; ω]` in world axes, m/s and rad/s per rad/s); `w` does not depend on the base
//! pose (a rotation of the world leaves the determinant unchanged). With fewer than six
//! joints `J_m J_mᵀ` is always singular, and `sqrt(det(J_mᵀ J_m))` is used instead.

use model::{Configuration, Data, Model, jacobians};

/// `w(q)` of `model` at the joint angles `q`, base at the origin; `data` is scratch.
pub fn manipulability(model: &Model, data: &mut Data, q: &[f64]) -> f64 {
    let mut cfg = Configuration::neutral(model);
    cfg.q.copy_from_slice(q);
    jacobians(model, data, &cfg);
    let j = &data.jm;
    let gram = if j.ncols() >= 6 {
        j * j.transpose()
    } else {
        j.transpose() * j
    };
    gram.determinant().max(0.0).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::ModelOptions;

    /// A planar arm of two unit links about z on a floating base, end effector at the tip.
    fn two_link() -> Model {
        let link = |name: &str, parent: &str, x: f64| {
            format!(
                r#"<joint name="j_{name}" type="revolute"><parent link="{parent}"/><child link="{name}"/>
                   <origin xyz="{x} 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
                   <link name="{name}"><inertial><mass value="1"/><origin xyz="0.5 0 0"/>
                   <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>"#
            )
        };
        let urdf = format!(
            r#"<robot name="two"><link name="base"><inertial><mass value="10"/>
               <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
               {}{}<joint name="tip_j" type="fixed"><parent link="l2"/><child link="tip"/><origin xyz="1 0 0"/></joint>
               <link name="tip"/></robot>"#,
            link("l1", "base", 0.0),
            link("l2", "l1", 1.0)
        );
        Model::from_urdf_str(
            &urdf,
            &ModelOptions {
                ee_link: Some("tip".into()),
                ..Default::default()
            },
        )
        .unwrap()
    }

    #[test]
    fn two_links_reach_the_textbook_value() {
        // With fewer than six joints, sqrt(det(J^T J)); for the planar two-link arm the
        // linear part alone gives |l1 l2 sin q2|, and the angular rows (0 0 1 1) add to it:
        // J^T J = [[a + 1, b + 1], [b + 1, c + 1]] with the linear Gram a, b, c.
        let m = two_link();
        let mut d = Data::new(&m);
        let q2 = 1.1_f64;
        let (s1, c1) = (0.3_f64.sin(), 0.3_f64.cos());
        let (s12, c12) = ((0.3 + q2).sin(), (0.3 + q2).cos());
        let j1 = [-(s1 + s12), c1 + c12];
        let j2 = [-s12, c12];
        let a = j1[0] * j1[0] + j1[1] * j1[1] + 1.0;
        let b = j1[0] * j2[0] + j1[1] * j2[1] + 1.0;
        let c = j2[0] * j2[0] + j2[1] * j2[1] + 1.0;
        let expected = (a * c - b * b).sqrt();
        let w = manipulability(&m, &mut d, &[0.3, q2]);
        assert!((w - expected).abs() < 1e-12, "{w} vs {expected}");
    }

    #[test]
    fn the_stretched_arm_has_the_rotation_alone() {
        // Stretched (q2 = 0) the linear columns are parallel; what is left is the angular part.
        let m = two_link();
        let mut d = Data::new(&m);
        let bent = manipulability(&m, &mut d, &[0.0, 1.5]);
        let straight = manipulability(&m, &mut d, &[0.0, 0.0]);
        assert!(straight < bent);
    }
}
