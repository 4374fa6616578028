//! Benchmark of the walking pattern generator: the plan of 20 footsteps forward (footprints,
//! ZMP reference, and the CoM by preview control over 1.6 s at 5 ms), with and without the
//! Riccati solution of the gains, and the schedule's references of the plan.
//!
//! Run with `cargo bench -p sot-compiler --bench walk`. The target is under 1 ms per footstep
//! planned, 20 ms for the 20 footsteps.

use sot_compiler::walk::plan::{self, Footprint, Timing};
use sot_compiler::walk::preview::{PreviewGains, PreviewParams};
use sot_compiler::walk::{expand, swing, StepGroup};

/// The footsteps of the benchmark.
const STEPS: usize = 20;
/// The CoM height of humanoid30 at its half-sitting stance (m).
const COM_HEIGHT: f64 = 0.75;

fn start() -> [Footprint; 2] {
    [
        Footprint {
            x: 0.0,
            y: 0.06,
            yaw: 0.0,
        },
        Footprint {
            x: 0.0,
            y: -0.06,
            yaw: 0.0,
        },
    ]
}

fn timing() -> Timing {
    Timing {
        single_support: 0.6,
        double_support: 0.2,
        lead: 1.6,
        first_transfer: 0.5,
        final_transfer: 0.5,
    }
}

fn main() {
    divan::main();
}

/// The whole plan as the compiler runs it: the gains, the footsteps, the CoM, the references.
#[divan::bench]
fn plan_20_steps_with_gains() {
    let gains = PreviewGains::new(PreviewParams::kajita(divan::black_box(COM_HEIGHT)))
        .expect("the gains converge");
    let groups = [StepGroup::Forward {
        count: STEPS,
        length: 0.2,
    }];
    let steps = expand(&groups, start());
    let planned = plan::plan(start(), [0.0, 0.0], &steps, timing(), &gains);
    let com = swing::com_spline(&planned);
    let feet: Vec<_> = planned
        .steps
        .iter()
        .map(|step| swing::swing(step, 0.0, 0.05))
        .collect();
    divan::black_box((com, feet));
}

/// The plan alone, from gains computed once.
#[divan::bench]
fn plan_20_steps(bencher: divan::Bencher) {
    let gains = PreviewGains::new(PreviewParams::kajita(COM_HEIGHT)).expect("the gains converge");
    let groups = [StepGroup::Forward {
        count: STEPS,
        length: 0.2,
    }];
    bencher.bench_local(|| {
        let steps = expand(divan::black_box(&groups), start());
        plan::plan(start(), [0.0, 0.0], &steps, timing(), &gains)
    });
}

/// The gains alone: the Riccati recursion and the 320 preview gains.
#[divan::bench]
fn preview_gains() {
    divan::black_box(PreviewGains::new(PreviewParams::kajita(divan::black_box(
        COM_HEIGHT,
    ))))
    .expect("the gains converge");
}
