//! Lowering of the declarations: contacts, task features and gains, and limits, with their
//! checks against the model (a contact on a moving body, bounds within the URDF's limits).

use sot_lang::ast::{Binding, Comparison, Constraint, Expr, ExprKind, LimitItem};
use sot_lang::Span;
use sot_model::model::JointId;
use sot_schedule::contact::{ContactShape, ForceBounds};
use sot_schedule::{Axis, Contact, Feature, Gains, JointBounds, Limit, LimitKind};

use super::error::LowerError;
use super::values::Val;
use super::{Lowerer, TaskDecl};
use crate::check::builtin::{Builtin, JointFeature};
use crate::check::scope::DeclKind;
use crate::check::typed::Meaning;
use crate::check::types::TaskKind;

/// Standard gravity, m/s², for the default normal-force bound.
const GRAVITY: f64 = 9.81;

impl JointFeature {
    fn limit_word(self) -> &'static str {
        match self {
            JointFeature::Position => "position",
            JointFeature::Velocity => "velocity",
            JointFeature::Torque => "effort",
            JointFeature::TorqueRate => "torque rate",
        }
    }

    fn unit(self) -> &'static str {
        match self {
            JointFeature::Position => "rad",
            JointFeature::Velocity => "rad/s",
            JointFeature::Torque => "Nm",
            JointFeature::TorqueRate => "Nm/s",
        }
    }
}

fn positional(arguments: &[sot_lang::ast::Argument]) -> impl Iterator<Item = &Expr> {
    arguments
        .iter()
        .filter(|argument| argument.name.is_none())
        .map(|argument| &argument.value)
}

fn named<'a>(arguments: &'a [sot_lang::ast::Argument], key: &str) -> Option<&'a Expr> {
    arguments
        .iter()
        .find(|argument| argument.name.as_ref().is_some_and(|name| name.name == key))
        .map(|argument| &argument.value)
}

/// The axes of `com(axes: xz)`, in the order written.
fn com_axes(arguments: &[sot_lang::ast::Argument]) -> Vec<Axis> {
    let Some(Expr {
        kind: ExprKind::Path(path),
        ..
    }) = named(arguments, "axes")
    else {
        return vec![Axis::X, Axis::Y, Axis::Z];
    };
    path[0]
        .name
        .chars()
        .filter_map(|axis| match axis {
            'x' => Some(Axis::X),
            'y' => Some(Axis::Y),
            'z' => Some(Axis::Z),
            _ => None,
        })
        .collect()
}

