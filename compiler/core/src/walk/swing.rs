//! The references a walk gives the schedule: the flying foot's trajectory (lift-off and
//! touch-down with zero velocity and acceleration, a clearance height), a footprint held, and
//! the planned CoM as a cubic spline.

use sot_schedule::reference::RampLaw;
use sot_schedule::{Generator, Interpolation, Knot, KnotValue, TimeExpr};

use super::plan::{Footprint, PlannedStep, WalkPlan};

/// The spacing of the CoM spline's knots (s): ten samples of the plan. The cubic spline through
/// them differs from the plan by far less than the preview's own tracking error (the ZMP test
/// in `compiler/core/tests/walk_plan.rs` bounds the whole).
pub const COM_KNOT_SPACING: f64 = 0.05;

/// `a + b · ramp(start, duration)` with the minimum-jerk law.
fn ramp_from(a: f64, b: f64, start: f64, duration: f64) -> TimeExpr {
    let ramp = TimeExpr::Ramp {
        start,
        duration,
        law: RampLaw::MinJerk,
    };
    TimeExpr::Sum {
        terms: vec![
            TimeExpr::Const { value: a },
            TimeExpr::Product {
                factors: vec![TimeExpr::Const { value: b }, ramp],
            },
        ],
    }
}

/// The pose `[x, y, z, rx, ry, rz]` of a footprint at the ground height `z`, sole level.
pub fn footprint_pose(footprint: &Footprint, z: f64) -> Vec<f64> {
    vec![footprint.x, footprint.y, z, 0.0, 0.0, footprint.yaw]
}

/// The footprint held: a constant placement.
pub fn hold(footprint: &Footprint, z: f64) -> Generator {
    Generator::Constant {
        value: footprint_pose(footprint, z),
    }
}

/// The flying foot's placement from lift-off to touch-down, in local time from lift-off: the
/// horizontal position and the yaw by a minimum-jerk ramp over the single support, the height
/// up by `clearance` in the first half and down in the second, each a minimum-jerk ramp, so
/// velocity and acceleration are zero at lift-off, at the apex and at touch-down.
pub fn swing(step: &PlannedStep, z: f64, clearance: f64) -> Generator {
    let duration = step.land - step.lift;
    let half = duration / 2.0;
    let height = TimeExpr::Sum {
        terms: vec![
            ramp_from(z, clearance, 0.0, half),
            TimeExpr::Product {
                factors: vec![
                    TimeExpr::Const { value: -clearance },
                    TimeExpr::Ramp {
                        start: half,
                        duration: half,
                        law: RampLaw::MinJerk,
                    },
                ],
            },
        ],
    };
    Generator::Expression {
        components: vec![
            ramp_from(step.from.x, step.to.x - step.from.x, 0.0, duration),
            ramp_from(step.from.y, step.to.y - step.from.y, 0.0, duration),
            height,
            TimeExpr::Const { value: 0.0 },
            TimeExpr::Const { value: 0.0 },
            ramp_from(step.from.yaw, step.to.yaw - step.from.yaw, 0.0, duration),
        ],
    }
}

/// The planned CoM `(x, y)` as a cubic spline with knots every [`COM_KNOT_SPACING`], the last
/// at the end of the plan, where the CoM is at rest.
pub fn com_spline(plan: &WalkPlan) -> Generator {
    let every = ((COM_KNOT_SPACING / plan.dt).round() as usize).max(1);
    let last = plan.com.len() - 1;
    let mut knots: Vec<Knot> = (0..=last)
        .step_by(every)
        .map(|k| Knot {
            t: k as f64 * plan.dt,
            value: KnotValue::Value(vec![plan.com[k][0][0], plan.com[k][1][0]]),
        })
        .collect();
    // The last sample ends the spline: it replaces a regular knot closer than half the spacing.
    if !last.is_multiple_of(every) {
        if last % every < every / 2 {
            knots.pop();
        }
        knots.push(Knot {
            t: last as f64 * plan.dt,
            value: KnotValue::Value(vec![plan.com[last][0][0], plan.com[last][1][0]]),
        });
    }
    Generator::Spline {
        interpolation: Interpolation::Cubic,
        knots,
    }
}
