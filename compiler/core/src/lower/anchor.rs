//! Lowering of references that the runtime resolves when they take effect (schedule anchors):
//! `initial ± vector`, `initial ± offset` (composed on the right for a pose), a frame target
//! (`chest`, `chest + translate(...)`, a gaze's `at: frame`), `above(contacts)` and
//! `above(contacts) ± vector`. Other forms are not anchors, and the caller lowers them as
//! before.

use sot_lang::ast::{BinaryOp, Expr, ExprKind};
use sot_model::spatial::{log3, Se3};
use sot_schedule::{Anchor, Feature, RigidOffset, TimeExpr};

use super::error::LowerError;
use super::values::{mul, number, Val};
use super::Lowerer;
use crate::check::builtin::Builtin;

/// What an expression is as a reference.
pub(crate) enum Form {
    /// An anchor and what is added to it, in the task's selected components.
    Anchor(Anchor, Vec<TimeExpr>),
    /// Not an anchor form: lower it as a constant, expression, spline or trajectory.
    NotAnchor,
    /// An error was reported.
    Failed,
}

/// How a feature's components are laid out, as far as anchors are concerned.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Shape {
    /// A point in the world: `com`, `position`, `gaze`.
    Point,
    /// A frame's pose: `placement`.
    Pose,
    /// A frame's rotation: `orientation`.
    Rotation,
    /// Anything else (joints, momentum, wrenches, distances), of this many components.
    Other(usize),
}

fn shape(feature: &Feature, dim: usize) -> Shape {
    match feature {
        Feature::Com { .. } | Feature::Position { .. } | Feature::Gaze { .. } => Shape::Point,
        Feature::Placement { .. } => Shape::Pose,
        Feature::Orientation { .. } => Shape::Rotation,
        _ => Shape::Other(dim),
    }
}

/// The offset `X_FO` in the schedule's form.
fn rigid(offset: &Se3) -> RigidOffset {
    let r = log3(&offset.rotation);
    let p = offset.translation;
    RigidOffset {
        translation: [p.x, p.y, p.z],
        rotation: [r.x, r.y, r.z],
    }
}

/// The full-space index (`x y z rx ry rz`, or the component) of each selected component.
fn full_indices(feature: &Feature, dim: usize) -> Vec<usize> {
    match feature.axes() {
        Some(axes) => axes.iter().map(|axis| axis.pose_index()).collect(),
        None => (0..dim).collect(),
    }
}

fn strip(expr: &Expr) -> &Expr {
    match &expr.kind {
        ExprKind::Paren(inner) => strip(inner),
        _ => expr,
    }
}

impl Lowerer<'_, '_> {
    /// The anchor form of `expr` for a task with `feature` of `dim` selected components.
    pub(crate) fn anchor_form(&mut self, feature: &Feature, dim: usize, expr: &Expr) -> Form {
        let expr = strip(expr);
        let shape = shape(feature, dim);
        let zeros = || vec![number(0.0); dim];
        if let ExprKind::Binary(_, BinaryOp::Add | BinaryOp::Sub, _) = &expr.kind {
            // `leaf ± term ± term ...`, parsed left-nested.
            let mut terms: Vec<(f64, &Expr)> = Vec::new();
            let mut leaf = expr;
            while let ExprKind::Binary(lhs, op @ (BinaryOp::Add | BinaryOp::Sub), rhs) =
                &strip(leaf).kind
            {
                terms.push((if *op == BinaryOp::Add { 1.0 } else { -1.0 }, rhs));
                leaf = lhs;
            }
            terms.reverse();
            let leaf = strip(leaf);
            let base = if matches!(leaf.kind, ExprKind::Initial) {
                Some(Anchor::Initial)
            } else if self.typed.calls(leaf, Builtin::Above) {
                match self.above(leaf) {
                    Some(anchor) => Some(anchor),
                    None => return Form::Failed,
                }
            } else {
                None
            };
            if let Some(base) = base {
                let Some(value) = self.sum_terms(&terms) else {
                    return Form::NotAnchor;
                };
                let span = terms.last().map_or(expr, |(_, rhs)| *rhs);
                return self.plus(feature, shape, dim, base, value, span, expr);
            }
        }
        if self.typed.calls(expr, Builtin::Above) {
            return match self.above(expr) {
                Some(anchor) if shape == Shape::Point => Form::Anchor(anchor, zeros()),
                Some(_) => self.not_fitting(feature, expr),
                None => Form::Failed,
            };
        }
        if matches!(
            expr.kind,
            ExprKind::Path(_) | ExprKind::Call(..) | ExprKind::Binary(..)
        ) {
            if let Some(Val::Frame(id, offset)) = self.eval(expr) {
                if matches!(shape, Shape::Other(_)) {
                    return self.not_fitting(feature, expr);
                }
                let frame = self.frame_ref(id);
                let anchor = Anchor::Frame {
                    frame,
                    offset: rigid(&offset),
                };
                return Form::Anchor(anchor, zeros());
            }
        }
        Form::NotAnchor
    }

