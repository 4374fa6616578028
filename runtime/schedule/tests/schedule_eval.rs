//! Evaluation of references and activations over whole schedules: continuity at phase
//! boundaries on the hand-written fixtures, offsets, moves between levels, and the derivatives of
//! every generator kind in random schedules against finite differences.

use crate::schedule_support;

use schedule_support::no_frames;
use sot_model::spatial::Se3;
use sot_schedule::blend::Activation;
use sot_schedule::eval::{ReferenceSample, References};
use sot_schedule::jet::Jet;
use sot_schedule::robot::content_hash;
use sot_schedule::sampled::Trajectories;
use sot_schedule::timeline::Timeline;
use sot_schedule::{Generator, Schedule, TimeExpr};

use schedule_support::{fixture_text, fixtures, Rng, EXACT_TOL, FD_STEP, FD_TOL_D1, FD_TOL_D2};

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
    run.references
        .enter_phase(0, &mut (|_, out: &mut [f64]| out.fill(INITIAL), no_frames));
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
        let values = |instance: usize, out: &mut [f64]| {
            let found = lookup.iter().find(|(name, _)| *name == names[instance]);
            match found {
                Some((_, sample)) => out.copy_from_slice(&sample.value),
                None => out.fill(INITIAL),
            }
        };
        run.references.enter_phase(phase, &mut (values, no_frames));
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
        run.references.enter_phase(
            phase,
            &mut (|_, out: &mut [f64]| out.fill(INITIAL), no_frames),
        );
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
        Generator::Offset { offset, .. } | Generator::Anchored { plus: offset, .. } => {
            kinks(offset, samples, out)
        }
        _ => {}
    }
}

/// Every generator kind of random schedules (constants, `initial`, splines of each law with
/// `initial` knots, sampled trajectories, expressions, offsets; numbers within ±10) has
/// derivatives that match finite differences of its value, away from knots.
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
                        Generator::Anchored { plus, .. } => plus.as_mut(),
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
            let values = |instance: usize, out: &mut [f64]| {
                for (component, value) in out.iter_mut().enumerate() {
                    *value = 0.1 * (instance + component) as f64 - 0.3;
                }
            };
            let frames = |frame: usize| {
                Se3::from_xyz_rpy([0.1 * frame as f64, -0.2, 0.7], [0.3, -0.1, frame as f64])
            };
            references.enter_phase(phase_index, &mut (values, frames));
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
