//! The built-in physics simulator: forward dynamics with ground contact and Coulomb friction.
//!
//! It is the first implementation of [`sot_backend::Backend`]. Its model, parameters and
//! limits are described in `docs/simulator.md`.

mod backend_impl;
pub mod contact;
mod error;
pub mod fall;
pub mod log;
pub mod noise;
pub mod options;
mod robot;
mod simulator;
pub mod solver;
mod step;
pub mod torques;

pub use contact::{Candidate, Shape};
pub use error::SimError;
pub use fall::{FallEvent, FallKind};
pub use log::CsvLog;
pub use options::{
    ContactOptions, FallOptions, Foot, Ground, JointProperties, NoiseOptions, Push, ServoGains,
    SimOptions,
};
pub use simulator::Simulator;
pub use torques::{TorqueCsvError, TorqueTable};
