//! The robot model of sot and its rigid-body dynamics: spatial algebra, the model built once
//! from a URDF, and the algorithms (kinematics, Jacobians, RNEA, CRBA, ABA, centroidal
//! quantities) on a preallocated `Data`.

#[allow(non_snake_case)]
pub mod dynamics;
#[allow(non_snake_case)]
pub mod model;
#[allow(non_snake_case)]
pub mod spatial;
