//! The scenarios of the runtime, end to end: a piece is compiled, run in the simulator from its
//! start state as `sotc run` does, and judged on what the simulator measured (the ZMP from its
//! force sensors, the feet and the base), never on the controller's belief.

use crate::scenario_support;

use scenario_support::{
    compile, cycle_at, frame_positions, largest_slip, largest_torque_step,
    largest_torque_step_time, run_piece, sole_tilt, Run,
};
use sot_control::controller::ControllerOptions;

/// Largest horizontal displacement of a sole on the ground (m).
const SLIP_MAX: f64 = 1e-3;
/// Largest tilt of a sole on the ground (rad): flat.
const TILT_MAX: f64 = 1e-2;
/// Largest ratio of `max |Δτ|` around a transition to its steady-state value (issue 7).
const TRANSITION_RATIO_MAX: f64 = 3.0;

/// The simulator steps whose contact solver hit its iteration cap (the backend's faults).
fn contact_solver_cap_hits(run: &Run) -> u64 {
    run.summary
        .faults
        .iter()
        .find(|(kind, _)| kind == "contact_solver")
        .map_or(0, |(_, n)| *n)
}

/// Smallest ZMP margin to the inset support polygon over the cycles in `[from, to)` (m).
fn smallest_margin(run: &Run, from: usize, to: usize) -> f64 {
    run.cycles[from..to]
        .iter()
        .map(|c| c.zmp_margin)
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn fast_arms_keep_the_feet_flat_and_the_cop_inside_the_soles() {
    let piece = compile("examples/fast_arms.sot");
    let run = run_piece(&piece, ControllerOptions::default());
    let model = &piece.model;
    let feet = frame_positions(model, &run, &["l_sole", "r_sole"]);
    let n = run.cycles.len();
    let slip = largest_slip(&feet, 0, n, 0).max(largest_slip(&feet, 0, n, 1));
    let tilt = sole_tilt(model, &run, "l_sole").max(sole_tilt(model, &run, "r_sole"));
    let margin = smallest_margin(&run, 0, n);
    let step = largest_torque_step(&run, 1, n);
    println!(
        "fast arms: foot slip {slip:.2e} m, sole tilt {tilt:.2e} rad, ZMP margin {:.1} mm, \
         max |Δτ| {step:.3} N m",
        margin * 1e3
    );
    assert!(!run.summary.fell, "the robot fell: {:?}", run.summary.fall);
    assert_eq!(n, 1800, "the run completes");
    assert!(slip < SLIP_MAX, "foot slip {slip} m");
    assert!(tilt < TILT_MAX, "sole tilt {tilt} rad");
    assert!(
        margin > 0.0,
        "the ZMP left the inset soles by {} m",
        -margin
    );
    let arms = run
        .summary
        .tasks
        .iter()
        .find(|t| t.name == "arms")
        .expect("arms");
    assert!(arms.rms < 1e-2, "arms RMS error {} rad", arms.rms);
}

/// `examples/sway.sot` stops its sway at 12 s with `follows initial over 1 s` while the CoM moves
/// at 9.4 cm/s: the blend leaves the sine with its velocity, so the torques around the stop move
/// no more than `TRANSITION_RATIO_MAX` times their steady-state step (the reference stopping in
/// one cycle made `l_ankle_roll` jump by 21 N m).
#[test]
fn the_sway_stops_without_a_torque_jump() {
    let piece = compile("examples/sway.sot");
    let run = run_piece(&piece, ControllerOptions::default());
    assert!(!run.summary.fell, "the robot fell: {:?}", run.summary.fall);
    let steady = largest_torque_step(&run, cycle_at(&run, 1.5), cycle_at(&run, 11.5));
    let stop = largest_torque_step(&run, cycle_at(&run, 11.5), cycle_at(&run, 13.5));
    println!("sway: max |Δτ| steady {steady:.3} N m, around the stop at 12 s {stop:.3} N m");
    assert!(
        stop <= TRANSITION_RATIO_MAX * steady,
        "the stop makes the torques jump by {stop} N m, {} times the steady {steady} N m",
        stop / steady
    );
}

#[test]
fn an_unreachable_hand_target_yields_and_is_reported_while_the_robot_balances() {
    let piece = compile("tests/scenarios/unreachable.sot");
    let run = run_piece(&piece, ControllerOptions::default());
    let feet = frame_positions(&piece.model, &run, &["l_sole", "r_sole"]);
    let n = run.cycles.len();
    let slip = largest_slip(&feet, 0, n, 0).max(largest_slip(&feet, 0, n, 1));
    let margin = smallest_margin(&run, 0, n);
    let reach = run
        .summary
        .tasks
        .iter()
        .find(|t| t.name == "reach")
        .expect("reach");
    println!(
        "unreachable: foot slip {slip:.2e} m, ZMP margin {:.1} mm, hand error max {:.3} m",
        margin * 1e3,
        reach.max
    );
    assert!(!run.summary.fell, "the robot fell: {:?}", run.summary.fall);
    assert_eq!(n, 1000, "the run completes");
    assert!(slip < SLIP_MAX, "foot slip {slip} m");
    assert!(margin > 0.0, "the ZMP left the support by {} m", -margin);
    assert!(
        reach.max > 0.3,
        "the target is out of reach: error {} m",
        reach.max
    );
    let named = run
        .summary
        .diagnostics
        .iter()
        .find(|d| d.contains("`reach`") && d.contains("gives way to a higher level"));
    assert!(
        named.is_some(),
        "no diagnostic names `reach`: {:?}",
        run.summary.diagnostics
    );
    // The CoM level holds: the CoM's measured error stays within millimetres.
    for name in ["com", "height"] {
        let task = run
            .summary
            .tasks
            .iter()
            .find(|t| t.name == name)
            .expect("CoM tasks");
        assert!(task.max < 5e-3, "`{name}` error {} m", task.max);
    }
}

#[test]
fn ramped_insertion_removal_and_release_keep_torque_steps_within_three_times_steady() {
    let piece = compile("tests/scenarios/transitions.sot");
    let run = run_piece(&piece, ControllerOptions::default());
    assert!(!run.summary.fell, "the robot fell: {:?}", run.summary.fall);
    let window =
        |from: f64, to: f64| largest_torque_step(&run, cycle_at(&run, from), cycle_at(&run, to));
    // The circle tracked in steady state, between its insertion and its removal.
    let steady = window(1.6, 4.9);
    let transitions = [
        ("insertion of `circle` at 1 s over 0.5 s", window(1.0, 1.6)),
        ("removal of `circle` at 5 s over 0.5 s", window(4.9, 5.6)),
        (
            "release of `right_foot` at 8.5 s over 0.3 s",
            window(8.5, 8.9),
        ),
    ];
    println!("steady tracking: max |Δτ| {steady:.3} N m");
    for (what, step) in transitions {
        println!(
            "{what}: max |Δτ| {step:.3} N m, {:.2} × steady",
            step / steady
        );
        assert!(
            step <= TRANSITION_RATIO_MAX * steady,
            "{what}: max |Δτ| {step} N m, steady {steady} N m"
        );
    }
    let feet = frame_positions(&piece.model, &run, &["l_sole", "r_sole"]);
    let n = run.cycles.len();
    let slip = largest_slip(&feet, 0, n, 0);
    assert!(slip < SLIP_MAX, "left foot slip {slip} m");
    let single = cycle_at(&run, 8.8);
    let margin = smallest_margin(&run, single, n);
    println!("single support: ZMP margin {:.1} mm", margin * 1e3);
    assert!(margin > 0.0, "the ZMP left the left sole by {} m", -margin);
}

/// Hands apart at most during the hold (m), and the lifted foot's distance to its target (m).
const HANDS_APART_MAX: f64 = 0.02;
/// Largest distance of the lifted right sole from its target during the hold (m).
const FOOT_ERROR_MAX: f64 = 0.02;

#[test]
fn yoga_holds_the_figure_on_the_left_foot() {
    let piece = compile("examples/yoga.sot");
    let run = run_piece(&piece, ControllerOptions::default());
    let model = &piece.model;
    assert!(!run.summary.fell, "the robot fell: {:?}", run.summary.fall);
    assert_eq!(run.cycles.len(), 3700, "the run completes");
    let frames = frame_positions(model, &run, &["l_sole", "r_sole", "l_hand", "r_hand"]);
    let n = run.cycles.len();
    // Single support: the phases whose only contact is the left foot.
    let single: Vec<usize> = (0..n)
        .filter(|&k| {
            let contacts = &piece.schedule.phases[run.cycles[k].phase].contacts;
            contacts.len() == 1 && contacts[0].name == "left_foot"
        })
        .collect();
    assert!(
        single.len() > 1500,
        "{} cycles in single support",
        single.len()
    );
    let margin = single
        .iter()
        .map(|&k| run.cycles[k].zmp_margin)
        .fold(f64::INFINITY, f64::min);
    // The hold: from the end of the hands' and the foot's motion (shift + 3 s) for `hold`.
    let (hold_start, hold_end) = (cycle_at(&run, 5.5), cycle_at(&run, 11.5));
    let hands = (hold_start..hold_end)
        .map(|k| (frames[k][2] - frames[k][3]).norm())
        .fold(0.0, f64::max);
    // The foot's target, `rsole + translate(12 cm, 0 m, 25 cm)` at the start stance.
    let target = frames[0][1] + nalgebra::Vector3::new(0.12, 0.0, 0.25);
    let foot = (hold_start..hold_end)
        .map(|k| (frames[k][1] - target).norm())
        .fold(0.0, f64::max);
    let slip = largest_slip(&frames, 0, n, 0);
    let back = cycle_at(&run, 14.5);
    let right_slip = largest_slip(&frames, back, n, 1);
    let right_height = frames[n - 1][1].z.abs();
    println!(
        "yoga: {} single-support cycles, ZMP margin {:.1} mm (inset sole), hands apart at most \
         {:.1} mm, foot from its target at most {:.1} mm, left foot slip {slip:.2e} m, right \
         foot back at {right_height:.1e} m, slip {right_slip:.2e} m, max |Δτ| {:.2} N m at {:.3} s",
        single.len(),
        margin * 1e3,
        hands * 1e3,
        foot * 1e3,
        largest_torque_step_time(&run, 1, n).1,
        largest_torque_step_time(&run, 1, n).0,
    );
    assert!(margin > 0.0, "the ZMP left the left sole by {} m", -margin);
    assert!(
        hands < HANDS_APART_MAX,
        "hands {hands} m apart during the hold"
    );
    assert!(foot < FOOT_ERROR_MAX, "right foot {foot} m from its target");
    assert!(slip < SLIP_MAX, "left foot slip {slip} m");
    assert!(
        right_slip < SLIP_MAX && right_height < SLIP_MAX,
        "the right foot lands back"
    );
}

#[test]
fn contacts_on_frames_with_an_offset_carry_the_robot_in_the_simulator() {
    // The soles are the rear 17 cm of the feet, on derived frames 3 cm behind the URDF's sole
    // frames: the controller's contacts and the simulator's feet are both on them.
    let piece = compile("tests/schedule/offset_soles.sot");
    let derived: Vec<&str> = piece
        .schedule
        .derived_frames
        .iter()
        .map(|f| f.name.as_str())
        .collect();
    assert_eq!(derived, ["lheel", "rheel"]);
    let run = run_piece(&piece, ControllerOptions::default());
    let n = run.cycles.len();
    let heels = frame_positions(&piece.model, &run, &["lheel", "rheel"]);
    let slip = largest_slip(&heels, 0, n, 0).max(largest_slip(&heels, 0, n, 1));
    let tilt = sole_tilt(&piece.model, &run, "lheel").max(sole_tilt(&piece.model, &run, "rheel"));
    let margin = smallest_margin(&run, 0, n);
    println!(
        "offset soles: slip {slip:.2e} m, tilt {tilt:.2e} rad, ZMP margin {:.1} mm",
        margin * 1e3
    );
    assert!(!run.summary.fell, "the robot fell: {:?}", run.summary.fall);
    assert_eq!(n, 800, "the run completes");
    assert!(slip < SLIP_MAX, "sole slip {slip} m");
    assert!(tilt < TILT_MAX, "sole tilt {tilt} rad");
    assert!(margin > 0.0, "the ZMP left the rear soles by {} m", -margin);
    let com = run
        .summary
        .tasks
        .iter()
        .find(|t| t.name == "com")
        .expect("com");
    assert!(com.rms < 5e-3, "CoM RMS error {} m", com.rms);
}

/// The standard torque-rate limit's bound on one 5 ms cycle (N m): `std::limits::torque_rate`
/// allows 1000 N m/s.
const STD_TORQUE_STEP: f64 = 1000.0 * 0.005;
/// What the HQP may exceed an inequality by (N m), as `TORQUE_RATE_TOLERANCE` counts it.
const TORQUE_STEP_TOLERANCE: f64 = 1e-6;
/// The smallest ZMP margin the torque scenarios keep (m), issue 14.
const ZMP_MARGIN_MIN: f64 = 0.01;

#[test]
fn a_stepping_reference_and_a_foot_put_back_keep_torque_steps_under_the_rate_limit() {
    let piece = compile("tests/scenarios/step_reference.sot");
    let run = run_piece(&piece, ControllerOptions::default());
    assert!(!run.summary.fell, "the robot fell: {:?}", run.summary.fall);
    let n = run.cycles.len();
    assert_eq!(n, 1800, "the run completes");
    // Measured on the torques the simulator received, every cycle.
    let (t, step) = largest_torque_step_time(&run, 1, n);
    let landing = largest_torque_step(&run, cycle_at(&run, 6.2), cycle_at(&run, 6.9));
    let margin = smallest_margin(&run, 0, n);
    let feet = frame_positions(&piece.model, &run, &["l_sole", "r_sole"]);
    let slip = largest_slip(&feet, 0, n, 0);
    let back = cycle_at(&run, 6.5);
    let right_slip = largest_slip(&feet, back, n, 1);
    // The hand 1.5 s after its reference stepped 10 cm forward, before the CoM moves.
    let hand = frame_positions(&piece.model, &run, &["r_hand"]);
    let target = hand[0][0] + nalgebra::Vector3::new(0.1, 0.0, 0.0);
    let reach = (hand[cycle_at(&run, 2.5)][0] - target).norm();
    println!(
        "step reference: max |Δτ| {step:.3} N m at {t:.3} s, around the foot put back \
         {landing:.3} N m, ZMP margin {:.1} mm, left foot slip {slip:.2e} m, right foot slip \
         {right_slip:.2e} m, hand 1.5 s after the step {reach:.4} m from its target",
        margin * 1e3
    );
    assert!(
        step <= STD_TORQUE_STEP + TORQUE_STEP_TOLERANCE,
        "max |Δτ| {step} N m at {t} s"
    );
    assert_eq!(run.summary.torque_rate_violations, 0);
    assert!(
        landing < STD_TORQUE_STEP,
        "the foot put back makes the torques jump by {landing} N m"
    );
    assert!(margin >= ZMP_MARGIN_MIN, "ZMP margin {margin} m");
    assert!(slip < SLIP_MAX, "left foot slip {slip} m");
    assert!(right_slip < SLIP_MAX, "right foot slip {right_slip} m");
    assert!(
        reach < 5e-3,
        "the hand is {reach} m from its stepped target"
    );
    assert_eq!(run.summary.solver_iteration_limit, 0);
    assert!(
        run.summary.faults.is_empty(),
        "backend faults: {:?}",
        run.summary.faults
    );
}

/// The largest |Δτ| the arm scenario keeps (N m): the 5 N m, the standard torque-rate
/// limit's step. Measured 0.454 N m (3.795 s) with no torque-rate violation since joint
/// position and velocity limits come onto their bounds smoothly (`JOINT_LIMIT_APPROACH_RATE`,
/// `VELOCITY_BOUND_APPROACH_RATE`); with the first-order position damper alone it was 4.948 N m,
/// and before any damper the arm ran into its bound within one cycle and the torques jumped by
/// 10.43 N m.
const ARM_EXTREMES_TORQUE_STEP_MAX: f64 = STD_TORQUE_STEP + TORQUE_STEP_TOLERANCE;

#[test]
fn an_arm_straight_at_the_side_and_stretched_forward_keeps_the_robot_on_its_feet() {
    let piece = compile("tests/scenarios/arm_extremes.sot");
    let run = run_piece(&piece, ControllerOptions::default());
    assert!(!run.summary.fell, "the robot fell: {:?}", run.summary.fall);
    let n = run.cycles.len();
    assert_eq!(n, 2100, "the run completes");
    let (t, step) = largest_torque_step_time(&run, 1, n);
    let margin = smallest_margin(&run, 0, n);
    let feet = frame_positions(&piece.model, &run, &["l_sole", "r_sole"]);
    let slip = largest_slip(&feet, 0, n, 0).max(largest_slip(&feet, 0, n, 1));
    println!(
        "arm extremes: max |Δτ| {step:.3} N m at {t:.3} s, torque-rate violations {}, ZMP \
         margin {:.1} mm, foot slip {slip:.2e} m",
        run.summary.torque_rate_violations,
        margin * 1e3
    );
    assert!(
        step <= ARM_EXTREMES_TORQUE_STEP_MAX,
        "max |Δτ| {step} N m at {t} s"
    );
    assert_eq!(run.summary.torque_rate_violations, 0);
    assert!(margin >= ZMP_MARGIN_MIN, "ZMP margin {margin} m");
    assert!(slip < SLIP_MAX, "foot slip {slip} m");
    let contact_solver = contact_solver_cap_hits(&run);
    println!("contact-solver cap hits: {contact_solver}");
    assert_eq!(contact_solver, 0, "contact-solver cap hits");
    let reach = run
        .summary
        .tasks
        .iter()
        .find(|task| task.name == "reach")
        .expect("reach");
    println!("reach RMS {:.4} m, max {:.4} m", reach.rms, reach.max);
    assert!(reach.rms < 1e-2, "reach RMS error {} m", reach.rms);
}

/// Largest distance of the right hand from its reference in the singular-arm scenario (m).
const SINGULAR_REACH_MAX: f64 = 5e-3;
/// How far above the shoulder the hand stretched above the head comes at least (m): its target
/// is 55 cm above, a few centimetres beyond the straight arm.
const ABOVE_THE_HEAD_MIN: f64 = 0.45;

#[test]
fn a_hand_above_the_head_and_across_the_shoulders_singular_line_keeps_the_torques_smooth() {
    let piece = compile("tests/scenarios/singular_arm.sot");
    let run = run_piece(&piece, ControllerOptions::default());
    assert!(!run.summary.fell, "the robot fell: {:?}", run.summary.fall);
    let n = run.cycles.len();
    assert_eq!(n, 2200, "the run completes");
    let (t, step) = largest_torque_step_time(&run, 1, n);
    let margin = smallest_margin(&run, 0, n);
    let frames = frame_positions(
        &piece.model,
        &run,
        &["l_sole", "r_sole", "r_hand", "r_shoulder_pitch_link"],
    );
    let slip = largest_slip(&frames, 0, n, 0).max(largest_slip(&frames, 0, n, 1));
    // At the end of the stretch above the head (2.5 s), measured in the simulator's state.
    let top = cycle_at(&run, 2.5);
    let above = frames[top][2].z - frames[top][3].z;
    let reach = run
        .summary
        .tasks
        .iter()
        .find(|task| task.name == "reach")
        .expect("reach");
    let contact_solver = contact_solver_cap_hits(&run);
    println!(
        "singular arm: max |Δτ| {step:.3} N m at {t:.3} s, torque-rate violations {}, ZMP \
         margin {:.1} mm, foot slip {slip:.2e} m, hand {:.1} cm above the shoulder, reach \
         max {:.2} mm, contact-solver cap hits {contact_solver}",
        run.summary.torque_rate_violations,
        margin * 1e3,
        above * 1e2,
        reach.max * 1e3
    );
    assert!(
        step <= STD_TORQUE_STEP + TORQUE_STEP_TOLERANCE,
        "max |Δτ| {step} N m at {t} s"
    );
    assert_eq!(run.summary.torque_rate_violations, 0);
    assert!(margin >= ZMP_MARGIN_MIN, "ZMP margin {margin} m");
    assert!(slip < SLIP_MAX, "foot slip {slip} m");
    assert_eq!(contact_solver, 0, "contact-solver cap hits");
    assert!(
        above > ABOVE_THE_HEAD_MIN,
        "the hand is {above} m above the shoulder"
    );
    assert!(
        reach.max < SINGULAR_REACH_MAX,
        "reach error {} m",
        reach.max
    );
    for task in &run.summary.judged {
        assert_ne!(
            task.within_tolerance,
            Some(false),
            "`{}` beyond its tolerance",
            task.name
        );
    }
}

/// The least angle off its target the gaze reports when the target is right behind the head
/// (rad): the true angle, up to 180°, not the saturated image-plane error's 60°.
const BEHIND_THE_HEAD_MIN: f64 = 170.0 * std::f64::consts::PI / 180.0;

#[test]
fn a_gaze_target_past_the_camera_and_behind_the_head_is_reported_while_the_robot_stands() {
    let piece = compile("tests/scenarios/gaze_past_the_camera.sot");
    let run = run_piece(&piece, ControllerOptions::default());
    assert!(!run.summary.fell, "the robot fell: {:?}", run.summary.fall);
    let n = run.cycles.len();
    assert_eq!(n, 2000, "the run completes");
    let (t, step) = largest_torque_step_time(&run, 1, n);
    let margin = smallest_margin(&run, 0, n);
    let contact_solver = contact_solver_cap_hits(&run);
    let look = run
        .summary
        .judged
        .iter()
        .find(|task| task.name == "look")
        .and_then(|task| task.angle)
        .expect("the gaze's angle");
    println!(
        "gaze past the camera: max |Δτ| {step:.3} N m at {t:.3} s, torque-rate violations {}, \
         ZMP margin {:.1} mm, look max {:.1} deg, contact-solver cap hits {contact_solver}",
        run.summary.torque_rate_violations,
        margin * 1e3,
        look.max.to_degrees()
    );
    assert!(
        look.max > BEHIND_THE_HEAD_MIN,
        "the gaze reports {} rad off a target behind the head",
        look.max
    );
    // Once, by name, for the whole time the target is out of the neck's and the chest's reach,
    // until the gaze has caught up with it.
    let reported: Vec<_> = run
        .summary
        .episodes
        .iter()
        .filter(|episode| episode.task == "look")
        .collect();
    assert_eq!(reported.len(), 1, "reported once: {reported:?}");
    // The torques never move faster than the standard torque-rate limit allows, and the
    // balance tasks meet their tolerances while the gaze gives way.
    assert_eq!(run.summary.torque_rate_violations, 0);
    assert!(
        step <= STD_TORQUE_STEP + TORQUE_STEP_TOLERANCE,
        "max |Δτ| {step} N m at {t} s"
    );
    for name in ["com", "height"] {
        let task = run
            .summary
            .judged
            .iter()
            .find(|task| task.name == name)
            .expect("a balance task");
        assert_eq!(task.within_tolerance, Some(true), "`{name}`: {task:?}");
    }
    // Out of the camera's cone the gaze turns the head on the trunk, not the whole body
    // (`GAZE_MAX_ANGLE`), and closes its error at `GAZE_MAX_RATE` at most, so the ZMP stays
    // where standing keeps it.
    assert!(margin >= ZMP_MARGIN_MIN, "ZMP margin {margin} m");
    assert_eq!(contact_solver, 0, "contact-solver cap hits");
}

/// The endurance figure's period (s): `period` of `tests/scenarios/endurance.sot`.
const ENDURANCE_PERIOD: f64 = 2.5;
/// Largest change of any coordinate of `q` (m or rad) between the first and the last minute of
/// the endurance run, at the same point of the figure: the figure repeats. Measured 9.7e-10
/// over 530 s. Before the simulator's contacts kept friction anchors, `l_ankle_pitch` drifted
/// linearly (7.9e-6 rad/s, 4.8e-3 rad over 530 s): both soles crept forward at 4 µm/s, the
/// tangential velocity the contact solver's tolerance leaves, and the legs leaned back under the
/// CoM and the hands, which hold their places in the world.
const ENDURANCE_DRIFT_MAX: f64 = 1e-6;
/// How far a sole may move along the ground over the ten minutes (m): twice the simulator's
/// contact slop (10 µm), the creep a friction anchor lets be before it pulls back. Measured
/// 10.0 µm; 0.76 mm in the first 185 s before the anchors.
const ENDURANCE_SOLE_CREEP_MAX: f64 = 2e-5;
/// How much smaller the ZMP margin of the last minute may be than the first's (m).
const ENDURANCE_MARGIN_LOSS_MAX: f64 = 1e-3;

#[test]
fn ten_minutes_of_one_figure_end_as_well_as_they_start() {
    let piece = compile("tests/scenarios/endurance.sot");
    let run = run_piece(&piece, ControllerOptions::default());
    assert!(!run.summary.fell, "the robot fell: {:?}", run.summary.fall);
    let n = run.cycles.len();
    assert_eq!(n, 120_000, "ten minutes of 5 ms cycles");
    // The first minute after the fade-in, and the last minute, a whole number of figures apart.
    let (first, last) = (cycle_at(&run, 10.0), cycle_at(&run, 540.0));
    let shift = last - first;
    let periods = (shift as f64 * 0.005) / ENDURANCE_PERIOD;
    assert!(
        (periods - periods.round()).abs() < 1e-9,
        "{periods} figures apart"
    );
    let minute = cycle_at(&run, 60.0) - first;
    let (mut drift, mut drift_at) = (0.0_f64, 0);
    for i in first..first + minute {
        let (a, b) = (&run.cycles[i].q, &run.cycles[i + shift].q);
        for (k, (x, y)) in a.iter().zip(b.iter()).enumerate() {
            if (x - y).abs() > drift {
                (drift, drift_at) = ((x - y).abs(), k);
            }
        }
    }
    let soles = frame_positions(&piece.model, &run, &["l_sole", "r_sole"]);
    let creep = (0..2)
        .map(|foot| largest_slip(&soles, 0, n, foot))
        .fold(0.0, f64::max);
    let margin_first = smallest_margin(&run, first, first + minute);
    let margin_last = smallest_margin(&run, last, n);
    let step = largest_torque_step(&run, 1, n);
    let contact_solver = contact_solver_cap_hits(&run);
    println!(
        "endurance: largest change of q between the first and the last minute {drift:.2e} \
         (q[{drift_at}]); soles crept {creep:.1e} m; \
         ZMP margin {:.1} mm then {:.1} mm; max |Δτ| {step:.3} N m; contact-solver cap hits \
         {contact_solver}; torque saturations {}",
        margin_first * 1e3,
        margin_last * 1e3,
        run.summary.torque_saturations
    );
    assert!(drift < ENDURANCE_DRIFT_MAX, "q drifted by {drift}");
    assert!(
        creep < ENDURANCE_SOLE_CREEP_MAX,
        "the soles crept {creep} m"
    );
    assert!(margin_last >= ZMP_MARGIN_MIN, "ZMP margin {margin_last} m");
    assert!(
        margin_last >= margin_first - ENDURANCE_MARGIN_LOSS_MAX,
        "the ZMP margin fell from {margin_first} m to {margin_last} m"
    );
    assert!(step < STD_TORQUE_STEP, "max |Δτ| {step} N m");
    assert_eq!(contact_solver, 0, "contact-solver cap hits");
    assert_eq!(run.summary.torque_saturations, 0);
    assert_eq!(run.summary.torque_rate_violations, 0);
    for task in &run.summary.judged {
        assert_ne!(
            task.within_tolerance,
            Some(false),
            "`{}` beyond tolerance",
            task.name
        );
    }
}
