//! The measured quality of a retargeted trajectory, for `retarget.json`: position and
//! orientation errors against the scaled capture per frame and overall, the feet's sliding in
//! support and their penetration of the floor, joint-limit hits and velocity peaks.

use nalgebra::Vector3;
use sot_model::dynamics::{forward_kinematics_positions, frame_placement, Data};
use sot_model::model::{JointKind, Model};
use sot_model::spatial::log3;

use crate::contacts::{self, Stretch, Support, Thresholds};
use crate::mapping::Mapping;
use crate::Retargeted;

/// A joint within this distance (rad or m) of a bound is at its limit.
const AT_LIMIT: f64 = 1e-6;
/// A joint at its limit for longer than this (s) is reported as a stretch that could not be
/// retargeted.
const LONG_AT_LIMIT: f64 = 0.5;

/// The errors of one frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct FrameError {
    /// Mean position error of the position targets (m).
    pub position_mean: f64,
    /// Largest position error (m).
    pub position_max: f64,
    /// Mean orientation error of the orientation targets (rad).
    pub orientation_mean: f64,
    /// Largest orientation error (rad).
    pub orientation_max: f64,
}

/// A joint's limit hits.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct LimitHits {
    /// The joint.
    pub joint: String,
    /// Frames at a bound.
    pub frames: usize,
    /// The longest stretch at a bound (s).
    pub longest: f64,
}

/// A joint's velocity peak.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct VelocityPeak {
    /// The joint.
    pub joint: String,
    /// The largest speed (rad/s or m/s).
    pub peak: f64,
    /// The URDF's velocity limit (`null` when unbounded).
    pub limit: Option<f64>,
}

/// Everything measured of a retargeted trajectory.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Quality {
    /// The errors of every frame.
    pub frames: Vec<FrameError>,
    /// The errors over the whole capture: means of the means, max of the maxima.
    pub overall: FrameError,
    /// The left and right feet's support phases.
    pub supports: [Vec<Support>; 2],
    /// The stretches by stance.
    pub stretches: Vec<Stretch>,
    /// The largest horizontal displacement of a sole within one of its support phases (mm).
    pub foot_sliding_mm: f64,
    /// The deepest a sole goes below the floor (mm, 0 when never).
    pub ground_penetration_mm: f64,
    /// The joints that hit a bound, in model order.
    pub limit_hits: Vec<LimitHits>,
    /// The joints at a bound for longer than 0.5 s: what could not be retargeted.
    pub long_at_limit: Vec<String>,
    /// Every joint's velocity peak, in model order.
    pub velocity_peaks: Vec<VelocityPeak>,
    /// The sole positions of every frame, left and right (for the piece), (2 x nframes).
    #[serde(skip)]
    pub soles: [Vec<Vector3<f64>>; 2],
}

