//! The built-in simulator served as a robot over UDP: a bridge written with
//! [`sot_bridge::RobotSide`], as a bridge for a real robot would be.
//!
//! Each period it sends the simulator's state, waits for the command that answers it (in
//! lockstep, up to [`SimRobotOptions::command_timeout`]; on the wall clock, until the period's
//! end), settles the safety rung, applies the safety contract's torques and integrates one period.

use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use nalgebra::DVector;
use sot_backend::FallWatch;
use sot_backend::{Backend, Command, CommandMode, RobotState};
use sot_bridge::envelope::MAX_DATAGRAM;
use sot_bridge::message::{Announce, JointLimits, Watchdog, MODE_TORQUE};
use sot_bridge::{Cause, FallbackGains, Key, Phase, Reason, Received, RobotSide, Transition};
use sot_sim::Simulator;

/// How the simulator robot paces its periods.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pace {
    /// A period ends when its command arrived, or after the command timeout.
    Lockstep,
    /// A period ends on the wall clock.
    Wall,
}

/// Options of the simulator robot.
#[derive(Debug, Clone)]
pub struct SimRobotOptions {
    /// The pre-shared key.
    pub key: Key,
    /// The watchdog's rungs.
    pub watchdog: Watchdog,
    /// The fallback gains of the hold and the damping.
    pub gains: FallbackGains,
    /// How periods are paced.
    pub pace: Pace,
    /// In lockstep, how long a period waits for its command.
    pub command_timeout: Duration,
    /// How long to wait for a controller's `Hello`.
    pub handshake_timeout: Duration,
    /// SHA-256 of the URDF, when known.
    pub model_hash: [u8; 32],
}

impl SimRobotOptions {
    /// Lockstep, no key, a watchdog of 5 repeated periods, 0.5 s hold, 1 s damping, and hold
    /// gains of 300 N·m/rad and 10 N·m·s/rad, damping 10 N·m·s/rad, for `n` joints at `period`.
    pub fn new(n: usize, period: f64) -> Self {
        let periods = |seconds: f64| (seconds / period).round() as u32;
        SimRobotOptions {
            key: Key::none(),
            watchdog: Watchdog {
                repeat: 5,
                hold: periods(0.5),
                damp: periods(1.0),
            },
            gains: FallbackGains {
                hold_kp: vec![300.0; n],
                hold_kd: vec![10.0; n],
                damp_kd: vec![10.0; n],
            },
            pace: Pace::Lockstep,
            command_timeout: Duration::from_millis(200),
            handshake_timeout: Duration::from_secs(10),
            model_hash: [0; 32],
        }
    }
}

