//! The full control cycle on the humanoid in double support (2 plane contacts = 8 contact
//! points, joint position, velocity and torque limits, CoM and posture tasks), at a state
//! reached after 1 s of a lateral CoM sway in the simulator; plus the shares of dynamics,
//! task evaluation and solve, printed before the benchmark.

#[path = "../tests/scenario_support/mod.rs"]
mod scenario_support;

use std::time::Duration;

use scenario_support::{double_support, humanoid, posture, simulator, task};
use sot_runtime::backend::{Backend, Command, RobotState};
use sot_runtime::controller::{Controller, ControllerOptions};
use sot_runtime::schedule::sampled::Trajectories;

fn setup() -> (Controller, RobotState) {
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
    for _ in 0..200 {
        sim.read_state(&mut state).unwrap();
        command
            .tau
            .copy_from(&controller.step(state.t, &state.q, &state.v).tau);
        sim.send_command(&command).unwrap();
        sim.advance().unwrap();
    }
    sim.read_state(&mut state).unwrap();
    (controller, state)
}

fn main() {
    let (mut controller, state) = setup();
    let (mut dynamics, mut tasks, mut problem, mut solve) = (
        Duration::ZERO,
        Duration::ZERO,
        Duration::ZERO,
        Duration::ZERO,
    );
    for _ in 0..500 {
        controller.step(state.t, &state.q, &state.v);
        let timing = controller.timing();
        dynamics += timing.dynamics;
        tasks += timing.tasks;
        problem += timing.problem;
        solve += timing.solve;
    }
    let total = (dynamics + tasks + problem + solve).as_secs_f64();
    println!(
        "shares of the cycle: dynamics {:.1} %, tasks {:.1} %, problem rows {:.1} %, solve {:.1} %",
        100.0 * dynamics.as_secs_f64() / total,
        100.0 * tasks.as_secs_f64() / total,
        100.0 * problem.as_secs_f64() / total,
        100.0 * solve.as_secs_f64() / total
    );
    divan::main();
}

/// One warm control cycle at a fixed state (the solver's warm start holds).
#[divan::bench(sample_count = 200)]
fn cycle_double_support(bencher: divan::Bencher) {
    let (mut controller, state) = setup();
    bencher.bench_local(|| {
        divan::black_box(controller.step(state.t, &state.q, &state.v).tau[0]);
    });
}
