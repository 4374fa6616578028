//! `follows … over d` end to end: the sway example's CoM reference, which switches from the sine
//! to `initial` at 12 s, leaves the sine without a jump in value, velocity or acceleration,
//! matches finite differences inside the blend and is the target after it. The same piece
//! without `over` jumps in velocity, so the checks can fail.

use sot_schedule::eval::{ReferenceSample, References};
use sot_schedule::sampled::Trajectories;
use sot_schedule::{Generator, Schedule};
use sot_tests::{compile_source_at, workspace_root};

/// Continuity of the value across the switch (m): both sides are the same closed form.
const VALUE_TOL: f64 = 1e-12;
/// Continuity of the velocity (m/s).
const VELOCITY_TOL: f64 = 1e-9;
/// Continuity of the acceleration (m/s²).
const ACCELERATION_TOL: f64 = 1e-6;
/// Step of the central differences inside the blend (s).
const FD_STEP: f64 = 1e-5;
/// How closely the central differences match the derivatives (relative to 1 + |jet|).
const FD_TOL: f64 = 1e-6;
/// The velocity of the sway when it is switched off: 6 cm · 2π / 4 s (m/s).
const SWAY_VELOCITY: f64 = 0.06 * 2.0 * std::f64::consts::PI / 4.0;
/// The known value given to a reference that starts without a previous one (m).
const START: f64 = 0.125;

/// The sway example, with its last line's `over 1 s` kept or dropped.
fn sway(blend: bool) -> Schedule {
    let path = workspace_root().join("examples/sway.sot");
    let mut source = std::fs::read_to_string(&path).expect("the sway example");
    if !blend {
        source = source.replace("follows initial over 1 s", "follows initial");
    }
    let compiled = compile_source_at(&source, path.parent().expect("a directory"));
    compiled.schedule.expect("the sway piece compiles")
}

/// The references of `schedule`, entered phase by phase by a perfect tracker (each `initial` is
/// the previous reference's value), and a sampler of `task` at any time.
struct Tracked {
    schedule: Schedule,
    references: References,
}

impl Tracked {
    fn new(schedule: Schedule) -> Tracked {
        let mut references = References::new(&schedule, &Trajectories::new()).expect("compiles");
        for phase in 0..schedule.phases.len() {
            let boundary = schedule.phases[phase].start;
            let previous: Vec<(String, Vec<f64>)> = match phase.checked_sub(1) {
                Some(before) => (0..references.instance_count(before))
                    .map(|i| {
                        let mut out = ReferenceSample::new(references.dim(before, i));
                        references.evaluate(before, i, boundary, &mut out);
                        (name_of(&schedule, &references, before, i), out.value)
                    })
                    .collect(),
                None => Vec::new(),
            };
            let names: Vec<String> = (0..references.instance_count(phase))
                .map(|i| name_of(&schedule, &references, phase, i))
                .collect();
            let values = |instance: usize, out: &mut [f64]| match previous
                .iter()
                .find(|(name, _)| *name == names[instance])
            {
                Some((_, value)) if value.len() == out.len() => out.copy_from_slice(value),
                _ => out.fill(START),
            };
            let frames = |_: usize| sot_model::spatial::Se3::identity();
            references.enter_phase(phase, &mut (values, frames));
        }
        Tracked {
            schedule,
            references,
        }
    }

    /// `task`'s reference at `t`, from the phase that holds `t` (the later one at a boundary),
    /// or from phase `phase` if given.
    fn sample(&self, task: &str, t: f64, phase: Option<usize>) -> ReferenceSample {
        let phase = phase.unwrap_or_else(|| {
            self.schedule
                .phases
                .iter()
                .rposition(|p| p.start <= t)
                .expect("a phase")
        });
        let instance = (0..self.references.instance_count(phase))
            .find(|&i| name_of(&self.schedule, &self.references, phase, i) == task)
            .expect("the task in the phase");
        let mut out = ReferenceSample::new(self.references.dim(phase, instance));
        self.references.evaluate(phase, instance, t, &mut out);
        out
    }

