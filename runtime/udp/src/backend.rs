//! [`UdpBackend`]: a [`Backend`] that drives a robot over the bridge protocol.

use std::io::ErrorKind;
use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use nalgebra::DVector;
use sot_backend::FallWatch;
use sot_backend::{
    Backend, BackendError, BackendInfo, Command, CommandMode, FaultCounts, FaultKind, RobotState,
};
use sot_bridge::envelope::MAX_DATAGRAM;
use sot_bridge::message::{Mode, Start};
use sot_bridge::{ControllerSide, Incoming, Key, Reason, Rung};
use sot_model::model::Model;

use crate::error::UdpError;
use crate::link::{rung_name, FallbackEvent, LinkReport};

/// How a UDP session is opened.
#[derive(Debug, Clone)]
pub struct UdpOptions {
    /// The robot bridge's address.
    pub addr: SocketAddr,
    /// The pre-shared key ([`Key::none`] on loopback).
    pub key: Key,
    /// How long the handshake may take.
    pub handshake_timeout: Duration,
    /// How long the controller waits for a state before it declares the robot gone.
    pub state_timeout: Duration,
    /// The expected number of cycles: the capacity of the round-trip samples, allocated once.
    pub cycles: usize,
    /// The command mode of the session, sent in `Start`: every command must have it.
    pub mode: CommandMode,
}

impl UdpOptions {
    /// Options for `addr` without a key, with a 5 s handshake and a 1 s state timeout.
    pub fn new(addr: SocketAddr, cycles: usize) -> Self {
        Self {
            addr,
            key: Key::none(),
            handshake_timeout: Duration::from_secs(5),
            state_timeout: Duration::from_secs(1),
            cycles,
            mode: CommandMode::Torque,
        }
    }
}

/// The controller side of a robot on UDP, as a [`Backend`].
#[derive(Debug)]
pub struct UdpBackend {
    socket: UdpSocket,
    side: ControllerSide,
    info: BackendInfo,
    faults: FaultCounts,
    rx: Box<[u8]>,
    tx: Box<[u8]>,
    /// Model (q, v) index of the free-flyer base, when there is one.
    base: Option<(usize, usize)>,
    /// Model q index of each robot joint, in the robot's order.
    joint_q: Vec<usize>,
    period: f64,
    epoch: Instant,
    last_tick: Option<u64>,
    last_arrival: Option<Instant>,
    rung: u8,
    missed_seen: u32,
    late_seen: u32,
    round_trips: Vec<u64>,
    report: LinkReport,
    fall: Option<(f64, String)>,
    stop_sent: bool,
    /// The session's command mode.
    mode: Mode,
}

/// The most fallback events kept (the report counts them all in `commands_missed`).
const MAX_EVENTS: usize = 64;

