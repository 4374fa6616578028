//! The schedule's control-cycle work allocates nothing: phase lookup, entering a phase
//! (resolving `initial`, refitting splines), activation factors, contact force bounds and
//! reference evaluation, counted by a counting global allocator over a whole piece.

use crate::schedule_support;
use sot_testkit::alloc as alloc_counter;

use sot_schedule::eval::{ReferenceSample, References};
use sot_schedule::sampled::Trajectories;
use sot_schedule::timeline::Timeline;
use sot_schedule::Schedule;

use schedule_support::{fixture_text, fixtures};

#[test]
fn running_a_whole_schedule_allocates_nothing() {
    let schedule = Schedule::from_json_str(&fixture_text("yoga.schedule.json")).expect("valid");
    let trajectories = Trajectories::load(&schedule, &fixtures()).expect("loads");
    let mut references = References::new(&schedule, &trajectories).expect("compiles");
    let timeline = Timeline::new(&schedule);
    let mut samples: Vec<Vec<ReferenceSample>> = (0..schedule.phases.len())
        .map(|phase| {
            (0..references.instance_count(phase))
                .map(|instance| ReferenceSample::new(references.dim(phase, instance)))
                .collect()
        })
        .collect();
    let steps = (schedule.horizon / schedule.control_period).round() as usize;
    let mut checksum = 0.0;
    let mut entered = usize::MAX;

    let before = alloc_counter::count();
    for step in 0..=steps {
        let t = step as f64 * schedule.control_period;
        let phase = timeline.phase_at(t);
        if phase != entered {
            let values = |instance: usize, out: &mut [f64]| out.fill(0.01 * instance as f64);
            references.enter_phase(phase, &mut (values, schedule_support::no_frames));
            entered = phase;
        }
        for (position, contact) in schedule.phases[phase].contacts.iter().enumerate() {
            let bounds = timeline
                .contact_activation(phase, position)
                .force_bounds(contact.normal_force, t);
            checksum += bounds.max;
        }
        for (instance, sample) in samples[phase].iter_mut().enumerate() {
            let alpha = timeline.task_activation(phase, instance).factor(t);
            references.evaluate(phase, instance, t, sample);
            checksum +=
                alpha.value * sample.value.iter().sum::<f64>() + sample.d2.iter().sum::<f64>();
        }
    }
    let during = alloc_counter::count() - before;

    assert!(checksum.is_finite());
    assert_eq!(during, 0, "the cycle allocated");

    // The counter does see allocations: a fresh sample allocates its three vectors.
    let before = alloc_counter::count();
    let fresh = std::hint::black_box(ReferenceSample::new(3));
    let during = alloc_counter::count() - before;
    assert_eq!(fresh.value.len(), 3);
    assert_eq!(during, 3, "three vectors were allocated");
}

#[test]
fn resolving_anchors_when_entering_phases_allocates_nothing() {
    let mut anchored = 0;
    for seed in 0..40 {
        let schedule = schedule_support::moderate_random_schedule(seed);
        let has_anchors = schedule
            .phases
            .iter()
            .flat_map(|phase| &phase.levels)
            .flat_map(|level| &level.tasks)
            .any(|task| !task.reference.generator.anchors().is_empty());
        let sampled = !sot_schedule::eval::sampled_sources(&schedule).is_empty();
        if !has_anchors || sampled {
            continue;
        }
        anchored += 1;
        let mut references = References::new(&schedule, &Trajectories::new()).expect("compiles");
        let mut sample = ReferenceSample::new(6);
        let before = alloc_counter::count();
        for phase in 0..schedule.phases.len() {
            let values = |instance: usize, out: &mut [f64]| out.fill(0.01 * instance as f64);
            let frames = |frame: usize| {
                sot_model::spatial::Se3::from_xyz_rpy([0.1, frame as f64, 0.8], [0.2, 0.1, 0.3])
            };
            references.enter_phase(phase, &mut (values, frames));
            for instance in 0..references.instance_count(phase) {
                let dim = references.dim(phase, instance);
                if dim <= 6 {
                    sample.value.truncate(dim);
                    sample.d1.truncate(dim);
                    sample.d2.truncate(dim);
                    references.evaluate(phase, instance, schedule.phases[phase].start, &mut sample);
                    sample.value.resize(6, 0.0);
                    sample.d1.resize(6, 0.0);
                    sample.d2.resize(6, 0.0);
                }
            }
        }
        let during = alloc_counter::count() - before;
        assert_eq!(
            during, 0,
            "seed {seed}: entering phases with anchors allocated"
        );
    }
    assert!(
        anchored >= 5,
        "only {anchored} schedules with anchors and no trajectory file"
    );
}
