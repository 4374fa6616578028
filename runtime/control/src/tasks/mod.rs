//! Task kernels: the Jacobian, drift and error of each task feature, evaluated in place.
//!
//! A task drives a feature `x(q)` of the robot with the reference behaviour
//! `ẍ* = ẍ_ref − kp e − kv ė` (seed paper, section II-A), as the equality rows
//! `J q̈ = ẍ* − J̇ q̇` of its level. Each kernel fills a preallocated [`TaskSpace`].

mod com;
mod distance;
mod force;
mod gaze;
mod measure;
mod momentum;
mod placement;
mod posture;

use nalgebra::{DMatrix, DVector, Matrix6xX, Vector3};

use sot_model::dynamics::{
    frame_classical_acceleration, frame_jacobian, frame_placement, frame_velocity, Data,
    ReferenceFrame,
};
use sot_model::model::FrameId;
use sot_model::model::Model;
use sot_model::spatial::{Motion, Se3};
use sot_schedule::eval::ReferenceSample;
use sot_schedule::task::{Axis, Feature};

pub use com::ComTask;
pub use distance::{DistanceTask, DISTANCE_MIN};
pub use force::ContactForceTask;
pub use gaze::{GazeTask, GAZE_BACK_FADE, GAZE_MAX_ANGLE, GAZE_MAX_RATE, GAZE_TARGET_MIN};
pub use measure::Measures;
pub use momentum::AngularMomentumTask;
pub use placement::PlacementTask;
pub use posture::PostureTask;

/// The order of the quantity a task's rows prescribe.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FeatureOrder {
    /// The feature's acceleration: `J q̈ = ẍ* − J̇ q̇` with `ẍ* = ẍ_ref − kp e − kv ė`.
    Acceleration,
    /// The feature's rate, for a momentum: `J q̈ = ẋ* − J̇ q̇` with `ẋ* = ẋ_ref − kp e`.
    Rate,
    /// The feature's value, for contact forces: `J_f f = x_ref`.
    Value,
}

/// The linearised feature of one task at the current state, all preallocated.
#[derive(Debug, Clone)]
pub struct TaskSpace {
    /// The task Jacobian `J = ∂x/∂q` on the velocity, (dim × nv).
    pub jacobian: DMatrix<f64>,
    /// The drift `J̇ q̇`, (dim).
    pub drift: DVector<f64>,
    /// The error `e = x − x_ref`, (dim); for orientations the world rotation vector
    /// `log(R R_refᵀ)`.
    pub error: DVector<f64>,
    /// The error rate `ė = J q̇ − ẋ_ref`, (dim).
    pub error_rate: DVector<f64>,
    /// What the rows prescribe: the acceleration, the rate (momentum) or the value (forces).
    pub order: FeatureOrder,
    /// The reference's feedforward in the feature's space, (dim): `ẍ_ref` for an acceleration
    /// law, `ẋ_ref` for a rate law, `x_ref` for a value; zero for a gaze, whose moving target
    /// enters the drift and the error rate.
    pub feedforward: DVector<f64>,
    /// The rows' coefficients on the phase's force variables, (dim × nf); no columns for a
    /// feature of the motion.
    pub force_jacobian: DMatrix<f64>,
    /// Evaluations at a singular point of the feature (a gaze target outside the camera's
    /// cone or at its origin, two frames at the same place), where the rows are saturated.
    pub singular_evaluations: u64,
    /// The feature's own angle where its error is not one (rad): a gaze's angle between the
    /// optical axis and the target, whose error saturates outside the camera's cone. NaN for
    /// the other features.
    pub angle: f64,
    /// The largest rate of the feature that its feedback may ask for, in the norm over its rows
    /// (the task-space velocity saturation of Khatib 1987): the controller scales `kp e` so that
    /// `kp ‖e‖ / kv` stays within it. Infinite for features without a bound.
    pub rate_bound: f64,
}

impl TaskSpace {
    /// A zeroed task space of `dim` rows over `nv` velocity entries.
    pub fn new(dim: usize, nv: usize) -> TaskSpace {
        TaskSpace::with_forces(dim, nv, 0)
    }

