//! Rigid-body algorithms on an immutable [`Model`](crate::model::Model) and a preallocated
//! [`Data`]: kinematics, Jacobians, RNEA, CRBA with its factorisation, ABA, centre of mass and
//! centroidal momentum, configuration-space integration, and the centre of pressure.
//!
//! Every algorithm is a free function `(&Model, &mut Data, ...)` that allocates nothing. The
//! dynamics run in the world frame (Featherstone, RBDA 2008, Sec. 5.3 and 7.3, with all spatial
//! quantities expressed at the world origin), which keeps composite and articulated inertias
//! additive without transforms.

#![allow(clippy::needless_range_loop)]
#![warn(missing_docs)]

mod aba;
mod centroidal;
mod configuration;
mod cop;
mod crba;
mod data;
mod jacobian;
mod kinematics;
mod mass_factor;
mod rnea;
mod sample;

pub use aba::{aba, aba_with_forces};
pub use centroidal::{
    centroidal_drift, centroidal_map, centroidal_momentum, com, com_drift, com_jacobian,
    com_velocity,
};
pub use configuration::{difference, integrate, normalize};
pub use cop::{center_of_pressure, zmp, ContactWrench};
pub use crba::{crba, crba_after_rnea};
pub use data::Data;
pub use jacobian::{compute_joint_jacobians, frame_jacobian, joint_jacobian};
pub use kinematics::{
    forward_kinematics, forward_kinematics_positions, frame_classical_acceleration, frame_drift,
    frame_placement, frame_velocity, geometry_placement, update_frame_placements,
};
pub use mass_factor::{mass_factor, mass_solve};
pub use rnea::{gravity, nle, rnea, rnea_with_forces};
pub use sample::StateSampler;

/// The frame in which a frame velocity, acceleration or Jacobian is expressed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ReferenceFrame {
    /// The frame itself: linear velocity of its origin and angular velocity, in its axes.
    Local,
    /// The world frame: spatial velocity at the world origin, in world axes.
    World,
    /// The frame's origin with world axes: linear velocity of the frame origin and angular
    /// velocity, in world axes.
    #[default]
    LocalWorldAligned,
}
