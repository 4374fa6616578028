//! Evaluation of expressions against the robot: the checks computed every value that needs
//! no model (numbers in SI units, functions of `t`, vectors, offsets; see
//! [`crate::check::typed`]), and this adds the robot's frames with their offsets and its joint
//! sets. The checks ran before, so a value missing here is only the consequence of an error
//! already reported, and evaluates to `None`.

use sot_lang::ast::{BinaryOp, Expr, ExprKind};
use sot_model::model::{FrameId, JointId};
use sot_model::spatial::Se3;
use sot_schedule::TimeExpr;

use super::error::LowerError;
use super::Lowerer;
use crate::check::builtin::{Builtin, RobotMethod};
use crate::check::scope::DeclKind;
use crate::check::typed::Meaning;
use crate::check::types::Known;

pub(crate) use crate::check::scalar::{add, constant, mul, number};

/// A value known at compile time.
#[derive(Clone, Debug)]
pub(crate) enum Val {
    /// A scalar, possibly a function of `t`.
    Scalar(TimeExpr),
    /// A tuple of scalars.
    Vector(Vec<TimeExpr>),
    /// A list, with the span of each element.
    List(Vec<(Val, sot_lang::Span)>),
    /// A frame of the model with a rigid offset `X_FO` in it.
    Frame(FrameId, Se3),
    /// A rigid offset.
    Offset(Se3),
    /// A set of actuated joints.
    Joints(Vec<JointId>),
}

impl Lowerer<'_, '_> {
    /// Evaluates an expression: what the checks computed of it, and the robot's frames and
    /// joints it names; `None` after an error (reported here or by the checks).
    pub(crate) fn eval(&mut self, expr: &Expr) -> Option<Val> {
        match self.typed.known(expr) {
            Some(Known::Scalar(scalar)) => return Some(Val::Scalar(scalar.clone())),
            Some(Known::Vector(components)) => return Some(Val::Vector(components.clone())),
            Some(Known::Offset(offset)) => return Some(Val::Offset(*offset)),
            None => {}
        }
        match &expr.kind {
            ExprKind::Paren(inner) => self.eval(inner),
            ExprKind::Path(path) => match self.typed.meaning(expr)? {
                Meaning::Decl(DeclKind::Let(_)) => {
                    let bound = self.lets.get(&path[0].name).copied()?;
                    self.eval(bound)
                }
                Meaning::Decl(DeclKind::Frame) => {
                    let bound = self.frames.get(&path[0].name).copied()?;
                    self.eval(bound)
                }
                _ => None,
            },
            ExprKind::Field(..) => match self.typed.meaning(expr)? {
                Meaning::AllJoints => Some(Val::Joints(self.robot.actuated())),
                _ => None,
            },
            ExprKind::List(items) => {
                let mut values = Vec::with_capacity(items.len());
                for item in items {
                    values.push((self.eval(item)?, item.span));
                }
                Some(Val::List(values))
            }
            ExprKind::Binary(lhs, op, rhs) => match (self.eval(lhs), self.eval(rhs)) {
                (Some(Val::Frame(id, offset)), Some(Val::Offset(more))) if *op == BinaryOp::Add => {
                    Some(Val::Frame(id, offset.compose(&more)))
                }
                _ => None,
            },
            ExprKind::Call(_, arguments) => self.call_value(expr, arguments),
            // What the checks could not compute: its parts report why.
            ExprKind::Tuple(items) | ExprKind::Size(items) => {
                for item in items {
                    self.eval(item);
                }
                None
            }
            ExprKind::Neg(inner) => {
                self.eval(inner);
                None
            }
            _ => None,
        }
    }

    fn call_value(&mut self, call: &Expr, arguments: &[sot_lang::ast::Argument]) -> Option<Val> {
        let names = || {
            arguments
                .iter()
                .filter_map(|argument| match &argument.value.kind {
                    ExprKind::String(name) => Some((name.clone(), argument.value.span)),
                    _ => None,
                })
        };
        match self.typed.meaning(call)? {
            Meaning::Method(RobotMethod::Link | RobotMethod::Frame) => {
                let (name, span) = names().next()?;
                let id = self.resolve_frame(&name, span)?;
                Some(Val::Frame(id, Se3::identity()))
            }
            Meaning::Method(RobotMethod::Joints) => {
                let mut joints: Vec<JointId> = Vec::new();
                let mut spans: Vec<sot_lang::Span> = Vec::new();
                let mut ok = true;
                for (name, span) in names() {
                    match self.resolve_joint(&name, span) {
                        Some(id) => match joints.iter().position(|known| *known == id) {
                            Some(first) => {
                                self.report(LowerError::DuplicateJoint {
                                    name,
                                    span,
                                    first: spans[first],
                                });
                                ok = false;
                            }
                            None => {
                                joints.push(id);
                                spans.push(span);
                            }
                        },
                        None => ok = false,
                    }
                }
                ok.then_some(Val::Joints(joints))
            }
            // The checks computed every `sin` and `cos` of an argument affine in `t`.
            Meaning::Builtin(builtin @ (Builtin::Sin | Builtin::Cos)) => {
                let function = builtin.name();
                self.problems.push(LowerError::Unsupported {
                    what: format!("`{function}` of this expression"),
                    span: arguments.first().map_or(call.span, |a| a.value.span),
                    help: format!(
                        "write the argument of `{function}` as `a * t + b`, e.g. `2 * pi * t / period`"
                    ),
                });
                None
            }
            _ => None,
        }
    }
}
