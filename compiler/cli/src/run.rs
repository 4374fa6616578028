//! `sotc run`: executes a compiled schedule with the OSID controller on a backend (the built-in
//! simulator, or a robot bridge over UDP: `--backend udp://HOST:PORT`, `docs/bridge.md`) and
//! writes the log, the summary JSON and the human summary.
//!
//! Exit status: 0 when the run completed (a fall is a result, not an error, unless `--check`
//! asks), 1 when the schedule, the robot model or the trajectories have errors or the
//! controller cannot execute the schedule, 2 on usage or IO errors, 3 when `--check` finds a
//! failed check ([`CHECK_FAILED`]: the robot fell, a task exceeded its tolerance, or the ZMP
//! margin fell below `--min-zmp-margin`), 130 when Ctrl-C (SIGINT) or SIGTERM stopped the run
//! (the log so far and both summaries are written). A second Ctrl-C exits at once with 130.
//! The log and the summaries are written whatever the verdict.

use std::fs::File;
use std::io::Write;
use std::net::{SocketAddr, ToSocketAddrs};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use miette::{GraphicalReportHandler, GraphicalTheme, NamedSource, Report};
use sot_backend::CommandMode;
use sot_control::controller::ControllerOptions;
use sot_control::run::{CheckOptions, RunOptions, RunSummary};
use sot_control::Session;
use sot_model::model::Model;
use sot_schedule::sampled::Trajectories;
use sot_schedule::{Schedule, DEFAULT_CONTROL_PERIOD};

use super::progress::Progress;
use super::row_writer::RowWriter;

/// The exit status of a run stopped by a signal: 128 + SIGINT, as shells report it.
pub const INTERRUPTED: u8 = 130;

/// The exit status of `sotc run --check` when a check failed: distinct from the input errors
/// (1) and usage errors (2), so a script tells "the piece regressed" from "it did not run".
pub const CHECK_FAILED: u8 = 3;

/// The exit status of a run that the robot ended before the piece's end: the link went silent,
/// the bridge is gone or the robot stopped itself. The log so far and both summaries are
/// written, and `stopped_by_backend` says why; a script tells it from a run that completed.
pub const STOPPED_BY_BACKEND: u8 = 4;

/// Parses a length such as `1cm`, `1 cm`, `10mm` or `0.01m` into metres.
fn parse_length(text: &str) -> Result<f64, String> {
    let text = text.trim();
    let split = text
        .find(|c: char| c.is_ascii_alphabetic())
        .unwrap_or(text.len());
    let (number, unit) = text.split_at(split);
    let scale = match unit.trim() {
        "m" => 1.0,
        "cm" => 1e-2,
        "mm" => 1e-3,
        "" => {
            return Err(format!(
                "`{text}` has no unit; write a length such as `1cm` or `10mm`"
            ))
        }
        other => {
            return Err(format!(
                "unknown length unit `{other}`; use `m`, `cm` or `mm`, e.g. `1cm`"
            ))
        }
    };
    match number.trim().parse::<f64>() {
        Ok(value) if value.is_finite() => Ok(value * scale),
        _ => Err(format!(
            "`{text}` is not a length; write a number and a unit such as `1cm` or `10mm`"
        )),
    }
}

/// The backend that executes the schedule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BackendKind {
    /// The built-in physics simulator (`sim`).
    Sim,
    /// A robot bridge speaking the protocol of `docs/bridge.md` (`udp://HOST:PORT`).
    Udp(SocketAddr),
}

/// Parses `--backend`: `sim` or `udp://HOST:PORT`.
fn parse_backend(text: &str) -> Result<BackendKind, String> {
    if text == "sim" {
        return Ok(BackendKind::Sim);
    }
    let Some(addr) = text.strip_prefix("udp://") else {
        return Err(format!(
            "unknown backend `{text}`; use `sim` or `udp://HOST:PORT` (a robot bridge)"
        ));
    };
    addr.to_socket_addrs()
        .ok()
        .and_then(|mut addrs| addrs.next())
        .ok_or_else(|| format!("`{addr}` is not a HOST:PORT address, e.g. `udp://127.0.0.1:9000`"))
        .map(BackendKind::Udp)
}

