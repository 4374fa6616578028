//! The robot model: an immutable kinematic tree built from URDF, with joints in depth-first
//! order (`parent[i] < i`), lumped body inertias, operational frames, limits and geometry.
//!
//! Mimic joints are loaded as independent joints (as Pinocchio does by default) and reported by a
//! warning; [`Joint::mimic`] keeps the coupling. Mesh URIs are kept as written and are never
//! needed for dynamics; [`resolve_mesh_uri`] finds the files when geometry is wanted.

#![allow(clippy::needless_range_loop)]
#![warn(missing_docs)]

mod build;
mod description;
mod error;
mod frame;
mod geometry;
mod joint;
mod source;
mod urdf;

use std::path::Path;

use nalgebra::{DVector, Vector3};

pub use error::{ModelError, ModelWarning, Place};
pub use frame::{Frame, FrameKind};
pub use geometry::{resolve_mesh_uri, Geometry, Shape};
pub use joint::{Joint, JointKind, Mimic};
pub use source::{UrdfIndex, WrittenLimits};

/// What a sensor measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SensorKind {
    /// A six-axis force/torque sensor.
    ForceTorque,
    /// An inertial measurement unit.
    Imu,
}

/// A sensor of the robot, as its URDF declares it (`<gazebo reference>` or `<sensor>`).
#[derive(Clone, Debug, PartialEq)]
pub struct Sensor {
    /// Its name in the URDF.
    pub name: String,
    /// What it measures.
    pub kind: SensorKind,
    /// The frame it sits on: the link's, or the joint's for a sensor on a joint.
    pub frame: FrameId,
}

/// Index of a joint in [`Model::joints`]; 0 is the universe.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct JointId(pub usize);

/// Index of a frame in [`Model::frames`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FrameId(pub usize);

/// How the root of the URDF is attached to the world: the one base kind of sot, for loading a
/// model ([`Model::base`] tells a loaded model's), in the schedule format (`"fixed"`,
/// `"free_flyer"`) and in the compiler.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BaseKind {
    /// The root link is welded to the world (unless the URDF's root joint is `floating`).
    #[default]
    Fixed,
    /// A free-flyer joint `root_joint` attaches the root link to the world, unless the URDF's
    /// root joint is already `floating`.
    FreeFlyer,
}

/// How strictly physically impossible inertias and massless moving subtrees are treated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Strictness {
    /// They are errors.
    #[default]
    Strict,
    /// They are warnings (`ModelWarning::Accepted`), so that published descriptions with
    /// such defects load; numerical trouble is then counted at run time.
    Lenient,
}

/// Options of loading a model from URDF.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct LoadOptions {
    /// How the root link is attached to the world.
    pub base: BaseKind,
    /// How physically impossible inertias are treated.
    pub strictness: Strictness,
}

/// An immutable robot model. Build it with [`Model::from_urdf_str`] or [`Model::from_urdf_file`];
/// its fields are private and read through the methods of the same names, so a model changes
/// only through [`Model::add_frame`] (a schedule's derived frames) and [`Model::set_gravity`].
#[derive(Clone, Debug)]
pub struct Model {
    /// The robot name from the URDF.
    name: String,
    /// Size of the configuration vector q.
    nq: usize,
    /// Size of the velocity vector v.
    nv: usize,
    /// Joints in depth-first order, the universe first, (njoints).
    joints: Vec<Joint>,
    /// Frames: the universe, then each joint and link in depth-first order, (nframes).
    frames: Vec<Frame>,
    /// Collision shapes of the bodies.
    collisions: Vec<Geometry>,
    /// Visual shapes of the bodies.
    visuals: Vec<Geometry>,
    /// The force/torque sensors and IMUs the URDF declares, in document order.
    sensors: Vec<Sensor>,
    /// Where the URDF text defines each link and joint (lines, `name` ranges, written limits).
    urdf_index: UrdfIndex,
    /// Lower position limit of each configuration entry, `-inf` when unbounded, (nq).
    lower_position_limit: DVector<f64>,
    /// Upper position limit of each configuration entry, `inf` when unbounded, (nq).
    upper_position_limit: DVector<f64>,
    /// Velocity limit (absolute value) of each velocity entry, `inf` when unbounded, (nv).
    velocity_limit: DVector<f64>,
    /// Effort limit (absolute value) of each velocity entry, `inf` when unbounded, (nv).
    effort_limit: DVector<f64>,
    /// Viscous damping of each velocity entry from the URDF's `<dynamics damping>`
    /// (N·m·s/rad or N·s/m), 0 when absent, (nv). Pinocchio's `model.damping`.
    damping: DVector<f64>,
    /// Dry (Coulomb) friction of each velocity entry from the URDF's `<dynamics friction>`
    /// (N·m or N), 0 when absent, (nv). Pinocchio's `model.friction`.
    friction: DVector<f64>,
    /// Gravity `g_W` in the world frame, m/s^2.
    gravity: Vector3<f64>,
    /// End (exclusive) of the subtree of each joint: the subtree of i is `i..subtree_end[i]`,
    /// (njoints).
    subtree_end: Vec<usize>,
    /// Number of velocity entries in the subtree of each joint, (njoints).
    nv_subtree: Vec<usize>,
    /// Parent of each velocity index in the tree sparsity of the mass matrix, (nv).
    v_parent: Vec<Option<usize>>,
    /// The ancestors of each velocity index in the tree sparsity, nearest first, flattened: those
    /// of k are `v_ancestors[v_ancestors_start[k]..v_ancestors_start[k + 1]]`.
    pub(crate) v_ancestors: Vec<usize>,
    /// Start of each velocity index's ancestors in `v_ancestors`, (nv + 1).
    pub(crate) v_ancestors_start: Vec<usize>,
    joint_places: Vec<Place>,
}

