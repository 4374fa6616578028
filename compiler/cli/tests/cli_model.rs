//! `sotc model info|eval|bench` end to end: output, JSON shapes, errors and exit statuses.

use std::path::PathBuf;
use std::process::{Command, Output};

use serde_json::Value;

fn repo(relative: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(relative)
        .display()
        .to_string()
}

fn sotc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sotc"))
        .args(args)
        .env("NO_COLOR", "1")
        .output()
        .expect("sotc runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).expect("UTF-8 output")
}

/// The diagnostics with miette's line wrapping undone: gutters removed, whitespace collapsed.
fn stderr(o: &Output) -> String {
    let text = String::from_utf8(o.stderr.clone()).expect("UTF-8 output");
    text.replace('│', " ")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

/// A states file in a fresh temporary directory, removed on drop.
struct States(PathBuf);

impl States {
    fn new(name: &str, json: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("sotc-model-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("states.json");
        std::fs::write(&path, json).unwrap();
        States(path)
    }

    fn path(&self) -> &str {
        self.0.to_str().unwrap()
    }
}

impl Drop for States {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(self.0.parent().unwrap());
    }
}

#[test]
fn info_prints_sizes_joints_and_frames() {
    let out = sotc(&["model", "info", &repo("models/planar2/planar2.urdf")]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    insta::assert_snapshot!("info_planar2", stdout(&out));
}

#[test]
fn info_json_lists_every_joint_in_model_order() {
    let urdf = repo("models/humanoid30/humanoid30.urdf");
    let out = sotc(&[
        "model",
        "info",
        &urdf,
        "--base",
        "free-flyer",
        "--format",
        "json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let info: Value = serde_json::from_str(&stdout(&out)).expect("JSON");
    assert_eq!(
        (info["nq"].as_u64(), info["nv"].as_u64()),
        (Some(37), Some(36))
    );
    assert_eq!(info["total_mass"].as_f64(), Some(58.0));
    let joints = info["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 31);
    assert_eq!(joints[0]["type"], "free_flyer");
    assert_eq!(joints[0]["limits"], Value::Null);
    assert_eq!(joints[1]["name"], "l_hip_yaw");
    assert_eq!(joints[1]["idx_q"].as_u64(), Some(7));
    assert!(joints[1]["limits"]["effort"].as_f64().unwrap() > 0.0);
    assert!(info["frames"]
        .as_array()
        .unwrap()
        .iter()
        .any(|f| f["name"] == "l_sole"));
    assert_eq!(info["warnings"].as_array().unwrap().len(), 0);
}

#[test]
fn info_reports_warnings_and_unresolved_meshes() {
    let urdf = repo("runtime/model/tests/fixtures/pinocchio/robots/panda/panda.urdf");
    let out = sotc(&["model", "info", &urdf, "--format", "json"]);
    assert_eq!(out.status.code(), Some(0));
    let info: Value = serde_json::from_str(&stdout(&out)).unwrap();
    let warnings = info["warnings"].as_array().unwrap();
    assert!(warnings
        .iter()
        .any(|w| w.as_str().unwrap().contains("mimics `panda_finger_joint1`")));
    assert!(!info["unresolved_meshes"].as_array().unwrap().is_empty());
    assert!(stderr(&out).contains("urdf::mimic"));
}

#[test]
fn eval_gives_the_closed_form_mass_matrix_of_the_planar_arm() {
    let states = States::new(
        "eval",
        r#"[{"q": [0.0, 0.5], "v": [1.0, -1.0], "a": [0, 0], "tau": [0, 0]}]"#,
    );
    let out = sotc(&[
        "model",
        "eval",
        &repo("models/planar2/planar2.urdf"),
        "--states",
        states.path(),
        "--frame",
        "tip",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let results: Value = serde_json::from_str(&stdout(&out)).unwrap();
    let r = &results[0];
    let m22 = 0.010_746_666_666_666_67 + 0.8 * 0.2 * 0.2;
    assert!((r["crba"][1][1].as_f64().unwrap() - m22).abs() < 1e-12);
    assert_eq!(r["crba"].as_array().unwrap().len(), 2);
    assert_eq!(r["com_jacobian"].as_array().unwrap().len(), 3);
    assert_eq!(r["centroidal_matrix"].as_array().unwrap().len(), 6);
    let tip = &r["frames"]["tip"];
    let x = 0.5 + 0.4 * 0.5f64.cos();
    assert!((tip["placement"][0][3].as_f64().unwrap() - x).abs() < 1e-12);
    assert_eq!(tip["jacobian"].as_array().unwrap().len(), 6);
    for key in ["rnea", "nle", "gravity", "aba", "com"] {
        assert!(r[key].is_array(), "{key}");
    }
}

#[test]
fn eval_rejects_wrong_lengths_and_non_unit_quaternions() {
    let planar = repo("models/planar2/planar2.urdf");
    let states = States::new("length", r#"[{"q": [0.0]}]"#);
    let out = sotc(&["model", "eval", &planar, "--states", states.path()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("`q` of state 0"), "{}", stderr(&out));
    assert!(stderr(&out).contains("has 1 entries, but the model needs 2"));

    let humanoid = repo("models/humanoid30/humanoid30.urdf");
    let mut q = vec![0.0; 37];
    q[6] = 2.0;
    let states = States::new("quaternion", &format!("[{{\"q\": {q:?}}}]"));
    let out = sotc(&[
        "model",
        "eval",
        &humanoid,
        "--base",
        "free-flyer",
        "--states",
        states.path(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("the quaternion of `root_joint` in state 0"),
        "{}",
        stderr(&out)
    );

    let states = States::new("json", "[{\"q\": [0, 0],}]");
    let out = sotc(&["model", "eval", &planar, "--states", states.path()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("is not valid JSON at line 1"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn an_unknown_frame_gets_a_suggestion() {
    let states = States::new("frame", r#"[{"q": [0.0, 0.0]}]"#);
    let out = sotc(&[
        "model",
        "eval",
        &repo("models/planar2/planar2.urdf"),
        "--states",
        states.path(),
        "--frame",
        "tpi",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("the model has no frame `tpi`"));
    assert!(stderr(&out).contains("did you mean `tip`?"));
}

#[test]
fn bad_urdfs_exit_1_and_missing_files_exit_2() {
    let states = States::new(
        "bad",
        "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/></robot>",
    );
    let out = sotc(&["model", "info", states.path()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("several root links"),
        "{}",
        stderr(&out)
    );
    let out = sotc(&["model", "info", "no/such/robot.urdf"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("cannot read `no/such/robot.urdf`"));
}

#[test]
fn bench_prints_a_median_for_every_algorithm() {
    let out = sotc(&[
        "model",
        "bench",
        &repo("models/arm7/arm7.urdf"),
        "--samples",
        "3",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let report: Value = serde_json::from_str(&stdout(&out)).unwrap();
    let medians = report["median_ns"].as_object().unwrap();
    for key in [
        "forward_kinematics_with_frames",
        "joint_jacobians",
        "frame_jacobian",
        "rnea",
        "crba",
        "aba",
        "crba_factor_solve",
        "com_jacobian",
        "centroidal_map",
    ] {
        assert!(medians[key].as_f64().unwrap() > 0.0, "{key}");
    }
}