    /// A zeroed task space of `dim` rows over `nv` velocity entries and `nf` force variables.
    pub fn with_forces(dim: usize, nv: usize, nf: usize) -> TaskSpace {
        TaskSpace {
            jacobian: DMatrix::zeros(dim, nv),
            drift: DVector::zeros(dim),
            error: DVector::zeros(dim),
            error_rate: DVector::zeros(dim),
            order: FeatureOrder::Acceleration,
            feedforward: DVector::zeros(dim),
            force_jacobian: DMatrix::zeros(dim, nf),
            singular_evaluations: 0,
            angle: f64::NAN,
            rate_bound: f64::INFINITY,
        }
    }

    /// The number of rows.
    pub fn dim(&self) -> usize {
        self.drift.len()
    }
}

/// What a kernel needs from the dynamics before it is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KinematicsNeed {
    /// Forward kinematics at `(q, v, 0)`: frame placements, Jacobians and drifts.
    Frames,
    /// Its own passes over the tree (centre of mass, momentum), run after the frame kernels.
    OwnPasses,
    /// Only q and v.
    Nothing,
}

impl KinematicsNeed {
    /// Whether a kernel with this need is evaluated in `pass` (kernels that need nothing run
    /// with the frame kernels).
    pub fn runs_in(self, pass: KinematicsNeed) -> bool {
        self == pass || (pass == KinematicsNeed::Frames && self == KinematicsNeed::Nothing)
    }
}

/// One task feature, lowered from the schedule to model indices.
#[derive(Debug, Clone)]
pub enum TaskKernel {
    /// The centre of mass on selected world axes.
    Com(ComTask),
    /// Position, orientation or both of a frame on selected world axes.
    Placement(PlacementTask),
    /// A subset of joint positions.
    Posture(PostureTask),
    /// The centroidal angular momentum on selected world axes.
    AngularMomentum(AngularMomentumTask),
    /// A camera frame's optical axis pointing at a point.
    Gaze(GazeTask),
    /// The distance between two frames' origins.
    Distance(DistanceTask),
    /// The wrench of one contact, on the force variables.
    ContactForce(ContactForceTask),
}

/// Why a feature cannot be lowered to a kernel.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum KernelError {
    /// The runtime has no kernel for this feature kind yet.
    Unsupported(&'static str),
    /// A contact force names a contact that is not active in the phase.
    UnknownContact(String),
    /// A frame or joint index is not in the model.
    BadIndex(String),
}

fn axis_indices(axes: &[Axis]) -> Vec<usize> {
    axes.iter().map(|axis| axis.component()).collect()
}

