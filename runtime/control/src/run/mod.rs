//! The run loop: a schedule executed by the controller on a backend, with its log and summary.

pub mod estimator;
pub mod footprints;
pub mod judge;
pub mod log;
pub mod start;
mod summary;
pub mod support;
pub mod torque_jumps;
pub mod verdict;

use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use nalgebra::{DVector, Vector3};

use crate::controller::Controller;
use sot_backend::{Backend, BackendError, Command, CommandMode, FallWatch, RobotState};
use sot_model::dynamics::{
    center_of_pressure, com, forward_kinematics_positions, frame_placement, ContactWrench, Data,
};
use sot_model::model::{FrameId, Model};
use sot_model::spatial::Force;
use sot_schedule::{Axis, Feature, Schedule};

pub use start::{stance, start_state};
pub use summary::{FallReport, RunSummary, StartTilt, TaskSummary};
use support::SupportPolygon;
pub use verdict::{verdict, Check, CheckOptions, Verdict};

/// The joint servo the controller asks of the robot in position and mixed modes.
#[derive(Debug, Clone, PartialEq)]
pub struct ServoRequest {
    /// Closed-loop bandwidth of each servoed joint (Hz): `kp = M_ii ω²`, `kd = 2 M_ii ω` with
    /// `ω = 2π · bandwidth` and `M_ii` the joint's diagonal entry of the mass matrix at the first
    /// state, so that light and heavy joints answer alike (critically damped).
    pub bandwidth: f64,
    /// In [`CommandMode::Mixed`], the actuated joints that are servoed; the others take torques.
    pub joints: Vec<String>,
}

impl Default for ServoRequest {
    /// 10 Hz, no joint chosen.
    fn default() -> Self {
        ServoRequest {
            bandwidth: DEFAULT_SERVO_BANDWIDTH,
            joints: Vec::new(),
        }
    }
}

/// The default [`ServoRequest::bandwidth`] (Hz): stiff enough to hold the integrated references
/// against model errors, far below a 1 kHz servo's limit.
pub const DEFAULT_SERVO_BANDWIDTH: f64 = 10.0;

/// Options of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// How long to run (s); the schedule's horizon when `None`.
    pub duration: Option<f64>,
    /// Pace the loop to the wall clock and count deadline misses.
    pub realtime: bool,
    /// The command mode sent to the backend.
    pub mode: CommandMode,
    /// Stop at the first fall event.
    pub stop_on_fall: bool,
    /// The servo asked for in position and mixed modes.
    pub servo: ServoRequest,
}

impl Default for RunOptions {
    /// The whole schedule, as fast as possible, in torque mode, stopping at a fall.
    fn default() -> Self {
        RunOptions {
            duration: None,
            realtime: false,
            mode: CommandMode::Torque,
            stop_on_fall: true,
            servo: ServoRequest::default(),
        }
    }
}

/// Per-cycle measurements handed to an observer (tests, progress bars).
#[derive(Debug, Clone, Copy)]
pub struct CycleSample<'a> {
    /// Time (s).
    pub t: f64,
    /// The measured state.
    pub state: &'a RobotState,
    /// Measured CoM (m).
    pub com: Vector3<f64>,
    /// Measured ZMP from the force sensors, if there is a normal force.
    pub zmp: Option<Vector3<f64>>,
    /// Signed margin of the ZMP to the support polygon of the phase's contacts (m).
    pub zmp_margin: f64,
    /// The torques sent.
    pub tau: &'a DVector<f64>,
    /// The controller's phase.
    pub phase: usize,
}

/// The servo gains of a [`ServoRequest`] at configuration `q`, into `command` (zero for the
/// joints not servoed).
fn servo_gains(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    info: &sot_backend::BackendInfo,
    servoed: &[bool],
    bandwidth: f64,
    command: &mut Command,
) {
    let omega = 2.0 * std::f64::consts::PI * bandwidth;
    let m = sot_model::dynamics::crba(model, data, q);
    for (k, &iv) in info.actuated_v_index.iter().enumerate() {
        let inertia = m[(iv, iv)].max(0.0);
        let (kp, kd) = if servoed[k] {
            (inertia * omega * omega, 2.0 * inertia * omega)
        } else {
            (0.0, 0.0)
        };
        command.kp[k] = kp;
        command.kd[k] = kd;
    }
}

