//! Benchmark of `sotc compile` on a generated ten-minute piece (over 5,000 lines and 500
//! timeline events) against the humanoid model: parsing, the checks, the URDF load, the checks
//! against the robot and the lowering, then writing the schedule's JSON apart.
//!
//! Run with `cargo bench -p sot-compiler --bench compile`. The target is under 100 ms for
//! check plus compile, URDF load included.

use std::collections::BTreeMap;

use sot_compiler::{FileInput, Inputs, RobotInput};
use sot_model::model::{BaseKind, Model};

/// The humanoid's URDF, read at build time so that the benchmark does no file IO.
const URDF: &str = include_str!("../../../models/humanoid30/humanoid30.urdf");
#[path = "ten_minute/mod.rs"]
mod ten_minute;
use ten_minute::ten_minute_piece;

/// What `sotc compile` does in memory: parse, check, load the URDF, check against it, lower.
fn compile(piece: &str) -> sot_compiler::Compiled {
    let checked = sot_compiler::check_source(piece);
    let (model, _) = Model::from_urdf_str(URDF, BaseKind::FreeFlyer).expect("the humanoid loads");
    let files = BTreeMap::<String, FileInput>::new();
    let inputs = Inputs::new(
        RobotInput {
            urdf_text: URDF,
            schedule_path: "../models/humanoid30/humanoid30.urdf",
            display_path: "models/humanoid30/humanoid30.urdf",
            model: &model,
        },
        &files,
    );
    sot_compiler::compile_checked(checked, inputs)
}

fn main() {
    let piece = ten_minute_piece();
    let lines = piece.lines().count();
    assert!(lines >= 5000, "the piece has {lines} lines");
    let compiled = compile(&piece);
    assert!(
        !compiled.has_errors(),
        "the generated piece must compile: {:?}",
        compiled.problems.first()
    );
    let events: usize = compiled
        .piece
        .items
        .iter()
        .map(|item| match &item.kind {
            sot_lang::ast::ItemKind::Timeline(timeline) => timeline
                .entries
                .iter()
                .map(|entry| entry.actions.len())
                .sum(),
            _ => 0,
        })
        .sum();
    assert!(events >= 500, "the piece has {events} events");
    let schedule = compiled.schedule.expect("a schedule");
    let json = schedule.to_json_string();
    println!(
        "generated piece: {lines} lines, {events} timeline events; schedule: {} phases, {} transitions, {} bytes of JSON",
        schedule.phases.len(),
        schedule.transitions.len(),
        json.len()
    );
    divan::main();
}

/// Check plus compile, URDF load included: the target is under 100 ms.
#[divan::bench]
fn check_and_compile(bencher: divan::Bencher) {
    let piece = ten_minute_piece();
    bencher.bench(|| compile(divan::black_box(&piece)));
}

/// Loading the humanoid's URDF alone, the part of the above that does not depend on the piece.
#[divan::bench]
fn urdf_load(bencher: divan::Bencher) {
    bencher.bench(|| Model::from_urdf_str(divan::black_box(URDF), BaseKind::FreeFlyer));
}

/// Writing the schedule's pretty JSON, which `sotc compile` does after compiling.
#[divan::bench]
fn write_json(bencher: divan::Bencher) {
    let schedule = compile(&ten_minute_piece()).schedule.expect("a schedule");
    bencher.bench(|| divan::black_box(&schedule).to_json_string());
}
