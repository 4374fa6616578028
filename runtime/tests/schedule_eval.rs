//! Evaluation of the format: blend laws, time expressions, splines and sampled trajectories
//! (derivatives against finite differences), and continuity of references and activations at
//! phase boundaries on the hand-written yoga schedule.

mod schedule_support;

use sot_runtime::schedule::blend::{min_jerk_ramp, min_jerk_unit, Activation};
use sot_runtime::schedule::eval::{ReferenceSample, References};
use sot_runtime::schedule::jet::Jet;
use sot_runtime::schedule::reference::RampLaw;
use sot_runtime::schedule::robot::content_hash;
use sot_runtime::schedule::sampled::{SampledTable, Trajectories, TrajectoryError};
use sot_runtime::schedule::spline::Piecewise;
use sot_runtime::schedule::timeline::Timeline;
use sot_runtime::schedule::{ForceBounds, Generator, Interpolation, Schedule, TimeExpr};

use schedule_support::{fixture_text, fixtures, Rng};

/// Step of the central finite differences.
const FD_STEP: f64 = 1e-5;
/// Tolerance on first derivatives against finite differences, relative to the scale.
const FD_TOL_D1: f64 = 1e-4;
/// Tolerance on second derivatives against finite differences, relative to the scale.
const FD_TOL_D2: f64 = 1e-3;
/// Tolerance on identities that hold up to rounding.
const EXACT_TOL: f64 = 1e-12;

/// Checks `jet_at(t)`'s derivatives against central differences of its value and first
/// derivative.
fn check_derivatives(what: &str, t: f64, jet_at: &dyn Fn(f64) -> Jet) {
    let (before, at, after) = (jet_at(t - FD_STEP), jet_at(t), jet_at(t + FD_STEP));
    let d1 = (after.value - before.value) / (2.0 * FD_STEP);
    let d2 = (after.d1 - before.d1) / (2.0 * FD_STEP);
    let scale1 = 1.0 + at.d1.abs();
    let scale2 = 1.0 + at.d2.abs();
    assert!(
        (d1 - at.d1).abs() <= FD_TOL_D1 * scale1,
        "{what} at {t}: d1 {} vs finite difference {d1}",
        at.d1
    );
    assert!(
        (d2 - at.d2).abs() <= FD_TOL_D2 * scale2,
        "{what} at {t}: d2 {} vs finite difference {d2}",
        at.d2
    );
}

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

/// The yoga schedule with its trajectory loaded, and references entered phase by phase with a
/// perfect tracker: `initial` is the previous reference's value when there is one.
struct Run {
    schedule: Schedule,
    timeline: Timeline,
    references: References,
}

impl Run {
    fn new() -> Run {
        let schedule = Schedule::from_json_str(&fixture_text("yoga.schedule.json")).expect("ok");
        let trajectories = Trajectories::load(&schedule, &fixtures()).expect("trajectory loads");
        let references = References::new(&schedule, &trajectories).expect("compiles");
        Run {
            timeline: Timeline::new(&schedule),
            schedule,
            references,
        }
    }

    fn sample(&self, phase: usize, instance: usize, t: f64) -> ReferenceSample {
        let mut out = ReferenceSample::new(self.references.dim(phase, instance));
        self.references.evaluate(phase, instance, t, &mut out);
        out
    }

    fn task_name(&self, phase: usize, instance: usize) -> &str {
        let (level, position) = self.references.task_of(phase, instance);
        &self.schedule.phases[phase].levels[level].tasks[position].name
    }
}

/// The known initial value given to every reference that needs one.
const INITIAL: f64 = 0.125;

#[test]
fn references_are_continuous_across_phase_boundaries() {
    let mut run = Run::new();
    run.references.enter_phase(0, |_, out| out.fill(INITIAL));
    let com = run.sample(0, 0, 0.0);
    assert_eq!(
        com.value,
        vec![INITIAL; 2],
        "the com spline starts at `initial`"
    );
    for phase in 1..run.schedule.phases.len() {
        let boundary = run.schedule.phases[phase].start;
        let previous: Vec<(String, ReferenceSample)> =
            (0..run.references.instance_count(phase - 1))
                .map(|i| {
                    (
                        run.task_name(phase - 1, i).to_owned(),
                        run.sample(phase - 1, i, boundary),
                    )
                })
                .collect();
        let lookup = previous.clone();
        let names: Vec<String> = (0..run.references.instance_count(phase))
            .map(|i| run.task_name(phase, i).to_owned())
            .collect();
        run.references.enter_phase(phase, |instance, out| {
            let found = lookup.iter().find(|(name, _)| *name == names[instance]);
            match found {
                Some((_, sample)) => out.copy_from_slice(&sample.value),
                None => out.fill(INITIAL),
            }
        });
        for (instance, name) in names.iter().enumerate() {
            let Some((_, before)) = previous.iter().find(|(other, _)| other == name) else {
                continue;
            };
            let after = run.sample(phase, instance, boundary);
            for component in 0..after.value.len() {
                let what = format!("`{name}` at {boundary} s, component {component}");
                assert!(
                    (before.value[component] - after.value[component]).abs() < 1e-12,
                    "{what}"
                );
                assert!(
                    (before.d1[component] - after.d1[component]).abs() < 1e-9,
                    "{what} d1"
                );
                assert!(
                    (before.d2[component] - after.d2[component]).abs() < 1e-6,
                    "{what} d2"
                );
            }
        }
    }
}

