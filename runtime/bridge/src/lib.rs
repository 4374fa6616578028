//! The sot robot bridge: the protocol between a controller and a robot (`docs/bridge.md`), and
//! the robot side's safety contract, reusable by a bridge written for a real robot.
//!
//! - [`envelope`]: the datagram header, HMAC-SHA256 tags, session tokens, the replay window and
//!   the counts of rejected datagrams;
//! - [`message`]: the payload of each message type, decoded into preallocated buffers;
//! - [`safety`]: the watchdog's fallback ladder, the clamps, the emergency and clean stops;
//! - [`robot`] and [`controller`]: the two sides of a session on any transport.
//!
//! This crate depends on nothing of the runtime, so that a robot's bridge can use it alone.

pub mod controller;
pub mod envelope;
pub mod message;
pub mod robot;
pub mod safety;
pub mod wire;

pub use controller::{ControllerSide, Incoming};
pub use envelope::{Header, Key, Kind, Opener, Reject, RejectCounts, Sealer};
pub use message::{Announce, Command, Hello, JointLimits, Mode, Reason, Start, State, Watchdog};
pub use robot::{Phase, Received, RobotSide};
pub use safety::{Cause, ClampCounts, FallbackGains, Rung, Safety, Transition};
