//! The robot side's safety contract, independent of any transport: the watchdog's fallback
//! ladder, the clamps of position, velocity and torque, the emergency stop and the clean stop.
//!
//! Once per period the robot offers the command that arrived ([`Safety::offer`]) and settles
//! the rung ([`Safety::settle`]); on every servo step in between it asks for the joint torques
//! ([`Safety::torque`]). The ladder only goes down within a session: a robot that left the
//! repeat rung ignores later commands until a new session starts, as industrial watchdogs do.

use crate::message::{Command, JointLimits, Watchdog};

/// The rung of the fallback ladder a robot is on, the byte `State` carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Rung {
    /// Before `Start`: the joints are driven by the robot's own hold (or are off).
    Idle = 0,
    /// Commands arrive and are applied.
    Active = 1,
    /// A command is missing: the last one is applied again.
    Repeat = 2,
    /// The posture at the entry of this rung is held with the robot's PD gains.
    Hold = 3,
    /// The joints are damped: `tau = -kd v`.
    Damp = 4,
    /// No torque; the session is over.
    Disabled = 5,
}

impl Rung {
    /// Every rung, in ladder order.
    pub const ALL: [Rung; 6] = [
        Rung::Idle,
        Rung::Active,
        Rung::Repeat,
        Rung::Hold,
        Rung::Damp,
        Rung::Disabled,
    ];

    /// The rung of a `State` byte.
    pub fn from_byte(byte: u8) -> Option<Rung> {
        Rung::ALL.get(byte as usize).copied()
    }

    /// A short lowercase name.
    pub fn name(self) -> &'static str {
        match self {
            Rung::Idle => "idle",
            Rung::Active => "active",
            Rung::Repeat => "repeat",
            Rung::Hold => "hold",
            Rung::Damp => "damp",
            Rung::Disabled => "disabled",
        }
    }
}

/// What sent the robot down the ladder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cause {
    /// Commands stopped arriving for longer than the repeat rung.
    Watchdog,
    /// The controller asked for a clean stop.
    CleanStop,
    /// The controller (or the robot's own button) asked for an emergency stop.
    EStop,
}

/// Gains of the robot's own fallback laws, per joint.
#[derive(Debug, Clone, PartialEq)]
pub struct FallbackGains {
    /// Position gain of the hold (N·m/rad).
    pub hold_kp: Vec<f64>,
    /// Velocity gain of the hold (N·m·s/rad).
    pub hold_kd: Vec<f64>,
    /// Velocity gain of the damping (N·m·s/rad).
    pub damp_kd: Vec<f64>,
}

/// How often each limit was enforced.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ClampCounts {
    /// Position references clamped into the joint range, and outward torques removed from
    /// joints measured beyond their range.
    pub position: u64,
    /// Velocity references clamped to the speed limit, and servo steps at which a joint over
    /// its speed limit was damped instead of commanded.
    pub velocity: u64,
    /// Servo steps at which a joint torque was clamped to its effort limit.
    pub torque: u64,
}

/// A change of rung, for the robot's log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Transition {
    /// The period at which it happened.
    pub tick: u64,
    /// The rung left.
    pub from: Rung,
    /// The rung entered.
    pub to: Rung,
    /// Why, when the robot left the commanded rungs.
    pub cause: Option<Cause>,
}

/// The robot's safety state for one session.
#[derive(Debug, Clone)]
pub struct Safety {
    limits: Vec<JointLimits>,
    watchdog: Watchdog,
    gains: FallbackGains,
    rung: Rung,
    cause: Option<Cause>,
    missed: u32,
    in_rung: u32,
    fresh: bool,
    last: Command,
    hold_q: Vec<f64>,
    /// Limits enforced so far.
    pub clamps: ClampCounts,
    /// Commands that arrived for an earlier period than the current one, dropped.
    pub late: u64,
    /// Commands that arrived after the ladder left the repeat rung, ignored.
    pub ignored: u64,
    /// Periods without a fresh command while commands were expected.
    pub missed_total: u64,
    /// Entries into each rung, indexed by `Rung as usize`.
    pub entries: [u64; 6],
}

