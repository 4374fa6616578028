//! End to end: `sotc run --report --log mcap` on the yoga piece, then the report opened in a real
//! headless Chromium (no script error; the 3D view and every plot drawn at a given time), the
//! MCAP file read back by the independent Python `mcap` reader (`read_mcap.py`: CRCs, schemas,
//! timestamps, counts, and every channel's values against `log.csv`), a file whose writing
//! stopped read back the same way, and a golden test of the report's data section for a short
//! standing run.
#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::Command;

use sot_testkit::repo_path;

/// Simulated seconds of the yoga run: past the release of the right foot at 2.5 s, so the
/// report shows a double- and a single-support phase.
const YOGA_SECONDS: &str = "2.8";

/// The time the browser is asked to show (`report.html#t=…`), in single support.
const SHOWN_TIME: &str = "2.7";

/// Drawn (non-background) pixels the 3D view must hold at the window size below: the robot,
/// the ground grid and the markers cover far more; a blank canvas has none.
const MIN_VIEW_PIXELS: usize = 5_000;

/// Drawn pixels each plot must hold: axes, labels, phase bands and curves.
const MIN_PLOT_PIXELS: usize = 2_000;

fn sotc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sotc"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sotc-report-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    dir
}

fn yoga_run() -> PathBuf {
    let out = scratch("yoga").join("run");
    let status = sotc()
        .arg("run")
        .arg(repo_path("examples/yoga.sot"))
        .args(["--duration", YOGA_SECONDS, "--report", "--log", "mcap"])
        .arg("--out")
        .arg(&out)
        .status()
        .expect("sotc runs");
    assert!(status.success(), "sotc run failed: {status}");
    out
}

/// The value of `data-NAME` on the dumped page's `<body>`.
fn body_attribute<'a>(dom: &'a str, name: &str) -> Option<&'a str> {
    let body = &dom[dom.find("<body")?..];
    let body = &body[..body.find('>')?];
    let key = format!("data-{name}=\"");
    let start = body.find(&key)? + key.len();
    Some(&body[start..start + body[start..].find('"')?])
}

fn chromium(profile: &Path) -> Command {
    let mut command = Command::new("chromium");
    command
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--enable-unsafe-swiftshader",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--window-size=1400,1000",
            "--virtual-time-budget=4000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()));
    command
}

#[test]
fn a_run_s_report_opens_in_chromium_and_its_mcap_log_reads_back_in_python() {
    let run = yoga_run();
    let report = run.join("report.html");
    let html = std::fs::read_to_string(&report).expect("`--report` writes report.html");
    for external in ["<script src", "<link ", "<img ", "@import"] {
        assert!(
            !html.contains(external),
            "the report loads nothing from outside: found `{external}`"
        );
    }

    // The browser: the page reports script errors and what it drew into its body's attributes.
    let profile = scratch("chromium");
    let output = chromium(&profile.join("profile"))
        .arg("--dump-dom")
        .arg(format!("file://{}#t={SHOWN_TIME}", report.display()))
        .output()
        .expect("`chromium` is installed (Debian's package; .ci/run installs it)");
    let dom = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "chromium failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert_eq!(
        body_attribute(&dom, "errors"),
        None,
        "script errors in the report"
    );
    assert_eq!(
        body_attribute(&dom, "ready"),
        Some("true"),
        "the page did not finish"
    );
    assert_eq!(
        body_attribute(&dom, "time"),
        Some("2.700"),
        "the page seeks `#t=`"
    );
    // The time to open and draw, for measurements (docs/logs.md); not judged here.
    assert!(
        body_attribute(&dom, "drawn-ms").is_some_and(|ms| ms.parse::<u64>().is_ok()),
        "the page writes the time it took to draw"
    );
    let view: usize = body_attribute(&dom, "view-pixels")
        .and_then(|v| v.parse().ok())
        .expect("the page counts the 3D view's pixels");
    assert!(
        view >= MIN_VIEW_PIXELS,
        "the 3D view is blank: {view} drawn pixels"
    );
    let plots: Vec<usize> = body_attribute(&dom, "plot-pixels")
        .expect("the page counts the plots' pixels")
        .split(',')
        .map(|n| n.parse().expect("a count"))
        .collect();
    assert!(plots.len() >= 7, "the report has its plots: {plots:?}");
    assert!(
        plots.iter().all(|&n| n >= MIN_PLOT_PIXELS),
        "a plot is blank: {plots:?}"
    );

    // The MCAP file, read by the Python `mcap` package (requirements.txt), against the CSV,
    // and its `foxglove.*` messages validated against the JSON schemas Foxglove publishes
    // (`@foxglove/schemas`, installed by `npm ci` in `tests/foxglove/`).
    let schemas = foxglove_schemas(&profile);
    read_mcap(
        &run,
        &[
            "--foxglove-schemas",
            schemas.to_str().expect("a UTF-8 path"),
        ],
    );

    // The same run's MCAP written again to a sink that fails past `CUT_BYTES`, as a full disk
    // or a stop would: the error names the file, and the messages written so far read back.
    let cut = scratch("cut");
    for file in ["log.csv", "schedule.json"] {
        std::fs::copy(run.join(file), cut.join(file)).expect("the run's files are copied");
    }
    let run_dir = sot_report::load(&run).expect("the run directory reads back");
    let path = cut.join("log.mcap");
    let sink = FailingWriter {
        file: std::fs::File::create(&path).expect("a scratch file"),
        room: CUT_BYTES,
    };
    match sot_report::mcap_log::write(&run_dir, sink, &path) {
        Err(error @ sot_report::ReportError::Mcap { .. }) => {
            assert!(error.to_string().contains("log.mcap"), "{error}");
        }
        other => panic!("expected an MCAP write error, got {other:?}"),
    }
    read_mcap(&cut, &["--cut"]);
}