    /// The signed terms added to an anchor, as one value: vectors summed, or rigid offsets
    /// composed in order; `None` for a mix, or for anything else.
    fn sum_terms(&mut self, terms: &[(f64, &Expr)]) -> Option<Val> {
        let mut vector: Option<Vec<TimeExpr>> = None;
        let mut offset: Option<Se3> = None;
        for (sign, term) in terms {
            match self.eval(term)? {
                Val::Offset(more) if vector.is_none() => {
                    let more = if *sign > 0.0 { more } else { more.inverse() };
                    offset = Some(offset.map_or(more, |acc| acc.compose(&more)));
                }
                value if offset.is_none() => {
                    let components = match value {
                        Val::Vector(components) => components,
                        Val::Scalar(x) => vec![x],
                        Val::List(items) => items
                            .into_iter()
                            .map(|(item, _)| match item {
                                Val::Scalar(x) => Some(x),
                                _ => None,
                            })
                            .collect::<Option<Vec<_>>>()?,
                        _ => return None,
                    };
                    let signed: Vec<TimeExpr> = components
                        .into_iter()
                        .map(|x| mul(number(*sign), x))
                        .collect();
                    vector = Some(match vector {
                        None => signed,
                        Some(acc) if acc.len() == signed.len() => acc
                            .into_iter()
                            .zip(signed)
                            .map(|(a, b)| super::values::add(a, b))
                            .collect(),
                        Some(_) => return None,
                    });
                }
                _ => return None,
            }
        }
        match (vector, offset) {
            (Some(components), None) => Some(Val::Vector(components)),
            (None, Some(offset)) => Some(Val::Offset(offset)),
            _ => None,
        }
    }

    /// `base + value`: a vector added component-wise, or a rigid offset (composed on the right
    /// for a pose).
    #[allow(clippy::too_many_arguments)]
    fn plus(
        &mut self,
        feature: &Feature,
        shape: Shape,
        dim: usize,
        base: Anchor,
        value: Val,
        rhs: &Expr,
        whole: &Expr,
    ) -> Form {
        let full_len = match shape {
            Shape::Point | Shape::Rotation => 3,
            Shape::Pose => 6,
            Shape::Other(n) => n,
        };
        let selected = |full: Vec<TimeExpr>| -> Vec<TimeExpr> {
            full_indices(feature, dim)
                .into_iter()
                .map(|index| full.get(index).cloned().unwrap_or_else(|| number(0.0)))
                .collect()
        };
        let vector = match value {
            Val::Vector(components) => components,
            Val::Offset(offset) => {
                return match (shape, &base) {
                    (Shape::Point, _) => {
                        let p = offset.translation;
                        Form::Anchor(base, selected(vec![number(p.x), number(p.y), number(p.z)]))
                    }
                    (Shape::Pose | Shape::Rotation, Anchor::Initial) => {
                        let frame = match feature {
                            Feature::Placement { frame, .. }
                            | Feature::Orientation { frame, .. } => frame.clone(),
                            _ => return Form::NotAnchor,
                        };
                        let anchor = Anchor::Frame {
                            frame,
                            offset: rigid(&offset),
                        };
                        Form::Anchor(anchor, vec![number(0.0); dim])
                    }
                    _ => self.not_fitting(feature, whole),
                };
            }
            _ => return Form::NotAnchor,
        };
        let count = if shape == Shape::Pose { 3 } else { full_len };
        if vector.len() != count {
            self.report(LowerError::ReferenceDimension {
                found: super::error::components(vector.len()),
                expected: super::error::components(count),
                span: rhs.span,
                help: format!("give {count} components to add"),
            });
            return Form::Failed;
        }
        if matches!(base, Anchor::Above { .. }) && shape != Shape::Point {
            return self.not_fitting(feature, whole);
        }
        let mut full = vector;
        full.resize(full_len, number(0.0));
        Form::Anchor(base, selected(full))
    }

    /// `above(c1, c2, ...)`: the contacts' frames.
    fn above(&mut self, expr: &Expr) -> Option<Anchor> {
        let (_, arguments) = self.typed.builtin_call(expr)?;
        let mut frames = Vec::new();
        for argument in arguments {
            if let ExprKind::Path(path) = &argument.value.kind {
                let (contact, _, _) = self.contacts.get(&path[0].name)?;
                frames.push(contact.frame.clone());
            }
        }
        (!frames.is_empty()).then_some(Anchor::Above { frames })
    }

    fn not_fitting(&mut self, feature: &Feature, expr: &Expr) -> Form {
        self.report(LowerError::Unsupported {
            what: format!("this reference of a `{}` task", feature.kind_name()),
            span: expr.span,
            help: "a frame or `above(...)` fits a point, placement or orientation task; see `docs/language.md`, section 6".to_string(),
        });
        Form::Failed
    }
}
