//! `sotc retarget`'s chain end to end: a synthetic 33 s dance of humanoid30 (fast arms, a torso
//! turn, a lift of each foot) written as a Mixamo-style BVH, and a marker take of part of it,
//! retargeted into pieces, checked, formatted and run in the simulator, judged on the
//! simulator's state.

#[path = "../../compiler/retarget/tests/support/mod.rs"]
mod capture_support;
use crate::scenario_support;

use std::path::Path;

use scenario_support::{compile, cycle_at, frame_positions, run_piece, Piece, Run};
use sot_compiler::lower::srdf::Srdf;
use sot_control::controller::ControllerOptions;
use sot_retarget::piece::RobotPaths;
use sot_retarget::pipeline::{run, Request};
use sot_retarget::{Capture, CaptureOptions, MappingSpec};
use sot_tests::workspace_root;

/// Frames per second of the synthetic capture.
const RATE: f64 = 60.0;
/// Largest RMS of the performed joints against the retargeted ones (rad): the controller
/// low-passes the trajectory (the seed's Fig. 10), and in single support the CoM task and the
/// contacts win over the posture, whose support leg stays where the capture (which does not
/// shift its weight) has it; 0.12 rad is measured.
const POSTURE_RMS_MAX: f64 = 0.15;

fn write_dance(dir: &Path) -> sot_retarget::pipeline::Output {
    let model = capture_support::humanoid30();
    let motion = capture_support::dance_motion(&model, 1.0 / RATE);
    write_motion(dir, &model, &motion)
}

/// Writes `motion` as a Mixamo-style BVH at [`RATE`], retargets it with the built-in mapping
/// and writes the piece's files into `dir`.
fn write_motion(
    dir: &Path,
    model: &sot_model::model::Model,
    motion: &[nalgebra::DVector<f64>],
) -> sot_retarget::pipeline::Output {
    let model = model.clone();
    let dt = 1.0 / RATE;
    let bvh = capture_support::write_bvh(&model, motion, dt, capture_support::MIXAMO);
    let capture = Capture::from_bvh(&bvh, "dance.bvh", &CaptureOptions::default())
        .expect("the dance reads back");
    let mapping = MappingSpec::built_in("humanoid30")
        .and_then(|m| m.resolve(&model, &capture))
        .expect("the built-in mapping resolves");
    let root = workspace_root();
    let srdf = std::fs::read_to_string(root.join("models/humanoid30/humanoid30.srdf"))
        .expect("the SRDF reads");
    let state = Srdf::parse(&srdf).expect("the SRDF parses");
    let mut q_start = model.neutral();
    for joint in &state.state("half_sitting").expect("half_sitting").joints {
        if let Some(id) = model.joint_id(&joint.name) {
            q_start[model.joint(id).idx_q] = joint.values[0];
        }
    }
    let request = Request {
        model: &model,
        capture: &capture,
        mapping: &mapping,
        q_start,
        robot: RobotPaths {
            urdf: "../../models/humanoid30/humanoid30.urdf".to_string(),
            srdf: Some("../../models/humanoid30/humanoid30.srdf".to_string()),
            start: Some("half_sitting".to_string()),
        },
        source: "dance.bvh".to_string(),
    };
    let output = run(&request, &mut |_, _| {});
    std::fs::create_dir_all(dir).expect("the output directory");
    for (name, text) in &output.written.files {
        std::fs::write(dir.join(name), text).expect("a file is written");
    }
    output
}

/// Checks the piece written into `target/<dir>` clean, then runs it in the simulator: the
/// compiled piece and its run, which did not fall.
fn checked_and_run(dir: &str) -> (Piece, Run) {
    let path = workspace_root().join("target").join(dir).join("dance.sot");
    let (checked, source) = sot_tests::compile_file(&path);
    assert!(
        checked.problems.is_empty(),
        "the piece checks clean:\n{}",
        sot_tests::rendered(&checked.problems, "dance.sot", &source)
    );
    let piece = compile(&format!("target/{dir}/dance.sot"));
    let run = run_piece(&piece, ControllerOptions::default());
    assert!(!run.summary.fell, "the robot fell: {:?}", run.summary.fall);
    (piece, run)
}

