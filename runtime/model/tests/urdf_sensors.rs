//! The sensors a URDF declares, read into `Model::sensors`: Gazebo's `<gazebo reference>` tags
//! (humanoid30, Talos's IMU) and iDynTree's `<sensor><parent joint>` (iCub), each on its frame;
//! a sensor on a link or joint the URDF lacks is a warning and left out.

use sot_model::model::{BaseKind, Model, ModelWarning, SensorKind};

/// The sensors of `model` as (name, kind, frame name).
fn sensors(model: &Model) -> Vec<(String, SensorKind, String)> {
    model
        .sensors()
        .iter()
        .map(|s| {
            (
                s.name.clone(),
                s.kind,
                model.frames()[s.frame.0].name.clone(),
            )
        })
        .collect()
}

#[test]
fn humanoid30_declares_its_imus_and_its_ankle_and_wrist_force_sensors() {
    let model = sot_testkit::humanoid();
    let imu = SensorKind::Imu;
    let ft = SensorKind::ForceTorque;
    let expected: Vec<(String, SensorKind, String)> = [
        ("imu", imu, "imu"),
        ("chest_imu", imu, "chest_imu"),
        ("l_ankle_ft", ft, "l_ankle_ft"),
        ("r_ankle_ft", ft, "r_ankle_ft"),
        ("l_wrist_ft", ft, "l_wrist_ft"),
        ("r_wrist_ft", ft, "r_wrist_ft"),
    ]
    .iter()
    .map(|(n, k, f)| (n.to_string(), *k, f.to_string()))
    .collect();
    assert_eq!(sensors(&model), expected);
}

#[test]
fn published_robots_declare_their_sensors_in_gazebo_or_idyntree_tags() {
    let icub = sot_testkit::load("models/public/icub/icub.urdf", BaseKind::FreeFlyer);
    let feet: Vec<(String, SensorKind, String)> = sensors(&icub)
        .into_iter()
        .filter(|(name, _, _)| name.contains("foot"))
        .collect();
    // Both tags name the sensor on the joint `l_foot_ft_sensor` (iDynTree's first, in document
    // order of the robot's children); each is read once per tag.
    assert!(
        feet.iter().any(|(n, k, f)| n == "l_foot_ft_sensor"
            && *k == SensorKind::ForceTorque
            && f == "l_foot_ft_sensor"),
        "{feet:?}"
    );
    let talos = sot_testkit::load(
        "models/public/talos/talos_reduced.urdf",
        BaseKind::FreeFlyer,
    );
    let imus: Vec<_> = sensors(&talos)
        .into_iter()
        .filter(|(_, k, _)| *k == SensorKind::Imu)
        .collect();
    assert_eq!(
        imus,
        [(
            "imu_sensor".to_string(),
            SensorKind::Imu,
            "imu_link".to_string()
        )]
    );
}

#[test]
fn a_sensor_on_a_missing_link_is_a_warning_and_left_out() {
    let xml = r#"<?xml version="1.0"?>
<robot name="r">
  <link name="base"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <gazebo reference="bse"><sensor name="imu" type="imu"/></gazebo>
  <gazebo reference="base"><sensor name="camera" type="camera"/></gazebo>
  <sensor name="ft" type="force_torque"><parent link="base"/></sensor>
</robot>
"#;
    let (model, warnings) = Model::from_urdf_str(xml, BaseKind::Fixed).expect("loads");
    assert_eq!(
        sensors(&model),
        [(
            "ft".to_string(),
            SensorKind::ForceTorque,
            "base".to_string()
        )],
        "the camera is not the dynamics' business"
    );
    let warned: Vec<String> = warnings.iter().map(|w| w.to_string()).collect();
    assert!(
        warnings.iter().any(|w| matches!(
            w,
            ModelWarning::SensorFrame { sensor, reference, at }
                if sensor == "imu" && reference == "bse" && at.line == Some(4)
        )),
        "{warned:?}"
    );
}
