//! Both sides of a session without a transport: the handshake, states and commands, the
//! rejection of every kind of bad datagram at the robot, and HMAC-SHA256 against RFC 4231.

use hmac::{Hmac, Mac};
use sha2::Sha256;
use sot_bridge::envelope::{Key, Kind, Reject, Sealer, HEADER_LEN, MAC_LEN};
use sot_bridge::message::{Announce, JointLimits, Mode, Reason, Start, Watchdog, MODE_TORQUE};
use sot_bridge::robot::{Phase, Received, RobotSide};
use sot_bridge::safety::{FallbackGains, Rung};
use sot_bridge::{ControllerSide, Incoming};

const SECRET: &[u8] = b"0123456789abcdef0123456789abcdef";

fn announce() -> Announce {
    Announce {
        nonce: 0,
        period_ns: 1_000_000,
        model_hash: [7; 32],
        modes: MODE_TORQUE | 2,
        nq: 9,
        nv: 8,
        has_imu: true,
        base_estimated: false,
        imu_placement: [0.1, 0.0, 0.05, 0.0, 0.0, 0.0, 1.0],
        watchdog: Watchdog {
            repeat: 2,
            hold: 3,
            damp: 3,
        },
        joints: ["l_knee", "r_knee"]
            .iter()
            .map(|name| JointLimits {
                name: name.to_string(),
                q_min: -2.0,
                q_max: 2.0,
                v_max: 5.0,
                tau_max: 100.0,
            })
            .collect(),
        wrench_frames: vec!["l_sole".into(), "r_sole".into()],
    }
}

fn robot(key: Key) -> RobotSide {
    let gains = FallbackGains {
        hold_kp: vec![50.0; 2],
        hold_kd: vec![5.0; 2],
        damp_kd: vec![2.0; 2],
    };
    RobotSide::new(announce(), key, gains)
}

/// A robot and a controller after the handshake.
fn running(key: Key) -> (RobotSide, ControllerSide) {
    let mut robot = robot(key.clone());
    let mut controller = ControllerSide::new(key, 0xC0FFEE);
    let (mut a, mut b) = ([0u8; 2048], [0u8; 2048]);
    let n = controller.hello(10, &mut a).unwrap();
    let Received::Announce(m) = robot.receive(&a[..n], 20, &mut b) else {
        panic!("no announce")
    };
    let got = controller
        .receive_announce(&b[..m])
        .expect("announce taken");
    assert_eq!(got.joints[1].name, "r_knee");
    assert_eq!(got.wrench_frames, vec!["l_sole", "r_sole"]);
    assert!(got.has_imu && !got.base_estimated, "{got:?}");
    assert_eq!(got.imu_placement, announce().imu_placement);
    let start = Start {
        mode: Mode::Torque,
        q_start: vec![0.0, 0.0, 0.6, 0.0, 0.0, 0.0, 1.0, 0.3, 0.3],
    };
    let n = controller.start(&start, 30, &mut a).unwrap();
    assert_eq!(robot.receive(&a[..n], 40, &mut b), Received::Start);
    assert_eq!(robot.far_from_start(&start.q_start, 1e-3), None);
    let mut q = start.q_start.clone();
    q[8] = 0.5;
    assert_eq!(robot.far_from_start(&q, 0.1).map(|(i, _)| i), Some(1));
    robot.run(&start.q_start);
    assert_eq!(robot.phase(), Phase::Running);
    (robot, controller)
}