/// How the joints are commanded.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum Mode {
    /// Joint torques.
    Torque,
    /// Joint position and velocity references, from integrating q̈ over one period, with the
    /// torques as feedforward and the gains of `--servo-bandwidth`.
    Position,
    /// Position on the joints of `--servo-joints`, torques on the others.
    Mixed,
}

/// The log files written besides `log.csv`.
#[derive(Debug, Clone, Copy, PartialEq, clap::ValueEnum)]
pub enum LogFormat {
    /// `log.csv` only.
    Csv,
    /// `log.csv` and `log.mcap`, for Foxglove and Rerun (topics in docs/logs.md).
    Mcap,
}

/// Arguments of `sotc run`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The piece (`.sot`, compiled first) or its compiled schedule (`sotc compile` output).
    #[arg(value_name = "PIECE_OR_SCHEDULE")]
    schedule: PathBuf,
    /// The backend: `sim` (the built-in simulator) or `udp://HOST:PORT` (a robot bridge).
    #[arg(long, value_parser = parse_backend, default_value = "sim")]
    backend: BackendKind,
    /// With `udp://`: a file holding the bridge's pre-shared key in hex (required off loopback).
    #[arg(long, value_name = "FILE")]
    key_file: Option<PathBuf>,
    /// The directory for `log.csv`, `summary.json`, `summary.txt` and `schedule.json`.
    #[arg(long, value_name = "DIR", default_value = "run")]
    out: PathBuf,
    /// Simulated time in seconds (default: the schedule's horizon).
    #[arg(long, value_name = "T")]
    duration: Option<f64>,
    /// Pace the loop to the wall clock and count deadline misses.
    #[arg(long)]
    realtime: bool,
    /// How the joints are commanded.
    #[arg(long, value_enum, default_value = "torque")]
    mode: Mode,
    /// With `--mode position` or `mixed` on `udp://`: the servo's bandwidth per joint, in Hz
    /// (kp = M_ii ω², kd = 2 M_ii ω). The built-in simulator's servo keeps its own gains.
    #[arg(long, value_name = "HZ", default_value_t = sot_control::run::DEFAULT_SERVO_BANDWIDTH)]
    servo_bandwidth: f64,
    /// With `--mode mixed`: the servoed joints, comma-separated names where `*` matches any
    /// text (`'*_arm_*,head_*'`); the other joints take torques.
    #[arg(long, value_name = "JOINTS", value_delimiter = ',')]
    servo_joints: Vec<String>,
    /// Also write `report.html`, the self-contained HTML report (as `sotc report OUT`).
    #[arg(long)]
    report: bool,
    /// The log's formats: `mcap` writes `log.mcap` besides `log.csv`.
    #[arg(long, value_enum, default_value = "csv")]
    log: LogFormat,
    /// Judge the run and exit with status 3 if a check fails: the robot fell, a task exceeded
    /// the `tolerance:` its piece states, or the ZMP margin fell below `--min-zmp-margin`. The
    /// verdict lists each check by name and is written to `verdict.json`; the log and the
    /// summaries are written whatever the verdict.
    #[arg(long)]
    check: bool,
    /// With `--check`: the smallest ZMP margin to the support polygon allowed, a length such as
    /// `1cm` or `10mm`.
    #[arg(long, value_name = "LENGTH", value_parser = parse_length, requires = "check")]
    min_zmp_margin: Option<f64>,
}

/// A failure with its exit status and rendered report.
#[derive(Debug)]
pub struct Failure {
    /// 1 for errors in the input, 2 for usage or IO errors.
    pub status: u8,
    /// The report, rendered without colour.
    pub message: String,
}

