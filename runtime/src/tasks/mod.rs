//! Task kernels: the Jacobian, drift and error of each task feature, evaluated in place.
//!
//! A task drives a feature `x(q)` of the robot with the reference behaviour
//! `ẍ* = ẍ_ref − kp e − kv ė` (seed paper, section II-A), as the equality rows
//! `J q̈ = ẍ* − J̇ q̇` of its level. Each kernel fills a preallocated [`TaskSpace`].

mod com;
mod momentum;
mod placement;
mod posture;

use nalgebra::{DMatrix, DVector, Matrix6xX};

use crate::dynamics::Data;
use crate::model::Model;
use crate::schedule::task::{Axis, Feature};

pub use com::ComTask;
pub use momentum::AngularMomentumTask;
pub use placement::PlacementTask;
pub use posture::PostureTask;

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
    /// Whether the feature is of first order (momentum): its law is `ẋ* = ẋ_ref − kp e`, on `J q̈`
    /// with `e` the momentum error.
    pub first_order: bool,
}

impl TaskSpace {
    /// A zeroed task space of `dim` rows over `nv` velocity entries.
    pub fn new(dim: usize, nv: usize) -> TaskSpace {
        TaskSpace {
            jacobian: DMatrix::zeros(dim, nv),
            drift: DVector::zeros(dim),
            error: DVector::zeros(dim),
            error_rate: DVector::zeros(dim),
            first_order: false,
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
}

/// Why a feature cannot be lowered to a kernel.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum KernelError {
    /// The runtime has no kernel for this feature kind yet.
    Unsupported(&'static str),
    /// A frame or joint index is not in the model.
    BadIndex(String),
}

fn axis_indices(axes: &[Axis]) -> Vec<usize> {
    axes.iter()
        .map(|axis| match axis {
            Axis::X | Axis::Rx => 0,
            Axis::Y | Axis::Ry => 1,
            Axis::Z | Axis::Rz => 2,
        })
        .collect()
}

impl TaskKernel {
    /// Lowers a schedule feature to a kernel for `model`.
    pub fn new(model: &Model, feature: &Feature) -> Result<TaskKernel, KernelError> {
        let frame = |index: u32, name: &str| {
            let id = index as usize;
            if id < model.frames.len() {
                Ok(crate::model::FrameId(id))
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
                        .joints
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
            other => return Err(KernelError::Unsupported(other.kind_name())),
        })
    }

    /// What the kernel needs computed before [`TaskKernel::evaluate`].
    pub fn need(&self) -> KinematicsNeed {
        match self {
            TaskKernel::Placement(_) => KinematicsNeed::Frames,
            TaskKernel::Com(_) | TaskKernel::AngularMomentum(_) => KinematicsNeed::OwnPasses,
            TaskKernel::Posture(_) => KinematicsNeed::Nothing,
        }
    }

    /// The number of rows of the feature.
    pub fn dim(&self) -> usize {
        match self {
            TaskKernel::Com(t) => t.axes.len(),
            TaskKernel::Placement(t) => t.linear.len() + t.angular.len(),
            TaskKernel::Posture(t) => t.q_index.len(),
            TaskKernel::AngularMomentum(t) => t.axes.len(),
        }
    }

    /// Writes the feature's current value into `out` (dim), for `initial` references. Runs its
    /// own kinematics; allocates nothing.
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
        }
    }

    /// Fills `space` at state `(q, v)` for the reference `(value, d1)`. Frame kernels expect
    /// `forward_kinematics(q, v, 0)` to have run and use `frame_jacobian` (6 × nv) as scratch.
    /// Allocates nothing.
    #[allow(clippy::too_many_arguments)]
    pub fn evaluate(
        &self,
        model: &Model,
        data: &mut Data,
        q: &DVector<f64>,
        v: &DVector<f64>,
        reference: &[f64],
        reference_rate: &[f64],
        frame_jacobian: &mut Matrix6xX<f64>,
        space: &mut TaskSpace,
    ) {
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
        }
    }
}
