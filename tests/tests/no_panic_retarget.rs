//! The capture readers and the mapping reader never panic: seeded truncations and garbling of a
//! valid BVH file, C3D file and marker CSV file, and of the built-in mapping, give errors with
//! a place, or a capture.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use sot_retarget::{c3d, marker_csv, Capture, CaptureOptions, MappingSpec, RetargetError};

const CASES: u32 = 300;

const BVH: &str = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n  JOINT LeftUpLeg\n  {\n    OFFSET 10 0 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n    JOINT LeftLeg\n    {\n      OFFSET 0 -40 0\n      CHANNELS 3 Zrotation Xrotation Yrotation\n      End Site\n      {\n        OFFSET 0 -40 0\n      }\n    }\n  }\n}\nMOTION\nFrames: 2\nFrame Time: 0.0333333\n0 90 0 0 0 0 10 0 0 5 0 0\n0 90 0 0 0 0 20 0 0 5 0 0\n";

const C3D: &[u8] =
    include_bytes!("../../compiler/retarget/tests/fixtures/markers/variant_dec_float.c3d");

const MARKER_CSV: &str =
    include_str!("../../compiler/retarget/tests/fixtures/markers/variants_truth.csv");

const MAPPING: &str = include_str!("../../compiler/retarget/src/mappings/humanoid30.toml");

fn runner() -> TestRunner {
    let config = Config {
        cases: CASES,
        failure_persistence: None,
        ..Config::default()
    };
    TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha))
}

/// A text cut at `cut` and with the byte at `at` replaced by `with` (on a char boundary).
fn garble(text: &str, cut: usize, at: usize, with: char) -> String {
    let mut out: String = text.chars().take(cut).collect();
    if at < out.chars().count() {
        out = out
            .chars()
            .enumerate()
            .map(|(i, c)| if i == at { with } else { c })
            .collect();
    }
    out
}

fn garbled(text: &'static str) -> impl Strategy<Value = String> {
    let n = text.chars().count();
    (
        0..=n,
        0..n,
        prop::sample::select(vec![
            'x', '{', '}', ' ', '\n', '-', '9', '.', ':', '"', '[', '=',
        ]),
    )
        .prop_map(move |(cut, at, with)| garble(text, cut, at, with))
}

#[test]
fn garbled_captures_give_errors_with_a_line_never_panics() {
    runner()
        .run(&garbled(BVH), |text| {
            let lines = text.lines().count();
            match Capture::from_bvh(&text, "fuzz.bvh", &CaptureOptions::default()) {
                Ok(capture) => prop_assert!(capture.nframes() >= 1),
                Err(RetargetError::Capture { file, line, .. }) => {
                    prop_assert_eq!(file, "fuzz.bvh");
                    prop_assert!(line <= lines, "line {} of {}", line, lines);
                }
                Err(other) => prop_assert!(false, "not a capture error: {other}"),
            }
            Ok(())
        })
        .expect("no panic");
}

#[test]
fn garbled_mappings_give_errors_with_the_file_never_panics() {
    runner()
        .run(&garbled(MAPPING), |text| {
            match MappingSpec::parse(&text, "fuzz.toml") {
                Ok(spec) => prop_assert!(!spec.targets.is_empty()),
                Err(RetargetError::Mapping { file, .. }) => prop_assert_eq!(file, "fuzz.toml"),
                Err(other) => prop_assert!(false, "not a mapping error: {other}"),
            }
            Ok(())
        })
        .expect("no panic");
}

#[test]
fn garbled_c3d_files_give_errors_with_a_byte_offset_never_panics() {
    let n = C3D.len();
    let strategy = (0..=n, prop::collection::vec((0..n, any::<u8>()), 1..4));
    runner()
        .run(&strategy, |(cut, changes)| {
            let mut bytes = C3D.to_vec();
            for (at, value) in changes {
                bytes[at] = value;
            }
            bytes.truncate(cut);
            match c3d::read(&bytes, "fuzz.c3d") {
                Ok(markers) => {
                    prop_assert_eq!(markers.p.len(), markers.nframes() * markers.names.len())
                }
                Err(RetargetError::Binary { file, offset, .. }) => {
                    prop_assert_eq!(file, "fuzz.c3d");
                    prop_assert!(offset <= bytes.len(), "byte {} of {}", offset, bytes.len());
                }
                Err(other) => prop_assert!(false, "not a binary capture error: {other}"),
            }
            Ok(())
        })
        .expect("no panic");
}

#[test]
fn garbled_marker_csv_files_give_errors_with_a_line_never_panics() {
    runner()
        .run(&garbled(MARKER_CSV), |text| {
            let lines = text.lines().count();
            match marker_csv::read(&text, "fuzz.csv") {
                Ok(markers) => prop_assert!(markers.nframes() >= 2),
                Err(RetargetError::Capture { file, line, .. }) => {
                    prop_assert_eq!(file, "fuzz.csv");
                    prop_assert!(line <= lines, "line {} of {}", line, lines);
                }
                Err(other) => prop_assert!(false, "not a capture error: {other}"),
            }
            Ok(())
        })
        .expect("no panic");
}
