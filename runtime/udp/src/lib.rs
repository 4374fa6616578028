//! The UDP backend of the runtime, the controller side of the robot bridge (`docs/bridge.md`),
//! and the built-in simulator served as a robot behind the same protocol.
//!
//! [`UdpBackend::connect`] runs the handshake against the schedule's robot and refuses a robot
//! whose joints, period, model or sizes differ; its cycle (`read_state`, `send_command`) uses
//! buffers allocated by the handshake only. [`sim_robot::serve`] is a robot bridge for the
//! built-in simulator, used by the tests and as an example of a bridge written with
//! `sot_bridge::RobotSide`.

mod backend;
mod error;
mod link;
pub mod sim_robot;

pub use backend::{UdpBackend, UdpOptions};
pub use error::UdpError;
pub use link::{FallbackEvent, LinkReport};
