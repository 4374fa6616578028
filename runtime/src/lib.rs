//! The sot runtime: robot model, rigid-body dynamics, hierarchical QP solver, schedule, and backends.

pub mod backend;
#[allow(non_snake_case)]
pub mod controller;
#[allow(non_snake_case)]
pub mod dynamics;
pub mod hqp;
#[allow(non_snake_case)]
pub mod model;
#[allow(non_snake_case)]
pub mod run;
pub mod schedule;
pub mod sim;
#[allow(non_snake_case)]
pub mod spatial;
#[allow(non_snake_case)]
pub mod tasks;
