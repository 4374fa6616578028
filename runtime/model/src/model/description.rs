//! The validated description of a robot read from URDF, independent of urdf-rs: links with their
//! inertias and shapes, joints with their kinds, placements, axes and limits.

use nalgebra::Vector3;

use crate::spatial::{Inertia, Se3};

use super::error::{ModelError, Place};
use super::geometry::Shape;
use super::joint::Mimic;

/// A robot description: the URDF content that the model builder needs.
#[derive(Clone, Debug)]
pub(crate) struct Description {
    /// The robot name.
    pub name: String,
    /// Links in document order.
    pub links: Vec<LinkDescription>,
    /// Joints in document order.
    pub joints: Vec<JointDescription>,
    /// The force/torque sensors and IMUs the URDF declares, in document order.
    pub sensors: Vec<SensorDescription>,
    /// Where the text defines each link and joint.
    pub index: super::UrdfIndex,
}

/// A sensor the URDF declares: Gazebo's `<gazebo reference="…"><sensor type="…">` or the
/// `<robot>`-level `<sensor type="…"><parent link|joint="…"/>` of iDynTree's URDFs.
#[derive(Clone, Debug)]
pub(crate) struct SensorDescription {
    /// The sensor's name (its `name` attribute, else the reference's).
    pub name: String,
    /// What it measures.
    pub kind: super::SensorKind,
    /// The link or joint it sits on.
    pub reference: String,
    /// Where the sensor element is.
    pub at: Place,
}

/// One URDF link.
#[derive(Clone, Debug)]
pub(crate) struct LinkDescription {
    /// The link name.
    pub name: String,
    /// Where the link element is.
    pub at: Place,
    /// The inertia in the link frame, `None` when the URDF has no `<inertial>`.
    pub inertia: Option<Inertia>,
    /// Why the inertia is physically impossible, if it is; an error unless loading is lenient.
    pub inertia_error: Option<ModelError>,
    /// Collision shapes with `X_LG`, their placement in the link frame.
    pub collisions: Vec<(Se3, Shape)>,
    /// Visual shapes with `X_LG`.
    pub visuals: Vec<(Se3, Shape)>,
}

/// The kind of a URDF joint that the model supports.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum JointDescriptionKind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
    Floating,
}

/// Limits read from a `<limit>` element.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LimitDescription {
    pub lower: f64,
    pub upper: f64,
    pub velocity: f64,
    pub effort: f64,
}

/// One URDF joint.
#[derive(Clone, Debug)]
pub(crate) struct JointDescription {
    /// The joint name.
    pub name: String,
    /// Where the joint element is.
    pub at: Place,
    /// The kind.
    pub kind: JointDescriptionKind,
    /// `X_PC`: placement of the child link frame in the parent link frame.
    pub origin: Se3,
    /// The parent link.
    pub parent: String,
    /// The child link.
    pub child: String,
    /// The unit axis in the child link frame (x when absent).
    pub axis: Vector3<f64>,
    /// The limits, `None` when the element is absent.
    pub limit: Option<LimitDescription>,
    /// The mimic coupling.
    pub mimic: Option<Mimic>,
    /// `<dynamics damping friction>`: viscous damping (N·m·s/rad or N·s/m) and dry friction
    /// (N·m or N), zero when absent.
    pub dynamics: (f64, f64),
}