impl TaskKernel {
    /// Lowers a schedule feature to a kernel for `model`. Contact forces need the phase's
    /// contacts: see [`TaskKernel::contact_force`].
    pub fn new(model: &Model, feature: &Feature) -> Result<TaskKernel, KernelError> {
        let frame = |index: u32, name: &str| {
            let id = index as usize;
            if id < model.frames().len() {
                Ok(sot_model::model::FrameId(id))
            } else {
                Err(KernelError::BadIndex(name.to_string()))
            }
        };
        Ok(match feature {
            Feature::Com { axes } => TaskKernel::Com(ComTask::new(axis_indices(axes))),
            Feature::Placement { frame: f, axes } => {
                let linear: Vec<Axis> = axes.iter().copied().filter(|a| !a.is_rotation()).collect();
                let angular: Vec<Axis> = axes.iter().copied().filter(|a| a.is_rotation()).collect();
                let order = axes.iter().map(|a| a.is_rotation()).collect();
                TaskKernel::Placement(PlacementTask::new(
                    frame(f.index, &f.name)?,
                    axis_indices(&linear),
                    axis_indices(&angular),
                    order,
                ))
            }
            Feature::Position { frame: f, axes } => TaskKernel::Placement(PlacementTask::new(
                frame(f.index, &f.name)?,
                axis_indices(axes),
                Vec::new(),
                vec![false; axes.len()],
            )),
            Feature::Orientation { frame: f, axes } => TaskKernel::Placement(PlacementTask::new(
                frame(f.index, &f.name)?,
                Vec::new(),
                axis_indices(axes),
                vec![true; axes.len()],
            )),
            Feature::Posture { joints } => {
                let mut q_index = Vec::with_capacity(joints.len());
                let mut v_index = Vec::with_capacity(joints.len());
                for joint in joints {
                    let j = model
                        .joints()
                        .get(joint.index as usize)
                        .filter(|j| j.nv == 1)
                        .ok_or_else(|| KernelError::BadIndex(joint.name.clone()))?;
                    q_index.push(j.idx_q);
                    v_index.push(j.idx_v);
                }
                TaskKernel::Posture(PostureTask::new(q_index, v_index))
            }
            Feature::AngularMomentum { axes } => {
                TaskKernel::AngularMomentum(AngularMomentumTask::new(axis_indices(axes)))
            }
            Feature::Gaze { frame: f, axis } => {
                let axis = Vector3::from(*axis);
                if axis.norm() == 0.0 || !axis.iter().all(|c| c.is_finite()) {
                    return Err(KernelError::BadIndex(format!("{} (optical axis)", f.name)));
                }
                TaskKernel::Gaze(GazeTask::new(frame(f.index, &f.name)?, axis))
            }
            Feature::Distance { a, b } => TaskKernel::Distance(DistanceTask::new(
                frame(a.index, &a.name)?,
                frame(b.index, &b.name)?,
            )),
            Feature::ContactForce { contact } => {
                return Err(KernelError::UnknownContact(contact.clone()))
            }
        })
    }

    /// The kernel of a contact-force feature on a contact whose point forces (3 each, in the
    /// contact frame) start at column `offset` of the `nf` force variables, at the points
    /// `p_FP_F`. `plane` gives the 6D wrench at the frame origin, otherwise the 3D force.
    pub fn contact_force(
        points: &[Vector3<f64>],
        plane: bool,
        offset: usize,
        nf: usize,
    ) -> TaskKernel {
        TaskKernel::ContactForce(ContactForceTask::new(points.to_vec(), plane, offset, nf))
    }

    /// A zeroed task space sized for this kernel, over `nv` velocity entries.
    pub fn new_space(&self, nv: usize) -> TaskSpace {
        match self {
            TaskKernel::ContactForce(t) => TaskSpace::with_forces(self.dim(), nv, t.nf),
            TaskKernel::Gaze(_) => TaskSpace {
                rate_bound: GAZE_MAX_RATE,
                ..TaskSpace::new(self.dim(), nv)
            },
            _ => TaskSpace::new(self.dim(), nv),
        }
    }

    /// The number of components of the feature's reference: the rows, except for a gaze,
    /// whose reference is the 3D target point.
    pub fn reference_dim(&self) -> usize {
        match self {
            TaskKernel::Gaze(_) => 3,
            _ => self.dim(),
        }
    }

    /// What the kernel needs computed before [`TaskKernel::evaluate`].
    pub fn need(&self) -> KinematicsNeed {
        match self {
            TaskKernel::Placement(_) | TaskKernel::Gaze(_) | TaskKernel::Distance(_) => {
                KinematicsNeed::Frames
            }
            TaskKernel::Com(_) | TaskKernel::AngularMomentum(_) => KinematicsNeed::OwnPasses,
            TaskKernel::Posture(_) | TaskKernel::ContactForce(_) => KinematicsNeed::Nothing,
        }
    }

    /// The number of rows of the feature.
    pub fn dim(&self) -> usize {
        match self {
            TaskKernel::Com(t) => t.axes.len(),
            TaskKernel::Placement(t) => t.linear.len() + t.angular.len(),
            TaskKernel::Posture(t) => t.q_index.len(),
            TaskKernel::AngularMomentum(t) => t.axes.len(),
            TaskKernel::Gaze(_) => 2,
            TaskKernel::Distance(_) => 1,
            TaskKernel::ContactForce(t) => t.dim(),
        }
    }

