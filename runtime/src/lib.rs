//! The sot runtime: robot model, rigid-body dynamics, hierarchical QP solver, and backends.
pub mod hqp;
pub mod schedule;
