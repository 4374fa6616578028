//! The simulator's adapter over the model and dynamics modules: the one file that calls them.
//!
//! Bodies are indexed like joints (body `i` moves with joint `i`, body 0 is the world), as in
//! Pinocchio. Placements are returned as nalgebra isometries.
#![allow(non_snake_case)]

use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix6xX, Rotation3, Translation3, UnitQuaternion, Vector3,
};

use crate::contact::Shape;
use crate::simulator::BodyFrame;
use sot_model::dynamics::{self, Data, ReferenceFrame};
use sot_model::model::{BaseKind, JointId, JointKind, Model};
use sot_model::spatial::{Motion, Se3};

/// An actuated joint: a moving joint with one degree of freedom.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ActuatedJoint {
    /// Joint name.
    pub name: String,
    /// Index in q.
    pub idx_q: usize,
    /// Index in v.
    pub idx_v: usize,
    /// Lower position limit, `-inf` when unbounded.
    pub lower: f64,
    /// Upper position limit, `inf` when unbounded.
    pub upper: f64,
    /// The URDF's `<dynamics damping>` (N·m·s/rad or N·s/m).
    pub damping: f64,
    /// The URDF's `<dynamics friction>` (N·m or N).
    pub friction: f64,
}

/// The simulator's own model and dynamics workspace.
#[derive(Debug, Clone)]
pub(crate) struct Robot {
    model: Model,
    data: Data,
    free_flyer: bool,
    /// The velocity indices from each one to the root, in decreasing order, (nv).
    paths: Vec<Vec<usize>>,
    /// `shared[a * nv + b]`: the number of velocity indices the paths of `a` and `b` have in
    /// common (the path of their nearest common ancestor), (nv × nv).
    shared: Vec<usize>,
}

fn isometry(X: &Se3) -> Isometry3<f64> {
    let rotation =
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(X.rotation));
    Isometry3::from_parts(Translation3::from(X.translation), rotation)
}

