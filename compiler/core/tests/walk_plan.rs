//! The walking pattern generator against independent computations: the preview gains against
//! numpy's (the Riccati solution by the symplectic pencil, `fixtures/walk/gen_preview_gains.py`),
//! and the planned CoM's cart-table ZMP against the ZMP reference through the footprints.

use sot_compiler::walk::plan::{self, Foot, Footprint, Timing};
use sot_compiler::walk::preview::{PreviewGains, PreviewParams};
use sot_compiler::walk::{expand, swing, StepGroup};
use sot_schedule::spline::Piecewise;
use sot_schedule::{Generator, KnotValue};

/// Relative agreement of the gains with numpy's: both solve the Riccati equation to about
/// 1e-12, and the preview gains are a product of up to 320 closed-loop powers.
const GAIN_TOLERANCE: f64 = 1e-6;

/// How far the cart-table ZMP of the planned CoM may be from the reference (m). Preview
/// control lags a ZMP that moves 20 cm in 0.2 s by a few millimetres, and one that moves 29 cm
/// sideways (a side step) by 1.4 cm: well inside a 13 cm wide sole.
const ZMP_TRACKING_TOLERANCE: f64 = 0.02;

/// The same bound on the ZMP of the schedule's CoM spline, evaluated at the control period:
/// the cubic through knots every 50 ms adds its interpolation error to the plan's.
const SPLINE_ZMP_TOLERANCE: f64 = 0.015;

/// The first samples, in which the CoM starts from rest while the preview already sees the
/// ZMP's first transfer: the cart-table ZMP leaves the reference by up to
/// [`START_ZMP_TOLERANCE`] for these 50 ms, inside the double support's polygon.
const START_TRANSIENT: usize = 10;

/// The ZMP's departure from the reference during [`START_TRANSIENT`] (m): less than a third of
/// the half-width of the feet's double support polygon.
const START_ZMP_TOLERANCE: f64 = 0.06;

fn fixture() -> serde_json::Value {
    let text = include_str!("fixtures/walk/preview_gains.json");
    serde_json::from_str(text).expect("the fixture is JSON")
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= GAIN_TOLERANCE * b.abs().max(1.0)
}

#[test]
fn preview_gains_match_the_riccati_solution_of_the_symplectic_pencil() {
    for case in fixture().as_array().expect("a list of cases") {
        let number = |key: &str| case[key].as_f64().expect("a number");
        let params = PreviewParams {
            dt: number("dt"),
            com_height: number("com_height"),
            horizon: case["horizon"].as_u64().expect("a count") as usize,
            error_weight: number("error_weight"),
            jerk_weight: number("jerk_weight"),
        };
        let gains = PreviewGains::new(params).expect("the gains converge");
        let name = case["name"].as_str().unwrap_or("?");
        assert!(
            close(gains.integral, number("integral")),
            "{name}: G_i {} against {}",
            gains.integral,
            number("integral")
        );
        for (i, expected) in case["state"].as_array().expect("G_x").iter().enumerate() {
            let expected = expected.as_f64().expect("a number");
            assert!(
                close(gains.state[i], expected),
                "{name}: G_x[{i}] {} against {expected}",
                gains.state[i]
            );
        }
        let preview = case["preview"].as_array().expect("G_p");
        assert_eq!(preview.len(), gains.preview.len());
        for (j, expected) in preview.iter().enumerate() {
            let expected = expected.as_f64().expect("a number");
            assert!(
                close(gains.preview[j], expected),
                "{name}: G_p[{j}] {} against {expected}",
                gains.preview[j]
            );
        }
    }
}

#[test]
fn bad_preview_parameters_are_errors() {
    let mut params = PreviewParams::kajita(0.8);
    params.dt = 0.0;
    assert!(PreviewGains::new(params).is_err());
    let mut params = PreviewParams::kajita(0.8);
    params.com_height = f64::NAN;
    assert!(PreviewGains::new(params).is_err());
}

fn start() -> [Footprint; 2] {
    [
        Footprint {
            x: 0.0,
            y: 0.095,
            yaw: 0.0,
        },
        Footprint {
            x: 0.0,
            y: -0.095,
            yaw: 0.0,
        },
    ]
}

fn timing() -> Timing {
    Timing {
        single_support: 0.6,
        double_support: 0.2,
        lead: 1.6,
        first_transfer: 0.6,
        final_transfer: 0.6,
    }
}

fn walk(groups: &[StepGroup]) -> (PreviewGains, plan::WalkPlan) {
    let gains = PreviewGains::new(PreviewParams::kajita(0.75)).expect("gains");
    let steps = expand(groups, start());
    let planned = plan::plan(start(), [0.0, 0.0], &steps, timing(), &gains);
    (gains, planned)
}