/// The smallest ZMP margin of `run` to the soles themselves (m): the run's margin is to the
/// soles inset by the controller's CoP inset.
fn soles_margin(run: &Run) -> f64 {
    let margin = run
        .cycles
        .iter()
        .map(|c| c.zmp_margin)
        .fold(f64::INFINITY, f64::min);
    margin + ControllerOptions::default().sole_inset
}

#[test]
fn a_retargeted_dance_checks_clean_and_is_danced_without_a_fall() {
    // The piece names the robot relative to itself, two directories below the root.
    let dir = workspace_root().join("target/retarget-dance");
    let output = write_dance(&dir);
    let piece_text = &output.written.files[0].1;
    assert_eq!(
        sot_lang::format::format_source(piece_text).as_deref(),
        Ok(piece_text.as_str()),
        "the piece is `sotc fmt`-clean"
    );
    insta::assert_snapshot!("retargeted_dance_piece", piece_text);
    let lifts: Vec<&str> = output.written.lifts.iter().map(|l| l.0.as_str()).collect();
    assert_eq!(
        lifts,
        ["right", "left"],
        "both lifts become single supports"
    );
    let e = output.quality.overall;
    println!(
        "retargeting: position error mean {:.2} mm max {:.2} mm, orientation mean {:.4} rad max {:.4} rad, sliding {:.2} mm",
        e.position_mean * 1e3,
        e.position_max * 1e3,
        e.orientation_mean,
        e.orientation_max,
        output.quality.foot_sliding_mm
    );
    let (_, run) = checked_and_run("retarget-dance");
    let duration = run.cycles.last().map_or(0.0, |c| c.t);
    assert!(
        duration > 33.0,
        "the run lasts the whole dance ({duration} s)"
    );
    let (margin, at) = run
        .cycles
        .iter()
        .map(|c| (c.zmp_margin, c.t))
        .fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 { b } else { a });
    // The margin is to the soles inset by the controller's CoP inset; the support polygon is
    // the soles themselves.
    let inset = ControllerOptions::default().sole_inset;
    println!(
        "ZMP margin: {:.1} mm to the inset soles, {:.1} mm to the soles, at {at:.3} s",
        margin * 1e3,
        (margin + inset) * 1e3
    );
    assert!(
        margin + inset > 0.0,
        "the ZMP left the support polygon by {} m",
        -(margin + inset)
    );
    let posture = run
        .summary
        .tasks
        .iter()
        .find(|t| t.name == "posture")
        .expect("the posture task");
    println!("posture RMS: {:.4} rad", posture.rms);
    assert!(
        posture.rms < POSTURE_RMS_MAX,
        "posture RMS {} rad",
        posture.rms
    );
}

