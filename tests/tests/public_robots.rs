//! The public humanoids as their makers publish them (`models/public/`: Talos, Unitree G1 and iCub
//! from example-robot-data): the examples are compiled as `sotc run` compiles them and run in the
//! simulator from their start state, and judged on what the simulator measured (its
//! configuration, the ZMP from its contact forces), never on the controller's belief: no fall,
//! feet that stay put, the ZMP inside the support polygon, and the motions each piece asks for.

use crate::scenario_support;

use nalgebra::Vector3;
use scenario_support::{
    compile, cycle_at, frame_positions, largest_slip, largest_torque_step, run_piece, Piece, Run,
};
use sot_control::controller::ControllerOptions;
use sot_control::run::start::MAX_SOLE_TILT;
use sot_model::dynamics::{com, forward_kinematics_positions, frame_placement, Data};
use sot_tests::workspace_root;

/// Largest horizontal displacement of a sole on the ground (m).
const SLIP_MAX: f64 = 2e-3;
/// Fraction of an asked motion (sway, squat, reach) the simulated robot must at least make.
const MOTION_SHARE_MIN: f64 = 0.8;
/// The largest torque step between two cycles of a moves piece (N m). Talos's torso met its
/// pitch limit in one cycle during the squat (162 N m) before the joint limits' velocity
/// damper, and `sway_com follows initial over 1 s` switched its reference in one cycle at 8 s
/// (49 N m) before `follows … over` blended; measured now: Talos 1.3, G1 0.3, iCub 2.6 N m
/// (8.1, 1.9 and 1.8 with a first-order position damper).
const TORQUE_STEP_MAX: f64 = 15.0;

/// The frames of the first phase's contacts: the soles.
fn soles(piece: &Piece) -> Vec<String> {
    piece.schedule.phases[0]
        .contacts
        .iter()
        .map(|c| c.frame.name.clone())
        .collect()
}

/// The simulator's centre of mass in every cycle.
fn com_track(piece: &Piece, run: &Run) -> Vec<Vector3<f64>> {
    let mut data = Data::new(&piece.model);
    run.cycles
        .iter()
        .map(|c| *com(&piece.model, &mut data, &c.q))
        .collect()
}

/// Runs `piece` and checks what every piece must: it completes without a fall, the soles do
/// not slide, and the ZMP stays inside the support polygon. Returns the run.
fn stands(piece: &Piece, name: &str) -> Run {
    let run = run_piece(piece, ControllerOptions::default());
    assert!(!run.summary.fell, "{name} fell: {:?}", run.summary.fall);
    let horizon = piece.schedule.horizon;
    let last = run.cycles.last().expect("cycles").t;
    assert!(
        last + 2.0 * piece.schedule.control_period >= horizon,
        "{name} ran to {last} s of {horizon} s"
    );
    let names = soles(piece);
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let feet = frame_positions(&piece.model, &run, &names);
    let n = run.cycles.len();
    let slip = (0..names.len())
        .map(|foot| largest_slip(&feet, 0, n, foot))
        .fold(0.0, f64::max);
    // The ZMP is measured in every cycle (from the simulator's contact forces on the soles)
    // but the first, before any contact force.
    let measured = run
        .cycles
        .iter()
        .filter(|c| c.zmp_margin.is_finite())
        .count();
    assert!(
        measured + 1 >= n,
        "{name}: the ZMP was measured in {measured} of {n} cycles"
    );
    let margin = run
        .cycles
        .iter()
        .map(|c| c.zmp_margin)
        .fold(f64::INFINITY, f64::min);
    println!(
        "{name}: {n} cycles, foot slip {slip:.2e} m, smallest ZMP margin {:.1} mm",
        margin * 1e3
    );
    assert!(slip < SLIP_MAX, "{name}: a sole slid by {slip} m");
    // The run loop's margin is to the controller's contact points, which sit the controller's
    // sole inset inside each sole; the support polygon is the soles themselves.
    let inset = ControllerOptions::default().sole_inset;
    assert!(
        margin + inset > 0.0,
        "{name}: the ZMP left the soles' support polygon by {} m",
        -(margin + inset)
    );
    start_tilt_is_the_simulators(piece, &run, name);
    run
}

/// The residual tilt the summary reports is the most tilted sole in the simulator's first
/// state, within the start's tolerance: read again here from that state.
fn start_tilt_is_the_simulators(piece: &Piece, run: &Run, name: &str) -> f64 {
    let reported = run
        .summary
        .start_tilt
        .as_ref()
        .unwrap_or_else(|| panic!("{name}: the summary reports no start tilt"));
    let mut data = Data::new(&piece.model);
    forward_kinematics_positions(&piece.model, &mut data, &run.cycles[0].q);
    let (frame, tilt) = soles(piece)
        .into_iter()
        .map(|sole| {
            let id = piece.model.frame_id(&sole).expect("sole frame");
            let z = frame_placement(&piece.model, &data, id).rotation[(2, 2)];
            (sole, z.clamp(-1.0, 1.0).acos())
        })
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .expect("soles");
    println!("{name}: start tilt {:.3} mrad at `{frame}`", tilt * 1e3);
    assert_eq!(reported.frame, frame, "{name}: the most tilted sole");
    assert!(
        (reported.tilt - tilt).abs() < 1e-12,
        "{name}: reported {} rad, the simulator's state {tilt} rad",
        reported.tilt
    );
    assert!(tilt <= MAX_SOLE_TILT, "{name}: start tilt {tilt} rad");
    assert_eq!(reported.tolerance, MAX_SOLE_TILT);
    tilt
}

