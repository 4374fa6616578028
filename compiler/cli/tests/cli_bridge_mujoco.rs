//! End to end through the robot bridge: `sotc run --backend udp://…` drives MuJoCo behind
//! `bridges/mujoco/bridge.py`, and the run is judged from the plant's own log and summary, not
//! from the controller's belief. Faults: a killed controller (the robot must damp within its
//! watchdog time), datagram loss with extra latency. The bridge runs in lockstep, so a loaded
//! machine slows the test down but does not make the controller miss its periods.
//!
//! These tests need Python 3 with the `mujoco` package (`bridges/mujoco/requirements.txt`, which
//! `.ci/run` installs); without it they fail and say how to install it.
#![cfg(unix)]

use std::io::{BufRead, BufReader};
use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use sot_testkit::repo_path;

/// How long a bridge may take to import MuJoCo and compile the model on a loaded machine.
const BRIDGE_START_TIMEOUT: Duration = Duration::from_secs(60);

/// How long a whole run may take on a loaded machine.
const RUN_TIMEOUT: Duration = Duration::from_secs(240);

/// The bridge's watchdog in these tests: repeat periods, hold and damp seconds.
const WATCHDOG: (u32, f64, f64) = (5, 0.25, 0.25);

/// The control period of the examples (the compiler's default), s.
const PERIOD: f64 = 0.005;

/// Lockstep wait for a command (s): also the longest a dead controller goes unnoticed.
const COMMAND_TIMEOUT: f64 = 0.2;

/// Periods of the 3 s sway whose command may come after the command timeout on a loaded machine
/// (1 %): the robot repeats the last command there, as its safety ladder says.
const LATE_PERIODS_ALLOWED: usize = 6;

/// The exit status of a run the robot ended early (`STOPPED_BY_BACKEND` in `compiler/cli/src/run.rs`).
const STOPPED_BY_BACKEND: i32 = 4;

fn python() -> String {
    std::env::var("SOT_PYTHON").unwrap_or_else(|_| "python3".into())
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sot-bridge-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    dir
}

fn free_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0")
        .and_then(|s| s.local_addr())
        .expect("a free UDP port")
        .port()
}

/// A running bridge and the lines of its standard output.
struct Bridge {
    child: Child,
    lines: mpsc::Receiver<String>,
    port: u16,
    dir: PathBuf,
}

impl Bridge {
    fn start(dir: &Path, extra: &[&str]) -> Bridge {
        Bridge::start_robot(dir, "models/humanoid30/humanoid30.urdf", extra)
    }

