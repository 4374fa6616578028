//! End-to-end tests of `sotc compile`: exit statuses, the written schedule, standard output and
//! paths relative to the output file.

use std::path::PathBuf;
use std::process::{Command, Output};

use sot_schedule::Schedule;

fn sotc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sotc"))
        .args(args)
        .current_dir(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../.."))
        .env("NO_COLOR", "1")
        .output()
        .expect("sotc runs")
}

fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sotc-compile-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    dir
}

#[test]
fn compile_writes_a_valid_schedule_with_paths_relative_to_it() {
    let dir = scratch_dir("write");
    let out = dir.join("arms.schedule.json");
    let output = sotc(&[
        "compile",
        "examples/fast_arms.sot",
        "-o",
        out.to_str().expect("UTF-8"),
    ]);
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let text = std::fs::read_to_string(&out).expect("the schedule is written");
    let schedule = Schedule::from_json_str(&text).expect("a valid schedule");
    let urdf = dir.join(&schedule.robot.urdf);
    assert!(
        urdf.exists(),
        "the URDF path {} is relative to the schedule",
        schedule.robot.urdf
    );
    let stdout = sotc(&["compile", "examples/fast_arms.sot", "-o", "-"]);
    assert_eq!(stdout.status.code(), Some(0));
    let from_root = Schedule::from_json_str(&String::from_utf8_lossy(&stdout.stdout))
        .expect("a valid schedule on standard output");
    assert_eq!(from_root.robot.urdf, "models/humanoid30/humanoid30.urdf");
    assert_eq!(
        from_root.phases,
        schedule
            .phases
            .iter()
            .cloned()
            .map(|mut phase| {
                for level in &mut phase.levels {
                    for task in &mut level.tasks {
                        if let sot_schedule::Generator::Sampled { path, .. } =
                            &mut task.reference.generator
                        {
                            *path = "examples/fast_arms.csv".to_string();
                        }
                    }
                }
                phase
            })
            .collect::<Vec<_>>()
    );
}

#[test]
fn compile_exits_one_on_errors_and_two_on_io_and_usage() {
    let errors = sotc(&["compile", "tests/ui/robot/unknown_frame.sot", "-o", "-"]);
    assert_eq!(errors.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&errors.stderr);
    assert!(stderr.contains("did you mean `l_sole`"), "{stderr}");
    assert!(errors.stdout.is_empty(), "no schedule on errors");
    let missing = sotc(&["compile", "examples/no_such_piece.sot"]);
    assert_eq!(missing.status.code(), Some(2));
    let period = sotc(&[
        "compile",
        "examples/sway.sot",
        "--period-ms",
        "0.5",
        "-o",
        "-",
    ]);
    assert_eq!(period.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&period.stderr).contains("--period-ms"));
}

#[test]
fn compile_sets_the_control_period() {
    let output = sotc(&[
        "compile",
        "examples/sway.sot",
        "--period-ms",
        "1",
        "-o",
        "-",
    ]);
    assert_eq!(output.status.code(), Some(0));
    let schedule =
        Schedule::from_json_str(&String::from_utf8_lossy(&output.stdout)).expect("valid");
    assert_eq!(schedule.control_period, 0.001);
}
