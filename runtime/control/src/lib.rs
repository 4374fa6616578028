//! The control side of sot: task kernels, the OSID controller, the run loop on a backend, and
//! the session that builds a run from a schedule.

#[allow(non_snake_case)]
pub mod controller;
#[allow(non_snake_case)]
pub mod run;
pub mod session;
#[allow(non_snake_case)]
pub mod tasks;

pub use session::{Session, SessionError};