    /// A bridge for the robot of the URDF `urdf` (a path from the repository's root).
    fn start_robot(dir: &Path, urdf: &str, extra: &[&str]) -> Bridge {
        let port = free_port();
        let watchdog = format!("{},{},{}", WATCHDOG.0, WATCHDOG.1, WATCHDOG.2);
        let mut child = Command::new(python())
            .arg(repo_path("bridges/mujoco/bridge.py"))
            .arg(repo_path(urdf))
            .args(["--port", &port.to_string()])
            .args(["--period", &PERIOD.to_string()])
            .args(["--watchdog", &watchdog])
            .args(["--command-timeout", &COMMAND_TIMEOUT.to_string()])
            .arg("--log")
            .arg(dir.join("plant.csv"))
            .arg("--summary")
            .arg(dir.join("plant.json"))
            .args(extra)
            .stdout(Stdio::piped())
            .stderr(std::fs::File::create(dir.join("bridge.err")).expect("a stderr file"))
            .spawn()
            .unwrap_or_else(|e| {
                panic!("cannot start `{}`: {e}; install Python 3 and `pip install -r bridges/mujoco/requirements.txt`", python())
            });
        let (tx, lines) = mpsc::channel();
        let stdout = child.stdout.take().expect("piped stdout");
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                let _ = tx.send(line);
            }
        });
        let bridge = Bridge {
            child,
            lines,
            port,
            dir: dir.to_path_buf(),
        };
        bridge.wait_for("bridge: listening", BRIDGE_START_TIMEOUT);
        bridge
    }

    /// Waits for a line starting with `prefix`; fails with the bridge's stderr if it exits.
    fn wait_for(&self, prefix: &str, timeout: Duration) -> String {
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(line) if line.starts_with(prefix) => return line,
                Ok(_) => {}
                Err(_) => panic!(
                    "the bridge did not print `{prefix}`; is MuJoCo installed \
                     (`pip install -r bridges/mujoco/requirements.txt`)? stderr: {}",
                    self.stderr_so_far()
                ),
            }
        }
    }

    fn stderr_so_far(&self) -> String {
        std::fs::read_to_string(self.dir.join("bridge.err")).unwrap_or_default()
    }

    /// Waits for the bridge to exit and returns its summary and its remaining output.
    fn finish(mut self) -> (serde_json::Value, String) {
        let deadline = Instant::now() + RUN_TIMEOUT;
        while self
            .child
            .try_wait()
            .expect("the bridge's status")
            .is_none()
        {
            assert!(Instant::now() < deadline, "the bridge did not end");
            std::thread::sleep(Duration::from_millis(50));
        }
        let mut out = String::new();
        while let Ok(line) = self.lines.recv_timeout(Duration::from_millis(200)) {
            out.push_str(&line);
            out.push('\n');
        }
        let text = std::fs::read_to_string(self.dir.join("plant.json"))
            .unwrap_or_else(|e| panic!("no plant summary ({e}); bridge output:\n{out}"));
        (
            serde_json::from_str(&text).expect("the plant summary is JSON"),
            out,
        )
    }
}

impl Drop for Bridge {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn sotc(piece: &str, port: u16, out: &Path, extra: &[&str]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_sotc"));
    command
        .arg("run")
        .arg(repo_path(piece))
        .args(["--backend", &format!("udp://127.0.0.1:{port}")])
        .arg("--out")
        .arg(out)
        .args(extra);
    command
}

/// The rows of the plant's log while the controller commanded (rung `active`): (base height,
/// ZMP margin).
fn plant_rows(dir: &Path) -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(dir.join("plant.csv")).expect("the plant log");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let (z, margin, rung) = (col("base_z"), col("zmp_margin"), col("rung"));
    lines
        .filter(|line| line.split(',').nth(rung) == Some("1"))
        .map(|line| {
            let f: Vec<&str> = line.split(',').collect();
            (
                f[z].parse().expect("a number"),
                f[margin].parse().unwrap_or(f64::NAN),
            )
        })
        .collect()
}

#[test]
fn the_sway_piece_is_performed_in_mujoco_without_a_fall() {
    let dir = scratch("sway");
    let bridge = Bridge::start(&dir, &[]);
    let out = dir.join("run");
    let status = sotc("examples/sway.sot", bridge.port, &out, &["--duration", "3"])
        .stdout(Stdio::null())
        .status()
        .expect("sotc runs");
    let (plant, output) = bridge.finish();
    assert!(status.success(), "sotc failed; bridge:\n{output}");
    assert_eq!(plant["reason"], "clean_stop", "{plant:#}");
    assert_eq!(plant["fell"], false, "{plant:#}");
    let rows = plant_rows(&dir);
    // 600 periods in 3 s; a period whose command arrived after the command timeout (a loaded
    // machine: seen once, 598 rows) is a `repeat` of the ladder, not a commanded row.
    assert!(
        rows.len() + LATE_PERIODS_ALLOWED >= 600,
        "3 s at 5 ms: {} commanded rows",
        rows.len()
    );
    let start = rows[0].0;
    let lowest = rows.iter().map(|r| r.0).fold(f64::INFINITY, f64::min);
    assert!(
        start - lowest < 0.05,
        "the base stays within 5 cm of its start height in MuJoCo: {start} → {lowest}"
    );
    let worst = rows
        .iter()
        .map(|r| r.1)
        .filter(|m| m.is_finite())
        .fold(f64::INFINITY, f64::min);
    assert!(
        worst > 0.0,
        "MuJoCo's ZMP stays inside the support polygon: {worst}"
    );
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("summary.json")).expect("the run's summary"),
    )
    .expect("JSON");
    let link = &summary["link"];
    assert_eq!(link["states_lost"], 0, "{link:#}");
    assert!(link["round_trips"].as_u64().unwrap() > 500, "{link:#}");
    assert!(
        link["ended"].as_str().unwrap().contains("clean stop"),
        "{link:#}"
    );
}