/// Runs `sotc run`.
pub fn run(args: Args) -> ExitCode {
    let stop = Arc::new(AtomicBool::new(false));
    if let Err(error) = stop_on_signals(&stop) {
        eprintln!("warning: Ctrl-C will not stop the run cleanly: {error}");
    }
    match execute(&args, &stop) {
        Ok(summary) => {
            print!("{summary}");
            let verdict = args.check.then(|| {
                sot_control::run::verdict(
                    &summary,
                    &CheckOptions {
                        min_zmp_margin: args.min_zmp_margin,
                    },
                )
            });
            if let Some(verdict) = &verdict {
                print!("{verdict}");
                let path = args.out.join("verdict.json");
                let json = serde_json::to_string_pretty(verdict).expect("the verdict serialises");
                if let Err(error) = std::fs::write(&path, json + "\n") {
                    let failure =
                        io_failure("write", &path, error, "choose a writable `--out` directory");
                    eprint!("{}", failure.message);
                    return ExitCode::from(failure.status);
                }
            }
            println!("wrote {}", args.out.display());
            if summary.interrupted {
                eprintln!(
                    "interrupted at {:.3} s; the log holds the {} cycles run so far",
                    summary.duration, summary.cycles
                );
                ExitCode::from(INTERRUPTED)
            } else if let Some(reason) = &summary.stopped_by_backend {
                eprintln!(
                    "the robot ended the run at {:.3} s ({reason}); the log holds the {} cycles run so far",
                    summary.duration, summary.cycles
                );
                ExitCode::from(STOPPED_BY_BACKEND)
            } else if verdict.is_some_and(|v| !v.passed) {
                ExitCode::from(CHECK_FAILED)
            } else {
                ExitCode::SUCCESS
            }
        }
        Err(failure) => {
            eprint!("{}", failure.message);
            ExitCode::from(failure.status)
        }
    }
}

/// Makes SIGINT (Ctrl-C) and SIGTERM set `stop`, which the run loop reads every cycle; a second
/// signal, once `stop` is set, exits at once with [`INTERRUPTED`].
fn stop_on_signals(stop: &Arc<AtomicBool>) -> std::io::Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    for signal in [SIGINT, SIGTERM] {
        // Registered first, so it sees the flag as it was before this signal set it.
        signal_hook::flag::register_conditional_shutdown(
            signal,
            i32::from(INTERRUPTED),
            Arc::clone(stop),
        )?;
        signal_hook::flag::register(signal, Arc::clone(stop))?;
    }
    Ok(())
}

fn fail(status: u8, report: Report) -> Failure {
    Failure {
        status,
        message: render(report),
    }
}

/// Renders a report without colour, 80 columns wide.
pub(crate) fn render(report: Report) -> String {
    let mut message = String::new();
    let handler =
        GraphicalReportHandler::new_themed(GraphicalTheme::unicode_nocolor()).with_width(80);
    if handler
        .render_report(&mut message, report.as_ref())
        .is_err()
    {
        message = format!("{report}\n");
    }
    message
}

fn io_failure(what: &str, path: &Path, error: std::io::Error, help: &str) -> Failure {
    fail(
        2,
        Report::msg(format!(
            "cannot {what} `{}`: {error}\n  help: {help}",
            path.display()
        )),
    )
}

/// Reads and validates a compiled schedule file.
fn load_schedule(path: &Path) -> Result<Schedule, Failure> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| {
        io_failure(
            "read schedule",
            path,
            e,
            "check the path, or compile the piece with `sotc compile`",
        )
    })?;
    Schedule::from_json_str(&text).map_err(|e| {
        fail(
            1,
            Report::new(e).with_source_code(NamedSource::new(name, text.clone())),
        )
    })
}

/// Writes the schedule as run to `out/schedule.json`, with `robot.urdf` relative to `out` (or
/// absolute when no relative path exists), so `sotc report` finds the robot and the phases.
fn write_run_schedule(schedule: &Schedule, urdf_path: &Path, out: &Path) -> Result<(), Failure> {
    let mut copy = schedule.clone();
    let urdf = urdf_path
        .canonicalize()
        .unwrap_or_else(|_| urdf_path.to_path_buf());
    let relative = out
        .canonicalize()
        .ok()
        .and_then(|out| relative_path(&out, &urdf));
    copy.robot.urdf = relative
        .unwrap_or(urdf)
        .to_string_lossy()
        .replace(std::path::MAIN_SEPARATOR, "/");
    let path = out.join("schedule.json");
    std::fs::write(&path, copy.to_json_string())
        .map_err(|e| io_failure("write", &path, e, "choose a writable `--out` directory"))
}

/// The path of `target` relative to the directory `from`, both absolute; `None` across roots.
fn relative_path(from: &Path, target: &Path) -> Option<PathBuf> {
    use std::path::Component;
    let from: Vec<Component> = from.components().collect();
    let to: Vec<Component> = target.components().collect();
    if from.first() != to.first() {
        return None;
    }
    let common = from.iter().zip(&to).take_while(|(a, b)| a == b).count();
    let mut path = PathBuf::new();
    for _ in common..from.len() {
        path.push("..");
    }
    for part in &to[common..] {
        path.push(part.as_os_str());
    }
    Some(path)
}

