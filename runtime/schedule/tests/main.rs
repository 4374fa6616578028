//! The integration tests of `sot-schedule`, in one binary: one link instead of one per file.
//!
//! Every other `.rs` file of this folder is a module here; `tests/tests/layering.rs` fails
//! when one is not (the package sets `autotests = false`, so Cargo would skip it silently).

mod schedule_support;

mod schedule_alloc;
mod schedule_anchors;
mod schedule_derived;
mod schedule_errors;
mod schedule_eval;
mod schedule_format;
mod schedule_laws;