/// The examples performed whole in MuJoCo: (piece, URDF, the bridge's sole boxes and options).
/// G1's soles are its pieces' frames, `*_ankle_roll_link` moved by (3.5, 0, −3.5) cm. iCub's
/// URDF gives fourteen links a zero inertia, which the bridge raises to `INERTIA_FLOOR` for
/// MuJoCo; its moves also need a rotor inertia on the joints (`--armature`), without which
/// MuJoCo's step diverges at 0.136 s (`docs/bridge.md`).
const EXAMPLES_IN_MUJOCO: [(&str, &str, &[&str]); 10] = [
    (
        "examples/sway.sot",
        "models/humanoid30/humanoid30.urdf",
        &[],
    ),
    (
        "examples/yoga.sot",
        "models/humanoid30/humanoid30.urdf",
        &[],
    ),
    (
        "examples/fast_arms.sot",
        "models/humanoid30/humanoid30.urdf",
        &[],
    ),
    (
        "examples/walk.sot",
        "models/humanoid30/humanoid30.urdf",
        &[],
    ),
    (
        "examples/talos_stand.sot",
        "models/public/talos/talos_reduced.urdf",
        TALOS_FEET,
    ),
    (
        "examples/talos_moves.sot",
        "models/public/talos/talos_reduced.urdf",
        TALOS_FEET,
    ),
    (
        "examples/g1_stand.sot",
        "models/public/g1/g1_29dof_rev_1_0.urdf",
        G1_FEET,
    ),
    (
        "examples/g1_moves.sot",
        "models/public/g1/g1_29dof_rev_1_0.urdf",
        G1_FEET,
    ),
    (
        "examples/icub_stand.sot",
        "models/public/icub/icub.urdf",
        ICUB_FEET,
    ),
    (
        "examples/icub_moves.sot",
        "models/public/icub/icub.urdf",
        ICUB_MOVES,
    ),
];
/// Talos's soles, as `std::humanoid` takes them in its pieces.
const TALOS_FEET: &[&str] = &[
    "--foot",
    "left_sole_link:0.2x0.11",
    "--foot",
    "right_sole_link:0.2x0.11",
];
/// G1's soles: the frames its pieces derive.
const G1_FEET: &[&str] = &[
    "--foot",
    "left_ankle_roll_link:0.17x0.06@0.035,0,-0.035",
    "--foot",
    "right_ankle_roll_link:0.17x0.06@0.035,0,-0.035",
];
/// iCub's soles.
const ICUB_FEET: &[&str] = &["--foot", "l_sole:0.12x0.05", "--foot", "r_sole:0.12x0.05"];
/// iCub's soles, and a rotor inertia of 1e-4 kg m² on every joint for its moves.
const ICUB_MOVES: &[&str] = &[
    "--foot",
    "l_sole:0.12x0.05",
    "--foot",
    "r_sole:0.12x0.05",
    "--armature",
    "1e-4",
];

/// Commanded periods of a whole example that may come late on a loaded machine (1 %).
const LATE_SHARE_ALLOWED: f64 = 0.01;

/// Performs `piece` whole on MuJoCo behind the bridge (with the bridge's `feet` options and
/// `sotc run`'s `extra` options) and judges it from the plant's side: a clean stop, no fall,
/// every period commanded, the base within 12 cm of its start, MuJoCo's ZMP inside the soles.
/// Returns the plant's summary, the smallest ZMP margin (m) and the directory of the logs.
fn perform_in_mujoco(
    piece: &str,
    urdf: &str,
    feet: &[&str],
    extra: &[&str],
) -> (serde_json::Value, f64, PathBuf) {
    let mode = extra
        .iter()
        .position(|a| *a == "--mode")
        .map_or("torque", |k| extra[k + 1]);
    perform_in_mujoco_with(piece, urdf, feet, extra, mode)
}