/// Bytes a cut MCAP file keeps: more than one chunk (`mcap_writer::CHUNK_BYTES`) of the yoga
/// run's log, less than the whole.
const CUT_BYTES: usize = sot_report::mcap_writer::CHUNK_BYTES * 3 / 2;

/// A file that takes `room` bytes and then fails as a full disk does, after a partial write.
struct FailingWriter {
    file: std::fs::File,
    room: usize,
}

impl std::io::Write for FailingWriter {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        if self.room == 0 {
            return Err(std::io::Error::other("no space left on device"));
        }
        let n = bytes.len().min(self.room);
        self.room -= n;
        self.file.write(&bytes[..n])
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

/// Foxglove's published JSON schemas, one `foxglove.NAME.json` each, written into `scratch` by
/// `tests/foxglove/export.js` from the npm package its lock file pins.
fn foxglove_schemas(scratch: &Path) -> PathBuf {
    let package = repo_path("compiler/cli/tests/foxglove");
    let out = scratch.join("foxglove-schemas");
    for (program, args) in [
        ("npm", vec!["ci", "--no-audit", "--no-fund", "--silent"]),
        (
            "node",
            vec!["export.js", out.to_str().expect("a UTF-8 path")],
        ),
    ] {
        let output = Command::new(program)
            .args(&args)
            .current_dir(&package)
            .env("NO_UPDATE_NOTIFIER", "1")
            .output()
            .unwrap_or_else(|e| panic!("cannot run `{program}`: {e}; install Node.js and npm"));
        assert!(
            output.status.success(),
            "`{program} {}` failed: {}{}",
            args.join(" "),
            String::from_utf8_lossy(&output.stdout),
            String::from_utf8_lossy(&output.stderr)
        );
    }
    out
}

/// Runs `read_mcap.py` on the run directory `run` (its `log.mcap`, `log.csv`, `schedule.json`).
fn read_mcap(run: &Path, flags: &[&str]) {
    let output = Command::new("python3")
        .arg(repo_path("compiler/cli/tests/read_mcap.py"))
        .arg(run)
        .args(flags)
        .output()
        .expect("python3 runs");
    assert!(
        output.status.success(),
        "the Python reader rejects the MCAP file {flags:?}:\n{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
}

#[test]
fn an_unwritable_mcap_log_is_an_error_that_names_the_file() {
    let out = scratch("unwritable").join("run");
    // A folder where the file should go: the file cannot be created.
    std::fs::create_dir_all(out.join("log.mcap")).expect("a scratch folder");
    let output = sotc()
        .arg("run")
        .arg(repo_path(
            "runtime/control/tests/scenario_support/stand.schedule.json",
        ))
        .args(["--duration", "0.02", "--log", "mcap", "--out"])
        .arg(&out)
        .output()
        .expect("sotc runs");
    assert_eq!(output.status.code(), Some(2), "an IO error");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("sot::report::mcap"), "{stderr}");
    assert!(stderr.contains("log.mcap"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(out.join("log.csv").is_file(), "the CSV log is written");
}

/// Replaces the wall-clock numbers (solve and cycle times, the real-time factor) that differ
/// from run to run.
fn without_timing(value: &mut serde_json::Value) {
    match value {
        serde_json::Value::Object(map) => {
            for (key, item) in map.iter_mut() {
                if key.contains("_us") || key.contains("real_time") || key.contains("wall") {
                    *item = serde_json::Value::String("[timing]".into());
                } else {
                    without_timing(item);
                }
            }
        }
        serde_json::Value::Array(items) => items.iter_mut().for_each(without_timing),
        _ => {}
    }
}

#[test]
fn the_report_s_data_section_of_a_short_stand_is_golden() {
    let out = scratch("golden").join("run");
    let status = sotc()
        .arg("run")
        .arg(repo_path(
            "runtime/control/tests/scenario_support/stand.schedule.json",
        ))
        .args(["--duration", "0.05", "--out"])
        .arg(&out)
        .status()
        .expect("sotc runs");
    assert!(status.success(), "sotc run failed: {status}");
    let options = sot_report::ReportOptions {
        frame_rate: 50.0,
        max_frames: 3,
        max_points: 6,
    };
    let data = sot_report::build(&out, &options).expect("the run directory reads back");
    let mut value: serde_json::Value =
        serde_json::from_str(&sot_report::data_json(&data)).expect("the data section is JSON");
    without_timing(&mut value);
    for plot in value["plots"].as_array_mut().expect("plots") {
        if plot["title"].as_str().is_some_and(|t| t.contains("time")) {
            for curve in plot["curves"].as_array_mut().expect("curves") {
                curve["values"] = serde_json::Value::String("[timing]".into());
            }
        }
    }
    insta::assert_snapshot!(serde_json::to_string_pretty(&value).unwrap());
}

/// `log.csv` of a short standing run with the columns `drop` removes taken out.
fn stand_run_without(name: &str, drop: impl Fn(&str) -> bool) -> PathBuf {
    let out = scratch(name).join("run");
    let status = sotc()
        .arg("run")
        .arg(repo_path(
            "runtime/control/tests/scenario_support/stand.schedule.json",
        ))
        .args(["--duration", "0.02", "--out"])
        .arg(&out)
        .status()
        .expect("sotc runs");
    assert!(status.success(), "sotc run failed: {status}");
    let log = out.join("log.csv");
    let text = std::fs::read_to_string(&log).expect("the log");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let keep: Vec<usize> = (0..header.len()).filter(|&i| !drop(header[i])).collect();
    assert!(keep.len() < header.len(), "a column was taken out");
    let mut edited = String::new();
    for line in std::iter::once(header.join(",")).chain(lines.map(str::to_string)) {
        let cells: Vec<&str> = line.split(',').collect();
        let kept: Vec<&str> = keep.iter().map(|&i| cells[i]).collect();
        edited.push_str(&kept.join(","));
        edited.push('\n');
    }
    std::fs::write(&log, edited).expect("the edited log");
    out
}

#[test]
fn a_log_edited_after_the_run_is_refused_by_what_it_lacks() {
    let options = sot_report::ReportOptions::default();
    let no_zmp = stand_run_without("no-zmp", |c| c == "zmp:y");
    match sot_report::build(&no_zmp, &options) {
        Err(e @ sot_report::ReportError::MissingColumn { .. }) => {
            assert!(e.to_string().contains("`zmp:y`"), "{e}");
        }
        other => panic!("expected a missing column, got {:?}", other.err()),
    }
    // The first configuration column taken out: the log no longer fits the robot's nq.
    let first_q = std::cell::Cell::new(true);
    let short_q = stand_run_without("short-q", |c| c.starts_with("q:") && first_q.replace(false));
    match sot_report::build(&short_q, &options) {
        Err(e @ sot_report::ReportError::ModelMismatch { .. }) => {
            assert!(e.to_string().contains("nq = "), "{e}");
        }
        other => panic!("expected a model mismatch, got {:?}", other.err()),
    }
    // The CLI prints the code and exits with an error, without a panic.
    let output = sotc()
        .arg("report")
        .arg(&short_q)
        .output()
        .expect("sotc runs");
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("sot::report::model_mismatch"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// A binary STL of the unit cube centred at the origin: 12 triangles.
fn unit_cube_stl() -> Vec<u8> {
    let corner = |i: usize| -> [f32; 3] {
        [
            if i & 1 == 0 { -0.5 } else { 0.5 },
            if i & 2 == 0 { -0.5 } else { 0.5 },
            if i & 4 == 0 { -0.5 } else { 0.5 },
        ]
    };
    let faces = [
        [0, 1, 3, 2],
        [4, 6, 7, 5],
        [0, 4, 5, 1],
        [2, 3, 7, 6],
        [0, 2, 6, 4],
        [1, 5, 7, 3],
    ];
    let mut bytes = vec![0u8; 80];
    bytes.extend(12u32.to_le_bytes());
    for f in faces {
        for t in [[f[0], f[1], f[2]], [f[0], f[2], f[3]]] {
            bytes.extend([0u8; 12]);
            for i in t {
                for x in corner(i) {
                    bytes.extend(x.to_le_bytes());
                }
            }
            bytes.extend([0u8; 2]);
        }
    }
    bytes
}

#[test]
fn a_robot_with_stl_meshes_is_replayed_with_them_and_a_missing_mesh_is_a_box() {
    // The humanoid with its base drawn by an STL cube scaled to the base's box, and its IMU by
    // a mesh in a package that is nowhere.
    let dir = scratch("meshes");
    let urdf = std::fs::read_to_string(repo_path("models/humanoid30/humanoid30.urdf"))
        .expect("the humanoid's URDF");
    let urdf = urdf
        .replacen(
            r#"<geometry><box size="0.2 0.3 0.15"/></geometry>"#,
            r#"<geometry><mesh filename="meshes/base.stl" scale="0.2 0.3 0.15"/></geometry>"#,
            1,
        )
        .replacen(
            r#"<geometry><box size="0.06 0.06 0.06"/></geometry>"#,
            r#"<geometry><mesh filename="package://nowhere/imu.stl"/></geometry>"#,
            1,
        );
    assert_eq!(urdf.matches("<mesh ").count(), 2, "both visuals replaced");
    std::fs::create_dir_all(dir.join("robot/meshes")).expect("a scratch folder");
    std::fs::write(dir.join("robot/robot.urdf"), urdf).expect("the URDF");
    std::fs::write(dir.join("robot/meshes/base.stl"), unit_cube_stl()).expect("the mesh");
    std::fs::write(
        dir.join("stand.sot"),
        r#"robot rb = urdf "robot/robot.urdf" { base: free_flyer }
frame lsole = rb.frame("l_sole")
frame rsole = rb.frame("r_sole")
contact left_foot = plane(lsole) { size: 23 cm x 13 cm, friction: 0.8 }
contact right_foot = plane(rsole) { size: 23 cm x 13 cm, friction: 0.8 }
task com = com(axes: xy) { kp: 30, ref: initial }
task posture = posture(rb.joints) { kp: 8, ref: initial }
stack main {
    level com
    level posture
}
timeline {
    at 0 s: contact left_foot, right_foot; stack main
    at 0.1 s: end
}
"#,
    )
    .expect("the piece");
    let out = dir.join("run");
    let status = sotc()
        .arg("run")
        .arg(dir.join("stand.sot"))
        .args(["--report", "--out"])
        .arg(&out)
        .status()
        .expect("sotc runs");
    assert!(status.success(), "sotc run failed: {status}");
    let data = sot_report::build(&out, &sot_report::ReportOptions::default())
        .expect("the run directory reads back");
    let scene = &data.scene;
    assert_eq!(scene.meshes.len(), 1, "{:?}", scene.mesh_problems);
    assert_eq!(scene.meshes[0].indices.len(), 36, "the cube's 12 triangles");
    assert_eq!(scene.meshes[0].positions.len(), 24, "its 8 corners");
    let base = scene
        .shapes
        .iter()
        .find(|shape| shape.mesh.as_deref() == Some("meshes/base.stl"))
        .expect("the base's shape");
    assert_eq!(base.geometry, Some(0));
    assert_eq!(base.scale, Some([0.2, 0.3, 0.15]));
    let imu = scene
        .shapes
        .iter()
        .find(|shape| shape.mesh.as_deref() == Some("package://nowhere/imu.stl"))
        .expect("the IMU's shape");
    assert_eq!(imu.geometry, None, "drawn as a box");
    assert_eq!(scene.mesh_problems.len(), 1);
    assert!(
        scene.mesh_problems[0].problem.contains("SOT_PACKAGE_PATH"),
        "{:?}",
        scene.mesh_problems
    );
    // The browser draws it without a script error.
    let report = out.join("report.html");
    let output = chromium(&dir.join("profile"))
        .arg("--dump-dom")
        .arg(format!("file://{}#t=0.05", report.display()))
        .output()
        .expect("`chromium` is installed (Debian's package; .ci/run installs it)");
    let dom = String::from_utf8_lossy(&output.stdout);
    assert_eq!(body_attribute(&dom, "errors"), None, "script errors");
    assert_eq!(body_attribute(&dom, "ready"), Some("true"));
    let view: usize = body_attribute(&dom, "view-pixels")
        .and_then(|v| v.parse().ok())
        .expect("the page counts the 3D view's pixels");
    assert!(view >= MIN_VIEW_PIXELS, "the 3D view is blank: {view}");
}
