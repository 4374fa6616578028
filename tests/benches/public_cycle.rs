//! The full control cycle (dynamics, task evaluation, HQP) on the public robots as published:
//! Talos reduced (nv = 38) and full (nv = 50), Unitree G1 (nv = 35) and iCub (nv = 38), beside
//! the project's humanoid (humanoid30, nv = 36), each standing in double support on the
//! standard balance stack (`examples/talos_stand.sot`, `tests/scenarios/talos_full_stand.sot`,
//! `examples/g1_stand.sot`, `examples/icub_stand.sot`, `examples/sway.sot`), compiled as
//! `sotc run` compiles them. The states are the simulator's from `t` = 2 s on, reached by running the
//! piece from its start state.
//!
//! Prints the median and p99 of 500 cycles for each robot before the benchmarks themselves.

#[path = "../tests/scenario_support/mod.rs"]
mod scenario_support;

use std::time::{Duration, Instant};

use nalgebra::DVector;
use scenario_support::{compile, ClosedLoop};
use sot_control::controller::Controller;

/// Where the benchmark states are taken (s): standing, the start transient over.
const FROM: f64 = 2.0;
/// Consecutive simulator states recorded from [`FROM`] on.
const RECORDED: usize = 32;

/// The pieces benchmarked: (label, piece).
const PIECES: [(&str, &str); 5] = [
    ("humanoid30", "examples/sway.sot"),
    ("talos reduced", "examples/talos_stand.sot"),
    ("talos full", "tests/scenarios/talos_full_stand.sot"),
    ("g1", "examples/g1_stand.sot"),
    ("icub", "examples/icub_stand.sot"),
];

/// A measured state: time, `q`, `v`.
type Sample = (f64, DVector<f64>, DVector<f64>);

/// The controller after running `piece` to [`FROM`], its `nv`, and the states of the next
/// [`RECORDED`] cycles in ping-pong order (consecutive samples are consecutive cycles).
fn setup(piece: &str) -> (Controller, usize, Vec<Sample>) {
    let piece = compile(piece);
    let nv = piece.model.nv();
    let mut closed = ClosedLoop::new(&piece);
    let mut recorded = Vec::with_capacity(2 * RECORDED);
    loop {
        let state = closed.read();
        if state.t >= FROM {
            recorded.push((state.t, state.q.clone(), state.v.clone()));
            if recorded.len() == RECORDED {
                break;
            }
        }
        closed.step();
    }
    let back: Vec<Sample> = recorded.iter().rev().skip(1).cloned().collect();
    recorded.extend(back.into_iter().take(RECORDED - 2));
    (closed.into_controller(), nv, recorded)
}

fn main() {
    for (label, piece) in PIECES {
        let (mut controller, nv, samples) = setup(piece);
        let cycles = 500;
        let mut durations: Vec<Duration> = Vec::with_capacity(cycles);
        for cycle in 0..cycles {
            let (t, q, v) = &samples[cycle % samples.len()];
            let start = Instant::now();
            divan::black_box(controller.step(*t, q, v).tau[0]);
            durations.push(start.elapsed());
        }
        durations.sort();
        println!(
            "{label} (nv = {nv}) standing: median {:.1} µs, p99 {:.1} µs over {cycles} cycles",
            durations[cycles / 2].as_secs_f64() * 1e6,
            durations[cycles * 99 / 100].as_secs_f64() * 1e6,
        );
    }
    divan::main();
}

/// One warm control cycle of `piece` on the next of 32 consecutive standing states.
fn bench_piece(bencher: divan::Bencher, piece: &str) {
    let (mut controller, _, samples) = setup(piece);
    let mut cycle = 0;
    bencher.bench_local(|| {
        cycle = (cycle + 1) % samples.len();
        let (t, q, v) = &samples[cycle];
        divan::black_box(controller.step(*t, q, v).tau[0]);
    });
}

/// The humanoid's cycle, the baseline.
#[divan::bench(sample_count = 100)]
fn cycle_humanoid30(bencher: divan::Bencher) {
    bench_piece(bencher, PIECES[0].1);
}

/// Talos reduced (nv = 38).
#[divan::bench(sample_count = 100)]
fn cycle_talos_reduced(bencher: divan::Bencher) {
    bench_piece(bencher, PIECES[1].1);
}

/// Talos full (nv = 50).
#[divan::bench(sample_count = 100)]
fn cycle_talos_full(bencher: divan::Bencher) {
    bench_piece(bencher, PIECES[2].1);
}
