//! The full control cycle (dynamics, task evaluation, HQP) on the humanoid while it walks
//! (`examples/walk.sot`, compiled as `sotc run` compiles it): the simulator's states over one
//! whole step in the middle of the walk, from a lift-off through the single support, the
//! touch-down and the double support, reached by running the piece from its start state.
//!
//! Prints the median and p99 of the cycles of that step, in single and double support, before
//! the benchmark itself; the target is the controller's cycle target, 200 µs.

#[path = "../tests/scenario_support/mod.rs"]
mod scenario_support;

use std::time::Instant;

use nalgebra::DVector;
use scenario_support::{compile, ClosedLoop};
use sot_control::controller::Controller;

/// The step recorded (s): `examples/walk.sot`'s right foot lifts off at 4.2 s, lands at 4.8 s
/// after 0.6 s of single support, and the double support lasts until the left foot lifts off
/// at 5.0 s.
const STEP: (f64, f64) = (4.2, 5.0);

/// A measured state: time, `q`, `v`.
type Sample = (f64, DVector<f64>, DVector<f64>);

/// The controller after running the piece to the start of [`STEP`], and the states of the
/// step's cycles.
fn setup() -> (Controller, Vec<Sample>) {
    let mut closed = ClosedLoop::new(&compile("examples/walk.sot"));
    let mut recorded = Vec::new();
    loop {
        let state = closed.read();
        if state.t >= STEP.1 - 1e-9 {
            break;
        }
        if state.t >= STEP.0 - 1e-9 {
            recorded.push((state.t, state.q.clone(), state.v.clone()));
        }
        closed.step();
    }
    (closed.into_controller(), recorded)
}

fn main() {
    let (mut controller, samples) = setup();
    // Three passes over the step, in time order; the first repeats what the run did.
    let mut single = Vec::new();
    let mut double = Vec::new();
    for _ in 0..3 {
        for (t, q, v) in &samples {
            let start = Instant::now();
            let phase = controller.step(*t, q, v).phase;
            let elapsed = start.elapsed().as_secs_f64() * 1e6;
            match controller.phases()[phase].contacts.len() {
                1 => single.push(elapsed),
                _ => double.push(elapsed),
            }
        }
    }
    let quantiles = |values: &mut Vec<f64>| {
        values.sort_by(f64::total_cmp);
        (values[values.len() / 2], values[values.len() * 99 / 100])
    };
    let all: Vec<f64> = single.iter().chain(&double).copied().collect();
    let (median, p99) = quantiles(&mut all.clone());
    let (single_median, single_p99) = quantiles(&mut single);
    let (double_median, double_p99) = quantiles(&mut double);
    println!(
        "walk, one step ({} cycles, 3 passes): median {median:.1} µs, p99 {p99:.1} µs; \
         single support median {single_median:.1} µs (p99 {single_p99:.1}), double support \
         median {double_median:.1} µs (p99 {double_p99:.1})",
        samples.len()
    );
    divan::main();
}

/// One warm control cycle on the next state of the step, in time order (the step starts again
/// after its last cycle).
#[divan::bench(sample_count = 200)]
fn cycle_walk_one_step(bencher: divan::Bencher) {
    let (mut controller, samples) = setup();
    let mut cycle = 0;
    bencher.bench_local(|| {
        let (t, q, v) = &samples[cycle];
        cycle = (cycle + 1) % samples.len();
        divan::black_box(controller.step(*t, q, v).tau[0]);
    });
}
