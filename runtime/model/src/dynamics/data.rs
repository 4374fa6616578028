//! `Data`: every buffer the algorithms write, allocated once for a model.

use nalgebra::{DMatrix, DVector, Matrix3xX, Matrix6, Matrix6xX, Vector3, Vector6};

use crate::model::Model;
use crate::spatial::{Force, Motion, Se3, SpatialInertia};

/// Preallocated results and workspaces of the dynamics algorithms for one model.
///
/// Sizes are in parentheses; `W` is the world frame. Spatial quantities in `W` are taken at the
/// world origin.
#[derive(Clone, Debug)]
pub struct Data {
    /// `X_WJ`: placement of each joint frame in the world, (njoints).
    pub oMi: Vec<Se3>,
    /// `X_WF`: placement of each frame in the world, after `update_frame_placements`, (nframes).
    pub oMf: Vec<Se3>,
    /// `V_WJ` in W: spatial velocity of each joint body, (njoints).
    pub ov: Vec<Motion>,
    /// `A_WJ` in W: spatial acceleration of each joint body, (njoints). After RNEA and ABA it
    /// includes the gravity offset `-g`; after forward kinematics it does not.
    pub oa: Vec<Motion>,
    /// Columns of the joint Jacobian in W: the motion subspace of each velocity entry, (nv).
    pub J: Vec<Motion>,
    /// Inertia of each body in W, (njoints).
    pub oY: Vec<SpatialInertia>,
    /// Composite inertia of each subtree in W, (njoints); `com_jacobian` fills only the masses
    /// and first moments.
    pub oYcrb: Vec<SpatialInertia>,
    /// Spatial force transmitted by each joint in W, (njoints).
    pub of: Vec<Force>,
    /// Joint torques from `rnea`, (nv).
    pub tau: DVector<f64>,
    /// Non-linear effects `b(q, v)` from `nle`, (nv).
    pub nle: DVector<f64>,
    /// Gravity torques `g(q)` from `gravity`, (nv).
    pub g: DVector<f64>,
    /// Joint-space mass matrix from `crba`, full symmetric, (nv x nv).
    pub M: DMatrix<f64>,
    /// Tree-sparse `L^T D L` factor of M from `mass_factor`: D on the diagonal, L below, (nv x nv).
    pub M_factor: DMatrix<f64>,
    /// Joint accelerations from `aba`, (nv).
    pub ddq: DVector<f64>,
    /// Centroidal momentum map A_g about the CoM, world axes, [linear; angular], (6 x nv).
    pub Ag: Matrix6xX<f64>,
    /// Centroidal momentum `h_G` about the CoM, world axes.
    pub hg: Force,
    /// Drift `Ȧ_g v` of the centroidal momentum about the CoM, world axes.
    pub dhg: Force,
    /// Centre of mass `p_WoCcm_W`.
    pub com: Vector3<f64>,
    /// Velocity of the centre of mass in W.
    pub vcom: Vector3<f64>,
    /// Jacobian of the centre of mass in W, (3 x nv).
    pub Jcom: Matrix3xX<f64>,
    /// Momentum in W of the composite body moving with each velocity entry, (nv).
    pub(crate) Ag_W: Vec<Force>,
    /// Articulated-body inertia of each subtree in W (ABA), (njoints).
    pub(crate) Yaba: Vec<Matrix6<f64>>,
    /// Articulated bias force of each subtree in W (ABA), (njoints).
    pub(crate) pA: Vec<Vector6<f64>>,
    /// `U = Yaba S` of each velocity entry (ABA), (nv).
    pub(crate) U: Vec<Vector6<f64>>,
    /// Inverse of `D = S^T U` of each joint (ABA, only the top-left nv x nv block), (njoints).
    pub(crate) Dinv: Vec<Matrix6<f64>>,
    /// `u = tau - S^T pA` (ABA), (nv).
    pub(crate) u: DVector<f64>,
    /// Velocity-product acceleration `c = V x S qd` of each joint in W (ABA), (njoints).
    pub(crate) c: Vec<Motion>,
    /// Number of singular factorisations met (a joint-space inertia that is not positive
    /// definite); the affected accelerations are set to zero.
    pub singular_count: u64,
}

impl Data {
    /// Allocates every buffer for `model`.
    pub fn new(model: &Model) -> Self {
        let nj = model.njoints();
        let nv = model.nv();
        Self {
            oMi: vec![Se3::identity(); nj],
            oMf: vec![Se3::identity(); model.frames().len()],
            ov: vec![Motion::zero(); nj],
            oa: vec![Motion::zero(); nj],
            J: vec![Motion::zero(); nv],
            oY: vec![SpatialInertia::zero(); nj],
            oYcrb: vec![SpatialInertia::zero(); nj],
            of: vec![Force::zero(); nj],
            tau: DVector::zeros(nv),
            nle: DVector::zeros(nv),
            g: DVector::zeros(nv),
            M: DMatrix::zeros(nv, nv),
            M_factor: DMatrix::zeros(nv, nv),
            ddq: DVector::zeros(nv),
            Ag: Matrix6xX::zeros(nv),
            hg: Force::zero(),
            dhg: Force::zero(),
            com: Vector3::zeros(),
            vcom: Vector3::zeros(),
            Jcom: Matrix3xX::zeros(nv),
            Ag_W: vec![Force::zero(); nv],
            Yaba: vec![Matrix6::zeros(); nj],
            pA: vec![Vector6::zeros(); nj],
            U: vec![Vector6::zeros(); nv],
            Dinv: vec![Matrix6::zeros(); nj],
            u: DVector::zeros(nv),
            c: vec![Motion::zero(); nj],
            singular_count: 0,
        }
    }
}
