//! The start state of a run: the schedule's start posture, standing on the soles of the first
//! phase's contacts, at rest.
//!
//! The stance is the one the compiler evaluates compile-time values at (`initial` of a frame,
//! `above(...)`): the base at the world origin in x and y, levelled (`sot_model::dynamics::level_base`: the base
//! orientation, with no yaw, that puts the plane contacts' soles flat, the least-squares best
//! when they disagree), lowered so that the lowest of the first contacts' frames is at height
//! zero. A residual tilt beyond [`MAX_SOLE_TILT`] is refused.

use nalgebra::DVector;

use sot_model::dynamics::{frame_placement, level_base, Data};
use sot_model::model::{BaseKind, FrameId, JointId, JointKind, Model};

use super::RunError;
use sot_schedule::contact::ContactShape;
use sot_schedule::Schedule;

/// The largest residual tilt (rad) of a plane contact's frame from the ground plane once the
/// base is levelled; beyond it the sole would start on an edge (5 mrad is 0.5 mm over a 10 cm
/// half-sole).
pub const MAX_SOLE_TILT: f64 = 5e-3;

/// The angle between the `z` axis of the frame `frame` and the vertical (rad), in `data`'s
/// kinematics.
pub(crate) fn sole_tilt(model: &Model, data: &Data, frame: FrameId) -> f64 {
    frame_placement(model, data, frame).rotation[(2, 2)]
        .clamp(-1.0, 1.0)
        .acos()
}

/// The robot at rest in the posture `joints` (joint, value), every other joint at zero, with a
/// free-flyer base lowered so that the lowest of `soles` is at height zero. `soles` are the
/// frames of the first phase's contacts; `flat` the subset that are plane contacts, whose z axis
/// must be vertical. Returns `(q, v)`, (nq) and (nv).
pub fn stance(
    model: &Model,
    joints: &[(JointId, f64)],
    soles: &[FrameId],
    flat: &[FrameId],
) -> Result<(DVector<f64>, DVector<f64>), RunError> {
    let mut q = model.neutral();
    for &(joint, value) in joints {
        let Some(j) = model.joints().get(joint.0) else {
            return Err(RunError::StartJoint {
                joint: format!("#{}", joint.0),
                reason: "the model has no joint with this index".to_string(),
            });
        };
        if j.nq != 1 || j.kind == JointKind::FreeFlyer {
            return Err(RunError::StartJoint {
                joint: j.name.clone(),
                reason: "only one-degree-of-freedom joints take a start value".to_string(),
            });
        }
        if !value.is_finite() {
            return Err(RunError::StartJoint {
                joint: j.name.clone(),
                reason: format!("its start value `{value}` is not finite"),
            });
        }
        q[j.idx_q] = value;
    }
    if let Some(frame) = soles
        .iter()
        .chain(flat)
        .find(|f| f.0 >= model.frames().len())
    {
        return Err(RunError::StartFrame {
            index: frame.0,
            frames: model.frames().len(),
        });
    }
    if model.base() == BaseKind::FreeFlyer && !soles.is_empty() {
        let mut data = Data::new(model);
        level_base(model, &mut data, &mut q, flat);
        for &frame in flat {
            let tilt = sole_tilt(model, &data, frame);
            if tilt > MAX_SOLE_TILT {
                return Err(RunError::StartTilted {
                    frame: model.frame(frame).name.clone(),
                    tilt,
                    others: flat
                        .iter()
                        .filter(|&&other| other != frame)
                        .map(|&other| model.frame(other).name.clone())
                        .collect::<Vec<_>>()
                        .join("`, `"),
                });
            }
        }
        // Lower the base along the vertical so that the lowest sole touches the ground.
        let lowest = soles
            .iter()
            .map(|&frame| frame_placement(model, &data, frame).translation.z)
            .fold(f64::INFINITY, f64::min);
        q[model.joints()[1].idx_q + 2] -= lowest;
    }
    Ok((q, DVector::zeros(model.nv())))
}

/// The state a run of `schedule` starts in: the schedule's start posture (`robot.start`; the
/// neutral posture when empty), with the soles of the first phase's contacts flat on the ground
/// at height zero, at rest. Returns `(q, v)`, (nq) and (nv).
pub fn start_state(
    model: &Model,
    schedule: &Schedule,
) -> Result<(DVector<f64>, DVector<f64>), RunError> {
    let joints: Vec<(JointId, f64)> = schedule
        .robot
        .start
        .iter()
        .map(|value| (JointId(value.joint.index as usize), value.value))
        .collect();
    stance_for(model, schedule, &joints)
}

/// [`stance`] on the frames of the first phase's contacts of `schedule`.
pub fn stance_for(
    model: &Model,
    schedule: &Schedule,
    joints: &[(JointId, f64)],
) -> Result<(DVector<f64>, DVector<f64>), RunError> {
    let contacts = schedule
        .phases
        .first()
        .map(|p| &p.contacts[..])
        .unwrap_or(&[]);
    let frame = |c: &sot_schedule::contact::Contact| FrameId(c.frame.index as usize);
    let soles: Vec<FrameId> = contacts.iter().map(frame).collect();
    let flat: Vec<FrameId> = contacts
        .iter()
        .filter(|c| matches!(c.shape, ContactShape::Plane { .. }))
        .map(frame)
        .collect();
    stance(model, joints, &soles, &flat)
}