/// Writes `out/log.mcap` from the run directory `out` (from `log.csv` as written so far, and
/// without the summary's events when `summary` is false: the run ended in an error).
fn write_mcap(out: &Path, summary: bool) -> Result<(), Failure> {
    let run_dir = if summary {
        sot_report::load(out)
    } else {
        sot_report::load_without_summary(out)
    }
    .map_err(|e| fail(1, Report::new(e)))?;
    sot_report::mcap_log::write_file(&run_dir, &out.join("log.mcap"))
        .map_err(|e| fail(2, Report::new(e)))?;
    Ok(())
}

/// Loads the schedule (compiling it first when given a `.sot` piece) and its robot, runs it,
/// and writes the three output files. The run stops early, writing all three, when `stop` is
/// set.
pub fn execute(args: &Args, stop: &AtomicBool) -> Result<RunSummary, Failure> {
    if let Some(duration) = args.duration {
        if !(duration.is_finite() && duration > 0.0) {
            return Err(fail(
                2,
                Report::msg(format!(
                    "`--duration` must be a positive number of seconds, not `{duration}`"
                )),
            ));
        }
    }
    let path = &args.schedule;
    let dir = path.parent().unwrap_or(Path::new("."));
    let schedule = if path.extension().is_some_and(|ext| ext == "sot") {
        // A piece is compiled first, with the schedule's relative paths starting at its folder.
        super::compile::compile_file(path, DEFAULT_CONTROL_PERIOD, dir).map_err(|status| {
            Failure {
                status,
                message: String::new(),
            }
        })?
    } else {
        load_schedule(path)?
    };
    let urdf_path = dir.join(&schedule.robot.urdf);
    let urdf = std::fs::read(&urdf_path).map_err(|e| {
        io_failure(
            "read the robot",
            &urdf_path,
            e,
            "the schedule's `robot.urdf` is relative to the schedule; recompile the piece",
        )
    })?;
    let (model, _warnings) = Model::from_urdf_file(&urdf_path, schedule.robot.base)
        .map_err(|e| fail(1, Report::new(e)))?;
    let servo = servo_request(args, &model)?;
    let trajectories = Trajectories::load(&schedule, dir).map_err(|e| fail(1, Report::new(e)))?;
    let mut session = Session::new(
        schedule,
        &urdf,
        model,
        trajectories,
        ControllerOptions::default(),
    )
    .map_err(|e| fail(1, Report::new(e)))?;
    let duration = args.duration.unwrap_or(session.schedule().horizon);
    let cycles = (duration / session.schedule().control_period).round() as u64;
    let mut backend = match args.backend {
        BackendKind::Sim => Backend::Sim(Box::new(
            session.simulator().map_err(|e| fail(1, Report::new(e)))?,
        )),
        BackendKind::Udp(addr) => Backend::Udp(Box::new(connect(
            &session,
            addr,
            args.key_file.as_deref(),
            cycles,
            command_mode(args.mode),
        )?)),
    };

    std::fs::create_dir_all(&args.out).map_err(|e| {
        io_failure(
            "create the output directory",
            &args.out,
            e,
            "choose a writable `--out` directory",
        )
    })?;
    write_run_schedule(session.schedule(), &urdf_path, &args.out)?;
    let log_path = args.out.join("log.csv");
    let file = File::create(&log_path).map_err(|e| {
        io_failure(
            "create",
            &log_path,
            e,
            "choose a writable `--out` directory",
        )
    })?;
    let mut log = RowWriter::new(file);
    let options = RunOptions {
        duration: args.duration,
        realtime: args.realtime,
        mode: command_mode(args.mode),
        stop_on_fall: true,
        servo,
    };
    let mut progress = Progress::new(cycles);
    let mut completed = 0;
    let mut observe = || {
        completed += 1;
        progress.cycle(completed);
    };
    let (summary, link) = match &mut backend {
        Backend::Sim(sim) => (
            session.run(sim.as_mut(), options, Some(&mut log), stop, |_| observe()),
            None,
        ),
        Backend::Udp(udp) => {
            let summary = session.run(udp.as_mut(), options, Some(&mut log), stop, |_| observe());
            // The end of the piece, Ctrl-C or an error: the robot is asked for a clean stop.
            let link = udp.stop(std::time::Duration::from_secs(5));
            (summary, Some(link))
        }
    };
    progress.finish();
    if let Some(link) = &link {
        for line in link.lines() {
            eprintln!("{line}");
        }
    }
    drop(log);
    let summary = match summary {
        Ok(summary) => summary,
        Err(error) => {
            // A backend error: the cycles run so far are in `log.csv`, and in `log.mcap` too.
            let mut failure = fail(2, Report::new(error));
            if args.log == LogFormat::Mcap {
                if let Err(mcap) = write_mcap(&args.out, false) {
                    failure.message.push_str(&mcap.message);
                }
            }
            return Err(failure);
        }
    };
    let json_path = args.out.join("summary.json");
    let mut value = serde_json::to_value(&summary).expect("the summary serialises");
    if let (Some(link), Some(map)) = (&link, value.as_object_mut()) {
        map.insert(
            "link".into(),
            serde_json::to_value(link).expect("the link report serialises"),
        );
    }
    let json = serde_json::to_string_pretty(&value).expect("the summary serialises");
    std::fs::write(&json_path, json + "\n").map_err(|e| {
        io_failure(
            "write",
            &json_path,
            e,
            "choose a writable `--out` directory",
        )
    })?;
    let text_path = args.out.join("summary.txt");
    let mut text = File::create(&text_path).map_err(|e| {
        io_failure(
            "create",
            &text_path,
            e,
            "choose a writable `--out` directory",
        )
    })?;
    let link_lines = link.map(|l| l.lines()).unwrap_or_default();
    let link_text: String = link_lines.iter().map(|l| format!("{l}\n")).collect();
    write!(text, "{summary}{link_text}").map_err(|e| {
        io_failure(
            "write",
            &text_path,
            e,
            "choose a writable `--out` directory",
        )
    })?;
    if args.log == LogFormat::Mcap {
        write_mcap(&args.out, true)?;
    }
    if args.report {
        let output = args.out.join("report.html");
        super::report::write(&args.out, &output)
            .map_err(|(status, message)| Failure { status, message })?;
    }
    Ok(summary)
}

