//! Task instances: a feature of the robot driven towards a reference with gains and a weight.

use serde::{Deserialize, Serialize};

use super::contact::Contact;
use super::reference::Reference;
use super::robot::{FrameRef, JointRef};

/// A task in a level of a phase.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Task {
    /// The task's name in the piece; the same task keeps its name across phases.
    pub name: String,
    /// What the task controls, with its selection of components.
    pub feature: Feature,
    /// The feedback gains of `ë* = ë_ref − kp e − kv ė`.
    pub gains: Gains,
    /// The weight of the task among the tasks of its level, greater than zero.
    pub weight: f64,
    /// The desired value of the feature over time.
    pub reference: Reference,
    /// What the piece promises of the task's error, if it states it: a run is judged against
    /// it (`sotc run --check`). Absent for a task without `tolerance:`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<Tolerance>,
}

/// The largest error a task may show, in the task's own measures: a distance for the position
/// part of a feature, an angle for its orientation part. At least one is given, each greater
/// than zero. How each feature's error is measured is in `docs/language.md` ("Tolerances").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerance {
    /// The largest distance error (m): the norm of the position rows of the error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distance: Option<f64>,
    /// The largest angle error (rad): the rotation's angle, the gaze's angle off the target,
    /// or the largest joint error of a posture.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle: Option<f64>,
}

/// Proportional and derivative gains, both at least zero. The compiler writes `kv = 2 √kp`
/// when the piece gives no `kv`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gains {
    /// The proportional gain, in 1/s².
    pub kp: f64,
    /// The derivative gain, in 1/s.
    pub kv: f64,
}

impl Gains {
    /// Gains with `kv = 2 √kp`: critical damping of `ë = −kp e − kv ė`, the default when a piece
    /// gives only `kp`.
    pub fn critically_damped(kp: f64) -> Gains {
        Gains {
            kp,
            kv: 2.0 * kp.sqrt(),
        }
    }
}

/// A named component of a 3D or 6D feature. Selections are lists of these, never bit masks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    /// Translation along the world x axis.
    X,
    /// Translation along the world y axis.
    Y,
    /// Translation along the world z axis.
    Z,
    /// Rotation about the world x axis (component of the rotation vector).
    Rx,
    /// Rotation about the world y axis (component of the rotation vector).
    Ry,
    /// Rotation about the world z axis (component of the rotation vector).
    Rz,
}

impl Axis {
    /// Whether this axis is a rotation component.
    pub fn is_rotation(self) -> bool {
        matches!(self, Axis::Rx | Axis::Ry | Axis::Rz)
    }

    /// The index of the axis in the full space `[x y z rx ry rz]` of a pose.
    pub fn pose_index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
            Axis::Rx => 3,
            Axis::Ry => 4,
            Axis::Rz => 5,
        }
    }

    /// The index of the axis among the three of its kind (`x`, `rx` 0; `y`, `ry` 1; `z`, `rz`
    /// 2).
    pub fn component(self) -> usize {
        self.pose_index() % 3
    }

    /// The axis as it is written in the format (`x` … `rz`).
    pub fn as_str(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
            Axis::Rx => "rx",
            Axis::Ry => "ry",
            Axis::Rz => "rz",
        }
    }
}

