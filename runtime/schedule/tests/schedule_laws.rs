//! The format's laws: the minimum-jerk blend and activations, the quintic decay of blends between
//! references, time expressions, the spline
//! interpolation laws (derivatives against finite differences, smoothness at knots) and the CSV
//! loader's errors.

use crate::schedule_support;

use sot_schedule::blend::{min_jerk_ramp, min_jerk_unit, quintic_to_rest, Activation};
use sot_schedule::jet::Jet;
use sot_schedule::reference::RampLaw;
use sot_schedule::sampled::{SampledTable, Trajectories, TrajectoryError};
use sot_schedule::spline::Piecewise;
use sot_schedule::{ForceBounds, Gains, Interpolation, Schedule, TimeExpr};

use schedule_support::{check_derivatives, Rng, EXACT_TOL, FD_STEP};

#[test]
fn min_jerk_has_its_boundary_values_and_is_smooth() {
    for (u, value) in [(0.0, 0.0), (1.0, 1.0)] {
        let jet = min_jerk_unit(u);
        assert_eq!(jet, Jet::constant(value));
    }
    assert!((min_jerk_unit(0.5).value - 0.5).abs() < EXACT_TOL);
    // Limits from inside the interval: velocity and acceleration vanish at both ends.
    for u in [1e-6, 1.0 - 1e-6] {
        let jet = min_jerk_unit(u);
        assert!(jet.d1.abs() < 1e-9 && jet.d2.abs() < 1e-3, "{jet:?}");
    }
    let mut previous = 0.0;
    for step in 0..=1000 {
        let u = step as f64 / 1000.0;
        let jet = min_jerk_unit(u);
        assert!(jet.value >= previous, "monotone");
        assert!(
            (jet.value + min_jerk_unit(1.0 - u).value - 1.0).abs() < EXACT_TOL,
            "odd symmetry"
        );
        previous = jet.value;
    }
    for t in [0.13, 0.5, 0.77, 1.2, 1.49] {
        check_derivatives("min-jerk ramp", t, &|t| min_jerk_ramp(0.1, 1.4, t));
    }
    assert!(
        (min_jerk_ramp(2.0, 0.5, 2.25).d1 - 1.875 / 0.5).abs() < EXACT_TOL,
        "peak speed 15/8 /T"
    );
}

/// The quintic decay starts with the given value, velocity and acceleration, ends at rest at zero,
/// has derivatives that match finite differences, and from rest is the minimum-jerk law.
#[test]
fn the_quintic_decay_meets_its_boundary_conditions() {
    let mut rng = Rng::new(41);
    for _ in 0..200 {
        let start = Jet {
            value: rng.range(-1.0, 1.0),
            d1: rng.range(-2.0, 2.0),
            d2: rng.range(-5.0, 5.0),
        };
        let duration = rng.range(0.05, 3.0);
        assert_eq!(quintic_to_rest(start, duration, 0.0), start);
        let end = quintic_to_rest(start, duration, duration * (1.0 - 1e-9));
        let scale = 1.0 + start.value.abs() + start.d1.abs() + start.d2.abs();
        assert!(end.value.abs() < 1e-9 * scale, "{end:?}");
        assert!(end.d1.abs() < 1e-6 * scale / duration, "{end:?}");
        assert!(
            end.d2.abs() < 1e-3 * scale / (duration * duration),
            "{end:?}"
        );
        assert_eq!(
            quintic_to_rest(start, duration, duration),
            Jet::constant(0.0)
        );
        for step in 1..10 {
            let tau = duration * step as f64 / 10.0;
            check_derivatives("quintic decay", tau, &|t| {
                quintic_to_rest(start, duration, t)
            });
        }
        let from_rest = Jet::constant(start.value);
        let tau = rng.range(0.0, duration);
        let law = min_jerk_ramp(0.0, duration, tau)
            .complement()
            .scale(start.value);
        let jet = quintic_to_rest(from_rest, duration, tau);
        assert!((jet.value - law.value).abs() < EXACT_TOL * scale);
        assert!((jet.d1 - law.d1).abs() < 1e-9 * scale / duration);
    }
}