/// Runs `schedule` with `controller` on `backend`, writing the log to `log` when given, calling
/// `observe` every cycle, until the end, a fall (if asked) or `stop` becomes true (Ctrl-C).
pub fn run<B, W, O>(
    controller: &mut Controller,
    backend: &mut B,
    schedule: &Schedule,
    options: RunOptions,
    mut log: Option<&mut W>,
    stop: &AtomicBool,
    mut observe: O,
) -> Result<RunSummary, RunError>
where
    B: Backend + FallWatch,
    W: Write,
    O: FnMut(&CycleSample),
{
    let info = backend.info().clone();
    if (info.period - controller.period()).abs() > 1e-9 * controller.period() {
        return Err(RunError::PeriodMismatch {
            backend: info.period,
            schedule: controller.period(),
        });
    }
    let model = controller.model().clone();
    let mut data = Data::new(&model);
    let mut state = RobotState::new(&info);
    let mut command = Command::new(&info);
    command.mode = options.mode;
    let period = controller.period();
    let duration = options.duration.unwrap_or(schedule.horizon);
    let cycles = (duration / period).round() as usize;
    let sensor_frames: Vec<Option<FrameId>> = info
        .wrench_frames
        .iter()
        .map(|name| model.frame_id(name))
        .collect();
    // Backend actuated index k ↔ controller actuated index: both list joints by velocity index.
    let controller_of_backend: Vec<Option<usize>> = info
        .actuated_v_index
        .iter()
        .map(|iv| controller.actuated_v_index().iter().position(|c| c == iv))
        .collect();
    let task_names = controller.task_names().to_vec();
    let max_levels = controller
        .phases()
        .iter()
        .map(|p| p.problem.levels.len())
        .max()
        .unwrap_or(0);
    let max_points = controller.output().forces.len();
    let mut slacks = vec![f64::NAN; max_levels];
    let mut corners: Vec<Vector3<f64>> = Vec::with_capacity(64);
    let mut wrenches: Vec<ContactWrench> = Vec::with_capacity(sensor_frames.len());
    // The q index of each actuated joint, and which are servoed.
    let actuated_q: Vec<usize> = info
        .actuated_v_index
        .iter()
        .map(|&iv| {
            model
                .joints()
                .iter()
                .find(|j| j.idx_v == iv && j.nv == 1)
                .map_or(0, |j| j.idx_q)
        })
        .collect();
    let servoed: Vec<bool> = info
        .actuated_joints
        .iter()
        .map(|name| match options.mode {
            CommandMode::Torque => false,
            CommandMode::PositionVelocity => true,
            CommandMode::Mixed => options.servo.joints.iter().any(|j| j == name),
        })
        .collect();
    // A robot that leaves its base to the controller: estimate it from the IMU and the contacts.
    let mut estimator = match (info.base_estimated, info.imu_mount) {
        (true, _) => None,
        (false, None) => return Err(RunError::NoBaseEstimate),
        (false, Some(mount)) => {
            let frames: Vec<FrameId> = controller
                .phases()
                .iter()
                .flat_map(|p| p.contacts.iter().map(|c| c.frame))
                .collect();
            let (q_start, _) = start_state(&model, schedule)?;
            estimator::BaseEstimator::new(&model, mount, &frames).map(|e| (e, q_start))
        }
    };
    let mut summary = summary::Accumulator::new(
        controller,
        cycles,
        torque_jumps::JumpTracker::new(&info.actuated_joints, &schedule.transitions),
        footprints::FootprintTracker::new(schedule, &model, period),
    );
    // Each task's reference columns: its dimension (the first phase holding it decides), and for
    // each phase the (level, slot, first column) of its tasks.
    let mut reference_dims = vec![0usize; task_names.len()];
    for slot in controller
        .phases()
        .iter()
        .flat_map(|p| &p.levels)
        .flat_map(|l| &l.tasks)
    {
        if let Some(k) = task_names.iter().position(|n| *n == slot.name) {
            if reference_dims[k] == 0 {
                reference_dims[k] = slot.sample.value.len();
            }
        }
    }
    let reference_offsets: Vec<usize> = reference_dims
        .iter()
        .scan(0, |offset, &dim| {
            let start = *offset;
            *offset += dim;
            Some(start)
        })
        .collect();
    let reference_slots: Vec<Vec<(usize, usize, usize)>> = controller
        .phases()
        .iter()
        .map(|p| {
            let mut slots = Vec::new();
            for (l, level) in p.levels.iter().enumerate() {
                for (s, slot) in level.tasks.iter().enumerate() {
                    if let Some(k) = task_names.iter().position(|n| *n == slot.name) {
                        if slot.sample.value.len() == reference_dims[k] {
                            slots.push((l, s, reference_offsets[k]));
                        }
                    }
                }
            }
            slots
        })
        .collect();
    let mut references = vec![f64::NAN; reference_dims.iter().sum()];
    let plan_slots = plan_slots(schedule, controller);
    if let Some(out) = log.as_deref_mut() {
        let columns = log::Columns {
            q: q_names(&model),
            v: v_names(&model),
            tau: info.actuated_joints.clone(),
            points: max_points,
            tasks: task_names.clone(),
            references: reference_dims.clone(),
            levels: max_levels,
        };
        log::write_header(out, &columns).map_err(io_error)?;
    }
    let wall_start = Instant::now();
    let mut deadline_misses = 0u64;
    let mut completed = 0usize;
    for cycle in 0..cycles {
        if stop.load(Ordering::Relaxed) {
            summary.interrupted = true;
            break;
        }
        match backend.read_state(&mut state) {
            Ok(()) => {}
            // The robot ended the session (it fell back, stopped itself, or went silent): the
            // run ends with its log and summary, which say why.
            Err(BackendError::Stopped { reason }) => {
                summary.stopped_by_backend = Some(reason);
                break;
            }
            Err(error) => return Err(error.into()),
        }
        let t = state.t;
        if let Some((estimator, q_start)) = estimator.as_mut() {
            // The robot reports an IMU and no base: leg odometry on the last cycle's contacts.
            let last = controller.output();
            estimator.update(
                &model,
                &mut state,
                &controller.phases()[last.phase].contacts,
                &last.forces[..last.point_count],
                q_start,
                period,
            );
        }
        let cycle_start = Instant::now();
        let output = controller.step(t, &state.q, &state.v);
        let cycle_time = cycle_start.elapsed();
        for (k, map) in controller_of_backend.iter().enumerate() {
            command.tau[k] = map.map(|c| output.tau[c]).unwrap_or(0.0);
        }
        if options.mode != CommandMode::Torque {
            if cycle == 0 {
                servo_gains(
                    &model,
                    &mut data,
                    &state.q,
                    &info,
                    &servoed,
                    options.servo.bandwidth,
                    &mut command,
                );
            }
            // The references from the measured state: the position now, and the mean velocity
            // over the period under q̈, so that the reference the robot advances at it
            // (q_ref + v_ref t, docs/bridge.md) ends where integrating q̈ ends.
            for (k, (&iv, &iq)) in info.actuated_v_index.iter().zip(&actuated_q).enumerate() {
                command.q_ref[k] = state.q[iq];
                command.v_ref[k] = state.v[iv] + 0.5 * period * output.ddq[iv];
            }
        }
        command.tick = state.tick;
        backend.send_command(&command)?;
        let phase = output.phase;

        // Measurements from the backend's state: CoM, ZMP from the force sensors, support.
        let c = *com(&model, &mut data, &state.q);
        forward_kinematics_positions(&model, &mut data, &state.q);
        summary.footprints.cycle(t, &model, &data);
        if cycle == 0 {
            // The start's residual tilt: the most tilted plane sole of the first cycle.
            summary.start_tilt = controller.phases()[phase]
                .contacts
                .iter()
                .filter(|contact| contact.plane)
                .map(|contact| {
                    (
                        contact.frame,
                        start::sole_tilt(&model, &data, contact.frame),
                    )
                })
                .max_by(|a, b| a.1.total_cmp(&b.1));
        }
        wrenches.clear();
        for (frame, w) in sensor_frames.iter().zip(&state.wrenches) {
            if let Some(frame) = frame {
                let X_WS = frame_placement(&model, &data, *frame);
                let f = X_WS.rotation * w.fixed_rows::<3>(0);
                let n = X_WS.rotation * w.fixed_rows::<3>(3) + X_WS.translation.cross(&f);
                wrenches.push(ContactWrench {
                    wrench: Force::new(f, n),
                });
            }
        }
        let zmp = center_of_pressure(&wrenches, 0.0);
        corners.clear();
        for contact in &controller.phases()[phase].contacts {
            let X_WF = frame_placement(&model, &data, contact.frame);
            for p in &contact.points {
                corners.push(X_WF.act_point(p));
            }
        }
        let margin = match zmp {
            Some(p) if corners.len() >= 3 => SupportPolygon::hull(&corners).margin(&p),
            _ => f64::NAN,
        };
        for (slot, slack) in slacks.iter_mut().enumerate() {
            *slack = controller.phases()[phase]
                .stats
                .get(slot)
                .map(|s| s.last_slack)
                .unwrap_or(f64::NAN);
        }
        references.fill(f64::NAN);
        for &(l, s, offset) in &reference_slots[phase] {
            let value = &controller.phases()[phase].levels[l].tasks[s].sample.value;
            references[offset..offset + value.len()].copy_from_slice(value);
        }
        let plan = plan_slots[phase].map_or([f64::NAN; 4], |(l, s, x, y)| {
            let sample = &controller.phases()[phase].levels[l].tasks[s].sample;
            // The cart-table model's ZMP, p = c − (z_c/g) c̈ (Kajita et al., ICRA 2003, eq. 4),
            // at the measured CoM height above the ground.
            let lever = c.z / STANDARD_GRAVITY;
            [
                sample.value[x],
                sample.value[y],
                sample.value[x] - lever * sample.d2[x],
                sample.value[y] - lever * sample.d2[y],
            ]
        });
        let output = controller.output();
        summary.jumps.cycle(t, command.tau.as_slice());
        summary.cycle(
            t,
            controller.task_errors(),
            controller.task_measures(),
            controller.task_gave_way(),
            margin,
            cycle_time,
            controller.timing().solve,
        );
        if let Some(out) = log.as_deref_mut() {
            log::write_row(
                out,
                &log::Row {
                    t,
                    q: state.q.as_slice(),
                    v: state.v.as_slice(),
                    tau: command.tau.as_slice(),
                    forces: &output.forces,
                    com: c,
                    zmp: zmp.unwrap_or(Vector3::from_element(f64::NAN)),
                    plan,
                    task_errors: controller.task_errors(),
                    references: &references,
                    slacks: &slacks,
                    cycle_time: cycle_time.as_secs_f64(),
                    solve_time: controller.timing().solve.as_secs_f64(),
                },
            )
            .map_err(io_error)?;
        }
        observe(&CycleSample {
            t,
            state: &state,
            com: c,
            zmp,
            zmp_margin: margin,
            tau: &command.tau,
            phase,
        });
        backend.advance()?;
        completed = cycle + 1;
        if options.realtime {
            let target = Duration::from_secs_f64(period * (cycle + 1) as f64);
            let elapsed = wall_start.elapsed();
            if elapsed > target {
                deadline_misses += 1;
            } else {
                std::thread::sleep(target - elapsed);
            }
        }
        if options.stop_on_fall && backend.first_fall().is_some() {
            break;
        }
    }
    if let Some(out) = log {
        out.flush().map_err(io_error)?;
    }
    let wall = wall_start.elapsed().as_secs_f64();
    Ok(summary.finish(
        controller,
        backend.first_fall(),
        completed as f64 * period,
        wall,
        deadline_misses,
        backend
            .faults()
            .nonzero()
            .map(|(k, n)| (k.name().to_string(), n))
            .collect(),
    ))
}

