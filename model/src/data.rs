use crate::Model;
use crate::spatial::{Force, Inertia, Motion, Se3};
use nalgebra::{DMatrix, DVector, Matrix6, Vector3, Vector6};

/// Preallocated workspace for the algorithms, one per model (Pinocchio's `Data`).
///
/// Everything an algorithm needs is allocated here once, so that no algorithm allocates:
/// the plant's 1 kHz step and the controllers run without touching the heap. Per-body
/// quantities are in body coordinates unless the name says `o_` (world).
#[derive(Clone, Debug)]
pub struct Data {
    /// Pose of each body in its parent (joint placement times joint rotation).
    pub li_m: Vec<Se3>,
    /// Pose of each body in world.
    pub o_m: Vec<Se3>,
    /// Body twists.
    pub v: Vec<Motion>,
    /// Body spatial accelerations.
    pub a: Vec<Motion>,
    /// Body wrenches (RNEA) or articulated bias forces (ABA).
    pub f: Vec<Force>,
    /// Gravity in body coordinates.
    pub g: Vec<Vector3<f64>>,
    /// Composite rigid-body inertias in body frames (CRBA).
    pub ycrb: Vec<Inertia>,
    /// CRBA scratch: the composite force `Y_i S_i` of each joint column, and the body whose
    /// coordinates it is currently in as it is carried towards the base.
    pub fcrb: Vec<Force>,
    pub fcrb_at: Vec<usize>,
    /// Articulated-body inertias (ABA).
    pub ia: Vec<Matrix6<f64>>,
    /// ABA joint quantities: `U = I^A S`, `D = S^T U`, `u = tau - S^T p^A`.
    pub u_vec: Vec<Vector6<f64>>,
    pub d: Vec<f64>,
    pub u: Vec<f64>,
    /// Velocity-product accelerations `c_i = v_i x S_i qdot_i`.
    pub c_acc: Vec<Motion>,
    /// Mass matrix `H` of eq. (1), `nv x nv`, world convention.
    pub h: DMatrix<f64>,
    /// Output of RNEA / nonlinear effects: generalized force, length `nv`.
    pub tau: DVector<f64>,
    /// Output of ABA: generalized acceleration, length `nv`.
    pub ddq: DVector<f64>,
    /// Always zero, length `nv` (borrowed as a zero acceleration).
    pub nu_zero: DVector<f64>,
    /// End-effector pose in world.
    pub ee: Se3,
    /// Base Jacobian `J_b` of eq. (2).
    pub jb: Matrix6<f64>,
    /// Manipulator Jacobian `J_m` of eq. (2), `6 x nj`.
    pub jm: DMatrix<f64>,
}

impl Data {
    pub fn new(model: &Model) -> Self {
        let nb = model.bodies.len();
        let nv = model.nv();
        Self {
            li_m: vec![Se3::identity(); nb],
            o_m: vec![Se3::identity(); nb],
            v: vec![Motion::zero(); nb],
            a: vec![Motion::zero(); nb],
            f: vec![Force::zero(); nb],
            g: vec![Vector3::zeros(); nb],
            ycrb: vec![Inertia::zero(); nb],
            fcrb: vec![Force::zero(); nb],
            fcrb_at: vec![0; nb],
            ia: vec![Matrix6::zeros(); nb],
            u_vec: vec![Vector6::zeros(); nb],
            d: vec![0.0; nb],
            u: vec![0.0; nb],
            c_acc: vec![Motion::zero(); nb],
            h: DMatrix::zeros(nv, nv),
            tau: DVector::zeros(nv),
            ddq: DVector::zeros(nv),
            nu_zero: DVector::zeros(nv),
            ee: Se3::identity(),
            jb: Matrix6::identity(),
            jm: DMatrix::zeros(6, model.nj()),
        }
    }
}
