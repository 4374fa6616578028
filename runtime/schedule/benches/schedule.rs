//! Benchmarks of the schedule: loading (parse and validate), writing and validating a 10-minute
//! piece, and one control cycle's schedule work (phase lookup, activations, references).

use std::path::PathBuf;

use divan::Bencher;
use sot_schedule::eval::{ReferenceSample, References};
use sot_schedule::sampled::Trajectories;
use sot_schedule::timeline::Timeline;
use sot_schedule::Schedule;

/// How many copies of the 12 s yoga schedule make the long piece: 756 s, 693 phases and 504
/// transitions, more than the 500 events of the compile benchmark the issue asks for.
const COPIES: usize = 63;

fn main() {
    divan::main();
}

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/schedule")
}

fn yoga() -> Schedule {
    let text = std::fs::read_to_string(fixtures().join("yoga.schedule.json")).expect("fixture");
    Schedule::from_json_str(&text).expect("valid")
}

/// The yoga schedule repeated `COPIES` times back to back.
fn long_piece() -> Schedule {
    let one = yoga();
    let mut long = one.clone();
    long.phases.clear();
    long.transitions.clear();
    for copy in 0..COPIES {
        let shift = one.horizon * copy as f64;
        for phase in &one.phases {
            let mut phase = phase.clone();
            phase.start += shift;
            phase.end += shift;
            for level in &mut phase.levels {
                for task in &mut level.tasks {
                    task.reference.since += shift;
                }
            }
            long.phases.push(phase);
        }
        for transition in &one.transitions {
            let mut transition = transition.clone();
            transition.start += shift;
            transition.end += shift;
            long.transitions.push(transition);
        }
    }
    long.horizon = long.phases.last().expect("phases").end;
    long.validate().expect("the long piece is valid");
    long
}

#[divan::bench]
fn load_long_piece(bencher: Bencher) {
    let text = long_piece().to_json_string();
    bencher.bench(|| Schedule::from_json_str(divan::black_box(&text)).expect("valid"));
}

#[divan::bench]
fn validate_long_piece(bencher: Bencher) {
    let schedule = long_piece();
    bencher.bench(|| divan::black_box(&schedule).validate().expect("valid"));
}

#[divan::bench]
fn write_long_piece(bencher: Bencher) {
    let schedule = long_piece();
    bencher.bench(|| divan::black_box(&schedule).to_json_string());
}

/// One control cycle's schedule work in the yoga single-support hold (phase 5: five levels,
/// spline, sampled, offset, expression and `initial` references).
#[divan::bench]
fn cycle_single_support(bencher: Bencher) {
    let schedule = yoga();
    let trajectories = Trajectories::load(&schedule, &fixtures()).expect("loads");
    let mut references = References::new(&schedule, &trajectories).expect("compiles");
    let timeline = Timeline::new(&schedule);
    for phase in 0..=5 {
        let frames = |_| sot_model::spatial::Se3::identity();
        references.enter_phase(phase, &mut (|_, out: &mut [f64]| out.fill(0.1), frames));
    }
    let mut samples: Vec<ReferenceSample> = (0..references.instance_count(5))
        .map(|instance| ReferenceSample::new(references.dim(5, instance)))
        .collect();
    let mut t = 5.0;
    bencher.bench_local(|| {
        t += 1e-4;
        let phase = timeline.phase_at(t);
        let mut sum = 0.0;
        for (instance, sample) in samples.iter_mut().enumerate() {
            sum += timeline.task_activation(phase, instance).factor(t).value;
            references.evaluate(phase, instance, t, sample);
        }
        for (position, contact) in schedule.phases[phase].contacts.iter().enumerate() {
            sum += timeline
                .contact_activation(phase, position)
                .force_bounds(contact.normal_force, t)
                .max;
        }
        divan::black_box(sum)
    });
}
