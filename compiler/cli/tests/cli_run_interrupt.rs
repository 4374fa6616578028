//! End to end: Ctrl-C (SIGINT) stops `sotc run` cleanly, with a complete log, both summaries and
//! an MCAP log that the independent Python reader reads back against the CSV.
#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// How long the run may take to write its first rows on a loaded machine.
const START_TIMEOUT: Duration = Duration::from_secs(120);

/// Rows that must be on disk before the interrupt, to interrupt a run in progress.
const ROWS_BEFORE_INTERRUPT: usize = 20;

/// Standing in double support for a minute, with `URDF` in place of the model's path.
const LONG_STAND: &str = r#"robot rb = urdf "URDF" { base: free_flyer }
frame lsole = rb.frame("l_sole")
frame rsole = rb.frame("r_sole")
contact left_foot = plane(lsole) { size: 23 cm x 13 cm, friction: 0.8, normal_force: 5 N .. 800 N }
contact right_foot = plane(rsole) { size: 23 cm x 13 cm, friction: 0.8, normal_force: 5 N .. 800 N }
task com = com(axes: xyz) { kp: 30, ref: initial }
task posture = posture(rb.joints) { kp: 8, ref: initial }
limit torque = torque within urdf
stack main {
    level torque
    level com
    level posture
}
timeline {
    at 0 s: contact left_foot, right_foot; stack main
    at 60 s: end
}
"#;

/// The page size of the file system's writes, bytes.
const PAGE: usize = 4096;

fn scratch_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sotc-run-interrupt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    dir
}

fn rows_on_disk(log: &Path) -> usize {
    std::fs::read_to_string(log)
        .map(|text| text.lines().count().saturating_sub(1))
        .unwrap_or(0)
}

/// Checks that `text` is a CSV log with its header and whole rows only, in increasing time;
/// returns the row count and the last time.
fn whole_rows(text: &str) -> (usize, f64) {
    assert!(text.ends_with('\n'), "the last row is complete");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    assert_eq!(header[0], "t");
    assert_eq!(header.last(), Some(&"solve_us"), "the header is intact");
    let mut rows = 0;
    let mut last_t = -1.0;
    for (k, line) in lines.enumerate() {
        let fields: Vec<&str> = line.split(',').collect();
        assert_eq!(fields.len(), header.len(), "row {k} has every column");
        let t: f64 = fields[0].parse().expect("a time");
        assert!(t > last_t, "row {k}: time increases");
        last_t = t;
        rows += 1;
    }
    (rows, last_t)
}

/// Writes the one-minute stand into `dir`, starts `sotc run` on it with its standard output and
/// error given by `stdio` and the further arguments `extra`, and returns once
/// [`ROWS_BEFORE_INTERRUPT`] rows are on disk: the child and the path of its log.
fn start_long_run(dir: &Path, stdio: fn() -> Stdio, extra: &[&str]) -> (Child, PathBuf) {
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../models/humanoid30/humanoid30.urdf")
        .canonicalize()
        .expect("the humanoid model exists");
    std::fs::create_dir_all(dir).expect("a scratch directory");
    let piece = dir.join("long_stand.sot");
    std::fs::write(
        &piece,
        LONG_STAND.replace("URDF", &urdf.display().to_string()),
    )
    .expect("the piece is written");
    let out = dir.join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_sotc"))
        .arg("run")
        .arg(&piece)
        .arg("--out")
        .arg(&out)
        .args(extra)
        .env("NO_COLOR", "1")
        .stdout(stdio())
        .stderr(stdio())
        .spawn()
        .expect("sotc starts");
    let log = out.join("log.csv");
    let start = Instant::now();
    while rows_on_disk(&log) < ROWS_BEFORE_INTERRUPT {
        assert!(
            start.elapsed() < START_TIMEOUT,
            "the run wrote no rows in {START_TIMEOUT:?}"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "sotc exited before the interrupt"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    (child, log)
}

#[test]
fn a_killed_run_leaves_whole_rows_on_disk() {
    let dir = std::env::temp_dir().join(format!("sotc-run-kill-{}", std::process::id()));
    let (mut child, log) = start_long_run(&dir, Stdio::null, &[]);
    // SIGKILL cannot be handled: what is on disk is what the writer flushed before.
    child.kill().expect("the child is killed");
    let status = child.wait().expect("sotc is reaped");
    assert!(!status.success());
    // The writer hands the file whole rows, but Linux ends a write early, at a page boundary,
    // when a fatal signal arrives in the middle of it: a SIGKILL during a flush may cut the
    // flush's last page. Every row before the cut is whole, and no row that was on disk before
    // the kill is lost.
    let text = std::fs::read_to_string(&log).expect("the log");
    let whole = &text[..text.rfind('\n').map_or(0, |end| end + 1)];
    assert!(
        text.len() - whole.len() < PAGE,
        "at most the last page of a flush is cut"
    );
    let (rows, _) = whole_rows(whole);
    assert!(rows >= ROWS_BEFORE_INTERRUPT);
    std::fs::remove_dir_all(&dir).expect("the scratch directory is removed");
}

#[test]
fn sigint_stops_the_run_with_a_complete_log_and_both_summaries() {
    let dir = scratch_dir();
    let (child, log) = start_long_run(&dir, Stdio::piped, &["--log", "mcap"]);
    let out = dir.join("out");
    let pid = libc::pid_t::try_from(child.id()).expect("a pid");
    // SAFETY: `kill` has no memory effects; `pid` is our own child, which has not been reaped.
    assert_eq!(unsafe { libc::kill(pid, libc::SIGINT) }, 0);
    let output = child.wait_with_output().expect("sotc exits");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("interrupted at"), "{stderr}");
    assert!(
        !stderr.contains("cycles,") && !stderr.contains('\u{1b}'),
        "no progress bar when stderr is not a terminal: {stderr}"
    );

    let (rows, last_t) = whole_rows(&std::fs::read_to_string(&log).expect("the log is on disk"));
    assert!(rows >= ROWS_BEFORE_INTERRUPT);
    assert!(last_t < 59.0, "the run stopped early, at {last_t} s");

    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("summary.json")).expect("summary.json is written"),
    )
    .expect("summary.json is JSON");
    assert_eq!(json["interrupted"], serde_json::Value::Bool(true));
    assert_eq!(
        json["cycles"].as_u64(),
        Some(rows as u64),
        "one row per cycle"
    );
    let summary = std::fs::read_to_string(out.join("summary.txt")).expect("summary.txt");
    assert!(summary.contains("interrupted"), "{summary}");
    assert!(String::from_utf8_lossy(&output.stdout).contains("interrupted"));

    // The MCAP log of the cycles run, read by the Python `mcap` package against `log.csv`.
    let reader = Command::new("python3")
        .arg(sot_testkit::repo_path("compiler/cli/tests/read_mcap.py"))
        .arg(&out)
        .output()
        .expect("python3 runs");
    assert!(
        reader.status.success(),
        "the Python reader rejects the interrupted run's MCAP file:\n{}{}",
        String::from_utf8_lossy(&reader.stdout),
        String::from_utf8_lossy(&reader.stderr)
    );
    std::fs::remove_dir_all(&dir).expect("the scratch directory is removed");
}
