//! The handshake's refusals that the period and joint tests of `udp.rs` do not cover: a robot
//! whose URDF hash differs, whose sizes differ (another base), that accepts no torque commands,
//! and an address no socket can reach. Each is refused before anything moves, with its error.

use std::net::{SocketAddr, UdpSocket};
use std::thread::JoinHandle;
use std::time::Duration;

use sot_backend::Backend;
use sot_bridge::envelope::MAX_DATAGRAM;
use sot_bridge::message::{Announce, JointLimits, Watchdog, MODE_POSITION};
use sot_bridge::{FallbackGains, Key, Received, RobotSide};
use sot_model::model::{BaseKind, Model};
use sot_sim::{SimOptions, Simulator};
use sot_udp::sim_robot::{serve, SimRobotOptions};
use sot_udp::{UdpBackend, UdpError, UdpOptions};

/// The control period of the robot (s).
const PERIOD: f64 = 0.005;
/// How long a refused handshake may take (it is refused at the first `Announce`).
const HANDSHAKE: Duration = Duration::from_secs(5);

fn arm(base: BaseKind) -> Model {
    sot_testkit::load("models/arm7/arm7.urdf", base)
}

fn options(addr: SocketAddr) -> UdpOptions {
    let mut options = UdpOptions::new(addr, 10);
    options.handshake_timeout = HANDSHAKE;
    options
}

/// The fixed-base arm in the built-in simulator, served with `hash` as its URDF's hash.
fn sim_robot(hash: [u8; 32]) -> (SocketAddr, JoinHandle<()>) {
    let socket = UdpSocket::bind("127.0.0.1:0").expect("a loopback port");
    let addr = socket.local_addr().expect("its address");
    let handle = std::thread::spawn(move || {
        let sim_options = SimOptions {
            period: PERIOD,
            dt: 1e-3,
            ..SimOptions::default()
        };
        let mut sim = Simulator::new(arm(BaseKind::Fixed), sim_options).expect("the arm");
        let mut robot_options = SimRobotOptions::new(sim.info().n_actuated(), PERIOD);
        robot_options.model_hash = hash;
        robot_options.handshake_timeout = HANDSHAKE;
        serve(&mut sim, &socket, &robot_options).expect("the robot ends its session");
    });
    (addr, handle)
}

#[test]
fn a_robot_with_another_urdf_hash_is_refused() {
    let (addr, robot) = sim_robot([0xab; 32]);
    let model = arm(BaseKind::Fixed);
    let q = model.neutral();
    let error = UdpBackend::connect(&model, &"cd".repeat(32), PERIOD, &q, &options(addr))
        .expect_err("the hashes differ");
    assert!(matches!(error, UdpError::ModelMismatch { .. }), "{error}");
    let text = error.to_string();
    assert!(
        text.contains(&"ab".repeat(32)) && text.contains(&"cd".repeat(32)),
        "names both hashes: {text}"
    );
    robot.join().expect("the robot thread");
}

#[test]
fn a_robot_with_another_base_is_refused_by_its_sizes() {
    let (addr, robot) = sim_robot([0; 32]);
    // The same joints on a free-flyer base: 7 + 7 configuration entries where the robot has 7.
    let model = arm(BaseKind::FreeFlyer);
    let q = model.neutral();
    let error =
        UdpBackend::connect(&model, "", PERIOD, &q, &options(addr)).expect_err("the sizes differ");
    assert!(matches!(error, UdpError::SizeMismatch { .. }), "{error}");
    assert!(error.to_string().contains("nq = 14"), "{error}");
    robot.join().expect("the robot thread");
}

/// A bridge that announces the arm with position commands only and waits for the refusal.
fn position_only_robot() -> (SocketAddr, JoinHandle<bool>) {
    let socket = UdpSocket::bind("127.0.0.1:0").expect("a loopback port");
    let addr = socket.local_addr().expect("its address");
    let handle = std::thread::spawn(move || {
        let model = arm(BaseKind::Fixed);
        let joints: Vec<JointLimits> = model
            .joints()
            .iter()
            .filter(|j| j.nv == 1)
            .map(|j| JointLimits {
                name: j.name.clone(),
                q_min: model.lower_position_limit()[j.idx_q],
                q_max: model.upper_position_limit()[j.idx_q],
                v_max: model.velocity_limit()[j.idx_v],
                tau_max: model.effort_limit()[j.idx_v],
            })
            .collect();
        let n = joints.len();
        let announce = Announce {
            nonce: 0,
            period_ns: (PERIOD * 1e9).round() as u64,
            model_hash: [0; 32],
            modes: MODE_POSITION,
            nq: model.nq() as u16,
            nv: model.nv() as u16,
            has_imu: false,
            base_estimated: true,
            imu_placement: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
            watchdog: Watchdog {
                repeat: 5,
                hold: 100,
                damp: 200,
            },
            joints,
            wrench_frames: Vec::new(),
        };
        let gains = FallbackGains {
            hold_kp: vec![300.0; n],
            hold_kd: vec![10.0; n],
            damp_kd: vec![10.0; n],
        };
        let mut robot = RobotSide::new(announce, Key::none(), gains);
        let (mut rx, mut tx) = (vec![0u8; MAX_DATAGRAM], vec![0u8; MAX_DATAGRAM]);
        socket
            .set_read_timeout(Some(HANDSHAKE))
            .expect("a read timeout");
        let mut now = 1;
        while let Ok((m, from)) = socket.recv_from(&mut rx) {
            now += 1;
            match robot.receive(&rx[..m], now, &mut tx) {
                Received::Announce(k) => {
                    socket
                        .send_to(&tx[..k], from)
                        .expect("the announce is sent");
                }
                Received::Refused => return true,
                _ => {}
            }
        }
        false
    });
    (addr, handle)
}

#[test]
fn a_robot_without_torque_commands_is_refused() {
    let (addr, robot) = position_only_robot();
    let model = arm(BaseKind::Fixed);
    let q = model.neutral();
    let error = UdpBackend::connect(&model, "", PERIOD, &q, &options(addr))
        .expect_err("the robot takes no torques");
    assert!(
        matches!(
            error,
            UdpError::Mode {
                modes: 0b010,
                asked: "torque"
            }
        ),
        "{error}"
    );
    assert_eq!(
        error.to_string(),
        "the robot does not accept torque commands (it accepts position)"
    );
    assert!(
        robot.join().expect("the robot thread"),
        "the robot received the controller's refusal"
    );
}

#[test]
fn a_torque_only_robot_refuses_a_mixed_session() {
    let (addr, robot) = sim_robot([0; 32]);
    let model = arm(BaseKind::Fixed);
    let q = model.neutral();
    let mut options = options(addr);
    options.mode = sot_backend::CommandMode::Mixed;
    let error = UdpBackend::connect(&model, "", PERIOD, &q, &options)
        .expect_err("the robot takes torques only");
    assert_eq!(
        error.to_string(),
        "the robot does not accept mixed commands (it accepts torque)"
    );
    robot.join().expect("the robot thread");
}

#[test]
fn an_address_no_socket_can_reach_is_a_socket_error() {
    // A UDP socket may not connect to the broadcast address without `SO_BROADCAST`.
    let addr: SocketAddr = "255.255.255.255:9000".parse().expect("an address");
    let model = arm(BaseKind::Fixed);
    let q = model.neutral();
    let error = UdpBackend::connect(&model, "", PERIOD, &q, &options(addr))
        .expect_err("the socket cannot connect");
    assert!(matches!(error, UdpError::Socket { .. }), "{error}");
    assert!(
        error.to_string().contains("255.255.255.255:9000"),
        "{error}"
    );
}
