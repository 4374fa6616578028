//! End-to-end tests of the `sotc` binary: exit statuses, JSON output, colour, and files.

use std::path::PathBuf;
use std::process::{Command, Output};

fn sotc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sotc"))
        .args(args)
        .current_dir(root())
        .env("NO_COLOR", "1")
        .output()
        .expect("sotc runs")
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sotc-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    let path = dir.join(name);
    std::fs::write(&path, text).expect("a scratch file");
    path
}

#[test]
fn check_exits_zero_on_the_examples() {
    let output = sotc(&[
        "check",
        "examples/sway.sot",
        "examples/yoga.sot",
        "examples/fast_arms.sot",
    ]);
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(output.stderr.is_empty());
}

#[test]
fn check_exits_one_on_errors_and_prints_them_without_colour() {
    let output = sotc(&["check", "tests/ui/err/E0403_overlapping_blends.sot"]);
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("transitions of `rfoot` overlap"),
        "{stderr}"
    );
    assert!(
        !stderr.contains('\u{1b}'),
        "NO_COLOR output has escape codes"
    );
}

#[test]
fn check_exits_zero_with_warnings_only() {
    let output = sotc(&["check", "tests/ui/err/W0002_instant_blend.sot"]);
    assert_eq!(output.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&output.stderr).contains("W0002"));
}

#[test]
fn check_prints_json_with_places_in_characters_and_utf16() {
    let path = scratch_file("unicode.sot", "# é\nlet a = \"é😀\" + 2 s\n");
    let output = sotc(&[
        "check",
        "--format",
        "json",
        path.to_str().expect("a UTF-8 path"),
    ]);
    assert_eq!(output.status.code(), Some(1));
    let document: serde_json::Value =
        serde_json::from_slice(&output.stdout).expect("stdout is one JSON document");
    let diagnostic = &document["diagnostics"][0];
    assert_eq!(diagnostic["code"], "E0201");
    assert_eq!(diagnostic["severity"], "error");
    assert!(diagnostic["file"]
        .as_str()
        .is_some_and(|file| file.ends_with("unicode.sot")));
    assert_eq!(diagnostic["range"]["start"]["line"], 2);
    assert_eq!(diagnostic["range"]["start"]["column"], 9);
    assert!(diagnostic["help"].is_string());
    let right = &diagnostic["labels"][1];
    assert_eq!(right["message"], "a duration");
    // `let a = "é😀" + ` is 15 characters, 16 UTF-16 units and 19 bytes after the first line.
    assert_eq!(right["range"]["start"]["column"], 16);
    assert_eq!(right["range"]["start"]["column_utf16"], 17);
    assert_eq!(right["range"]["byte_start"], 5 + 19);
}

#[test]
fn missing_files_and_bad_flags_exit_two() {
    let output = sotc(&["check", "no/such/piece.sot"]);
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("no/such/piece.sot"));
    assert_eq!(
        sotc(&["check", "--format", "xml", "examples/sway.sot"])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(sotc(&["fmt", "no/such/piece.sot"]).status.code(), Some(2));
}

#[test]
fn fmt_rewrites_and_check_lists_unformatted_files() {
    let path = scratch_file("messy.sot", "let   a=5cm # keep me\n");
    let path_text = path.to_str().expect("a UTF-8 path");
    let check = sotc(&["fmt", "--check", path_text]);
    assert_eq!(check.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&check.stdout).contains("messy.sot"));
    assert_eq!(sotc(&["fmt", path_text]).status.code(), Some(0));
    assert_eq!(
        std::fs::read_to_string(&path).expect("formatted"),
        "let a = 5 cm  # keep me\n"
    );
    assert_eq!(sotc(&["fmt", "--check", path_text]).status.code(), Some(0));
    assert_eq!(
        sotc(&["fmt", "--check", "examples/yoga.sot"]).status.code(),
        Some(0)
    );
}

#[test]
fn fmt_leaves_files_with_syntax_errors_alone() {
    let path = scratch_file("broken.sot", "let a = \n");
    let output = sotc(&["fmt", path.to_str().expect("a UTF-8 path")]);
    assert_eq!(output.status.code(), Some(1));
    assert_eq!(
        std::fs::read_to_string(&path).expect("unchanged"),
        "let a = \n"
    );
}

#[test]
fn explain_prints_a_code_and_rejects_unknown_ones() {
    let output = sotc(&["explain", "e0403"]);
    assert_eq!(output.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&output.stdout)
        .starts_with("E0403 (error): overlapping transitions"));
    let output = sotc(&["explain", "E0430"]);
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("did you mean"));
}
