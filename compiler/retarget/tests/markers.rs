//! Marker captures with known truth: the C3D reader on files of every processor type and
//! storage (written and checked by `fixtures/markers/make_c3d.py` with the `c3d` package), and
//! round trips of humanoid30's known motion through marker CSV and C3D, and of a skeleton with
//! human proportions, back onto the robot.

mod support;

use nalgebra::{DVector, Vector3};
use sot_model::model::{BaseKind, Model};
use sot_retarget::{c3d, marker_csv, markers, retarget, Capture, CaptureOptions, LengthUnit};
use sot_retarget::{Mapping, MappingSpec, UpAxis};
use support::markers::{
    human_factor, human_urdf, marker_mapping, marker_motion, markers_of, markers_of_set,
    plug_in_gait_set, write_csv, CsvStyle, Frames,
};
use support::{humanoid30, write_bvh, HUMANOID30, MIXAMO};

/// Largest error (mm) of a point stored as a 16-bit integer at the fixtures' scale of 0.1 mm:
/// half a step, and rounding of the truth's fourth decimal.
const INT_TOLERANCE: f64 = 0.051;
/// Largest error (mm) of a point stored as a float: a single's precision at 2 m is 1e-4 mm.
const FLOAT_TOLERANCE: f64 = 1e-3;
/// Largest error of a joint angle against the truth (rad), as for the BVH round trips: the
/// velocity regularisation and the files' rounding leave far less.
const JOINT_TOLERANCE: f64 = 1e-3;
/// Largest error of a target's position against its goal (m): 1 mm.
const POSITION_TOLERANCE: f64 = 1e-3;
/// Largest error of a target's orientation against its goal (rad).
const ORIENTATION_TOLERANCE: f64 = 2e-3;
/// An elbow within this angle of straight (rad) leaves the upper arm's yaw and the wrist's yaw
/// apart ill-seen: the two axes are within 0.2 rad of one line, and the fit lags there.
const STRAIGHT_ELBOW: f64 = 0.2;
/// Largest error of a segment's scale against the truth: the file's rounding of the offsets.
const SCALE_TOLERANCE: f64 = 1e-6;
/// Frames of the marker round trips, at `DT`: the calibration pose, the blend into the motion,
/// and a second of motion.
const NFRAMES: usize = 150;
const DT: f64 = 1.0 / 60.0;

fn fixture(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/markers")
        .join(name)
}

#[test]
fn every_c3d_variant_reads_the_known_trajectory() {
    let truth_text = std::fs::read_to_string(fixture("variants_truth.csv")).expect("truth");
    let truth = marker_csv::read(&truth_text, "variants_truth.csv").expect("the truth reads");
    assert_eq!(truth.unit, Some(LengthUnit::Millimetre));
    for processor in ["intel", "dec", "mips"] {
        for storage in ["int", "float"] {
            let name = format!("variant_{processor}_{storage}.c3d");
            let bytes = std::fs::read(fixture(&name)).expect("fixture");
            let read = c3d::read(&bytes, &name).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(read.names, ["A", "B", "C"], "{name}");
            assert_eq!(read.unit, Some(LengthUnit::Millimetre), "{name}");
            assert!((read.frame_time - 0.01).abs() < 1e-9, "{name}");
            assert_eq!(read.nframes(), truth.nframes(), "{name}");
            let tolerance = if storage == "int" {
                INT_TOLERANCE
            } else {
                FLOAT_TOLERANCE
            };
            for (k, (a, b)) in read.p.iter().zip(&truth.p).enumerate() {
                if b.x.is_nan() {
                    assert!(a.x.is_nan(), "{name}: point {k} is not seen");
                } else {
                    let e = (a - b).amax();
                    assert!(e < tolerance, "{name}: point {k} off by {e} mm");
                }
            }
        }
    }
}