/// [`perform_in_mujoco`] in the scratch directory `example-{piece}-{tag}`, with the bridge's
/// options `bridge_options` (its sole boxes and any other).
fn perform_in_mujoco_with(
    piece: &str,
    urdf: &str,
    bridge_options: &[&str],
    extra: &[&str],
    tag: &str,
) -> (serde_json::Value, f64, PathBuf) {
    let name = Path::new(piece)
        .file_stem()
        .and_then(|s| s.to_str())
        .expect("a piece name");
    let mode = extra
        .iter()
        .position(|a| *a == "--mode")
        .map_or("torque", |k| extra[k + 1]);
    let dir = scratch(&format!("example-{name}-{tag}"));
    let bridge = Bridge::start_robot(&dir, urdf, bridge_options);
    let out = dir.join("run");
    let status = sotc(piece, bridge.port, &out, extra)
        .stdout(Stdio::null())
        .status()
        .expect("sotc runs");
    let (plant, output) = bridge.finish();
    assert!(status.success(), "{piece}: sotc failed; bridge:\n{output}");
    assert_eq!(plant["reason"], "clean_stop", "{piece}: {plant:#}");
    assert_eq!(plant["fell"], false, "{piece}: {plant:#}");
    assert_eq!(plant["mode"], mode, "{piece}: {plant:#}");
    let rows = plant_rows(&dir);
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("summary.json")).expect("the run's summary"),
    )
    .expect("JSON");
    let cycles = summary["cycles"].as_u64().expect("cycles") as f64;
    assert!(
        rows.len() as f64 >= cycles * (1.0 - LATE_SHARE_ALLOWED),
        "{piece}: {} commanded periods of {cycles}",
        rows.len()
    );
    let start = rows[0].0;
    let lowest = rows.iter().map(|r| r.0).fold(f64::INFINITY, f64::min);
    let worst = rows
        .iter()
        .map(|r| r.1)
        .filter(|m| m.is_finite())
        .fold(f64::INFINITY, f64::min);
    println!(
        "{piece} in MuJoCo ({mode} mode): {} periods, base {:.1} mm below its start at most, ZMP \
         margin {:.1} mm (MuJoCo's contact forces, the soles' boxes)",
        rows.len(),
        (start - lowest) * 1e3,
        worst * 1e3
    );
    assert!(
        start - lowest < 0.12,
        "{piece}: the base sinks from {start} to {lowest} m in MuJoCo"
    );
    assert!(
        worst > 0.0,
        "{piece}: MuJoCo's ZMP leaves the soles: {worst} m"
    );
    assert_eq!(summary["fell"], false, "{piece}");
    (plant, worst, dir)
}

#[test]
fn every_example_is_performed_whole_in_mujoco_without_a_fall() {
    for (piece, urdf, feet) in EXAMPLES_IN_MUJOCO {
        let (plant, _, _) = perform_in_mujoco(piece, urdf, feet, &[]);
        assert_eq!(plant["servoed_joints"], serde_json::json!([]), "{piece}");
    }
}

/// The joints `--mode mixed` servoes in the test below: the arms, the grippers and the neck.
const MIXED_SERVOED: &str = "*_shoulder_*,*_elbow,*_wrist_*,*_gripper,neck_*";

