//! A frame task on the free-flyer base in the simulator: the waist orientation held at its
//! initial value in double support, measured from the simulator's state.

#[path = "scenario_support/mod.rs"]
mod scenario_support;

use nalgebra::Vector3;
use scenario_support::{double_support, humanoid, posture, run_in_sim, task};
use sot_runtime::model::Model;

/// Largest horizontal foot displacement allowed (m).
const SLIP_MAX: f64 = 1e-3;
/// Largest RMS waist orientation error (rad).
const WAIST_RMS_MAX: f64 = 5e-3;
/// Largest waist orientation error in any cycle (rad).
const WAIST_ERROR_MAX: f64 = 1e-2;
/// Time after which the ZMP must stay strictly inside the inset support polygon (s); the first
/// cycles after the simulator's settling reach the edge.
const SETTLE_TIME: f64 = 0.1;

fn frame_ref(model: &Model, name: &str) -> String {
    let id = model.frame_id(name).expect("frame exists").0;
    format!(r#"{{"name": "{name}", "index": {id}}}"#)
}

fn com_hold() -> String {
    task(
        "com",
        r#"{"kind": "com", "axes": ["x", "y"]}"#,
        30.0,
        r#"{"kind": "initial"}"#,
    )
}

/// `schedule` with `frame` added to its frame table and set as the frame of task `task_name`.
fn with_frame(
    schedule: &sot_runtime::schedule::Schedule,
    model: &Model,
    frame: &str,
    task_name: &str,
) -> sot_runtime::schedule::Schedule {
    let mut json: serde_json::Value =
        serde_json::from_str(&schedule.to_json_string()).expect("schedule JSON");
    let id = model.frame_id(frame).expect("frame exists").0;
    let entry = serde_json::json!({"name": frame, "index": id});
    let frames = json["frames"].as_array_mut().expect("frames table");
    frames.push(entry.clone());
    frames.sort_by_key(|f| f["index"].as_u64());
    for phase in json["phases"].as_array_mut().expect("phases") {
        for level in phase["levels"].as_array_mut().expect("levels") {
            for t in level["tasks"].as_array_mut().expect("tasks") {
                if t["name"] == task_name {
                    t["feature"]["frame"] = entry.clone();
                }
            }
        }
    }
    sot_runtime::schedule::Schedule::from_json_str(&json.to_string()).expect("schedule is valid")
}

#[test]
fn humanoid_holds_its_waist_orientation_in_double_support() {
    let model = humanoid();
    let waist = task(
        "waist",
        &format!(
            r#"{{"kind": "orientation", "frame": {}, "axes": ["rx", "ry", "rz"]}}"#,
            frame_ref(&model, "r_hand")
        ),
        30.0,
        r#"{"kind": "initial"}"#,
    );
    let schedule = double_support(
        &model,
        3.0,
        &[
            format!(r#"{{"tasks": [{}, {waist}], "limits": []}}"#, com_hold()),
            format!(r#"{{"tasks": [{}], "limits": []}}"#, posture(&model, 10.0)),
        ],
    );
    let schedule = with_frame(&schedule, &model, "base_link", "waist");
    let mut start: Option<[Vector3<f64>; 2]> = None;
    let (mut slip, mut min_margin): (f64, f64) = (0.0, f64::INFINITY);
    let summary = run_in_sim(&model, &schedule, |sample, feet| {
        let feet0 = *start.get_or_insert(feet);
        for (now, then) in feet.iter().zip(&feet0) {
            slip = slip.max((now - then).xy().norm());
        }
        if sample.t >= SETTLE_TIME && sample.zmp_margin.is_finite() {
            min_margin = min_margin.min(sample.zmp_margin);
        }
    });
    println!("foot slip {slip:.3e} m, ZMP margin after {SETTLE_TIME} s {min_margin:.4} m");
    assert!(!summary.fell, "the robot fell: {:?}", summary.fall);
    assert!((summary.duration - 3.0).abs() < 1e-9);
    assert!(slip < SLIP_MAX, "foot slip {slip} m");
    assert!(
        min_margin > 0.0,
        "ZMP left the support polygon by {} m",
        -min_margin
    );
    let waist = summary
        .tasks
        .iter()
        .find(|t| t.name == "waist")
        .expect("the waist task is summarised");
    assert_eq!(waist.cycles, summary.cycles);
    assert!(
        waist.rms < WAIST_RMS_MAX,
        "waist RMS error {} rad",
        waist.rms
    );
    assert!(waist.max < WAIST_ERROR_MAX, "waist error {} rad", waist.max);
}
