//! Frame tasks in the simulator, in double support, measured from the simulator's state: the
//! waist (free-flyer base) orientation held at its initial value, and a right-hand position
//! moving ±5 cm at 0.5 Hz from a bent-elbow posture.

use crate::scenario_support;

use nalgebra::Vector3;
use scenario_support::{double_support, humanoid, posture, run_in_sim, task, with_frame};
use sot_model::model::Model;

/// Largest horizontal foot displacement allowed (m).
const SLIP_MAX: f64 = 1e-3;
/// Largest RMS waist orientation error (rad).
const WAIST_RMS_MAX: f64 = 5e-3;
/// Largest waist orientation error in any cycle (rad).
const WAIST_ERROR_MAX: f64 = 1e-2;
/// Time after which the ZMP must stay strictly inside the inset support polygon (s); the first
/// cycles after the simulator's settling reach the edge.
const SETTLE_TIME: f64 = 0.1;
/// Largest RMS hand position error (m).
const REACH_RMS_MAX: f64 = 1e-2;
/// Elbow angle of the hand scenario (rad): the neutral straight arm is a singular configuration
/// for vertical hand motion, where the strict-priority task demands unbounded accelerations.
const ELBOW_BENT: f64 = -0.8;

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
            format!(
                r#"{{"tasks": [{}, {waist}], "limits": [], "damping": null}}"#,
                com_hold()
            ),
            format!(
                r#"{{"tasks": [{}], "limits": [], "damping": null}}"#,
                posture(&model, 10.0)
            ),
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

#[test]
fn humanoid_moves_its_right_hand_from_a_bent_elbow_posture() {
    use sot_control::controller::{Controller, ControllerOptions};
    use sot_model::dynamics::{forward_kinematics_positions, frame_placement, Data};
    let model = humanoid();
    let mut sim = scenario_support::simulator(&model);
    let mut q = sim.q().clone();
    for name in ["r_elbow", "l_elbow"] {
        q[model.joints()[model.joint_id(name).expect("elbow").0].idx_q] = ELBOW_BENT;
    }
    sim.set_state(&q, &nalgebra::DVector::zeros(model.nv()))
        .expect("state is valid");
    sim.place_on_ground();
    let mut data = Data::new(&model);
    forward_kinematics_positions(&model, &mut data, sim.q());
    let hand = model.frame_id("r_hand").expect("hand frame");
    let p0 = frame_placement(&model, &data, hand).translation;
    let component = |value: f64, amplitude: f64| {
        format!(
            r#"{{"op": "sum", "terms": [{{"op": "const", "value": {value:?}}},
                {{"op": "sin", "amplitude": {amplitude:?}, "frequency": 0.5, "phase": 0.0}}]}}"#
        )
    };
    let reach = task(
        "reach",
        &format!(
            r#"{{"kind": "position", "frame": {}, "axes": ["x", "y", "z"]}}"#,
            frame_ref(&model, "r_hand")
        ),
        30.0,
        &format!(
            r#"{{"kind": "expression", "components": [{}, {}, {}]}}"#,
            component(p0.x, 0.05),
            component(p0.y, 0.0),
            component(p0.z, 0.05)
        ),
    );
    let schedule = double_support(
        &model,
        4.0,
        &[
            format!(
                r#"{{"tasks": [{}], "limits": [], "damping": null}}"#,
                com_hold()
            ),
            format!(r#"{{"tasks": [{reach}], "limits": [], "damping": null}}"#),
            format!(
                r#"{{"tasks": [{}], "limits": [], "damping": null}}"#,
                posture(&model, 10.0)
            ),
        ],
    );
    let mut controller = Controller::new(
        model.clone(),
        &schedule,
        &Default::default(),
        ControllerOptions::default(),
    )
    .expect("controller builds");
    let stop = std::sync::atomic::AtomicBool::new(false);
    let soles = [
        model.frame_id("l_sole").expect("left sole"),
        model.frame_id("r_sole").expect("right sole"),
    ];
    let mut feet_data = Data::new(&model);
    let mut start: Option<[Vector3<f64>; 2]> = None;
    let (mut slip, mut min_margin): (f64, f64) = (0.0, f64::INFINITY);
    let summary = sot_control::run::run(
        &mut controller,
        &mut sim,
        &schedule,
        Default::default(),
        None::<&mut std::io::Sink>,
        &stop,
        |sample| {
            forward_kinematics_positions(&model, &mut feet_data, &sample.state.q);
            let feet = soles.map(|f| frame_placement(&model, &feet_data, f).translation);
            let feet0 = *start.get_or_insert(feet);
            for (now, then) in feet.iter().zip(&feet0) {
                slip = slip.max((now - then).xy().norm());
            }
            if sample.zmp_margin.is_finite() {
                min_margin = min_margin.min(sample.zmp_margin);
            }
        },
    )
    .expect("run completes");
    println!("{summary}");
    println!("foot slip {slip:.3e} m, ZMP margin {min_margin:.4} m");
    assert!(!summary.fell, "the robot fell: {:?}", summary.fall);
    assert!((summary.duration - 4.0).abs() < 1e-9);
    assert!(slip < SLIP_MAX, "foot slip {slip} m");
    assert!(
        min_margin > 0.0,
        "ZMP left the support polygon by {} m",
        -min_margin
    );
    let reach = summary
        .tasks
        .iter()
        .find(|t| t.name == "reach")
        .expect("the reach task is summarised");
    assert!(reach.rms < REACH_RMS_MAX, "hand RMS error {} m", reach.rms);
}