impl UdpBackend {
    /// Opens a session with the robot at `options.addr`, for the schedule's robot `model` (with
    /// its URDF hash `model_hash`, 64 hex digits), its control `period`, starting at `q_start`.
    /// Refuses (and tells the robot so) a robot whose joints, period, model or sizes differ.
    pub fn connect(
        model: &Model,
        model_hash: &str,
        period: f64,
        q_start: &DVector<f64>,
        options: &UdpOptions,
    ) -> Result<UdpBackend, UdpError> {
        let addr = options.addr.to_string();
        let socket_error = |source| UdpError::Socket {
            addr: addr.clone(),
            source,
        };
        let local: SocketAddr = if options.addr.is_ipv4() {
            ([0, 0, 0, 0], 0).into()
        } else {
            (std::net::Ipv6Addr::UNSPECIFIED, 0).into()
        };
        let local = if options.addr.ip().is_loopback() {
            SocketAddr::new(options.addr.ip(), 0)
        } else {
            local
        };
        let socket = UdpSocket::bind(local).map_err(socket_error)?;
        socket.connect(options.addr).map_err(socket_error)?;
        let epoch = Instant::now();
        let now = |epoch: Instant| epoch.elapsed().as_nanos() as u64 + 1;
        let mut rx = vec![0u8; MAX_DATAGRAM].into_boxed_slice();
        let mut tx = vec![0u8; MAX_DATAGRAM].into_boxed_slice();
        let nonce = nonce(epoch);
        let mut side = ControllerSide::new(options.key.clone(), nonce);
        let deadline = epoch + options.handshake_timeout;
        let no_robot = || UdpError::NoRobot {
            addr: addr.clone(),
            seconds: options.handshake_timeout.as_secs_f64(),
        };
        'handshake: loop {
            let n = side.hello(now(epoch), &mut tx).expect("a hello fits");
            // A closed port answers with an ICMP error, reported on a later call: retry.
            let _ = socket.send(&tx[..n]);
            let retry = Instant::now() + Duration::from_millis(200);
            loop {
                let left = retry
                    .min(deadline)
                    .saturating_duration_since(Instant::now());
                if left.is_zero() {
                    if Instant::now() >= deadline {
                        return Err(no_robot());
                    }
                    continue 'handshake;
                }
                socket.set_read_timeout(Some(left)).map_err(socket_error)?;
                match socket.recv(&mut rx) {
                    Ok(m) => {
                        if side.receive_announce(&rx[..m]).is_some() {
                            break 'handshake;
                        }
                    }
                    Err(e) if is_timeout(&e) || e.kind() == ErrorKind::ConnectionRefused => {
                        std::thread::sleep(left.min(Duration::from_millis(20)));
                    }
                    Err(e) => return Err(socket_error(e)),
                }
            }
        }
        let announce = side.announce().expect("announce taken").clone();
        let mode = wire_mode(options.mode);
        let mismatch = check_announce(model, model_hash, period, &announce, mode);
        if let Err(error) = mismatch {
            let n = side
                .refuse(Reason::Mismatch, now(epoch), &mut tx)
                .expect("a refusal fits");
            let _ = socket.send(&tx[..n]);
            return Err(error);
        }
        let base = model.free_flyer().map(|j| (j.idx_q, j.idx_v));
        let mut joint_q = Vec::with_capacity(announce.joints.len());
        let mut joint_v = Vec::with_capacity(announce.joints.len());
        for limits in &announce.joints {
            let id = model
                .joint_id(&limits.name)
                .expect("checked by check_announce");
            joint_q.push(model.joint(id).idx_q);
            joint_v.push(model.joint(id).idx_v);
        }
        // The start configuration in the robot's layout: base, then its joints in its order.
        let mut q_robot = Vec::with_capacity(announce.nq as usize);
        if let Some((iq, _)) = base {
            q_robot.extend((0..7).map(|k| q_start[iq + k]));
        }
        q_robot.extend(joint_q.iter().map(|&iq| q_start[iq]));
        let start = Start {
            mode,
            q_start: q_robot,
        };
        let n = side
            .start(&start, now(epoch), &mut tx)
            .expect("a start fits");
        socket.send(&tx[..n]).map_err(socket_error)?;
        socket
            .set_read_timeout(Some(options.state_timeout))
            .map_err(socket_error)?;
        let info = BackendInfo {
            nq: model.nq(),
            nv: model.nv(),
            actuated_joints: announce.joints.iter().map(|j| j.name.clone()).collect(),
            actuated_v_index: joint_v,
            period,
            wrench_frames: announce.wrench_frames.clone(),
            imu_frame: announce.has_imu.then(|| "imu".to_string()),
            imu_mount: announce.has_imu.then(|| {
                let p = &announce.imu_placement;
                sot_backend::ImuMount {
                    position: nalgebra::Vector3::new(p[0], p[1], p[2]),
                    rotation: nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                        p[6], p[3], p[4], p[5],
                    )),
                }
            }),
            base_estimated: announce.base_estimated || base.is_none(),
        };
        Ok(UdpBackend {
            socket,
            side,
            info,
            faults: FaultCounts::default(),
            rx,
            tx,
            base,
            joint_q,
            period,
            epoch,
            last_tick: None,
            last_arrival: None,
            rung: Rung::Active as u8,
            missed_seen: 0,
            late_seen: 0,
            round_trips: Vec::with_capacity(options.cycles + 16),
            report: LinkReport::default(),
            fall: None,
            stop_sent: false,
            mode,
        })
    }

    fn now_ns(&self) -> u64 {
        self.epoch.elapsed().as_nanos() as u64 + 1
    }

    /// Sends a clean stop and waits up to `timeout` for the robot to report the end of its
    /// hold and damping; returns the report of the run's link.
    pub fn stop(&mut self, timeout: Duration) -> LinkReport {
        if !self.stop_sent && self.report.ended.is_none() {
            self.stop_sent = true;
            let now = self.now_ns();
            if let Some(n) = self.side.seal_stop(now, &mut self.tx) {
                let _ = self.socket.send(&self.tx[..n]);
            }
            let deadline = Instant::now() + timeout;
            let _ = self
                .socket
                .set_read_timeout(Some(Duration::from_millis(50)));
            while Instant::now() < deadline && self.report.ended.is_none() {
                match self.socket.recv(&mut self.rx) {
                    Ok(n) => {
                        let now = self.now_ns();
                        match self.side.receive(&self.rx[..n], now) {
                            Incoming::Stopped(reason) => {
                                self.report.ended = Some(reason.describe().to_string());
                            }
                            Incoming::State { .. } => {
                                self.note_rung();
                            }
                            Incoming::Nothing => {}
                        }
                    }
                    Err(e) if is_timeout(&e) => {}
                    Err(_) => {
                        self.report.ended = Some("the robot's port closed during the stop".into());
                    }
                }
            }
            if self.report.ended.is_none() {
                self.report.ended = Some(format!(
                    "the clean stop was sent; the robot had not finished it after {:.1} s",
                    timeout.as_secs_f64()
                ));
            }
        }
        self.report()
    }

    /// The link's counts so far.
    pub fn report(&self) -> LinkReport {
        let mut report = self.report.clone();
        report.set_rejects(&self.side.rejects());
        let mut samples = self.round_trips.clone();
        report.set_round_trips(&mut samples);
        report
    }

    /// Records a rung change of the latest state; `true` when the robot no longer obeys.
    fn note_rung(&mut self) -> bool {
        let state = &self.side.state;
        if state.rung != self.rung {
            self.rung = state.rung;
            if self.report.fallbacks.len() < MAX_EVENTS {
                self.report.fallbacks.push(FallbackEvent {
                    tick: state.tick,
                    rung: rung_name(state.rung),
                });
            }
        }
        state.rung >= Rung::Hold as u8
    }

    fn gone(&mut self, reason: String) -> BackendError {
        self.faults.record(FaultKind::Link);
        self.report.ended = Some(reason.clone());
        BackendError::Stopped { reason }
    }
}