fn io_error(error: std::io::Error) -> RunError {
    RunError::Log(error)
}

/// Why a run stopped early.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum RunError {
    /// The backend refused a command or state.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Backend(#[from] BackendError),
    /// The backend's period differs from the schedule's control period.
    #[error("the backend runs at a period of {backend} s but the schedule's control period is {schedule} s")]
    #[diagnostic(
        code(sot::run::period_mismatch),
        help("configure the backend with the schedule's `control_period`")
    )]
    PeriodMismatch {
        /// The backend's period (s).
        backend: f64,
        /// The schedule's control period (s).
        schedule: f64,
    },
    /// The backend reports neither a base estimate nor an IMU on the base link to build one.
    #[error("the robot reports no base estimate and no IMU on its base link to estimate it from")]
    #[diagnostic(
        code(sot::run::no_base_estimate),
        help("send the base pose and twist in the state, or an IMU reading with the IMU's placement on the base link (docs/bridge.md, Announce)")
    )]
    NoBaseEstimate,
    /// The log could not be written.
    #[error("cannot write the run log: {0}")]
    #[diagnostic(
        code(sot::run::log),
        help("check that the output directory is writable")
    )]
    Log(std::io::Error),
    /// The start posture names a joint that cannot take a start value.
    #[error("the start posture cannot set joint `{joint}`: {reason}")]
    #[diagnostic(
        code(sot::run::start_joint),
        help("list only revolute or prismatic joints, with finite values, in the start state")
    )]
    StartJoint {
        /// The joint's name (or `#index`).
        joint: String,
        /// Why.
        reason: String,
    },
    /// A contact of the first phase names a frame the model does not have.
    #[error(
        "the first phase's contact frame #{index} is not in the model, which has {frames} frames"
    )]
    #[diagnostic(
        code(sot::run::start_frame),
        help("add the schedule's derived frames to the model first (`Schedule::add_derived_frames`), or recompile the piece against this URDF")
    )]
    StartFrame {
        /// The frame's index in the schedule.
        index: usize,
        /// The model's frame count.
        frames: usize,
    },
    /// A plane contact's frame is not level at the start posture, once the base is levelled.
    #[error("the sole `{frame}` is tilted by {tilt:.4} rad at the start posture, once the base is levelled")]
    #[diagnostic(
        code(sot::run::start_tilted),
        help("the base can level the soles together but not against each other (tolerance 0.005 rad): change the start state so that `{frame}` is parallel to `{others}`, with the same roll and pitch at both ankles")
    )]
    StartTilted {
        /// The contact frame.
        frame: String,
        /// Angle between the frame's z axis and the vertical (rad), after levelling.
        tilt: f64,
        /// The other plane contacts of the start, joined by "`, `".
        others: String,
    },
}

