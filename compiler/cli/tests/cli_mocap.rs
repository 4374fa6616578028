//! End to end: `sotc compile` converts a BVH joint into a trajectory file beside the schedule,
//! which the runtime loads with its hash, and whose samples are the BVH's channels.

use std::path::PathBuf;
use std::process::Command;

use sot_schedule::sampled::Trajectories;
use sot_schedule::{Generator, Schedule};

/// Tolerance on angles written and read back as text (rad).
const ANGLE_TOLERANCE: f64 = 1e-12;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn bvh_joints_become_sampled_trajectories_beside_the_schedule() {
    let dir = std::env::temp_dir().join(format!("sotc-mocap-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let schedule_path = dir.join("dance.schedule.json");
    let output = Command::new(env!("CARGO_BIN_EXE_sotc"))
        .arg("compile")
        .arg(root().join("tests/schedule/mocap_dance.sot"))
        .arg("-o")
        .arg(&schedule_path)
        .env("NO_COLOR", "1")
        .output()
        .expect("sotc runs");
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let schedule =
        Schedule::from_json_str(&std::fs::read_to_string(&schedule_path).unwrap()).unwrap();
    let trajectories =
        Trajectories::load(&schedule, &dir).expect("the converted files load with their hashes");
    let posture_path = schedule
        .phases
        .iter()
        .flat_map(|phase| &phase.levels)
        .flat_map(|level| &level.tasks)
        .find_map(|task| match &task.reference.generator {
            Generator::Sampled { path, .. } if task.name == "shoulder" => Some(path.clone()),
            _ => None,
        })
        .expect("the shoulder follows a sampled trajectory");
    assert!(
        posture_path.starts_with("mocap/dance.bvh-"),
        "{posture_path}"
    );
    let table = trajectories.get(&posture_path, "t").expect("the table");
    // The BVH's frame 10 (t = 1 s): the LeftArm channels are the last three values.
    let bvh = std::fs::read_to_string(root().join("tests/schedule/mocap/dance.bvh")).unwrap();
    let frame: Vec<f64> = bvh
        .lines()
        .skip_while(|line| !line.starts_with("Frame Time"))
        .nth(11)
        .unwrap()
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    let times = table.column("t", &posture_path).unwrap();
    assert!((times[10] - 1.0).abs() < 1e-12);
    for (column, degrees) in [
        "LeftArm:Zrotation",
        "LeftArm:Xrotation",
        "LeftArm:Yrotation",
    ]
    .iter()
    .zip(&frame[9..12])
    {
        let value = table.column(column, &posture_path).unwrap()[10];
        assert!(
            (value - degrees.to_radians()).abs() < ANGLE_TOLERANCE,
            "{column}: {value} rad vs {degrees} deg"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
