//! The robot a piece is checked against: the loaded model, an index of its URDF text (where
//! each link and joint is defined, and which limits the XML really gives), name resolution with
//! "did you mean", and the nominal configuration used to evaluate frames at compile time.

use std::sync::Arc;

use nalgebra::{DVector, Vector3};
use sot_lang::suggest::did_you_mean;
use sot_model::dynamics::{self, level_base_with, Data};
use sot_model::model::{BaseKind, FrameId, JointId, JointKind, Model};
use sot_model::spatial::Se3;

use super::urdf_site::{UrdfSite, UrdfSource};

/// The robot as the compiler core receives it: the CLI reads the files and loads the model.
#[derive(Clone, Copy, Debug)]
pub struct RobotInput<'a> {
    /// The URDF text.
    pub urdf_text: &'a str,
    /// The URDF path as the schedule names it (relative to the schedule file).
    pub schedule_path: &'a str,
    /// The URDF path as messages name it.
    pub display_path: &'a str,
    /// The model loaded from the text, with the piece's base kind.
    pub model: &'a Model,
}

pub use sot_model::model::{UrdfIndex, WrittenLimits};

/// The robot during lowering: the model, its URDF index and its nominal frame placements. The
/// nominal configuration is the start posture (the SRDF state `start:` names, or neutral) with
/// the soles of the first contacts on the ground: the stance the runtime starts in.
pub struct Robot<'a> {
    /// The input.
    pub input: RobotInput<'a>,
    /// The URDF index, the model's own (`Model::urdf_index`).
    pub index: &'a UrdfIndex,
    /// Kinematic data at the nominal configuration.
    data: Data,
    /// The nominal configuration, (nq).
    pub q_nominal: DVector<f64>,
    /// The URDF text under its display path, for the URDF snippets of diagnostics.
    source: UrdfSource,
    /// Frames with an offset used as task or distance frames: `(name, parent, X_PF)`, with
    /// the ids after the model's frames, in order.
    pub derived: Vec<(String, FrameId, Se3)>,
}

/// A name the robot does not have: the help of the error, and where the URDF defines the
/// closest name, if there is one.
#[derive(Debug)]
pub struct Unknown {
    /// What to change.
    pub help: String,
    /// The definition of the suggested name.
    pub urdf: Option<UrdfSite>,
}

