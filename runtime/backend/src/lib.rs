//! The backend interface between the controller and a robot, simulated or real.
//!
//! A controller runs one cycle per period: [`Backend::read_state`], compute, [`Backend::send_command`],
//! [`Backend::advance`]. The interface is shaped so that a network-attached robot fits too:
//!
//! - a command carries the period (`tick`) it was computed for, so a backend can tell a late
//!   command from a fresh one;
//! - sending never blocks and never fails because the link is slow: a command that does not arrive
//!   in time is *lost*, the backend holds its last command (documented per backend) and counts it;
//! - every problem the backend sees on its side (a lost or late command, a numerical fault in a
//!   simulator, a dropped link) is counted in [`FaultCounts`], never panicked; only problems that
//!   stop the run are returned as [`BackendError`].
//!
//! All buffers ([`RobotState`], [`Command`]) are allocated once by the caller with the sizes from
//! [`BackendInfo`], so the control cycle does not allocate.

use nalgebra::{DVector, UnitQuaternion, Vector3, Vector6};

/// Sizes and capabilities of a backend, fixed for its lifetime.
#[derive(Debug, Clone, PartialEq)]
pub struct BackendInfo {
    /// Size of the configuration vector q.
    pub nq: usize,
    /// Size of the velocity vector v.
    pub nv: usize,
    /// Names of the actuated joints, in the order of [`Command`] vectors, (n_actuated).
    pub actuated_joints: Vec<String>,
    /// Index in v of each actuated joint, (n_actuated).
    pub actuated_v_index: Vec<usize>,
    /// Control period in seconds: the time [`Backend::advance`] moves forward.
    pub period: f64,
    /// Names of the frames of the force/torque sensors, in the order of
    /// [`RobotState::wrenches`].
    pub wrench_frames: Vec<String>,
    /// Name of the IMU frame, when the backend reports an IMU.
    pub imu_frame: Option<String>,
    /// The IMU frame's placement in the base link, when the backend reports an IMU.
    pub imu_mount: Option<ImuMount>,
    /// Whether the base entries of [`RobotState::q`] and [`RobotState::v`] are the backend's
    /// estimate. When false, the backend reports an IMU and the controller estimates the base.
    pub base_estimated: bool,
}

/// Where the IMU is mounted on the base link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuMount {
    /// The IMU frame's position in the base link (m).
    pub position: Vector3<f64>,
    /// The IMU frame's orientation in the base link, `R_BI`.
    pub rotation: UnitQuaternion<f64>,
}

impl BackendInfo {
    /// Number of actuated joints, the length of every [`Command`] vector.
    pub fn n_actuated(&self) -> usize {
        self.actuated_joints.len()
    }
}

/// An IMU reading, expressed in the IMU frame `I`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuReading {
    /// Orientation of the IMU frame in the world, `R_WI`.
    pub orientation: UnitQuaternion<f64>,
    /// Angular velocity of the IMU frame in the world, expressed in `I` (rad/s).
    pub angular_velocity: Vector3<f64>,
    /// Proper acceleration (acceleration minus gravity) of the IMU origin, expressed in `I`
    /// (m/s²). An IMU at rest reads +9.81 upwards.
    pub linear_acceleration: Vector3<f64>,
}

impl Default for ImuReading {
    fn default() -> Self {
        Self {
            orientation: UnitQuaternion::identity(),
            angular_velocity: Vector3::zeros(),
            linear_acceleration: Vector3::zeros(),
        }
    }
}

/// The state a backend reports once per period.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotState {
    /// Time of the measurement in seconds, on the backend's clock.
    pub t: f64,
    /// Index of the period the measurement belongs to.
    pub tick: u64,
    /// Configuration, (nq), in the model's convention (base position, base quaternion x y z w,
    /// joint positions).
    pub q: DVector<f64>,
    /// Velocity, (nv): base linear and angular velocity in the base frame, joint velocities.
    pub v: DVector<f64>,
    /// Measured wrench of each force/torque sensor, `[force; torque]` in the sensor frame, in the
    /// order of [`BackendInfo::wrench_frames`].
    pub wrenches: Vec<Vector6<f64>>,
    /// The IMU reading, when the backend has an IMU.
    pub imu: Option<ImuReading>,
}

impl RobotState {
    /// Allocates a state buffer with the sizes of `info`.
    pub fn new(info: &BackendInfo) -> Self {
        Self {
            t: 0.0,
            tick: 0,
            q: DVector::zeros(info.nq),
            v: DVector::zeros(info.nv),
            wrenches: vec![Vector6::zeros(); info.wrench_frames.len()],
            imu: info.imu_frame.as_ref().map(|_| ImuReading::default()),
        }
    }
}

