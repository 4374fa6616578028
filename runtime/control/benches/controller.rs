//! The full control cycle on the humanoid in double support (2 plane contacts = 8 contact
//! points, joint position, velocity and torque limits, CoM and posture tasks), at a state
//! reached after 1 s of a lateral CoM sway in the simulator; plus the shares of dynamics,
//! task evaluation and solve, the median and p99 of the cycle, and the solver's iterations and
//! warm starts, over 500 moving cycles, printed before the benchmark. With `SOT_HQP_PROBLEM=FILE` it
//! writes the cycle's HQP problem to `FILE` instead (see `write_problem`).

#[path = "../tests/scenario_support/mod.rs"]
mod scenario_support;

use std::time::{Duration, Instant};

use nalgebra::DVector;
use scenario_support::{double_support, humanoid, posture, simulator, task};
use sot_backend::{Backend, Command, RobotState};
use sot_control::controller::{Controller, ControllerOptions};
use sot_hqp::WarmStartReport;
use sot_schedule::sampled::Trajectories;

/// Consecutive simulator states recorded at the end of the setup, for the moving benchmark.
const RECORDED: usize = 32;

/// A measured state: time, `q`, `v`.
type Sample = (f64, DVector<f64>, DVector<f64>);

/// The controller after 1 s of sway in the simulator, its last state, and the states of the
/// last [`RECORDED`] cycles in ping-pong order (so that consecutive samples are consecutive
/// cycles).
fn setup() -> (Controller, RobotState, Vec<Sample>) {
    let model = humanoid();
    let sway = task(
        "sway",
        r#"{"kind": "com", "axes": ["y"]}"#,
        30.0,
        r#"{"kind": "expression", "components": [
            {"op": "sin", "amplitude": 0.05, "frequency": 0.5, "phase": 0.0}]}"#,
    );
    let hold = task(
        "com_x",
        r#"{"kind": "com", "axes": ["x"]}"#,
        30.0,
        r#"{"kind": "initial"}"#,
    );
    let schedule = double_support(
        &model,
        10.0,
        &[
            format!(r#"{{"tasks": [{sway}, {hold}], "limits": []}}"#),
            format!(r#"{{"tasks": [{}], "limits": []}}"#, posture(&model, 10.0)),
        ],
    );
    let mut controller = Controller::new(
        model.clone(),
        &schedule,
        &Trajectories::default(),
        ControllerOptions::default(),
    )
    .unwrap();
    let mut sim = simulator(&model);
    let mut state = RobotState::new(sim.info());
    let mut command = Command::new(sim.info());
    let mut recorded = Vec::with_capacity(2 * RECORDED);
    for step in 0..200 {
        sim.read_state(&mut state).unwrap();
        if step >= 200 - RECORDED {
            recorded.push((state.t, state.q.clone(), state.v.clone()));
        }
        command
            .tau
            .copy_from(&controller.step(state.t, &state.q, &state.v).tau);
        sim.send_command(&command).unwrap();
        sim.advance().unwrap();
    }
    sim.read_state(&mut state).unwrap();
    let back: Vec<Sample> = recorded.iter().rev().skip(1).cloned().collect();
    recorded.extend(back.into_iter().take(RECORDED - 2));
    (controller, state, recorded)
}

/// Writes the HQP problem of the benchmark cycle in the JSON form of `sotc hqp solve`, so that
/// the solver's own tests and benchmark run on the controller's stack
/// (`runtime/hqp/tests/hqp_support/controller_stack.json`).
fn write_problem(controller: &Controller, path: &str) {
    let json = controller.phases()[0]
        .problem
        .to_json()
        .expect("the controller's stack is regularised to least norm");
    std::fs::write(path, json + "\n").expect("the problem file is writable");
}

fn main() {
    let (mut controller, state, samples) = setup();
    if let Ok(path) = std::env::var("SOT_HQP_PROBLEM") {
        controller.step(state.t, &state.q, &state.v);
        write_problem(&controller, &path);
        return;
    }
    let (mut dynamics, mut tasks, mut problem, mut solve) = (
        Duration::ZERO,
        Duration::ZERO,
        Duration::ZERO,
        Duration::ZERO,
    );
    let (mut iterations, mut warm) = (0, WarmStartReport::default());
    let cycles = 500;
    let mut durations = Vec::with_capacity(cycles);
    for cycle in 0..cycles {
        let (t, q, v) = &samples[cycle % samples.len()];
        let start = Instant::now();
        controller.step(*t, q, v);
        durations.push(start.elapsed());
        let timing = controller.timing();
        dynamics += timing.dynamics;
        tasks += timing.tasks;
        problem += timing.problem;
        solve += timing.solve;
        let solution = controller.phases()[0].solver.solution();
        iterations += solution.iterations;
        warm.accepted += solution.warm_start.accepted;
        warm.repaired += solution.warm_start.repaired;
        warm.rejected += solution.warm_start.rejected;
    }
    let total = (dynamics + tasks + problem + solve).as_secs_f64();
    durations.sort();
    println!(
        "moving cycles: median {:.1} µs, p99 {:.1} µs over {cycles}",
        durations[cycles / 2].as_secs_f64() * 1e6,
        durations[cycles * 99 / 100].as_secs_f64() * 1e6
    );
    println!(
        "moving cycles: dynamics {:.1} %, tasks {:.1} %, problem rows {:.1} %, solve {:.1} %; \
         {:.1} solver iterations per cycle; warm-started searches: {} accepted, {} repaired, \
         {} rejected",
        100.0 * dynamics.as_secs_f64() / total,
        100.0 * tasks.as_secs_f64() / total,
        100.0 * problem.as_secs_f64() / total,
        100.0 * solve.as_secs_f64() / total,
        iterations as f64 / cycles as f64,
        warm.accepted,
        warm.repaired,
        warm.rejected
    );
    divan::main();
}

/// One warm control cycle at a fixed state: the same problem every cycle.
#[divan::bench(sample_count = 200)]
fn cycle_double_support(bencher: divan::Bencher) {
    let (mut controller, state, _) = setup();
    bencher.bench_local(|| {
        divan::black_box(controller.step(state.t, &state.q, &state.v).tau[0]);
    });
}

/// One warm control cycle on the next of 32 consecutive states of the simulation (in ping-pong
/// order): the problem changes from cycle to cycle as in a run.
#[divan::bench(sample_count = 200)]
fn cycle_double_support_moving(bencher: divan::Bencher) {
    let (mut controller, _, samples) = setup();
    let mut cycle = 0;
    bencher.bench_local(|| {
        cycle = (cycle + 1) % samples.len();
        let (t, q, v) = &samples[cycle];
        divan::black_box(controller.step(*t, q, v).tau[0]);
    });
}