    fn phase_starting_at(&self, t: f64) -> usize {
        self.schedule
            .phases
            .iter()
            .position(|p| p.start == t)
            .expect("a phase starts at the switch")
    }
}

fn name_of(schedule: &Schedule, references: &References, phase: usize, instance: usize) -> String {
    let (level, position) = references.task_of(phase, instance);
    schedule.phases[phase].levels[level].tasks[position]
        .name
        .clone()
}

#[test]
fn a_blended_follow_is_continuous_in_value_velocity_and_acceleration() {
    let tracked = Tracked::new(sway(true));
    let switch = 12.0;
    let after = tracked.phase_starting_at(switch);
    let task = tracked.schedule.phases[after]
        .levels
        .iter()
        .flat_map(|level| &level.tasks)
        .find(|task| task.name == "sway_com")
        .expect("sway_com after the switch");
    assert!(
        matches!(&task.reference.generator, Generator::Blend { duration, .. } if *duration == 1.0),
        "`follows initial over 1 s` lowers to a blend of 1 s: {:?}",
        task.reference.generator
    );
    let old = tracked.sample("sway_com", switch, Some(after - 1));
    let new = tracked.sample("sway_com", switch, Some(after));
    assert!(
        (old.d1[1] - SWAY_VELOCITY).abs() < 1e-9,
        "the sway moves at {} m/s when it is switched off",
        old.d1[1]
    );
    for component in 0..2 {
        assert!((old.value[component] - new.value[component]).abs() < VALUE_TOL);
        assert!(
            (old.d1[component] - new.d1[component]).abs() < VELOCITY_TOL,
            "velocity {} then {}",
            old.d1[component],
            new.d1[component]
        );
        assert!((old.d2[component] - new.d2[component]).abs() < ACCELERATION_TOL);
    }
    // Inside the blend the derivatives are those of the value.
    for step in 1..20 {
        let t = switch + 0.05 * step as f64;
        let (before, at, next) = (
            tracked.sample("sway_com", t - FD_STEP, None),
            tracked.sample("sway_com", t, None),
            tracked.sample("sway_com", t + FD_STEP, None),
        );
        for component in 0..2 {
            let d1 = (next.value[component] - before.value[component]) / (2.0 * FD_STEP);
            let d2 = (next.d1[component] - before.d1[component]) / (2.0 * FD_STEP);
            let scale = 1.0 + at.value[component].abs() + at.d1[component].abs();
            assert!(
                (d1 - at.d1[component]).abs() < FD_TOL * scale,
                "d1 at {t} s"
            );
            assert!(
                (d2 - at.d2[component]).abs() < FD_TOL * (scale + at.d2[component].abs()),
                "d2 at {t} s"
            );
        }
    }
    // After the blend: the target, `initial` (the value at the switch), at rest.
    let end = tracked.sample("sway_com", switch + 1.0, None);
    let late = tracked.sample("sway_com", switch + 1.5, None);
    for component in 0..2 {
        assert!((end.value[component] - new.value[component]).abs() < VALUE_TOL);
        assert!((late.value[component] - new.value[component]).abs() < VALUE_TOL);
        assert_eq!((late.d1[component], late.d2[component]), (0.0, 0.0));
    }
}

#[test]
fn a_follow_without_over_jumps_in_velocity() {
    let tracked = Tracked::new(sway(false));
    let switch = 12.0;
    let after = tracked.phase_starting_at(switch);
    let old = tracked.sample("sway_com", switch, Some(after - 1));
    let new = tracked.sample("sway_com", switch, Some(after));
    assert!(
        (old.d1[1] - new.d1[1] - SWAY_VELOCITY).abs() < 1e-9,
        "the reference stops at once: velocity {} then {}",
        old.d1[1],
        new.d1[1]
    );
}
