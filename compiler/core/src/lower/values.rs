//! Evaluation of expressions at compile time: numbers in SI units, functions of the reference
//! time `t` (as schedule time expressions), vectors, frames of the robot with their offsets,
//! offsets and joint sets. The checks ran before, so a type error here is only the consequence
//! of one already reported, and evaluates to `None`.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use sot_lang::ast::{BinaryOp, Expr, ExprKind};
use sot_model::model::{FrameId, JointId};
use sot_model::spatial::Se3;
use sot_schedule::reference::RampLaw;
use sot_schedule::TimeExpr;

use super::error::LowerError;
use super::Lowerer;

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

/// The constant value of a time expression, if it does not depend on `t`.
pub(crate) fn constant(expr: &TimeExpr) -> Option<f64> {
    match expr {
        TimeExpr::Const { value } => Some(*value),
        _ => None,
    }
}

/// `a t + b` when the expression is affine in `t`.
fn affine(expr: &TimeExpr) -> Option<(f64, f64)> {
    match expr {
        TimeExpr::Const { value } => Some((0.0, *value)),
        TimeExpr::Time => Some((1.0, 0.0)),
        TimeExpr::Sum { terms } => terms.iter().try_fold((0.0, 0.0), |(a, b), term| {
            let (c, d) = affine(term)?;
            Some((a + c, b + d))
        }),
        TimeExpr::Product { factors } => {
            let mut scale = 1.0;
            let mut variable: Option<(f64, f64)> = None;
            for factor in factors {
                match constant(factor) {
                    Some(value) => scale *= value,
                    None if variable.is_none() => variable = Some(affine(factor)?),
                    None => return None,
                }
            }
            let (a, b) = variable.unwrap_or((0.0, 1.0));
            Some((a * scale, b * scale))
        }
        _ => None,
    }
}

/// `a + b`, folded when both are constants.
pub(crate) fn add(a: TimeExpr, b: TimeExpr) -> TimeExpr {
    match (constant(&a), constant(&b)) {
        (Some(x), Some(y)) => TimeExpr::Const { value: x + y },
        (Some(0.0), None) => b,
        (None, Some(0.0)) => a,
        _ => TimeExpr::Sum { terms: vec![a, b] },
    }
}

/// `a * b`, folded when both are constants.
pub(crate) fn mul(a: TimeExpr, b: TimeExpr) -> TimeExpr {
    match (constant(&a), constant(&b)) {
        (Some(x), Some(y)) => TimeExpr::Const { value: x * y },
        (Some(1.0), None) => b,
        (None, Some(1.0)) => a,
        _ => TimeExpr::Product {
            factors: vec![a, b],
        },
    }
}

/// A constant as a time expression.
pub(crate) fn number(value: f64) -> TimeExpr {
    TimeExpr::Const { value }
}

/// The rotation matrix of roll, pitch, yaw (extrinsic x, y, z, as in URDF).
fn rpy(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    *Rotation3::from_euler_angles(roll, pitch, yaw).matrix()
}

impl Lowerer<'_, '_> {
    /// Evaluates an expression; `None` after an error (reported here or by the checks).
    pub(crate) fn eval(&mut self, expr: &Expr) -> Option<Val> {
        match &expr.kind {
            ExprKind::Quantity { value, unit, .. } => {
                let scale = unit.as_ref().map_or(1.0, |unit| unit.scale);
                Some(Val::Scalar(number(value * scale)))
            }
            ExprKind::String(_) => None,
            ExprKind::Paren(inner) => self.eval(inner),
            ExprKind::Path(path) if path.len() == 1 => {
                let name = path[0].name.as_str();
                match name {
                    "t" if !self.lets.contains_key("t") => Some(Val::Scalar(TimeExpr::Time)),
                    "pi" if !self.lets.contains_key("pi") => Some(Val::Scalar(number(PI))),
                    _ => {
                        let bound = self
                            .lets
                            .get(name)
                            .or_else(|| self.frames.get(name))
                            .copied()?;
                        self.eval(bound)
                    }
                }
            }
            ExprKind::Path(_) | ExprKind::Initial | ExprKind::Spline { .. } => None,
            ExprKind::Field(_, field) if field.name == "joints" => {
                Some(Val::Joints(self.robot.actuated()))
            }
            ExprKind::Field(..) => None,
            ExprKind::Neg(inner) => match self.eval(inner)? {
                Val::Scalar(x) => Some(Val::Scalar(mul(number(-1.0), x))),
                Val::Vector(xs) => Some(Val::Vector(
                    xs.into_iter().map(|x| mul(number(-1.0), x)).collect(),
                )),
                _ => None,
            },
            ExprKind::Tuple(items) | ExprKind::Size(items) => {
                let mut components = Vec::with_capacity(items.len());
                for item in items {
                    match self.eval(item)? {
                        Val::Scalar(x) => components.push(x),
                        _ => return None,
                    }
                }
                Some(Val::Vector(components))
            }
            ExprKind::List(items) => {
                let mut values = Vec::with_capacity(items.len());
                for item in items {
                    values.push((self.eval(item)?, item.span));
                }
                Some(Val::List(values))
            }
            ExprKind::Range(..) => None,
            ExprKind::Binary(lhs, op, rhs) => {
                let (a, b) = (self.eval(lhs)?, self.eval(rhs)?);
                self.binary(a, *op, b)
            }
            ExprKind::Call(callee, arguments) => self.call_value(callee, arguments),
        }
    }

