//! Derived frames: frames with a rigid offset that a schedule adds to the model at start-up
//! (`Schedule::add_derived_frames`, `Model::add_frame`). Their placements are checked against
//! nalgebra's isometries, independently of the runtime's `Se3`.

#![allow(non_snake_case)]

use sot_testkit as common_models;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use sot_model::dynamics::{forward_kinematics_positions, frame_placement, Data};
use sot_model::model::FrameId;
use sot_schedule::robot::content_hash;
use sot_schedule::{DerivedFrame, FrameRef, ModelMismatch, RigidOffset, Schedule, SCHEMA_VERSION};

/// Agreement of placements with the independent computation, m or rad.
const TOL: f64 = 1e-12;

const KNEE_PAD: RigidOffset = RigidOffset {
    translation: [0.02, -0.09, 0.0],
    rotation: [1.2, 0.0, 0.3],
};

fn schedule(model: &sot_model::model::Model, urdf: &[u8]) -> Schedule {
    let knee = model.frame_id("l_knee_link").expect("the knee link");
    let parent = FrameRef {
        name: "l_knee_link".into(),
        index: knee.0 as u32,
    };
    let text = format!(
        r#"{{"schema_version": {SCHEMA_VERSION},
        "robot": {{"urdf": "humanoid30.urdf", "sha256": "{}", "base": "free_flyer", "start": []}},
        "control_period": 0.005, "horizon": 1.0,
        "frames": [{{"name": "l_knee_link", "index": {}}}, {{"name": "l_sole", "index": {}}}],
        "derived_frames": [],
        "joints": [],
        "phases": [{{"start": 0.0, "end": 1.0, "flight": false, "contacts": [{{"name": "left_foot",
            "frame": {{"name": "l_sole", "index": {}}}, "shape": {{"kind": "point"}}, "friction": 0.8,
            "normal_force": {{"min": 0.0, "max": 800.0}}, "points": 1}}], "levels": []}}],
        "transitions": [], "footprints": []}}"#,
        content_hash(urdf),
        knee.0,
        model.frame_id("l_sole").expect("l_sole").0,
        model.frame_id("l_sole").expect("l_sole").0,
    );
    let mut schedule = Schedule::from_json_str(&text).expect("a valid schedule");
    schedule.derived_frames = vec![DerivedFrame {
        name: "by_the_knee".into(),
        index: model.frames().len() as u32,
        parent,
        offset: KNEE_PAD,
    }];
    schedule
}

fn iso(x: &sot_model::spatial::Se3) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(x.translation),
        UnitQuaternion::from_matrix(&x.rotation),
    )
}

#[test]
fn derived_frames_move_with_their_parent_at_their_offset() {
    let urdf = std::fs::read(common_models::repo_path(
        "models/humanoid30/humanoid30.urdf",
    ))
    .expect("the URDF");
    let mut model = common_models::humanoid();
    let count = model.frames().len();
    let schedule = schedule(&model, &urdf);
    schedule.validate().expect("valid with its derived frame");
    schedule
        .check_model(
            &urdf,
            |name| model.frame_id(name).map(|id| id.0 as u32),
            |name| model.joint_id(name).map(|id| id.0 as u32),
        )
        .expect("the tables match the model");
    schedule.add_derived_frames(&mut model).expect("added");
    schedule
        .add_derived_frames(&mut model)
        .expect("adding again keeps the frame");
    assert_eq!(model.frames().len(), count + 1);
    let pad = model.frame_id("by_the_knee").expect("found by name");
    assert_eq!(pad, FrameId(count));

    let mut data = Data::new(&model);
    let mut q = model.neutral();
    for (i, value) in q.iter_mut().enumerate().skip(7) {
        *value = 0.1 * (i as f64).sin();
    }
    forward_kinematics_positions(&model, &mut data, &q);
    let knee = model.frame_id("l_knee_link").expect("the knee");
    let X_WP = iso(&frame_placement(&model, &data, knee));
    let X_PF = Isometry3::from_parts(
        Translation3::from(Vector3::from(KNEE_PAD.translation)),
        UnitQuaternion::from_scaled_axis(Vector3::from(KNEE_PAD.rotation)),
    );
    let expected = X_WP * X_PF;
    let found = iso(&frame_placement(&model, &data, pad));
    assert!((found.translation.vector - expected.translation.vector).norm() < TOL);
    assert!(found.rotation.angle_to(&expected.rotation) < TOL);
}

#[test]
fn derived_frames_that_do_not_fit_the_model_are_refused() {
    let urdf = std::fs::read(common_models::repo_path(
        "models/humanoid30/humanoid30.urdf",
    ))
    .expect("the URDF");
    let mut model = common_models::humanoid();
    let mut clash = schedule(&model, &urdf);
    clash.derived_frames[0].name = "l_hand".into();
    assert!(matches!(
        clash.check_model(
            &urdf,
            |name| model.frame_id(name).map(|id| id.0 as u32),
            |name| model.joint_id(name).map(|id| id.0 as u32),
        ),
        Err(ModelMismatch::IndexMismatch {
            what: "derived frame",
            ..
        })
    ));
    let mut late = schedule(&model, &urdf);
    late.derived_frames[0].index += 3;
    assert!(late.validate().is_ok());
    assert!(matches!(
        late.add_derived_frames(&mut model),
        Err(ModelMismatch::IndexMismatch { .. })
    ));
    let mut unsorted = schedule(&model, &urdf);
    unsorted.derived_frames[0].index = 2;
    assert!(
        unsorted.validate().is_err(),
        "a derived index among the table's"
    );
}