#[test]
fn activations_ramp_between_zero_and_one() {
    let ramp_in = Activation::RampIn {
        start: 2.0,
        duration: 0.2,
    };
    let ramp_out = Activation::RampOut {
        start: 2.0,
        duration: 0.2,
    };
    assert_eq!(ramp_in.factor(2.0), Jet::constant(0.0));
    assert_eq!(ramp_in.factor(2.2), Jet::constant(1.0));
    assert_eq!(ramp_out.factor(2.0).value, 1.0);
    assert_eq!(ramp_out.factor(2.2).value, 0.0);
    assert_eq!(Activation::Steady.factor(5.0), Jet::constant(1.0));
    let bounds = ForceBounds {
        min: 5.0,
        max: 800.0,
    };
    let released = ramp_out.force_bounds(bounds, 2.2);
    assert_eq!((released.min, released.max), (0.0, 0.0));
    let halfway = ramp_out.force_bounds(bounds, 2.1);
    assert!((halfway.max - 400.0).abs() < 1e-9 && halfway.min <= halfway.max);
    for t in [2.01, 2.1, 2.19] {
        check_derivatives("ramp out", t, &|t| ramp_out.factor(t));
    }
}

#[test]
fn time_expressions_have_exact_derivatives() {
    let mut rng = Rng::new(11);
    for case in 0..200 {
        let expression = TimeExpr::Sum {
            terms: vec![
                TimeExpr::Product {
                    factors: vec![
                        TimeExpr::Sin {
                            amplitude: rng.range(-2.0, 2.0),
                            frequency: rng.range(0.1, 2.0),
                            phase: rng.range(-3.0, 3.0),
                        },
                        TimeExpr::Ramp {
                            start: rng.range(0.0, 1.0),
                            duration: rng.range(0.5, 2.0),
                            law: RampLaw::MinJerk,
                        },
                        TimeExpr::Time,
                    ],
                },
                TimeExpr::Const {
                    value: rng.range(-1.0, 1.0),
                },
            ],
        };
        let t = rng.range(0.0, 4.0);
        check_derivatives(&format!("expression {case}"), t, &|t| expression.eval(t));
    }
    let linear = TimeExpr::Ramp {
        start: 1.0,
        duration: 2.0,
        law: RampLaw::Linear,
    };
    assert_eq!(
        linear.eval(2.0),
        Jet {
            value: 0.5,
            d1: 0.5,
            d2: 0.0
        }
    );
    assert_eq!(linear.eval(0.0), Jet::constant(0.0));
    assert_eq!(linear.eval(9.0), Jet::constant(1.0));
}

fn knots(rng: &mut Rng, n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut times = vec![0.0];
    for _ in 1..n {
        let last = *times.last().expect("non-empty");
        times.push(last + rng.range(0.2, 1.5));
    }
    (times, (0..n * 2).map(|_| rng.range(-1.0, 1.0)).collect())
}

#[test]
fn splines_pass_through_their_knots_with_the_declared_smoothness() {
    let mut rng = Rng::new(3);
    for interpolation in [
        Interpolation::Linear,
        Interpolation::Cubic,
        Interpolation::MinJerk,
    ] {
        for n in 2..7 {
            let (times, values) = knots(&mut rng, n);
            let spline = Piecewise::new(interpolation, times.clone(), values.clone(), 2);
            for component in 0..2 {
                for (knot, &t) in times.iter().enumerate() {
                    let at = spline.eval(component, t).value;
                    assert!((at - values[knot * 2 + component]).abs() < 1e-12);
                }
                for &t in &times[1..n - 1] {
                    let (left, right) = (
                        spline.eval(component, t - 1e-9),
                        spline.eval(component, t + 1e-9),
                    );
                    assert!((left.value - right.value).abs() < 1e-7, "C0");
                    if interpolation != Interpolation::Linear {
                        assert!((left.d1 - right.d1).abs() < 1e-6, "{interpolation:?} C1");
                    }
                    if interpolation == Interpolation::Cubic {
                        assert!((left.d2 - right.d2).abs() < 1e-5, "cubic C2");
                    }
                    if interpolation == Interpolation::MinJerk {
                        let at = spline.eval(component, t);
                        assert!(at.d1.abs() < 1e-12 && at.d2.abs() < 1e-9, "stops at knots");
                    }
                }
                if interpolation == Interpolation::Cubic {
                    let start = spline.eval(component, 1e-12).d1;
                    let end = spline.eval(component, times[n - 1] - 1e-12).d1;
                    assert!(
                        start.abs() < 1e-9 && end.abs() < 1e-9,
                        "zero end velocities"
                    );
                }
                for _ in 0..10 {
                    let t = rng.range(0.0, times[n - 1]);
                    let near_knot = times.iter().any(|k| (k - t).abs() < 10.0 * FD_STEP);
                    if !near_knot && interpolation != Interpolation::Linear {
                        check_derivatives("spline", t, &|t| spline.eval(component, t));
                    }
                }
                assert_eq!(
                    spline.eval(component, -1.0),
                    Jet::constant(values[component])
                );
                let last = values[(n - 1) * 2 + component];
                assert_eq!(
                    spline.eval(component, times[n - 1] + 1.0),
                    Jet::constant(last)
                );
            }
        }
    }
}

