//! The base's mobility `(H⁻¹)_bb` on the paper's robot at its start configuration: the same
//! as the dense inverse of the mass matrix, and the apparent inertias the damping limit uses
//! (joints free) below the locked-arm ones (the composite rigid body), as physics requires.
#![allow(clippy::unwrap_used)]

use messages::PlantState;
use model::{Configuration, Data, Model, ModelOptions, PAPER_LINK_4};
use nalgebra::{DVector, Matrix6, UnitQuaternion};
use passivity::BaseMobility;

fn robot() -> Model {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/satellite_lwr.urdf");
    Model::from_urdf_file(path, &ModelOptions::accepting(&[PAPER_LINK_4])).unwrap()
}

fn state(q: [f64; 7], rpy: [f64; 3]) -> PlantState {
    let r = UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]);
    PlantState {
        base_pos: [0.3, -0.2, 1.0],
        base_quat: [r.w, r.i, r.j, r.k],
        n_joints: 7,
        q: messages::joint_array(&q),
        ..PlantState::default()
    }
}

#[test]
fn mobility_is_the_base_block_of_the_inverse_mass_matrix() {
    let model = robot();
    let mut mobility = BaseMobility::new(model.clone());
    let mut data = Data::new(&model);
    let mut cfg = Configuration::neutral(&model);
    let mut nu = DVector::zeros(model.nv());
    for (q, rpy) in [
        ([0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0], [0.0; 3]),
        ([0.3, -0.4, 1.0, 1.5, -0.7, 0.2, 2.0], [0.4, -0.3, 1.2]),
    ] {
        let s = state(q, rpy);
        let a = mobility.at(&s).unwrap();
        model::state_from_message(&s, &mut cfg, &mut nu);
        let h = model::crba(&model, &mut data, &cfg).clone();
        let inv = h.clone().try_inverse().unwrap();
        let dense = Matrix6::from_fn(|i, j| inv[(i, j)]);
        assert!((a - dense).amax() < 1e-12 * dense.amax(), "{a} vs {dense}");
        // Joints free: the base is lighter than the locked robot (H_bb, the composite body).
        let locked = Matrix6::from_fn(|i, j| h[(i, j)]);
        let locked_inv = locked.try_inverse().unwrap();
        for i in 0..6 {
            assert!(
                1.0 / a[(i, i)] <= 1.0 / locked_inv[(i, i)] + 1e-9,
                "dof {i}"
            );
            assert!(a[(i, i)] > 0.0);
        }
        // What the damping limit works with (README, "The damping limit").
        let d = Matrix6::from_fn(|i, j| a[(i, j)] / (a[(i, i)] * a[(j, j)]).sqrt());
        let m: Vec<String> = (0..6).map(|i| format!("{:.2}", 1.0 / a[(i, i)])).collect();
        eprintln!(
            "q {q:?} rpy {rpy:?}: M_i (joints free) = [{}], total mass {:.2} kg, \
             lambda_max(D^-1/2 A D^-1/2) = {:.3}",
            m.join(", "),
            model.total_mass(),
            d.symmetric_eigenvalues().max()
        );
    }
    // The base position does not enter H.
    let s = state([0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0], [0.0; 3]);
    let moved = PlantState {
        base_pos: [5.0, 5.0, 5.0],
        ..s
    };
    assert_eq!(mobility.at(&s), mobility.at(&moved));
}