/// What happened on the robot's side of a session.
#[derive(Debug, Clone, PartialEq)]
pub struct SimRobotReport {
    /// How the session ended.
    pub reason: Reason,
    /// Periods run after `Start`.
    pub periods: u64,
    /// The rung changes.
    pub transitions: Vec<Transition>,
    /// Rejected datagrams, by kind name.
    pub rejected: Vec<(&'static str, u64)>,
    /// Periods without a fresh command.
    pub commands_missed: u64,
    /// The time of the first fall event of the simulator, if any.
    pub fell_at: Option<f64>,
}

/// Serves `sim` on `socket` to one controller: the handshake, then periods until the session
/// ends (a clean stop, an emergency stop, the watchdog, or a fall), which is reported.
pub fn serve(
    sim: &mut Simulator,
    socket: &UdpSocket,
    options: &SimRobotOptions,
) -> std::io::Result<SimRobotReport> {
    let info = sim.info().clone();
    let model = sim.model().clone();
    let limits: Vec<JointLimits> = info
        .actuated_joints
        .iter()
        .zip(&info.actuated_v_index)
        .map(|(name, &iv)| {
            let joint = model.joint(model.joint_id(name).expect("an actuated joint"));
            JointLimits {
                name: name.clone(),
                q_min: model.lower_position_limit()[joint.idx_q],
                q_max: model.upper_position_limit()[joint.idx_q],
                v_max: model.velocity_limit()[iv],
                tau_max: model.effort_limit()[iv],
            }
        })
        .collect();
    let joint_q: Vec<usize> = info
        .actuated_joints
        .iter()
        .map(|name| model.joint(model.joint_id(name).expect("joint")).idx_q)
        .collect();
    let base = model
        .joints()
        .iter()
        .find(|j| j.nq == 7)
        .map(|j| (j.idx_q, j.idx_v));
    let announce = Announce {
        nonce: 0,
        period_ns: (info.period * 1e9).round() as u64,
        model_hash: options.model_hash,
        modes: MODE_TORQUE,
        nq: info.nq as u16,
        nv: info.nv as u16,
        has_imu: false,
        base_estimated: true,
        imu_placement: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
        watchdog: options.watchdog,
        joints: limits,
        wrench_frames: info.wrench_frames.clone(),
    };
    let nj = announce.joints.len();
    let mut robot = RobotSide::new(announce, options.key.clone(), options.gains.clone());
    let mut rx = vec![0u8; MAX_DATAGRAM];
    let mut tx = vec![0u8; MAX_DATAGRAM];
    let epoch = Instant::now();
    let now = || epoch.elapsed().as_nanos() as u64 + 1;
    let mut transitions = Vec::new();
    let mut state = RobotState::new(&info);
    let mut command = Command::new(&info);
    command.mode = CommandMode::Torque;
    let mut tau = vec![0.0; nj];
    let mut q_robot = vec![0.0; info.nq];
    let mut v_robot = vec![0.0; info.nv];

    // The handshake: answer `Hello`s until a `Start`.
    let deadline = epoch + options.handshake_timeout;
    let mut peer: Option<SocketAddr> = None;
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Err(std::io::Error::new(
                std::io::ErrorKind::TimedOut,
                "no controller started a session",
            ));
        }
        socket.set_read_timeout(Some(left))?;
        let (n, from) = match socket.recv_from(&mut rx) {
            Ok(x) => x,
            Err(e) if is_timeout(&e) => continue,
            Err(e) => return Err(e),
        };
        if peer.is_some_and(|p| p != from) && robot.phase() == Phase::Announced {
            // Only the controller whose `Hello` was answered may start the session.
            if rx.get(6) != Some(&1) {
                continue;
            }
        }
        match robot.receive(&rx[..n], now(), &mut tx) {
            Received::Announce(m) => {
                socket.send_to(&tx[..m], from)?;
                peer = Some(from);
            }
            Received::Start if peer == Some(from) => {
                let start = robot.start.clone().expect("a start");
                let (q0, v0) = model_state(&start.q_start, base, &joint_q, info.nq, info.nv);
                sim.set_state(&q0, &v0)
                    .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidInput, e))?;
                transitions.push(robot.run(&start.q_start));
                break;
            }
            Received::Refused => {
                return Ok(report(&robot, Reason::Mismatch, 0, transitions, None));
            }
            _ => {}
        }
    }
    let peer = peer.expect("a peer");
    let period = Duration::from_secs_f64(info.period);
    let mut periods = 0u64;
    let reason = loop {
        let period_start = Instant::now();
        sim.read_state(&mut state)
            .map_err(|e| std::io::Error::other(e.to_string()))?;
        to_robot(
            &state,
            base,
            &joint_q,
            &info.actuated_v_index,
            &mut q_robot,
            &mut v_robot,
        );
        robot.state.q.copy_from_slice(&q_robot);
        robot.state.v.copy_from_slice(&v_robot);
        for (chunk, w) in robot
            .state
            .wrenches
            .chunks_exact_mut(6)
            .zip(&state.wrenches)
        {
            chunk.copy_from_slice(w.as_slice());
        }
        if let Some(m) = robot.seal_state(now(), &mut tx) {
            let _ = socket.send_to(&tx[..m], peer);
        }
        // Wait for the command of this period (or, once fallen back, not at all).
        let wait_end = match options.pace {
            Pace::Lockstep => period_start + options.command_timeout,
            Pace::Wall => period_start + period,
        };
        let commanded = matches!(
            robot.safety.rung(),
            sot_bridge::Rung::Active | sot_bridge::Rung::Repeat
        ) && robot.safety.cause().is_none();
        let mut got = false;
        while commanded && !got {
            let left = wait_end.saturating_duration_since(Instant::now());
            if left.is_zero() {
                break;
            }
            socket.set_read_timeout(Some(left))?;
            let (n, from) = match socket.recv_from(&mut rx) {
                Ok(x) => x,
                Err(e) if is_timeout(&e) => break,
                Err(e) if e.kind() == std::io::ErrorKind::ConnectionRefused => break,
                Err(e) => return Err(e),
            };
            if from != peer {
                continue;
            }
            match robot.receive(&rx[..n], now(), &mut tx) {
                Received::Command { taken: true } => got = true,
                Received::Stop(t) | Received::EStop(t) => {
                    transitions.extend(t);
                    break;
                }
                _ => {}
            }
        }
        if !commanded {
            // Stops still arrive while falling back.
            socket.set_nonblocking(true)?;
            while let Ok((n, from)) = socket.recv_from(&mut rx) {
                if from == peer {
                    if let Received::Stop(t) | Received::EStop(t) =
                        robot.receive(&rx[..n], now(), &mut tx)
                    {
                        transitions.extend(t);
                    }
                }
            }
            socket.set_nonblocking(false)?;
        }
        transitions.extend(robot.settle());
        robot.torque(&q_robot, &v_robot, 0.0, &mut tau);
        command.tick = state.tick;
        command.tau.as_mut_slice().copy_from_slice(&tau);
        sim.send_command(&command)
            .map_err(|e| std::io::Error::other(e.to_string()))?;
        sim.advance()
            .map_err(|e| std::io::Error::other(e.to_string()))?;
        robot.next_period();
        periods += 1;
        if sim.first_fall().is_some() {
            break Reason::RobotFault;
        }
        if robot.safety.is_disabled() {
            break match robot.safety.cause() {
                Some(Cause::CleanStop) => Reason::CleanStop,
                Some(Cause::EStop) => Reason::EStop,
                _ => Reason::Watchdog,
            };
        }
        if options.pace == Pace::Wall {
            std::thread::sleep((period_start + period).saturating_duration_since(Instant::now()));
        }
    };
    if let Some(m) = robot.end(reason, now(), &mut tx) {
        let _ = socket.send_to(&tx[..m], peer);
    }
    let fell_at = sim.first_fall().map(|(t, _)| t);
    Ok(report(&robot, reason, periods, transitions, fell_at))
}

