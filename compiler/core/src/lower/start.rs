//! The robot's start posture: the SRDF `group_state` that `start:` names, or the joints and
//! angles that `start: joints(l_knee: 40 deg, ...)` gives (for a robot that ships no SRDF),
//! checked against the URDF (every joint moves, every value within its limits) and written to
//! the schedule's `robot.start`. It is also the posture at which the compiler evaluates frames.

use std::collections::BTreeMap;

use sot_lang::ast::{Argument, ExprKind, ItemKind, Property, RobotItem};
use sot_lang::suggest::did_you_mean;
use sot_lang::Span;
use sot_model::model::{JointId, JointKind};
use sot_schedule::JointValue;

use super::error::LowerError;
use super::srdf::{GroupState, Srdf};
use super::Lowerer;
use crate::check::items::start_joints;

/// A string property of the robot: its text and the span of the value.
fn string_property<'p>(robot: &'p RobotItem, key: &str) -> Option<(&'p str, Span)> {
    robot
        .properties
        .iter()
        .find(|property: &&Property| property.key.name == key)
        .and_then(|property| match &property.value.kind {
            ExprKind::String(text) => Some((text.as_str(), property.value.span)),
            _ => None,
        })
}

/// The SRDF path that a piece's robot names with `srdf:`, if any.
pub(crate) fn srdf_named(robot: &RobotItem) -> Option<String> {
    string_property(robot, "srdf").map(|(path, _)| path.to_string())
}

