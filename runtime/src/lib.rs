//! The sot runtime: robot model, rigid-body dynamics, hierarchical QP solver, and backends.

pub mod backend;
#[allow(non_snake_case)]
pub mod dynamics;
#[allow(non_snake_case)]
pub mod model;
pub mod sim;
#[allow(non_snake_case)]
pub mod spatial;