impl Safety {
    /// A robot with these joints, watchdog and fallback gains, idle.
    pub fn new(limits: Vec<JointLimits>, watchdog: Watchdog, gains: FallbackGains) -> Safety {
        let n = limits.len();
        assert!(
            gains.hold_kp.len() == n && gains.hold_kd.len() == n && gains.damp_kd.len() == n,
            "one fallback gain per joint"
        );
        Safety {
            limits,
            watchdog,
            gains,
            rung: Rung::Idle,
            cause: None,
            missed: 0,
            in_rung: 0,
            fresh: false,
            last: Command::new(n),
            hold_q: vec![0.0; n],
            clamps: ClampCounts::default(),
            late: 0,
            ignored: 0,
            missed_total: 0,
            entries: [0; 6],
        }
    }

    /// The current rung.
    pub fn rung(&self) -> Rung {
        self.rung
    }

    /// Why the robot left the commanded rungs, if it did.
    pub fn cause(&self) -> Option<Cause> {
        self.cause
    }

    /// Whether the session is over (disabled).
    pub fn is_disabled(&self) -> bool {
        self.rung == Rung::Disabled
    }

    /// The command applied on the active and repeat rungs.
    pub fn last_command(&self) -> &Command {
        &self.last
    }

    /// Starts the session at the measured joint positions `q` (n_joints): until the first
    /// command arrives, the repeated "last command" holds this posture with the hold gains.
    pub fn start(&mut self, q: &[f64]) -> Transition {
        self.last.tick = 0;
        self.last.mode = crate::message::Mode::Mixed;
        for (i, &q_i) in q.iter().enumerate().take(self.limits.len()) {
            self.last.tau[i] = 0.0;
            self.last.q_ref[i] = q_i;
            self.last.v_ref[i] = 0.0;
            self.last.kp[i] = self.gains.hold_kp[i];
            self.last.kd[i] = self.gains.hold_kd[i];
        }
        self.missed = 0;
        self.cause = None;
        self.enter(0, Rung::Active)
    }

    /// Offers the command that arrived during period `tick`. A command for this period is taken
    /// (its references clamped into the limits); one for an earlier period is late and dropped;
    /// any command after the ladder left the repeat rung is ignored. Returns whether it was taken.
    pub fn offer(&mut self, command: &Command, tick: u64) -> bool {
        if !matches!(self.rung, Rung::Active | Rung::Repeat) || self.cause.is_some() {
            self.ignored += 1;
            return false;
        }
        if command.tick < tick {
            self.late += 1;
            return false;
        }
        if command.tick > tick || command.tau.len() != self.limits.len() {
            self.ignored += 1;
            return false;
        }
        self.last.tick = command.tick;
        self.last.mode = command.mode;
        for (i, limit) in self.limits.iter().enumerate() {
            let q_ref = command.q_ref[i].clamp(limit.q_min, limit.q_max);
            let v_ref = command.v_ref[i].clamp(-limit.v_max, limit.v_max);
            let servoed = command.kp[i] > 0.0 || command.kd[i] > 0.0;
            if servoed && q_ref != command.q_ref[i] {
                self.clamps.position += 1;
            }
            if servoed && v_ref != command.v_ref[i] {
                self.clamps.velocity += 1;
            }
            self.last.tau[i] = command.tau[i];
            self.last.q_ref[i] = q_ref;
            self.last.v_ref[i] = v_ref;
            self.last.kp[i] = command.kp[i];
            self.last.kd[i] = command.kd[i];
        }
        self.fresh = true;
        true
    }

