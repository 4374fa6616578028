//! Joints of the kinematic tree: their kind, place in the configuration and velocity vectors,
//! and their placement in the parent joint frame.

use nalgebra::Vector3;

use crate::spatial::{Inertia, Se3};

use super::JointId;

/// The kind of a joint, with the data its motion needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointKind {
    /// The fixed world at index 0; it has no configuration.
    Universe,
    /// A rotation about a unit axis of the joint frame, bounded by position limits (nq = nv = 1).
    Revolute {
        /// Unit axis in the joint frame.
        axis: Vector3<f64>,
    },
    /// An unbounded rotation about a unit axis; its configuration is one angle (nq = nv = 1).
    Continuous {
        /// Unit axis in the joint frame.
        axis: Vector3<f64>,
    },
    /// A translation along a unit axis of the joint frame (nq = nv = 1).
    Prismatic {
        /// Unit axis in the joint frame.
        axis: Vector3<f64>,
    },
    /// A free-flyer (URDF `floating`): q = [position in parent; quaternion (x, y, z, w)],
    /// v = [linear velocity; angular velocity] in the joint frame (nq = 7, nv = 6).
    FreeFlyer,
}

impl JointKind {
    /// The number of configuration entries.
    pub fn nq(&self) -> usize {
        match self {
            JointKind::Universe => 0,
            JointKind::FreeFlyer => 7,
            _ => 1,
        }
    }

    /// The number of velocity entries.
    pub fn nv(&self) -> usize {
        match self {
            JointKind::Universe => 0,
            JointKind::FreeFlyer => 6,
            _ => 1,
        }
    }

    /// The lowercase name of the kind, as `sotc model info` prints it.
    pub fn name(&self) -> &'static str {
        match self {
            JointKind::Universe => "universe",
            JointKind::Revolute { .. } => "revolute",
            JointKind::Continuous { .. } => "continuous",
            JointKind::Prismatic { .. } => "prismatic",
            JointKind::FreeFlyer => "free_flyer",
        }
    }
}

/// How a URDF `<mimic>` tag was handled.
///
/// sot loads a mimic joint as an independent joint with its own configuration and velocity, as
/// Pinocchio does by default; the coupling is recorded here so that a controller can add it as
/// an equality task.
#[derive(Clone, Debug, PartialEq)]
pub struct Mimic {
    /// The joint this one follows.
    pub mimicked: String,
    /// `q = multiplier * q_mimicked + offset`.
    pub multiplier: f64,
    /// `q = multiplier * q_mimicked + offset`.
    pub offset: f64,
}

/// One joint of the tree, with the lumped inertia of the body it moves.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// The URDF joint name (`universe` for index 0, `root_joint` for an added free-flyer).
    pub name: String,
    /// The kind and its axis.
    pub kind: JointKind,
    /// The parent joint; `parent < self` for every joint but the universe.
    pub parent: JointId,
    /// `X_PJ`: placement of this joint frame in the parent joint frame at q = 0.
    pub placement: Se3,
    /// First index of this joint in q.
    pub idx_q: usize,
    /// Number of configuration entries.
    pub nq: usize,
    /// First index of this joint in v.
    pub idx_v: usize,
    /// Number of velocity entries.
    pub nv: usize,
    /// Inertia of the body moved by this joint, with the links attached by fixed joints lumped
    /// in, expressed in the joint frame.
    pub inertia: Inertia,
    /// The URDF link this joint moves.
    pub child_link: String,
    /// The mimic coupling read from the URDF, if any.
    pub mimic: Option<Mimic>,
}