#[test]
fn the_offset_reference_follows_its_base() {
    let mut run = Run::new();
    for phase in 0..=5 {
        run.references
            .enter_phase(phase, |_, out| out.fill(INITIAL));
    }
    let t = 5.3;
    let (lhand, rhand) = (run.sample(5, 2, t), run.sample(5, 3, t));
    assert_eq!(
        (run.task_name(5, 2), run.task_name(5, 3)),
        ("lhand", "rhand")
    );
    let offset = [0.0, -0.03, 0.0];
    for (component, offset) in offset.iter().enumerate() {
        assert!((rhand.value[component] - lhand.value[component] - offset).abs() < 1e-15);
        assert_eq!(rhand.d1[component], lhand.d1[component]);
    }
    // The sampled hand trajectory passes through its samples: local time 1 s is row 3.
    let sample = run.sample(5, 2, 4.0);
    assert!((sample.value[0] - 0.2).abs() < 1e-12 && (sample.value[1] - 0.1075).abs() < 1e-12);
}

#[test]
fn activations_are_continuous_across_phase_boundaries() {
    let run = Run::new();
    let timeline = &run.timeline;
    for phase in 1..run.schedule.phases.len() {
        let boundary = run.schedule.phases[phase].start;
        let factor_in = |p: usize, name: &str| {
            (0..run.references.instance_count(p))
                .find(|&i| run.task_name(p, i) == name)
                .map_or(0.0, |i| {
                    timeline.task_activation(p, i).factor(boundary).value
                })
        };
        let mut names: Vec<String> = Vec::new();
        for p in [phase - 1, phase] {
            for i in 0..run.references.instance_count(p) {
                names.push(run.task_name(p, i).to_owned());
            }
        }
        for name in &names {
            let (before, after) = (factor_in(phase - 1, name), factor_in(phase, name));
            assert!(
                (before - after).abs() < EXACT_TOL,
                "`{name}` at {boundary} s: {before} then {after}"
            );
        }
        let contacts = |p: usize| -> Vec<(String, f64)> {
            run.schedule.phases[p]
                .contacts
                .iter()
                .enumerate()
                .map(|(i, c)| {
                    (
                        c.name.clone(),
                        timeline.contact_activation(p, i).factor(boundary).value,
                    )
                })
                .collect()
        };
        let (before, after) = (contacts(phase - 1), contacts(phase));
        for (name, value) in before.iter().chain(&after) {
            let other = before
                .iter()
                .chain(&after)
                .filter(|(n, _)| n == name)
                .map(|(_, v)| *v);
            let present_both =
                before.iter().any(|(n, _)| n == name) && after.iter().any(|(n, _)| n == name);
            if present_both {
                assert!(
                    other.clone().all(|v| (v - value).abs() < EXACT_TOL),
                    "`{name}` at {boundary} s"
                );
            } else {
                assert!(
                    value.abs() < EXACT_TOL,
                    "`{name}` appears or vanishes at {boundary} s with force bound factor {value}"
                );
            }
        }
    }
    assert_eq!(timeline.phase_at(0.0), 0);
    assert_eq!(timeline.phase_at(2.05), 1);
    assert_eq!(timeline.phase_at(2.1), 2);
    assert_eq!(timeline.phase_at(12.0), timeline.phase_count() - 1);
    assert_eq!(timeline.phase_at(-1.0), 0);
}

#[test]
fn a_move_between_levels_hands_the_task_over_smoothly() {
    let text = fixture_text("move_between_levels.schedule.json");
    let schedule = Schedule::from_json_str(&text).expect("valid");
    let timeline = Timeline::new(&schedule);
    // Phase 1 holds `look` in level 1 (instance 0, ramping out) and level 2 (instance 2,
    // ramping in); `posture` is instance 1.
    let (out, into) = (
        timeline.task_activation(1, 0),
        timeline.task_activation(1, 2),
    );
    assert_eq!(
        out,
        Activation::RampOut {
            start: 1.0,
            duration: 0.5
        }
    );
    assert_eq!(
        into,
        Activation::RampIn {
            start: 1.0,
            duration: 0.5
        }
    );
    assert_eq!(timeline.task_activation(1, 1), Activation::Steady);
    for step in 0..=50 {
        let t = 1.0 + step as f64 * 0.01;
        let (a, b) = (out.factor(t), into.factor(t));
        assert!(
            (a.value + b.value - 1.0).abs() < EXACT_TOL,
            "the weights sum to one at {t}"
        );
        assert!((a.d1 + b.d1).abs() < 1e-9 && (a.d2 + b.d2).abs() < 1e-6);
    }
    assert_eq!(timeline.task_activation(0, 0), Activation::Steady);
    assert_eq!(timeline.task_activation(2, 1), Activation::Steady);
}

