//! The retargeting's speed on humanoid30 (the target: at least 2,000 frames/s on one
//! core): a 5 s capture at 120 Hz of the robot's own known motion, retargeted with the built-in
//! mapping, warm-started frame to frame; and, as the baseline from the same code, every frame
//! solved from the rest pose (no warm start).

#[path = "../tests/support/mod.rs"]
mod support;

use divan::counter::ItemsCount;
use divan::Bencher;
use sot_retarget::solve::{FrameTarget, Solver};
use sot_retarget::{retarget, Capture, CaptureOptions, MappingSpec};

/// Frames of the benchmarked capture: 5 s at 120 Hz.
const FRAMES: usize = 600;
/// Iterations of a frame solved from the rest pose (the first frame's budget).
const COLD_ITERATIONS: usize = 60;

fn main() {
    divan::main();
}

fn setup() -> (sot_model::model::Model, Capture, sot_retarget::Mapping) {
    let model = support::humanoid30();
    let dt = 1.0 / 120.0;
    let truth = support::known_motion(&model, FRAMES, dt);
    let text = support::write_bvh(&model, &truth, dt, support::MIXAMO);
    let capture = Capture::from_bvh(&text, "bench.bvh", &CaptureOptions::default()).expect("reads");
    let mapping = MappingSpec::built_in("humanoid30")
        .and_then(|m| m.resolve(&model, &capture))
        .expect("resolves");
    (model, capture, mapping)
}

#[divan::bench(sample_count = 10)]
fn warm_started(bencher: Bencher) {
    let (model, capture, mapping) = setup();
    let rest = model.neutral();
    bencher
        .counter(ItemsCount::new(FRAMES))
        .bench_local(|| retarget(&model, &capture, &mapping, &rest, &mut |_, _| {}));
}

#[divan::bench(sample_count = 10)]
fn cold_started_baseline(bencher: Bencher) {
    let (model, capture, mapping) = setup();
    let rest = model.neutral();
    let goals = sot_retarget::scale::goals(&model, &rest, &capture, &mapping);
    let targets: Vec<FrameTarget> = mapping
        .targets
        .iter()
        .map(|t| FrameTarget {
            frame: t.frame,
            position_weight: t.position_weight,
            orientation_weight: t.orientation_weight,
            point: t.point,
        })
        .collect();
    let mut solver = Solver::new(&model, targets, &rest);
    bencher.counter(ItemsCount::new(FRAMES)).bench_local(|| {
        for f in 0..FRAMES {
            let mut start = rest.clone();
            let pelvis = goals.frame(f)[0].p_WF;
            start[0] = pelvis.x;
            start[1] = pelvis.y;
            start[2] = pelvis.z;
            solver.set_q(&start);
            divan::black_box(solver.solve(goals.frame(f), COLD_ITERATIONS));
        }
    });
}