#[test]
fn the_walk_in_position_mode_and_the_yoga_in_mixed_mode_are_performed_in_mujoco() {
    let humanoid = "models/humanoid30/humanoid30.urdf";
    // Position mode: every joint servoed on the references integrated from q̈, with the
    // controller's torques as feedforward.
    let (plant, _, _) =
        perform_in_mujoco("examples/walk.sot", humanoid, &[], &["--mode", "position"]);
    assert_eq!(
        plant["servoed_joints"].as_array().expect("a list").len(),
        30,
        "{plant:#}"
    );
    // Mixed: the upper body servoed, the legs and the chest in torque.
    let (plant, _, _) = perform_in_mujoco(
        "examples/yoga.sot",
        humanoid,
        &[],
        &["--mode", "mixed", "--servo-joints", MIXED_SERVOED],
    );
    let servoed: Vec<&str> = plant["servoed_joints"]
        .as_array()
        .expect("a list")
        .iter()
        .map(|j| j.as_str().expect("a name"))
        .collect();
    assert_eq!(servoed.len(), 16, "{servoed:?}");
    assert!(
        servoed.iter().all(|j| !j.contains("hip")
            && !j.contains("knee")
            && !j.contains("ankle")
            && !j.starts_with("chest")),
        "{servoed:?}"
    );
}

#[test]
fn a_killed_controller_leaves_the_robot_damped_within_its_watchdog_time() {
    let dir = scratch("kill");
    let bridge = Bridge::start(&dir, &[]);
    let mut controller = sotc("examples/sway.sot", bridge.port, &dir.join("run"), &[])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("sotc starts");
    bridge.wait_for("bridge: session started", RUN_TIMEOUT);
    // Let it run a few hundred periods, then kill it without a chance to say goodbye.
    let deadline = Instant::now() + RUN_TIMEOUT;
    while std::fs::read_to_string(dir.join("plant.csv"))
        .map(|t| t.lines().count())
        .unwrap_or(0)
        < 200
    {
        assert!(Instant::now() < deadline, "the run did not progress");
        std::thread::sleep(Duration::from_millis(20));
    }
    controller.kill().expect("SIGKILL");
    let _ = controller.wait();
    let (plant, output) = bridge.finish();
    assert_eq!(plant["reason"], "watchdog", "{plant:#}\n{output}");
    assert_eq!(plant["fell"], false, "{plant:#}");
    let transitions = plant["transitions"].as_array().expect("transitions");
    let tick_of = |rung: &str| {
        transitions
            .iter()
            .find(|t| t["to"] == rung)
            .unwrap_or_else(|| panic!("no move to `{rung}`: {plant:#}"))
    };
    let (repeat, hold, damp) = (tick_of("repeat"), tick_of("hold"), tick_of("damp"));
    let hold_periods = (WATCHDOG.1 / PERIOD).round() as u64;
    let ticks = |t: &serde_json::Value| t["tick"].as_u64().expect("a tick");
    assert_eq!(
        ticks(hold) - ticks(repeat),
        u64::from(WATCHDOG.0),
        "{plant:#}"
    );
    assert_eq!(ticks(damp) - ticks(hold), hold_periods, "{plant:#}");
    // The ladder's times are the robot's periods (checked above). On the wall clock, in
    // lockstep, the robot stops obeying after one command timeout per missed period; the slack
    // is for a loaded machine.
    let wall = hold["wall_since_last_command"].as_f64().expect("seconds");
    let bound = COMMAND_TIMEOUT * f64::from(WATCHDOG.0 + 1) + 1.0;
    assert!(
        wall < bound,
        "the hold began {wall} s after the last command (bound {bound} s)"
    );
    assert!(output.contains("-> damp"), "the bridge says so: {output}");
}

