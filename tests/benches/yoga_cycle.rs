//! The full control cycle (dynamics, task evaluation, HQP) on the humanoid in the single-support
//! phase of the yoga figure (`examples/yoga.sot`, compiled as `sotc run` compiles it): one
//! plane contact of 4 points, 5 levels (joint position, velocity, torque and distance limits;
//! CoM; chest orientation and gaze; both palms; posture and angular momentum), the raised right
//! foot's placement inserted among them. The states are those of the simulator at `t` = 8 s,
//! in the middle of the 6 s hold, reached by running the piece from its start state.
//!
//! Prints the median and p99 of 500 cycles and the shares of dynamics, task evaluation,
//! problem rows and solve before the benchmark itself. With `SOT_HQP_STACKS=DIR` it writes
//! instead the HQP problems of the cycles at [`CAPTURES`] into `DIR`, in the JSON form of
//! `sotc hqp solve`: the captured stacks that the solver's benchmark beside DAQP runs
//! (`runtime/hqp/benches/peer/stacks/`).

#[path = "../tests/scenario_support/mod.rs"]
mod scenario_support;

use std::time::{Duration, Instant};

use nalgebra::DVector;
use scenario_support::{compile, ClosedLoop};
use sot_control::controller::Controller;

/// Where the benchmark states are taken (s): single support, hands joined, foot raised.
const HOLD_TIME: f64 = 8.0;
/// Consecutive simulator states recorded from [`HOLD_TIME`] on.
const RECORDED: usize = 32;

/// The cycles whose HQP problems `SOT_HQP_STACKS` captures: the first cycle at or after each
/// time (s), and the file name it is written to.
const CAPTURES: [(f64, &str); 3] = [
    // Double support, the CoM moving towards the left foot.
    (1.5, "yoga_double_support"),
    // The right foot's release and the insertion of its task, both 300 ms ramps from 2.5 s.
    (2.65, "yoga_transition"),
    (HOLD_TIME, "yoga_single_support"),
];

/// A measured state: time, `q`, `v`.
type Sample = (f64, DVector<f64>, DVector<f64>);

/// The controller after running the piece to [`HOLD_TIME`], and the states of the next
/// [`RECORDED`] cycles in ping-pong order (consecutive samples are consecutive cycles).
fn setup() -> (Controller, Vec<Sample>) {
    let capture_dir = std::env::var_os("SOT_HQP_STACKS").map(std::path::PathBuf::from);
    let mut captured = 0;
    let mut closed = ClosedLoop::new(&compile("examples/yoga.sot"));
    let mut recorded = Vec::with_capacity(2 * RECORDED);
    loop {
        let state = closed.read();
        if state.t >= HOLD_TIME {
            recorded.push((state.t, state.q.clone(), state.v.clone()));
            if recorded.len() == RECORDED {
                break;
            }
        }
        let t = state.t;
        closed.step();
        let controller = closed.controller();
        let phase = controller.output().phase;
        if let Some(dir) = &capture_dir {
            if captured < CAPTURES.len() && t >= CAPTURES[captured].0 {
                let json = controller.phases()[phase]
                    .problem
                    .to_json()
                    .expect("the controller's stack is regularised to least norm");
                let path = dir.join(format!("{}.json", CAPTURES[captured].1));
                std::fs::write(&path, json + "\n").expect("the stack file is writable");
                println!("t = {t:.3} s: phase {phase} written to {}", path.display());
                captured += 1;
            }
        }
    }
    let (t, q, v) = recorded.last().cloned().expect("recorded states");
    let controller = closed.controller();
    let phase = controller.step(t, &q, &v).phase;
    let contacts = controller.phases()[phase].contacts.len();
    assert_eq!(contacts, 1, "single support at {HOLD_TIME} s");
    let back: Vec<Sample> = recorded.iter().rev().skip(1).cloned().collect();
    recorded.extend(back.into_iter().take(RECORDED - 2));
    (closed.into_controller(), recorded)
}

fn main() {
    let (mut controller, samples) = setup();
    if std::env::var_os("SOT_HQP_STACKS").is_some() {
        return;
    }
    let mut shares = [Duration::ZERO; 4];
    let cycles = 500;
    let mut durations = Vec::with_capacity(cycles);
    let mut levels = 0;
    for cycle in 0..cycles {
        let (t, q, v) = &samples[cycle % samples.len()];
        let start = Instant::now();
        let phase = controller.step(*t, q, v).phase;
        durations.push(start.elapsed());
        levels = controller.phases()[phase].problem.levels.len();
        let timing = controller.timing();
        for (share, part) in
            shares
                .iter_mut()
                .zip([timing.dynamics, timing.tasks, timing.problem, timing.solve])
        {
            *share += part;
        }
    }
    let total: f64 = shares.iter().map(Duration::as_secs_f64).sum();
    let percent = |d: Duration| 100.0 * d.as_secs_f64() / total;
    durations.sort();
    println!(
        "yoga single support ({levels} levels): median {:.1} µs, p99 {:.1} µs over {cycles} \
         cycles; dynamics {:.1} %, tasks {:.1} %, problem rows {:.1} %, solve {:.1} %",
        durations[cycles / 2].as_secs_f64() * 1e6,
        durations[cycles * 99 / 100].as_secs_f64() * 1e6,
        percent(shares[0]),
        percent(shares[1]),
        percent(shares[2]),
        percent(shares[3]),
    );
    divan::main();
}

/// One warm control cycle on the next of 32 consecutive states of the hold (in ping-pong
/// order): the problem changes from cycle to cycle as in a run.
#[divan::bench(sample_count = 200)]
fn cycle_yoga_single_support(bencher: divan::Bencher) {
    let (mut controller, samples) = setup();
    let mut cycle = 0;
    bencher.bench_local(|| {
        cycle = (cycle + 1) % samples.len();
        let (t, q, v) = &samples[cycle];
        divan::black_box(controller.step(*t, q, v).tau[0]);
    });
}
