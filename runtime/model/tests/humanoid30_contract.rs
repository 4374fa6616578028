//! The humanoid model keeps the names, sizes and physical figures that the other parts of sot
//! code against (the shared contract of `models/humanoid30/humanoid30.urdf`).

#![allow(non_snake_case)]

use sot_testkit as common_models;

use nalgebra::DVector;
use sot_model::dynamics::{self, Data};
use sot_model::model::{BaseKind, JointKind, Shape};

const LEG: [&str; 6] = [
    "hip_yaw",
    "hip_roll",
    "hip_pitch",
    "knee",
    "ankle_pitch",
    "ankle_roll",
];
const ARM: [&str; 7] = [
    "shoulder_pitch",
    "shoulder_roll",
    "shoulder_yaw",
    "elbow",
    "wrist_yaw",
    "wrist_pitch",
    "gripper",
];

#[test]
fn joints_and_frames_have_the_contract_names() {
    let model = common_models::humanoid();
    let mut names: Vec<String> = ["chest_yaw", "chest_pitch", "neck_yaw", "neck_pitch"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    for side in ["l", "r"] {
        names.extend(LEG.iter().map(|j| format!("{side}_{j}")));
        names.extend(ARM.iter().map(|j| format!("{side}_{j}")));
    }
    assert_eq!(names.len(), 30);
    for name in &names {
        let id = model
            .joint_id(name)
            .unwrap_or_else(|| panic!("joint `{name}` is missing"));
        assert!(matches!(model.joint(id).kind, JointKind::Revolute { .. }));
        assert_eq!(model.joint(id).child_link, format!("{name}_link"));
        assert!(model.frame_id(&format!("{name}_link")).is_some());
    }
    assert_eq!((model.nq(), model.nv()), (37, 36));
    assert_eq!(model.joints()[1].name, "root_joint");
    assert_eq!(model.joints()[1].child_link, "base_link");
    for frame in [
        "l_sole",
        "r_sole",
        "l_hand",
        "r_hand",
        "gaze",
        "imu",
        "l_ankle_ft",
        "r_ankle_ft",
        "l_wrist_ft",
        "r_wrist_ft",
    ] {
        assert!(
            model.frame_id(frame).is_some(),
            "frame `{frame}` is missing"
        );
        assert!(model.frame_id(&format!("{frame}_joint")).is_some());
    }
}

#[test]
fn figures_are_those_of_an_hrp2_class_robot() {
    let model = common_models::humanoid();
    assert!((model.total_mass() - 58.0).abs() < 1e-9);
    let mut data = Data::new(&model);
    let q = model.neutral();
    dynamics::forward_kinematics_positions(&model, &mut data, &q);
    let at = |name: &str| dynamics::frame_placement(&model, &data, model.frame_id(name).unwrap());
    let (l_sole, r_sole) = (at("l_sole"), at("r_sole"));
    let ankle = at("l_ankle_roll_link");
    assert!((ankle.translation.z - l_sole.translation.z - 0.105).abs() < 1e-12);
    assert!((l_sole.translation.y - r_sole.translation.y - 0.12).abs() < 1e-12);
    // Standing height: sole to the top of the head sphere.
    let head = model
        .collisions()
        .iter()
        .find(|g| g.link == "neck_pitch_link")
        .expect("a head shape");
    let Shape::Sphere { radius } = head.shape else {
        panic!("the head is a sphere")
    };
    let head_centre = dynamics::geometry_placement(&data, head).translation;
    let height = head_centre.z + radius - l_sole.translation.z;
    assert!((1.50..1.58).contains(&height), "height {height}");
    // Feet: 0.23 m x 0.13 m boxes.
    let foot = model
        .collisions()
        .iter()
        .find(|g| g.link == "l_ankle_roll_link")
        .unwrap();
    assert!(matches!(foot.shape, Shape::Box { size } if size.x == 0.23 && size.y == 0.13));
}

#[test]
fn every_joint_has_finite_limits_and_every_body_a_collision_shape() {
    let (model, warnings) = sot_model::model::Model::from_urdf_file(
        common_models::repo_path("models/humanoid30/humanoid30.urdf"),
        BaseKind::FreeFlyer,
    )
    .unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    for joint in model.joints().iter().skip(2) {
        let (iq, iv) = (joint.idx_q, joint.idx_v);
        assert!(model.lower_position_limit()[iq] < model.upper_position_limit()[iq]);
        assert!(
            model.upper_position_limit()[iq].is_finite() && model.velocity_limit()[iv].is_finite()
        );
        assert!(model.effort_limit()[iv] > 0.0 && model.effort_limit()[iv].is_finite());
        assert!(
            model
                .collisions()
                .iter()
                .any(|g| g.link == joint.child_link),
            "{}",
            joint.name
        );
    }
    // The neutral standing pose is statically consistent: gravity torques on the base equal
    // the weight.
    let mut data = Data::new(&model);
    let g = dynamics::gravity(&model, &mut data, &model.neutral()).clone();
    let weight = DVector::from_column_slice(&g.as_slice()[0..3]).norm();
    assert!((weight - 58.0 * 9.81).abs() < 1e-9);
}
