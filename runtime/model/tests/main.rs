//! The integration tests of `sot-model`, in one binary: one link instead of one per file.
//!
//! Every other `.rs` file of this folder is a module here; `tests/tests/layering.rs` fails
//! when one is not (the package sets `autotests = false`, so Cargo would skip it silently).

mod dynamics_identities;
mod humanoid30_contract;
mod mesh_uris;
mod no_allocation;
mod pinocchio_fixtures;
mod planar2_closed_form;
mod spatial_algebra;
mod urdf_errors;
mod urdf_index;
mod urdf_sensors;
