//! Helpers of the scenario tests: humanoid schedules written in code, and a run in the
//! simulator with measurements taken from the simulator's own state.
#![allow(dead_code)]

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use nalgebra::Vector3;
use sot_control::controller::{Controller, ControllerOptions};
use sot_control::run::start::stance_for;
use sot_control::run::{run, CycleSample, RunOptions, RunSummary};
use sot_model::model::{BaseKind, JointId, Model};
use sot_schedule::robot::content_hash;
use sot_schedule::sampled::Trajectories;
use sot_schedule::Schedule;
use sot_sim::{SimOptions, Simulator};

/// Path of a file in the repository.
pub fn repo_path(relative: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(relative)
}

/// The humanoid with a free-flyer base.
pub fn humanoid() -> Model {
    Model::from_urdf_file(
        repo_path("models/humanoid30/humanoid30.urdf"),
        BaseKind::FreeFlyer,
    )
    .expect("humanoid loads")
    .0
}

fn frame_ref(model: &Model, name: &str) -> String {
    let id = model.frame_id(name).expect("frame exists").0;
    format!(r#"{{"name": "{name}", "index": {id}}}"#)
}

fn joint_refs(model: &Model) -> Vec<(String, usize)> {
    (1..model.njoints())
        .filter(|&j| model.joints()[j].nv == 1)
        .map(|j| (model.joints()[j].name.clone(), j))
        .collect()
}

/// A foot contact on `frame`.
pub fn foot(model: &Model, name: &str, frame: &str) -> String {
    format!(
        r#"{{"name": "{name}", "frame": {}, "shape": {{"kind": "plane", "size": [0.23, 0.13]}},
            "friction": 0.8, "normal_force": {{"min": 5.0, "max": 800.0}}, "points": 4}}"#,
        frame_ref(model, frame)
    )
}

/// The joint position, velocity and torque limits from the URDF.
pub const LIMITS: &str = r#"{"tasks": [], "limits": [
    {"name": "joints", "kind": {"kind": "joint_position", "joints": [], "bounds": {"from": "urdf"}}},
    {"name": "velocity", "kind": {"kind": "joint_velocity", "joints": [], "bounds": {"from": "urdf"}}},
    {"name": "torque", "kind": {"kind": "joint_torque", "joints": [], "bounds": {"from": "urdf"}}}],
    "damping": null}"#;

/// A posture task on every actuated joint, holding the initial posture.
pub fn posture(model: &Model, kp: f64) -> String {
    let joints: Vec<String> = joint_refs(model)
        .iter()
        .map(|(name, index)| format!(r#"{{"name": "{name}", "index": {index}}}"#))
        .collect();
    format!(
        r#"{{"name": "posture", "feature": {{"kind": "posture", "joints": [{}]}},
            "gains": {{"kp": {kp}, "kv": {}}}, "weight": 1.0,
            "reference": {{"since": 0.0, "generator": {{"kind": "initial"}}}}}}"#,
        joints.join(", "),
        2.0 * kp.sqrt()
    )
}

/// A task JSON object.
pub fn task(name: &str, feature: &str, kp: f64, generator: &str) -> String {
    format!(
        r#"{{"name": "{name}", "feature": {feature}, "gains": {{"kp": {kp}, "kv": {}}},
            "weight": 1.0, "reference": {{"since": 0.0, "generator": {generator}}}}}"#,
        2.0 * kp.sqrt()
    )
}

/// A one-phase schedule in double support with `levels` (JSON objects) below the limits.
pub fn double_support(model: &Model, horizon: f64, levels: &[String]) -> Schedule {
    phased(model, &[(0.0, horizon, levels.to_vec())], "")
}