/// The backend's command mode of `--mode`.
fn command_mode(mode: Mode) -> CommandMode {
    match mode {
        Mode::Torque => CommandMode::Torque,
        Mode::Position => CommandMode::PositionVelocity,
        Mode::Mixed => CommandMode::Mixed,
    }
}

/// Whether `name` matches `pattern`, where `*` matches any text.
fn glob_matches(pattern: &str, name: &str) -> bool {
    let mut parts = pattern.split('*');
    let first = parts.next().unwrap_or("");
    let Some(mut rest) = name.strip_prefix(first) else {
        return false;
    };
    let parts: Vec<&str> = parts.collect();
    let Some((last, middle)) = parts.split_last() else {
        return rest.is_empty();
    };
    for part in middle {
        match rest.find(part) {
            Some(at) => rest = &rest[at + part.len()..],
            None => return false,
        }
    }
    rest.len() >= last.len() && rest.ends_with(last)
}

/// The servo of `--servo-bandwidth` and `--servo-joints`, checked against the robot's joints.
fn servo_request(args: &Args, model: &Model) -> Result<sot_control::run::ServoRequest, Failure> {
    let usage = |message: String| fail(2, Report::msg(message));
    if !(args.servo_bandwidth.is_finite() && args.servo_bandwidth > 0.0) {
        return Err(usage(format!(
            "`--servo-bandwidth {}` is not a bandwidth\n  help: give a frequency in Hz above 0, e.g. `--servo-bandwidth 10`",
            args.servo_bandwidth
        )));
    }
    let actuated: Vec<&str> = model
        .joints()
        .iter()
        .filter(|j| j.nv == 1)
        .map(|j| j.name.as_str())
        .collect();
    let mut joints = Vec::new();
    for pattern in &args.servo_joints {
        let pattern = pattern.trim();
        let matched: Vec<&str> = actuated
            .iter()
            .copied()
            .filter(|name| glob_matches(pattern, name))
            .collect();
        if matched.is_empty() {
            let hint = sot_suggest::did_you_mean(pattern, actuated.iter().copied())
                .map(|near| format!("did you mean `{near}`? "))
                .unwrap_or_default();
            return Err(usage(format!(
                "`--servo-joints {pattern}` matches none of the robot's {} actuated joints\n  help: {hint}give joint names of the URDF, with `*` for any text (`sotc model info URDF` lists them)",
                actuated.len()
            )));
        }
        for name in matched {
            if !joints.iter().any(|j| j == name) {
                joints.push(name.to_string());
            }
        }
    }
    match args.mode {
        Mode::Mixed if joints.is_empty() => Err(usage(
            "`--mode mixed` needs `--servo-joints`: which joints are servoed\n  help: e.g. `--servo-joints '*_arm_*'` (the others take torques)".to_string(),
        )),
        Mode::Torque | Mode::Position if !joints.is_empty() => Err(usage(format!(
            "`--servo-joints` chooses joints for `--mode mixed`, and the mode is `{}`\n  help: add `--mode mixed`, or drop `--servo-joints`",
            if matches!(args.mode, Mode::Torque) { "torque" } else { "position" }
        ))),
        _ => Ok(sot_control::run::ServoRequest {
            bandwidth: args.servo_bandwidth,
            joints,
        }),
    }
}

