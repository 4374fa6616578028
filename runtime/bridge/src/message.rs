//! The payloads of the messages, their layouts and their decoding into preallocated buffers.
//!
//! Handshake messages ([`Hello`], [`Announce`], [`Start`]) may allocate; the per-period messages
//! ([`State`], [`Command`]) decode into buffers sized once from the [`Announce`].

use crate::envelope::Reject;
use crate::wire::{Reader, Writer};

/// Bit of [`Announce::modes`]: joint torques.
pub const MODE_TORQUE: u8 = 1;
/// Bit of [`Announce::modes`]: position and velocity references with gains, torque feedforward.
pub const MODE_POSITION: u8 = 2;
/// Bit of [`Announce::modes`]: per joint, zero gains meaning torque control of that joint.
pub const MODE_MIXED: u8 = 4;

/// How a [`Command`] drives the joints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// `tau` only; every gain must be zero.
    Torque = 1,
    /// Every joint servoed: `tau + kp (q_ref - q) + kd (v_ref - v)`, gains positive.
    Position = 2,
    /// The same law with gains chosen per joint; zero gains make a torque-controlled joint.
    Mixed = 4,
}

impl Mode {
    /// The mode of a command byte.
    pub fn from_byte(byte: u8) -> Option<Mode> {
        match byte {
            1 => Some(Mode::Torque),
            2 => Some(Mode::Position),
            4 => Some(Mode::Mixed),
            _ => None,
        }
    }
}

/// Payload of `Hello`: the controller's nonce, echoed by the `Announce` it gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Hello {
    /// A number the controller never used before.
    pub nonce: u64,
}

impl Hello {
    /// Writes the payload.
    pub fn write(&self, w: &mut Writer) {
        w.u64(self.nonce);
    }

    /// Decodes the payload.
    pub fn read(payload: &[u8]) -> Result<Hello, Reject> {
        let mut r = Reader::new(payload);
        let nonce = r.u64().ok_or(Reject::Malformed)?;
        end(&r)?;
        Ok(Hello { nonce })
    }
}

/// One joint of the robot with its limits, as the robot enforces them.
#[derive(Debug, Clone, PartialEq)]
pub struct JointLimits {
    /// The joint's name, as in the robot's URDF.
    pub name: String,
    /// Lowest position (rad or m).
    pub q_min: f64,
    /// Highest position (rad or m).
    pub q_max: f64,
    /// Largest speed (rad/s or m/s).
    pub v_max: f64,
    /// Largest effort (N·m or N).
    pub tau_max: f64,
}

/// The robot's watchdog, in periods: how long each rung of the fallback ladder lasts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Watchdog {
    /// Periods without a command during which the last command is repeated.
    pub repeat: u32,
    /// Periods of PD hold of the posture after that (also the hold of a clean stop).
    pub hold: u32,
    /// Periods of joint damping before the joints are disabled.
    pub damp: u32,
}

/// Payload of `Announce`: what the robot is.
#[derive(Debug, Clone, PartialEq)]
pub struct Announce {
    /// The controller's `Hello` nonce.
    pub nonce: u64,
    /// The control period (ns).
    pub period_ns: u64,
    /// SHA-256 of the robot's URDF bytes, all zeros when the robot does not know it.
    pub model_hash: [u8; 32],
    /// The accepted command modes ([`MODE_TORQUE`] | [`MODE_POSITION`] | [`MODE_MIXED`]).
    pub modes: u8,
    /// Size of q in a `State` (7 base entries for a free-flyer, then the joints).
    pub nq: u16,
    /// Size of v in a `State` (6 base entries for a free-flyer, then the joints).
    pub nv: u16,
    /// Whether `State` carries an IMU reading.
    pub has_imu: bool,
    /// Whether the base entries of `State` are the robot's estimate of its base. A robot with an
    /// IMU may leave the base to the controller (this is false, and it sends zeros there): the
    /// controller then estimates it from the IMU and the legs' kinematics.
    pub base_estimated: bool,
    /// With an IMU: the IMU frame's placement in the base link, position then quaternion
    /// x y z w.
    pub imu_placement: [f64; 7],
    /// The watchdog's rungs.
    pub watchdog: Watchdog,
    /// The actuated joints in the order of every per-joint vector.
    pub joints: Vec<JointLimits>,
    /// The frames of the force/torque sensors, in the order of `State` wrenches.
    pub wrench_frames: Vec<String>,
}