/// The known motion and its markers.
fn known(model: &Model) -> (Vec<DVector<f64>>, Vec<String>, Frames) {
    let truth = marker_motion(model, NFRAMES, DT);
    let (names, frames) = markers_of(model, &truth);
    (truth, names, frames)
}

#[test]
fn the_committed_marker_fixtures_hold_the_known_motion() {
    let model = humanoid30();
    let (_, names, frames) = known(&model);
    let style = CsvStyle {
        unit: 1.0,
        unit_name: Some("m"),
        y_up: false,
    };
    let text = write_csv(&names, &frames, DT, style);
    let path = fixture("robot_markers.csv");
    if std::env::var_os("SOT_WRITE_FIXTURES").is_some() {
        std::fs::write(&path, &text).expect("write the fixture");
    }
    let committed = std::fs::read_to_string(&path).expect("fixture");
    assert!(
        committed == text,
        "`robot_markers.csv` is not the known motion: regenerate it with SOT_WRITE_FIXTURES=1, then run make_c3d.py"
    );
    let bytes = std::fs::read(fixture("robot_markers.c3d")).expect("fixture");
    let read = c3d::read(&bytes, "robot_markers.c3d").expect("the c3d package's file reads");
    assert_eq!(read.names, names);
    assert_eq!(read.unit, Some(LengthUnit::Millimetre));
    assert!((read.frame_time - DT).abs() < 1e-6);
    let worst = read
        .p
        .iter()
        .zip(frames.iter().flatten())
        .map(|(a, b)| (a - b * 1000.0).amax())
        .fold(0.0, f64::max);
    assert!(worst < FLOAT_TOLERANCE, "the C3D is off by {worst} mm");
}

fn marker_spec() -> MappingSpec {
    MappingSpec::parse(&marker_mapping(), "markers.toml").expect("the test mapping parses")
}

/// Retargets `capture` onto humanoid30 and checks every joint against `truth` (wrists
/// included: the hand triads see them), and the targets against their goals.
fn check_round_trip(
    what: &str,
    capture: &Capture,
    mapping: &Mapping,
    truth: &[DVector<f64>],
    wrists: bool,
) {
    let model = humanoid30();
    let out = retarget(&model, capture, mapping, &model.neutral(), &mut |_, _| {});
    let quality = sot_retarget::quality::measure(
        &model,
        mapping,
        &out,
        &sot_retarget::contacts::Thresholds::default(),
    );
    assert!(
        quality.overall.position_max < POSITION_TOLERANCE,
        "{what}: position error {} m",
        quality.overall.position_max
    );
    assert!(
        quality.overall.orientation_max < ORIENTATION_TOLERANCE,
        "{what}: orientation error {} rad",
        quality.overall.orientation_max
    );
    let mut worst = (0.0, String::new(), 0);
    for (f, (q, q_true)) in out.q.iter().zip(truth).enumerate() {
        for joint in model.joints().iter().skip(2) {
            if joint.name.contains("gripper") || (!wrists && joint.name.contains("wrist")) {
                continue;
            }
            // With the elbow straight, the upper arm's yaw and the wrist's yaw turn about one
            // axis: only their sum is seen (and the hand's orientation checks it).
            let side = &joint.name[..2];
            if joint.name.ends_with("_yaw")
                && (side == "l_" || side == "r_")
                && !joint.name.contains("hip")
            {
                let elbow =
                    model.joints()[model.joint_id(&format!("{side}elbow")).expect("elbow").0].idx_q;
                if q_true[elbow].abs() < STRAIGHT_ELBOW {
                    continue;
                }
            }
            let e = (q[joint.idx_q] - q_true[joint.idx_q]).abs();
            if e > worst.0 {
                worst = (e, joint.name.clone(), f);
            }
        }
    }
    println!(
        "{what}: position error max {:.3} mm, orientation error max {:.5} rad, joint error max {:.5} rad (`{}`)",
        quality.overall.position_max * 1e3,
        quality.overall.orientation_max,
        worst.0,
        worst.1
    );
    assert!(
        worst.0 < JOINT_TOLERANCE,
        "{what}: joint `{}` off by {} rad at frame {}",
        worst.1,
        worst.0,
        worst.2
    );
}

