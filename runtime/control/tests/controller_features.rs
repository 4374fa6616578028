//! The gaze task, distance and feature limits and contact-force regularisation in the
//! simulator, in double support, each measured from the simulator's own state and sensors:
//! the head tracks a moving point (and survives a target behind it), a hand pulled towards the other stops at a distance limit,
//! the CoM asked lower stops at a height limit, and the right foot's measured force moves to
//! its reference while a force limit caps it in another run. And the typed errors that stop a
//! controller from being built or a run from going on.
#![allow(non_snake_case)]

use crate::scenario_support;

use std::sync::atomic::AtomicBool;

use nalgebra::{DVector, Vector3};
use scenario_support::{double_support, humanoid, phased, posture, simulator, task, with_frame};
use sot_backend::{
    Backend, BackendError, BackendInfo, Command, FallWatch, FaultCounts, RobotState,
};
use sot_control::controller::{Controller, ControllerError, ControllerOptions};
use sot_control::run::{run, start_state, CycleSample, RunError, RunSummary};
use sot_model::dynamics::{com, forward_kinematics_positions, frame_placement, Data};
use sot_model::model::{BaseKind, Model};
use sot_schedule::sampled::{Trajectories, TrajectoryError};
use sot_schedule::Schedule;
use sot_sim::{SimOptions, Simulator};

/// Time after which the gaze error is measured (s).
const GAZE_SETTLE: f64 = 0.5;
/// Largest RMS angle between the optical axis and the direction to the target (rad).
const GAZE_RMS_MAX: f64 = 0.02;
/// Largest angle in any cycle after the settling time (rad).
const GAZE_ANGLE_MAX: f64 = 0.05;
/// The palms' distance limit (m).
const PALMS_MIN: f64 = 0.15;
/// How far below a limit's bound the measured value may go (m): the one-step Taylor bound
/// holds the controller's prediction, and the simulator's contacts and the torque limits
/// differ from it a little.
const LIMIT_TOLERANCE: f64 = 3e-3;
/// A limit counts as hit when the measured value comes this close to its bound (m).
const HIT_MARGIN: f64 = 5e-3;
/// How much the CoM height task asks below the start (m), and where the limit is.
const COM_DROP: f64 = 0.08;
/// The height limit below the start (m).
const COM_LIMIT_DROP: f64 = 0.04;
/// The right foot's reference share of the weight.
const FORCE_SHARE: f64 = 0.6;
/// Largest distance of the right foot's mean measured normal force to its reference, as a
/// fraction of the weight, once the task is in.
const FORCE_TOLERANCE: f64 = 0.03;
/// The right foot's cap on its normal force, as a share of the weight.
const FORCE_CAP_SHARE: f64 = 0.4;
/// How far above its cap the measured force may go in any cycle after the first 0.1 s, as a
/// fraction of the weight: the simulator's contact forces are not the controller's.
const FORCE_CAP_TOLERANCE: f64 = 0.02;

