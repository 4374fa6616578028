//! Round trips with known truth: humanoid30 moved through known joint trajectories, written as
//! BVH in several exporters' styles (channel orders, units, up axes, 3 or 6 channels), read
//! back, retargeted with the built-in mapping and compared with the truth.

mod support;

use sot_retarget::{retarget, Capture, CaptureOptions, LengthUnit, MappingSpec, UpAxis};
use support::{dance_motion, humanoid30, known_motion, write_bvh, Style, CMU, MIXAMO, SIX};

/// Largest error of a joint angle against the truth (rad): the file's nine-digit degrees and
/// the velocity regularisation leave about 1e-5; 1e-3 rad is far below what a dancer's joint
/// needs and far above rounding.
const JOINT_TOLERANCE: f64 = 1e-3;
/// Largest error of a target's position against the capture (m) when the capture is the
/// robot itself: 1 mm.
const POSITION_TOLERANCE: f64 = 1e-3;
/// Largest error of a target's orientation (rad).
const ORIENTATION_TOLERANCE: f64 = 2e-3;

fn round_trip(style: Style, unit: LengthUnit, up: UpAxis) {
    let model = humanoid30();
    let dt = 1.0 / 120.0;
    let truth = known_motion(&model, 240, dt);
    round_trip_of(&model, &truth, dt, style, unit, up);
}

fn round_trip_of(
    model: &sot_model::model::Model,
    truth: &[nalgebra::DVector<f64>],
    dt: f64,
    style: Style,
    unit: LengthUnit,
    up: UpAxis,
) {
    let model = model.clone();
    let text = write_bvh(&model, truth, dt, style);
    let capture = Capture::from_bvh(&text, "truth.bvh", &CaptureOptions::default())
        .expect("the written capture reads back");
    assert_eq!(
        (capture.unit, capture.up),
        (unit, up),
        "units and up axis detected"
    );
    let mapping = MappingSpec::built_in("humanoid30")
        .expect("built in")
        .resolve(&model, &capture)
        .expect("the built-in mapping finds the common names");
    let out = retarget(&model, &capture, &mapping, &model.neutral(), &mut |_, _| {});
    let quality = sot_retarget::quality::measure(
        &model,
        &mapping,
        &out,
        &sot_retarget::contacts::Thresholds::default(),
    );
    let worst_frame = (0..quality.frames.len())
        .max_by(|&a, &b| {
            quality.frames[a]
                .position_max
                .total_cmp(&quality.frames[b].position_max)
        })
        .unwrap_or(0);
    assert!(
        quality.overall.position_max < POSITION_TOLERANCE,
        "{style:?}: position error {} m at frame {worst_frame}",
        quality.overall.position_max
    );
    assert!(
        quality.overall.position_max < POSITION_TOLERANCE,
        "{style:?}: position error {} m",
        quality.overall.position_max
    );
    assert!(
        quality.overall.orientation_max < ORIENTATION_TOLERANCE,
        "{style:?}: orientation error {} rad",
        quality.overall.orientation_max
    );
    let mut worst = (0.0, String::new(), 0);
    for (f, (q, q_true)) in out.q.iter().zip(truth).enumerate() {
        for joint in model.joints().iter().skip(2) {
            // The wrists and grippers move no target: the mapping cannot see them.
            if joint.name.contains("wrist") || joint.name.contains("gripper") {
                continue;
            }
            let e = (q[joint.idx_q] - q_true[joint.idx_q]).abs();
            if e > worst.0 {
                worst = (e, joint.name.clone(), f);
            }
        }
    }
    assert!(
        worst.0 < JOINT_TOLERANCE,
        "{style:?}: joint `{}` off by {} rad at frame {}",
        worst.1,
        worst.0,
        worst.2
    );
}

#[test]
fn a_cmu_style_capture_in_inches_with_y_up_round_trips() {
    round_trip(CMU, LengthUnit::Inch, UpAxis::Y);
}

#[test]
fn a_mixamo_style_capture_in_centimetres_round_trips() {
    round_trip(MIXAMO, LengthUnit::Centimetre, UpAxis::Y);
}

#[test]
fn a_capture_with_six_channels_everywhere_in_metres_with_z_up_round_trips() {
    round_trip(SIX, LengthUnit::Metre, UpAxis::Z);
}

#[test]
fn the_synthetic_dance_round_trips() {
    let model = humanoid30();
    let dt = 1.0 / 60.0;
    let truth = dance_motion(&model, dt);
    round_trip_of(
        &model,
        &truth,
        dt,
        MIXAMO,
        LengthUnit::Centimetre,
        UpAxis::Y,
    );
}