impl Backend for UdpBackend {
    fn info(&self) -> &BackendInfo {
        &self.info
    }

    fn read_state(&mut self, state: &mut RobotState) -> Result<(), BackendError> {
        if state.q.len() != self.info.nq || state.v.len() != self.info.nv {
            return Err(BackendError::StateSize {
                got_nq: state.q.len(),
                got_nv: state.v.len(),
                nq: self.info.nq,
                nv: self.info.nv,
            });
        }
        if let Some(reason) = &self.report.ended {
            return Err(BackendError::Stopped {
                reason: reason.clone(),
            });
        }
        let round_trip = loop {
            let n = match self.socket.recv(&mut self.rx) {
                Ok(n) => n,
                Err(e) if is_timeout(&e) => {
                    return Err(self.gone(format!(
                        "no state from the robot for {:.3} s",
                        self.socket
                            .read_timeout()
                            .ok()
                            .flatten()
                            .unwrap_or_default()
                            .as_secs_f64()
                    )));
                }
                Err(e) if e.kind() == ErrorKind::ConnectionRefused => {
                    return Err(self.gone("the robot's port is closed: the bridge is gone".into()));
                }
                Err(e) => return Err(self.gone(format!("the link failed: {e}"))),
            };
            let now = self.now_ns();
            match self.side.receive(&self.rx[..n], now) {
                Incoming::State { round_trip_ns } => break round_trip_ns,
                Incoming::Stopped(reason) => {
                    if reason == Reason::RobotFault {
                        let t = self.last_tick.unwrap_or(0) as f64 * self.period;
                        self.fall = Some((t, "the robot reported a fault (a fall)".into()));
                    }
                    return Err(self.gone(format!("the robot stopped: {}", reason.describe())));
                }
                Incoming::Nothing => {}
            }
        };
        let arrival = Instant::now();
        if let Some(ns) = round_trip {
            if self.round_trips.len() < self.round_trips.capacity() {
                self.round_trips.push(ns);
            }
        }
        let s = &self.side.state;
        if let Some(last) = self.last_tick {
            self.report.states_lost += s.tick.saturating_sub(last + 1);
            if s.tick > last + 1 {
                self.faults.record(FaultKind::Link);
            }
        }
        if let Some(previous) = self.last_arrival {
            if arrival.duration_since(previous).as_secs_f64() > 1.5 * self.period {
                self.report.states_late += 1;
            }
        }
        self.last_arrival = Some(arrival);
        self.last_tick = Some(s.tick);
        self.report.states += 1;
        for _ in self.missed_seen..s.commands_missed {
            self.faults.record(FaultKind::CommandLost);
        }
        for _ in self.late_seen..s.commands_late {
            self.faults.record(FaultKind::CommandLate);
        }
        self.missed_seen = self.missed_seen.max(s.commands_missed);
        self.late_seen = self.late_seen.max(s.commands_late);
        self.report.commands_missed = u64::from(self.missed_seen);
        self.report.commands_late = u64::from(self.late_seen);
        // The robot's layout (base, then its joints in its order) into the model's.
        let nj = self.joint_q.len();
        let base_len = s.q.len() - nj;
        if let Some((iq, iv)) = self.base {
            for k in 0..7 {
                state.q[iq + k] = s.q[k];
            }
            for k in 0..6 {
                state.v[iv + k] = s.v[k];
            }
        }
        for (k, (&iq, &iv)) in self
            .joint_q
            .iter()
            .zip(&self.info.actuated_v_index)
            .enumerate()
        {
            state.q[iq] = s.q[base_len + k];
            state.v[iv] = s.v[s.v.len() - nj + k];
        }
        for (w, chunk) in state.wrenches.iter_mut().zip(s.wrenches.chunks_exact(6)) {
            w.copy_from_slice(chunk);
        }
        if let Some(imu) = state.imu.as_mut() {
            let m = &s.imu;
            imu.orientation = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                m[3], m[0], m[1], m[2],
            ));
            imu.angular_velocity = nalgebra::Vector3::new(m[4], m[5], m[6]);
            imu.linear_acceleration = nalgebra::Vector3::new(m[7], m[8], m[9]);
        }
        state.tick = s.tick;
        state.t = s.tick as f64 * self.period;
        if self.note_rung() {
            let (tick, rung) = (self.side.state.tick, rung_name(self.side.state.rung));
            return Err(self.gone(format!(
                "the robot fell back to `{rung}` at tick {tick}: it stopped obeying commands"
            )));
        }
        Ok(())
    }

    fn send_command(&mut self, command: &Command) -> Result<(), BackendError> {
        let n = self.info.n_actuated();
        for (name, len) in [
            ("tau", command.tau.len()),
            ("q_ref", command.q_ref.len()),
            ("v_ref", command.v_ref.len()),
            ("kp", command.kp.len()),
            ("kd", command.kd.len()),
        ] {
            if len != n {
                return Err(BackendError::CommandSize {
                    name,
                    got: len,
                    expected: n,
                });
            }
        }
        let mode = wire_mode(command.mode);
        if mode != self.mode {
            return Err(BackendError::Stopped {
                reason: format!(
                    "a command in {} mode on a session started in {} mode",
                    mode_name(mode),
                    mode_name(self.mode)
                ),
            });
        }
        let out = &mut self.side.command;
        out.tick = command.tick;
        out.mode = mode;
        for k in 0..n {
            let tau = command.tau[k];
            out.tau[k] = if tau.is_finite() { tau } else { 0.0 };
            if !tau.is_finite() {
                self.faults.record(FaultKind::CommandRejected);
            }
            let (kp, kd) = match mode {
                Mode::Torque => (0.0, 0.0),
                _ => (command.kp[k], command.kd[k]),
            };
            let servoed = kp > 0.0 || kd > 0.0;
            let refs_ok = command.q_ref[k].is_finite() && command.v_ref[k].is_finite();
            let gains_ok = kp.is_finite()
                && kd.is_finite()
                && kd >= 0.0
                && if mode == Mode::Position {
                    kp > 0.0
                } else {
                    kp >= 0.0
                };
            if !gains_ok || (servoed && !refs_ok) {
                // Never a servo on a reference that is not a number: the robot's watchdog
                // repeats the last command instead.
                self.faults.record(FaultKind::CommandRejected);
                return Ok(());
            }
            out.kp[k] = kp;
            out.kd[k] = kd;
            out.q_ref[k] = if servoed { command.q_ref[k] } else { 0.0 };
            out.v_ref[k] = if servoed { command.v_ref[k] } else { 0.0 };
        }
        let now = self.now_ns();
        let Some(len) = self.side.seal_command(now, &mut self.tx) else {
            self.faults.record(FaultKind::CommandRejected);
            return Ok(());
        };
        match self.socket.send(&self.tx[..len]) {
            Ok(_) => self.report.commands += 1,
            // Never blocks and never fails the run: the robot's watchdog sees what is missing.
            Err(_) => self.faults.record(FaultKind::Link),
        }
        Ok(())
    }

    fn advance(&mut self) -> Result<(), BackendError> {
        // The robot keeps its own clock; the next state marks the next period.
        Ok(())
    }

    fn faults(&self) -> &FaultCounts {
        &self.faults
    }
}