/// How a command drives the joints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CommandMode {
    /// The joint torques are `tau`; `q_ref` and `v_ref` are ignored.
    Torque,
    /// The backend's joint servo tracks `q_ref` and `v_ref`; `tau` is added as feedforward.
    /// This is how position-controlled robots (HRP-2 is one) are driven.
    PositionVelocity,
    /// Per joint: a joint with a non-zero gain in [`Command::kp`] or [`Command::kd`] is servoed
    /// as in [`CommandMode::PositionVelocity`], the others take `tau` alone.
    Mixed,
}

impl CommandMode {
    /// Whether joint `k` of `command` is servoed on its references.
    pub fn servoed(command: &Command, k: usize) -> bool {
        match command.mode {
            CommandMode::Torque => false,
            CommandMode::PositionVelocity => true,
            CommandMode::Mixed => command.kp[k] > 0.0 || command.kd[k] > 0.0,
        }
    }
}

/// A command for one period. Vectors have one entry per actuated joint, in the order of
/// [`BackendInfo::actuated_joints`].
#[derive(Debug, Clone, PartialEq)]
pub struct Command {
    /// How the command drives the joints.
    pub mode: CommandMode,
    /// The period the command was computed for (the `tick` of the state it answers).
    pub tick: u64,
    /// Joint torques in N·m (or N for prismatic joints), (n_actuated).
    pub tau: DVector<f64>,
    /// Joint position references, (n_actuated).
    pub q_ref: DVector<f64>,
    /// Joint velocity references, (n_actuated).
    pub v_ref: DVector<f64>,
    /// Servo stiffness the controller asks for, N·m/rad, (n_actuated): 0 in torque mode. A
    /// robot applies `tau + kp (q_ref − q) + kd (v_ref − v)`. A backend whose servo has gains of
    /// its own (the built-in simulator's `servo` option, a plant property like a motor board's)
    /// uses those, and reads these only for which joints are servoed in [`CommandMode::Mixed`].
    pub kp: DVector<f64>,
    /// Servo damping the controller asks for, N·m·s/rad, (n_actuated).
    pub kd: DVector<f64>,
}

impl Command {
    /// Allocates a zero-torque command with the sizes of `info`.
    pub fn new(info: &BackendInfo) -> Self {
        let n = info.n_actuated();
        Self {
            mode: CommandMode::Torque,
            tick: 0,
            tau: DVector::zeros(n),
            q_ref: DVector::zeros(n),
            v_ref: DVector::zeros(n),
            kp: DVector::zeros(n),
            kd: DVector::zeros(n),
        }
    }
}

/// The kinds of fault a backend counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FaultKind {
    /// A NaN or infinite value appeared in the state; the backend restored the last finite state.
    NonFinite,
    /// A velocity exceeded the backend's bound.
    ExplodingVelocity,
    /// The contact solver stopped at its iteration cap without meeting its tolerance.
    ContactSolver,
    /// The mass matrix could not be factorised.
    Factorization,
    /// No command arrived for a period; the backend held its last command.
    CommandLost,
    /// A command arrived after the period it was computed for had begun.
    CommandLate,
    /// A command was rejected (wrong size or non-finite values).
    CommandRejected,
    /// The link to the robot dropped a state message or timed out.
    Link,
}

impl FaultKind {
    /// Every kind, in a stable order (the order of reports).
    pub const ALL: [FaultKind; 8] = [
        FaultKind::NonFinite,
        FaultKind::ExplodingVelocity,
        FaultKind::ContactSolver,
        FaultKind::Factorization,
        FaultKind::CommandLost,
        FaultKind::CommandLate,
        FaultKind::CommandRejected,
        FaultKind::Link,
    ];

    /// A short lowercase name, used in logs and summaries.
    pub fn name(self) -> &'static str {
        match self {
            FaultKind::NonFinite => "non_finite",
            FaultKind::ExplodingVelocity => "exploding_velocity",
            FaultKind::ContactSolver => "contact_solver",
            FaultKind::Factorization => "factorization",
            FaultKind::CommandLost => "command_lost",
            FaultKind::CommandLate => "command_late",
            FaultKind::CommandRejected => "command_rejected",
            FaultKind::Link => "link",
        }
    }

    /// What the count means, in a few words for the run summary.
    pub fn meaning(self) -> &'static str {
        match self {
            FaultKind::NonFinite => "non-finite states, replaced by the last finite one",
            FaultKind::ExplodingVelocity => "velocities beyond the backend's bound",
            FaultKind::ContactSolver => {
                "simulator steps whose contact solver stopped at its sweep cap and used its last iterate"
            }
            FaultKind::Factorization => "mass matrices that could not be factorised",
            FaultKind::CommandLost => "periods without a command, the last one held",
            FaultKind::CommandLate => "commands that arrived late",
            FaultKind::CommandRejected => "commands rejected (wrong size or non-finite)",
            FaultKind::Link => "state messages dropped or timed out",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// Counters of the faults a backend saw, one per [`FaultKind`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FaultCounts {
    counts: [u64; FaultKind::ALL.len()],
}