#[test]
fn ten_percent_loss_and_5_ms_latency_are_counted_and_survived() {
    let dir = scratch("loss");
    // A lost command costs one command timeout in lockstep: a shorter one keeps the test short,
    // long enough for a controller slowed down by a loaded machine.
    let bridge = Bridge::start(
        &dir,
        &[
            "--loss",
            "0.1",
            "--delay",
            "0.005",
            "--seed",
            "7",
            "--command-timeout",
            "0.15",
        ],
    );
    let out = dir.join("run");
    let status = sotc("examples/sway.sot", bridge.port, &out, &["--duration", "1"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .expect("sotc runs");
    let (plant, output) = bridge.finish();
    assert!(status.success(), "sotc failed; bridge:\n{output}");
    assert_eq!(plant["fell"], false, "{plant:#}");
    let dropped = plant["dropped_by_fault_injection"].as_u64().unwrap();
    assert!(dropped > 10, "{plant:#}");
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("summary.json")).expect("the run's summary"),
    )
    .expect("JSON");
    let link = &summary["link"];
    assert!(link["commands_missed"].as_u64().unwrap() > 0, "{link:#}");
    assert!(link["states_lost"].as_u64().unwrap() > 0, "{link:#}");
    assert!(
        link["ended"].as_str().unwrap().contains("clean stop"),
        "the run survived the loss to its end: {link:#}"
    );
    assert!(
        link["round_trip_median_us"].as_f64().unwrap() > 5000.0,
        "the 5 ms latency shows in the round trip: {link:#}"
    );
}

#[test]
fn a_killed_bridge_ends_the_run_with_its_log_and_both_summaries() {
    let dir = scratch("bridge-killed");
    let mut bridge = Bridge::start(&dir, &[]);
    let out = dir.join("run");
    let controller = sotc("examples/sway.sot", bridge.port, &out, &[])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("sotc starts");
    bridge.wait_for("bridge: session started", RUN_TIMEOUT);
    let deadline = Instant::now() + RUN_TIMEOUT;
    while std::fs::read_to_string(dir.join("plant.csv"))
        .map(|t| t.lines().count())
        .unwrap_or(0)
        < 200
    {
        assert!(Instant::now() < deadline, "the run did not progress");
        std::thread::sleep(Duration::from_millis(20));
    }
    // The robot side dies without a word, in the middle of the piece.
    bridge.child.kill().expect("SIGKILL");
    let _ = bridge.child.wait();
    let killed_at = Instant::now();
    let output = controller.wait_with_output().expect("sotc ends");
    let waited = killed_at.elapsed();
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    println!(
        "sotc ended {waited:?} after the bridge: {:?}\n{stdout}\n{stderr}",
        output.status
    );
    assert_eq!(
        output.status.code(),
        Some(STOPPED_BY_BACKEND),
        "a run the robot ended early is not a success"
    );
    assert!(
        stderr.contains("the robot ended the run at"),
        "sotc says so: {stderr}"
    );
    // The link's state timeout (1 s) bounds how long the controller waits for a dead robot.
    assert!(
        waited < Duration::from_secs(5),
        "sotc noticed the dead robot after {waited:?}"
    );
    // Nothing is lost: the log of every cycle run so far and both summaries are on disk, and
    // they say why the run ended.
    let log = std::fs::read_to_string(out.join("log.csv")).expect("the run's log");
    assert!(
        log.lines().count() > 150,
        "{} log lines",
        log.lines().count()
    );
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("summary.json")).expect("the run's summary"),
    )
    .expect("JSON");
    let reason = summary["stopped_by_backend"]
        .as_str()
        .unwrap_or_else(|| panic!("no `stopped_by_backend`: {summary:#}"));
    assert!(
        reason.contains("gone") || reason.contains("no state"),
        "the summary says the robot went away: {reason}"
    );
    let text = std::fs::read_to_string(out.join("summary.txt")).expect("the text summary");
    assert!(text.contains(reason), "{text}");
}