#[test]
fn markers_in_metres_with_z_up_round_trip() {
    let model = humanoid30();
    let (truth, names, frames) = known(&model);
    let style = CsvStyle {
        unit: 1.0,
        unit_name: Some("m"),
        y_up: false,
    };
    let text = write_csv(&names, &frames, DT, style);
    let read = marker_csv::read(&text, "truth.csv").expect("reads");
    let made = markers::capture(&marker_spec(), &model, &read, &CaptureOptions::default())
        .expect("the mapping finds the markers");
    assert_eq!(
        (made.capture.unit, made.capture.up),
        (LengthUnit::Metre, UpAxis::Z)
    );
    check_round_trip("metres, z up", &made.capture, &made.mapping, &truth, true);
}

#[test]
fn markers_in_millimetres_with_y_up_and_gaps_round_trip() {
    let model = humanoid30();
    let (truth, names, mut frames) = known(&model);
    // The left knee's marker is not seen for five frames: its gap is filled linearly, which
    // over 83 ms of smooth motion stays within the tolerances.
    let knee = names.iter().position(|n| n == "LKNE").expect("LKNE");
    let style = CsvStyle {
        unit: 0.001,
        unit_name: None,
        y_up: true,
    };
    for frame in frames.iter_mut().skip(100).take(5) {
        frame[knee] = Vector3::repeat(f64::NAN);
    }
    let text = write_csv(&names, &frames, DT, style).replace("NaN", "");
    let read = marker_csv::read(&text, "truth.csv").expect("reads");
    let made = markers::capture(&marker_spec(), &model, &read, &CaptureOptions::default())
        .expect("the mapping finds the markers");
    assert_eq!(
        (made.capture.unit, made.capture.up),
        (LengthUnit::Millimetre, UpAxis::Y),
        "unit and up axis detected"
    );
    assert_eq!(made.filled, [("LKNE".to_string(), 5)]);
    // The knee is checked loosely where its marker's gap was filled, exactly elsewhere.
    let out = retarget(
        &model,
        &made.capture,
        &made.mapping,
        &model.neutral(),
        &mut |_, _| {},
    );
    for (f, (q, q_true)) in out.q.iter().zip(&truth).enumerate() {
        let knee = model.joints()[model.joint_id("l_knee").expect("knee").0].idx_q;
        let tolerance = if (100..105).contains(&f) {
            FILLED_KNEE_TOLERANCE
        } else {
            JOINT_TOLERANCE
        };
        assert!(
            (q[knee] - q_true[knee]).abs() < tolerance,
            "frame {f}: the left knee is off by {} rad",
            (q[knee] - q_true[knee]).abs()
        );
    }
}

/// Largest error of the left knee (rad) where its marker's gap was filled: a straight line
/// through 83 ms of a knee swinging at about 1 rad/s² bends from the truth by a few mm.
const FILLED_KNEE_TOLERANCE: f64 = 0.05;

#[test]
fn a_c3d_written_by_the_c3d_package_round_trips() {
    let model = humanoid30();
    let (truth, _, _) = known(&model);
    let bytes = std::fs::read(fixture("robot_markers.c3d")).expect("fixture");
    let read = c3d::read(&bytes, "robot_markers.c3d").expect("reads");
    let made = markers::capture(&marker_spec(), &model, &read, &CaptureOptions::default())
        .expect("the mapping finds the markers");
    check_round_trip("c3d", &made.capture, &made.mapping, &truth, true);
}

/// A skeleton with human proportions: humanoid30 with every segment longer or shorter by
/// [`human_factor`].
fn human() -> Model {
    Model::from_urdf_str(&human_urdf(HUMANOID30), BaseKind::FreeFlyer)
        .expect("the scaled URDF loads")
        .0
}