impl Announce {
    /// Writes the payload.
    pub fn write(&self, w: &mut Writer) {
        w.u64(self.nonce);
        w.u64(self.period_ns);
        w.put(&self.model_hash);
        w.u8(self.modes);
        w.u8(match (self.has_imu, self.base_estimated) {
            (false, _) => 0,
            (true, true) => 1,
            (true, false) => 2,
        });
        w.u16(self.nq);
        w.u16(self.nv);
        w.u16(self.joints.len() as u16);
        w.u16(self.wrench_frames.len() as u16);
        w.u32(self.watchdog.repeat);
        w.u32(self.watchdog.hold);
        w.u32(self.watchdog.damp);
        for joint in &self.joints {
            w.name(&joint.name);
            w.f64s(&[joint.q_min, joint.q_max, joint.v_max, joint.tau_max]);
        }
        for frame in &self.wrench_frames {
            w.name(frame);
        }
        if self.has_imu {
            w.f64s(&self.imu_placement);
        }
    }

    /// Decodes the payload.
    pub fn read(payload: &[u8]) -> Result<Announce, Reject> {
        let mut r = Reader::new(payload);
        let bad = Reject::Malformed;
        let nonce = r.u64().ok_or(bad)?;
        let period_ns = r.u64().ok_or(bad)?;
        let model_hash = r.array::<32>().ok_or(bad)?;
        let modes = r.u8().ok_or(bad)?;
        let (has_imu, base_estimated) = match r.u8().ok_or(bad)? {
            0 => (false, true),
            1 => (true, true),
            2 => (true, false),
            _ => return Err(bad),
        };
        let nq = r.u16().ok_or(bad)?;
        let nv = r.u16().ok_or(bad)?;
        let nj = r.u16().ok_or(bad)? as usize;
        let nw = r.u16().ok_or(bad)? as usize;
        let watchdog = Watchdog {
            repeat: r.u32().ok_or(bad)?,
            hold: r.u32().ok_or(bad)?,
            damp: r.u32().ok_or(bad)?,
        };
        // Every joint takes at least 33 bytes: a count beyond the payload is malformed, and the
        // allocation below is bounded by the datagram's size.
        if nj > r.remaining() / 33 || nw > r.remaining() {
            return Err(bad);
        }
        let mut joints = Vec::with_capacity(nj);
        for _ in 0..nj {
            let name = r.name().ok_or(bad)?.to_string();
            let mut l = [0.0; 4];
            r.f64s(&mut l).ok_or(bad)?;
            if !(l.iter().all(|x| !x.is_nan()) && l[0] <= l[1] && l[2] >= 0.0 && l[3] >= 0.0) {
                return Err(bad);
            }
            joints.push(JointLimits {
                name,
                q_min: l[0],
                q_max: l[1],
                v_max: l[2],
                tau_max: l[3],
            });
        }
        let mut wrench_frames = Vec::with_capacity(nw);
        for _ in 0..nw {
            wrench_frames.push(r.name().ok_or(bad)?.to_string());
        }
        let mut imu_placement = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
        if has_imu {
            r.f64s(&mut imu_placement).ok_or(bad)?;
            let norm = imu_placement[3..].iter().map(|x| x * x).sum::<f64>().sqrt();
            if !imu_placement.iter().all(|x| x.is_finite()) || (norm - 1.0).abs() > 1e-6 {
                return Err(bad);
            }
        }
        end(&r)?;
        if period_ns == 0 || modes == 0 || modes & !7 != 0 || (nv as usize) < nj {
            return Err(bad);
        }
        Ok(Announce {
            nonce,
            period_ns,
            model_hash,
            modes,
            nq,
            nv,
            has_imu,
            base_estimated,
            imu_placement,
            watchdog,
            joints,
            wrench_frames,
        })
    }
}

/// Payload of `Start`: the mode of the commands to come, and the configuration the controller
/// starts from.
#[derive(Debug, Clone, PartialEq)]
pub struct Start {
    /// The command mode (one of the announced ones).
    pub mode: Mode,
    /// The configuration the controller expects, (nq). A robot refuses to start when it is
    /// not near it; a simulator places its plant there.
    pub q_start: Vec<f64>,
}

impl Start {
    /// Writes the payload.
    pub fn write(&self, w: &mut Writer) {
        w.u8(self.mode as u8);
        w.put(&[0; 7]);
        w.f64s(&self.q_start);
    }

    /// Decodes the payload of a robot with `nq` configuration entries.
    pub fn read(payload: &[u8], nq: usize) -> Result<Start, Reject> {
        let mut r = Reader::new(payload);
        let mode = Mode::from_byte(r.u8().ok_or(Reject::Malformed)?).ok_or(Reject::Malformed)?;
        r.take(7).ok_or(Reject::Malformed)?;
        let mut q_start = vec![0.0; nq];
        r.f64s(&mut q_start).ok_or(Reject::Malformed)?;
        end(&r)?;
        if q_start.iter().any(|x| !x.is_finite()) {
            return Err(Reject::Malformed);
        }
        Ok(Start { mode, q_start })
    }
}

