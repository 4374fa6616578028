//! Lowering of task references to schedule generators: `initial`, constants, time expressions,
//! keyframe splines and trajectory files, with their checks (dimensions, posture angles within
//! the URDF's range, trajectory columns and coverage).
//!
//! A reference is first evaluated in the full space of its feature (3 for a point, 6 for a pose
//! as `[x y z rx ry rz]`, one angle per joint for a posture), then the task's axes are selected.
//! `initial` alone, and as a spline key, is resolved by the runtime when the reference takes
//! effect, and so are the anchor forms of [`super::anchor`] (`initial + offset`, frame targets,
//! `above(...)`). `initial` deeper inside an expression has no schedule form; the compiler
//! resolves it at the nominal stance (see `docs/language.md`).

use nalgebra::{Matrix3, Vector3};
use sot_lang::ast::{BinaryOp, Expr, ExprKind};
use sot_model::spatial::{log3, Se3};
use sot_schedule::reference::InitialMarker;
use sot_schedule::sampled::SampledTable;
use sot_schedule::{AnchoredKnot, Feature, Generator, Interpolation, Knot, KnotValue, TimeExpr};

use super::anchor::Form;
use super::error::LowerError;
use super::values::{add, constant, number, Val};
use super::Lowerer;
use crate::check::builtin::Builtin;
use crate::check::typed::{Meaning, Typed};

/// A reference value in the feature's full space.
type Components = Vec<TimeExpr>;

/// The indices of the selected axes in the full space of a feature.
fn selection(feature: &Feature) -> Option<Vec<usize>> {
    let axes = feature.axes()?;
    let rotation_only = matches!(feature, Feature::Orientation { .. });
    Some(
        axes.iter()
            .map(|axis| axis.pose_index())
            .map(|index| if rotation_only { index - 3 } else { index })
            .collect(),
    )
}

/// `[p, log(R)]` of a placement.
fn pose(placement: &Se3) -> Vec<f64> {
    let p = placement.translation;
    let r = log3(&placement.rotation);
    vec![p.x, p.y, p.z, r.x, r.y, r.z]
}

fn constants(values: &[f64]) -> Components {
    values.iter().map(|value| number(*value)).collect()
}

/// How a feature's full space is shaped.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Space {
    Point,
    Pose,
    Rotation,
    Joints(usize),
    Wrench(usize),
}

impl Lowerer<'_, '_> {
    /// Reports a trajectory (`path`, last sample at `last` s) that ends before the local time
    /// `span` it is used for (E0507), at `at`.
    pub(super) fn check_coverage(&mut self, path: &str, last: f64, span: f64, at: sot_lang::Span) {
        if last + 1e-9 < span && span.is_finite() {
            self.report(LowerError::TrajectoryTooShort {
                file: path.to_string(),
                last: format!("{last} s"),
                needed: format!("{span} s"),
                span: at,
            });
        }
    }

    fn space(&self, feature: &Feature) -> Space {
        match feature {
            Feature::Com { .. } | Feature::Position { .. } | Feature::Gaze { .. } => Space::Point,
            Feature::AngularMomentum { .. } => Space::Wrench(3),
            Feature::Placement { .. } => Space::Pose,
            Feature::Orientation { .. } => Space::Rotation,
            Feature::Posture { joints } => Space::Joints(joints.len()),
            Feature::ContactForce { contact } => Space::Wrench(
                self.contacts
                    .get(contact)
                    .map_or(6, |(c, _, _)| c.shape.wrench_dim()),
            ),
            Feature::Distance { .. } => Space::Wrench(1),
        }
    }

    /// The feature's value at the nominal configuration, in its full space.
    fn nominal(&mut self, feature: &Feature) -> Vec<f64> {
        match feature {
            Feature::Com { .. } => {
                let c = self.robot.com();
                vec![c.x, c.y, c.z]
            }
            Feature::Position { frame, .. } | Feature::Gaze { frame, .. } => {
                let p = self
                    .robot
                    .placement(sot_model::model::FrameId(frame.index as usize))
                    .translation;
                vec![p.x, p.y, p.z]
            }
            Feature::Placement { frame, .. } => pose(
                &self
                    .robot
                    .placement(sot_model::model::FrameId(frame.index as usize)),
            ),
            Feature::Orientation { frame, .. } => pose(
                &self
                    .robot
                    .placement(sot_model::model::FrameId(frame.index as usize)),
            )[3..]
                .to_vec(),
            Feature::Posture { joints } => joints
                .iter()
                .map(|joint| {
                    let idx = self.robot.input.model.joints()[joint.index as usize].idx_q;
                    self.robot.q_nominal[idx]
                })
                .collect(),
            other => vec![0.0; self.space_len(other)],
        }
    }

