//! The start posture of `robot { srdf, start }`: the schedule records the SRDF state, and the
//! compiler evaluates frame targets in that posture with the soles on the ground.

use sot_runtime::dynamics::{self, Data};
use sot_runtime::model::{BaseKind, Model};
use sot_runtime::schedule::Generator;
use sot_tests::{compile_file, workspace_root};

/// How closely the compiled frame target must match the forward kinematics, m.
const POSITION_TOL: f64 = 1e-12;

#[test]
fn frame_targets_are_taken_in_the_start_posture_standing_on_the_soles() {
    let piece = workspace_root().join("tests/schedule/start_half_sitting.sot");
    let (compiled, _) = compile_file(&piece);
    let schedule = compiled.schedule.expect("the piece compiles");
    let start: Vec<(&str, f64)> = schedule
        .robot
        .start
        .iter()
        .map(|entry| (entry.joint.name.as_str(), entry.value))
        .collect();
    assert_eq!(start.len(), 10, "every joint of `half_sitting`");
    assert!(start.contains(&("l_knee", 0.8727)));
    assert!(schedule
        .robot
        .start
        .windows(2)
        .all(|pair| pair[0].joint.index < pair[1].joint.index));

    let urdf = std::fs::read_to_string(workspace_root().join("models/humanoid30/humanoid30.urdf"))
        .expect("the humanoid's URDF");
    let (model, _) = Model::from_urdf_str(&urdf, BaseKind::FreeFlyer).expect("a model");
    let mut data = Data::new(&model);
    let mut q = model.neutral();
    let mut chest_at = |q: &_| {
        dynamics::forward_kinematics_positions(&model, &mut data, q);
        dynamics::update_frame_placements(&model, &mut data);
        let sole = data.oMf[model.frame_id("l_sole").expect("l_sole").0]
            .translation
            .z;
        let mut chest = data.oMf[model.frame_id("chest_pitch_link").expect("chest").0].translation;
        chest.z -= sole;
        chest
    };
    let neutral_chest = chest_at(&q);
    for (name, value) in &start {
        let joint = model.joint_id(name).expect("a joint of the URDF");
        q[model.joint(joint).idx_q] = *value;
    }
    let start_chest = chest_at(&q);
    let target = schedule.phases[0]
        .levels
        .iter()
        .flat_map(|level| &level.tasks)
        .find(|task| task.name == "torso")
        .map(|task| match &task.reference.generator {
            Generator::Constant { value } => value.clone(),
            other => panic!("a constant target, not {other:?}"),
        })
        .expect("the torso task");
    for axis in 0..3 {
        assert!(
            (target[axis] - start_chest[axis]).abs() < POSITION_TOL,
            "axis {axis}: {} against {}",
            target[axis],
            start_chest[axis]
        );
    }
    assert!(
        neutral_chest.z - start_chest.z > 0.05,
        "half sitting lowers the chest: {} then {}",
        neutral_chest.z,
        start_chest.z
    );
    let damping: Vec<Option<f64>> = schedule.phases[0]
        .levels
        .iter()
        .map(|l| l.damping)
        .collect();
    assert_eq!(damping, vec![None, Some(0.05), None, Some(0.001)]);
}
