//! The start posture of `robot { srdf, start }`: the schedule records the SRDF state, and a
//! frame target resolved in the start stance (the posture with the soles on the ground, as the
//! runtime starts) is the frame's position there.

use sot_model::dynamics::{self, Data};
use sot_model::model::{BaseKind, Model};
use sot_schedule::eval::{ReferenceSample, References};
use sot_schedule::sampled::Trajectories;
use sot_schedule::Generator;
use sot_tests::{compile_file, workspace_root};

/// How closely the compiled frame target must match the forward kinematics, m.
const POSITION_TOL: f64 = 1e-12;

#[test]
fn frame_targets_resolve_in_the_start_posture_standing_on_the_soles() {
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
    // The chest target is resolved when the task starts: from the start stance, it is the
    // chest's position there.
    let torso = schedule.phases[0]
        .levels
        .iter()
        .flat_map(|level| &level.tasks)
        .position(|task| task.name == "torso")
        .expect("the torso task");
    let Generator::Anchored { anchor, .. } = &schedule.phases[0]
        .levels
        .iter()
        .flat_map(|level| &level.tasks)
        .nth(torso)
        .expect("the torso task")
        .reference
        .generator
    else {
        panic!("a frame target is resolved when the task starts");
    };
    assert_eq!(anchor.kind_name(), "frame");
    let mut references = References::new(&schedule, &Trajectories::new()).expect("compiles");
    let mut q_stance = q.clone();
    let sole = {
        dynamics::forward_kinematics_positions(&model, &mut data, &q_stance);
        dynamics::update_frame_placements(&model, &mut data);
        data.oMf[model.frame_id("l_sole").expect("l_sole").0]
            .translation
            .z
    };
    q_stance[2] -= sole;
    dynamics::forward_kinematics_positions(&model, &mut data, &q_stance);
    dynamics::update_frame_placements(&model, &mut data);
    let placements = data.oMf.clone();
    let values = |_: usize, out: &mut [f64]| out.fill(0.0);
    let frames = |frame: usize| placements[frame];
    references.enter_phase(0, &mut (values, frames));
    let mut sample = ReferenceSample::new(3);
    references.evaluate(0, torso, 1.0, &mut sample);
    for axis in 0..3 {
        assert!(
            (sample.value[axis] - start_chest[axis]).abs() < POSITION_TOL,
            "axis {axis}: {} against {}",
            sample.value[axis],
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
