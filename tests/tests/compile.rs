//! Golden tests of `sotc compile`: the schedule of every example and of every piece under
//! `tests/schedule/`, as the `schedule show` timeline plus the pretty JSON; a second
//! compilation gives byte-identical output; every schedule loads back equal and matches the
//! model it was compiled against.

use std::path::Path;

use sot_cli::chart::{render, DEFAULT_CHART_WIDTH};
use sot_model::model::{BaseKind, Model};
use sot_schedule::Schedule;
use sot_tests::{compile_file, rendered, workspace_root};

/// Compiles a piece that must compile without errors or warnings, and returns its JSON.
fn compile_clean(path: &Path) -> (Schedule, String) {
    let (compiled, source) = compile_file(path);
    let name = path.display().to_string();
    assert!(
        compiled.problems.is_empty(),
        "{name} should compile clean:\n{}",
        rendered(&compiled.problems, &name, &source)
    );
    let schedule = compiled.schedule.expect("a schedule without errors");
    let json = schedule.to_json_string();
    (schedule, json)
}

fn golden(path: &Path) {
    let (schedule, json) = compile_clean(path);
    let loaded = Schedule::from_json_str(&json)
        .unwrap_or_else(|error| panic!("{} gives an invalid schedule: {error}", path.display()));
    assert_eq!(
        loaded,
        schedule,
        "the schedule of {} loads back equal",
        path.display()
    );
    let urdf = path
        .parent()
        .expect("a piece in a directory")
        .join(&schedule.robot.urdf);
    let bytes = std::fs::read(&urdf).expect("the URDF the schedule names, relative to it");
    let base = match schedule.robot.base {
        sot_schedule::RobotBase::FreeFlyer => BaseKind::FreeFlyer,
        sot_schedule::RobotBase::Fixed => BaseKind::Fixed,
    };
    let (model, _) = Model::from_urdf_str(&String::from_utf8_lossy(&bytes), base).expect("a URDF");
    schedule
        .check_model(
            &bytes,
            |name| model.frame_id(name).map(|id| id.0 as u32),
            |name| model.joint_id(name).map(|id| id.0 as u32),
        )
        .expect("the schedule matches its model");
    let text = format!(
        "----- SCHEDULE SHOW\n{}\n----- SCHEDULE JSON\n{}",
        render(&schedule, DEFAULT_CHART_WIDTH).trim_end(),
        json.trim_end()
    );
    insta::assert_snapshot!(text);
}

#[test]
fn every_example_compiles_to_its_golden_schedule() {
    insta::glob!("../../examples", "*.sot", golden);
}

#[test]
fn every_schedule_piece_compiles_to_its_golden_schedule() {
    insta::glob!("../schedule", "*.sot", golden);
}

#[test]
fn compiling_twice_gives_byte_identical_output() {
    let mut pieces = sot_tests::sot_files("examples");
    pieces.extend(sot_tests::sot_files("tests/schedule"));
    assert!(pieces.len() >= 5);
    for path in pieces {
        let (_, first) = compile_clean(&path);
        let (_, second) = compile_clean(&path);
        assert!(
            first == second,
            "{} compiles differently twice",
            path.display()
        );
    }
}

#[test]
fn the_schedule_names_files_relative_to_itself() {
    let (schedule, _) = compile_clean(&workspace_root().join("examples/fast_arms.sot"));
    assert_eq!(schedule.robot.urdf, "../models/humanoid30/humanoid30.urdf");
    let sampled = schedule
        .phases
        .iter()
        .flat_map(|phase| &phase.levels)
        .flat_map(|level| &level.tasks)
        .find_map(|task| match &task.reference.generator {
            sot_schedule::Generator::Sampled { path, .. } => Some(path.clone()),
            _ => None,
        });
    assert_eq!(sampled.as_deref(), Some("fast_arms.csv"));
}