#[test]
fn datagrams_from_a_stranger_are_counted_by_the_robot_and_never_applied() {
    let dir = scratch("stranger");
    let bridge = Bridge::start(&dir, &[]);
    let out = dir.join("run");
    let mut controller = sotc("examples/sway.sot", bridge.port, &out, &["--duration", "2"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("sotc starts");
    bridge.wait_for("bridge: session started", RUN_TIMEOUT);
    // Another host's socket sends, mid-session, seeded garbage of every length and datagrams
    // that look like the protocol's (its magic and version, a command's kind) but belong to
    // no session of this robot.
    let stranger = UdpSocket::bind("127.0.0.1:0").expect("a socket");
    let target = format!("127.0.0.1:{}", bridge.port);
    let mut seed: u64 = 0x5eed;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let mut sent = 0u64;
    for k in 0..120 {
        let mut datagram: Vec<u8> = (0..(next() % 300) as usize).map(|_| next() as u8).collect();
        if k % 3 == 0 {
            let mut header = b"SOTB".to_vec();
            header.extend_from_slice(&1u16.to_le_bytes());
            header.push(3);
            header.push(0);
            header.extend_from_slice(&next().to_le_bytes());
            datagram.splice(0..0, header);
        }
        stranger.send_to(&datagram, &target).expect("sent");
        sent += 1;
        // A burst of ten per millisecond: in lockstep the 2 s piece may take well under 2 s
        // of wall time, and the robot reads no more once the session has ended.
        if k % 10 == 9 {
            std::thread::sleep(Duration::from_millis(1));
        }
    }
    let status = controller.wait().expect("sotc ends");
    let (plant, output) = bridge.finish();
    assert!(status.success(), "sotc failed; bridge:\n{output}");
    assert_eq!(plant["reason"], "clean_stop", "{plant:#}");
    assert_eq!(plant["fell"], false, "{plant:#}");
    let foreign = plant["rejected"]["foreign"].as_u64().unwrap_or(0);
    assert_eq!(
        foreign, sent,
        "every stranger's datagram is counted: {plant:#}"
    );
}

/// How far the controller's base estimate may be from MuJoCo's base over the walk (m). MuJoCo's
/// soft contact lets the soles creep and sink by millimetres, which leg odometry cannot see.
const MUJOCO_ESTIMATE_TOLERANCE: f64 = 0.02;

/// Per tick, the base position in a CSV log with columns `prefix` + `x`, `y`, `z` and the tick in
/// `tick` (or the time `t` over the period).
fn base_positions(path: &Path, prefix: &str) -> std::collections::BTreeMap<u64, [f64; 3]> {
    let text = std::fs::read_to_string(path).expect("a log");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name);
    let axes = ["x", "y", "z"].map(|a| col(&format!("{prefix}{a}")).expect("a base column"));
    let tick = col("tick");
    let t = col("t").expect("a time column");
    lines
        .map(|line| {
            let f: Vec<&str> = line.split(',').collect();
            let k = match tick {
                Some(c) => f[c].parse().expect("a tick"),
                None => (f[t].parse::<f64>().expect("a time") / PERIOD).round() as u64,
            };
            (k, axes.map(|c| f[c].parse().expect("a number")))
        })
        .collect()
}

#[test]
fn a_walk_on_mujoco_reporting_only_an_imu_is_estimated_and_performed() {
    let (plant, _, dir) = perform_in_mujoco_with(
        "examples/walk.sot",
        "models/humanoid30/humanoid30.urdf",
        &["--imu-only"],
        &[],
        "imu",
    );
    assert_eq!(plant["base_reported"], false, "{plant:#}");
    // The controller's estimate for the state of tick k, against MuJoCo's base at tick k (the
    // plant's row of tick k holds the state after k periods).
    let estimate = base_positions(&dir.join("run").join("log.csv"), "q:base_");
    let truth = base_positions(&dir.join("plant.csv"), "base_");
    let mut worst = [0.0f64; 3];
    let mut compared = 0;
    for (k, e) in &estimate {
        if let Some(t) = truth.get(k) {
            for a in 0..3 {
                worst[a] = worst[a].max((e[a] - t[a]).abs());
            }
            compared += 1;
        }
    }
    println!(
        "the base estimated from the IMU and the legs, against MuJoCo's: within {:.1}, {:.1}, {:.1} mm (x, y, z) over {compared} periods",
        worst[0] * 1e3,
        worst[1] * 1e3,
        worst[2] * 1e3
    );
    assert!(compared > 2500, "{compared} periods compared");
    assert!(
        worst.iter().all(|w| *w < MUJOCO_ESTIMATE_TOLERANCE),
        "the estimate strays from MuJoCo's base by {worst:?} m"
    );
}