/// Bit of [`State::flags`]: `tau_measured` holds measurements (else NaN).
pub const STATE_TAU_MEASURED: u8 = 1;
/// Bit of [`State::flags`]: `imu` holds a reading.
pub const STATE_IMU: u8 = 2;

/// Payload of `State`, decoded into buffers sized once.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// The period index, 0 for the first state after `Start`.
    pub tick: u64,
    /// The robot's clock at the measurement (ns since `Start`).
    pub t_ns: u64,
    /// The rung of the fallback ladder the robot is on ([`crate::safety::Rung`] as a byte).
    pub rung: u8,
    /// Flag bits ([`STATE_TAU_MEASURED`], [`STATE_IMU`]).
    pub flags: u8,
    /// Periods of the session so far without a fresh command (the robot's count).
    pub commands_missed: u32,
    /// Commands of the session so far that arrived after their period (the robot's count).
    pub commands_late: u32,
    /// Nanoseconds between the arrival of the command echoed in the header and this state's
    /// departure, so that the controller's round trip excludes the robot's wait.
    pub echo_delay_ns: u64,
    /// Configuration (nq): base position, base quaternion x y z w, joints.
    pub q: Vec<f64>,
    /// Velocity (nv): base linear and angular velocity in the base frame, joints.
    pub v: Vec<f64>,
    /// Measured joint torques (n_joints), NaN when not measured.
    pub tau_measured: Vec<f64>,
    /// Wrench of each force/torque sensor, `[force; torque]` in the sensor frame (6 n_wrench).
    pub wrenches: Vec<f64>,
    /// IMU: orientation quaternion x y z w, angular velocity, proper acceleration, in the IMU
    /// frame (10 entries, present when the robot announced an IMU).
    pub imu: [f64; 10],
}

impl State {
    /// A zero state with the sizes of `announce`.
    pub fn new(announce: &Announce) -> State {
        State {
            tick: 0,
            t_ns: 0,
            rung: 0,
            flags: 0,
            commands_missed: 0,
            commands_late: 0,
            echo_delay_ns: 0,
            q: vec![0.0; announce.nq as usize],
            v: vec![0.0; announce.nv as usize],
            tau_measured: vec![f64::NAN; announce.joints.len()],
            wrenches: vec![0.0; 6 * announce.wrench_frames.len()],
            imu: [0.0; 10],
        }
    }

    /// Writes the payload (`has_imu` as announced).
    pub fn write(&self, w: &mut Writer, has_imu: bool) {
        w.u64(self.tick);
        w.u64(self.t_ns);
        w.u64(self.echo_delay_ns);
        w.u8(self.rung);
        w.u8(self.flags);
        w.u16(0);
        w.u32(self.commands_missed);
        w.u32(self.commands_late);
        w.u32(0);
        w.f64s(&self.q);
        w.f64s(&self.v);
        w.f64s(&self.tau_measured);
        w.f64s(&self.wrenches);
        if has_imu {
            w.f64s(&self.imu);
        }
    }

    /// Decodes a payload into `self`, whose sizes are the announced ones. Non-finite positions
    /// or velocities are malformed; `self` is unchanged on error only in its sizes.
    pub fn read_into(&mut self, payload: &[u8], has_imu: bool) -> Result<(), Reject> {
        let bad = Reject::Malformed;
        let mut r = Reader::new(payload);
        self.tick = r.u64().ok_or(bad)?;
        self.t_ns = r.u64().ok_or(bad)?;
        self.echo_delay_ns = r.u64().ok_or(bad)?;
        self.rung = r.u8().ok_or(bad)?;
        self.flags = r.u8().ok_or(bad)?;
        r.u16().ok_or(bad)?;
        self.commands_missed = r.u32().ok_or(bad)?;
        self.commands_late = r.u32().ok_or(bad)?;
        r.u32().ok_or(bad)?;
        r.f64s(&mut self.q).ok_or(bad)?;
        r.f64s(&mut self.v).ok_or(bad)?;
        r.f64s(&mut self.tau_measured).ok_or(bad)?;
        r.f64s(&mut self.wrenches).ok_or(bad)?;
        if has_imu {
            r.f64s(&mut self.imu).ok_or(bad)?;
        }
        end(&r)?;
        let finite = |x: &[f64]| x.iter().all(|v| v.is_finite());
        if !finite(&self.q) || !finite(&self.v) || !finite(&self.wrenches) {
            return Err(bad);
        }
        Ok(())
    }
}