    /// Writes the feature's current value into `out` ([`TaskKernel::reference_dim`]), for
    /// `initial` references: for a gaze the point 1 m along the optical axis, for a contact
    /// force zero (the controller has no force before its first solve). Runs its own
    /// kinematics; allocates nothing.
    pub fn value(
        &self,
        model: &Model,
        data: &mut Data,
        q: &DVector<f64>,
        v: &DVector<f64>,
        out: &mut [f64],
    ) {
        match self {
            TaskKernel::Com(t) => t.value(model, data, q, out),
            TaskKernel::Placement(t) => t.value(model, data, q, out),
            TaskKernel::Posture(t) => t.value(q, out),
            TaskKernel::AngularMomentum(t) => t.value(model, data, q, v, out),
            TaskKernel::Gaze(t) => t.value(model, data, q, out),
            TaskKernel::Distance(t) => t.value(model, data, q, out),
            TaskKernel::ContactForce(_) => out.fill(0.0),
        }
    }

    /// Fills `space` at state `(q, v)` for the reference `sample` (value, first and second
    /// derivatives). Frame kernels expect `forward_kinematics(q, v, 0)` to have run and use
    /// `frame_jacobian` (6 × nv) as scratch. Allocates nothing.
    #[allow(clippy::too_many_arguments)]
    pub fn evaluate(
        &self,
        model: &Model,
        data: &mut Data,
        q: &DVector<f64>,
        v: &DVector<f64>,
        sample: &ReferenceSample,
        frame_jacobian: &mut Matrix6xX<f64>,
        space: &mut TaskSpace,
    ) {
        let (reference, reference_rate) = (&sample.value[..], &sample.d1[..]);
        match self {
            TaskKernel::Com(t) => t.evaluate(model, data, q, v, reference, reference_rate, space),
            TaskKernel::Placement(t) => t.evaluate(
                model,
                data,
                reference,
                reference_rate,
                frame_jacobian,
                space,
            ),
            TaskKernel::Posture(t) => t.evaluate(q, v, reference, reference_rate, space),
            TaskKernel::AngularMomentum(t) => {
                t.evaluate(model, data, q, v, reference, reference_rate, space)
            }
            TaskKernel::Gaze(t) => t.evaluate(model, data, v, sample, frame_jacobian, space),
            TaskKernel::Distance(t) => t.evaluate(
                model,
                data,
                reference,
                reference_rate,
                frame_jacobian,
                space,
            ),
            TaskKernel::ContactForce(t) => t.evaluate(space),
        }
        // The reference's feedforward in the feature's space.
        let feedforward = match (self, space.order) {
            (TaskKernel::Gaze(_), _) => None,
            (_, FeatureOrder::Acceleration) => Some(&sample.d2),
            (_, FeatureOrder::Rate) => Some(&sample.d1),
            (_, FeatureOrder::Value) => Some(&sample.value),
        };
        match feedforward {
            Some(values) => {
                for (out, value) in space.feedforward.iter_mut().zip(values) {
                    *out = *value;
                }
            }
            None => space.feedforward.fill(0.0),
        }
    }

    /// After a solve: records in `space` what the solution `forces` (the force variables of
    /// the phase, nf) give for a contact-force feature, `e = W f − f_ref`. Other features keep
    /// their error. Allocates nothing.
    pub fn record_solution(&self, forces: &[f64], reference: &[f64], space: &mut TaskSpace) {
        if let TaskKernel::ContactForce(t) = self {
            t.record_solution(forces, reference, space);
        }
    }
}

/// A frame's placement `X_WF` and its spatial velocity and classical acceleration (the drift
/// `J̇ q̇`) in `LocalWorldAligned`, after `forward_kinematics(q, v, 0)`; its Jacobian in the
/// same frame is written into `jacobian`.
fn frame_motion(
    model: &Model,
    data: &mut Data,
    frame: FrameId,
    jacobian: &mut Matrix6xX<f64>,
) -> (Se3, Motion, Motion) {
    let world = ReferenceFrame::LocalWorldAligned;
    let X_WF = frame_placement(model, data, frame);
    frame_jacobian(model, data, frame, world, jacobian);
    let V = frame_velocity(model, data, frame, world);
    let A = frame_classical_acceleration(model, data, frame, world);
    (X_WF, V, A)
}
