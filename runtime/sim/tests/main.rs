//! The integration tests of `sot-sim`, in one binary: one link instead of one per file.
//!
//! Every other `.rs` file of this folder is a module here; `tests/tests/layering.rs` fails
//! when one is not (the package sets `autotests = false`, so Cargo would skip it silently).

mod sim_support;

mod sim_alloc;
mod sim_backend;
mod sim_contact;
mod sim_free;
mod sim_humanoid;
mod sim_urdf_dynamics;
