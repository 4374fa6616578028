//! The integration tests of `sot-control`, in one binary: one link instead of one per file.
//!
//! Every other `.rs` file of this folder is a module here; `tests/tests/layering.rs` fails
//! when one is not (the package sets `autotests = false`, so Cargo would skip it silently).

mod scenario_support;

mod controller_alloc;
mod controller_feature_rows;
mod controller_features;
mod controller_task_scenarios;
mod joint_limits;
mod scenario_balance;
mod schedule_sim;
mod tasks_kinematics;
