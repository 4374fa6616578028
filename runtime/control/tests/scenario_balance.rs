//! Balance scenarios of the controller, measured in the simulator: standing still for 10 s, and
//! a ±5 cm lateral CoM sway at 0.5 Hz in double support, both from the SRDF's `half_sitting`
//! posture (the straight-legged neutral posture is singular for the contact constraints).

use crate::scenario_support;

use nalgebra::Vector3;
use scenario_support::{double_support, humanoid, posture, run_half_sitting, srdf_state, task};
use sot_model::dynamics::{com, Data};
use sot_schedule::sampled::Trajectories;

/// Largest horizontal foot displacement allowed while standing (m).
const SLIP_MAX: f64 = 1e-3;
/// Largest CoM drift allowed while standing (m).
const COM_DRIFT_MAX: f64 = 1e-3;
/// Largest RMS lateral CoM tracking error of the sway after its first second (m).
const SWAY_RMS_MAX: f64 = 5e-3;
/// No log.
const NO_LOG: Option<&mut std::io::Sink> = None;

fn stand_schedule(model: &sot_model::model::Model) -> sot_schedule::Schedule {
    let com_task = task(
        "com",
        r#"{"kind": "com", "axes": ["x", "y"]}"#,
        30.0,
        r#"{"kind": "initial"}"#,
    );
    double_support(
        model,
        10.0,
        &[
            format!(r#"{{"tasks": [{com_task}], "limits": [], "damping": null}}"#),
            format!(
                r#"{{"tasks": [{}], "limits": [], "damping": null}}"#,
                posture(model, 10.0)
            ),
        ],
    )
}

/// `runtime/control/tests/scenario_support/stand.schedule.json`, the schedule `sotc run` examples use,
/// is the one this test runs; `SOT_WRITE_SCENARIOS=1` rewrites it.
#[test]
fn the_committed_stand_schedule_is_the_tested_one() {
    let path =
        scenario_support::repo_path("runtime/control/tests/scenario_support/stand.schedule.json");
    let text = stand_schedule(&humanoid()).to_json_string();
    if std::env::var_os("SOT_WRITE_SCENARIOS").is_some() {
        std::fs::write(&path, &text).unwrap();
    }
    let committed = std::fs::read_to_string(&path).expect("the stand schedule is committed");
    assert_eq!(
        committed, text,
        "rerun with SOT_WRITE_SCENARIOS=1 and review the diff"
    );
}

#[test]
fn humanoid_stands_still_ten_seconds_with_feet_and_com_still() {
    let model = humanoid();
    let schedule = stand_schedule(&model);
    let mut start: Option<(Vector3<f64>, [Vector3<f64>; 2])> = None;
    let (mut slip, mut drift): (f64, f64) = (0.0, 0.0);
    let summary = run_half_sitting(
        &model,
        &schedule,
        &Trajectories::default(),
        NO_LOG,
        |sample, feet| {
            let (com0, feet0) = *start.get_or_insert((sample.com, feet));
            for (now, then) in feet.iter().zip(&feet0) {
                slip = slip.max((now - then).xy().norm());
            }
            drift = drift.max((sample.com - com0).norm());
        },
    );
    println!("foot slip {:.3e} m, CoM drift {:.3e} m", slip, drift);
    assert!(!summary.fell, "the robot fell: {:?}", summary.fall);
    assert!((summary.duration - 10.0).abs() < 1e-9);
    assert!(slip < SLIP_MAX, "foot slip {slip} m");
    assert!(drift < COM_DRIFT_MAX, "CoM drift {drift} m");
    assert!(summary.min_zmp_margin.unwrap() > 0.0);
}

#[test]
fn humanoid_sways_its_com_five_centimetres_at_half_a_hertz() {
    let model = humanoid();
    let mut data = Data::new(&model);
    let stance = double_support(&model, 10.0, &[]);
    let sim = scenario_support::simulator_at(&model, &stance, &srdf_state(&model, "half_sitting"));
    let c0 = *com(&model, &mut data, sim.q());
    let sway = task(
        "sway",
        r#"{"kind": "com", "axes": ["y"]}"#,
        30.0,
        &format!(
            r#"{{"kind": "expression", "components": [{{"op": "sum", "terms": [
                {{"op": "const", "value": {:?}}},
                {{"op": "sin", "amplitude": 0.05, "frequency": 0.5, "phase": 0.0}}]}}]}}"#,
            c0.y
        ),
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
            format!(r#"{{"tasks": [{sway}, {hold}], "limits": [], "damping": null}}"#),
            format!(
                r#"{{"tasks": [{}], "limits": [], "damping": null}}"#,
                posture(&model, 10.0)
            ),
        ],
    );
    let (mut sum_sq, mut count, mut min_margin) = (0.0, 0usize, f64::INFINITY);
    let summary = run_half_sitting(
        &model,
        &schedule,
        &Trajectories::default(),
        NO_LOG,
        |sample, _| {
            let reference = c0.y + 0.05 * (2.0 * std::f64::consts::PI * 0.5 * sample.t).sin();
            if sample.t >= 1.0 {
                sum_sq += (sample.com.y - reference).powi(2);
                count += 1;
            }
            if sample.zmp_margin.is_finite() {
                min_margin = min_margin.min(sample.zmp_margin);
            }
        },
    );
    let rms = (sum_sq / count as f64).sqrt();
    println!("sway RMS {rms:.3e} m, min ZMP margin {min_margin:.4} m");
    assert!(!summary.fell, "the robot fell: {:?}", summary.fall);
    assert!((summary.duration - 10.0).abs() < 1e-9);
    assert!(rms < SWAY_RMS_MAX, "CoM tracking RMS {rms} m");
    assert!(
        min_margin > 0.0,
        "ZMP left the support polygon by {} m",
        -min_margin
    );
}