/// A double-support schedule (its robot path relative to `runtime/control/tests/scenario_support/`),
/// starting from the SRDF's `half_sitting`, of phases `(start, end, levels below the limits)`
/// and the transitions (a JSON list body).
pub fn phased(model: &Model, phases: &[(f64, f64, Vec<String>)], transitions: &str) -> Schedule {
    let urdf = std::fs::read(repo_path("models/humanoid30/humanoid30.urdf")).unwrap();
    let frames: Vec<String> = ["l_sole", "r_sole", "l_hand", "r_hand"]
        .iter()
        .map(|f| (model.frame_id(f).unwrap().0, f))
        .collect::<std::collections::BTreeMap<_, _>>()
        .into_values()
        .map(|f| frame_ref(model, f))
        .collect();
    let joints: Vec<String> = joint_refs(model)
        .iter()
        .map(|(name, index)| format!(r#"{{"name": "{name}", "index": {index}}}"#))
        .collect();
    let phase_text: Vec<String> = phases
        .iter()
        .map(|(start, end, levels)| {
            let mut all_levels = vec![LIMITS.to_string()];
            all_levels.extend(levels.iter().cloned());
            format!(
                r#"{{"start": {start:?}, "end": {end:?}, "flight": false,
                "contacts": [{}, {}], "levels": [{}]}}"#,
                foot(model, "left_foot", "l_sole"),
                foot(model, "right_foot", "r_sole"),
                all_levels.join(", ")
            )
        })
        .collect();
    let horizon = phases.last().unwrap().1;
    // The SRDF's `half_sitting`, so that `sotc run` starts the committed schedules there.
    let start: Vec<String> = srdf_state(model, "half_sitting")
        .iter()
        .map(|&(joint, value)| {
            format!(
                r#"{{"joint": {{"name": "{}", "index": {}}}, "value": {value:?}}}"#,
                model.joints()[joint.0].name,
                joint.0
            )
        })
        .collect();
    let text = format!(
        r#"{{"schema_version": {version},
        "robot": {{"urdf": "../../../../models/humanoid30/humanoid30.urdf", "sha256": "{}", "base": "free_flyer", "start": [{}]}},
        "control_period": 0.005, "horizon": {horizon:?},
        "frames": [{}], "derived_frames": [], "joints": [{}],
        "phases": [{}],
        "transitions": [{transitions}], "footprints": []}}"#,
        content_hash(&urdf),
        start.join(", "),
        frames.join(", "),
        joints.join(", "),
        phase_text.join(", "),
        version = sot_schedule::SCHEMA_VERSION,
    );
    // Levels written without a damping take the runtime's default.
    let mut json: serde_json::Value = serde_json::from_str(&text).expect("test schedule is JSON");
    for phase in json["phases"].as_array_mut().expect("phases") {
        for level in phase["levels"].as_array_mut().expect("levels") {
            let level = level.as_object_mut().expect("a level object");
            level.entry("damping").or_insert(serde_json::Value::Null);
        }
    }
    Schedule::from_json_str(&json.to_string())
        .unwrap_or_else(|e| panic!("test schedule is valid: {e:?}"))
}

/// The humanoid simulator at its initial posture on the ground.
pub fn simulator(model: &Model) -> Simulator {
    let options = SimOptions {
        period: 0.005,
        ..SimOptions::for_model(model)
    };
    let mut sim = Simulator::new(model.clone(), options).expect("simulator builds");
    sim.place_on_ground();
    sim
}

/// The joint values of the SRDF state `state` of `models/humanoid30/humanoid30.srdf`.
pub fn srdf_state(model: &Model, state: &str) -> Vec<(JointId, f64)> {
    let text = std::fs::read_to_string(repo_path("models/humanoid30/humanoid30.srdf"))
        .expect("the SRDF is readable");
    let document = roxmltree::Document::parse(&text).expect("the SRDF is XML");
    let node = document
        .descendants()
        .find(|n| n.has_tag_name("group_state") && n.attribute("name") == Some(state))
        .unwrap_or_else(|| panic!("the SRDF has no state `{state}`"));
    node.children()
        .filter(|n| n.has_tag_name("joint"))
        .map(|n| {
            let name = n.attribute("name").expect("joint name");
            let value: f64 = n.attribute("value").expect("joint value").parse().unwrap();
            (model.joint_id(name).expect("SRDF joint in the URDF"), value)
        })
        .collect()
}

/// The humanoid simulator at rest in `schedule`'s start stance with the posture `joints`.
pub fn simulator_at(model: &Model, schedule: &Schedule, joints: &[(JointId, f64)]) -> Simulator {
    let (q, v) = stance_for(model, schedule, joints).expect("the start stance is valid");
    let mut sim = simulator(model);
    sim.set_state(&q, &v).expect("the start state is valid");
    sim
}

