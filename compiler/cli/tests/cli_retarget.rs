//! End to end: `sotc retarget` on a capture of humanoid30's own known motion writes a piece that
//! `sotc check` accepts, with its trajectories and `retarget.json`; bad inputs exit 1 with the
//! file, the place and the fix.

#[path = "../../retarget/tests/support/mod.rs"]
mod support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The retargeting error of a capture of the robot itself (m): far below a millimetre.
const POSITION_ERROR_MAX: f64 = 1e-3;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn sotc(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sotc"))
        .args(args)
        .current_dir(dir)
        .env("NO_COLOR", "1")
        .output()
        .expect("sotc runs")
}

/// The standard output of a run that must have succeeded (else its standard error is shown).
fn succeeded(output: &Output) -> String {
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8_lossy(&output.stdout).into_owned()
}

/// The `retarget.json` a run wrote into `dir/dance`.
fn report(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("dance/retarget.json")).unwrap())
        .expect("retarget.json is JSON")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sotc-retarget-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    dir
}

fn write_capture(dir: &Path) {
    let model = support::humanoid30();
    let dt = 1.0 / 60.0;
    let motion = support::known_motion(&model, 120, dt);
    let text = support::write_bvh(&model, &motion, dt, support::CMU);
    std::fs::write(dir.join("dance.bvh"), text).expect("the capture is written");
}

#[test]
fn retarget_writes_a_piece_that_checks_clean() {
    let dir = scratch("ok");
    write_capture(&dir);
    let root = root();
    let urdf = root.join("models/humanoid30/humanoid30.urdf");
    let srdf = root.join("models/humanoid30/humanoid30.srdf");
    let output = sotc(
        &[
            "retarget",
            "dance.bvh",
            "--robot",
            urdf.to_str().unwrap(),
            "--srdf",
            srdf.to_str().unwrap(),
            "--start",
            "half_sitting",
            "--to",
            "1.5",
            "-o",
            "dance",
        ],
        &dir,
    );
    let stdout = succeeded(&output);
    assert!(stdout.contains("retargeted 91 frames"), "{stdout}");
    assert!(stdout.contains("in with y up"), "{stdout}");
    let report = report(&dir);
    assert_eq!(report["frames"], 91);
    assert_eq!(report["unit"], "inch");
    let error = report["error"]["position_max"].as_f64().expect("a number");
    assert!(error < POSITION_ERROR_MAX, "position error {error} m");
    assert!(report["frames_per_second"].as_f64().unwrap() > 0.0);
    let header = std::fs::read_to_string(dir.join("dance/posture.csv")).unwrap();
    assert!(header.starts_with("t,l_hip_yaw,"), "{}", &header[..40]);
    let check = sotc(&["check", "dance/dance.sot"], &dir);
    assert_eq!(
        check.status.code(),
        Some(0),
        "{}{}",
        String::from_utf8_lossy(&check.stdout),
        String::from_utf8_lossy(&check.stderr)
    );
    let fmt = sotc(&["fmt", "--check", "dance/dance.sot"], &dir);
    assert_eq!(fmt.status.code(), Some(0), "the piece is fmt-clean");
}

#[test]
fn bad_inputs_exit_1_with_the_place_and_the_fix() {
    let dir = scratch("bad");
    std::fs::write(
        dir.join("bad.bvh"),
        "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n}\n",
    )
    .unwrap();
    let urdf = root().join("models/humanoid30/humanoid30.urdf");
    let srdf = root().join("models/humanoid30/humanoid30.srdf");
    let urdf = urdf.to_str().unwrap();
    let output = sotc(&["retarget", "bad.bvh", "--robot", urdf, "-o", "out"], &dir);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("bad.bvh:4: `OFFSET` needs three numbers"),
        "{stderr}"
    );
    assert!(stderr.contains("help: write `OFFSET x y z`"), "{stderr}");
    write_capture(&dir);
    let srdf = srdf.to_str().unwrap();
    let args = [
        "retarget",
        "dance.bvh",
        "--robot",
        urdf,
        "--srdf",
        srdf,
        "--start",
        "half_siting",
        "-o",
        "out",
    ];
    let output = sotc(&args, &dir);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("did you mean `half_sitting`?"), "{stderr}");
    std::fs::write(dir.join("map.toml"), "[feet]\nleft = \"l_sole\"\nright = \"r_sole\"\nsize = [0.2, 0.1]\n\n[[target]]\nframe = \"base_link\"\njoint = \"Hip\"\nposition = 1.0\n").unwrap();
    let output = sotc(
        &[
            "retarget",
            "dance.bvh",
            "--robot",
            urdf,
            "--map",
            "map.toml",
            "-o",
            "out",
        ],
        &dir,
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("map.toml:6: the capture has no joint `Hip`"),
        "{stderr}"
    );
    assert!(stderr.contains("did you mean `Hips`?"), "{stderr}");
    let output = sotc(
        &[
            "retarget",
            "dance.bvh",
            "--robot",
            urdf,
            "--from",
            "50",
            "-o",
            "out",
        ],
        &dir,
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("the window holds no frame"), "{stderr}");
}

