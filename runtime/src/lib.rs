//! The sot runtime: robot model, rigid-body dynamics, hierarchical QP solver, and backends.
pub mod schedule;

#[allow(non_snake_case)]
pub mod dynamics;
#[allow(non_snake_case)]
pub mod model;
#[allow(non_snake_case)]
pub mod spatial;