fn frame_ref(model: &Model, name: &str) -> String {
    let id = model.frame_id(name).expect("frame exists").0;
    format!(r#"{{"name": "{name}", "index": {id}}}"#)
}

fn com_hold() -> String {
    task(
        "com",
        r#"{"kind": "com", "axes": ["x", "y"]}"#,
        30.0,
        r#"{"kind": "initial"}"#,
    )
}

/// The humanoid on the ground with the joints of `bends` at their angles (rad).
fn posed_simulator(model: &Model, bends: &[(&str, f64)]) -> Simulator {
    let mut sim = simulator(model);
    let mut q = sim.q().clone();
    for (name, angle) in bends {
        q[model.joints()[model.joint_id(name).expect("joint").0].idx_q] = *angle;
    }
    sim.set_state(&q, &DVector::zeros(model.nv()))
        .expect("state is valid");
    sim.place_on_ground();
    sim
}

/// Both elbows bent: the straight arm is singular for hand motion along it.
const BENT_ELBOWS: [(&str, f64); 2] = [("r_elbow", -0.8), ("l_elbow", -0.8)];

/// Knees bent with the feet flat: straight knees are singular for vertical CoM motion.
const BENT_KNEES: [(&str, f64); 6] = [
    ("l_hip_pitch", -0.3),
    ("l_knee", 0.6),
    ("l_ankle_pitch", -0.3),
    ("r_hip_pitch", -0.3),
    ("r_knee", 0.6),
    ("r_ankle_pitch", -0.3),
];

/// Runs `schedule` from the simulator's state, calling `observe` every cycle; returns the
/// summary and the controller's diagnostics.
fn run_from<O>(
    model: &Model,
    schedule: &Schedule,
    mut sim: Simulator,
    observe: O,
) -> (RunSummary, Controller)
where
    O: FnMut(&CycleSample),
{
    let mut controller = Controller::new(
        model.clone(),
        schedule,
        &Default::default(),
        ControllerOptions::default(),
    )
    .expect("controller builds");
    let stop = AtomicBool::new(false);
    let summary = run(
        &mut controller,
        &mut sim,
        schedule,
        Default::default(),
        None::<&mut std::io::Sink>,
        &stop,
        observe,
    )
    .expect("run completes");
    println!("{summary}");
    (summary, controller)
}

/// The world placement of `frame` in the measured configuration.
fn measured(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    frame: &str,
) -> (Vector3<f64>, nalgebra::Matrix3<f64>) {
    forward_kinematics_positions(model, data, q);
    let X_WF = frame_placement(model, data, model.frame_id(frame).expect("frame"));
    (X_WF.translation, X_WF.rotation)
}

#[test]
fn head_tracks_a_moving_point_while_standing() {
    let model = humanoid();
    let sim = simulator(&model);
    let mut data = Data::new(&model);
    let (head, _) = measured(&model, &mut data, sim.q(), "gaze");
    // The target 3 m ahead of the camera sweeps ±0.6 m sideways and ±0.3 m up at 0.25 Hz.
    let component = |value: f64, amplitude: f64| {
        format!(
            r#"{{"op": "sum", "terms": [{{"op": "const", "value": {value:?}}},
                {{"op": "sin", "amplitude": {amplitude:?}, "frequency": 0.25, "phase": 0.0}}]}}"#
        )
    };
    let target = move |t: f64| {
        let s = (2.0 * std::f64::consts::PI * 0.25 * t).sin();
        Vector3::new(head.x + 3.0, head.y + 0.6 * s, head.z + 0.3 * s)
    };
    let look = task(
        "look",
        &format!(
            r#"{{"kind": "gaze", "frame": {}, "axis": [1.0, 0.0, 0.0]}}"#,
            frame_ref(&model, "r_hand")
        ),
        30.0,
        &format!(
            r#"{{"kind": "expression", "components": [{}, {}, {}]}}"#,
            component(head.x + 3.0, 0.0),
            component(head.y, 0.6),
            component(head.z, 0.3)
        ),
    );
    let schedule = double_support(
        &model,
        4.0,
        &[
            format!(r#"{{"tasks": [{}], "limits": []}}"#, com_hold()),
            format!(r#"{{"tasks": [{look}], "limits": []}}"#),
            format!(r#"{{"tasks": [{}], "limits": []}}"#, posture(&model, 10.0)),
        ],
    );
    let schedule = with_frame(&schedule, &model, "gaze", "look");
    let (mut sum_squares, mut count, mut worst) = (0.0, 0usize, 0.0f64);
    let (summary, controller) = run_from(&model, &schedule, sim, |sample| {
        if sample.t < GAZE_SETTLE {
            return;
        }
        let (p, R_WF) = measured(&model, &mut data, &sample.state.q, "gaze");
        let to_target = (target(sample.t) - p).normalize();
        let angle = R_WF.column(0).dot(&to_target).clamp(-1.0, 1.0).acos();
        sum_squares += angle * angle;
        count += 1;
        worst = worst.max(angle);
    });
    let rms = (sum_squares / count as f64).sqrt();
    println!("gaze angle RMS {rms:.3e} rad, max {worst:.3e} rad after {GAZE_SETTLE} s");
    assert!(!summary.fell, "the robot fell: {:?}", summary.fall);
    assert!((summary.duration - 4.0).abs() < 1e-9);
    assert!(rms < GAZE_RMS_MAX, "gaze RMS angle {rms} rad");
    assert!(worst < GAZE_ANGLE_MAX, "gaze angle {worst} rad");
    let look = &controller.phases()[0].levels[2].tasks[0];
    assert_eq!(
        look.space.singular_evaluations, 0,
        "the target stayed in the cone"
    );
    assert_eq!(controller.counters().singular_features, 0);
}

#[test]
fn a_gaze_target_behind_the_head_is_counted_and_the_robot_stays_up() {
    let model = humanoid();
    let sim = simulator(&model);
    let mut data = Data::new(&model);
    let (head, _) = measured(&model, &mut data, sim.q(), "gaze");
    let look = task(
        "look",
        &format!(
            r#"{{"kind": "gaze", "frame": {}, "axis": [1.0, 0.0, 0.0]}}"#,
            frame_ref(&model, "r_hand")
        ),
        30.0,
        &format!(
            r#"{{"kind": "constant", "value": [{:?}, {:?}, {:?}]}}"#,
            head.x - 3.0,
            head.y + 0.5,
            head.z
        ),
    );
    let schedule = double_support(
        &model,
        2.0,
        &[
            format!(r#"{{"tasks": [{}], "limits": []}}"#, com_hold()),
            format!(r#"{{"tasks": [{look}], "limits": []}}"#),
            format!(r#"{{"tasks": [{}], "limits": []}}"#, posture(&model, 10.0)),
        ],
    );
    let schedule = with_frame(&schedule, &model, "gaze", "look");
    let mut finite = true;
    let (summary, controller) = run_from(&model, &schedule, sim, |sample| {
        finite &= sample.tau.iter().all(|tau| tau.is_finite());
    });
    let singular = controller.counters().singular_features;
    println!("{singular} singular gaze evaluations of {}", summary.cycles);
    assert!(!summary.fell, "the robot fell: {:?}", summary.fall);
    assert!((summary.duration - 2.0).abs() < 1e-9);
    assert!(finite, "every torque is finite");
    assert!(singular > 0, "the target behind the head is counted");
    assert_eq!(summary.solver_invalid_input, 0);
}

#[test]
fn a_distance_limit_stops_one_hand_pulled_to_the_other() {
    let model = humanoid();
    let sim = posed_simulator(&model, &BENT_ELBOWS);
    let mut data = Data::new(&model);
    let (left, _) = measured(&model, &mut data, sim.q(), "l_hand");
    let (right, _) = measured(&model, &mut data, sim.q(), "r_hand");
    let start = (left - right).norm();
    assert!(start > PALMS_MIN + 0.1, "the hands start {start} m apart");
    // The right hand is asked to the left hand's place, through the limit, while the left
    // hand holds its place.
    let reach = task(
        "reach",
        &format!(
            r#"{{"kind": "position", "frame": {}, "axes": ["x", "y", "z"]}}"#,
            frame_ref(&model, "r_hand")
        ),
        30.0,
        &format!(
            r#"{{"kind": "spline", "interpolation": "min_jerk", "knots": [
                {{"t": 0.0, "value": "initial"}}, {{"t": 2.0, "value": [{:?}, {:?}, {:?}]}}]}}"#,
            left.x, left.y, left.z
        ),
    );
    let hold = task(
        "hold",
        &format!(
            r#"{{"kind": "position", "frame": {}, "axes": ["x", "y", "z"]}}"#,
            frame_ref(&model, "l_hand")
        ),
        30.0,
        r#"{"kind": "initial"}"#,
    );
    let palms = format!(
        r#"{{"name": "palms", "kind": {{"kind": "feature",
            "feature": {{"kind": "distance", "a": {}, "b": {}}},
            "lower": [{PALMS_MIN:?}], "upper": [null]}}}}"#,
        frame_ref(&model, "l_hand"),
        frame_ref(&model, "r_hand")
    );
    let schedule = double_support(
        &model,
        3.5,
        &[
            format!(r#"{{"tasks": [], "limits": [{palms}]}}"#),
            format!(r#"{{"tasks": [{}], "limits": []}}"#, com_hold()),
            format!(r#"{{"tasks": [{reach}, {hold}], "limits": []}}"#),
            format!(r#"{{"tasks": [{}], "limits": []}}"#, posture(&model, 10.0)),
        ],
    );
    let mut closest = f64::INFINITY;
    let (summary, controller) = run_from(&model, &schedule, sim, |sample| {
        let (l, _) = measured(&model, &mut data, &sample.state.q, "l_hand");
        let (r, _) = measured(&model, &mut data, &sample.state.q, "r_hand");
        closest = closest.min((l - r).norm());
    });
    println!("hands {start:.4} m apart at the start, closest {closest:.4} m, limit {PALMS_MIN} m");
    assert!(!summary.fell, "the robot fell: {:?}", summary.fall);
    assert!((summary.duration - 3.5).abs() < 1e-9);
    assert!(
        closest >= PALMS_MIN - LIMIT_TOLERANCE,
        "the hands came {closest} m apart, below the {PALMS_MIN} m limit"
    );
    assert!(
        closest <= PALMS_MIN + HIT_MARGIN,
        "the limit was never reached: closest {closest} m"
    );
    // `reach` and `hold` share level 4 and end with errors within 1 % of each other (RMS
    // 5.63e-2 and 5.58e-2 m), so the level's diagnostic may name either: what matters is that it
    // names the distance limit that blocks them.
    let diagnostics = controller.diagnostics();
    assert!(
        diagnostics.iter().any(|d| {
            (d.message.contains("`reach` (level 4)") || d.message.contains("`hold` (level 4)"))
                && d.message.contains("`palms` rows `distance`")
        }),
        "the diagnostics name the distance limit: {diagnostics:#?}"
    );
}

#[test]
fn a_height_limit_stops_the_com_asked_lower() {
    let model = humanoid();
    let sim = posed_simulator(&model, &BENT_KNEES);
    let mut data = Data::new(&model);
    let c0 = *com(&model, &mut data, sim.q());
    let bound = c0.z - COM_LIMIT_DROP;
    let lower = task(
        "lower",
        r#"{"kind": "com", "axes": ["x", "y", "z"]}"#,
        30.0,
        &format!(
            r#"{{"kind": "spline", "interpolation": "min_jerk", "knots": [
                {{"t": 0.0, "value": "initial"}}, {{"t": 1.5, "value": [{:?}, {:?}, {:?}]}}]}}"#,
            c0.x,
            c0.y,
            c0.z - COM_DROP
        ),
    );
    let height = format!(
        r#"{{"name": "height", "kind": {{"kind": "feature",
            "feature": {{"kind": "com", "axes": ["z"]}}, "lower": [{bound:?}], "upper": [null]}}}}"#
    );
    let schedule = double_support(
        &model,
        3.0,
        &[
            format!(r#"{{"tasks": [], "limits": [{height}]}}"#),
            format!(r#"{{"tasks": [{lower}], "limits": []}}"#),
            format!(r#"{{"tasks": [{}], "limits": []}}"#, posture(&model, 10.0)),
        ],
    );
    let mut lowest = f64::INFINITY;
    let (summary, controller) = run_from(&model, &schedule, sim, |sample| {
        lowest = lowest.min(sample.com.z);
    });
    println!(
        "CoM from {:.4} m, lowest {lowest:.4} m, limit {bound:.4} m",
        c0.z
    );
    assert!(!summary.fell, "the robot fell: {:?}", summary.fall);
    assert!((summary.duration - 3.0).abs() < 1e-9);
    assert!(
        lowest >= bound - LIMIT_TOLERANCE,
        "the CoM went down to {lowest} m, below the {bound} m limit"
    );
    assert!(
        lowest <= bound + HIT_MARGIN,
        "the limit was never reached: lowest {lowest} m"
    );
    let diagnostics = controller.diagnostics();
    assert!(
        diagnostics
            .iter()
            .any(|d| d.message.contains("`lower`") && d.message.contains("`height` rows `z`")),
        "the diagnostics name the height limit: {diagnostics:#?}"
    );
}

/// The index of the right ankle's force sensor.
fn right_ankle_sensor(sim: &Simulator) -> usize {
    sim.info()
        .wrench_frames
        .iter()
        .position(|f| f == "r_ankle_ft")
        .expect("right ankle sensor")
}

/// The ground's force on the right foot in W, measured by its ankle sensor (N).
fn right_foot_force(
    model: &Model,
    data: &mut Data,
    sample: &CycleSample,
    sensor: usize,
) -> Vector3<f64> {
    let (_, R_WS) = measured(model, data, &sample.state.q, "r_ankle_ft");
    let w = sample.state.wrenches[sensor];
    R_WS * Vector3::new(w[0], w[1], w[2])
}

#[test]
fn a_force_limit_caps_the_measured_foot_force() {
    let model = humanoid();
    let weight = model.total_mass() * 9.81;
    let cap = FORCE_CAP_SHARE * weight;
    let grip = format!(
        r#"{{"name": "grip", "kind": {{"kind": "feature",
            "feature": {{"kind": "contact_force", "contact": "right_foot"}},
            "lower": [-1000.0, -1000.0, 0.0, -200.0, -200.0, -200.0],
            "upper": [1000.0, 1000.0, {cap:?}, 200.0, 200.0, 200.0]}}}}"#
    );
    let schedule = double_support(
        &model,
        2.0,
        &[
            format!(r#"{{"tasks": [], "limits": [{grip}]}}"#),
            format!(r#"{{"tasks": [{}], "limits": []}}"#, com_hold()),
            format!(r#"{{"tasks": [{}], "limits": []}}"#, posture(&model, 10.0)),
        ],
    );
    let sim = simulator(&model);
    let sensor = right_ankle_sensor(&sim);
    let mut data = Data::new(&model);
    let (mut largest, mut sum, mut count) = (0.0f64, 0.0, 0usize);
    let (summary, _) = run_from(&model, &schedule, sim, |sample| {
        if sample.t >= 0.1 {
            let f = right_foot_force(&model, &mut data, sample, sensor);
            largest = largest.max(f.z);
            sum += f.z;
            count += 1;
        }
    });
    let mean = sum / count as f64;
    println!("right foot normal force mean {mean:.1} N, largest {largest:.1} N, cap {cap:.1} N");
    assert!(!summary.fell, "the robot fell: {:?}", summary.fall);
    assert!((summary.duration - 2.0).abs() < 1e-9);
    assert!(
        largest <= cap + FORCE_CAP_TOLERANCE * weight,
        "the right foot carried {largest} N, above its {cap} N cap"
    );
    assert!(
        mean >= cap - FORCE_CAP_TOLERANCE * weight,
        "the cap is not what holds the force: mean {mean} N, cap {cap} N"
    );
}

#[test]
fn a_force_task_moves_the_measured_foot_force_to_its_reference() {
    let model = humanoid();
    let weight = model.total_mass() * 9.81;
    let reference = FORCE_SHARE * weight;
    let force = task(
        "share",
        r#"{"kind": "contact_force", "contact": "right_foot"}"#,
        1.0,
        &format!(r#"{{"kind": "constant", "value": [0.0, 0.0, {reference:?}, 0.0, 0.0, 0.0]}}"#),
    );
    let com_level = format!(r#"{{"tasks": [{}], "limits": []}}"#, com_hold());
    let force_level = format!(r#"{{"tasks": [{force}], "limits": []}}"#);
    let empty = r#"{"tasks": [], "limits": []}"#.to_string();
    let posture_level = format!(r#"{{"tasks": [{}], "limits": []}}"#, posture(&model, 10.0));
    let schedule = phased(
        &model,
        &[
            (
                0.0,
                1.0,
                vec![com_level.clone(), empty, posture_level.clone()],
            ),
            (
                1.0,
                1.5,
                vec![
                    com_level.clone(),
                    force_level.clone(),
                    posture_level.clone(),
                ],
            ),
            (1.5, 3.0, vec![com_level, force_level, posture_level]),
        ],
        r#"{"start": 1.0, "end": 1.5, "change": {"kind": "insert_task", "task": "share", "level": 2}}"#,
    );
    let sim = simulator(&model);
    let sensor = right_ankle_sensor(&sim);
    let mut data = Data::new(&model);
    let (mut before, mut after) = ((0.0, 0usize), (0.0, 0usize));
    let (summary, _) = run_from(&model, &schedule, sim, |sample| {
        let f = right_foot_force(&model, &mut data, sample, sensor);
        if (0.5..1.0).contains(&sample.t) {
            before = (before.0 + f.z, before.1 + 1);
        } else if sample.t >= 2.0 {
            after = (after.0 + f.z, after.1 + 1);
        }
    });
    let (before, after) = (before.0 / before.1 as f64, after.0 / after.1 as f64);
    println!(
        "right foot normal force {before:.1} N before, {after:.1} N after, reference {reference:.1} N"
    );
    assert!(!summary.fell, "the robot fell: {:?}", summary.fall);
    assert!((summary.duration - 3.0).abs() < 1e-9);
    assert!(
        (before - reference).abs() > 2.0 * FORCE_TOLERANCE * weight,
        "the reference {reference} N is not a change from {before} N"
    );
    assert!(
        (after - reference).abs() < FORCE_TOLERANCE * weight,
        "the right foot carries {after} N, reference {reference} N"
    );
}

/// A controller for `schedule` on `model`, without trajectories.
fn controller_for(model: &Model, schedule: &Schedule) -> Result<Controller, ControllerError> {
    Controller::new(
        model.clone(),
        schedule,
        &Trajectories::new(),
        ControllerOptions::default(),
    )
}

/// Runs `controller` on `backend` for `schedule` without a log.
fn run_without_log<B: Backend + FallWatch>(
    controller: &mut Controller,
    backend: &mut B,
    schedule: &Schedule,
) -> Result<RunSummary, RunError> {
    let stop = AtomicBool::new(false);
    run(
        controller,
        backend,
        schedule,
        Default::default(),
        None::<&mut std::io::Sink>,
        &stop,
        |_| {},
    )
}

#[test]
fn a_controller_refuses_another_base_a_missing_frame_and_unloaded_trajectories() {
    let model = humanoid();
    let schedule = double_support(&model, 0.1, &[]);
    let fixed = Model::from_urdf_file(
        scenario_support::repo_path("models/humanoid30/humanoid30.urdf"),
        BaseKind::Fixed,
    )
    .expect("the humanoid loads")
    .0;
    assert!(matches!(
        controller_for(&fixed, &schedule),
        Err(ControllerError::BaseMismatch {
            expected: "free_flyer",
            found: "fixed"
        })
    ));
    let mut far = schedule.clone();
    far.phases[0].contacts[0].frame.index = model.frames().len() as u32 + 5;
    match controller_for(&model, &far) {
        Err(ControllerError::BadIndex { item, name }) => {
            assert_eq!((item.as_str(), name.as_str()), ("left_foot", "l_sole"));
        }
        other => panic!("expected a bad index, got {:?}", other.err()),
    }
    let yoga = Schedule::from_json_str(
        &std::fs::read_to_string(scenario_support::repo_path(
            "tests/schedule/yoga.schedule.json",
        ))
        .expect("the fixture is readable"),
    )
    .expect("the fixture loads");
    assert!(matches!(
        controller_for(&model, &yoga),
        Err(ControllerError::Trajectory(TrajectoryError::NotLoaded { file }))
            if file == "yoga_hands.csv"
    ));
}

#[test]
fn a_start_contact_past_the_model_frames_is_refused() {
    let model = humanoid();
    let mut schedule = double_support(&model, 0.1, &[]);
    let past = model.frames().len() + 2;
    schedule.phases[0].contacts[1].frame.index = past as u32;
    assert!(matches!(
        start_state(&model, &schedule),
        Err(RunError::StartFrame { index, frames }) if index == past && frames == model.frames().len()
    ));
}

#[test]
fn a_run_stops_on_another_period_a_failing_log_and_a_stopped_backend() {
    let model = humanoid();
    let schedule = double_support(&model, 0.05, &[]);
    let mut controller = controller_for(&model, &schedule).expect("controller builds");
    let mut fast = Simulator::new(
        model.clone(),
        SimOptions {
            period: 0.002,
            ..SimOptions::for_model(&model)
        },
    )
    .expect("the simulator builds");
    assert!(matches!(
        run_without_log(&mut controller, &mut fast, &schedule),
        Err(RunError::PeriodMismatch { backend, schedule }) if backend == 0.002 && schedule == 0.005
    ));

    /// A log whose disk is full.
    struct FullDisk;
    impl std::io::Write for FullDisk {
        fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
            Err(std::io::Error::other("no space left on device"))
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    let mut sim = simulator(&model);
    let stop = AtomicBool::new(false);
    let mut controller = controller_for(&model, &schedule).expect("controller builds");
    let result = run(
        &mut controller,
        &mut sim,
        &schedule,
        Default::default(),
        Some(&mut FullDisk),
        &stop,
        |_| {},
    );
    assert!(
        matches!(result, Err(RunError::Log(_))),
        "{:?}",
        result.err()
    );

    /// The simulator behind a link that drops after `cycles` periods.
    struct Dropping {
        sim: Simulator,
        cycles: usize,
    }
    impl Backend for Dropping {
        fn info(&self) -> &BackendInfo {
            self.sim.info()
        }
        fn read_state(&mut self, state: &mut RobotState) -> Result<(), BackendError> {
            self.sim.read_state(state)
        }
        fn send_command(&mut self, command: &Command) -> Result<(), BackendError> {
            self.sim.send_command(command)
        }
        fn advance(&mut self) -> Result<(), BackendError> {
            if self.cycles == 0 {
                return Err(BackendError::Stopped {
                    reason: "the link dropped".into(),
                });
            }
            self.cycles -= 1;
            self.sim.advance()
        }
        fn faults(&self) -> &FaultCounts {
            self.sim.faults()
        }
    }
    impl FallWatch for Dropping {
        fn first_fall(&self) -> Option<(f64, String)> {
            self.sim.first_fall()
        }
    }
    let mut dropping = Dropping {
        sim: simulator(&model),
        cycles: 3,
    };
    let mut controller = controller_for(&model, &schedule).expect("controller builds");
    let result = run_without_log(&mut controller, &mut dropping, &schedule);
    match result {
        Err(RunError::Backend(error @ BackendError::Stopped { .. })) => {
            let code = miette::Diagnostic::code(&error).map(|code| code.to_string());
            assert_eq!(code.as_deref(), Some("sot::backend::stopped"));
        }
        other => panic!("expected a stopped backend, got {:?}", other.err()),
    }
}