#[test]
fn a_state_and_its_command_go_round_with_the_round_trip_time() {
    let (mut robot, mut controller) = running(Key::new(SECRET));
    let (mut a, mut b) = ([0u8; 2048], [0u8; 2048]);
    robot
        .state
        .q
        .copy_from_slice(&[0.0, 0.0, 0.6, 0.0, 0.0, 0.0, 1.0, 0.3, 0.3]);
    robot.state.wrenches[2] = 300.0;
    let n = robot.seal_state(1_000, &mut a).unwrap();
    assert!(matches!(
        controller.receive(&a[..n], 1_100),
        Incoming::State {
            round_trip_ns: None
        }
    ));
    assert_eq!(controller.state.wrenches[2], 300.0);
    assert_eq!(controller.state.tick, 0);
    controller.command.tick = 0;
    controller.command.tau.copy_from_slice(&[4.0, -4.0]);
    let n = controller.seal_command(2_000, &mut b).unwrap();
    assert_eq!(
        robot.receive(&b[..n], 2_050, &mut a),
        Received::Command { taken: true }
    );
    assert_eq!(robot.settle(), None);
    let mut tau = [0.0; 2];
    robot.torque(&robot.state.q.clone(), &[0.0; 8], 0.0, &mut tau);
    assert_eq!(tau, [4.0, -4.0]);
    robot.next_period();
    let n = robot.seal_state(2_250, &mut a).unwrap();
    // Sent at 2 000, back at 2 400, 200 ns of which the robot waited for its period.
    assert_eq!(
        controller.receive(&a[..n], 2_400),
        Incoming::State {
            round_trip_ns: Some(200)
        }
    );
    assert_eq!(controller.state.rung, Rung::Active as u8);
    assert_eq!(controller.state.tick, 1);
}

#[test]
fn the_robot_rejects_each_kind_of_bad_datagram_and_counts_it() {
    let key = Key::new(SECRET);
    let (mut robot, mut controller) = running(key.clone());
    let mut reply = [0u8; 2048];
    let mut out = [0u8; 2048];
    controller.command.tau.copy_from_slice(&[1.0, 1.0]);
    let n = controller.seal_command(1, &mut out).unwrap();
    let good = out[..n].to_vec();
    let expect = |robot: &mut RobotSide, bytes: &[u8], reject: Reject| {
        let before = robot.rejects().get(reject);
        let mut reply = [0u8; 2048];
        assert_eq!(
            robot.receive(bytes, 5, &mut reply),
            Received::Nothing,
            "{reject}"
        );
        assert_eq!(robot.rejects().get(reject), before + 1, "{reject}");
    };
    expect(&mut robot, &good[..HEADER_LEN - 1], Reject::Truncated);
    expect(&mut robot, &good[..good.len() - 1], Reject::Truncated);
    let mut bad = good.clone();
    bad[0] = b'X';
    expect(&mut robot, &bad, Reject::Malformed);
    let mut flipped = good.clone();
    flipped[HEADER_LEN + 20] ^= 0x40;
    expect(&mut robot, &flipped, Reject::Forged);
    let mut plain = Sealer::new(Key::none(), 1);
    let n = plain
        .seal(&mut out, Kind::Command, 1, 0, |w| w.u64(0))
        .unwrap();
    expect(&mut robot, &out[..n], Reject::Unauthenticated);
    let mut stranger = Sealer::new(key.clone(), 12345);
    let n = stranger
        .seal(&mut out, Kind::Command, 1, 0, |w| w.u64(0))
        .unwrap();
    expect(&mut robot, &out[..n], Reject::Foreign);
    let n = controller.seal_command(2, &mut out).unwrap();
    let second = out[..n].to_vec();
    let n = controller.seal_command(3, &mut out).unwrap();
    let third = out[..n].to_vec();
    assert_eq!(
        robot.receive(&third, 5, &mut reply),
        Received::Command { taken: true }
    );
    expect(&mut robot, &second, Reject::OutOfOrder);
    expect(&mut robot, &third, Reject::Replayed);
    // An authentic datagram whose command does not decode (torque mode with gains).
    controller.command.kp[0] = 3.0;
    let n = controller.seal_command(4, &mut out).unwrap();
    expect(&mut robot, &out[..n], Reject::Malformed);
    // A `Hello` while running belongs to another session.
    let mut other = ControllerSide::new(key, 99);
    let n = other.hello(6, &mut out).unwrap();
    expect(&mut robot, &out[..n], Reject::Foreign);
    assert_eq!(robot.rejects().total(), 10);
    assert_eq!(robot.safety.last_command().tau, vec![1.0, 1.0]);
}