impl FaultCounts {
    /// Counts one fault of `kind`.
    pub fn record(&mut self, kind: FaultKind) {
        self.counts[kind.index()] += 1;
    }

    /// The number of faults of `kind` so far.
    pub fn get(&self, kind: FaultKind) -> u64 {
        self.counts[kind.index()]
    }

    /// The number of faults of every kind so far.
    pub fn total(&self) -> u64 {
        self.counts.iter().sum()
    }

    /// The non-zero counters, in the order of [`FaultKind::ALL`].
    pub fn nonzero(&self) -> impl Iterator<Item = (FaultKind, u64)> + '_ {
        FaultKind::ALL
            .iter()
            .map(|&kind| (kind, self.get(kind)))
            .filter(|&(_, count)| count > 0)
    }
}

/// A problem that stops the run. Everything else is counted in [`FaultCounts`].
#[derive(Debug, Clone, PartialEq, thiserror::Error, miette::Diagnostic)]
pub enum BackendError {
    /// A command vector has the wrong length.
    #[error(
        "command vector `{name}` has {got} entries, the backend has {expected} actuated joints"
    )]
    #[diagnostic(
        code(sot::backend::command_size),
        help("allocate commands with `Command::new(backend.info())`")
    )]
    CommandSize {
        /// Which vector.
        name: &'static str,
        /// Its length.
        got: usize,
        /// The number of actuated joints.
        expected: usize,
    },
    /// The state buffer has the wrong size.
    #[error("state buffer has nq = {got_nq}, nv = {got_nv}, the backend has nq = {nq}, nv = {nv}")]
    #[diagnostic(
        code(sot::backend::state_size),
        help("allocate the state with `RobotState::new(backend.info())`")
    )]
    StateSize {
        /// nq of the buffer.
        got_nq: usize,
        /// nv of the buffer.
        got_nv: usize,
        /// nq of the backend.
        nq: usize,
        /// nv of the backend.
        nv: usize,
    },
    /// The robot is gone: the link dropped or the robot stopped itself.
    #[error("the backend stopped: {reason}")]
    #[diagnostic(code(sot::backend::stopped))]
    Stopped {
        /// What the backend reported.
        reason: String,
    },
}

/// A robot, simulated or real, driven one period at a time.
pub trait Backend {
    /// Sizes and capabilities, fixed for the backend's lifetime.
    fn info(&self) -> &BackendInfo;

    /// Copies the latest state into `state`, a buffer made by [`RobotState::new`].
    fn read_state(&mut self, state: &mut RobotState) -> Result<(), BackendError>;

    /// Hands over the command for the current period. It never blocks; a backend with latency
    /// applies it later, and a lost command is counted as [`FaultKind::CommandLost`].
    fn send_command(&mut self, command: &Command) -> Result<(), BackendError>;

    /// Moves to the next period: a simulator integrates one period, a real robot waits for it.
    fn advance(&mut self) -> Result<(), BackendError>;

    /// The faults counted so far.
    fn faults(&self) -> &FaultCounts;
}

/// What the run loop reads from the backend beyond the protocol: falls.
pub trait FallWatch {
    /// The first fall event so far: its time and a description.
    fn first_fall(&self) -> Option<(f64, String)>;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fault_counts_count_by_kind() {
        let mut counts = FaultCounts::default();
        counts.record(FaultKind::CommandLost);
        counts.record(FaultKind::CommandLost);
        counts.record(FaultKind::NonFinite);
        assert_eq!(counts.get(FaultKind::CommandLost), 2);
        assert_eq!(counts.get(FaultKind::ContactSolver), 0);
        assert_eq!(counts.total(), 3);
        let nonzero: Vec<_> = counts.nonzero().collect();
        assert_eq!(
            nonzero,
            vec![(FaultKind::NonFinite, 1), (FaultKind::CommandLost, 2)]
        );
    }

    #[test]
    fn fault_kind_order_matches_indices() {
        for (i, kind) in FaultKind::ALL.iter().enumerate() {
            assert_eq!(kind.index(), i, "{}", kind.name());
        }
    }
}