    /// Evaluates a constant scalar.
    pub(crate) fn eval_constant(&mut self, expr: &Expr) -> Option<f64> {
        match self.eval(expr)? {
            Val::Scalar(x) => constant(&x),
            _ => None,
        }
    }

    fn binary(&mut self, a: Val, op: BinaryOp, b: Val) -> Option<Val> {
        use BinaryOp::*;
        Some(match (a, op, b) {
            (Val::Scalar(x), Add, Val::Scalar(y)) => Val::Scalar(add(x, y)),
            (Val::Scalar(x), Sub, Val::Scalar(y)) => Val::Scalar(add(x, mul(number(-1.0), y))),
            (Val::Scalar(x), Mul, Val::Scalar(y)) => Val::Scalar(mul(x, y)),
            (Val::Scalar(x), Div, Val::Scalar(y)) => {
                let divisor = constant(&y)?;
                Val::Scalar(mul(x, number(1.0 / divisor)))
            }
            (Val::Vector(xs), Add | Sub, Val::Vector(ys)) if xs.len() == ys.len() => {
                let sign = if op == Add { 1.0 } else { -1.0 };
                Val::Vector(
                    xs.into_iter()
                        .zip(ys)
                        .map(|(x, y)| add(x, mul(number(sign), y)))
                        .collect(),
                )
            }
            (Val::Scalar(s), Mul, Val::Vector(xs)) | (Val::Vector(xs), Mul, Val::Scalar(s)) => {
                Val::Vector(xs.into_iter().map(|x| mul(s.clone(), x)).collect())
            }
            (Val::Frame(id, offset), Add, Val::Offset(more)) => {
                Val::Frame(id, offset.compose(&more))
            }
            (Val::Offset(first), Add, Val::Offset(second)) => Val::Offset(first.compose(&second)),
            _ => return None,
        })
    }

    fn call_value(&mut self, callee: &Expr, arguments: &[sot_lang::ast::Argument]) -> Option<Val> {
        if let ExprKind::Field(_, method) = &callee.kind {
            let mut names = Vec::new();
            for argument in arguments {
                if let ExprKind::String(name) = &argument.value.kind {
                    names.push((name.clone(), argument.value.span));
                }
            }
            return match method.name.as_str() {
                "link" | "frame" => {
                    let (name, span) = names.into_iter().next()?;
                    let id = self.resolve_frame(&name, span)?;
                    Some(Val::Frame(id, Se3::identity()))
                }
                "joints" => {
                    let mut joints: Vec<JointId> = Vec::new();
                    let mut spans: Vec<sot_lang::Span> = Vec::new();
                    let mut ok = true;
                    for (name, span) in names {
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
                _ => None,
            };
        }
        let ExprKind::Path(path) = &callee.kind else {
            return None;
        };
        let function = path.first()?.name.as_str();
        let mut scalars = Vec::new();
        for argument in arguments.iter().filter(|a| a.name.is_none()) {
            match self.eval(&argument.value)? {
                Val::Scalar(x) => scalars.push(x),
                other => {
                    if matches!(
                        function,
                        "translate" | "rpy" | "quat" | "sin" | "cos" | "ramp"
                    ) {
                        return None;
                    }
                    let _ = other;
                }
            }
        }
        let constants: Option<Vec<f64>> = scalars.iter().map(constant).collect();
        match function {
            "translate" => {
                let c = constants?;
                Some(Val::Offset(Se3::new(
                    Matrix3::identity(),
                    Vector3::new(c[0], c[1], c[2]),
                )))
            }
            "rpy" => {
                let c = constants?;
                Some(Val::Offset(Se3::new(
                    rpy(c[0], c[1], c[2]),
                    Vector3::zeros(),
                )))
            }
            "quat" => {
                let c = constants?;
                let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                    c[0], c[1], c[2], c[3],
                ));
                Some(Val::Offset(Se3::new(
                    *q.to_rotation_matrix().matrix(),
                    Vector3::zeros(),
                )))
            }
            "sin" | "cos" => {
                let argument = scalars.into_iter().next()?;
                let shift = if function == "cos" { FRAC_PI_2 } else { 0.0 };
                match affine(&argument) {
                    Some((0.0, b)) => Some(Val::Scalar(number((b + shift).sin()))),
                    Some((a, b)) => Some(Val::Scalar(TimeExpr::Sin {
                        amplitude: 1.0,
                        frequency: a / TAU,
                        phase: b + shift,
                    })),
                    None => {
                        self.problems.push(LowerError::Unsupported {
                            what: format!("`{function}` of this expression"),
                            span: arguments.first().map_or(callee.span, |a| a.value.span),
                            help: format!(
                                "write the argument of `{function}` as `a * t + b`, e.g. `2 * pi * t / period`"
                            ),
                        });
                        None
                    }
                }
            }
            "ramp" => {
                let c = constants?;
                if c[1] <= 0.0 {
                    return Some(Val::Scalar(number(0.0)));
                }
                Some(Val::Scalar(TimeExpr::Ramp {
                    start: c[0],
                    duration: c[1],
                    law: RampLaw::MinJerk,
                }))
            }
            _ => None,
        }
    }
}
