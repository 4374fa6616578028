//! End to end: a piece with tolerances is a regression test. `sotc run --check` passes on the
//! yoga figure and exits 3 on a piece whose hand target is out of reach; the judged part of
//! each summary is golden (the times of the cycles, which vary, are left out).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The exit status of a failed check (`sot_cli::run::CHECK_FAILED`).
const CHECK_FAILED: i32 = 3;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn out_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sotc-check-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn sotc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sotc"))
        .args(args)
        .current_dir(root())
        .env("NO_COLOR", "1")
        .output()
        .expect("sotc runs")
}

fn run_check(piece: &str, out: &Path) -> Output {
    sotc(&[
        "run",
        piece,
        "--check",
        "--min-zmp-margin",
        "1cm",
        "--out",
        out.to_str().expect("a UTF-8 path"),
    ])
}

/// The deterministic lines of the printed summary and verdict: every line but the cycle and
/// solve times (wall-clock measurements) and the output path.
fn judged_part(stdout: &[u8]) -> String {
    String::from_utf8_lossy(stdout)
        .lines()
        .filter(|line| {
            !(line.starts_with("cycle time:")
                || line.starts_with("solve time:")
                || line.starts_with("wrote "))
        })
        .map(|line| format!("{line}\n"))
        .collect()
}

fn verdict_json(out: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(out.join("verdict.json")).expect("verdict.json is written");
    serde_json::from_str(&text).expect("verdict.json is JSON")
}

#[test]
fn the_yoga_figure_meets_its_tolerances() {
    let out = out_dir("yoga");
    let output = run_check("examples/yoga.sot", &out);
    assert_eq!(
        output.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let verdict = verdict_json(&out);
    assert_eq!(verdict["passed"], true);
    let names: Vec<&str> = verdict["checks"]
        .as_array()
        .expect("checks")
        .iter()
        .map(|c| c["name"].as_str().expect("a name"))
        .collect();
    assert!(names.contains(&"fall") && names.contains(&"zmp_margin"));
    assert!(names.contains(&"tolerance:rfoot"), "{names:?}");
    // The lowest level gives way by design: nothing printed about it.
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(!stdout.contains("gave way"), "{stdout}");
    insta::assert_snapshot!("yoga_check", judged_part(&output.stdout));
}

#[test]
fn a_hand_out_of_reach_fails_the_check_and_keeps_its_files() {
    let out = out_dir("reach");
    let output = run_check("tests/check/out_of_reach.sot", &out);
    assert_eq!(output.status.code(), Some(CHECK_FAILED));
    let verdict = verdict_json(&out);
    assert_eq!(verdict["passed"], false);
    let failed: Vec<&str> = verdict["checks"]
        .as_array()
        .expect("checks")
        .iter()
        .filter(|c| c["passed"] == false)
        .map(|c| c["name"].as_str().expect("a name"))
        .collect();
    assert_eq!(failed, ["tolerance:reach"]);
    for file in ["log.csv", "summary.json", "summary.txt", "schedule.json"] {
        assert!(out.join(file).is_file(), "`{file}` is written");
    }
    // One episode, reported once, with the summary's counts in the JSON.
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("summary.json")).expect("summary.json"),
    )
    .expect("JSON");
    let episodes = summary["episodes"].as_array().expect("episodes");
    assert_eq!(episodes.len(), 1, "{episodes:?}");
    assert_eq!(episodes[0]["task"], "reach");
    assert_eq!(episodes[0]["kind"], "beyond_tolerance");
    insta::assert_snapshot!("out_of_reach_check", judged_part(&output.stdout));
}

#[test]
fn a_zmp_margin_needs_a_unit_and_the_check() {
    for (args, message) in [
        (
            &["--check", "--min-zmp-margin", "1"][..],
            "has no unit; write a length such as `1cm`",
        ),
        (
            &["--check", "--min-zmp-margin", "1 furlong"][..],
            "unknown length unit `furlong`",
        ),
        (&["--min-zmp-margin", "1cm"][..], "--check"),
    ] {
        let mut all = vec!["run", "examples/yoga.sot", "--out", "unused"];
        all.extend_from_slice(args);
        let output = sotc(&all);
        assert_eq!(output.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(stderr.contains(message), "{args:?}: {stderr}");
    }
}

/// The names of the checks of a verdict, with whether each passed.
fn checks(verdict: &serde_json::Value) -> Vec<(String, bool)> {
    verdict["checks"]
        .as_array()
        .expect("checks")
        .iter()
        .map(|c| {
            (
                c["name"].as_str().expect("a name").to_string(),
                c["passed"] == true,
            )
        })
        .collect()
}

#[test]
fn a_walk_is_judged_on_its_footprints_and_a_missed_one_fails() {
    let out = out_dir("turn");
    let output = run_check("tests/scenarios/walk_turn.sot", &out);
    assert_eq!(
        output.status.code(),
        Some(0),
        "stdout: {}\nstderr: {}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    let passed = checks(&verdict_json(&out));
    assert!(passed.contains(&("footprints".into(), true)), "{passed:?}");
    assert!(passed.contains(&("slip".into(), true)), "{passed:?}");
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("summary.json")).expect("summary.json"),
    )
    .expect("JSON");
    let footprints = summary["footprints"].as_array().expect("footprints");
    assert_eq!(footprints.len(), 4, "four steps of the turn");
    for footprint in footprints {
        let error = footprint["landed"]["error"].as_f64().expect("landed");
        assert!(error < 0.01, "{footprint}");
    }
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("footprints: 4 of 4 landed"), "{stdout}");

    // The same run against a plan whose last footprint is 5 cm to the side: the robot lands
    // where the walk takes it, and the check names the miss.
    let schedule_path = out.join("schedule.json");
    let mut schedule: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(&schedule_path).expect("the schedule as run"),
    )
    .expect("JSON");
    let y = schedule["footprints"][3]["position"][1]
        .as_f64()
        .expect("a position");
    schedule["footprints"][3]["position"][1] = serde_json::json!(y + 0.05);
    let moved = out.join("moved.schedule.json");
    std::fs::write(
        &moved,
        serde_json::to_string_pretty(&schedule).expect("JSON"),
    )
    .expect("written");
    let again = out_dir("turn-moved");
    let output = run_check(moved.to_str().expect("UTF-8"), &again);
    assert_eq!(output.status.code(), Some(CHECK_FAILED));
    let failed: Vec<String> = checks(&verdict_json(&again))
        .into_iter()
        .filter(|(_, passed)| !passed)
        .map(|(name, _)| name)
        .collect();
    assert_eq!(failed, ["footprints"]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        stdout.contains("FAILED footprints: 4 of 4 landed, worst 50."),
        "{stdout}"
    );
}
