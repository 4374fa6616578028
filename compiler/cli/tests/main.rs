//! The integration tests of `sot-cli`, in one binary: one link instead of one per file.
//!
//! Every other `.rs` file of this folder is a module here; `tests/tests/layering.rs` fails
//! when one is not (the package sets `autotests = false`, so Cargo would skip it silently).
//! Each module runs `sotc` as a process (`CARGO_BIN_EXE_sotc`) in its own scratch directory.

mod cli;
mod cli_bridge_mujoco;
mod cli_check;
mod cli_compile;
mod cli_explain;
mod cli_lsp;
mod cli_mocap;
mod cli_model;
mod cli_pipe;
mod cli_report;
mod cli_retarget;
mod cli_run_interrupt;
mod cli_urdf_label;
mod cli_vscode;