/// Measures `retargeted` against its goals.
pub fn measure(
    model: &Model,
    mapping: &Mapping,
    retargeted: &Retargeted,
    thresholds: &Thresholds,
) -> Quality {
    let mut data = Data::new(model);
    let nframes = retargeted.q.len();
    let dt = retargeted.frame_time;
    let mut frames = Vec::with_capacity(nframes);
    let mut soles = [Vec::with_capacity(nframes), Vec::with_capacity(nframes)];
    let mut yaws = [Vec::with_capacity(nframes), Vec::with_capacity(nframes)];
    for (f, q) in retargeted.q.iter().enumerate() {
        forward_kinematics_positions(model, &mut data, q);
        let goals = retargeted.goals.frame(f);
        let mut e = FrameError::default();
        let (mut np, mut no) = (0usize, 0usize);
        for (t, goal) in mapping.targets.iter().zip(goals) {
            let X_WF = frame_placement(model, &data, t.frame);
            if t.position_weight > 0.0 {
                let d = (goal.p_WF - (X_WF.translation + X_WF.rotation * t.point)).norm();
                e.position_mean += d;
                e.position_max = e.position_max.max(d);
                np += 1;
            }
            if t.orientation_weight > 0.0 {
                let d = log3(&(goal.R_WF * X_WF.rotation.transpose())).norm();
                e.orientation_mean += d;
                e.orientation_max = e.orientation_max.max(d);
                no += 1;
            }
        }
        e.position_mean /= np.max(1) as f64;
        e.orientation_mean /= no.max(1) as f64;
        frames.push(e);
        for side in 0..2 {
            let X = frame_placement(model, &data, mapping.feet[side]);
            soles[side].push(X.translation);
            yaws[side].push(X.rotation[(1, 0)].atan2(X.rotation[(0, 0)]));
        }
    }
    let count = nframes.max(1) as f64;
    let overall = FrameError {
        position_mean: frames.iter().map(|e| e.position_mean).sum::<f64>() / count,
        position_max: frames.iter().map(|e| e.position_max).fold(0.0, f64::max),
        orientation_mean: frames.iter().map(|e| e.orientation_mean).sum::<f64>() / count,
        orientation_max: frames.iter().map(|e| e.orientation_max).fold(0.0, f64::max),
    };
    let floor = soles
        .iter()
        .flatten()
        .map(|p| p.z)
        .fold(f64::INFINITY, f64::min)
        .max(0.0);
    let floor = if floor.is_finite() { floor } else { 0.0 };
    let supports = if nframes == 0 {
        [Vec::new(), Vec::new()]
    } else {
        [
            contacts::supports(&soles[0], &yaws[0], dt, floor, thresholds),
            contacts::supports(&soles[1], &yaws[1], dt, floor, thresholds),
        ]
    };
    let stretches = contacts::stretches(&supports[0], &supports[1], nframes);
    let mut sliding: f64 = 0.0;
    for side in 0..2 {
        for s in &supports[side] {
            let first = soles[side][s.start];
            for p in &soles[side][s.start..=s.end] {
                let d = p - first;
                sliding = sliding.max((d.x * d.x + d.y * d.y).sqrt());
            }
        }
    }
    let lowest = soles
        .iter()
        .flatten()
        .map(|p| p.z)
        .fold(f64::INFINITY, f64::min);
    let ground_penetration_mm = if lowest.is_finite() {
        (-lowest).max(0.0) * 1000.0
    } else {
        0.0
    };
    let mut limit_hits = Vec::new();
    let mut long_at_limit = Vec::new();
    let mut velocity_peaks = Vec::new();
    for joint in model.joints().iter().skip(1) {
        if joint.nq != 1 || matches!(joint.kind, JointKind::FreeFlyer) {
            continue;
        }
        let k = joint.idx_q;
        let (lo, hi) = (
            model.lower_position_limit()[k],
            model.upper_position_limit()[k],
        );
        let (mut hits, mut run, mut longest) = (0usize, 0usize, 0usize);
        for q in &retargeted.q {
            if lo < hi && (q[k] - lo < AT_LIMIT || hi - q[k] < AT_LIMIT) {
                hits += 1;
                run += 1;
                longest = longest.max(run);
            } else {
                run = 0;
            }
        }
        if hits > 0 {
            let longest = longest as f64 * dt;
            if longest > LONG_AT_LIMIT {
                long_at_limit.push(joint.name.clone());
            }
            limit_hits.push(LimitHits {
                joint: joint.name.clone(),
                frames: hits,
                longest,
            });
        }
        let peak = retargeted
            .q
            .windows(2)
            .map(|w| (w[1][k] - w[0][k]).abs() / dt)
            .fold(0.0, f64::max);
        let limit = model.velocity_limit()[joint.idx_v];
        velocity_peaks.push(VelocityPeak {
            joint: joint.name.clone(),
            peak,
            limit: limit.is_finite().then_some(limit),
        });
    }
    Quality {
        frames,
        overall,
        supports,
        stretches,
        foot_sliding_mm: sliding * 1000.0,
        ground_penetration_mm,
        limit_hits,
        long_at_limit,
        velocity_peaks,
        soles,
    }
}