#[test]
fn a_stale_announce_does_not_open_a_session() {
    let key = Key::new(SECRET);
    let mut robot = robot(key.clone());
    let (mut a, mut b) = ([0u8; 2048], [0u8; 2048]);
    let mut old = ControllerSide::new(key.clone(), 1);
    let n = old.hello(1, &mut a).unwrap();
    let Received::Announce(m) = robot.receive(&a[..n], 2, &mut b) else {
        panic!()
    };
    let mut fresh = ControllerSide::new(key, 2);
    assert!(fresh.receive_announce(&b[..m]).is_none());
    assert_eq!(fresh.rejects().get(Reject::Foreign), 1);
}

#[test]
fn stop_and_estop_reach_the_safety_contract_and_stopped_reaches_the_controller() {
    let (mut robot, mut controller) = running(Key::none());
    let (mut a, mut b) = ([0u8; 2048], [0u8; 2048]);
    let n = controller.seal_stop(1, &mut a).unwrap();
    assert!(matches!(
        robot.receive(&a[..n], 2, &mut b),
        Received::Stop(Some(_))
    ));
    assert_eq!(robot.safety.rung(), Rung::Hold);
    let n = controller.seal_estop(3, &mut a).unwrap();
    assert!(matches!(
        robot.receive(&a[..n], 4, &mut b),
        Received::EStop(Some(_))
    ));
    assert_eq!(robot.safety.rung(), Rung::Damp);
    let n = robot.end(Reason::EStop, 5, &mut a).unwrap();
    assert_eq!(
        controller.receive(&a[..n], 6),
        Incoming::Stopped(Reason::EStop)
    );
}

#[test]
fn unauthenticated_sessions_carry_no_tag() {
    let (mut robot, _) = running(Key::none());
    let mut out = [0u8; 4096];
    let n = robot.seal_state(1, &mut out).unwrap();
    let payload = 8 * 3 + 16 + 8 * (9 + 8 + 2 + 12 + 10);
    assert_eq!(n, HEADER_LEN + payload);
    let (mut robot, _) = running(Key::new(SECRET));
    assert_eq!(
        robot.seal_state(1, &mut out),
        Some(HEADER_LEN + payload + MAC_LEN)
    );
}

#[test]
fn hmac_sha256_matches_rfc_4231_test_case_2() {
    let mut mac = <Hmac<Sha256> as Mac>::new_from_slice(b"Jefe").unwrap();
    mac.update(b"what do ya want for nothing?");
    let tag: [u8; 32] = mac.finalize().into_bytes().into();
    let hex: String = tag.iter().map(|b| format!("{b:02x}")).collect();
    assert_eq!(
        hex,
        "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843"
    );
    // The envelope's tag is that HMAC over header and payload: one datagram checked by hand.
    let mut sealer = Sealer::new(Key::new(b"Jefe"), 5);
    let mut out = [0u8; 128];
    let n = sealer.seal(&mut out, Kind::Stop, 1, 2, |_| {}).unwrap();
    let mut mac = <Hmac<Sha256> as Mac>::new_from_slice(b"Jefe").unwrap();
    mac.update(&out[..HEADER_LEN]);
    assert_eq!(&out[HEADER_LEN..n], mac.finalize().into_bytes().as_slice());
}

#[test]
fn an_announce_with_an_unknown_imu_kind_or_a_non_unit_imu_quaternion_is_malformed() {
    let mut bytes = [0u8; 2048];
    let mut w = sot_bridge::wire::Writer::new(&mut bytes);
    announce().write(&mut w);
    let good = w.written().to_vec();
    assert_eq!(
        Announce::read(&good).map(|a| a.imu_placement),
        Ok(announce().imu_placement)
    );
    // The IMU byte follows the nonce, the period, the hash and the modes.
    let mut kind = good.clone();
    kind[8 + 8 + 32 + 1] = 3;
    assert_eq!(Announce::read(&kind), Err(Reject::Malformed));
    // The placement's quaternion w, the last f64, scaled off the unit sphere.
    let mut quaternion = good.clone();
    let w_at = quaternion.len() - 8;
    quaternion[w_at..].copy_from_slice(&2.0f64.to_le_bytes());
    assert_eq!(Announce::read(&quaternion), Err(Reject::Malformed));
    // Without its placement, the announce is truncated: malformed.
    assert_eq!(
        Announce::read(&good[..good.len() - 8]),
        Err(Reject::Malformed)
    );
}
