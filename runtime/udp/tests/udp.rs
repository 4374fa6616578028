//! The UDP backend against the built-in simulator served as a robot (`sim_robot::serve`) on
//! loopback: the control cycle, socket I/O included, does not allocate; the clean stop ends the
//! session on both sides; the handshake refuses a robot whose period or joints differ, naming
//! what differs.

use sot_testkit::alloc as alloc_counter;

use std::net::{SocketAddr, UdpSocket};
use std::thread::JoinHandle;

use sot_backend::{Backend, Command, RobotState};
use sot_bridge::Reason;
use sot_model::model::BaseKind;
use sot_sim::{SimOptions, Simulator};
use sot_udp::sim_robot::{serve, SimRobotOptions, SimRobotReport};
use sot_udp::{UdpBackend, UdpError, UdpOptions};

/// The control period of the robot (s).
const PERIOD: f64 = 0.005;

/// Gains of the test's joint PD (N·m/rad, N·m·s/rad), holding the arm's start posture.
const KP: f64 = 300.0;
const KD: f64 = 10.0;

/// The fixed-base arm in the built-in simulator: a robot that cannot fall, for the cycle tests.
fn arm_sim() -> Simulator {
    let options = SimOptions {
        period: PERIOD,
        dt: 1e-3,
        ..SimOptions::default()
    };
    let arm = sot_testkit::load("models/arm7/arm7.urdf", BaseKind::Fixed);
    Simulator::new(arm, options).expect("the arm simulator builds")
}

/// The arm served on a loopback port by another thread; its report when the session ends.
fn robot() -> (SocketAddr, JoinHandle<SimRobotReport>) {
    let socket = UdpSocket::bind("127.0.0.1:0").expect("a loopback port");
    let addr = socket.local_addr().expect("its address");
    let handle = std::thread::spawn(move || {
        let mut sim = arm_sim();
        let options = SimRobotOptions::new(sim.info().n_actuated(), PERIOD);
        serve(&mut sim, &socket, &options).expect("the robot serves its session")
    });
    (addr, handle)
}

#[test]
fn the_cycle_does_not_allocate_and_the_clean_stop_ends_both_sides() {
    let (addr, robot) = robot();
    let sim = arm_sim();
    let model = sim.model().clone();
    let q0 = sim.q().clone();
    let mut backend = UdpBackend::connect(&model, "", PERIOD, &q0, &UdpOptions::new(addr, 200))
        .expect("the handshake matches");
    let info = backend.info().clone();
    let joints: Vec<(usize, usize)> = info
        .actuated_joints
        .iter()
        .map(|name| {
            let joint = model.joint(model.joint_id(name).expect("a joint"));
            (joint.idx_q, joint.idx_v)
        })
        .collect();
    let mut state = RobotState::new(&info);
    let mut command = Command::new(&info);
    let mut cycle = |backend: &mut UdpBackend| {
        backend.read_state(&mut state).expect("a state");
        for (k, &(iq, iv)) in joints.iter().enumerate() {
            command.tau[k] = KP * (q0[iq] - state.q[iq]) - KD * state.v[iv];
        }
        command.tick = state.tick;
        backend.send_command(&command).expect("sent");
        backend.advance().expect("advanced");
    };
    for _ in 0..20 {
        cycle(&mut backend);
    }
    let before = alloc_counter::count();
    for _ in 0..150 {
        cycle(&mut backend);
    }
    assert_eq!(
        alloc_counter::count() - before,
        0,
        "the UDP cycle allocates"
    );
    let report = backend.stop(std::time::Duration::from_secs(10));
    assert_eq!(report.states, 170);
    assert_eq!(report.states_lost, 0);
    assert_eq!(report.commands, 170);
    assert_eq!(report.commands_missed, 0, "{report:?}");
    assert!(report.round_trips >= 160, "{report:?}");
    assert!(
        report.round_trip_median_us > 0.0 && report.round_trip_max_us >= report.round_trip_p99_us
    );
    assert!(report.rejected.is_empty(), "{report:?}");
    assert!(
        report.ended.as_deref().unwrap_or("").contains("clean stop"),
        "{report:?}"
    );
    let robot = robot.join().expect("the robot thread");
    assert_eq!(robot.reason, Reason::CleanStop, "{robot:?}");
    assert_eq!(robot.fell_at, None, "{robot:?}");
    assert_eq!(robot.commands_missed, 0, "{robot:?}");
}

#[test]
fn a_robot_with_another_period_is_refused() {
    let (addr, robot) = robot();
    let sim = arm_sim();
    let error = UdpBackend::connect(sim.model(), "", 0.002, sim.q(), &UdpOptions::new(addr, 10))
        .expect_err("the periods differ");
    assert!(matches!(error, UdpError::PeriodMismatch { .. }), "{error}");
    assert!(error.to_string().contains("0.005"), "{error}");
    assert_eq!(
        robot.join().expect("the robot thread").reason,
        Reason::Mismatch
    );
}

#[test]
fn a_robot_with_other_joints_is_refused_by_name() {
    let (addr, robot) = robot();
    let humanoid = sot_testkit::humanoid();
    let q = humanoid.neutral();
    let error = UdpBackend::connect(&humanoid, "", PERIOD, &q, &UdpOptions::new(addr, 10))
        .expect_err("the joints differ");
    let text = error.to_string();
    assert!(matches!(error, UdpError::JointMismatch { .. }), "{text}");
    assert!(
        text.contains("l_knee"),
        "names a joint the robot lacks: {text}"
    );
    assert_eq!(
        robot.join().expect("the robot thread").reason,
        Reason::Mismatch
    );
}

#[test]
fn a_silent_address_is_refused_after_the_handshake_timeout() {
    // A socket that receives the hello and never answers: no bridge runs there.
    let silent = UdpSocket::bind("127.0.0.1:0").expect("a loopback port");
    let sim = arm_sim();
    let mut options = UdpOptions::new(silent.local_addr().expect("its address"), 10);
    options.handshake_timeout = std::time::Duration::from_millis(200);
    let error = UdpBackend::connect(sim.model(), "", PERIOD, sim.q(), &options)
        .expect_err("nobody answers");
    assert!(matches!(error, UdpError::NoRobot { .. }), "{error}");
}