#[test]
fn a_marker_take_retargeted_through_a_marker_mapping_is_danced_without_a_fall() {
    use capture_support::markers::{marker_dance, marker_mapping, markers_of, write_csv, CsvStyle};
    let model = capture_support::humanoid30();
    let dt = 1.0 / RATE;
    let truth = marker_dance(&model, dt);
    let (names, frames) = markers_of(&model, &truth);
    let style = CsvStyle {
        unit: 0.001,
        unit_name: Some("mm"),
        y_up: false,
    };
    let csv = write_csv(&names, &frames, dt, style);
    let markers = sot_retarget::marker_csv::read(&csv, "take.csv").expect("the take reads");
    let spec = MappingSpec::parse(&marker_mapping(), "markers.toml").expect("the mapping parses");
    let made = sot_retarget::markers::capture(&spec, &model, &markers, &CaptureOptions::default())
        .expect("the mapping finds the markers");
    let root = workspace_root();
    let srdf = std::fs::read_to_string(root.join("models/humanoid30/humanoid30.srdf"))
        .expect("the SRDF reads");
    let state = Srdf::parse(&srdf).expect("the SRDF parses");
    let mut q_start = model.neutral();
    for joint in &state.state("half_sitting").expect("half_sitting").joints {
        if let Some(id) = model.joint_id(&joint.name) {
            q_start[model.joint(id).idx_q] = joint.values[0];
        }
    }
    let request = Request {
        model: &model,
        capture: &made.capture,
        mapping: &made.mapping,
        q_start,
        robot: RobotPaths {
            urdf: "../../models/humanoid30/humanoid30.urdf".to_string(),
            srdf: Some("../../models/humanoid30/humanoid30.srdf".to_string()),
            start: Some("half_sitting".to_string()),
        },
        source: "take.csv".to_string(),
    };
    let output = run(&request, &mut |_, _| {});
    let dir = root.join("target/retarget-markers");
    std::fs::create_dir_all(&dir).expect("the output directory");
    for (name, text) in &output.written.files {
        std::fs::write(dir.join(name), text).expect("a file is written");
    }
    let e = output.quality.overall;
    println!(
        "marker take: position error max {:.2} mm, orientation max {:.4} rad, sliding {:.2} mm, single supports {:?}",
        e.position_max * 1e3,
        e.orientation_max,
        output.quality.foot_sliding_mm,
        output.written.lifts.iter().map(|l| l.0.as_str()).collect::<Vec<_>>()
    );
    assert!(e.position_max < 1e-3, "position error {} m", e.position_max);
    let lifts: Vec<&str> = output.written.lifts.iter().map(|l| l.0.as_str()).collect();
    assert_eq!(lifts, ["right"], "the lift becomes a single support");
    let (_, run) = checked_and_run("retarget-markers");
    let duration = run.cycles.last().map_or(0.0, |c| c.t);
    assert!(
        duration > 9.5,
        "the run lasts the whole take ({duration} s)"
    );
    let margin = soles_margin(&run);
    println!(
        "marker take: ZMP margin {:.1} mm to the soles",
        margin * 1e3
    );
    assert!(
        margin > 0.0,
        "the ZMP left the support polygon by {} m",
        -margin
    );
}

/// How close to the captured step the robot's right sole lands, in the simulator (m).
const STEP_LANDING_TOLERANCE: f64 = 0.02;

/// A capture with steps becomes a walk: the right foot steps forward and back, the piece walks
/// those two footsteps with the pattern generator, checks clean, and in the simulator the right
/// sole really stands a step ahead while the capture holds it there, then back beside the left.
#[test]
fn captured_steps_are_walked_and_land_where_the_capture_put_them() {
    let dir = workspace_root().join("target/retarget-steps");
    let model = capture_support::humanoid30();
    let motion = capture_support::stepping_motion(&model, 1.0 / RATE);
    let output = write_motion(&dir, &model, &motion);
    let piece_text = &output.written.files[0].1;
    assert_eq!(
        sot_lang::format::format_source(piece_text).as_deref(),
        Ok(piece_text.as_str()),
        "the piece is `sotc fmt`-clean"
    );
    insta::assert_snapshot!("retargeted_steps_piece", piece_text);
    assert_eq!(output.written.walks.len(), 1, "{:?}", output.written.kept);
    let feet: Vec<&str> = output.written.walks[0]
        .iter()
        .map(|s| s.0.as_str())
        .collect();
    assert_eq!(feet, ["right", "right"], "forward, then back");
    assert!(output.written.kept.is_empty(), "{:?}", output.written.kept);
    let (piece, run) = checked_and_run("retarget-steps");
    let margin = soles_margin(&run);
    assert!(margin > 0.0, "the ZMP left the soles by {} m", -margin);
    // In the simulator's state: the right sole relative to the left, before, on the step, after.
    let model = piece.session(ControllerOptions::default()).model().clone();
    let soles = frame_positions(&model, &run, &["l_sole", "r_sole"]);
    let ahead_at = |t: f64| {
        let p = &soles[cycle_at(&run, t).min(soles.len() - 1)];
        (p[1] - p[0]).x
    };
    let (before, on, after) = (ahead_at(1.0), ahead_at(2.0 + 16.0), ahead_at(f64::INFINITY));
    println!(
        "the right sole ahead of the left: {:.1} mm before, {:.1} mm on the step, {:.1} mm after; ZMP margin {:.1} mm to the soles",
        before * 1e3,
        on * 1e3,
        after * 1e3,
        margin * 1e3
    );
    assert!(
        (on - before - capture_support::STEP_LENGTH).abs() < STEP_LANDING_TOLERANCE,
        "the step lands {} m ahead",
        on - before
    );
    assert!(
        (after - before).abs() < STEP_LANDING_TOLERANCE,
        "back {} m off",
        after - before
    );
}
