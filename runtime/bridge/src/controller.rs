//! The controller side of a session, independent of the transport: the handshake, the decoding
//! of states into a preallocated buffer with the round-trip time, the encoding of commands.

use crate::envelope::{Key, Kind, Opener, Reject, RejectCounts, Sealer};
use crate::message::{Announce, Command, Hello, Reason, Start, State};

/// What a datagram received by the controller was.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Incoming {
    /// Dropped (counted in [`ControllerSide::rejects`]) or without effect.
    Nothing,
    /// A state, decoded into [`ControllerSide::state`].
    State {
        /// The round trip of the command the state echoes: the controller's clock from the
        /// command's departure to this state's arrival, less the robot's wait in between (ns);
        /// `None` when the state echoes no command.
        round_trip_ns: Option<u64>,
    },
    /// The robot ended the session.
    Stopped(Reason),
}

/// The controller side of the protocol.
#[derive(Debug)]
pub struct ControllerSide {
    key: Key,
    sealer: Sealer,
    opener: Opener,
    nonce: u64,
    announce: Option<Announce>,
    /// The latest state received (sized by the `Announce`).
    pub state: State,
    /// The command to send next (sized by the `Announce`).
    pub command: Command,
    peer_t_ns: u64,
    first_command_ns: u64,
}

impl ControllerSide {
    /// A controller with `key` that opens its session with `nonce` (never used before).
    pub fn new(key: Key, nonce: u64) -> ControllerSide {
        let empty = Announce {
            nonce: 0,
            period_ns: 1,
            model_hash: [0; 32],
            modes: 0,
            nq: 0,
            nv: 0,
            has_imu: false,
            base_estimated: true,
            imu_placement: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
            watchdog: crate::message::Watchdog {
                repeat: 0,
                hold: 0,
                damp: 0,
            },
            joints: Vec::new(),
            wrench_frames: Vec::new(),
        };
        ControllerSide {
            sealer: Sealer::new(key.clone(), 0),
            opener: Opener::new(key.clone(), None),
            key,
            nonce,
            state: State::new(&empty),
            command: Command::new(0),
            announce: None,
            peer_t_ns: 0,
            first_command_ns: u64::MAX,
        }
    }

    /// The robot's `Announce`, once received.
    pub fn announce(&self) -> Option<&Announce> {
        self.announce.as_ref()
    }

    /// The rejected datagrams so far, by kind.
    pub fn rejects(&self) -> RejectCounts {
        self.opener.rejects
    }

    /// Writes the `Hello` datagram.
    pub fn hello(&mut self, now_ns: u64, out: &mut [u8]) -> Option<usize> {
        let hello = Hello { nonce: self.nonce };
        Sealer::new(self.key.clone(), 0).seal(out, Kind::Hello, now_ns, 0, |w| hello.write(w))
    }

    /// Takes an `Announce` that answers our `Hello`; anything else is counted and dropped.
    /// On success the session token is fixed and the buffers are sized.
    pub fn receive_announce(&mut self, datagram: &[u8]) -> Option<&Announce> {
        let (header, payload) = self.opener.open(datagram).ok()?;
        if header.kind != Kind::Announce {
            self.opener.rejects.record(Reject::OutOfOrder);
            return None;
        }
        let announce = match Announce::read(payload) {
            Ok(a) if a.nonce == self.nonce => a,
            Ok(_) => {
                self.opener.rejects.record(Reject::Foreign);
                return None;
            }
            Err(reject) => {
                self.opener.rejects.record(reject);
                return None;
            }
        };
        self.sealer = Sealer::new(self.key.clone(), header.session);
        self.opener.set_session(header.session);
        // The announce's own sequence number is taken, so its copies count as replays.
        let _ = self.opener.open(datagram);
        self.peer_t_ns = header.t_send_ns;
        self.state = State::new(&announce);
        self.command = Command::new(announce.joints.len());
        self.announce = Some(announce);
        self.announce.as_ref()
    }

    /// Writes the `Start` datagram.
    pub fn start(&mut self, start: &Start, now_ns: u64, out: &mut [u8]) -> Option<usize> {
        let peer = self.peer_t_ns;
        self.sealer
            .seal(out, Kind::Start, now_ns, peer, |w| start.write(w))
    }

    /// Writes the `Refuse` datagram.
    pub fn refuse(&mut self, reason: Reason, now_ns: u64, out: &mut [u8]) -> Option<usize> {
        let peer = self.peer_t_ns;
        self.sealer
            .seal(out, Kind::Refuse, now_ns, peer, |w| reason.write(w))
    }

    /// Writes the `Command` datagram of [`ControllerSide::command`].
    pub fn seal_command(&mut self, now_ns: u64, out: &mut [u8]) -> Option<usize> {
        self.first_command_ns = self.first_command_ns.min(now_ns);
        let peer = self.peer_t_ns;
        let command = &self.command;
        self.sealer
            .seal(out, Kind::Command, now_ns, peer, |w| command.write(w))
    }

    /// Writes a `Stop` (clean stop) datagram.
    pub fn seal_stop(&mut self, now_ns: u64, out: &mut [u8]) -> Option<usize> {
        let peer = self.peer_t_ns;
        self.sealer.seal(out, Kind::Stop, now_ns, peer, |_| {})
    }

    /// Writes an `EStop` datagram.
    pub fn seal_estop(&mut self, now_ns: u64, out: &mut [u8]) -> Option<usize> {
        let peer = self.peer_t_ns;
        self.sealer.seal(out, Kind::EStop, now_ns, peer, |_| {})
    }

    /// Handles a datagram received at `now_ns` (the controller's clock) after the handshake.
    pub fn receive(&mut self, datagram: &[u8], now_ns: u64) -> Incoming {
        let Some(announce) = self.announce.as_ref() else {
            self.opener.rejects.record(Reject::Foreign);
            return Incoming::Nothing;
        };
        let has_imu = announce.has_imu;
        let Ok((header, payload)) = self.opener.open(datagram) else {
            return Incoming::Nothing;
        };
        let outcome = match header.kind {
            Kind::State => match self.state.read_into(payload, has_imu) {
                Ok(()) => {
                    self.peer_t_ns = header.t_send_ns;
                    let echoed = header.t_echo_ns;
                    let round_trip_ns = (echoed >= self.first_command_ns && echoed <= now_ns)
                        .then(|| (now_ns - echoed).saturating_sub(self.state.echo_delay_ns));
                    return Incoming::State { round_trip_ns };
                }
                Err(reject) => reject,
            },
            Kind::Stopped => match Reason::read(payload) {
                Ok(reason) => return Incoming::Stopped(reason),
                Err(reject) => reject,
            },
            _ => Reject::Malformed,
        };
        self.opener.rejects.record(outcome);
        Incoming::Nothing
    }
}