#[test]
fn the_planned_com_puts_the_cart_table_zmp_on_the_reference() {
    for groups in [
        vec![StepGroup::Forward {
            count: 10,
            length: 0.2,
        }],
        vec![StepGroup::Turn {
            angle: std::f64::consts::FRAC_PI_2,
            count: 4,
        }],
        vec![StepGroup::Side {
            count: 5,
            distance: 0.1,
        }],
    ] {
        let (gains, planned) = walk(&groups);
        let mut worst: f64 = 0.0;
        for (k, state) in planned.com.iter().enumerate() {
            for (axis, axis_state) in state.iter().enumerate() {
                let x = nalgebra::Vector3::from(*axis_state);
                let error = (gains.zmp(&x) - planned.zmp[k][axis]).abs();
                if k < START_TRANSIENT {
                    assert!(
                        error < START_ZMP_TOLERANCE,
                        "{groups:?}: ZMP off by {error} m at the start"
                    );
                } else {
                    worst = worst.max(error);
                }
            }
        }
        assert!(
            worst < ZMP_TRACKING_TOLERANCE,
            "{groups:?}: ZMP off by {worst} m"
        );
        // The CoM ends at rest over the feet's midpoint.
        let end = planned.com.last().expect("samples");
        let feet = planned.final_feet;
        let middle = [(feet[0].x + feet[1].x) / 2.0, (feet[0].y + feet[1].y) / 2.0];
        for axis in 0..2 {
            assert!((end[axis][0] - middle[axis]).abs() < ZMP_TRACKING_TOLERANCE);
            assert!(
                end[axis][1].abs() < 0.02,
                "{groups:?}: CoM still moving at the end"
            );
        }
    }
}

#[test]
fn the_schedule_spline_of_the_com_keeps_the_zmp_on_the_reference() {
    let (gains, planned) = walk(&[StepGroup::Forward {
        count: 10,
        length: 0.2,
    }]);
    let Generator::Spline {
        interpolation,
        knots,
    } = swing::com_spline(&planned)
    else {
        panic!("the CoM is a spline");
    };
    let times: Vec<f64> = knots.iter().map(|knot| knot.t).collect();
    let values: Vec<f64> = knots
        .iter()
        .flat_map(|knot| match &knot.value {
            KnotValue::Value(value) => value.clone(),
            _ => panic!("the CoM's knots are values"),
        })
        .collect();
    let spline = Piecewise::new(interpolation, times, values, 2);
    let height = gains.params.com_height / 9.81;
    let mut worst: f64 = 0.0;
    for (k, zmp) in planned.zmp.iter().enumerate().skip(START_TRANSIENT) {
        let t = k as f64 * planned.dt;
        for (axis, reference) in zmp.iter().enumerate() {
            let jet = spline.eval(axis, t);
            let error = (jet.value - height * jet.d2 - reference).abs();
            worst = worst.max(error);
        }
    }
    assert!(worst < SPLINE_ZMP_TOLERANCE, "spline ZMP off by {worst} m");
}

#[test]
fn forward_steps_alternate_and_land_ahead_of_the_other_foot() {
    let (_, planned) = walk(&[StepGroup::Forward {
        count: 4,
        length: 0.2,
    }]);
    let feet: Vec<Foot> = planned.steps.iter().map(|s| s.foot).collect();
    assert_eq!(feet, [Foot::Right, Foot::Left, Foot::Right, Foot::Left]);
    for (i, step) in planned.steps.iter().enumerate() {
        assert!((step.to.x - 0.2 * (i + 1) as f64).abs() < 1e-12);
        assert!((step.to.y - step.foot.side() * 0.095).abs() < 1e-12);
        assert!((step.land - step.lift - 0.6).abs() < 1e-12);
    }
}

#[test]
fn a_turn_in_four_steps_ends_with_both_feet_turned_by_the_angle() {
    let angle = std::f64::consts::FRAC_PI_2;
    let (_, planned) = walk(&[StepGroup::Turn { angle, count: 4 }]);
    for foot in planned.final_feet {
        assert!((foot.yaw - angle).abs() < 1e-12);
    }
    // The feet stay 19 cm apart, across the new heading.
    let [left, right] = planned.final_feet;
    assert!((left.x - right.x + 0.19).abs() < 1e-12 && (left.y - right.y).abs() < 1e-12);
}

#[test]
fn side_steps_move_both_feet_by_the_distance() {
    let (_, planned) = walk(&[StepGroup::Side {
        count: 5,
        distance: 0.1,
    }]);
    let [left, right] = planned.final_feet;
    assert!((left.y - 0.595).abs() < 1e-12, "left at {}", left.y);
    assert!((right.y - 0.405).abs() < 1e-12, "right at {}", right.y);
}

#[test]
fn the_swing_starts_and_ends_at_rest_on_its_footprints() {
    let (_, planned) = walk(&[StepGroup::Forward {
        count: 2,
        length: 0.2,
    }]);
    let step = planned.steps[0];
    let Generator::Expression { components } = swing::swing(&step, 0.0, 0.05) else {
        panic!("the swing is an expression");
    };
    let duration = step.land - step.lift;
    let start = [step.from.x, step.from.y, 0.0, 0.0, 0.0, step.from.yaw];
    let end = [step.to.x, step.to.y, 0.0, 0.0, 0.0, step.to.yaw];
    for (i, component) in components.iter().enumerate() {
        for (tau, value) in [(0.0, start[i]), (duration, end[i])] {
            let jet = component.eval(tau);
            assert!((jet.value - value).abs() < 1e-12);
            assert!(jet.d1.abs() < 1e-12 && jet.d2.abs() < 1e-12);
        }
    }
    assert!((components[2].eval(duration / 2.0).value - 0.05).abs() < 1e-12);
}