/// Runs `schedule` in the simulator from the SRDF's `half_sitting` posture, writing the log to
/// `log` when given, calling `observe(sample, sim_feet)` every cycle.
pub fn run_half_sitting<O, W>(
    model: &Model,
    schedule: &Schedule,
    trajectories: &Trajectories,
    log: Option<&mut W>,
    observe: O,
) -> RunSummary
where
    O: FnMut(&CycleSample, [Vector3<f64>; 2]),
    W: std::io::Write,
{
    let sim = simulator_at(model, schedule, &srdf_state(model, "half_sitting"));
    run_on(
        model,
        schedule,
        trajectories,
        sim,
        RunOptions::default(),
        ControllerOptions::default(),
        log,
        observe,
    )
}

/// Runs `schedule` on `sim` with `options`, calling `observe(sample, sim_feet)` every cycle with
/// the simulator's sole positions.
#[allow(clippy::too_many_arguments)]
pub fn run_on<O, W>(
    model: &Model,
    schedule: &Schedule,
    trajectories: &Trajectories,
    mut sim: Simulator,
    options: RunOptions,
    controller_options: ControllerOptions,
    log: Option<&mut W>,
    mut observe: O,
) -> RunSummary
where
    O: FnMut(&CycleSample, [Vector3<f64>; 2]),
    W: std::io::Write,
{
    let mut controller = Controller::new(model.clone(), schedule, trajectories, controller_options)
        .expect("controller builds");
    let stop = AtomicBool::new(false);
    let mut feet_model = sot_model::dynamics::Data::new(model);
    let (l, r) = (
        model.frame_id("l_sole").unwrap(),
        model.frame_id("r_sole").unwrap(),
    );
    let summary = run(
        &mut controller,
        &mut sim,
        schedule,
        options,
        log,
        &stop,
        |sample| {
            sot_model::dynamics::forward_kinematics_positions(
                model,
                &mut feet_model,
                &sample.state.q,
            );
            let feet = [
                sot_model::dynamics::frame_placement(model, &feet_model, l).translation,
                sot_model::dynamics::frame_placement(model, &feet_model, r).translation,
            ];
            observe(sample, feet)
        },
    )
    .expect("run completes");
    println!("{summary}");
    summary
}

/// Runs `schedule` in the simulator, calling `observe(sample, sim_feet)` every cycle with the
/// simulator's sole positions.
pub fn run_in_sim<O>(model: &Model, schedule: &Schedule, observe: O) -> RunSummary
where
    O: FnMut(&CycleSample, [Vector3<f64>; 2]),
{
    run_in_sim_with(model, schedule, RunOptions::default(), observe)
}

/// [`run_in_sim`] with run options (the command mode, for example).
pub fn run_in_sim_with<O>(
    model: &Model,
    schedule: &Schedule,
    options: RunOptions,
    observe: O,
) -> RunSummary
where
    O: FnMut(&CycleSample, [Vector3<f64>; 2]),
{
    run_on(
        model,
        schedule,
        &Trajectories::default(),
        simulator(model),
        options,
        ControllerOptions::default(),
        None::<&mut std::io::Sink>,
        observe,
    )
}

/// `schedule` with `frame` added to its frame table and set as the frame of task `task_name`.
pub fn with_frame(schedule: &Schedule, model: &Model, frame: &str, task_name: &str) -> Schedule {
    let mut json: serde_json::Value =
        serde_json::from_str(&schedule.to_json_string()).expect("schedule JSON");
    let id = model.frame_id(frame).expect("frame exists").0;
    let entry = serde_json::json!({"name": frame, "index": id});
    let frames = json["frames"].as_array_mut().expect("frames table");
    frames.push(entry.clone());
    frames.sort_by_key(|f| f["index"].as_u64());
    // The text form writes each task once, in the top-level table; phases index it.
    for t in json["tasks"].as_array_mut().expect("tasks table") {
        if t["name"] == task_name {
            t["feature"]["frame"] = entry.clone();
        }
    }
    for phase in json["phases"].as_array_mut().expect("phases") {
        for level in phase["levels"].as_array_mut().expect("levels") {
            for t in level["tasks"].as_array_mut().expect("tasks") {
                if t["name"] == task_name {
                    t["feature"]["frame"] = entry.clone();
                }
            }
        }
    }
    Schedule::from_json_str(&json.to_string()).expect("schedule is valid")
}
