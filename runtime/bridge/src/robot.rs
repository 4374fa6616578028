//! The robot side of a session, independent of the transport: the handshake, the decoding of
//! commands into the [`Safety`] contract, and the encoding of states.
//!
//! A bridge feeds every datagram it receives to [`RobotSide::receive`] and sends the reply it
//! gets, if any, to the sender; once per period it fills [`RobotSide::state`] and sends
//! [`RobotSide::seal_state`]. The transport (UDP, a shared-memory ring) stays the bridge's.

use crate::envelope::{Key, Kind, Opener, Reject, RejectCounts, Sealer};
use crate::message::{Announce, Command, Hello, Mode, Reason, Start, State};
use crate::safety::{FallbackGains, Safety, Transition};

/// Where a session is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// No `Hello` yet.
    Listening,
    /// The `Announce` went out; `Start` is awaited.
    Announced,
    /// `Start` arrived: states go out, commands come in.
    Running,
    /// The session ended.
    Ended(Reason),
}

/// What a received datagram did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Received {
    /// Dropped (counted in [`RobotSide::rejects`]) or without effect.
    Nothing,
    /// A `Hello`: send the `n` bytes written to `reply` back to its sender, who is now the peer.
    Announce(usize),
    /// `Start` arrived: the bridge checks [`RobotSide::far_from_start`] (a simulator places its
    /// plant at the start configuration instead), then calls [`RobotSide::run`].
    Start,
    /// A command, taken or not by the safety contract.
    Command {
        /// Whether it will be applied.
        taken: bool,
    },
    /// A clean stop began.
    Stop(Option<Transition>),
    /// An emergency stop began.
    EStop(Option<Transition>),
    /// The controller refused the handshake; nothing will move.
    Refused,
}

/// The robot side of the protocol for one robot.
#[derive(Debug)]
pub struct RobotSide {
    /// What the robot announces (its `nonce` is the latest `Hello`'s).
    pub announce: Announce,
    key: Key,
    hello: Opener,
    opener: Opener,
    sealer: Sealer,
    phase: Phase,
    /// The safety contract of the running session.
    pub safety: Safety,
    command: Command,
    /// The state to send next; the bridge fills `q`, `v`, `tau_measured`, `wrenches`, `imu`.
    pub state: State,
    /// The accepted `Start`, once it came.
    pub start: Option<Start>,
    peer_t_ns: u64,
    command_arrival_ns: u64,
    token_counter: u64,
}

impl RobotSide {
    /// The robot side of a robot that announces `announce` (its nonce is ignored), with `key`
    /// and the fallback gains of its safety contract.
    pub fn new(announce: Announce, key: Key, gains: FallbackGains) -> RobotSide {
        let safety = Safety::new(announce.joints.clone(), announce.watchdog, gains);
        let state = State::new(&announce);
        let command = Command::new(announce.joints.len());
        RobotSide {
            hello: Opener::new(key.clone(), Some(0)),
            opener: Opener::new(key.clone(), None),
            sealer: Sealer::new(key.clone(), 0),
            key,
            announce,
            phase: Phase::Listening,
            safety,
            command,
            state,
            start: None,
            peer_t_ns: 0,
            command_arrival_ns: 0,
            token_counter: 0,
        }
    }

    /// Where the session is.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The rejected datagrams by kind, of the handshake and of the session.
    pub fn rejects(&self) -> RejectCounts {
        let mut all = self.opener.rejects;
        for (kind, n) in self.hello.rejects.nonzero() {
            for _ in 0..n {
                all.record(kind);
            }
        }
        all
    }

    /// Handles one datagram received at `now_ns` (the robot's clock); a reply goes to `reply`.
    pub fn receive(&mut self, datagram: &[u8], now_ns: u64, reply: &mut [u8]) -> Received {
        let is_hello = datagram.get(6) == Some(&(Kind::Hello as u8));
        if is_hello && matches!(self.phase, Phase::Listening | Phase::Announced) {
            return self.hello(datagram, now_ns, reply);
        }
        if is_hello {
            // A running robot talks to its controller only: a new `Hello` is another session's.
            self.hello.rejects.record(Reject::Foreign);
            return Received::Nothing;
        }
        if self.phase == Phase::Listening {
            self.opener.rejects.record(Reject::Foreign);
            return Received::Nothing;
        }
        let Ok((header, payload)) = self.opener.open(datagram) else {
            return Received::Nothing;
        };
        self.peer_t_ns = header.t_send_ns;
        let tick = self.state.tick;
        let n = self.announce.joints.len();
        let outcome: Result<(), Reject> = match (self.phase, header.kind) {
            (Phase::Announced, Kind::Start) => {
                match Start::read(payload, self.announce.nq as usize) {
                    Ok(start) if self.announce.modes & start.mode as u8 != 0 => {
                        self.start = Some(start);
                        return Received::Start;
                    }
                    _ => Err(Reject::Malformed),
                }
            }
            (Phase::Announced, Kind::Refuse) => {
                self.phase = Phase::Ended(Reason::Mismatch);
                return Received::Refused;
            }
            (Phase::Running, Kind::Command) => match self.command.read_into(payload) {
                // Every command has the mode the session's `Start` chose.
                Ok(()) if self.start.as_ref().map(|s| s.mode) == Some(self.command.mode) => {
                    self.command_arrival_ns = now_ns;
                    let taken = self.safety.offer(&self.command, tick);
                    return Received::Command { taken };
                }
                _ => Err(Reject::Malformed),
            },
            (Phase::Running, Kind::Stop) if payload.is_empty() => {
                let q = joint_slice(&self.state.q, n);
                return Received::Stop(self.safety.stop(tick, q));
            }
            (Phase::Running, Kind::EStop) if payload.is_empty() => {
                let q = joint_slice(&self.state.q, n);
                return Received::EStop(self.safety.estop(tick, q));
            }
            _ => Err(Reject::Malformed),
        };
        if let Err(reject) = outcome {
            self.opener.rejects.record(reject);
        }
        Received::Nothing
    }

