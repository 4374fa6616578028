//! The end-to-end and golden tests of sot, in one binary: one link instead of one per file.
//!
//! Every other `.rs` file of this folder is a module here; `layering.rs` fails when one is not
//! (the package sets `autotests = false`, so Cargo would skip it silently). The modules share
//! `scenario_support` (a piece run in the built-in simulator) and `code_sources` (the sources
//! scanned for diagnostic codes).

mod code_sources;
mod scenario_support;

mod codes;
mod compile;
mod docs;
mod follow_blend;
mod layering;
mod no_panic;
mod no_panic_compile;
mod no_panic_retarget;
mod public_robots;
mod retarget_dance;
mod scenarios;
mod schedule_show;
mod start_posture;
mod stdlib;
mod ui;
mod ui_robot;
mod ui_urdf;
mod walking;