#[test]
fn a_two_knot_cubic_is_the_smoothstep() {
    let spline = Piecewise::new(Interpolation::Cubic, vec![0.0, 2.0], vec![1.0, 3.0], 1);
    for step in 0..=20 {
        let t = step as f64 * 0.1;
        let u = t / 2.0;
        let expected = 1.0 + 2.0 * (3.0 * u * u - 2.0 * u * u * u);
        assert!((spline.eval(0, t).value - expected).abs() < 1e-12);
    }
}

#[test]
fn csv_trajectories_are_checked_with_the_file_and_line() {
    let table =
        SampledTable::from_csv_str("t, x\n# comment\n0, 1\n0.5, 2\n", "a.csv", "t").expect("valid");
    assert_eq!(table.len(), 2);
    assert_eq!(table.column("x", "a.csv").expect("column"), &[1.0, 2.0]);
    let error = |text: &str| SampledTable::from_csv_str(text, "a.csv", "t").unwrap_err();
    assert!(matches!(error(""), TrajectoryError::Empty { .. }));
    assert!(matches!(error("t,x\n"), TrajectoryError::NoSamples { .. }));
    assert!(matches!(
        error("t,t\n"),
        TrajectoryError::BadHeader { column: 2, .. }
    ));
    assert!(matches!(
        error("x,y\n"),
        TrajectoryError::UnknownColumn { .. }
    ));
    assert!(matches!(
        error("t,x\n0,1\n1\n"),
        TrajectoryError::RaggedRow {
            line: 3,
            expected: 2,
            found: 1,
            ..
        }
    ));
    assert!(matches!(
        error("t,x\n0,1\n1,nan\n"),
        TrajectoryError::BadNumber {
            line: 3,
            column: 2,
            ..
        }
    ));
    let unsorted = error("t,x\n0,1\n1,2\n1,3\n");
    assert!(matches!(
        unsorted,
        TrajectoryError::TimeNotIncreasing { line: 4, .. }
    ));
    assert_eq!(
        unsorted.to_string(),
        "a.csv:4: time `1` does not come after the previous row's `1`"
    );
    let mut trajectories = Trajectories::new();
    let mismatch = trajectories
        .insert_csv("a.csv", &"0".repeat(64), "t", "t,x\n0,1\n")
        .unwrap_err();
    assert!(matches!(mismatch, TrajectoryError::HashMismatch { .. }));
}

#[test]
fn critically_damped_gains_have_kv_twice_the_root_of_kp() {
    let gains = Gains::critically_damped(100.0);
    assert_eq!((gains.kp, gains.kv), (100.0, 20.0));
}

#[test]
fn a_missing_trajectory_file_is_named_in_the_error() {
    let text = schedule_support::fixture_text("yoga.schedule.json");
    let schedule = Schedule::from_json_str(&text).expect("valid");
    let error = Trajectories::load(&schedule, std::path::Path::new("no/such/dir")).unwrap_err();
    assert!(matches!(&error, TrajectoryError::Io { file, .. } if file == "yoga_hands.csv"));
    assert!(error
        .to_string()
        .starts_with("cannot read trajectory file `yoga_hands.csv`"));
    let loaded = Trajectories::load(&schedule, &schedule_support::fixtures()).expect("loads");
    let table = loaded.get("yoga_hands.csv", "t").expect("loaded");
    assert_eq!(table.names(), ["t", "lx", "ly", "lz"]);
    assert_eq!(table.len(), 11);
}
