//! Contacts of a phase: where the robot touches the world, and the bounds on the contact force.

use serde::{Deserialize, Serialize};

use super::robot::FrameRef;

/// A contact active in a phase.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Contact {
    /// The contact's name in the piece, unique within a phase.
    pub name: String,
    /// The contact frame: its origin is the contact point (or the sole's centre), its z axis the
    /// contact normal pointing out of the environment into the robot.
    pub frame: FrameRef,
    /// The contact's geometry.
    pub shape: ContactShape,
    /// The Coulomb friction coefficient, greater than zero.
    pub friction: f64,
    /// Bounds on the total normal force, in newtons.
    pub normal_force: ForceBounds,
    /// How many contact points discretise the contact: the sole's corners for a plane (at least
    /// 3; 4 is the usual), 1 for a point.
    pub points: u32,
}

/// The geometry of a contact.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ContactShape {
    /// A rectangular sole centred on the frame origin (6D contact: force and moment).
    Plane {
        /// Side lengths of the sole along the frame's x and y axes, in metres, both positive.
        size: [f64; 2],
    },
    /// A single point at the frame origin (3D contact: force only).
    Point,
}

/// Bounds on the normal force of a contact, `0 <= min <= max`, in newtons.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceBounds {
    /// The smallest normal force, in newtons (unilateral contact: at least zero).
    pub min: f64,
    /// The largest normal force, in newtons.
    pub max: f64,
}

impl ContactShape {
    /// Number of components of the contact wrench this shape transmits: 6 for a plane, 3 for a
    /// point.
    pub fn wrench_dim(&self) -> usize {
        match self {
            ContactShape::Plane { .. } => 6,
            ContactShape::Point => 3,
        }
    }
}
