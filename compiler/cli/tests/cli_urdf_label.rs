//! URDF-dependent diagnostics carry a second label in the URDF, in human and JSON output.

use std::path::PathBuf;
use std::process::{Command, Output};

fn sotc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sotc"))
        .args(args)
        .current_dir(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../.."))
        .env("NO_COLOR", "1")
        .output()
        .expect("sotc runs")
}

#[test]
fn json_labels_name_the_urdf_file_and_place_of_the_suggestion() {
    let output = sotc(&[
        "check",
        "--format",
        "json",
        "tests/ui/robot/unknown_frame.sot",
    ]);
    assert_eq!(output.status.code(), Some(1));
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).expect("JSON output");
    let labels = json["diagnostics"][0]["labels"].as_array().expect("labels");
    assert_eq!(labels.len(), 2, "{labels:?}");
    assert_eq!(labels[0]["file"], "tests/ui/robot/unknown_frame.sot");
    let urdf = &labels[1];
    assert_eq!(urdf["file"], "models/humanoid30/humanoid30.urdf");
    assert_eq!(urdf["message"], "defined here");
    let urdf_text = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models/humanoid30/humanoid30.urdf"),
    )
    .expect("the URDF");
    let start = urdf["range"]["byte_start"].as_u64().unwrap() as usize;
    let end = urdf["range"]["byte_end"].as_u64().unwrap() as usize;
    assert_eq!(
        &urdf_text[start..end],
        "l_sole",
        "the label covers the name"
    );
    let line = urdf["range"]["start"]["line"].as_u64().unwrap() as usize;
    assert!(
        urdf_text
            .lines()
            .nth(line - 1)
            .unwrap()
            .contains("name=\"l_sole\""),
        "line {line} defines `l_sole`"
    );
}

#[test]
fn human_output_shows_the_urdf_snippet() {
    let output = sotc(&["check", "tests/ui/robot/unknown_joint.sot"]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    let stdout = String::from_utf8_lossy(&output.stdout);
    let text = format!("{stdout}{stderr}");
    assert!(
        text.contains("╭─[models/humanoid30/humanoid30.urdf:"),
        "{text}"
    );
    assert!(text.contains("<joint name=\"l_elbow\""), "{text}");
}

#[test]
fn explain_knows_the_urdf_loader_codes() {
    let output = sotc(&["explain", "urdf::cycle"]);
    assert_eq!(output.status.code(), Some(0));
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(text.starts_with("urdf::cycle (error): "), "{text}");
    let output = sotc(&["explain", "urdf::cycel"]);
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("did you mean `urdf::cycle`?"));
}