    fn hello(&mut self, datagram: &[u8], now_ns: u64, reply: &mut [u8]) -> Received {
        let Ok((header, payload)) = self.hello.open_hello(datagram) else {
            return Received::Nothing;
        };
        let Ok(hello) = Hello::read(payload) else {
            self.hello.rejects.record(Reject::Malformed);
            return Received::Nothing;
        };
        self.token_counter += 1;
        let token = session_token(hello.nonce, now_ns, self.token_counter);
        self.announce.nonce = hello.nonce;
        self.sealer = Sealer::new(self.key.clone(), token);
        self.opener.set_session(token);
        self.phase = Phase::Announced;
        let announce = &self.announce;
        match self
            .sealer
            .seal(reply, Kind::Announce, now_ns, header.t_send_ns, |w| {
                announce.write(w)
            }) {
            Some(n) => Received::Announce(n),
            None => Received::Nothing,
        }
    }

    /// The joint farthest from the start configuration and its distance, when one is farther than
    /// `tolerance` (rad or m); the joints are the last n_joints entries of q.
    pub fn far_from_start(&self, q: &[f64], tolerance: f64) -> Option<(usize, f64)> {
        let start = self.start.as_ref()?;
        let n = self.announce.joints.len();
        let (s, m) = (joint_slice(&start.q_start, n), joint_slice(q, n));
        (0..n)
            .map(|i| (i, (s[i] - m[i]).abs()))
            .filter(|&(_, d)| d > tolerance)
            .max_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// Begins the session after `Start` with the measured configuration `q` (nq); the safety
    /// contract holds this posture until the first command.
    pub fn run(&mut self, q: &[f64]) -> Transition {
        self.phase = Phase::Running;
        self.state.tick = 0;
        self.safety
            .start(joint_slice(q, self.announce.joints.len()))
    }

    /// Ends the session for `reason` and writes the `Stopped` datagram into `out`.
    pub fn end(&mut self, reason: Reason, now_ns: u64, out: &mut [u8]) -> Option<usize> {
        self.phase = Phase::Ended(reason);
        self.sealer
            .seal(out, Kind::Stopped, now_ns, self.peer_t_ns, |w| {
                reason.write(w)
            })
    }

    /// Writes the `State` datagram of [`RobotSide::state`] (tick, rung and echo filled here).
    pub fn seal_state(&mut self, now_ns: u64, out: &mut [u8]) -> Option<usize> {
        self.state.rung = self.safety.rung() as u8;
        self.state.commands_missed = self.safety.missed_total.min(u32::MAX as u64) as u32;
        self.state.commands_late = self.safety.late.min(u32::MAX as u64) as u32;
        self.state.echo_delay_ns = now_ns.saturating_sub(self.command_arrival_ns);
        let state = &self.state;
        let has_imu = self.announce.has_imu;
        self.sealer
            .seal(out, Kind::State, now_ns, self.peer_t_ns, |w| {
                state.write(w, has_imu)
            })
    }

    /// Settles the safety rung for the current period (after the wait for its command) and moves
    /// the state's tick on; returns the transition, if any.
    pub fn settle(&mut self) -> Option<Transition> {
        let n = self.announce.joints.len();
        let transition = self
            .safety
            .settle(self.state.tick, joint_slice(&self.state.q, n));
        transition
    }

    /// Counts the period done: the next state gets the next tick.
    pub fn next_period(&mut self) {
        self.state.tick += 1;
    }

    /// The joint torques of the current rung for the measured joint positions and velocities
    /// (the last n_joints entries of q and v), `elapsed` s into the period, written to `tau`
    /// (n_joints). See [`crate::Safety::torque`].
    pub fn torque(&mut self, q: &[f64], v: &[f64], elapsed: f64, tau: &mut [f64]) {
        let n = self.announce.joints.len();
        self.safety
            .torque(joint_slice(q, n), joint_slice(v, n), elapsed, tau);
    }
}

/// The last `n` entries of `x`: the joints of a configuration or velocity.
pub fn joint_slice(x: &[f64], n: usize) -> &[f64] {
    &x[x.len().saturating_sub(n)..]
}

/// A session token that differs between sessions: the controller's nonce, the clock and a
/// counter mixed by SHA-256. It need not be secret (the tag authenticates), only never repeat.
fn session_token(nonce: u64, now_ns: u64, counter: u64) -> u64 {
    use sha2::{Digest, Sha256};
    let mut hash = Sha256::new();
    hash.update(b"sot-bridge session");
    hash.update(nonce.to_le_bytes());
    hash.update(now_ns.to_le_bytes());
    hash.update(counter.to_le_bytes());
    hash.update(std::process::id().to_le_bytes());
    let digest = hash.finalize();
    let token = u64::from_le_bytes(digest[..8].try_into().expect("8 bytes"));
    token.max(1)
}

/// Whether a mode byte is one of `modes`.
pub fn accepts(modes: u8, mode: Mode) -> bool {
    modes & mode as u8 != 0
}