    /// Settles the rung for period `tick`, once per period after the wait for its command, with
    /// the measured joint positions `q` (the posture a hold keeps). Returns the transition, if any.
    pub fn settle(&mut self, tick: u64, q: &[f64]) -> Option<Transition> {
        let fresh = std::mem::take(&mut self.fresh);
        match self.rung {
            Rung::Idle | Rung::Disabled => None,
            Rung::Active | Rung::Repeat => {
                if fresh {
                    self.missed = 0;
                    return (self.rung != Rung::Active).then(|| self.enter(tick, Rung::Active));
                }
                self.missed += 1;
                self.missed_total += 1;
                if self.missed <= self.watchdog.repeat {
                    (self.rung != Rung::Repeat).then(|| self.enter(tick, Rung::Repeat))
                } else {
                    self.cause = Some(Cause::Watchdog);
                    Some(self.fall_to(tick, Rung::Hold, q))
                }
            }
            Rung::Hold | Rung::Damp => {
                self.in_rung += 1;
                let length = if self.rung == Rung::Hold {
                    self.watchdog.hold
                } else {
                    self.watchdog.damp
                };
                (self.in_rung >= length).then(|| {
                    let next = if self.rung == Rung::Hold {
                        Rung::Damp
                    } else {
                        Rung::Disabled
                    };
                    self.fall_to(tick, next, q)
                })
            }
        }
    }

    /// A clean stop: hold the posture `q`, then damp, then disable. Ignored unless commanded.
    pub fn stop(&mut self, tick: u64, q: &[f64]) -> Option<Transition> {
        if !matches!(self.rung, Rung::Active | Rung::Repeat) {
            return None;
        }
        self.cause = Some(Cause::CleanStop);
        Some(self.fall_to(tick, Rung::Hold, q))
    }

    /// An emergency stop: damp at once, then disable. From any rung above disabled.
    pub fn estop(&mut self, tick: u64, q: &[f64]) -> Option<Transition> {
        if matches!(self.rung, Rung::Damp | Rung::Disabled) {
            return None;
        }
        self.cause = Some(Cause::EStop);
        Some(self.fall_to(tick, Rung::Damp, q))
    }

    /// Enters `rung`, skipping the rungs of zero length.
    fn fall_to(&mut self, tick: u64, mut rung: Rung, q: &[f64]) -> Transition {
        if rung == Rung::Hold && self.watchdog.hold == 0 {
            rung = Rung::Damp;
        }
        if rung == Rung::Damp && self.watchdog.damp == 0 {
            rung = Rung::Disabled;
        }
        if rung == Rung::Hold {
            self.hold_q.copy_from_slice(q);
        }
        self.enter(tick, rung)
    }

    fn enter(&mut self, tick: u64, rung: Rung) -> Transition {
        let transition = Transition {
            tick,
            from: self.rung,
            to: rung,
            cause: self.cause,
        };
        self.rung = rung;
        self.in_rung = 0;
        self.entries[rung as usize] += 1;
        transition
    }

    /// The joint torques of the current rung at the measured joint positions `q` and velocities
    /// `v`, clamped into the limits, written to `tau` (all n_joints). `elapsed` is the time since
    /// the start of the period (s, at most one period): a servoed joint tracks the position
    /// reference advanced at its velocity reference, `q_ref + v_ref · elapsed`.
    pub fn torque(&mut self, q: &[f64], v: &[f64], elapsed: f64, tau: &mut [f64]) {
        for (i, limit) in self.limits.iter().enumerate() {
            let mut t = match self.rung {
                Rung::Idle | Rung::Disabled => 0.0,
                Rung::Active | Rung::Repeat => {
                    let c = &self.last;
                    let q_ref = c.q_ref[i] + c.v_ref[i] * elapsed;
                    c.tau[i] + c.kp[i] * (q_ref - q[i]) + c.kd[i] * (c.v_ref[i] - v[i])
                }
                Rung::Hold => {
                    self.gains.hold_kp[i] * (self.hold_q[i] - q[i]) - self.gains.hold_kd[i] * v[i]
                }
                Rung::Damp => -self.gains.damp_kd[i] * v[i],
            };
            let commanded = matches!(self.rung, Rung::Active | Rung::Repeat);
            if commanded && v[i].abs() > limit.v_max {
                t = -self.gains.damp_kd[i] * v[i];
                self.clamps.velocity += 1;
            }
            if commanded && ((q[i] > limit.q_max && t > 0.0) || (q[i] < limit.q_min && t < 0.0)) {
                t = 0.0;
                self.clamps.position += 1;
            }
            let clamped = t.clamp(-limit.tau_max, limit.tau_max);
            if clamped != t {
                self.clamps.torque += 1;
            }
            tau[i] = if clamped.is_finite() { clamped } else { 0.0 };
        }
    }
}