#[test]
fn markers_of_a_human_proportioned_skeleton_come_back_to_the_robot_s_joints() {
    let model = humanoid30();
    let human = human();
    let truth = marker_motion(&human, NFRAMES, DT);
    let (names, frames) = markers_of(&human, &truth);
    let style = CsvStyle {
        unit: 0.01,
        unit_name: Some("cm"),
        y_up: false,
    };
    let text = write_csv(&names, &frames, DT, style);
    let read = marker_csv::read(&text, "human.csv").expect("reads");
    let made = markers::capture(&marker_spec(), &model, &read, &CaptureOptions::default())
        .expect("the mapping finds the markers");
    check_round_trip("human markers", &made.capture, &made.mapping, &truth, true);
}

#[test]
fn a_human_proportioned_bvh_skeleton_is_scaled_per_segment_and_round_trips() {
    let model = humanoid30();
    let human = human();
    let truth = support::known_motion(&human, 240, 1.0 / 120.0);
    let text = write_bvh(&human, &truth, 1.0 / 120.0, MIXAMO);
    let capture = Capture::from_bvh(&text, "human.bvh", &CaptureOptions::default()).expect("reads");
    let mapping = MappingSpec::built_in("humanoid30")
        .expect("built in")
        .resolve(&model, &capture)
        .expect("resolves");
    let goals = sot_retarget::scale::goals(&model, &model.neutral(), &capture, &mapping);
    // Each target's segment is scaled by the robot's length over the human's: the inverse of
    // the factor of the joints on it.
    for (t, scale) in mapping.targets.iter().zip(&goals.segment_scales) {
        let expected = match t.frame_name.as_str() {
            "base_link" => goals.leg_scale,
            "chest_pitch" | "neck_pitch" => 1.0 / human_factor("chest_yaw"),
            name => 1.0 / human_factor(name),
        };
        assert!(
            (scale - expected).abs() < SCALE_TOLERANCE,
            "`{}`: scale {scale}, not {expected}",
            t.frame_name
        );
    }
    // The legs' scale lies between the thighs' and the shins'.
    let (thigh, shin) = (1.0 / human_factor("knee"), 1.0 / human_factor("ankle_roll"));
    assert!(
        goals.leg_scale > thigh && goals.leg_scale < shin,
        "leg scale {}",
        goals.leg_scale
    );
    check_round_trip("human BVH", &capture, &mapping, &truth, false);
}

/// A Plug-in Gait take of humanoid30 (its markers placed as the built-in mapping assumes)
/// retargets through the built-in mapping, with no mapping file, back onto the known motion.
#[test]
fn a_plug_in_gait_take_round_trips_through_the_built_in_mapping() {
    let model = humanoid30();
    let truth = marker_motion(&model, NFRAMES, DT);
    let (names, frames) = markers_of_set(&model, &truth, &plug_in_gait_set());
    let style = CsvStyle {
        unit: 0.001,
        unit_name: Some("mm"),
        y_up: true,
    };
    let text = write_csv(&names, &frames, DT, style);
    let read = marker_csv::read(&text, "plug_in_gait.csv").expect("reads");
    let spec = MappingSpec::built_in_markers("humanoid30").expect("a built-in marker mapping");
    let made = markers::capture(&spec, &model, &read, &CaptureOptions::default())
        .expect("the built-in mapping finds the Plug-in Gait markers");
    assert_eq!(
        (made.capture.unit, made.capture.up),
        (LengthUnit::Millimetre, UpAxis::Y)
    );
    check_round_trip("Plug-in Gait", &made.capture, &made.mapping, &truth, true);
    // A robot without one is told to write a mapping.
    let error = MappingSpec::built_in_markers("talos").expect_err("no Talos marker mapping");
    assert!(
        error
            .to_string()
            .contains("no built-in marker mapping for the robot `talos`"),
        "{error}"
    );
}
