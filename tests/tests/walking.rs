//! Walking in the simulator (issue 17): the example walk and the scenarios of turning, side
//! steps and a dance walk, compiled, run from their start state and judged on the simulator's
//! state only. Every footprint is read from the simulator's sole pose at touch-down and compared
//! with the schedule's target; the ZMP comes from the simulator's force sensors.

use crate::scenario_support;

use nalgebra::Vector3;
use scenario_support::{compile, cycle_at, largest_torque_step, run_piece, Piece, Run};
use sot_backend::Backend as _;
use sot_control::controller::ControllerOptions;
use sot_model::dynamics::{forward_kinematics_positions, frame_placement, Data};
use sot_schedule::{Change, Generator};
use sot_testkit::alloc as alloc_counter;

/// How far a sole may land from its footprint, horizontally (m): the 1 cm.
const FOOTPRINT_POSITION_MAX: f64 = 0.01;
/// How far a sole's yaw may land from its footprint's (rad): the 2°.
const FOOTPRINT_YAW_MAX: f64 = 2.0 * std::f64::consts::PI / 180.0;
/// Largest horizontal slip of a sole while it supports (m): the 2 mm.
const SLIP_MAX: f64 = 2e-3;
/// How long after a touch-down the sole's pose is read (s): one control period, the first
/// cycle of the contact.
const TOUCH_DOWN_READ: f64 = 0.005;
/// How far outside the support polygon the ZMP may be (m): rounding, the ZMP on its edge.
const ZMP_EDGE: f64 = 1e-6;
/// The smallest ZMP margin a walk keeps inside the soles, in the simulator's state (m). Before
/// the joint limits' velocity damper, `examples/walk.sot` met its chest-pitch limit in one cycle
/// and the ZMP touched the edge (0.0 mm); every walk now keeps more than 2 cm.
const ZMP_MARGIN_MIN: f64 = 0.01;
/// The largest torque step between two cycles anywhere in a walk (N m); it was 88 N m in
/// `examples/walk.sot` when the chest pitch hit its limit, and is about 10 N m now.
const TORQUE_STEP_MAX: f64 = 15.0;
/// How closely the run summary's footprints agree with this test's reading of the simulator's
/// state (m, rad): both read the same configuration, so only rounding differs.
const SUMMARY_AGREEMENT: f64 = 1e-9;
/// How much larger the largest `|Δτ|` at a touch-down or lift-off may be than the largest while
/// walking away from them: the 3×, a touch-down without impact.
const EVENT_RATIO_MAX: f64 = 3.0;
/// Rounding of the cycle times against the schedule's (s).
const TIME_ROUNDING: f64 = 1e-9;
/// The window around a touch-down or lift-off in which `max |Δτ|` is taken (s).
const EVENT_WINDOW: f64 = 0.05;

/// Lift-offs of the schedule: the contact and the end of its release.
fn lift_offs(piece: &Piece) -> Vec<(String, f64)> {
    piece
        .schedule
        .transitions
        .iter()
        .filter_map(|t| match &t.change {
            Change::ReleaseContact { contact } => Some((contact.clone(), t.end)),
            _ => None,
        })
        .collect()
}

/// The sole pose (position, yaw) of a frame at a cycle, from the simulator's configuration.
fn sole_pose(piece: &Piece, run: &Run, frame: &str, cycle: usize) -> (Vector3<f64>, f64) {
    let model = &piece.model;
    let id = model.frame_id(frame).expect("the sole frame");
    let mut data = Data::new(model);
    forward_kinematics_positions(model, &mut data, &run.cycles[cycle].q);
    let pose = frame_placement(model, &data, id);
    let yaw = pose.rotation[(1, 0)].atan2(pose.rotation[(0, 0)]);
    (pose.translation, yaw)
}