#[test]
fn retarget_of_a_c3d_marker_capture_writes_a_piece_that_checks_clean() {
    let dir = scratch("c3d");
    std::fs::write(dir.join("markers.toml"), support::markers::marker_mapping())
        .expect("the mapping is written");
    let root = root();
    let c3d = root.join("compiler/retarget/tests/fixtures/markers/robot_markers.c3d");
    let urdf = root.join("models/humanoid30/humanoid30.urdf");
    let srdf = root.join("models/humanoid30/humanoid30.srdf");
    let args = [
        "retarget",
        c3d.to_str().unwrap(),
        "--robot",
        urdf.to_str().unwrap(),
        "--srdf",
        srdf.to_str().unwrap(),
        "--start",
        "half_sitting",
        "--map",
        "markers.toml",
        "-o",
        "dance",
    ];
    let output = sotc(&args, &dir);
    let stdout = succeeded(&output);
    assert!(stdout.contains("retargeted 150 frames"), "{stdout}");
    assert!(stdout.contains("mm with z up"), "{stdout}");
    let report = report(&dir);
    assert_eq!(report["unit"], "millimetre");
    assert_eq!(report["filled_gaps"], serde_json::json!([]));
    let error = report["error"]["position_max"].as_f64().expect("a number");
    assert!(error < POSITION_ERROR_MAX, "position error {error} m");
    let check = sotc(&["check", "dance/dance.sot"], &dir);
    assert_eq!(
        check.status.code(),
        Some(0),
        "{}{}",
        String::from_utf8_lossy(&check.stdout),
        String::from_utf8_lossy(&check.stderr)
    );
    // Without `--map`, the markers are taken for the Plug-in Gait set, which this take's are
    // not: refused with the marker missing, the nearest one and the fix.
    let unmapped: Vec<&str> = args
        .iter()
        .copied()
        .filter(|a| *a != "--map" && *a != "markers.toml")
        .collect();
    let output = sotc(&unmapped, &dir);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("built-in:humanoid30-plug-in-gait:17: the capture has no marker `LPSI`"),
        "{stderr}"
    );
    assert!(stderr.contains("did you mean `LASI`?"), "{stderr}");
    assert!(stderr.contains("pass `--map markers.toml`"), "{stderr}");
}

#[test]
fn retarget_of_a_plug_in_gait_take_needs_no_mapping() {
    let dir = scratch("plug-in-gait");
    let model = support::humanoid30();
    let truth = support::markers::marker_motion(&model, 120, 1.0 / 60.0);
    let (names, frames) =
        support::markers::markers_of_set(&model, &truth, &support::markers::plug_in_gait_set());
    let style = support::markers::CsvStyle {
        unit: 0.001,
        unit_name: Some("mm"),
        y_up: false,
    };
    std::fs::write(
        dir.join("take.csv"),
        support::markers::write_csv(&names, &frames, 1.0 / 60.0, style),
    )
    .expect("the take is written");
    let root = root();
    let urdf = root.join("models/humanoid30/humanoid30.urdf");
    let output = sotc(
        &[
            "retarget",
            "take.csv",
            "--robot",
            urdf.to_str().unwrap(),
            "-o",
            "dance",
        ],
        &dir,
    );
    let stdout = succeeded(&output);
    assert!(stdout.contains("retargeted 120 frames"), "{stdout}");
    let report = report(&dir);
    assert_eq!(report["mapping"], "built-in:humanoid30-plug-in-gait");
    let error = report["error"]["position_max"].as_f64().expect("a number");
    assert!(error < POSITION_ERROR_MAX, "position error {error} m");
}