impl<'p> Lowerer<'p, '_> {
    /// A property of a binding.
    fn property<'b>(binding: &'b Binding, key: &str) -> Option<&'b Expr> {
        binding
            .properties
            .iter()
            .find(|property| property.key.name == key)
            .map(|property| &property.value)
    }

    /// Resolves the frame of a task or distance: a model frame, or for a frame with an offset
    /// a derived frame that the runtime adds to its model, named after the piece's `frame`.
    pub(crate) fn task_frame(&mut self, expr: &Expr) -> Option<sot_model::model::FrameId> {
        let Val::Frame(id, offset) = self.eval(expr)? else {
            return None;
        };
        let identity =
            offset.translation.norm() == 0.0 && offset.rotation == nalgebra::Matrix3::identity();
        if identity {
            return Some(id);
        }
        let name = match &expr.kind {
            ExprKind::Path(path) if path.len() == 1 && self.frames.contains_key(&path[0].name) => {
                path[0].name.clone()
            }
            _ => format!("{}_offset", self.robot.input.model.frame(id).name),
        };
        Some(self.robot.derive_frame(&name, id, offset))
    }

    pub(super) fn contact(&mut self, binding: &Binding, order: usize) {
        let Some((shape, arguments)) = self.typed.builtin_call(&binding.value) else {
            return;
        };
        let Some(frame_expr) = positional(arguments).next() else {
            return;
        };
        // A frame with an offset (a heel point, a sole set back) becomes a derived frame, as a
        // task's frame does.
        let Some(frame) = self.task_frame(frame_expr) else {
            return;
        };
        if !self.robot.moves(frame) {
            let frame = self.frame_ref(frame).name;
            self.report(LowerError::StaticContact {
                name: binding.name.name.clone(),
                frame,
                span: binding.value.span,
            });
            return;
        }
        let shape = if shape == Builtin::Plane {
            let size = match Self::property(binding, "size").and_then(|size| self.eval(size)) {
                Some(Val::Vector(parts)) if parts.len() == 2 => {
                    let a = super::values::constant(&parts[0]).unwrap_or(0.0);
                    let b = super::values::constant(&parts[1]).unwrap_or(0.0);
                    [a, b]
                }
                _ => return,
            };
            ContactShape::Plane { size }
        } else {
            ContactShape::Point
        };
        let friction = Self::property(binding, "friction")
            .and_then(|friction| self.typed.constant(friction))
            .unwrap_or(0.0);
        let weight = self.robot.input.model.total_mass() * GRAVITY;
        let normal_force = match Self::property(binding, "normal_force").map(|f| &f.kind) {
            Some(ExprKind::Range(lo, hi)) => {
                let min = self.typed.constant(lo).unwrap_or(0.0);
                let max = self.typed.constant(hi).unwrap_or(0.0);
                if min < 0.0 {
                    self.report(LowerError::Unsupported {
                        what: "a negative normal force".to_string(),
                        span: lo.span,
                        help: "a contact can only push: start the range at `0 N` or above"
                            .to_string(),
                    });
                }
                ForceBounds { min, max }
            }
            _ => ForceBounds {
                min: 0.0,
                max: 2.0 * weight,
            },
        };
        let points = match shape {
            ContactShape::Plane { .. } => Self::property(binding, "points")
                .and_then(|points| self.typed.constant(points))
                .map_or(4, |points| points as u32),
            ContactShape::Point => 1,
        };
        let frame = self.frame_ref(frame);
        let contact = Contact {
            name: binding.name.name.clone(),
            frame,
            shape,
            friction,
            normal_force,
            points,
        };
        self.contacts.insert(
            binding.name.name.clone(),
            (contact, binding.name.span, order),
        );
    }

    /// Lowers a feature expression of a task kind, e.g. `com(axes: xy)`.
    pub(crate) fn feature(&mut self, expr: &Expr) -> Option<Feature> {
        let (function, arguments) = self.typed.builtin_call(expr)?;
        let first = positional(arguments).next();
        Some(match function {
            Builtin::Task(TaskKind::Com) => Feature::Com {
                axes: com_axes(arguments),
            },
            Builtin::Task(
                kind @ (TaskKind::Placement | TaskKind::Position | TaskKind::Orientation),
            ) => {
                let frame = self.task_frame(first?)?;
                let frame = self.frame_ref(frame);
                match kind {
                    TaskKind::Placement => Feature::Placement {
                        frame,
                        axes: vec![Axis::X, Axis::Y, Axis::Z, Axis::Rx, Axis::Ry, Axis::Rz],
                    },
                    TaskKind::Position => Feature::Position {
                        frame,
                        axes: vec![Axis::X, Axis::Y, Axis::Z],
                    },
                    _ => Feature::Orientation {
                        frame,
                        axes: vec![Axis::Rx, Axis::Ry, Axis::Rz],
                    },
                }
            }
            Builtin::Task(TaskKind::Posture) => {
                let Val::Joints(joints) = self.eval(first?)? else {
                    return None;
                };
                Feature::Posture {
                    joints: joints.into_iter().map(|id| self.joint_ref(id)).collect(),
                }
            }
            Builtin::Task(TaskKind::Gaze) => {
                let frame = self.task_frame(first?)?;
                Feature::Gaze {
                    frame: self.frame_ref(frame),
                    axis: [0.0, 0.0, 1.0],
                }
            }
            Builtin::Task(TaskKind::AngularMomentum) => Feature::AngularMomentum {
                axes: vec![Axis::X, Axis::Y, Axis::Z],
            },
            Builtin::Task(TaskKind::Force) => {
                let ExprKind::Path(path) = &first?.kind else {
                    return None;
                };
                Feature::ContactForce {
                    contact: path[0].name.clone(),
                }
            }
            Builtin::Distance => {
                let mut frames = positional(arguments);
                let a = self.task_frame(frames.next()?)?;
                let b = self.task_frame(frames.next()?)?;
                Feature::Distance {
                    a: self.frame_ref(a),
                    b: self.frame_ref(b),
                }
            }
            _ => return None,
        })
    }

    pub(super) fn task(&mut self, binding: &'p Binding, order: usize) {
        let feature = self.feature(&binding.value);
        let kp = Self::property(binding, "kp")
            .and_then(|kp| self.typed.constant(kp))
            .unwrap_or(1.0);
        let gains = match Self::property(binding, "kv").and_then(|kv| self.typed.constant(kv)) {
            Some(kv) => Gains { kp, kv },
            None => Gains::critically_damped(kp),
        };
        self.tasks.insert(
            binding.name.name.clone(),
            TaskDecl {
                binding,
                feature,
                gains,
                tolerance: self.typed.tolerance(&binding.name.name),
                order,
            },
        );
    }

    /// The joints of `joint_position(joints)` (all actuated joints when none are given).
    fn joint_feature(&mut self, expr: &Expr) -> Option<(JointFeature, Vec<JointId>, bool)> {
        let (function, arguments, explicit) = match &expr.kind {
            ExprKind::Path(_) => match self.typed.meaning(expr)? {
                Meaning::Builtin(function) => (function, &[][..], false),
                _ => return None,
            },
            _ => {
                let (function, arguments) = self.typed.builtin_call(expr)?;
                (function, arguments, true)
            }
        };
        let Builtin::Joint(kind) = function else {
            return None;
        };
        let joints = match positional(arguments).next() {
            Some(joints) => match self.eval(joints)? {
                Val::Joints(joints) => joints,
                _ => return None,
            },
            None => self.robot.actuated(),
        };
        let subset = explicit && positional(arguments).next().is_some();
        Some((kind, joints, subset))
    }

    pub(super) fn limit(&mut self, limit: &LimitItem, order: usize) {
        let name = limit.name.name.clone();
        let kind = match &limit.constraint {
            Constraint::WithinUrdf { feature, urdf_span } => {
                let Some((kind, joints, subset)) = self.joint_feature(feature) else {
                    return;
                };
                for joint in &joints {
                    let written = self.robot.written_limits(*joint);
                    let present = match kind {
                        JointFeature::Position => {
                            written.position
                                || matches!(
                                    self.robot.input.model.joint(*joint).kind,
                                    sot_model::model::JointKind::Continuous { .. }
                                )
                        }
                        JointFeature::Velocity => written.velocity,
                        JointFeature::Torque => written.effort,
                        // A URDF has no torque rate; the checks refuse `torque_rate within urdf`.
                        JointFeature::TorqueRate => false,
                    };
                    if !present {
                        let joint_name = self.robot.input.model.joint(*joint).name.clone();
                        let urdf = self.robot.site(
                            &joint_name,
                            format!("`{joint_name}` is defined in the URDF"),
                            "its `<limit>` goes in this element",
                        );
                        self.report(LowerError::MissingUrdfLimit {
                            what: kind.limit_word(),
                            span: *urdf_span,
                            urdf,
                            help: format!(
                                "add `<limit lower=\"...\" upper=\"...\" velocity=\"...\" effort=\"...\"/>` to joint `{joint_name}`, or give explicit bounds"
                            ),
                            joint: joint_name,
                        });
                    }
                }
                let joints = if subset {
                    joints.into_iter().map(|id| self.joint_ref(id)).collect()
                } else {
                    Vec::new()
                };
                joint_limit(kind, joints, JointBounds::Urdf)
            }
            Constraint::Within { feature, range } => {
                let ExprKind::Range(lo, hi) = &range.kind else {
                    // `torque_rate within 1500 Nm/s`: `-r .. r` (the checks allow a magnitude
                    // for torque rates only).
                    let Some(rate) = self.typed.constant(range) else {
                        return;
                    };
                    let Some((JointFeature::TorqueRate, joints, _)) = self.joint_feature(feature)
                    else {
                        return;
                    };
                    let lower = vec![-rate; joints.len()];
                    let upper = vec![rate; joints.len()];
                    let joints = joints.into_iter().map(|id| self.joint_ref(id)).collect();
                    let kind = joint_limit(
                        JointFeature::TorqueRate,
                        joints,
                        JointBounds::Explicit { lower, upper },
                    );
                    self.limits
                        .insert(name.clone(), (Limit { name, kind }, order));
                    return;
                };
                let Some(kind) = self.bounded(feature, Some(lo), Some(hi)) else {
                    return;
                };
                kind
            }
            Constraint::Compare { first, rest } => {
                let (lower, feature, upper) = match rest.as_slice() {
                    [(op, second)] => {
                        let first_is_feature = self.is_feature(first);
                        let (feature, bound, op) = if first_is_feature {
                            (first, second, *op)
                        } else {
                            let flipped = match op {
                                Comparison::AtMost => Comparison::AtLeast,
                                Comparison::AtLeast => Comparison::AtMost,
                            };
                            (second, first, flipped)
                        };
                        match op {
                            Comparison::AtLeast => (Some(bound), feature, None),
                            Comparison::AtMost => (None, feature, Some(bound)),
                        }
                    }
                    [(op, middle), (_, last)] => match op {
                        Comparison::AtMost => (Some(first), middle, Some(last)),
                        Comparison::AtLeast => (Some(last), middle, Some(first)),
                    },
                    _ => return,
                };
                let Some(kind) = self.bounded(feature, lower, upper) else {
                    return;
                };
                kind
            }
        };
        self.limits
            .insert(name.clone(), (Limit { name, kind }, order));
    }

    fn is_feature(&self, expr: &Expr) -> bool {
        match &expr.kind {
            ExprKind::Path(_) => matches!(
                self.typed.meaning(expr),
                Some(Meaning::Builtin(Builtin::Joint(_)) | Meaning::Decl(DeclKind::Task(_)))
            ),
            ExprKind::Call(..) => self.typed.builtin_call(expr).is_some_and(|(function, _)| {
                matches!(function, Builtin::Joint(_) | Builtin::Distance)
            }),
            ExprKind::Paren(inner) => self.is_feature(inner),
            _ => false,
        }
    }

    /// A limit with explicit bounds on a feature.
    fn bounded(
        &mut self,
        feature: &Expr,
        lower: Option<&Expr>,
        upper: Option<&Expr>,
    ) -> Option<LimitKind> {
        let lower_value = match lower {
            Some(expr) => Some((self.typed.constant(expr)?, expr.span)),
            None => None,
        };
        let upper_value = match upper {
            Some(expr) => Some((self.typed.constant(expr)?, expr.span)),
            None => None,
        };
        if let Some((kind, joints, _)) = self.joint_feature(feature) {
            let mut reported_lower = false;
            let mut reported_upper = false;
            let mut lowers = Vec::with_capacity(joints.len());
            let mut uppers = Vec::with_capacity(joints.len());
            for joint in &joints {
                let (urdf_lower, urdf_upper) = match kind {
                    JointFeature::Position => self.robot.position_limits(*joint),
                    JointFeature::Velocity => {
                        let v = self.robot.rate_limits(*joint).0;
                        (-v, v)
                    }
                    JointFeature::Torque => {
                        let e = self.robot.rate_limits(*joint).1;
                        (-e, e)
                    }
                    JointFeature::TorqueRate => (f64::NEG_INFINITY, f64::INFINITY),
                };
                let lo = lower_value.map_or(urdf_lower, |(value, _)| value);
                let hi = upper_value.map_or(urdf_upper, |(value, _)| value);
                // One error per bound: the first joint whose limit it exceeds.
                for (value, span, outside, reported) in [
                    (
                        lo,
                        lower_value.map(|v| v.1),
                        lo < urdf_lower,
                        &mut reported_lower,
                    ),
                    (
                        hi,
                        upper_value.map(|v| v.1),
                        hi > urdf_upper,
                        &mut reported_upper,
                    ),
                ] {
                    if let (true, Some(span), false) = (outside, span, *reported) {
                        *reported = true;
                        self.report_outside(*joint, kind, value, span, urdf_lower, urdf_upper);
                    }
                }
                lowers.push(lo.max(urdf_lower));
                uppers.push(hi.min(urdf_upper));
            }
            let joints = joints.into_iter().map(|id| self.joint_ref(id)).collect();
            return Some(joint_limit(
                kind,
                joints,
                JointBounds::Explicit {
                    lower: lowers,
                    upper: uppers,
                },
            ));
        }
        let feature = match &feature.kind {
            ExprKind::Path(path) => {
                let task = self.tasks.get(&path[0].name)?;
                task.feature.clone()?
            }
            _ => self.feature(feature)?,
        };
        let dimension = feature.dim(&[]).unwrap_or(1);
        Some(LimitKind::Feature {
            feature,
            lower: vec![lower_value.map(|v| v.0); dimension],
            upper: vec![upper_value.map(|v| v.0); dimension],
        })
    }

    fn report_outside(
        &mut self,
        joint: JointId,
        kind: JointFeature,
        value: f64,
        span: Span,
        lower: f64,
        upper: f64,
    ) {
        let name = self.robot.input.model.joint(joint).name.clone();
        let urdf = self.robot.site(
            &name,
            format!("`{name}` and its limits are defined in the URDF"),
            "defined here",
        );
        let unit = kind.unit();
        self.report(LowerError::BoundOutsideUrdf {
            urdf,
            value: format!("{value} {unit}"),
            lower: format!("{lower} {unit}"),
            upper: format!("{upper} {unit}"),
            help: "keep the bound within the URDF's limit, or use `within urdf`".to_string(),
            joint: name,
            span,
        });
    }
}

fn joint_limit(
    kind: JointFeature,
    joints: Vec<sot_schedule::JointRef>,
    bounds: JointBounds,
) -> LimitKind {
    match kind {
        JointFeature::Position => LimitKind::JointPosition { joints, bounds },
        JointFeature::Velocity => LimitKind::JointVelocity { joints, bounds },
        JointFeature::Torque => LimitKind::JointTorque { joints, bounds },
        JointFeature::TorqueRate => LimitKind::JointTorqueRate { joints, bounds },
    }
}