#[cfg(test)]
mod tests {
    use super::*;
    use sot_model::dynamics::forward_kinematics_positions;
    use sot_model::model::BaseKind;

    const URDF: &str = include_str!("../../../../models/humanoid30/humanoid30.urdf");

    fn humanoid() -> Model {
        Model::from_urdf_str(URDF, BaseKind::FreeFlyer).unwrap().0
    }

    #[test]
    fn bent_knees_lower_the_base_and_keep_the_soles_on_the_ground() {
        let model = humanoid();
        let soles = [
            model.frame_id("l_sole").unwrap(),
            model.frame_id("r_sole").unwrap(),
        ];
        let joints: Vec<(JointId, f64)> = [
            ("l_hip_pitch", -0.5),
            ("l_knee", 0.9),
            ("l_ankle_pitch", -0.4),
            ("r_hip_pitch", -0.5),
            ("r_knee", 0.9),
            ("r_ankle_pitch", -0.4),
        ]
        .iter()
        .map(|&(name, value)| (model.joint_id(name).unwrap(), value))
        .collect();
        let (straight, _) = stance(&model, &[], &soles, &soles).unwrap();
        let (q, v) = stance(&model, &joints, &soles, &soles).unwrap();
        assert!(v.iter().all(|&x| x == 0.0));
        assert!(q[2] < straight[2] - 0.05, "{} vs {}", q[2], straight[2]);
        assert_eq!((q[0], q[1], q[6]), (0.0, 0.0, 1.0));
        let mut data = Data::new(&model);
        forward_kinematics_positions(&model, &mut data, &q);
        for sole in soles {
            let z = frame_placement(&model, &data, sole).translation.z;
            assert!(z.abs() < 1e-12, "sole at {z}");
        }
    }

    #[test]
    fn one_tilted_sole_is_levelled_by_the_base() {
        let model = humanoid();
        let soles = [model.frame_id("l_sole").unwrap()];
        let knee = model.joint_id("l_knee").unwrap();
        let (q, _) = stance(&model, &[(knee, 0.5)], &soles, &soles).unwrap();
        let mut data = Data::new(&model);
        forward_kinematics_positions(&model, &mut data, &q);
        let X_WS = frame_placement(&model, &data, soles[0]);
        assert!((X_WS.rotation.column(2).z - 1.0).abs() < 1e-12);
        assert!(X_WS.translation.z.abs() < 1e-12);
    }

    #[test]
    fn two_soles_tilted_alike_are_levelled_and_apart_are_refused() {
        let model = humanoid();
        let soles = [
            model.frame_id("l_sole").unwrap(),
            model.frame_id("r_sole").unwrap(),
        ];
        let roll = |side: &str, value: f64| {
            (
                model.joint_id(&format!("{side}_ankle_roll")).unwrap(),
                value,
            )
        };
        // Both ankles rolled by 3 mrad: the base rolls back, both soles flat.
        let (q, _) = stance(
            &model,
            &[roll("l", 0.003), roll("r", 0.003)],
            &soles,
            &soles,
        )
        .unwrap();
        let mut data = Data::new(&model);
        forward_kinematics_positions(&model, &mut data, &q);
        for sole in soles {
            let z = frame_placement(&model, &data, sole).rotation.column(2).z;
            assert!((z - 1.0).abs() < 1e-12, "{z}");
        }
        // Opposite rolls of 3 mrad each: the least-squares base is level, each sole tilted by
        // 3 mrad, within the tolerance.
        let (q, _) = stance(
            &model,
            &[roll("l", 0.003), roll("r", -0.003)],
            &soles,
            &soles,
        )
        .unwrap();
        let mut data = Data::new(&model);
        let tilt = level_base(&model, &mut data, &mut q.clone(), &soles);
        assert!((tilt - 0.003).abs() < 1e-9, "{tilt}");
        // Opposite rolls of 20 mrad: refused.
        let error =
            stance(&model, &[roll("l", 0.02), roll("r", -0.02)], &soles, &soles).unwrap_err();
        assert!(
            matches!(&error, RunError::StartTilted { tilt, .. } if (tilt - 0.02).abs() < 1e-9),
            "{error:?}"
        );
    }

    #[test]
    fn a_tilted_sole_is_refused() {
        let model = humanoid();
        let soles = [
            model.frame_id("l_sole").unwrap(),
            model.frame_id("r_sole").unwrap(),
        ];
        let knee = model.joint_id("l_knee").unwrap();
        let error = stance(&model, &[(knee, 0.5)], &soles, &soles).unwrap_err();
        assert!(
            matches!(&error, RunError::StartTilted { frame, .. } if frame == "l_sole"),
            "{error:?}"
        );
    }

    #[test]
    fn a_base_joint_is_refused() {
        let model = humanoid();
        let error = stance(&model, &[(JointId(1), 0.0)], &[], &[]).unwrap_err();
        assert!(matches!(error, RunError::StartJoint { .. }), "{error:?}");
    }
}
