//! A schedule's activation-time reference on a derived frame, run physically in the simulator:
//! the humanoid in double support lifts a point 8 cm beyond its right palm (a derived frame)
//! by 4 cm from wherever that point is when the task starts (`initial` plus a ramp).

use crate::scenario_support;

use nalgebra::DVector;
use scenario_support::{double_support, humanoid, posture, task};
use sot_control::controller::{Controller, ControllerOptions};
use sot_model::dynamics::{forward_kinematics_positions, frame_placement, Data};
use sot_schedule::{DerivedFrame, Feature, FrameRef, RigidOffset};

/// The lift asked of the point, m.
const LIFT: f64 = 0.04;
/// How far the point may end from its target, m (it ends within 0.1 mm when this was written).
const END_ERROR_MAX: f64 = 2e-3;
/// A bent elbow, away from the straight-arm singularity, rad.
const ELBOW_BENT: f64 = -0.8;

#[test]
fn an_offset_point_rises_from_where_it_was_when_its_task_started() {
    let model = humanoid();
    let mut sim = scenario_support::simulator(&model);
    let mut q = sim.q().clone();
    for name in ["r_elbow", "l_elbow"] {
        q[model.joints()[model.joint_id(name).expect("elbow").0].idx_q] = ELBOW_BENT;
    }
    sim.set_state(&q, &DVector::zeros(model.nv()))
        .expect("state is valid");
    sim.place_on_ground();

    let lift = format!(
        r#"{{"kind": "anchored", "anchor": {{"kind": "initial"}}, "plus": {{"kind": "expression",
            "components": [{{"op": "const", "value": 0.0}}, {{"op": "const", "value": 0.0}},
            {{"op": "product", "factors": [{{"op": "const", "value": {LIFT:?}}},
            {{"op": "ramp", "start": 0.0, "duration": 1.5, "law": "min_jerk"}}]}}]}}}}"#
    );
    let hand_index = model.frame_id("r_hand").expect("the right palm").0;
    let reach = task(
        "reach",
        &format!(
            r#"{{"kind": "position", "frame": {{"name": "r_hand", "index": {hand_index}}}, "axes": ["x", "y", "z"]}}"#
        ),
        30.0,
        &lift,
    );
    let com = task(
        "com",
        r#"{"kind": "com", "axes": ["x", "y"]}"#,
        30.0,
        r#"{"kind": "initial"}"#,
    );
    let mut schedule = double_support(
        &model,
        3.0,
        &[
            format!(r#"{{"tasks": [{com}], "limits": [], "damping": null}}"#),
            format!(r#"{{"tasks": [{reach}], "limits": [], "damping": null}}"#),
            format!(
                r#"{{"tasks": [{}], "limits": [], "damping": null}}"#,
                posture(&model, 10.0)
            ),
        ],
    );
    let hand = model.frame_id("r_hand").expect("the right palm");
    let fingertips = FrameRef {
        name: "fingertips".into(),
        index: model.frames().len() as u32,
    };
    schedule.derived_frames.push(DerivedFrame {
        name: fingertips.name.clone(),
        index: fingertips.index,
        parent: FrameRef {
            name: "r_hand".into(),
            index: hand.0 as u32,
        },
        offset: RigidOffset {
            translation: [0.0, 0.0, 0.08],
            rotation: [0.0; 3],
        },
    });
    for level in &mut schedule.phases[0].levels {
        for task in &mut level.tasks {
            if let Feature::Position { frame, .. } = &mut task.feature {
                *frame = fingertips.clone();
            }
        }
    }
    schedule
        .validate()
        .expect("the schedule with its derived frame is valid");

    let mut measured = model.clone();
    schedule
        .add_derived_frames(&mut measured)
        .expect("the derived frame fits the model");
    let point = measured.frame_id("fingertips").expect("the derived frame");
    let mut data = Data::new(&measured);
    forward_kinematics_positions(&measured, &mut data, sim.q());
    let start = frame_placement(&measured, &data, point).translation;

    let mut controller = Controller::new(
        model.clone(),
        &schedule,
        &Default::default(),
        ControllerOptions::default(),
    )
    .expect("the controller adds the derived frame");
    let stop = std::sync::atomic::AtomicBool::new(false);
    let mut last = start;
    let summary = sot_control::run::run(
        &mut controller,
        &mut sim,
        &schedule,
        Default::default(),
        None::<&mut std::io::Sink>,
        &stop,
        |sample| {
            forward_kinematics_positions(&measured, &mut data, &sample.state.q);
            last = frame_placement(&measured, &data, point).translation;
        },
    )
    .expect("the run completes");
    println!("{summary}");
    assert!(!summary.fell, "the robot fell: {:?}", summary.fall);
    let target = start + nalgebra::Vector3::new(0.0, 0.0, LIFT);
    let error = (last - target).norm();
    println!(
        "point rose {:.4} m, ends {error:.4} m from its target",
        last.z - start.z
    );
    assert!(
        error < END_ERROR_MAX,
        "the point ends {error} m from its target"
    );
    assert!(last.z - start.z > 0.5 * LIFT, "the point did not rise");
}