/// Standard gravity (m/s²), the `g` of the cart-table model for the planned ZMP column.
const STANDARD_GRAVITY: f64 = 9.80665;

/// For each phase, the CoM task on `x` and `y` whose reference is the plan (a walk drives the
/// first such task): `(level, slot, index of x, index of y)` in the controller's stack.
fn plan_slots(
    schedule: &Schedule,
    controller: &Controller,
) -> Vec<Option<(usize, usize, usize, usize)>> {
    controller
        .phases()
        .iter()
        .enumerate()
        .map(|(p, stack)| {
            let (name, x, y) = schedule
                .phases
                .get(p)?
                .levels
                .iter()
                .flat_map(|level| &level.tasks)
                .find_map(|task| match &task.feature {
                    Feature::Com { axes } => Some((
                        task.name.as_str(),
                        axes.iter().position(|a| *a == Axis::X)?,
                        axes.iter().position(|a| *a == Axis::Y)?,
                    )),
                    _ => None,
                })?;
            stack.levels.iter().enumerate().find_map(|(l, level)| {
                let s = level.tasks.iter().position(|slot| slot.name == name)?;
                Some((l, s, x, y))
            })
        })
        .collect()
}

fn q_names(model: &sot_model::model::Model) -> Vec<String> {
    let mut names = vec![String::new(); model.nq()];
    for joint in model.joints().iter().skip(1) {
        if joint.kind == sot_model::model::JointKind::FreeFlyer {
            for (k, suffix) in ["x", "y", "z", "qx", "qy", "qz", "qw"].iter().enumerate() {
                names[joint.idx_q + k] = format!("base_{suffix}");
            }
        } else {
            for k in 0..joint.nq {
                names[joint.idx_q + k] = joint.name.clone();
            }
        }
    }
    names
}

fn v_names(model: &sot_model::model::Model) -> Vec<String> {
    let mut names = vec![String::new(); model.nv()];
    for joint in model.joints().iter().skip(1) {
        if joint.nv == 6 {
            for (k, suffix) in ["vx", "vy", "vz", "wx", "wy", "wz"].iter().enumerate() {
                names[joint.idx_v + k] = format!("base_{suffix}");
            }
        } else {
            for k in 0..joint.nv {
                names[joint.idx_v + k] = joint.name.clone();
            }
        }
    }
    names
}
