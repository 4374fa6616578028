//! The whole chain on loaded inputs, as `sotc retarget` runs it: retarget every frame, measure,
//! find where the robot stands at the start, write the piece and the report. No IO: the caller
//! reads the inputs and writes the files of [`Output::written`].

use nalgebra::{DVector, Vector3};
use serde_json::json;
use sot_model::dynamics::{forward_kinematics_positions, frame_placement, level_base, Data};
use sot_model::model::Model;

use crate::contacts::Thresholds;
use crate::piece::{RobotPaths, Written};
use crate::quality::Quality;
use crate::{Capture, Mapping, Retargeted};

/// What the chain needs.
#[derive(Clone, Debug)]
pub struct Request<'a> {
    /// The robot, with a free-flyer base.
    pub model: &'a Model,
    /// The capture (already cut to its window).
    pub capture: &'a Capture,
    /// The mapping, resolved.
    pub mapping: &'a Mapping,
    /// The start posture (nq): an SRDF state on the neutral configuration.
    pub q_start: DVector<f64>,
    /// Where the piece finds the robot.
    pub robot: RobotPaths,
    /// The capture's file name, for the piece's comments and the report.
    pub source: String,
}

/// What the chain gives.
#[derive(Clone, Debug)]
pub struct Output {
    /// The retargeted trajectory.
    pub retargeted: Retargeted,
    /// Its measured quality.
    pub quality: Quality,
    /// The piece's files and what it does not perform as captured.
    pub written: Written,
    /// `retarget.json` (without the speed, which the caller measures).
    pub report: serde_json::Value,
}

/// Where the soles stand at the start (left, right): the start posture levelled on its soles,
/// the lowest sole on the floor, as the compiler's nominal stance.
pub fn start_soles(model: &Model, mapping: &Mapping, q_start: &DVector<f64>) -> [Vector3<f64>; 2] {
    let mut data = Data::new(model);
    let mut stance = q_start.clone();
    level_base(model, &mut data, &mut stance, &mapping.feet);
    let lowest = mapping
        .feet
        .iter()
        .map(|&f| frame_placement(model, &data, f).translation.z)
        .fold(f64::INFINITY, f64::min);
    if lowest.is_finite() {
        stance[2] -= lowest;
    }
    forward_kinematics_positions(model, &mut data, &stance);
    [
        frame_placement(model, &data, mapping.feet[0]).translation,
        frame_placement(model, &data, mapping.feet[1]).translation,
    ]
}

/// Runs the chain; `progress` is called after each frame with the frames done and the total.
pub fn run(request: &Request, progress: &mut dyn FnMut(usize, usize)) -> Output {
    let Request {
        model,
        capture,
        mapping,
        ..
    } = *request;
    let retargeted = crate::retarget(model, capture, mapping, &model.neutral(), progress);
    let quality = crate::quality::measure(model, mapping, &retargeted, &Thresholds::default());
    let soles = start_soles(model, mapping, &request.q_start);
    let written = crate::piece::write(
        model,
        mapping,
        &retargeted.q,
        retargeted.frame_time,
        &quality,
        &request.q_start,
        soles,
        &request.robot,
        &request.source,
    );
    let report = json!({
        "capture": request.source,
        "frames": retargeted.q.len(),
        "frame_time": retargeted.frame_time,
        "unit": capture.unit,
        "up": capture.up,
        "mapping": mapping.file,
        "leg_scale": retargeted.goals.leg_scale,
        "error": quality.overall,
        "per_frame": quality.frames,
        "supports": { "left": quality.supports[0], "right": quality.supports[1] },
        "stretches": quality.stretches,
        "foot_sliding_mm": quality.foot_sliding_mm,
        "ground_penetration_mm": quality.ground_penetration_mm,
        "limit_hits": quality.limit_hits,
        "long_at_limit": quality.long_at_limit,
        "velocity_peaks": quality.velocity_peaks,
        "single_supports": written.lifts,
        "walks": written.walks,
        "kept_in_double_support": written.kept,
    });
    Output {
        retargeted,
        quality,
        written,
        report,
    }
}