/// Read access to the model's fields.
impl Model {
    /// The robot name from the URDF.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Size of the configuration vector q.
    pub fn nq(&self) -> usize {
        self.nq
    }

    /// Size of the velocity vector v.
    pub fn nv(&self) -> usize {
        self.nv
    }

    /// Joints in depth-first order, the universe first, (njoints).
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Frames: the universe, then each joint and link in depth-first order, (nframes).
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    /// Collision shapes of the bodies.
    pub fn collisions(&self) -> &[Geometry] {
        &self.collisions
    }

    /// Visual shapes of the bodies.
    pub fn visuals(&self) -> &[Geometry] {
        &self.visuals
    }

    /// The force/torque sensors and IMUs the URDF declares, in document order.
    pub fn sensors(&self) -> &[Sensor] {
        &self.sensors
    }

    /// Lower position limit of each configuration entry, `-inf` when unbounded, (nq).
    pub fn lower_position_limit(&self) -> &DVector<f64> {
        &self.lower_position_limit
    }

    /// Upper position limit of each configuration entry, `inf` when unbounded, (nq).
    pub fn upper_position_limit(&self) -> &DVector<f64> {
        &self.upper_position_limit
    }

    /// Velocity limit (absolute value) of each velocity entry, `inf` when unbounded, (nv).
    pub fn velocity_limit(&self) -> &DVector<f64> {
        &self.velocity_limit
    }

    /// Effort limit (absolute value) of each velocity entry, `inf` when unbounded, (nv).
    pub fn effort_limit(&self) -> &DVector<f64> {
        &self.effort_limit
    }

    /// Viscous damping of each velocity entry from the URDF's `<dynamics damping>`
    /// (N·m·s/rad or N·s/m), 0 when absent, (nv). Pinocchio's `model.damping`.
    pub fn damping(&self) -> &DVector<f64> {
        &self.damping
    }

    /// Dry (Coulomb) friction of each velocity entry from the URDF's `<dynamics friction>`
    /// (N·m or N), 0 when absent, (nv). Pinocchio's `model.friction`.
    pub fn friction(&self) -> &DVector<f64> {
        &self.friction
    }

    /// Gravity `g_W` in the world frame, m/s^2.
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// End (exclusive) of the subtree of each joint: the subtree of i is `i..subtree_end[i]`,
    /// (njoints).
    pub fn subtree_end(&self) -> &[usize] {
        &self.subtree_end
    }

    /// Number of velocity entries in the subtree of each joint, (njoints).
    pub fn nv_subtree(&self) -> &[usize] {
        &self.nv_subtree
    }

    /// Parent of each velocity index in the tree sparsity of the mass matrix, (nv).
    pub fn v_parent(&self) -> &[Option<usize>] {
        &self.v_parent
    }

    /// Where the URDF text defines each link and joint: built once, from the parse the model was
    /// loaded from.
    pub fn urdf_index(&self) -> &UrdfIndex {
        &self.urdf_index
    }

    /// Sets gravity `g_W` (m/s²), e.g. to zero for a test of the dynamics without it.
    pub fn set_gravity(&mut self, gravity: Vector3<f64>) {
        self.gravity = gravity;
    }
}