/// The backend of a run, owned by `execute`.
enum Backend {
    Sim(Box<sot_sim::Simulator>),
    Udp(Box<sot_udp::UdpBackend>),
}

/// Opens the session with the robot bridge at `addr`: the handshake against the schedule's
/// robot, its URDF hash and control period, from the schedule's start posture.
fn connect(
    session: &Session,
    addr: SocketAddr,
    key_file: Option<&Path>,
    cycles: u64,
    mode: CommandMode,
) -> Result<sot_udp::UdpBackend, Failure> {
    let mut options = sot_udp::UdpOptions::new(addr, cycles as usize);
    options.mode = mode;
    match key_file {
        Some(path) => {
            let text = std::fs::read_to_string(path).map_err(|e| {
                io_failure(
                    "read the key file",
                    path,
                    e,
                    "give the file that holds the bridge's key in hex",
                )
            })?;
            options.key = sot_bridge::Key::from_hex(&text).ok_or_else(|| {
                fail(
                    2,
                    Report::msg(format!(
                        "the key file `{}` does not hold at least 16 bytes in hex\n  help: write 32 random bytes as 64 hex digits",
                        path.display()
                    )),
                )
            })?;
        }
        None if !addr.ip().is_loopback() => {
            return Err(fail(
                2,
                Report::msg(format!(
                    "`udp://{addr}` is not a loopback address and no key is given\n  help: pass `--key-file FILE` with the bridge's pre-shared key"
                )),
            ));
        }
        None => {}
    }
    let (q_start, _) = session.start_state().map_err(|e| fail(1, Report::new(e)))?;
    let schedule = session.schedule();
    sot_udp::UdpBackend::connect(
        session.model(),
        &schedule.robot.sha256,
        schedule.control_period,
        &q_start,
        &options,
    )
    .map_err(|e| fail(1, Report::new(e)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn execute_now(args: &Args) -> Result<RunSummary, Failure> {
        execute(args, &AtomicBool::new(false))
    }

    fn args(schedule: &str) -> Args {
        Args {
            schedule: Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../..")
                .join(schedule),
            backend: BackendKind::Sim,
            key_file: None,
            out: std::env::temp_dir().join("sotc_run_test"),
            duration: Some(0.1),
            realtime: false,
            mode: Mode::Torque,
            servo_bandwidth: sot_control::run::DEFAULT_SERVO_BANDWIDTH,
            servo_joints: Vec::new(),
            report: false,
            log: LogFormat::Csv,
            check: false,
            min_zmp_margin: None,
        }
    }

    #[test]
    fn a_servo_joint_pattern_matches_with_stars() {
        assert!(glob_matches("l_elbow", "l_elbow"));
        assert!(!glob_matches("l_elbow", "l_elbow_x"));
        assert!(glob_matches("*_arm_*", "l_arm_shoulder"));
        assert!(glob_matches("head_*", "head_pan"));
        assert!(!glob_matches("head_*", "l_head_pan"));
        assert!(glob_matches("*", "anything"));
        assert!(glob_matches("l_*_pitch", "l_hip_pitch"));
        assert!(!glob_matches("l_*_pitch", "l_hip_roll"));
        assert!(!glob_matches("a*a", "a"));
    }

    #[test]
    fn a_length_takes_metres_centimetres_or_millimetres() {
        assert_eq!(parse_length("1cm"), Ok(0.01));
        assert_eq!(parse_length("1 cm"), Ok(0.01));
        assert_eq!(parse_length("10mm"), Ok(0.01));
        assert_eq!(parse_length("0.5m"), Ok(0.5));
        assert!(parse_length("1").is_err());
        assert!(parse_length("cm").is_err());
        assert!(parse_length("1 in").is_err());
    }

    #[test]
    fn a_missing_schedule_is_an_io_error_with_status_2() {
        let failure = execute_now(&args("tests/schedule/no_such.schedule.json")).unwrap_err();
        assert_eq!(failure.status, 2);
        assert!(
            failure.message.contains("cannot read schedule"),
            "{}",
            failure.message
        );
    }

    #[test]
    fn a_short_stand_run_writes_the_log_and_both_summaries() {
        let mut run = args("runtime/control/tests/scenario_support/stand.schedule.json");
        run.out = std::env::temp_dir().join("sotc_run_test_stand");
        let summary = execute_now(&run).expect("the stand schedule runs");
        assert!(!summary.fell);
        assert_eq!(summary.cycles, 20);
        let log = std::fs::read_to_string(run.out.join("log.csv")).unwrap();
        assert!(log.starts_with("t,q:base_x,"), "{}", &log[..80]);
        assert_eq!(log.lines().count(), 21, "a header and one row per cycle");
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(run.out.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(json["fell"], serde_json::Value::Bool(false));
        let text = std::fs::read_to_string(run.out.join("summary.txt")).unwrap();
        assert!(text.contains("no fall"), "{text}");
        let copy = std::fs::read_to_string(run.out.join("schedule.json")).unwrap();
        let copy = Schedule::from_json_str(&copy).expect("the run's schedule loads");
        let urdf = run.out.join(&copy.robot.urdf);
        assert!(
            urdf.is_file(),
            "`robot.urdf` resolves from the run directory: {urdf:?}"
        );
    }

    #[test]
    fn a_non_positive_duration_is_a_usage_error_with_status_2() {
        let mut run = args("runtime/control/tests/scenario_support/stand.schedule.json");
        run.duration = Some(-1.0);
        let failure = execute_now(&run).unwrap_err();
        assert_eq!(failure.status, 2);
        assert!(
            failure.message.contains("--duration"),
            "{}",
            failure.message
        );
    }

    #[test]
    fn a_piece_is_compiled_then_run() {
        let urdf = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../models/humanoid30/humanoid30.urdf")
            .canonicalize()
            .expect("the humanoid model exists");
        let dir = std::env::temp_dir().join("sotc_run_test_piece");
        std::fs::create_dir_all(&dir).unwrap();
        let piece = dir.join("stand.sot");
        let source = STAND_PIECE.replace("URDF", &urdf.display().to_string());
        std::fs::write(&piece, source).unwrap();
        let mut run = args("unused");
        run.schedule = piece;
        run.out = dir.join("out");
        let summary = execute_now(&run).expect("the piece compiles and runs");
        assert!(!summary.fell);
        assert_eq!(summary.cycles, 20, "0.1 s at the default 5 ms period");
        assert!(run.out.join("log.csv").is_file());
    }

    #[test]
    fn a_piece_with_errors_fails_with_status_1() {
        let dir = std::env::temp_dir().join("sotc_run_test_bad_piece");
        std::fs::create_dir_all(&dir).unwrap();
        let piece = dir.join("bad.sot");
        std::fs::write(&piece, "task com = com(axes: xyz) { kp: -1 }\n").unwrap();
        let mut run = args("unused");
        run.schedule = piece;
        run.out = dir.join("out");
        assert_eq!(execute_now(&run).unwrap_err().status, 1);
        assert!(!run.out.exists(), "nothing is run, so nothing is written");
    }

    /// Standing in double support, with `URDF` in place of the model's path.
    const STAND_PIECE: &str = r#"robot rb = urdf "URDF" { base: free_flyer }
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
    at 2 s: end
}
"#;
}
