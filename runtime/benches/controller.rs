//! The full control cycle on the humanoid in double support (2 plane contacts = 8 contact
//! points, joint position, velocity and torque limits, CoM and posture tasks), at a state
//! reached after 1 s of a lateral CoM sway in the simulator; plus the shares of dynamics,
//! task evaluation and solve, printed before the benchmark. With `SOT_HQP_PROBLEM=FILE` it
//! writes the cycle's HQP problem to `FILE` instead (see `write_problem`).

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

/// Writes the HQP problem of the benchmark cycle in the JSON form of `sotc hqp solve`, so that
/// the solver's own tests and benchmark run on the controller's stack
/// (`runtime/tests/hqp_support/controller_stack.json`).
fn write_problem(controller: &Controller, path: &str) {
    let bound =
        |v: &[f64]| -> Vec<Option<f64>> { v.iter().map(|x| x.is_finite().then_some(*x)).collect() };
    let problem = &controller.phases()[0].problem;
    let levels: Vec<serde_json::Value> = problem
        .levels
        .iter()
        .map(|level| {
            let (eq, ineq) = (&level.equalities, &level.inequalities);
            let a: Vec<&[f64]> = (0..eq.rows()).map(|i| eq.a.row(i)).collect();
            let c: Vec<&[f64]> = (0..ineq.rows()).map(|i| ineq.c.row(i)).collect();
            serde_json::json!({
                "name": level.name,
                "equalities": {"A": a, "b": &eq.b[..eq.rows()]},
                "inequalities": {
                    "C": c,
                    "lower": bound(&ineq.lower[..ineq.rows()]),
                    "upper": bound(&ineq.upper[..ineq.rows()]),
                },
            })
        })
        .collect();
    let json = serde_json::json!({"n": problem.n(), "levels": levels});
    std::fs::write(
        path,
        serde_json::to_string(&json).expect("finite data") + "\n",
    )
    .expect("the problem file is writable");
}

fn main() {
    let (mut controller, state) = setup();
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