impl Model {
    /// Loads a model from URDF text. Warnings (e.g. a missing `<limit>`) come with the model.
    pub fn from_urdf_str(
        xml: &str,
        base: BaseKind,
    ) -> Result<(Model, Vec<ModelWarning>), ModelError> {
        let options = LoadOptions {
            base,
            ..LoadOptions::default()
        };
        Self::from_urdf_str_with(xml, &options)
    }

    /// Loads a model from URDF text with explicit options.
    pub fn from_urdf_str_with(
        xml: &str,
        options: &LoadOptions,
    ) -> Result<(Model, Vec<ModelWarning>), ModelError> {
        let description = urdf::parse(xml)?;
        build::build(&description, options)
    }

    /// Loads a model from a URDF file; errors name the file.
    pub fn from_urdf_file(
        path: impl AsRef<Path>,
        base: BaseKind,
    ) -> Result<(Model, Vec<ModelWarning>), ModelError> {
        let options = LoadOptions {
            base,
            ..LoadOptions::default()
        };
        Self::from_urdf_file_with(path, &options)
    }

    /// Loads a model from a URDF file with explicit options; errors name the file.
    pub fn from_urdf_file_with(
        path: impl AsRef<Path>,
        options: &LoadOptions,
    ) -> Result<(Model, Vec<ModelWarning>), ModelError> {
        let path = path.as_ref();
        let shown = path.display().to_string();
        let xml = std::fs::read_to_string(path).map_err(|e| ModelError::Io {
            path: shown.clone(),
            message: e.to_string(),
        })?;
        let (model, warnings) =
            Self::from_urdf_str_with(&xml, options).map_err(|e| e.in_file(&shown))?;
        let warnings = warnings.into_iter().map(|w| w.in_file(&shown)).collect();
        Ok((model, warnings))
    }

    /// How the root link is attached to the world: a free flyer when the root's joint (joint 1)
    /// is one (the `root_joint` added for [`BaseKind::FreeFlyer`], or the URDF's own `floating`
    /// root joint), fixed otherwise.
    pub fn base(&self) -> BaseKind {
        match self.free_flyer() {
            Some(_) => BaseKind::FreeFlyer,
            None => BaseKind::Fixed,
        }
    }

    /// The free-flyer root joint (joint 1) when [`Model::base`] is [`BaseKind::FreeFlyer`]: its
    /// `idx_q..idx_q + 7` and `idx_v..idx_v + 6` entries are the base's placement and velocity.
    pub fn free_flyer(&self) -> Option<&Joint> {
        self.joints
            .get(1)
            .filter(|joint| joint.kind == JointKind::FreeFlyer)
    }

    /// Number of joints, the universe included.
    pub fn njoints(&self) -> usize {
        self.joints.len()
    }

    /// The joint with this name.
    pub fn joint_id(&self, name: &str) -> Option<JointId> {
        self.joints.iter().position(|j| j.name == name).map(JointId)
    }

    /// The frame with this name; a link frame wins over a joint frame of the same name.
    pub fn frame_id(&self, name: &str) -> Option<FrameId> {
        let find = |kind: FrameKind| {
            self.frames
                .iter()
                .position(|f| f.kind == kind && f.name == name)
        };
        find(FrameKind::Body)
            .or_else(|| find(FrameKind::Joint))
            .or_else(|| find(FrameKind::FixedJoint))
            .or_else(|| find(FrameKind::Operational))
            .map(FrameId)
    }

    /// The frame of this id.
    pub fn frame(&self, id: FrameId) -> &Frame {
        &self.frames[id.0]
    }

    /// The joint of this id.
    pub fn joint(&self, id: JointId) -> &Joint {
        &self.joints[id.0]
    }

    /// Total mass in kg of the bodies moved by joints. Links welded to the world (the root link
    /// of a fixed-base model) are excluded, as in Pinocchio and as in the centre of mass.
    pub fn total_mass(&self) -> f64 {
        self.joints.iter().skip(1).map(|j| j.inertia.mass).sum()
    }

    /// Where the joint is defined in the URDF.
    pub fn joint_place(&self, id: JointId) -> &Place {
        &self.joint_places[id.0]
    }

    /// The neutral configuration: zero joint positions, identity base orientation, (nq).
    pub fn neutral(&self) -> DVector<f64> {
        let mut q = DVector::zeros(self.nq);
        for joint in &self.joints {
            if joint.kind == JointKind::FreeFlyer {
                q[joint.idx_q + 6] = 1.0;
            }
        }
        q
    }

    /// Names of the moving joints in model order (the order of q and v).
    pub fn joint_names(&self) -> impl Iterator<Item = &str> {
        self.joints.iter().skip(1).map(|j| j.name.as_str())
    }
}