    /// The size of the full space of a feature.
    pub(super) fn feature_len(&self, feature: &Feature) -> usize {
        self.space_len(feature)
    }

    /// The feature's value at the nominal configuration, as constant components.
    pub(super) fn nominal_components(&mut self, feature: &Feature) -> Components {
        constants(&self.nominal(feature))
    }

    /// Evaluates a reference in the feature's full space (for `task.ref`).
    pub(super) fn reference_components(
        &mut self,
        feature: &Feature,
        expr: &Expr,
    ) -> Option<Components> {
        self.reference_value(feature, expr)
    }

    fn space_len(&self, feature: &Feature) -> usize {
        match self.space(feature) {
            Space::Point | Space::Rotation => 3,
            Space::Pose => 6,
            Space::Joints(n) | Space::Wrench(n) => n,
        }
    }

    /// The default reference of a task without `ref`: `initial` for motion, zero otherwise.
    pub(crate) fn default_generator(&self, feature: &Feature) -> Generator {
        match feature {
            Feature::AngularMomentum { axes } => Generator::Constant {
                value: vec![0.0; axes.len()],
            },
            Feature::ContactForce { .. } => Generator::Constant {
                value: vec![0.0; self.space_len(feature)],
            },
            _ => Generator::Initial,
        }
    }

    /// Lowers the reference `expr` of a task with `feature`, used over local times `[0, span]`.
    /// A reference that cannot be lowered is always reported, never silently dropped.
    pub(crate) fn generator(
        &mut self,
        feature: &Feature,
        expr: &Expr,
        span: f64,
    ) -> Option<Generator> {
        let before = self.problems.len();
        let generator = self.generator_inner(feature, expr, span);
        if generator.is_none() && self.problems.len() == before && !self.in_reported_cycle(expr) {
            self.report(LowerError::Unsupported {
                what: format!("this reference of a `{}` task", feature.kind_name()),
                span: expr.span,
                help: "use `initial`, a constant, a time expression, a spline, `track(...)`, `mocap(...)` or another task's `ref`".to_string(),
            });
        }
        generator
    }

    fn generator_inner(&mut self, feature: &Feature, expr: &Expr, span: f64) -> Option<Generator> {
        match &expr.kind {
            ExprKind::Initial => return Some(Generator::Initial),
            ExprKind::Paren(inner) => return self.generator_inner(feature, inner, span),
            ExprKind::Spline {
                interpolation,
                keys,
            } => {
                let interpolation = match interpolation.as_ref().map(|i| i.name.as_str()) {
                    None | Some("cubic") => Interpolation::Cubic,
                    Some("linear") => Interpolation::Linear,
                    Some("min_jerk") => Interpolation::MinJerk,
                    Some("step") => Interpolation::Step,
                    Some(other) => {
                        self.report(LowerError::Unsupported {
                            what: format!("the `{other}` interpolation"),
                            span: interpolation.as_ref().map_or(expr.span, |i| i.span),
                            help: "use `linear`, `cubic`, `min_jerk` or `step`".to_string(),
                        });
                        return None;
                    }
                };
                let mut knots = Vec::with_capacity(keys.len() + 1);
                let mut ok = true;
                for key in keys {
                    let t = self.typed.constant(&key.time)?;
                    let value = if matches!(key.value.kind, ExprKind::Initial) {
                        KnotValue::Initial(InitialMarker::Initial)
                    } else {
                        match self.knot_value(feature, &key.value) {
                            Some(value) => value,
                            None => {
                                ok = false;
                                continue;
                            }
                        }
                    };
                    knots.push(Knot { t, value });
                }
                if !ok {
                    return None;
                }
                // The schedule's splines start at local time zero: hold the first key before it.
                if let Some(first) = knots.first().cloned() {
                    if first.t > 0.0 {
                        knots.insert(
                            0,
                            Knot {
                                t: 0.0,
                                value: first.value,
                            },
                        );
                    }
                }
                return Some(Generator::Spline {
                    interpolation,
                    knots,
                });
            }
            _ => {}
        }
        match self.typed.builtin_call(expr) {
            Some((Builtin::Track, arguments)) => return self.track(feature, expr, arguments, span),
            Some((Builtin::Mocap, arguments)) => return self.mocap(feature, expr, arguments, span),
            _ => {}
        }
        let dim = selection(feature).map_or(self.space_len(feature), |axes| axes.len());
        match self.anchor_form(feature, dim, expr) {
            Form::Anchor(anchor, plus) => {
                let all: Option<Vec<f64>> = plus.iter().map(constant).collect();
                let plus = match all {
                    Some(value) => Generator::Constant { value },
                    None => Generator::Expression { components: plus },
                };
                return Some(Generator::Anchored {
                    anchor,
                    plus: Box::new(plus),
                });
            }
            Form::Failed => return None,
            Form::NotAnchor => {}
        }
        let components = self.reference_value(feature, expr)?;
        let selected = self.select(feature, components, expr)?;
        let all: Option<Vec<f64>> = selected.iter().map(constant).collect();
        Some(match all {
            Some(value) => {
                self.check_posture(feature, &value, expr);
                Generator::Constant { value }
            }
            None => Generator::Expression {
                components: selected,
            },
        })
    }