/// A feature of the robot: the quantity a task drives, or a limit bounds.
///
/// Components of 3D and 6D features are selected by named axes, in the order given. Reference
/// values list the selected components in that order. Orientations are written as rotation
/// vectors (axis times angle, radians) of the frame in the world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Feature {
    /// The centre of mass, in world coordinates, on the listed axes among `x`, `y`, `z` (m).
    Com {
        /// The selected axes.
        axes: Vec<Axis>,
    },
    /// The placement (position then orientation) of a frame, on axes among `x` … `rz`.
    Placement {
        /// The controlled frame.
        frame: FrameRef,
        /// The selected axes.
        axes: Vec<Axis>,
    },
    /// The position of a frame's origin, on axes among `x`, `y`, `z` (m).
    Position {
        /// The controlled frame.
        frame: FrameRef,
        /// The selected axes.
        axes: Vec<Axis>,
    },
    /// The orientation of a frame, on axes among `rx`, `ry`, `rz` (rad).
    Orientation {
        /// The controlled frame.
        frame: FrameRef,
        /// The selected axes.
        axes: Vec<Axis>,
    },
    /// The positions of a subset of the actuated joints, in the order listed (rad or m).
    Posture {
        /// The selected joints, each once.
        joints: Vec<JointRef>,
    },
    /// A frame's optical axis looking at a point; the reference is the point in the world (m).
    Gaze {
        /// The camera frame.
        frame: FrameRef,
        /// The optical axis in the camera frame, a non-zero vector.
        axis: [f64; 3],
    },
    /// The centroidal angular momentum, on axes among `x`, `y`, `z` (kg m²/s).
    AngularMomentum {
        /// The selected axes.
        axes: Vec<Axis>,
    },
    /// The wrench of one active contact, in the contact frame: 6 components for a plane
    /// (force, then moment), 3 for a point (N, N m).
    ContactForce {
        /// The name of a contact of the same phase.
        contact: String,
    },
    /// The distance between the origins of two frames (m), a scalar.
    Distance {
        /// The first frame.
        a: FrameRef,
        /// The second frame.
        b: FrameRef,
    },
}

impl Feature {
    /// The name of the feature kind as written in the format.
    pub fn kind_name(&self) -> &'static str {
        match self {
            Feature::Com { .. } => "com",
            Feature::Placement { .. } => "placement",
            Feature::Position { .. } => "position",
            Feature::Orientation { .. } => "orientation",
            Feature::Posture { .. } => "posture",
            Feature::Gaze { .. } => "gaze",
            Feature::AngularMomentum { .. } => "angular_momentum",
            Feature::ContactForce { .. } => "contact_force",
            Feature::Distance { .. } => "distance",
        }
    }

    /// The number of components of the feature's reference, given the contacts of its phase;
    /// `None` for a contact force naming a contact that is not among them.
    pub fn dim(&self, contacts: &[Contact]) -> Option<usize> {
        match self {
            Feature::Com { axes }
            | Feature::Placement { axes, .. }
            | Feature::Position { axes, .. }
            | Feature::Orientation { axes, .. }
            | Feature::AngularMomentum { axes } => Some(axes.len()),
            Feature::Posture { joints } => Some(joints.len()),
            Feature::Gaze { .. } => Some(3),
            Feature::ContactForce { contact } => contacts
                .iter()
                .find(|candidate| &candidate.name == contact)
                .map(|found| found.shape.wrench_dim()),
            Feature::Distance { .. } => Some(1),
        }
    }

    /// The axes the feature may select, or `None` when it has no axis selection.
    pub fn allowed_axes(&self) -> Option<&'static [Axis]> {
        const TRANSLATION: &[Axis] = &[Axis::X, Axis::Y, Axis::Z];
        const ROTATION: &[Axis] = &[Axis::Rx, Axis::Ry, Axis::Rz];
        const ALL: &[Axis] = &[Axis::X, Axis::Y, Axis::Z, Axis::Rx, Axis::Ry, Axis::Rz];
        match self {
            Feature::Com { .. } | Feature::Position { .. } | Feature::AngularMomentum { .. } => {
                Some(TRANSLATION)
            }
            Feature::Orientation { .. } => Some(ROTATION),
            Feature::Placement { .. } => Some(ALL),
            _ => None,
        }
    }

    /// The selected axes, for features that select by axis.
    pub fn axes(&self) -> Option<&[Axis]> {
        match self {
            Feature::Com { axes }
            | Feature::Placement { axes, .. }
            | Feature::Position { axes, .. }
            | Feature::Orientation { axes, .. }
            | Feature::AngularMomentum { axes } => Some(axes),
            _ => None,
        }
    }

    /// Every frame the feature names.
    pub fn frames(&self) -> Vec<&FrameRef> {
        match self {
            Feature::Placement { frame, .. }
            | Feature::Position { frame, .. }
            | Feature::Orientation { frame, .. }
            | Feature::Gaze { frame, .. } => vec![frame],
            Feature::Distance { a, b } => vec![a, b],
            _ => Vec::new(),
        }
    }

    /// Every joint the feature names.
    pub fn joints(&self) -> &[JointRef] {
        match self {
            Feature::Posture { joints } => joints,
            _ => &[],
        }
    }
}