#[test]
fn talos_as_published_stands_10_s() {
    let piece = compile("examples/talos_stand.sot");
    assert_eq!(piece.model.nv(), 38, "Talos reduced");
    stands(&piece, "talos stand");
}

#[test]
fn g1_as_published_stands_10_s_in_a_posture_given_in_the_piece() {
    let piece = compile("examples/g1_stand.sot");
    assert_eq!(piece.model.nv(), 35, "G1, 29 joints");
    assert_eq!(
        piece.schedule.robot.start.len(),
        10,
        "the piece's start joints"
    );
    stands(&piece, "g1 stand");
}

/// The sway, the squat and the reach of `examples/{robot}_moves.sot`, in the simulator's state:
/// the piece's amplitudes in metres (Talos's and G1's pieces: ±5 cm, 8 cm and 30 cm).
fn moves(robot: &str, hand: &str, (sway, squat_depth, reach_length): (f64, f64, f64)) {
    let piece = compile(&format!("examples/{robot}_moves.sot"));
    let run = stands(&piece, &format!("{robot} moves"));
    let c = com_track(&piece, &run);
    let at = |t: f64| cycle_at(&run, t);
    // The sway in y over the first 8 s.
    let (lo, hi) = c[at(1.0)..at(8.0)]
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.y), hi.max(p.y))
        });
    let y0 = c[0].y;
    println!(
        "{robot}: CoM sway {:.1} to {:.1} cm",
        (lo - y0) * 1e2,
        (hi - y0) * 1e2
    );
    assert!(
        hi - y0 > MOTION_SHARE_MIN * sway && y0 - lo > MOTION_SHARE_MIN * sway,
        "{robot}: the CoM swayed from {lo} to {hi} m around {y0} m"
    );
    // The squat: down from 9 s to 11 s, held to 12 s.
    let squat = c[at(9.0)].z - c[at(11.9)].z;
    println!("{robot}: squat {:.1} cm", squat * 1e2);
    assert!(
        squat > MOTION_SHARE_MIN * squat_depth,
        "{robot}: squatted {squat} m"
    );
    let step = largest_torque_step(&run, 0, run.cycles.len());
    println!("{robot}: max |Δτ| {step:.2} N m");
    assert!(
        step < TORQUE_STEP_MAX,
        "{robot}: the torques jumped by {step} N m between two cycles"
    );
    // The reach: the hand forward from 15 s to 17 s, held to 18 s.
    let hands = frame_positions(&piece.model, &run, &[hand]);
    let reach = hands[at(17.9)][0].x - hands[at(15.0)][0].x;
    println!("{robot}: hand reach {:.1} cm", reach * 1e2);
    assert!(
        reach > MOTION_SHARE_MIN * reach_length,
        "{robot}: the hand reached {reach} m"
    );
}

#[test]
fn talos_sways_squats_and_reaches_without_a_fall() {
    moves("talos", "arm_right_7_link", (0.05, 0.08, 0.30));
}

#[test]
fn g1_sways_squats_and_reaches_without_a_fall() {
    moves("g1", "right_rubber_hand", (0.05, 0.08, 0.30));
}

#[test]
fn icub_as_published_stands_10_s() {
    let piece = compile("examples/icub_stand.sot");
    assert_eq!(piece.model.nv(), 38, "iCub, 32 joints");
    let run = stands(&piece, "icub stand");
    // iCub's start posture does not put its two soles in one plane: the levelled base leaves
    // a residual on them (0.92 mrad measured), which the summary must show.
    let tilt = run.summary.start_tilt.as_ref().expect("start tilt").tilt;
    assert!(
        tilt > 1e-4,
        "icub: start tilt {tilt} rad: the posture is flat?"
    );
}

#[test]
fn icub_sways_squats_and_reaches_without_a_fall() {
    moves("icub", "r_hand", (0.03, 0.04, 0.12));
}

/// The copies in `models/public/` are byte for byte what their makers publish: each file's
/// SHA-256 is the one `models/public/NOTICE.md` records from example-robot-data.
#[test]
fn the_public_descriptions_are_the_published_bytes() {
    let public = workspace_root().join("models/public");
    let notice = std::fs::read_to_string(public.join("NOTICE.md")).expect("NOTICE.md");
    let mut checked = 0;
    for line in notice.lines() {
        let Some((hash, file)) = line.split_once("  ") else {
            continue;
        };
        if hash.len() != 64 || !hash.chars().all(|c| c.is_ascii_hexdigit()) {
            continue;
        }
        let bytes = std::fs::read(public.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!(
            sot_schedule::robot::content_hash(&bytes),
            hash,
            "models/public/{file} differs from the published file NOTICE.md records"
        );
        checked += 1;
    }
    assert_eq!(checked, 6, "Talos (3 files), G1 and iCub (2 files)");
}