impl FallWatch for UdpBackend {
    fn first_fall(&self) -> Option<(f64, String)> {
        self.fall.clone()
    }
}

impl Drop for UdpBackend {
    fn drop(&mut self) {
        // A controller that leaves without `stop` still asks for a clean stop.
        if !self.stop_sent && self.report.ended.is_none() {
            let now = self.now_ns();
            if let Some(n) = self.side.seal_stop(now, &mut self.tx) {
                let _ = self.socket.send(&self.tx[..n]);
            }
        }
    }
}

fn is_timeout(e: &std::io::Error) -> bool {
    matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut)
}

/// A nonce that differs between controller processes and runs: the process id and the clock.
fn nonce(epoch: Instant) -> u64 {
    let wall = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(0);
    wall ^ (u64::from(std::process::id()) << 40) ^ (epoch.elapsed().as_nanos() as u64)
}

/// The protocol's mode for a backend command mode.
fn wire_mode(mode: CommandMode) -> Mode {
    match mode {
        CommandMode::Torque => Mode::Torque,
        CommandMode::PositionVelocity => Mode::Position,
        CommandMode::Mixed => Mode::Mixed,
    }
}

/// The mode's name, as `sotc run --mode` spells it.
pub(crate) fn mode_name(mode: Mode) -> &'static str {
    match mode {
        Mode::Torque => "torque",
        Mode::Position => "position",
        Mode::Mixed => "mixed",
    }
}

