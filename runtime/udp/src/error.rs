//! The errors that keep a UDP session from starting.

/// Why the controller did not start on the robot.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum UdpError {
    /// The socket could not be opened or used.
    #[error("cannot use the UDP socket for `{addr}`: {source}")]
    #[diagnostic(
        code(sot::udp::socket),
        help("check the address, and that no other process holds the local port")
    )]
    Socket {
        /// The robot's address.
        addr: String,
        /// The system's error.
        source: std::io::Error,
    },
    /// No `Announce` came back.
    #[error("the robot at `{addr}` did not answer the handshake within {seconds} s")]
    #[diagnostic(
        code(sot::udp::no_robot),
        help("start the robot's bridge first (`python bridges/mujoco/bridge.py URDF --port PORT`), and give the same key to both sides")
    )]
    NoRobot {
        /// The robot's address.
        addr: String,
        /// How long the controller waited.
        seconds: f64,
    },
    /// The robot's joints are not the schedule's.
    #[error(
        "the robot's joints differ from the schedule's robot: {}",
        describe_joints(missing, extra)
    )]
    #[diagnostic(
        code(sot::udp::joint_mismatch),
        help("connect the robot the piece was compiled for, or recompile the piece against the robot's URDF")
    )]
    JointMismatch {
        /// Actuated joints of the schedule's robot that the robot does not announce.
        missing: Vec<String>,
        /// Joints the robot announces that the schedule's robot does not have.
        extra: Vec<String>,
    },
    /// The robot runs at another period.
    #[error(
        "the robot runs at a period of {robot} s but the schedule's control period is {schedule} s"
    )]
    #[diagnostic(
        code(sot::udp::period_mismatch),
        help("start the bridge with the schedule's period (`--period`), or compile the piece for the robot's")
    )]
    PeriodMismatch {
        /// The robot's period (s).
        robot: f64,
        /// The schedule's period (s).
        schedule: f64,
    },
    /// The robot's URDF is not the schedule's.
    #[error("the robot's model hash `{robot}` differs from the schedule's `{schedule}`")]
    #[diagnostic(
        code(sot::udp::model_mismatch),
        help("give the bridge the URDF the piece was compiled against")
    )]
    ModelMismatch {
        /// The robot's hash.
        robot: String,
        /// The schedule's hash.
        schedule: String,
    },
    /// The robot's base or sizes differ.
    #[error(
        "the robot has nq = {robot_nq}, nv = {robot_nv}, the schedule's robot nq = {nq}, nv = {nv}"
    )]
    #[diagnostic(
        code(sot::udp::size_mismatch),
        help("a free-flyer robot announces 7 + n configuration and 6 + n velocity entries; compile the piece with the robot's base")
    )]
    SizeMismatch {
        /// The robot's nq.
        robot_nq: usize,
        /// The robot's nv.
        robot_nv: usize,
        /// The model's nq.
        nq: usize,
        /// The model's nv.
        nv: usize,
    },
    /// The robot does not accept the command mode asked for.
    #[error("the robot does not accept {asked} commands (it accepts {})", accepted(*modes))]
    #[diagnostic(
        code(sot::udp::mode),
        help("run with a `--mode` the robot accepts, or enable the mode in the robot's bridge")
    )]
    Mode {
        /// The announced mode bits.
        modes: u8,
        /// The mode `sotc run --mode` asked for.
        asked: &'static str,
    },
}

fn accepted(modes: u8) -> String {
    let names: Vec<&str> = [(1, "torque"), (2, "position"), (4, "mixed")]
        .iter()
        .filter(|(bit, _)| modes & bit != 0)
        .map(|(_, name)| *name)
        .collect();
    if names.is_empty() {
        "no mode".to_string()
    } else {
        names.join(", ")
    }
}

fn describe_joints(missing: &[String], extra: &[String]) -> String {
    let list = |names: &[String]| {
        names
            .iter()
            .map(|n| format!("`{n}`"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    match (missing.is_empty(), extra.is_empty()) {
        (false, false) => format!(
            "the robot lacks {} and has {} besides",
            list(missing),
            list(extra)
        ),
        (false, true) => format!("the robot lacks {}", list(missing)),
        (true, false) => format!("the robot has {} besides", list(extra)),
        (true, true) => "the same joints".into(),
    }
}
