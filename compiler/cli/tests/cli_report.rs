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

    // The MCAP file, read by the Python `mcap` package (requirements.txt), against the CSV.
    read_mcap(&run, &[]);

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