    /// A spline key: an anchor resolved when the spline starts plus a constant, or a constant.
    fn knot_value(&mut self, feature: &Feature, expr: &Expr) -> Option<KnotValue> {
        let dim = selection(feature).map_or(self.space_len(feature), |axes| axes.len());
        match self.anchor_form(feature, dim, expr) {
            Form::Anchor(anchor, plus) => {
                let plus: Option<Vec<f64>> = plus.iter().map(constant).collect();
                match plus {
                    Some(plus) => Some(KnotValue::Anchored(AnchoredKnot { anchor, plus })),
                    None => {
                        self.report(LowerError::Unsupported {
                            what: "a spline key that depends on `t`".to_string(),
                            span: expr.span,
                            help: "give spline keys constant values".to_string(),
                        });
                        None
                    }
                }
            }
            Form::Failed => None,
            Form::NotAnchor => self.constant_reference(feature, expr).map(KnotValue::Value),
        }
    }

    /// A reference that must not depend on time (a spline key), selected to the task's axes.
    fn constant_reference(&mut self, feature: &Feature, expr: &Expr) -> Option<Vec<f64>> {
        let components = self.reference_value(feature, expr)?;
        let selected = self.select(feature, components, expr)?;
        let values: Option<Vec<f64>> = selected.iter().map(constant).collect();
        match values {
            Some(values) => {
                self.check_posture(feature, &values, expr);
                Some(values)
            }
            None => {
                self.report(LowerError::Unsupported {
                    what: "a spline key that depends on `t`".to_string(),
                    span: expr.span,
                    help: "give spline keys constant values".to_string(),
                });
                None
            }
        }
    }

    fn select(
        &mut self,
        feature: &Feature,
        components: Components,
        expr: &Expr,
    ) -> Option<Components> {
        let expected = self.space_len(feature);
        if components.len() != expected {
            let found = components.len();
            self.report(LowerError::ReferenceDimension {
                found: super::error::components(found),
                expected: super::error::components(expected),
                span: expr.span,
                help: match feature {
                    Feature::Posture { .. } => {
                        format!("give one angle per joint of the posture: {expected}")
                    }
                    _ => format!("give {expected} components"),
                },
            });
            return None;
        }
        Some(match selection(feature) {
            Some(indices) => indices.into_iter().map(|i| components[i].clone()).collect(),
            None => components,
        })
    }

    /// A posture reference must lie within the URDF's range of each joint.
    fn check_posture(&mut self, feature: &Feature, values: &[f64], expr: &Expr) {
        let Feature::Posture { joints } = feature else {
            return;
        };
        let element_spans: Vec<sot_lang::Span> = match &expr.kind {
            ExprKind::List(items) => items.iter().map(|item| item.span).collect(),
            _ => Vec::new(),
        };
        for (index, (joint, value)) in joints.iter().zip(values).enumerate() {
            let id = sot_model::model::JointId(joint.index as usize);
            if matches!(
                self.robot.input.model.joint(id).kind,
                sot_model::model::JointKind::Continuous { .. }
            ) {
                continue;
            }
            let (lower, upper) = self.robot.position_limits(id);
            if *value < lower || *value > upper {
                let urdf = self.robot.site(
                    &joint.name,
                    format!("`{}` and its limits are defined in the URDF", joint.name),
                    "defined here",
                );
                self.report(LowerError::PostureOutOfRange {
                    urdf,
                    joint: joint.name.clone(),
                    value: format!("{value} rad"),
                    span: element_spans.get(index).copied().unwrap_or(expr.span),
                    lower: format!("{lower}"),
                    upper: format!("{upper}"),
                    help: format!("bring the angle of `{}` within its limits", joint.name),
                });
            }
        }
    }