impl Robot {
    /// Wraps `model`, with gravity `gravity` (m/s², world frame).
    pub fn new(mut model: Model, gravity: nalgebra::Vector3<f64>) -> Self {
        model.set_gravity(gravity);
        let data = Data::new(&model);
        let free_flyer = model.base() == BaseKind::FreeFlyer;
        let paths = (0..model.nv())
            .map(|k| std::iter::successors(Some(k), |&j| model.v_parent()[j]).collect())
            .collect::<Vec<Vec<usize>>>();
        let nv = model.nv();
        let mut shared = vec![0; nv * nv];
        for a in 0..nv {
            for b in 0..nv {
                shared[a * nv + b] = paths[a].iter().filter(|k| paths[b].contains(k)).count();
            }
        }
        Self {
            model,
            data,
            free_flyer,
            paths,
            shared,
        }
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Size of q.
    pub fn nq(&self) -> usize {
        self.model.nq()
    }

    /// Size of v.
    pub fn nv(&self) -> usize {
        self.model.nv()
    }

    /// Whether the root is a free-flyer, at q[0..7] and v[0..6].
    pub fn has_free_flyer(&self) -> bool {
        self.free_flyer
    }

    /// Number of bodies, the world included.
    pub fn body_count(&self) -> usize {
        self.model.njoints()
    }

    /// The URDF link of body `body` (`world` for body 0).
    pub fn body_name(&self, body: usize) -> &str {
        if body == 0 {
            "world"
        } else {
            &self.model.joints()[body].child_link
        }
    }

    /// The joints with one degree of freedom, in model order.
    pub fn actuated_joints(&self) -> Vec<ActuatedJoint> {
        self.model
            .joints()
            .iter()
            .filter(|j| !matches!(j.kind, JointKind::Universe | JointKind::FreeFlyer))
            .map(|j| ActuatedJoint {
                name: j.name.clone(),
                idx_q: j.idx_q,
                idx_v: j.idx_v,
                lower: self.model.lower_position_limit()[j.idx_q],
                upper: self.model.upper_position_limit()[j.idx_q],
                damping: self.model.damping()[j.idx_v],
                friction: self.model.friction()[j.idx_v],
            })
            .collect()
    }

    /// Names of the entries of q: `base_x … base_qw` for a free-flyer, then joint names.
    pub fn q_names(&self) -> Vec<String> {
        let mut names = Vec::with_capacity(self.model.nq());
        for j in self.model.joints().iter().skip(1) {
            match j.kind {
                JointKind::FreeFlyer => {
                    let prefix = base_prefix(&j.name, names.is_empty());
                    for s in ["x", "y", "z", "qx", "qy", "qz", "qw"] {
                        names.push(format!("{prefix}_{s}"));
                    }
                }
                _ => names.push(j.name.clone()),
            }
        }
        names
    }

    /// Names of the entries of v: `base_vx … base_wz` for a free-flyer, then joint names.
    pub fn v_names(&self) -> Vec<String> {
        let mut names = Vec::with_capacity(self.model.nv());
        for j in self.model.joints().iter().skip(1) {
            match j.kind {
                JointKind::FreeFlyer => {
                    let prefix = base_prefix(&j.name, names.is_empty());
                    for s in ["vx", "vy", "vz", "wx", "wy", "wz"] {
                        names.push(format!("{prefix}_{s}"));
                    }
                }
                _ => names.push(j.name.clone()),
            }
        }
        names
    }

    /// Names of every frame of the model.
    pub fn frame_names(&self) -> impl Iterator<Item = &str> {
        self.model.frames().iter().map(|f| f.name.as_str())
    }

    /// The frame named `name` (a link, joint or fixed-joint frame) as a body and a placement.
    pub fn frame(&self, name: &str) -> Option<BodyFrame> {
        let id = self.model.frame_id(name)?;
        let frame = self.model.frame(id);
        Some(BodyFrame {
            body: frame.joint.0,
            X_BF: isometry(&frame.placement),
        })
    }

    /// The primitive collision shapes of the moving bodies (meshes are skipped).
    pub fn collision_shapes(&self) -> Vec<(usize, Isometry3<f64>, Shape)> {
        self.model
            .collisions()
            .iter()
            .filter(|g| g.joint.0 != 0)
            .filter_map(|g| {
                let shape = match &g.shape {
                    sot_model::model::Shape::Sphere { radius } => Shape::Sphere { radius: *radius },
                    sot_model::model::Shape::Box { size } => Shape::Box { half: size * 0.5 },
                    sot_model::model::Shape::Cylinder { radius, length } => Shape::Cylinder {
                        radius: *radius,
                        length: *length,
                    },
                    sot_model::model::Shape::Capsule { radius, length } => Shape::Capsule {
                        radius: *radius,
                        length: *length,
                    },
                    sot_model::model::Shape::Mesh { .. } => return None,
                };
                Some((g.joint.0, isometry(&g.placement), shape))
            })
            .collect()
    }

    /// The neutral configuration, (nq).
    pub fn neutral(&self) -> DVector<f64> {
        self.model.neutral()
    }

    /// Body placements and Jacobian columns at q.
    pub fn kinematics(&mut self, q: &DVector<f64>) {
        dynamics::forward_kinematics_positions(&self.model, &mut self.data, q);
    }

    /// `X_WB` of body `body`, after [`Robot::kinematics`].
    pub fn body_pose(&self, body: usize) -> Isometry3<f64> {
        isometry(&self.data.oMi[body])
    }

    /// Rotation `R_WB` of body `body`, after [`Robot::kinematics`].
    pub fn body_rotation(&self, body: usize) -> &nalgebra::Matrix3<f64> {
        &self.data.oMi[body].rotation
    }

    /// World coordinates `p_W` of the point `p_B` of body `body`, after [`Robot::kinematics`].
    pub fn body_point(&self, body: usize, p_B: &Vector3<f64>) -> Vector3<f64> {
        self.data.oMi[body].act_point(p_B)
    }

    /// World position of the origin of body `body`, after [`Robot::kinematics`].
    pub fn body_origin(&self, body: usize) -> Vector3<f64> {
        self.data.oMi[body].translation
    }

    /// Jacobian of body `body` at its origin with world axes, `[linear; angular]`, (6 × nv),
    /// after [`Robot::kinematics`].
    pub fn body_jacobian(&self, body: usize, out: &mut Matrix6xX<f64>) {
        dynamics::joint_jacobian(
            &self.model,
            &self.data,
            JointId(body),
            ReferenceFrame::LocalWorldAligned,
            out,
        );
    }

    /// The mass matrix M(q) (nv × nv) by CRBA, right after [`Robot::nle`] at the same q, whose
    /// pass left the body placements, the world Jacobian columns and the world inertias `oY`:
    /// only the composite pass runs, so the kinematics is computed once per step. The result is
    /// that of [`dynamics::crba`] to the bit. Returned for the caller to add its diagonal terms
    /// before [`Robot::factor`].
    pub fn mass_matrix_after_nle(&mut self) -> &mut DMatrix<f64> {
        dynamics::crba_after_rnea(&self.model, &mut self.data)
    }

    /// Factorises the matrix left by [`Robot::mass_matrix`] (tree-sparse `Lᵀ D L`); `false` when
    /// it is not positive definite.
    pub fn factor(&mut self) -> bool {
        dynamics::mass_factor(&self.model, &mut self.data)
    }

    /// Solves `M̃ x = b` in place with the factor of [`Robot::factor`].
    pub fn solve(&self, x: &mut DVector<f64>) {
        dynamics::mass_solve(&self.model, &self.data, x);
    }

    /// The velocity indices from `k` to the root, in decreasing order: the support of the
    /// Jacobian of anything moved by dof `k` and its ancestors only.
    pub fn path(&self, k: usize) -> &[usize] {
        &self.paths[k]
    }

    /// The number of velocity indices the paths of `a` and `b` share: the paths, read from the
    /// root, agree on that many entries and then part.
    pub fn shared(&self, a: usize, b: usize) -> usize {
        self.shared[a * self.model.nv() + b]
    }

    /// Column `k` of the Jacobian in the world frame at the world origin (the motion subspace of
    /// dof `k`), after [`Robot::kinematics`] or [`Robot::mass_matrix`]. The velocity of a point
    /// `p_W` moved by dof `k` alone is `linear + angular × p_W` per unit of `v[k]`.
    pub fn world_column(&self, k: usize) -> &Motion {
        &self.data.J[k]
    }

    /// With `M̃ = Lᵀ D L` from [`Robot::factor`], replaces `x` (nv) by `L⁻ᵀ x`, the first half of
    /// a solve, for an `x` supported on `path` (from [`Robot::path`]); the result has the same
    /// support. The Delassus matrix is then `J M̃⁻¹ Jᵀ = Zᵀ D⁻¹ Z` with `Z = L⁻ᵀ Jᵀ`
    /// (Featherstone, RBDA 2008, Table 6.4, first loop).
    pub fn solve_half(&self, x: &mut [f64], path: &[usize]) {
        let nv = self.model.nv();
        let H = self.data.M_factor.as_slice();
        for (a, &k) in path.iter().enumerate() {
            let xk = x[k];
            if xk != 0.0 {
                for &ancestor in &path[a + 1..] {
                    x[ancestor] -= H[k + ancestor * nv] * xk;
                }
            }
        }
    }

    /// Replaces `x` (nv) by `L⁻ᵀ x` for a dense `x` (see [`Robot::solve_half`]).
    pub fn solve_half_full(&self, x: &mut [f64]) {
        let nv = self.model.nv();
        let H = self.data.M_factor.as_slice();
        for k in (0..nv).rev() {
            let xk = x[k];
            if xk != 0.0 {
                for &ancestor in &self.paths[k][1..] {
                    x[ancestor] -= H[k + ancestor * nv] * xk;
                }
            }
        }
    }

    /// The last velocity index of the joint of body `body` (its deepest dof), for a moving body.
    pub fn last_dof(&self, body: usize) -> usize {
        let joint = &self.model.joints()[body];
        joint.idx_v + joint.nv - 1
    }

    /// The pivot `D_k` of the factor of [`Robot::factor`], (nv).
    pub fn pivot(&self, k: usize) -> f64 {
        self.data.M_factor[(k, k)]
    }

    /// The non-linear effects b(q, v), (nv).
    pub fn nle(&mut self, q: &DVector<f64>, v: &DVector<f64>) -> &DVector<f64> {
        dynamics::nle(&self.model, &mut self.data, q, v)
    }

    /// `q_out = q ⊕ v h` on the configuration Lie group.
    pub fn integrate(&self, q: &DVector<f64>, v: &DVector<f64>, h: f64, q_out: &mut DVector<f64>) {
        dynamics::integrate(&self.model, q, v, h, q_out);
    }
}

/// `base` for the first free-flyer, its joint name for any other.
fn base_prefix(name: &str, first: bool) -> &str {
    if first {
        "base"
    } else {
        name
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sot_model::dynamics::StateSampler;
    use sot_model::model::BaseKind;

    /// The composite pass after RNEA gives CRBA's mass matrix exactly, at random states.
    #[test]
    fn mass_matrix_after_nle_is_crba() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../models/humanoid30/humanoid30.urdf"
        );
        let (model, _) = Model::from_urdf_file(path, BaseKind::FreeFlyer).expect("humanoid loads");
        let mut robot = Robot::new(model.clone(), model.gravity());
        let mut reference = Data::new(&model);
        let mut sampler = StateSampler::new(7);
        for _ in 0..5 {
            let q = sampler.configuration(&model);
            let v = sampler.vector(model.nv(), 1.0);
            robot.nle(&q, &v);
            let M = robot.mass_matrix_after_nle().clone();
            assert_eq!(M, *dynamics::crba(&model, &mut reference, &q));
        }
    }
}
