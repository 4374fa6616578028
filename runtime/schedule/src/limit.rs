//! Limits: the inequalities of a level, on joints or on any feature.

use serde::{Deserialize, Serialize};

use super::robot::JointRef;
use super::task::Feature;

/// An inequality in a level of a phase.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limit {
    /// The limit's name in the piece, unique within a phase among tasks and limits.
    pub name: String,
    /// What is bounded, and by what.
    pub kind: LimitKind,
}

/// The kinds of inequality. Joint limits are enforced at the acceleration level through the
/// one-step Taylor expansion over the control period (seed paper, eq. 8); a feature bound is
/// `lower <= feature <= upper` enforced the same way.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum LimitKind {
    /// Joint positions within bounds.
    JointPosition {
        /// The bounded joints, each once; empty with URDF bounds means every actuated joint.
        joints: Vec<JointRef>,
        /// Where the bounds come from.
        bounds: JointBounds,
    },
    /// Joint velocities within bounds.
    JointVelocity {
        /// The bounded joints, each once; empty with URDF bounds means every actuated joint.
        joints: Vec<JointRef>,
        /// Where the bounds come from.
        bounds: JointBounds,
    },
    /// Joint torques within bounds.
    JointTorque {
        /// The bounded joints, each once; empty with URDF bounds means every actuated joint.
        joints: Vec<JointRef>,
        /// Where the bounds come from.
        bounds: JointBounds,
    },
    /// Joint torque rates within bounds: `lower ≤ (τ − τ_prev) / δt ≤ upper`, where `τ_prev` is
    /// the torque commanded in the previous cycle (none in the first cycle). A URDF has no torque
    /// rate, so the bounds are explicit (N m/s).
    JointTorqueRate {
        /// The bounded joints, each once.
        joints: Vec<JointRef>,
        /// Where the bounds come from.
        bounds: JointBounds,
    },
    /// `lower <= feature <= upper`, component by component; `null` is unbounded.
    Feature {
        /// The bounded feature.
        feature: Feature,
        /// Lower bounds, one per component of the feature, or `null`.
        lower: Vec<Option<f64>>,
        /// Upper bounds, one per component of the feature, or `null`.
        upper: Vec<Option<f64>>,
    },
}

/// The source of joint bounds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "from", rename_all = "snake_case", deny_unknown_fields)]
pub enum JointBounds {
    /// The URDF's `<limit>` of each joint (position, velocity or effort, by the limit's kind).
    Urdf,
    /// Explicit bounds, one per joint in the order of `joints`, in SI units.
    Explicit {
        /// Lower bounds.
        lower: Vec<f64>,
        /// Upper bounds.
        upper: Vec<f64>,
    },
}

impl LimitKind {
    /// The name of the limit kind as written in the format.
    pub fn kind_name(&self) -> &'static str {
        match self {
            LimitKind::JointPosition { .. } => "joint_position",
            LimitKind::JointVelocity { .. } => "joint_velocity",
            LimitKind::JointTorque { .. } => "joint_torque",
            LimitKind::JointTorqueRate { .. } => "joint_torque_rate",
            LimitKind::Feature { .. } => "feature",
        }
    }
}