    /// Evaluates a reference in the feature's full space.
    fn reference_value(&mut self, feature: &Feature, expr: &Expr) -> Option<Components> {
        let space = self.space(feature);
        match &expr.kind {
            ExprKind::Initial => return Some(constants(&self.nominal(feature))),
            ExprKind::Paren(inner) => return self.reference_value(feature, inner),
            ExprKind::Field(base, _) if self.typed.meaning(expr) == Some(Meaning::TaskRef) => {
                return self.task_reference(feature, base, expr)
            }
            ExprKind::Binary(lhs, op @ (BinaryOp::Add | BinaryOp::Sub), rhs)
                if contains_reference(self.typed, lhs) =>
            {
                let base = self.reference_value(feature, lhs)?;
                let sign = if *op == BinaryOp::Add { 1.0 } else { -1.0 };
                return match self.eval(rhs)? {
                    Val::Vector(offset) => {
                        let count = match space {
                            Space::Pose => 3,
                            _ => base.len(),
                        };
                        if offset.len() != count {
                            self.report(LowerError::ReferenceDimension {
                                found: super::error::components(offset.len()),
                                expected: super::error::components(count),
                                span: rhs.span,
                                help: format!("give {count} components to add"),
                            });
                            return None;
                        }
                        let mut out = base;
                        for (component, delta) in out.iter_mut().zip(offset) {
                            *component =
                                add(component.clone(), super::values::mul(number(sign), delta));
                        }
                        Some(out)
                    }
                    Val::Offset(offset) => self.apply_offset(space, base, &offset, sign, expr),
                    _ => None,
                };
            }
            _ => {}
        }
        if let Some((Builtin::Above, arguments)) = self.typed.builtin_call(expr) {
            let mut sum = Vector3::zeros();
            let mut count: f64 = 0.0;
            for argument in arguments {
                if let ExprKind::Path(path) = &argument.value.kind {
                    let (contact, _, _) = self.contacts.get(&path[0].name)?;
                    let frame = sot_model::model::FrameId(contact.frame.index as usize);
                    sum += self.robot.placement(frame).translation;
                    count += 1.0;
                }
            }
            let centre = sum / count.max(1.0);
            let height = self.robot.com().z;
            return Some(constants(&[centre.x, centre.y, height]));
        }
        match self.eval(expr)? {
            Val::Frame(id, offset) => {
                let placement = self.robot.placement(id).compose(&offset);
                let full = pose(&placement);
                Some(constants(match space {
                    Space::Point => &full[..3],
                    Space::Pose => &full,
                    Space::Rotation => &full[3..],
                    _ => return self.mismatch(feature, expr),
                }))
            }
            Val::Offset(offset) => {
                let full = pose(&offset);
                Some(constants(match space {
                    Space::Pose => &full,
                    Space::Rotation => &full[3..],
                    Space::Point => &full[..3],
                    _ => return self.mismatch(feature, expr),
                }))
            }
            Val::Vector(components) => match space {
                Space::Wrench(6) if components.len() == 3 => {
                    let mut out = components;
                    out.extend([number(0.0), number(0.0), number(0.0)]);
                    Some(out)
                }
                _ => Some(components),
            },
            Val::List(items) => {
                let mut out = Vec::with_capacity(items.len());
                for (item, _) in items {
                    match item {
                        Val::Scalar(x) => out.push(x),
                        _ => return self.mismatch(feature, expr),
                    }
                }
                Some(out)
            }
            Val::Scalar(x) => Some(vec![x]),
            _ => self.mismatch(feature, expr),
        }
    }

    fn mismatch(&mut self, feature: &Feature, expr: &Expr) -> Option<Components> {
        self.report(LowerError::Unsupported {
            what: format!("this reference of a `{}` task", feature.kind_name()),
            span: expr.span,
            help: "see the references of `docs/language.md`, section 6".to_string(),
        });
        None
    }