impl Lowerer<'_, '_> {
    /// Reads the start posture, sets it as the nominal configuration and returns it, sorted by
    /// joint index; empty without `start:` or after an error (which is reported).
    pub(crate) fn start_posture(&mut self) -> Vec<JointValue> {
        let piece = self.piece;
        let Some(robot) = piece.items.iter().find_map(|item| match &item.kind {
            ItemKind::Robot(robot) => Some(robot),
            _ => None,
        }) else {
            return Vec::new();
        };
        if let Some(arguments) = robot
            .properties
            .iter()
            .find(|property| property.key.name == "start")
            .and_then(|property| start_joints(&property.value))
        {
            return self.language_posture(arguments);
        }
        let start = string_property(robot, "start");
        let Some((path, path_span)) = string_property(robot, "srdf") else {
            if let Some((_, span)) = start {
                self.report(LowerError::StartWithoutSrdf { span });
            }
            return Vec::new();
        };
        let Some(srdf) = self.read_srdf(path, path_span) else {
            return Vec::new();
        };
        let Some((state_name, span)) = start else {
            return Vec::new();
        };
        let Some(state) = srdf.state(state_name) else {
            let names: Vec<&str> = srdf.states.iter().map(|s| s.name.as_str()).collect();
            let help = match did_you_mean(state_name, names.iter().copied()) {
                Some(best) => format!(
                    "did you mean `{best}`? note: `{best}` is defined at {path}:{}",
                    srdf.state(best).map_or(0, |s| s.line)
                ),
                None if names.is_empty() => format!(
                    "{path} defines no `<group_state>`; add `<group_state name=\"{state_name}\" group=\"...\">` with the joints' values"
                ),
                None => format!(
                    "name one of the states of {path}: {}",
                    names
                        .iter()
                        .map(|name| format!("`{name}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            };
            self.report(LowerError::UnknownState {
                file: path.to_string(),
                state: state_name.to_string(),
                span,
                help,
            });
            return Vec::new();
        };
        self.state_posture(path, &srdf, state, span)
    }

    /// The posture of `start: joints(...)`, checked against the URDF, set as the nominal
    /// posture.
    fn language_posture(&mut self, arguments: &[Argument]) -> Vec<JointValue> {
        let mut posture: BTreeMap<usize, (JointId, f64)> = BTreeMap::new();
        let mut seen: Vec<(JointId, Span)> = Vec::new();
        let mut failed = false;
        for argument in arguments {
            let Some(name) = &argument.name else {
                failed = true;
                continue;
            };
            let Some(id) = self.resolve_joint(&name.name, name.span) else {
                failed = true;
                continue;
            };
            if let Some((_, first)) = seen.iter().find(|(other, _)| *other == id) {
                self.report(LowerError::StartJointTwice {
                    joint: name.name.clone(),
                    span: name.span,
                    first: *first,
                });
                failed = true;
                continue;
            }
            seen.push((id, name.span));
            let Some(value) = self.typed.constant(&argument.value) else {
                failed = true;
                continue;
            };
            let (lower, upper) = self.robot.position_limits(id);
            if value < lower || value > upper {
                let prismatic = matches!(
                    self.robot.input.model.joint(id).kind,
                    sot_model::model::JointKind::Prismatic { .. }
                );
                let unit = if prismatic { "m" } else { "rad" };
                self.report(LowerError::StartOutsideLimits {
                    joint: name.name.clone(),
                    value: format!("{value:.4} {unit}"),
                    span: argument.value.span,
                    lower: format!("{lower}"),
                    upper: format!("{upper}"),
                    help: format!(
                        "choose a value within the limit at {}",
                        self.robot.place_of(&name.name)
                    ),
                });
                failed = true;
                continue;
            }
            posture.insert(id.0, (id, value));
        }
        if failed {
            return Vec::new();
        }
        self.set_posture(posture)
    }

    /// Sets `posture` as the nominal posture and returns it for the schedule.
    fn set_posture(&mut self, posture: BTreeMap<usize, (JointId, f64)>) -> Vec<JointValue> {
        let joints: Vec<(JointId, f64)> = posture.into_values().collect();
        self.robot.set_start(&joints);
        joints
            .into_iter()
            .map(|(id, value)| JointValue {
                joint: self.joint_ref(id),
                value,
            })
            .collect()
    }

    /// Whether `name` in a state of `srdf` is the free-flyer base: a `floating` virtual joint
    /// of the SRDF, or the model's own free-flyer joint (`root_joint`).
    fn is_base(&self, srdf: &Srdf, name: &str) -> bool {
        let model = self.robot.input.model;
        srdf.floating.iter().any(|base| base == name)
            || model
                .joint_id(name)
                .is_some_and(|id| id.0 > 0 && model.joint(id).kind == JointKind::FreeFlyer)
    }

    /// Reads and parses the SRDF, reporting why it cannot be used.
    fn read_srdf(&mut self, path: &str, span: Span) -> Option<Srdf> {
        let bytes = match self.files.get(path).map(|file| &file.bytes) {
            Some(Ok(bytes)) => bytes,
            Some(Err(reason)) => {
                self.report(LowerError::MissingSrdf {
                    file: path.to_string(),
                    span,
                    help: format!("{reason}; the path in `srdf: \"...\"` is relative to the piece"),
                });
                return None;
            }
            None => {
                self.report(LowerError::MissingSrdf {
                    file: path.to_string(),
                    span,
                    help: "the file was not loaded; the path in `srdf: \"...\"` is relative to the piece".to_string(),
                });
                return None;
            }
        };
        let parsed = match std::str::from_utf8(bytes) {
            Ok(text) => Srdf::parse(text),
            Err(error) => {
                let line = 1 + bytes[..error.valid_up_to()]
                    .iter()
                    .filter(|b| **b == b'\n')
                    .count();
                Err(super::srdf::SrdfError {
                    line: line as u32,
                    reason: "it is not UTF-8 text".to_string(),
                    help: "save the SRDF as UTF-8".to_string(),
                })
            }
        };
        match parsed {
            Ok(srdf) => Some(srdf),
            Err(error) => {
                self.report(LowerError::MalformedSrdf {
                    file: path.to_string(),
                    line: error.line,
                    reason: error.reason,
                    span,
                    help: error.help,
                });
                None
            }
        }
    }

    /// The joints of `state`, checked against the URDF, set as the nominal posture.
    fn state_posture(
        &mut self,
        path: &str,
        srdf: &Srdf,
        state: &GroupState,
        span: Span,
    ) -> Vec<JointValue> {
        let mut posture: BTreeMap<usize, (JointId, f64)> = BTreeMap::new();
        let mut failed = false;
        for joint in &state.joints {
            if self.is_base(srdf, &joint.name) {
                // The base pose a state gives (`x y z qx qy qz qw`, as Pinocchio reads it) is
                // ignored: the start stance places the base on the first contacts' soles.
                if joint.values.len() != 7 {
                    self.report(LowerError::MalformedSrdf {
                        file: path.to_string(),
                        line: joint.line,
                        reason: format!(
                            "`{}` is the floating base, but the state gives it {} values",
                            joint.name,
                            joint.values.len()
                        ),
                        span,
                        help: format!(
                            "give the base pose as 7 values `x y z qx qy qz qw`, e.g. `<joint name=\"{}\" value=\"0 0 1 0 0 0 1\"/>`, or remove it",
                            joint.name
                        ),
                    });
                    failed = true;
                }
                continue;
            }
            if self.robot.input.model.joint_id(&joint.name).is_none()
                && self.robot.index.joints.contains_key(&joint.name)
            {
                // A joint the URDF has as `fixed` (Talos's reduced model fixes the wrists the
                // SRDF's `half_sitting` lists): skipped, as Pinocchio skips it.
                continue;
            }
            let id = match self.robot.joint(&joint.name) {
                Ok(id) => id,
                Err(unknown) => {
                    let help = unknown.help;
                    self.report(LowerError::UnknownStateJoint {
                        state: state.name.clone(),
                        joint: joint.name.clone(),
                        span,
                        help: format!("the SRDF names it at {path}:{}; {help}", joint.line),
                    });
                    failed = true;
                    continue;
                }
            };
            let [value] = joint.values[..] else {
                self.report(LowerError::MalformedSrdf {
                    file: path.to_string(),
                    line: joint.line,
                    reason: format!(
                        "joint `{}` moves along one axis, but the state gives it {} values",
                        joint.name,
                        joint.values.len()
                    ),
                    span,
                    help: format!(
                        "give one position, e.g. `<joint name=\"{}\" value=\"0.0\"/>`",
                        joint.name
                    ),
                });
                failed = true;
                continue;
            };
            let (lower, upper) = self.robot.position_limits(id);
            if value < lower || value > upper {
                self.report(LowerError::StateOutsideLimits {
                    state: state.name.clone(),
                    joint: joint.name.clone(),
                    value: format!("{value}"),
                    span,
                    lower: format!("{lower}"),
                    upper: format!("{upper}"),
                    help: format!(
                        "change the value at {path}:{}, within the limit at {}",
                        joint.line,
                        self.robot.place_of(&joint.name)
                    ),
                });
                failed = true;
                continue;
            }
            posture.insert(id.0, (id, value));
        }
        if failed {
            return Vec::new();
        }
        self.set_posture(posture)
    }
}