/// Payload of `Command`, decoded into buffers sized once. The torque of joint `i` is
/// `tau[i] + kp[i] (q_ref[i] - q[i]) + kd[i] (v_ref[i] - v[i])`, computed by the robot every
/// servo step until the next command.
#[derive(Debug, Clone, PartialEq)]
pub struct Command {
    /// The tick of the state this command answers.
    pub tick: u64,
    /// How the joints are driven.
    pub mode: Mode,
    /// Feedforward torque (n_joints).
    pub tau: Vec<f64>,
    /// Position reference (n_joints).
    pub q_ref: Vec<f64>,
    /// Velocity reference (n_joints).
    pub v_ref: Vec<f64>,
    /// Position gain (n_joints), N·m/rad.
    pub kp: Vec<f64>,
    /// Velocity gain (n_joints), N·m·s/rad.
    pub kd: Vec<f64>,
}

impl Command {
    /// A zero torque command for `n` joints.
    pub fn new(n: usize) -> Command {
        Command {
            tick: 0,
            mode: Mode::Torque,
            tau: vec![0.0; n],
            q_ref: vec![0.0; n],
            v_ref: vec![0.0; n],
            kp: vec![0.0; n],
            kd: vec![0.0; n],
        }
    }

    /// Writes the payload.
    pub fn write(&self, w: &mut Writer) {
        w.u64(self.tick);
        w.u8(self.mode as u8);
        w.put(&[0; 7]);
        for i in 0..self.tau.len() {
            w.f64s(&[
                self.tau[i],
                self.q_ref[i],
                self.v_ref[i],
                self.kp[i],
                self.kd[i],
            ]);
        }
    }

    /// Decodes a payload into `self`, sized for the announced joints. Non-finite values, negative
    /// gains or gains in torque mode are malformed.
    pub fn read_into(&mut self, payload: &[u8]) -> Result<(), Reject> {
        let bad = Reject::Malformed;
        let mut r = Reader::new(payload);
        let tick = r.u64().ok_or(bad)?;
        let mode = Mode::from_byte(r.u8().ok_or(bad)?).ok_or(bad)?;
        r.take(7).ok_or(bad)?;
        if r.remaining() != 40 * self.tau.len() {
            return Err(bad);
        }
        for i in 0..self.tau.len() {
            let mut j = [0.0; 5];
            r.f64s(&mut j).ok_or(bad)?;
            let gains_ok = match mode {
                Mode::Torque => j[3] == 0.0 && j[4] == 0.0,
                Mode::Position => j[3] > 0.0 && j[4] >= 0.0,
                Mode::Mixed => j[3] >= 0.0 && j[4] >= 0.0,
            };
            if !j.iter().all(|x| x.is_finite()) || !gains_ok {
                return Err(bad);
            }
            [
                self.tau[i],
                self.q_ref[i],
                self.v_ref[i],
                self.kp[i],
                self.kd[i],
            ] = j;
        }
        self.tick = tick;
        self.mode = mode;
        Ok(())
    }
}

/// Why a robot ended a session (`Stopped`) or a controller refused one (`Refuse`), one byte.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reason {
    /// The clean stop finished: held, damped, disabled.
    CleanStop = 1,
    /// An emergency stop finished: damped, disabled.
    EStop = 2,
    /// The watchdog ran down the ladder to disabled: no commands came.
    Watchdog = 3,
    /// The robot's own fault (a fall, a hardware error); the joints are disabled.
    RobotFault = 4,
    /// The handshake did not match (joints, period, model or modes).
    Mismatch = 5,
    /// The robot is not near the start configuration.
    NotAtStart = 6,
}

impl Reason {
    /// The reason of a byte.
    pub fn from_byte(byte: u8) -> Option<Reason> {
        Some(match byte {
            1 => Reason::CleanStop,
            2 => Reason::EStop,
            3 => Reason::Watchdog,
            4 => Reason::RobotFault,
            5 => Reason::Mismatch,
            6 => Reason::NotAtStart,
            _ => return None,
        })
    }

    /// The reason in words.
    pub fn describe(self) -> &'static str {
        match self {
            Reason::CleanStop => "the clean stop finished",
            Reason::EStop => "the emergency stop finished",
            Reason::Watchdog => "the watchdog disabled the joints after missing commands",
            Reason::RobotFault => "the robot reported a fault of its own",
            Reason::Mismatch => "the handshake did not match",
            Reason::NotAtStart => "the robot is not at the start configuration",
        }
    }

    /// Writes the one-byte payload.
    pub fn write(self, w: &mut Writer) {
        w.u8(self as u8);
    }

    /// Decodes a one-byte payload.
    pub fn read(payload: &[u8]) -> Result<Reason, Reject> {
        match payload {
            [byte] => Reason::from_byte(*byte).ok_or(Reject::Malformed),
            _ => Err(Reject::Malformed),
        }
    }
}

fn end(r: &Reader) -> Result<(), Reject> {
    if r.remaining() == 0 {
        Ok(())
    } else {
        Err(Reject::Malformed)
    }
}
