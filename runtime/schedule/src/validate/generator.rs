//! Checks of reference generators and time expressions against their feature's dimension.

use super::super::error::ScheduleError;
use super::super::reference::{Generator, KnotValue, TimeExpr};
use super::super::robot::is_content_hash;
use super::super::Phase;
use super::{finite, finite_item, invalid, out_of_range, positive, MAX_EXPRESSION_DEPTH};

fn check_values(at: &str, values: &[f64], dim: usize) -> Result<(), ScheduleError> {
    if values.len() != dim {
        return Err(ScheduleError::DimensionMismatch {
            at: at.into(),
            expected: dim,
            found: values.len(),
        });
    }
    for (component, value) in values.iter().enumerate() {
        finite_item(at, "", component, *value)?;
    }
    Ok(())
}

/// Checks a generator for a feature of `dim` components; `in_offset` forbids `initial` and
/// nested offsets.
pub(super) fn check_generator(
    at: &str,
    generator: &Generator,
    dim: usize,
    in_offset: bool,
) -> Result<(), ScheduleError> {
    if in_offset && (generator.needs_initial() || matches!(generator, Generator::Offset { .. })) {
        return Err(invalid(
            at,
            &format!(
                "an offset cannot be `{}` or hold `initial` or anchors",
                generator.kind_name()
            ),
            "make the offset a constant, spline, sampled trajectory or expression",
        ));
    }
    match generator {
        Generator::Constant { value } => check_values(&format!("{at}.value"), value, dim)?,
        Generator::Initial => {}
        Generator::Spline { knots, .. } => {
            let Some(first) = knots.first() else {
                return Err(invalid(
                    &format!("{at}.knots"),
                    "the spline has no knots",
                    "give at least one knot",
                ));
            };
            if first.t != 0.0 {
                return Err(out_of_range(
                    &format!("{at}.knots[0].t"),
                    first.t,
                    "0, the time the reference takes effect",
                ));
            }
            for (position, knot) in knots.iter().enumerate() {
                let knot_at = format!("{at}.knots[{position}]");
                finite(&knot_at, "t", knot.t)?;
                if position > 0 && knot.t <= knots[position - 1].t {
                    return Err(out_of_range(
                        &format!("{knot_at}.t"),
                        knot.t,
                        &format!("after the previous knot's {} s", knots[position - 1].t),
                    ));
                }
                match &knot.value {
                    KnotValue::Value(value) => {
                        check_values(&format!("{knot_at}.value"), value, dim)?
                    }
                    KnotValue::Anchored(anchored) => {
                        check_values(&format!("{knot_at}.value.plus"), &anchored.plus, dim)?
                    }
                    KnotValue::Initial(_) => {}
                }
            }
        }
        Generator::Sampled {
            path,
            sha256,
            time_column,
            columns,
            ..
        } => {
            if path.is_empty() || path.starts_with('/') || path.contains('\\') {
                return Err(invalid(
                    &format!("{at}.path"),
                    &format!("`{path}` is not a relative path with `/` separators"),
                    "write the path relative to the schedule file, like `data/arms.csv`",
                ));
            }
            if !is_content_hash(sha256) {
                return Err(ScheduleError::BadHash {
                    at: format!("{at}.sha256"),
                    value: sha256.clone(),
                });
            }
            if time_column.is_empty() || columns.iter().any(String::is_empty) {
                return Err(invalid(
                    at,
                    "a column name is empty",
                    "name the time column and every value column",
                ));
            }
            if columns.len() != dim {
                return Err(ScheduleError::DimensionMismatch {
                    at: format!("{at}.columns"),
                    expected: dim,
                    found: columns.len(),
                });
            }
        }
        Generator::Expression { components } => {
            if components.len() != dim {
                return Err(ScheduleError::DimensionMismatch {
                    at: format!("{at}.components"),
                    expected: dim,
                    found: components.len(),
                });
            }
            for (component, expression) in components.iter().enumerate() {
                check_expression(&format!("{at}.components[{component}]"), expression)?;
            }
        }
        Generator::Offset { offset, .. } => {
            check_generator(&format!("{at}.offset"), offset, dim, true)?;
        }
        Generator::Anchored { plus, .. } => {
            check_generator(&format!("{at}.plus"), plus, dim, true)?;
        }
        Generator::Blend { duration, target } => {
            positive(at, "duration", *duration)?;
            if matches!(**target, Generator::Blend { .. } | Generator::Offset { .. }) {
                return Err(invalid(
                    &format!("{at}.target"),
                    &format!("a blend cannot reach a `{}` reference", target.kind_name()),
                    "make the target a constant, `initial`, spline, sampled trajectory, expression or anchored reference",
                ));
            }
            check_generator(&format!("{at}.target"), target, dim, false)?;
        }
    }
    Ok(())
}

fn check_expression(at: &str, expression: &TimeExpr) -> Result<(), ScheduleError> {
    if expression.depth() > MAX_EXPRESSION_DEPTH {
        return Err(invalid(
            at,
            &format!("the expression nests deeper than {MAX_EXPRESSION_DEPTH}"),
            "simplify the expression",
        ));
    }
    match expression {
        TimeExpr::Const { value } => finite(at, "value", *value),
        TimeExpr::Time => Ok(()),
        TimeExpr::Sin {
            amplitude,
            frequency,
            phase,
        } => {
            finite(at, "amplitude", *amplitude)?;
            finite(at, "frequency", *frequency)?;
            finite(at, "phase", *phase)
        }
        TimeExpr::Ramp {
            start, duration, ..
        } => {
            finite(at, "start", *start)?;
            positive(at, "duration", *duration)
        }
        TimeExpr::Sum { terms: children } | TimeExpr::Product { factors: children } => {
            if children.is_empty() {
                return Err(invalid(
                    at,
                    "the operation has no operands",
                    "give at least one",
                ));
            }
            for (position, child) in children.iter().enumerate() {
                let name = if matches!(expression, TimeExpr::Sum { .. }) {
                    "terms"
                } else {
                    "factors"
                };
                check_expression(&format!("{at}.{name}[{position}]"), child)?;
            }
            Ok(())
        }
    }
}

pub(super) fn check_offset_base(
    at: &str,
    phase: &Phase,
    task: &str,
    base: &str,
    dim: usize,
) -> Result<(), ScheduleError> {
    let found = phase
        .levels
        .iter()
        .flat_map(|level| level.tasks.iter())
        .find(|candidate| candidate.name == base);
    let Some(found) = found.filter(|_| base != task) else {
        return Err(ScheduleError::UnknownName {
            at: format!("{at}.task"),
            what: "task",
            name: base.into(),
            place: "the phase (other than the task itself)".into(),
        });
    };
    if matches!(found.reference.generator, Generator::Offset { .. }) {
        return Err(invalid(
            &format!("{at}.task"),
            &format!("task `{base}` has an offset reference itself"),
            "make the offset relative to a task whose reference is not an offset",
        ));
    }
    let base_dim = found.feature.dim(&phase.contacts).unwrap_or(0);
    if base_dim != dim {
        return Err(ScheduleError::DimensionMismatch {
            at: format!("{at}.task"),
            expected: dim,
            found: base_dim,
        });
    }
    Ok(())
}
