//! The arithmetic of scalars that may be functions of the time `t`, as schedule time
//! expressions, folded where the operands are constants: the one evaluator of the language's
//! numbers. The checks compute every number of a piece with it; the lowering uses the same
//! functions to add those numbers to the references it resolves against the robot.

use nalgebra::{Matrix3, Rotation3};
use sot_schedule::TimeExpr;

/// The constant value of a time expression, if it does not depend on `t`.
pub(crate) fn constant(expr: &TimeExpr) -> Option<f64> {
    match expr {
        TimeExpr::Const { value } => Some(*value),
        _ => None,
    }
}

/// `a t + b` when the expression is affine in `t`.
pub(crate) fn affine(expr: &TimeExpr) -> Option<(f64, f64)> {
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
pub(crate) fn rpy(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    *Rotation3::from_euler_angles(roll, pitch, yaw).matrix()
}
