//! Scaling the capture to the robot, per segment from the rest poses, and the goals of the
//! targets at every frame: the scaled capture placed on the robot's floor, facing where the robot
//! faces at its start.

use nalgebra::{DVector, Matrix3, Vector3};
use sot_model::dynamics::{forward_kinematics_positions, frame_placement, Data};
use sot_model::model::Model;

use crate::capture::Capture;
use crate::mapping::Mapping;
use crate::solve::Goal;

/// A segment shorter than this (m) in the capture's rest pose has no scale of its own: it takes
/// the leg's scale.
const SHORTEST_SEGMENT: f64 = 1e-4;

/// The scaled capture: the goal of every target at every frame, and the scales used.
#[derive(Clone, Debug)]
pub struct Goals {
    /// The goals, frame-major, (nframes * ntargets).
    pub goals: Vec<Goal>,
    /// The number of targets.
    pub ntargets: usize,
    /// The scale of the legs, which also scales the root's path.
    pub leg_scale: f64,
    /// The scale of each target's segment, from its nearest mapped capture ancestor, (ntargets).
    pub segment_scales: Vec<f64>,
}

impl Goals {
    /// The goals of one frame, (ntargets).
    pub fn frame(&self, frame: usize) -> &[Goal] {
        &self.goals[frame * self.ntargets..(frame + 1) * self.ntargets]
    }
}

/// Scales the capture onto the robot at its rest configuration `q_rest` (nq; every capture joint
/// at rest is taken to match the robot there).
pub fn goals(model: &Model, q_rest: &DVector<f64>, capture: &Capture, mapping: &Mapping) -> Goals {
    let mut data = Data::new(model);
    forward_kinematics_positions(model, &mut data, q_rest);
    let X_rest: Vec<_> = mapping
        .targets
        .iter()
        .map(|t| frame_placement(model, &data, t.frame))
        .collect();
    // The robot's point of each target at rest: the frame's origin, or its point on the segment.
    let P_rest: Vec<Vector3<f64>> = mapping
        .targets
        .iter()
        .zip(&X_rest)
        .map(|(t, X)| X.translation + X.rotation * t.point)
        .collect();
    let n = capture.njoints();
    // The nearest mapped position target above each target, in the capture's tree.
    let parent_target: Vec<Option<usize>> = mapping
        .targets
        .iter()
        .map(|t| {
            let mut j = capture.parent[t.joint];
            while let Some(k) = j {
                if let Some(i) = mapping
                    .targets
                    .iter()
                    .position(|o| o.joint == k && o.position_weight > 0.0)
                {
                    return Some(i);
                }
                j = capture.parent[k];
            }
            None
        })
        .collect();
    let ratio = |i: usize, p: usize| {
        let robot = (P_rest[i] - P_rest[p]).norm();
        let human = (capture.p_rest[mapping.targets[i].joint]
            - capture.p_rest[mapping.targets[p].joint])
            .norm();
        (human > SHORTEST_SEGMENT).then(|| robot / human)
    };
    // The legs' scale: hip to ankle, robot over capture, averaged over the chains that have one.
    let mut leg = Vec::new();
    for &ankle in &mapping.ankles {
        if let Some(i) = mapping.targets.iter().position(|t| t.joint == ankle) {
            let mut k = i;
            while let Some(p) = parent_target[k] {
                if parent_target[p].is_none() {
                    break;
                }
                k = p;
            }
            let hip = k;
            let robot = (P_rest[i] - P_rest[hip]).norm();
            let human = (capture.p_rest[ankle] - capture.p_rest[mapping.targets[hip].joint]).norm();
            if human > SHORTEST_SEGMENT && hip != i {
                leg.push(robot / human);
            }
        }
    }
    let leg_scale = if leg.is_empty() {
        1.0
    } else {
        leg.iter().sum::<f64>() / leg.len() as f64
    };
    let segment_scales: Vec<f64> = (0..mapping.targets.len())
        .map(|i| {
            parent_target[i]
                .and_then(|p| ratio(i, p))
                .unwrap_or(leg_scale)
        })
        .collect();
    // Each capture joint takes the scale of the segment it lies on.
    let mut joint_scale = vec![leg_scale; n];
    for (i, t) in mapping.targets.iter().enumerate() {
        let stop = parent_target[i].map(|p| mapping.targets[p].joint);
        let mut j = Some(t.joint);
        while let Some(k) = j {
            if Some(k) == stop {
                break;
            }
            joint_scale[k] = segment_scales[i];
            j = capture.parent[k];
            if j.is_none() {
                joint_scale[k] = leg_scale;
            }
        }
    }
    for j in 0..n {
        if capture.parent[j].is_none() {
            joint_scale[j] = leg_scale;
        }
    }
    let nframes = capture.nframes();
    let mut scaled = vec![Vector3::zeros(); nframes * n];
    for f in 0..nframes {
        for j in 0..n {
            let p = capture.p_WJ[f * n + j];
            scaled[f * n + j] = match capture.parent[j] {
                Some(parent) => {
                    scaled[f * n + parent] + joint_scale[j] * (p - capture.p_WJ[f * n + parent])
                }
                None => leg_scale * p,
            };
        }
    }
    // The floor: the lowest ankle of the capture is at the robot's ankle height at rest.
    let ankle_height: f64 = {
        let heights: Vec<f64> = (0..2)
            .map(|side| {
                let sole = frame_placement(model, &data, mapping.feet[side])
                    .translation
                    .z;
                let ankle = mapping
                    .targets
                    .iter()
                    .position(|t| t.joint == mapping.ankles[side])
                    .map_or(sole, |i| P_rest[i].z);
                ankle - sole
            })
            .collect();
        heights.iter().sum::<f64>() / 2.0
    };
    let lowest = (0..nframes)
        .flat_map(|f| mapping.ankles.iter().map(move |&a| (f, a)))
        .map(|(f, a)| scaled[f * n + a].z)
        .fold(f64::INFINITY, f64::min);
    let root = (0..n).find(|&j| capture.parent[j].is_none()).unwrap_or(0);
    let pelvis = mapping
        .targets
        .iter()
        .position(|t| t.joint == root)
        .map(|i| P_rest[i])
        .unwrap_or_else(Vector3::zeros);
    let shift = if nframes > 0 {
        let first = scaled[root];
        Vector3::new(
            pelvis.x - first.x,
            pelvis.y - first.y,
            ankle_height - lowest,
        )
    } else {
        Vector3::zeros()
    };
    let mut goals = Vec::with_capacity(nframes * mapping.targets.len());
    for f in 0..nframes {
        for (i, t) in mapping.targets.iter().enumerate() {
            let R: Matrix3<f64> = capture.R_WJ[f * n + t.joint];
            goals.push(Goal {
                p_WF: scaled[f * n + t.joint] + shift + R * t.offset,
                R_WF: R * X_rest[i].rotation,
            });
        }
    }
    Goals {
        goals,
        ntargets: mapping.targets.len(),
        leg_scale,
        segment_scales,
    }
}