fn report(
    robot: &RobotSide,
    reason: Reason,
    periods: u64,
    transitions: Vec<Transition>,
    fell_at: Option<f64>,
) -> SimRobotReport {
    SimRobotReport {
        reason,
        periods,
        transitions,
        rejected: robot
            .rejects()
            .nonzero()
            .map(|(r, n)| (r.name(), n))
            .collect(),
        commands_missed: robot.safety.missed_total,
        fell_at,
    }
}

/// The protocol's layout (base, then the joints in the robot's order) into the model's.
fn model_state(
    q_robot: &[f64],
    base: Option<(usize, usize)>,
    joint_q: &[usize],
    nq: usize,
    nv: usize,
) -> (DVector<f64>, DVector<f64>) {
    let mut q = DVector::zeros(nq);
    let offset = nq - joint_q.len();
    if let Some((iq, _)) = base {
        q.as_mut_slice()[iq..iq + 7].copy_from_slice(&q_robot[..7]);
    }
    for (k, &iq) in joint_q.iter().enumerate() {
        q[iq] = q_robot[offset + k];
    }
    (q, DVector::zeros(nv))
}

/// The model's layout into the protocol's.
fn to_robot(
    state: &RobotState,
    base: Option<(usize, usize)>,
    joint_q: &[usize],
    joint_v: &[usize],
    q: &mut [f64],
    v: &mut [f64],
) {
    let (oq, ov) = (q.len() - joint_q.len(), v.len() - joint_v.len());
    if let Some((iq, iv)) = base {
        q[..7].copy_from_slice(&state.q.as_slice()[iq..iq + 7]);
        v[..6].copy_from_slice(&state.v.as_slice()[iv..iv + 6]);
    }
    for (k, (&iq, &iv)) in joint_q.iter().zip(joint_v).enumerate() {
        q[oq + k] = state.q[iq];
        v[ov + k] = state.v[iv];
    }
}

fn is_timeout(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
    )
}
