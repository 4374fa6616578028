//! The control cycle allocates nothing and is deterministic: a counting global allocator
//! watches the controller through phase changes and a ramped task insertion, on the humanoid
//! in the simulator, and a second run reproduces every torque bit for bit. A second schedule
//! uses a gaze task, a contact-force task ramped in, and distance, CoM, momentum and force
//! limits.

use crate::scenario_support;
use sot_testkit::alloc as alloc_counter;

use scenario_support::{humanoid, phased, posture, simulator, task};
use sot_backend::{Backend, Command, RobotState};
use sot_control::controller::{Controller, ControllerOptions};
use sot_schedule::sampled::Trajectories;
use sot_schedule::Schedule;

fn schedule(model: &sot_model::model::Model) -> Schedule {
    let com = task(
        "com",
        r#"{"kind": "com", "axes": ["x", "y"]}"#,
        30.0,
        r#"{"kind": "spline", "interpolation": "min_jerk", "knots": [
            {"t": 0.0, "value": "initial"}, {"t": 1.0, "value": [0.0, 0.02]}]}"#,
    );
    let hand = task(
        "hand",
        &format!(
            r#"{{"kind": "placement", "frame": {{"name": "r_hand", "index": {}}},
                "axes": ["z", "rx", "ry", "rz"]}}"#,
            model.frame_id("r_hand").unwrap().0
        ),
        2.0,
        r#"{"kind": "initial"}"#,
    );
    let com_level = format!(r#"{{"tasks": [{com}], "limits": [], "damping": null}}"#);
    let hand_level = format!(r#"{{"tasks": [{hand}], "limits": [], "damping": null}}"#);
    let empty = r#"{"tasks": [], "limits": [], "damping": null}"#.to_string();
    let empty_after = empty.clone();
    let posture_level = format!(
        r#"{{"tasks": [{}], "limits": [], "damping": null}}"#,
        posture(model, 10.0)
    );
    phased(
        model,
        &[
            (
                0.0,
                0.3,
                vec![com_level.clone(), empty, posture_level.clone()],
            ),
            (
                0.3,
                0.5,
                vec![com_level.clone(), hand_level.clone(), posture_level.clone()],
            ),
            (
                0.5,
                0.8,
                vec![com_level.clone(), hand_level.clone(), posture_level.clone()],
            ),
            // A ramped removal: the cycle also solves the stack without the leaving task.
            (
                0.8,
                1.0,
                vec![com_level.clone(), hand_level, posture_level.clone()],
            ),
            (1.0, 1.2, vec![com_level, empty_after, posture_level]),
        ],
        r#"{"start": 0.3, "end": 0.5, "change": {"kind": "insert_task", "task": "hand", "level": 2}},
           {"start": 0.8, "end": 1.0, "change": {"kind": "remove_task", "task": "hand", "level": 2}}"#,
    )
}

/// A schedule with the features that are neither frame placements nor joints.
fn feature_schedule(model: &sot_model::model::Model) -> Schedule {
    let frame = |name: &str| {
        format!(
            r#"{{"name": "{name}", "index": {}}}"#,
            model.frame_id(name).unwrap().0
        )
    };
    let com = task(
        "com",
        r#"{"kind": "com", "axes": ["x", "y"]}"#,
        30.0,
        r#"{"kind": "initial"}"#,
    );
    let look = task(
        "look",
        &format!(
            r#"{{"kind": "gaze", "frame": {}, "axis": [1.0, 0.0, 0.0]}}"#,
            frame("r_hand")
        ),
        20.0,
        r#"{"kind": "expression", "components": [{"op": "const", "value": 2.0},
            {"op": "sin", "amplitude": 0.3, "frequency": 1.0, "phase": 0.0},
            {"op": "const", "value": 0.8}]}"#,
    );
    let share = task(
        "share",
        r#"{"kind": "contact_force", "contact": "right_foot"}"#,
        1.0,
        r#"{"kind": "constant", "value": [0.0, 0.0, 300.0, 0.0, 0.0, 0.0]}"#,
    );
    let limits = format!(
        r#"{{"tasks": [], "limits": [
        {{"name": "palms", "kind": {{"kind": "feature", "feature": {{"kind": "distance",
            "a": {}, "b": {}}}, "lower": [0.05], "upper": [null]}}}},
        {{"name": "height", "kind": {{"kind": "feature", "feature": {{"kind": "com",
            "axes": ["z"]}}, "lower": [0.3], "upper": [null]}}}},
        {{"name": "spin", "kind": {{"kind": "feature", "feature": {{"kind": "angular_momentum",
            "axes": ["x", "y", "z"]}}, "lower": [-50.0, -50.0, -50.0], "upper": [50.0, 50.0, 50.0]}}}},
        {{"name": "grip", "kind": {{"kind": "feature", "feature": {{"kind": "contact_force",
            "contact": "left_foot"}}, "lower": [-500.0, -500.0, 10.0, -100.0, -100.0, -100.0],
            "upper": [500.0, 500.0, 700.0, 100.0, 100.0, 100.0]}}}}]}}"#,
        frame("l_hand"),
        frame("r_hand")
    );
    let com_level = format!(r#"{{"tasks": [{com}], "limits": []}}"#);
    let look_level = format!(r#"{{"tasks": [{look}], "limits": []}}"#);
    let share_level = format!(r#"{{"tasks": [{look}, {share}], "limits": []}}"#);
    let posture_level = format!(r#"{{"tasks": [{}], "limits": []}}"#, posture(model, 10.0));
    phased(
        model,
        &[
            (
                0.0,
                0.3,
                vec![
                    limits.clone(),
                    com_level.clone(),
                    look_level,
                    posture_level.clone(),
                ],
            ),
            (
                0.3,
                0.5,
                vec![
                    limits.clone(),
                    com_level.clone(),
                    share_level.clone(),
                    posture_level.clone(),
                ],
            ),
            (
                0.5,
                0.8,
                vec![limits, com_level, share_level, posture_level],
            ),
        ],
        r#"{"start": 0.3, "end": 0.5, "change": {"kind": "insert_task", "task": "share", "level": 3}}"#,
    )
}

/// Runs the schedule and returns the torques of every cycle, counting the allocations made
/// inside `Controller::step` after the first cycle.
fn run(schedule: &Schedule) -> (Vec<Vec<f64>>, usize) {
    let model = humanoid();
    let mut controller = Controller::new(
        model.clone(),
        schedule,
        &Trajectories::default(),
        ControllerOptions::default(),
    )
    .unwrap();
    let mut sim = simulator(&model);
    let mut state = RobotState::new(sim.info());
    let mut command = Command::new(sim.info());
    let mut torques = Vec::with_capacity(300);
    let mut allocations = 0;
    let cycles = (schedule.horizon / schedule.control_period).round() as usize;
    for cycle in 0..cycles {
        sim.read_state(&mut state).unwrap();
        let before = alloc_counter::count();
        let output = controller.step(state.t, &state.q, &state.v);
        let after = alloc_counter::count();
        if cycle > 0 {
            allocations += after - before;
        }
        command.tau.copy_from(&output.tau);
        torques.push(output.tau.as_slice().to_vec());
        sim.send_command(&command).unwrap();
        sim.advance().unwrap();
    }
    assert_eq!(controller.phases().len(), schedule.phases.len());
    (torques, allocations)
}

#[test]
fn the_control_cycle_allocates_nothing_and_is_deterministic() {
    let model = humanoid();
    let schedule = schedule(&model);
    let (first, allocations) = run(&schedule);
    assert_eq!(allocations, 0, "allocations inside Controller::step");
    assert_eq!(first.len(), 240);
    let (second, _) = run(&schedule);
    assert!(
        first
            .iter()
            .zip(&second)
            .all(|(a, b)| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())),
        "two runs give the same torques bit for bit"
    );
}

#[test]
fn the_cycle_with_gaze_force_tasks_and_feature_limits_allocates_nothing_and_is_deterministic() {
    let model = humanoid();
    let schedule = feature_schedule(&model);
    let (first, allocations) = run(&schedule);
    assert_eq!(allocations, 0, "allocations inside Controller::step");
    assert_eq!(first.len(), 160);
    assert!(first.iter().flatten().all(|tau| tau.is_finite()));
    let (second, _) = run(&schedule);
    assert!(
        first
            .iter()
            .zip(&second)
            .all(|(a, b)| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())),
        "two runs give the same torques bit for bit"
    );
}