impl<'a> Robot<'a> {
    /// Prepares the robot; the nominal configuration is the neutral one until
    /// [`Robot::stand_on`] places it.
    pub fn new(input: RobotInput<'a>) -> Robot<'a> {
        let model = input.model;
        let mut robot = Robot {
            index: input.model.urdf_index(),
            data: Data::new(model),
            q_nominal: model.neutral(),
            source: Arc::new(miette::NamedSource::new(
                input.display_path,
                input.urdf_text.to_string(),
            )),
            derived: Vec::new(),
            input,
        };
        robot.update();
        robot
    }

    fn update(&mut self) {
        let model = self.input.model;
        dynamics::forward_kinematics_positions(model, &mut self.data, &self.q_nominal);
        dynamics::update_frame_placements(model, &mut self.data);
    }

    /// Sets the start posture: each joint at its value (rad or m), the others neutral. Call it
    /// before [`Robot::stand_on`], which places the base for this posture.
    pub fn set_start(&mut self, joints: &[(JointId, f64)]) {
        let model = self.input.model;
        for (joint, value) in joints {
            self.q_nominal[model.joint(*joint).idx_q] = *value;
        }
        self.update();
    }

    /// Levels a free-flyer base on the plane contacts `flat` and lowers it so that the lowest
    /// of `frames` is at height zero: the nominal stance, with the soles of the first contacts
    /// on the ground, as the runtime's `stance` places it.
    #[allow(non_snake_case)]
    pub fn stand_on(&mut self, frames: &[FrameId], flat: &[FrameId]) {
        if self.input.model.base() != BaseKind::FreeFlyer || frames.is_empty() {
            return;
        }
        let model = self.input.model;
        let derived = &self.derived;
        let first = model.frames().len();
        level_base_with(model, &mut self.data, &mut self.q_nominal, &|data| {
            flat.iter()
                .map(|&frame| {
                    let X_WF = match frame.0.checked_sub(first).and_then(|k| derived.get(k)) {
                        Some((_, parent, X_PF)) => {
                            dynamics::frame_placement(model, data, *parent).compose(X_PF)
                        }
                        None => dynamics::frame_placement(model, data, frame),
                    };
                    X_WF.rotation.column(2).into_owned()
                })
                .collect()
        });
        self.update();
        let lowest = frames
            .iter()
            .map(|&frame| self.placement(frame).translation.z)
            .fold(f64::INFINITY, f64::min);
        let idx = self.input.model.joints()[1].idx_q;
        self.q_nominal[idx + 2] -= lowest;
        self.update();
    }

    /// `X_WF` of a frame (of the model, or derived) at the nominal configuration.
    pub fn placement(&self, frame: FrameId) -> Se3 {
        match self.derived_frame(frame) {
            Some((_, parent, offset)) => self.data.oMf[parent.0].compose(offset),
            None => self.data.oMf[frame.0],
        }
    }

    /// `X_WJ` of a joint at the nominal configuration.
    pub fn joint_placement(&self, joint: JointId) -> Se3 {
        self.data.oMi[joint.0]
    }

    /// The derived frame of this id, if it is one.
    pub fn derived_frame(&self, frame: FrameId) -> Option<&(String, FrameId, Se3)> {
        let first = self.input.model.frames().len();
        frame.0.checked_sub(first).and_then(|k| self.derived.get(k))
    }

    /// The id of the derived frame `parent · X_PF`, added under `name` (made unique) unless an
    /// equal one exists.
    #[allow(non_snake_case)]
    pub fn derive_frame(&mut self, name: &str, parent: FrameId, X_PF: Se3) -> FrameId {
        let first = self.input.model.frames().len();
        if let Some(k) = self.derived.iter().position(|(_, p, offset)| {
            *p == parent
                && offset.translation == X_PF.translation
                && offset.rotation == X_PF.rotation
        }) {
            return FrameId(first + k);
        }
        let taken = |candidate: &str, derived: &[(String, FrameId, Se3)]| {
            self.input.model.frame_id(candidate).is_some()
                || derived.iter().any(|(other, _, _)| other == candidate)
        };
        let mut unique = name.to_string();
        let mut suffix = 2;
        while taken(&unique, &self.derived) {
            unique = format!("{name}_{suffix}");
            suffix += 1;
        }
        self.derived.push((unique, parent, X_PF));
        FrameId(first + self.derived.len() - 1)
    }

    /// The centre of mass at the nominal configuration, m in W.
    pub fn com(&mut self) -> Vector3<f64> {
        let model = self.input.model;
        *dynamics::com(model, &mut self.data, &self.q_nominal)
    }

    /// Resolves a link or frame name, or gives the help of the error.
    pub fn frame(&self, name: &str) -> Result<FrameId, Unknown> {
        let model = self.input.model;
        if let Some(id) = model.frame_id(name) {
            return Ok(id);
        }
        let names = model
            .frames()
            .iter()
            .skip(1)
            .map(|frame| frame.name.as_str());
        Err(match did_you_mean(name, names) {
            Some(best) => Unknown {
                help: format!("did you mean `{best}`?"),
                urdf: self.defined(best),
            },
            None => Unknown {
                help: format!(
                "name a `<link>` or a fixed joint's frame of {}; `sotc model info {}` lists them",
                self.input.display_path, self.input.display_path
            ),
                urdf: None,
            },
        })
    }

    /// Resolves a moving joint's name, or gives the help of the error.
    pub fn joint(&self, name: &str) -> Result<JointId, Unknown> {
        let model = self.input.model;
        match model.joint_id(name) {
            Some(id)
                if id.0 > 0
                    && model.joint(id).nv > 0
                    && model.joint(id).kind != JointKind::FreeFlyer =>
            {
                return Ok(id)
            }
            Some(_) => {
                return Err(Unknown {
                    help: format!(
                "`{name}` is not an actuated joint; name a revolute, continuous or prismatic joint"
            ),
                    urdf: self.site(
                        name,
                        format!("`{name}` is defined in the URDF"),
                        "not a moving joint",
                    ),
                })
            }
            None => {}
        }
        Err(match did_you_mean(name, self.actuated_names()) {
            Some(best) => Unknown {
                help: format!("did you mean `{best}`?"),
                urdf: self.defined(best),
            },
            None => Unknown {
                help: format!(
                    "name a moving `<joint>` of {}; `sotc model info {}` lists them",
                    self.input.display_path, self.input.display_path
                ),
                urdf: None,
            },
        })
    }

    /// The actuated joints (not the free-flyer root) in model order.
    pub fn actuated(&self) -> Vec<JointId> {
        let model = self.input.model;
        (1..model.njoints())
            .map(JointId)
            .filter(|id| model.joint(*id).nv > 0 && model.joint(*id).kind != JointKind::FreeFlyer)
            .collect()
    }

    fn actuated_names(&self) -> impl Iterator<Item = &str> {
        let model = self.input.model;
        model
            .joints()
            .iter()
            .skip(1)
            .filter(|joint| joint.nv > 0 && joint.kind != JointKind::FreeFlyer)
            .map(|joint| joint.name.as_str())
    }

    /// Where the URDF defines a link, a joint or a fixed joint's frame (`<name>_joint`): the
    /// `name` value of its element, with a heading and a label for the diagnostic.
    pub fn site(&self, name: &str, message: String, label: &str) -> Option<UrdfSite> {
        let (start, end) = self.index.name_range(name)?;
        (end > start).then(|| UrdfSite::new(self.source.clone(), start, end, message, label))
    }

    /// `file:line` of a link or joint, for help texts that point into the URDF.
    pub fn place_of(&self, name: &str) -> String {
        match self.index.line(name) {
            Some(line) => format!("{}:{line}", self.input.display_path),
            None => self.input.display_path.to_string(),
        }
    }

    /// The site of the definition of `name`, for a "did you mean" suggestion.
    pub fn defined(&self, name: &str) -> Option<UrdfSite> {
        self.site(
            name,
            format!("`{name}` is defined in the URDF"),
            "defined here",
        )
    }

    /// The limits the URDF writes for a joint.
    pub fn written_limits(&self, joint: JointId) -> WrittenLimits {
        let name = &self.input.model.joint(joint).name;
        self.index
            .joints
            .get(name)
            .map_or(WrittenLimits::default(), |(_, written)| *written)
    }

    /// `(lower, upper)` position limits of a one-DoF joint, rad or m.
    pub fn position_limits(&self, joint: JointId) -> (f64, f64) {
        let model = self.input.model;
        let idx = model.joint(joint).idx_q;
        (
            model.lower_position_limit()[idx],
            model.upper_position_limit()[idx],
        )
    }

    /// The velocity and effort limits of a one-DoF joint.
    pub fn rate_limits(&self, joint: JointId) -> (f64, f64) {
        let model = self.input.model;
        let idx = model.joint(joint).idx_v;
        (model.velocity_limit()[idx], model.effort_limit()[idx])
    }

    /// Whether a frame moves (is not welded to the world).
    pub fn moves(&self, frame: FrameId) -> bool {
        let frame = self
            .derived_frame(frame)
            .map_or(frame, |(_, parent, _)| *parent);
        self.input.model.frame(frame).joint.0 != 0
    }
}
