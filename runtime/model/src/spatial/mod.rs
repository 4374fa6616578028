//! Spatial algebra: rigid transforms, spatial motion and force vectors, and spatial inertias.
//!
//! Spatial vectors are ordered [linear; angular], as in Pinocchio. Names follow Drake's monogram
//! notation (see `docs/conventions.md`): `X_AB` is the placement of frame B in frame A, `V_WB` the
//! spatial velocity of B measured and expressed in W.

#![allow(clippy::needless_range_loop)]
#![warn(missing_docs)]

mod force;
mod inertia;
mod motion;
mod transform;

pub use force::Force;
pub use inertia::{Inertia, SpatialInertia};
pub use motion::Motion;
pub use transform::{log3, Se3};
