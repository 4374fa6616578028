//! `task.ref`: the reference of another task, e.g. `lhand.ref + (0 m, -20 cm, 0 m)`.
//!
//! The other task's declared `ref` (or its default) is evaluated in its own feature's space,
//! as the compiler evaluates any reference: constants and time expressions of `t` carry over,
//! and `initial` is resolved at the nominal stance. A pose's position or rotation part serves
//! a point or a rotation task. Splines, trajectory files and motion capture have no closed
//! form to add to, and a chain of references that comes back to a task is a cycle (E0109).

use sot_lang::ast::{Expr, ExprKind};
use sot_schedule::{Feature, TimeExpr};

use super::error::LowerError;
use super::Lowerer;
use crate::check::builtin::Builtin;
use crate::check::typed::{Meaning, Typed};

/// A reference value in a feature's full space.
type Components = Vec<TimeExpr>;

impl Lowerer<'_, '_> {
    /// The value of `base.ref` (where `base` names a task) in the full space of `feature`.
    pub(super) fn task_reference(
        &mut self,
        feature: &Feature,
        base: &Expr,
        expr: &Expr,
    ) -> Option<Components> {
        let ExprKind::Path(path) = &base.kind else {
            return None;
        };
        let name = path.first()?.name.clone();
        let other = self.tasks.get(&name)?;
        // The other task's feature failed to lower: that error is reported already.
        let other_feature = other.feature.clone()?;
        let other_ref = other
            .binding
            .properties
            .iter()
            .find(|property| property.key.name == "ref")
            .map(|property| &property.value);
        if self.ref_chain.contains(&name) {
            // One cycle gives one error, reported from the first task that closes it.
            let mention = format!("`{name}.ref`");
            let known = self.problems.iter().any(|problem| {
                matches!(problem, LowerError::CyclicReference { chain, .. } if chain.contains(&mention))
            });
            if known {
                return None;
            }
            let mut chain = self.ref_chain.clone();
            chain.push(name.clone());
            self.report(LowerError::CyclicReference {
                chain: chain
                    .iter()
                    .map(|task| format!("`{task}.ref`"))
                    .collect::<Vec<_>>()
                    .join(" -> "),
                span: expr.span,
            });
            return None;
        }
        let value = match other_ref {
            None => match other_feature {
                Feature::AngularMomentum { .. } | Feature::ContactForce { .. } => {
                    vec![super::values::number(0.0); self.feature_len(&other_feature)]
                }
                _ => self.nominal_components(&other_feature),
            },
            Some(reference) if has_no_closed_form(self.typed, reference) => {
                self.report(LowerError::Unsupported {
                    what: format!("`{name}.ref`, a spline or a recorded trajectory,"),
                    span: expr.span,
                    help: format!(
                        "give `{name}` a constant or time-expression reference, or write the value here"
                    ),
                });
                return None;
            }
            Some(reference) => {
                self.ref_chain.push(name.clone());
                let value = self.reference_components(&other_feature, reference);
                self.ref_chain.pop();
                value?
            }
        };
        let wanted = self.feature_len(feature);
        let have = value.len();
        let converted = match (have, wanted) {
            (have, want) if have == want => Some(value),
            // A pose `[x y z rx ry rz]` serves a point (its position) or a rotation.
            (6, 3) if is_rotation(feature) => Some(value[3..].to_vec()),
            (6, 3) => Some(value[..3].to_vec()),
            _ => None,
        };
        if converted.is_none() {
            self.report(LowerError::ReferenceDimension {
                found: super::error::components(have),
                expected: super::error::components(wanted),
                span: expr.span,
                help: format!(
                    "refer to a task of the same kind: `{name}` is a `{}` task",
                    other_feature.kind_name()
                ),
            });
        }
        converted
    }
}

impl Lowerer<'_, '_> {
    /// Whether `expr` refers to a task of a cycle already reported, so that its failure to
    /// lower needs no second error.
    pub(super) fn in_reported_cycle(&self, expr: &Expr) -> bool {
        match &expr.kind {
            ExprKind::Paren(inner) | ExprKind::Binary(inner, _, _) => self.in_reported_cycle(inner),
            ExprKind::Field(base, _) if self.typed.meaning(expr) == Some(Meaning::TaskRef) => {
                let ExprKind::Path(path) = &base.kind else {
                    return false;
                };
                let mention = format!("`{}.ref`", path[0].name);
                self.problems.iter().any(|problem| {
                    matches!(problem, LowerError::CyclicReference { chain, .. } if chain.contains(&mention))
                })
            }
            _ => false,
        }
    }
}

fn is_rotation(feature: &Feature) -> bool {
    matches!(feature, Feature::Orientation { .. })
}

/// Whether a reference is a spline, a trajectory file or motion capture.
fn has_no_closed_form(typed: &Typed, expr: &Expr) -> bool {
    match &expr.kind {
        ExprKind::Spline { .. } => true,
        ExprKind::Paren(inner) => has_no_closed_form(typed, inner),
        _ => typed.calls(expr, Builtin::Track) || typed.calls(expr, Builtin::Mocap),
    }
}
