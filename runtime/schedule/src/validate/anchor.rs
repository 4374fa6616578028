//! Checks of the anchors of a task's reference against its feature: a frame anchor fits a
//! point, placement or orientation feature, `above` a point feature; every frame is in the
//! table, and offsets are finite.

use super::super::error::ScheduleError;
use super::super::reference::{Anchor, Generator, KnotValue};
use super::super::task::Feature;
use super::{finite_item, invalid, Tables};

/// Checks every anchor of `generator`, the reference of a task with `feature`.
pub(super) fn check_anchors(
    tables: &Tables,
    at: &str,
    generator: &Generator,
    feature: &Feature,
) -> Result<(), ScheduleError> {
    match generator {
        Generator::Anchored { anchor, .. } => {
            check_anchor(tables, &format!("{at}.anchor"), anchor, feature)
        }
        Generator::Blend { target, .. } => {
            check_anchors(tables, &format!("{at}.target"), target, feature)
        }
        Generator::Spline { knots, .. } => {
            for (position, knot) in knots.iter().enumerate() {
                if let KnotValue::Anchored(anchored) = &knot.value {
                    let knot_at = format!("{at}.knots[{position}].value.anchor");
                    check_anchor(tables, &knot_at, &anchored.anchor, feature)?;
                }
            }
            Ok(())
        }
        _ => Ok(()),
    }
}

fn check_anchor(
    tables: &Tables,
    at: &str,
    anchor: &Anchor,
    feature: &Feature,
) -> Result<(), ScheduleError> {
    let point = matches!(
        feature,
        Feature::Com { .. } | Feature::Position { .. } | Feature::Gaze { .. }
    );
    let posed = matches!(
        feature,
        Feature::Placement { .. } | Feature::Orientation { .. }
    );
    match anchor {
        Anchor::Initial => Ok(()),
        Anchor::Frame { frame, offset } => {
            if !(point || posed) {
                return Err(invalid(
                    at,
                    &format!(
                        "a `frame` anchor does not fit a `{}` task",
                        feature.kind_name()
                    ),
                    "anchor frames in com, position, gaze, placement or orientation tasks",
                ));
            }
            tables.frame(&format!("{at}.frame"), frame)?;
            for (index, value) in offset.translation.iter().enumerate() {
                finite_item(at, "offset.translation", index, *value)?;
            }
            for (index, value) in offset.rotation.iter().enumerate() {
                finite_item(at, "offset.rotation", index, *value)?;
            }
            Ok(())
        }
        Anchor::Above { frames } => {
            if !point {
                return Err(invalid(
                    at,
                    &format!(
                        "an `above` anchor does not fit a `{}` task",
                        feature.kind_name()
                    ),
                    "use `above` for a com, position or gaze task",
                ));
            }
            if frames.is_empty() {
                return Err(invalid(
                    &format!("{at}.frames"),
                    "`above` names no frame",
                    "name the frames of the contacts to stand above",
                ));
            }
            for (position, frame) in frames.iter().enumerate() {
                tables.frame(&format!("{at}.frames[{position}]"), frame)?;
            }
            Ok(())
        }
    }
}
