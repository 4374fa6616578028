//! The integration tests of `sot-udp`, in one binary: one link instead of one per file.
//!
//! Every other `.rs` file of this folder is a module here; `tests/tests/layering.rs` fails
//! when one is not (the package sets `autotests = false`, so Cargo would skip it silently).

mod handshake;
mod udp;