/// The handshake's checks: joints by name, sizes, period, model hash, the session's mode.
fn check_announce(
    model: &Model,
    model_hash: &str,
    period: f64,
    announce: &sot_bridge::Announce,
    mode: Mode,
) -> Result<(), UdpError> {
    let actuated: Vec<&str> = model
        .joints()
        .iter()
        .filter(|j| j.nv == 1)
        .map(|j| j.name.as_str())
        .collect();
    let robot: Vec<&str> = announce.joints.iter().map(|j| j.name.as_str()).collect();
    let missing: Vec<String> = actuated
        .iter()
        .filter(|n| !robot.contains(n))
        .map(|n| n.to_string())
        .collect();
    let extra: Vec<String> = robot
        .iter()
        .filter(|n| !actuated.contains(n))
        .map(|n| n.to_string())
        .collect();
    if !missing.is_empty() || !extra.is_empty() {
        return Err(UdpError::JointMismatch { missing, extra });
    }
    if announce.nq as usize != model.nq() || announce.nv as usize != model.nv() {
        return Err(UdpError::SizeMismatch {
            robot_nq: announce.nq as usize,
            robot_nv: announce.nv as usize,
            nq: model.nq(),
            nv: model.nv(),
        });
    }
    let robot_period = announce.period_ns as f64 * 1e-9;
    if (robot_period - period).abs() > 1e-9 {
        return Err(UdpError::PeriodMismatch {
            robot: robot_period,
            schedule: period,
        });
    }
    if announce.model_hash != [0; 32] {
        let hex: String = announce
            .model_hash
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        if hex != model_hash {
            return Err(UdpError::ModelMismatch {
                robot: hex,
                schedule: model_hash.to_string(),
            });
        }
    }
    if announce.modes & (mode as u8) == 0 {
        return Err(UdpError::Mode {
            modes: announce.modes,
            asked: mode_name(mode),
        });
    }
    Ok(())
}