fn wrap(angle: f64) -> f64 {
    (angle + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
}

/// Runs a walking piece and judges it; returns a line for the log.
fn judge(path: &str, expected_steps: usize) {
    let piece = compile(path);
    let run = run_piece(&piece, ControllerOptions::default());
    assert!(
        !run.summary.fell,
        "{path}: the robot fell: {:?}",
        run.summary.fall
    );
    let n = run.cycles.len();
    let horizon = piece.schedule.horizon;
    assert_eq!(n, cycle_at(&run, horizon), "{path}: the run completes");
    let downs = &piece.schedule.footprints;
    assert_eq!(
        downs.len(),
        expected_steps,
        "{path}: one footprint per footstep"
    );
    // Each footprint is the touch-down of its contact, and the foot's task then holds it.
    for down in downs {
        assert!(
            piece.schedule.transitions.iter().any(|t| t.start == down.time
                && matches!(&t.change, Change::MakeContact { contact } if *contact == down.contact)),
            "{path}: `{}` is made at {} s",
            down.contact,
            down.time
        );
        let task = if down.contact == "left_foot" {
            "lfoot"
        } else {
            "rfoot"
        };
        let phase = piece
            .schedule
            .phases
            .iter()
            .find(|p| p.start >= down.time - 1e-9)
            .expect("a phase after the touch-down");
        let held = phase
            .levels
            .iter()
            .flat_map(|level| &level.tasks)
            .find(|t| t.name == task)
            .map(|t| &t.reference.generator);
        let Some(Generator::Constant { value }) = held else {
            panic!("{path}: `{task}` holds its footprint after the touch-down");
        };
        assert_eq!(
            (value[0], value[1], value[5]),
            (down.position[0], down.position[1], down.yaw),
            "{path}: `{task}` holds the footprint"
        );
    }
    assert_eq!(
        run.summary.footprints.len(),
        downs.len(),
        "{path}: the summary reports every footprint"
    );
    let lifts = lift_offs(&piece);
    let mut worst_position: f64 = 0.0;
    let mut worst_yaw: f64 = 0.0;
    let mut worst_slip: f64 = 0.0;
    for (down, reported) in downs.iter().zip(&run.summary.footprints) {
        let frame = down.frame.name.as_str();
        let at = cycle_at(&run, down.time + TOUCH_DOWN_READ);
        let (p, yaw) = sole_pose(&piece, &run, frame, at);
        let position = (p.xy() - Vector3::from(down.position).xy()).norm();
        let yaw_error = wrap(yaw - down.yaw).abs();
        worst_position = worst_position.max(position);
        worst_yaw = worst_yaw.max(yaw_error);
        // Slip: while this foot supports, up to the start of its next release ramp (or the
        // end), while it still bears weight.
        let until = piece
            .schedule
            .transitions
            .iter()
            .filter(|t| t.start > down.time)
            .find(|t| matches!(&t.change, Change::ReleaseContact { contact } if *contact == down.contact))
            .map_or(horizon, |t| t.start);
        let end = cycle_at(&run, until - 0.5 * piece.schedule.control_period)
            .max(at + 1)
            .min(n);
        let mut slip: f64 = 0.0;
        for k in at..end {
            let (q, _) = sole_pose(&piece, &run, frame, k);
            slip = slip.max((q - p).xy().norm());
        }
        worst_slip = worst_slip.max(slip);
        // The summary read the same sole at the same cycle and over the same support.
        let landed = reported
            .landed
            .as_ref()
            .unwrap_or_else(|| panic!("{path}: the summary has `{}` landed", down.contact));
        assert_eq!(reported.contact, down.contact);
        assert!(
            (landed.t - run.cycles[at].t).abs() < 1e-9,
            "{path}: the summary reads `{}` at {} s, not {} s",
            down.contact,
            landed.t,
            run.cycles[at].t
        );
        assert!(
            (landed.error - position).abs() < SUMMARY_AGREEMENT
                && (landed.yaw_error - yaw_error).abs() < SUMMARY_AGREEMENT
                && (landed.slip - slip).abs() < SUMMARY_AGREEMENT,
            "{path}: the summary's landing of `{}` at {} s ({} m, {} rad, slip {} m) differs from \
             the simulator's ({position} m, {yaw_error} rad, slip {slip} m)",
            down.contact,
            down.time,
            landed.error,
            landed.yaw_error,
            landed.slip
        );
    }
    let margin = run
        .cycles
        .iter()
        .map(|c| c.zmp_margin)
        .fold(f64::INFINITY, f64::min);
    let events: Vec<f64> = downs
        .iter()
        .map(|d| d.time)
        .chain(lifts.iter().map(|(_, t)| *t))
        .collect();
    // Every cycle of the walk is either at a touch-down or lift-off (within `EVENT_WINDOW` of
    // one) or away from them, never neither: the largest step of each set.
    let near_event = |t: f64| {
        events
            .iter()
            .any(|e| (t - e).abs() <= EVENT_WINDOW + TIME_ROUNDING)
    };
    let first = events.iter().copied().fold(f64::INFINITY, f64::min);
    let last = events.iter().copied().fold(0.0, f64::max);
    let (mut event_step, mut steady): (f64, f64) = (0.0, 0.0);
    for k in cycle_at(&run, first - EVENT_WINDOW).max(1)..n {
        let t = run.cycles[k].t;
        let step = largest_torque_step(&run, k, k + 1);
        if near_event(t) {
            event_step = event_step.max(step);
        } else if t < last {
            steady = steady.max(step);
        }
    }
    println!(
        "{path}: {} footprints, worst {:.2} mm and {:.2} deg from their targets; slip {:.2} mm; \
         min ZMP margin {:.1} mm; max |Δτ| at touch-down and lift-off {event_step:.2} N m \
         (walking, away from them, {steady:.2} N m: ratio {:.2})",
        downs.len(),
        worst_position * 1e3,
        worst_yaw.to_degrees(),
        worst_slip * 1e3,
        margin * 1e3,
        event_step / steady
    );
    assert!(
        worst_position < FOOTPRINT_POSITION_MAX,
        "{path}: footprint off by {worst_position} m"
    );
    assert!(
        worst_yaw < FOOTPRINT_YAW_MAX,
        "{path}: footprint yaw off by {worst_yaw} rad"
    );
    assert!(
        worst_slip < SLIP_MAX,
        "{path}: a support foot slipped {worst_slip} m"
    );
    assert!(
        margin > -ZMP_EDGE,
        "{path}: the ZMP left the support polygon by {} m",
        -margin
    );
    assert!(
        margin > ZMP_MARGIN_MIN,
        "{path}: the ZMP came within {margin} m of the support polygon's edge"
    );
    assert!(
        event_step <= EVENT_RATIO_MAX * steady,
        "{path}: |Δτ| at touch-down and lift-off {event_step} N m is more than {EVENT_RATIO_MAX} \
         times the {steady} N m of walking away from them"
    );
    let overall = largest_torque_step(&run, 0, n);
    assert!(
        overall < TORQUE_STEP_MAX,
        "{path}: the torques jumped by {overall} N m between two cycles"
    );
}

#[test]
fn the_example_walks_ten_steps_forward_and_stops_in_double_support() {
    judge("examples/walk.sot", 10);
}

#[test]
fn the_robot_turns_ninety_degrees_in_four_steps() {
    judge("tests/scenarios/walk_turn.sot", 4);
}

#[test]
fn the_robot_side_steps_five_times_ten_centimetres_to_the_left() {
    judge("tests/scenarios/walk_side.sot", 10);
}

#[test]
fn the_robot_walks_six_steps_while_both_arms_wave() {
    judge("tests/scenarios/walk_dance.sot", 6);
}

/// How far a footprint of the second walk may be from where the first walk left the feet (m):
/// a quarter turn in place keeps each foot within a sole's half-length of it.
const SECOND_WALK_REACH: f64 = 0.12;

#[test]
fn a_second_walk_starts_where_the_first_left_the_feet() {
    let path = "tests/scenarios/walk_twice.sot";
    let piece = compile(path);
    let prints = &piece.schedule.footprints;
    assert_eq!(prints.len(), 9, "five steps forward, four turning");
    // The first walk ends with both feet 60 cm ahead of the start; the turn is planned there,
    // not from the nominal stance the piece started in.
    let (left, right) = (prints[3].position, prints[4].position);
    let middle = [(left[0] + right[0]) / 2.0, (left[1] + right[1]) / 2.0];
    assert!(
        middle[0] > 0.55,
        "the first walk ends at x = {} m",
        middle[0]
    );
    for print in &prints[5..] {
        let d = (print.position[0] - middle[0]).hypot(print.position[1] - middle[1]);
        assert!(
            d < SECOND_WALK_REACH,
            "{} at {} s lands {d} m from where the first walk left the feet",
            print.contact,
            print.time
        );
    }
    judge(path, 9);
}

/// How far the measured ZMP may be from the planned one, in median over the walk (m): the
/// measured median of `examples/walk.sot` is 7.4 mm (the simulator's ZMP leads and lags the
/// cart-table model's at the transfers).
const PLANNED_ZMP_MEDIAN_MAX: f64 = 0.01;

/// The run log of a walk holds the plan beside the measurements: `plan:com:*` is the CoM task's
/// reference, and the measured ZMP (the simulator's force sensors) stays close to `plan:zmp:*`.
#[test]
fn the_log_holds_the_planned_com_and_zmp_beside_the_measured_ones() {
    let piece = compile("examples/walk.sot");
    let mut session = piece.session(ControllerOptions::default());
    let mut sim = session.simulator().expect("the simulator builds");
    let stop = std::sync::atomic::AtomicBool::new(false);
    let mut log: Vec<u8> = Vec::new();
    let summary = session
        .run(
            &mut sim,
            sot_control::run::RunOptions::default(),
            Some(&mut log),
            &stop,
            |_| {},
        )
        .expect("the run completes");
    assert!(!summary.fell, "the robot fell: {:?}", summary.fall);
    let text = String::from_utf8(log).expect("a UTF-8 log");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let column = |name: &str| {
        header
            .iter()
            .position(|c| *c == name)
            .unwrap_or_else(|| panic!("no column `{name}`"))
    };
    let plan = ["plan:com:x", "plan:com:y", "plan:zmp:x", "plan:zmp:y"].map(column);
    let (reference, measured) = (
        [column("ref:com:0"), column("ref:com:1")],
        [column("zmp:x"), column("zmp:y")],
    );
    let mut distances = Vec::new();
    for line in lines {
        let fields: Vec<&str> = line.split(',').collect();
        let number = |i: usize| fields[i].parse::<f64>().ok();
        for axis in 0..2 {
            assert_eq!(number(plan[axis]), number(reference[axis]), "{line}");
        }
        if let (Some(px), Some(py), Some(zx), Some(zy)) = (
            number(plan[2]),
            number(plan[3]),
            number(measured[0]),
            number(measured[1]),
        ) {
            distances.push(((px - zx).powi(2) + (py - zy).powi(2)).sqrt());
        }
    }
    assert!(
        distances.len() > 2500,
        "{} cycles with both ZMPs",
        distances.len()
    );
    distances.sort_by(f64::total_cmp);
    let median = distances[distances.len() / 2];
    println!(
        "walk: measured ZMP from the planned one: median {:.1} mm, p95 {:.1} mm",
        median * 1e3,
        distances[distances.len() * 95 / 100] * 1e3
    );
    assert!(
        median < PLANNED_ZMP_MEDIAN_MAX,
        "the measured ZMP is {median} m from the plan in median"
    );
}

/// Each cycle from the third on that allocated, as (time, allocations), from the count its
/// observer read (the counts of the first two include the run's setup).
fn allocating_cycles(counts: &[(f64, usize)]) -> Vec<(f64, usize)> {
    counts
        .windows(2)
        .skip(1)
        .filter(|w| w[1].1 != w[0].1)
        .map(|w| (w[1].0, w[1].1 - w[0].1))
        .collect()
}

/// The whole run loop of a walk, every cycle after the first: the backend's state read, the
/// controller's cycle, the command sent, the measurements (ZMP, support, footprints, slip), the
/// summary's accumulation and the simulator's step. Counted between consecutive calls of the
/// observer, which only writes into storage reserved before the run.
#[test]
fn the_run_loop_of_a_walk_allocates_nothing_per_cycle() {
    let piece = compile("tests/scenarios/walk_turn.sot");
    let mut session = piece.session(ControllerOptions::default());
    let mut sim = session.simulator().expect("the simulator builds");
    let stop = std::sync::atomic::AtomicBool::new(false);
    let cycles = (piece.schedule.horizon / piece.schedule.control_period).round() as usize;
    let mut counts: Vec<(f64, usize)> = Vec::with_capacity(cycles + 1);
    let summary = session
        .run(
            &mut sim,
            sot_control::run::RunOptions::default(),
            None::<&mut std::io::Sink>,
            &stop,
            |sample| counts.push((sample.t, alloc_counter::count())),
        )
        .expect("the run completes");
    assert_eq!(counts.len(), cycles, "every cycle observed");
    let allocating = allocating_cycles(&counts);
    assert!(
        allocating.is_empty(),
        "cycles that allocated (time, allocations): {allocating:?}"
    );
    assert_eq!(summary.footprints.len(), 4);
}

/// How far the base estimated from the IMU and the legs may be from the simulator's base over
/// the walk (m).
const ESTIMATED_BASE_TOLERANCE: f64 = 0.01;

/// How far the estimated orientation may be from the simulator's (rad): it is the IMU's, which
/// the simulator computes from its own state.
const ESTIMATED_ORIENTATION_TOLERANCE: f64 = 1e-6;

/// The built-in simulator as a robot that reports its joints and an IMU on its base link, and
/// no base: the base entries of its states are zeros. It keeps the simulator's true base of each
/// period, in storage reserved before the run.
struct ImuOnly {
    sim: sot_sim::Simulator,
    info: sot_backend::BackendInfo,
    truth: Vec<[f64; 7]>,
}

impl sot_backend::Backend for ImuOnly {
    fn info(&self) -> &sot_backend::BackendInfo {
        &self.info
    }
    fn read_state(
        &mut self,
        state: &mut sot_backend::RobotState,
    ) -> Result<(), sot_backend::BackendError> {
        self.sim.read_state(state)?;
        let mut base = [0.0; 7];
        for (k, b) in base.iter_mut().enumerate() {
            *b = state.q[k];
            state.q[k] = 0.0;
        }
        for k in 0..6 {
            state.v[k] = 0.0;
        }
        self.truth.push(base);
        Ok(())
    }
    fn send_command(
        &mut self,
        command: &sot_backend::Command,
    ) -> Result<(), sot_backend::BackendError> {
        self.sim.send_command(command)
    }
    fn advance(&mut self) -> Result<(), sot_backend::BackendError> {
        self.sim.advance()
    }
    fn faults(&self) -> &sot_backend::FaultCounts {
        self.sim.faults()
    }
}

impl sot_backend::FallWatch for ImuOnly {
    fn first_fall(&self) -> Option<(f64, String)> {
        self.sim.first_fall()
    }
}

/// A robot that leaves its base to the controller walks as one that reports it: the controller's
/// estimate (the IMU's orientation, leg odometry on the loaded feet) follows the simulator's base
/// within `ESTIMATED_BASE_TOLERANCE` through every step, the footprints land, and the run loop
/// with the estimator allocates nothing per cycle.
#[test]
fn a_walk_on_a_robot_that_reports_only_an_imu_is_estimated_and_lands_its_steps() {
    let piece = compile("examples/walk.sot");
    let mut session = piece.session(ControllerOptions::default());
    let mut options = session.simulator_options();
    options.imu = Some("imu".into());
    let sim = session
        .simulator_with(options)
        .expect("the simulator builds");
    let mut info = sim.info().clone();
    assert!(
        info.imu_mount.is_some(),
        "the humanoid's IMU is on its base link"
    );
    info.base_estimated = false;
    let cycles = (piece.schedule.horizon / piece.schedule.control_period).round() as usize;
    let mut robot = ImuOnly {
        sim,
        info,
        truth: Vec::with_capacity(cycles + 1),
    };
    let mut estimated: Vec<[f64; 7]> = Vec::with_capacity(cycles + 1);
    let mut counts: Vec<(f64, usize)> = Vec::with_capacity(cycles + 1);
    let stop = std::sync::atomic::AtomicBool::new(false);
    let summary = session
        .run(
            &mut robot,
            sot_control::run::RunOptions::default(),
            None::<&mut std::io::Sink>,
            &stop,
            |sample| {
                let mut base = [0.0; 7];
                for (k, b) in base.iter_mut().enumerate() {
                    *b = sample.state.q[k];
                }
                estimated.push(base);
                counts.push((sample.t, alloc_counter::count()));
            },
        )
        .expect("the run completes");
    println!("{summary}");
    assert!(!summary.fell, "the robot does not fall");
    assert_eq!(estimated.len(), cycles, "every cycle observed");
    let mut worst = (0.0f64, 0usize);
    let mut worst_angle = 0.0f64;
    for (k, (e, t)) in estimated.iter().zip(&robot.truth).enumerate() {
        let d = ((e[0] - t[0]).powi(2) + (e[1] - t[1]).powi(2) + (e[2] - t[2]).powi(2)).sqrt();
        if d > worst.0 {
            worst = (d, k);
        }
        let rotation = |x: &[f64; 7]| {
            nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                x[6], x[3], x[4], x[5],
            ))
        };
        worst_angle = worst_angle.max(rotation(e).angle_to(&rotation(t)));
    }
    println!(
        "estimated base: within {:.2} mm of the simulator's (worst at {:.3} s), orientation within {:.2e} rad",
        worst.0 * 1e3,
        worst.1 as f64 * piece.schedule.control_period,
        worst_angle
    );
    assert!(
        worst.0 < ESTIMATED_BASE_TOLERANCE,
        "the estimate is {} m from the base at cycle {}",
        worst.0,
        worst.1
    );
    assert!(
        worst_angle < ESTIMATED_ORIENTATION_TOLERANCE,
        "the orientation is the IMU's: {worst_angle} rad"
    );
    let landed = summary
        .footprints
        .iter()
        .filter(|f| f.landed.is_some())
        .count();
    assert_eq!(landed, summary.footprints.len(), "every footprint lands");
    let allocating = allocating_cycles(&counts);
    assert!(
        allocating.is_empty(),
        "cycles that allocated (time, allocations): {allocating:?}"
    );
}

/// A robot that reports no base and no IMU on its base link to estimate it from is refused
/// before the first command, with the error that says what to send.
#[test]
fn a_robot_without_a_base_or_an_imu_on_it_is_refused() {
    let piece = compile("examples/walk.sot");
    let mut session = piece.session(ControllerOptions::default());
    let sim = session.simulator().expect("the simulator builds");
    let mut info = sim.info().clone();
    info.base_estimated = false;
    info.imu_mount = None;
    let mut robot = ImuOnly {
        sim,
        info,
        truth: Vec::new(),
    };
    let stop = std::sync::atomic::AtomicBool::new(false);
    let error = session
        .run(
            &mut robot,
            sot_control::run::RunOptions::default(),
            None::<&mut std::io::Sink>,
            &stop,
            |_| {},
        )
        .expect_err("no base to run on");
    assert!(
        matches!(
            error,
            sot_control::session::SessionError::Run(sot_control::run::RunError::NoBaseEstimate)
        ),
        "{error}"
    );
    assert!(robot.truth.is_empty(), "no state was read");
}
