//! The checks against the robot and the lowering never panic, and every schedule they produce
//! is valid: on the examples and schedule pieces mutated at random (numbers changed, lines
//! deleted or duplicated; the robot line is kept so that the URDF loads). Randomness is seeded.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use sot_tests::{compile_source_at, workspace_root};

const CASES: u32 = 400;

/// An edit of one line of a piece, at a fraction of its line count.
#[derive(Clone, Debug)]
enum Edit {
    /// Replace the numbers of the line by this one.
    Number(f64, f64),
    /// Delete the line.
    Delete(f64),
    /// Duplicate the line.
    Duplicate(f64),
    /// Replace what follows `ref:` or `follows` on a line by what follows it on another line.
    Graft(f64, f64),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (
            0.0..1.0,
            prop_oneof![Just(0.0), Just(-1.0), Just(1e9), -50.0..50.0f64]
        )
            .prop_map(|(at, value)| Edit::Number(at, value)),
        (0.0..1.0).prop_map(Edit::Delete),
        (0.0..1.0).prop_map(Edit::Duplicate),
        (0.0..1.0, 0.0..1.0).prop_map(|(at, from)| Edit::Graft(at, from)),
    ]
}

fn replace_numbers(line: &str, value: f64) -> String {
    let mut out = String::new();
    let mut in_number = false;
    for c in line.chars() {
        let digit = c.is_ascii_digit() || (in_number && c == '.');
        if digit && !in_number {
            out.push_str(&format!("{}", value.abs()));
        }
        if !digit {
            out.push(c);
        }
        in_number = digit;
    }
    out
}

fn apply(source: &str, edits: &[Edit]) -> String {
    let mut lines: Vec<String> = source.lines().map(str::to_string).collect();
    for edit in edits {
        let (Edit::Number(at, _) | Edit::Delete(at) | Edit::Duplicate(at) | Edit::Graft(at, _)) =
            edit;
        let index = ((lines.len() as f64) * at) as usize;
        let Some(line) = lines.get(index).cloned() else {
            continue;
        };
        if line.contains("urdf \"") {
            continue;
        }
        match edit {
            Edit::Number(_, value) => lines[index] = replace_numbers(&line, *value),
            Edit::Delete(_) => {
                lines.remove(index);
            }
            Edit::Duplicate(_) => lines.insert(index, line),
            Edit::Graft(_, from) => {
                let marker = |text: &str| {
                    ["ref: ", "follows "]
                        .iter()
                        .find_map(|m| text.find(m).map(|at| at + m.len()))
                };
                let donors: Vec<&String> = lines.iter().filter(|l| marker(l).is_some()).collect();
                let Some(donor) = donors.get(((donors.len() as f64) * from) as usize) else {
                    continue;
                };
                let (Some(cut), Some(take)) = (marker(&line), marker(donor)) else {
                    continue;
                };
                lines[index] = format!("{}{}", &line[..cut], &donor[take..]);
            }
        }
    }
    lines.join("\n")
}

#[test]
fn mutated_pieces_compile_without_panic_to_valid_schedules() {
    let mut pieces = sot_tests::sot_files("examples");
    pieces.extend(sot_tests::sot_files("tests/schedule"));
    let sources: Vec<(std::path::PathBuf, String)> = pieces
        .iter()
        .map(|path| {
            let dir = path.parent().expect("a directory").to_path_buf();
            (
                dir,
                std::fs::read_to_string(path).expect("a readable piece"),
            )
        })
        .collect();
    let config = Config {
        cases: CASES,
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha));
    let strategy = (0..sources.len(), prop::collection::vec(edit(), 1..4));
    let compiled_count = std::cell::Cell::new(0usize);
    runner
        .run(&strategy, |(which, edits)| {
            let (dir, source) = &sources[which];
            let mutated = apply(source, &edits);
            let compiled = compile_source_at(&mutated, dir);
            let _ = sot_tests::rendered(&compiled.problems, "mutated.sot", &mutated);
            if let Some(schedule) = compiled.schedule {
                compiled_count.set(compiled_count.get() + 1);
                let json = schedule.to_json_string();
                if let Err(error) = sot_schedule::Schedule::from_json_str(&json) {
                    panic!("an invalid schedule ({error}) from:\n{mutated}");
                }
            }
            Ok(())
        })
        .expect("no panic and only valid schedules");
    assert!(workspace_root().exists());
    let compiled_count = compiled_count.get();
    assert!(
        compiled_count > 10,
        "only {compiled_count} mutated pieces compiled"
    );
}