    fn apply_offset(
        &mut self,
        space: Space,
        base: Components,
        offset: &Se3,
        sign: f64,
        span_expr: &Expr,
    ) -> Option<Components> {
        let values: Option<Vec<f64>> = base.iter().map(constant).collect();
        let values = values?;
        let needed = match space {
            Space::Point | Space::Rotation => 3,
            Space::Pose => 6,
            _ => values.len(),
        };
        if values.len() != needed {
            self.report(LowerError::ReferenceDimension {
                found: super::error::components(values.len()),
                expected: super::error::components(needed),
                span: span_expr.span,
                help: "add an offset to a reference of the task's kind: a pose for a placement"
                    .to_string(),
            });
            return None;
        }
        let translation = offset.translation * sign;
        let rotation = if sign > 0.0 {
            offset.rotation
        } else {
            offset.rotation.transpose()
        };
        match space {
            Space::Point => Some(constants(&[
                values[0] + translation.x,
                values[1] + translation.y,
                values[2] + translation.z,
            ])),
            Space::Pose | Space::Rotation => {
                let (p, r) = if space == Space::Pose {
                    (
                        Vector3::new(values[0], values[1], values[2]),
                        Vector3::new(values[3], values[4], values[5]),
                    )
                } else {
                    (
                        Vector3::zeros(),
                        Vector3::new(values[0], values[1], values[2]),
                    )
                };
                let r_world: Matrix3<f64> = *nalgebra::Rotation3::new(r).matrix();
                let placed = Se3::new(rotation * r_world, p + translation);
                let full = pose(&placed);
                Some(constants(if space == Space::Pose {
                    &full
                } else {
                    &full[3..]
                }))
            }
            _ => {
                self.report(LowerError::Unsupported {
                    what: "an offset added to this reference".to_string(),
                    span: span_expr.span,
                    help: "add offsets to points and poses only".to_string(),
                });
                None
            }
        }
    }

    fn track(
        &mut self,
        feature: &Feature,
        expr: &Expr,
        arguments: &[sot_lang::ast::Argument],
        span: f64,
    ) -> Option<Generator> {
        let ExprKind::String(path) = &arguments.first()?.value.kind else {
            return None;
        };
        let mut columns = Vec::new();
        let mut time_column = "t".to_string();
        for argument in arguments.iter().skip(1) {
            let key = argument.name.as_ref().map(|n| n.name.as_str());
            match (key, &argument.value.kind) {
                (Some("columns"), ExprKind::List(items)) => {
                    for item in items {
                        if let ExprKind::String(column) = &item.kind {
                            columns.push(column.clone());
                        }
                    }
                }
                (Some("time"), ExprKind::String(column)) => time_column = column.clone(),
                _ => {}
            }
        }
        let bad = |reason: String, help: &str| LowerError::BadTrajectory {
            file: path.clone(),
            reason,
            span: expr.span,
            help: help.to_string(),
        };
        let Some(file) = self.files.get(path) else {
            self.report(bad(
                "it was not loaded".to_string(),
                "check the path, relative to the piece",
            ));
            return None;
        };
        let bytes = match &file.bytes {
            Ok(bytes) => bytes,
            Err(error) => {
                let problem = bad(error.clone(), "check the path, relative to the piece");
                self.report(problem);
                return None;
            }
        };
        let text = String::from_utf8_lossy(bytes);
        let table = match SampledTable::from_csv_str(&text, path, &time_column) {
            Ok(table) => table,
            Err(error) => {
                self.report(bad(
                    error.to_string(),
                    "write a header row of column names, then one row of numbers per sample, with a strictly increasing time column",
                ));
                return None;
            }
        };
        for column in &columns {
            if let Err(error) = table.column(column, path) {
                let names = table.names().join("`, `");
                self.report(bad(
                    error.to_string(),
                    &format!("the file has the columns `{names}`"),
                ));
                return None;
            }
        }
        let expected = self.space_len(feature);
        let selected = selection(feature).map_or(expected, |axes| axes.len());
        if columns.len() != selected {
            self.report(LowerError::ReferenceDimension {
                found: super::error::components(columns.len()),
                expected: super::error::components(selected),
                span: expr.span,
                help: format!("name {selected} columns, one per component of the task"),
            });
            return None;
        }
        let times = table.column(&time_column, path).ok()?;
        let last = times.last().copied().unwrap_or(0.0);
        self.check_coverage(path, last, span, expr.span);
        Some(Generator::Sampled {
            path: file.schedule_path.clone(),
            sha256: sot_schedule::robot::content_hash(bytes),
            time_column,
            columns,
            interpolation: Interpolation::Cubic,
        })
    }
}

/// Whether an expression holds a reference term (`initial`, a frame, a task's point) to which
/// an offset is added.
fn contains_reference(typed: &Typed, expr: &Expr) -> bool {
    match &expr.kind {
        ExprKind::Initial => true,
        ExprKind::Paren(inner) => contains_reference(typed, inner),
        ExprKind::Binary(lhs, _, _) => contains_reference(typed, lhs),
        ExprKind::Call(..) => typed.calls(expr, Builtin::Above),
        ExprKind::Field(..) => typed.meaning(expr) == Some(Meaning::TaskRef),
        _ => false,
    }
}
