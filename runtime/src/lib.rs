//! The sot runtime: robot model, rigid-body dynamics, hierarchical QP solver, and backends.
pub mod schedule;
pub mod hqp;
