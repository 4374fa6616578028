//! The integration tests of `sot-hqp`, in one binary: one link instead of one per file.
//!
//! Every other `.rs` file of this folder is a module here; `tests/tests/layering.rs` fails
//! when one is not (the package sets `autotests = false`, so Cargo would skip it silently).

mod hqp_support;

mod hqp_adaptive;
mod hqp_alloc;
mod hqp_cascade;
mod hqp_cases;
mod hqp_kkt;
mod hqp_warm;