/// Local times at which a generator may have a kink (knots, samples, ramp ends).
fn kinks(generator: &Generator, samples: &[f64], out: &mut Vec<f64>) {
    fn expression_kinks(expression: &TimeExpr, out: &mut Vec<f64>) {
        match expression {
            TimeExpr::Ramp {
                start, duration, ..
            } => out.extend([*start, start + duration]),
            TimeExpr::Sum { terms: children } | TimeExpr::Product { factors: children } => {
                for child in children {
                    expression_kinks(child, out);
                }
            }
            _ => {}
        }
    }
    match generator {
        Generator::Spline { knots, .. } => out.extend(knots.iter().map(|knot| knot.t)),
        Generator::Sampled { .. } => out.extend_from_slice(samples),
        Generator::Expression { components } => {
            for component in components {
                expression_kinks(component, out);
            }
        }
        Generator::Offset { offset, .. } => kinks(offset, samples, out),
        _ => {}
    }
}

/// Every generator kind of random schedules (numbers within ±10) (constants, `initial`, splines of each law with
/// `initial` knots, sampled trajectories, expressions, offsets) has derivatives that match
/// finite differences of its value, away from knots.
#[test]
fn random_references_have_consistent_derivatives() {
    let csv =
        "t,c0,c1,c2,c3,c4,c5\n0,0,1,2,3,4,5\n0.7,1,0,2,-1,4,0\n1.5,0,2,1,3,-4,5\n2.5,2,1,0,3,4,1\n";
    let samples = [0.0, 0.7, 1.5, 2.5];
    let hash = content_hash(csv.as_bytes());
    let mut rng = Rng::new(29);
    let mut checked = 0;
    for seed in 0..60 {
        let mut schedule = schedule_support::moderate_random_schedule(seed);
        for phase in &mut schedule.phases {
            for level in &mut phase.levels {
                for task in &mut level.tasks {
                    let generator = match &mut task.reference.generator {
                        Generator::Offset { offset, .. } => offset.as_mut(),
                        other => other,
                    };
                    if let Generator::Sampled { sha256, .. } = generator {
                        *sha256 = hash.clone();
                    }
                }
            }
        }
        let mut trajectories = Trajectories::new();
        trajectories
            .insert_csv("data/track.csv", &hash, "t", csv)
            .expect("valid CSV");
        let mut references = References::new(&schedule, &trajectories).expect("compiles");
        for (phase_index, phase) in schedule.phases.iter().enumerate() {
            references.enter_phase(phase_index, |instance, out| {
                for (component, value) in out.iter_mut().enumerate() {
                    *value = 0.1 * (instance + component) as f64 - 0.3;
                }
            });
            let tasks: Vec<_> = phase.levels.iter().flat_map(|l| l.tasks.iter()).collect();
            for (instance, task) in tasks.iter().enumerate() {
                let mut kink_times = Vec::new();
                kinks(&task.reference.generator, &samples, &mut kink_times);
                let mut since = vec![task.reference.since];
                if let Generator::Offset { task: base, .. } = &task.reference.generator {
                    let base = tasks.iter().find(|t| &t.name == base).expect("base");
                    kinks(&base.reference.generator, &samples, &mut kink_times);
                    since.push(base.reference.since);
                }
                let t = rng.range(phase.start, phase.end);
                let near_kink = kink_times
                    .iter()
                    .any(|k| since.iter().any(|s| (t - s - k).abs() < 1e-3));
                if near_kink {
                    continue;
                }
                let dim = references.dim(phase_index, instance);
                let mut sample = ReferenceSample::new(dim);
                for component in 0..dim {
                    let mut jet_at = |t: f64| {
                        references.evaluate(phase_index, instance, t, &mut sample);
                        Jet {
                            value: sample.value[component],
                            d1: sample.d1[component],
                            d2: sample.d2[component],
                        }
                    };
                    let (before, at, after) = (jet_at(t - FD_STEP), jet_at(t), jet_at(t + FD_STEP));
                    let d1 = (after.value - before.value) / (2.0 * FD_STEP);
                    let d2 = (after.d1 - before.d1) / (2.0 * FD_STEP);
                    let scale = 1.0 + at.value.abs() + at.d1.abs() + at.d2.abs();
                    let what =
                        format!("seed {seed}, `{}`, component {component}, t {t}", task.name);
                    assert!(
                        at.value.is_finite() && at.d1.is_finite() && at.d2.is_finite(),
                        "{what}: {at:?} from {:?}",
                        task.reference.generator
                    );
                    assert!(
                        (d1 - at.d1).abs() <= FD_TOL_D1 * scale,
                        "{what}: d1 {} vs {d1}",
                        at.d1
                    );
                    assert!(
                        (d2 - at.d2).abs() <= FD_TOL_D2 * scale,
                        "{what}: d2 {} vs {d2}",
                        at.d2
                    );
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 1000, "only {checked} components were checked");
}
