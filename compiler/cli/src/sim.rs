//! `sotc sim`: runs the built-in physics simulator open loop, with zero torque or a recorded
//! torque trajectory, and writes the CSV log (one row per step).
//!
//! Exit status: 0 when the run completed (a fall is a result, not an error), 1 when the URDF,
//! the initial state or the torque file has errors, 2 on usage or IO errors. The log is flushed
//! as it goes, so what was written stays on disk when a run is interrupted.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use nalgebra::DVector;
use serde::Deserialize;
use sot_backend::{Backend, Command, FaultKind};
use sot_model::model::{Model, ModelError};
use sot_sim::{CsvLog, FallKind, Ground, SimError, SimOptions, Simulator, TorqueTable};

use crate::model::Base;

/// Arguments of `sotc sim`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The URDF file of the robot.
    urdf: PathBuf,
    /// How the root link is attached to the world.
    #[arg(long, value_enum, default_value = "fixed")]
    base: Base,
    /// Initial state as JSON `{"q": [...], "v": [...]}` in the model's order (`v` defaults to
    /// zero). Without it the robot starts at its neutral posture, a free base resting on the
    /// ground.
    #[arg(long, value_name = "STATE.json")]
    initial: Option<PathBuf>,
    /// `zero`, or a CSV file `t,<joint>,…` of torques replayed with a zero-order hold.
    #[arg(long, value_name = "zero|FILE.csv", default_value = "zero")]
    torques: String,
    /// Simulated time in seconds.
    #[arg(long, default_value_t = 1.0)]
    duration: f64,
    /// Integration step in seconds, at most 0.001.
    #[arg(long, default_value_t = 1e-3)]
    dt: f64,
    /// Coulomb friction coefficient of the ground.
    #[arg(long, default_value_t = 0.8)]
    mu: f64,
    /// Simulate without the ground plane (nothing to collide with).
    #[arg(long)]
    no_ground: bool,
    /// Where to write the CSV log (one row per step); no log without it.
    #[arg(long, value_name = "LOG.csv")]
    out: Option<PathBuf>,
}

/// Why the command failed, which decides the exit status.
enum Failure {
    /// The input (URDF, state or torques) has errors: exit 1.
    Input(miette::Report),
    /// A file could not be read or written, or a flag is wrong: exit 2.
    Usage(String),
}

/// The JSON form of `--initial`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct InitialState {
    q: Vec<f64>,
    #[serde(default)]
    v: Option<Vec<f64>>,
}

/// Runs `sotc sim`.
pub fn run(args: Args) -> ExitCode {
    match simulate(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(report)) => {
            eprintln!("{report:?}");
            ExitCode::from(1)
        }
        Err(Failure::Usage(message)) => {
            eprintln!("error: {message}");
            ExitCode::from(2)
        }
    }
}

fn simulate(args: &Args) -> Result<(), Failure> {
    if !(args.duration.is_finite() && args.duration > 0.0) {
        return Err(Failure::Usage(format!(
            "`--duration` is {}, expected a positive number of seconds",
            args.duration
        )));
    }
    let (model, _warnings) =
        Model::from_urdf_file(&args.urdf, args.base.into()).map_err(|e| match e {
            ModelError::Io { .. } => Failure::Usage(e.to_string()),
            other => Failure::Input(miette::Report::new(other)),
        })?;
    let options = options_for(&model, args);
    let mut sim = Simulator::new(model, options).map_err(|e| match e {
        SimError::BadOption { option, .. } => Failure::Usage(match option {
            "dt" => format!("`--dt`: {e}"),
            "ground.mu" => format!("`--mu`: {e}"),
            _ => e.to_string(),
        }),
        other => Failure::Input(miette::Report::new(other)),
    })?;
    if let Some(path) = &args.initial {
        let state = read_initial(path)?;
        let v = state.v.unwrap_or_else(|| vec![0.0; sim.info().nv]);
        sim.set_state(&DVector::from_vec(state.q), &DVector::from_vec(v))
            .map_err(|e| {
                Failure::Input(miette::Report::new(e).wrap_err(format!("in `{}`", path.display())))
            })?;
    }
    let mut torques = match args.torques.as_str() {
        "zero" => None,
        file => Some(read_torques(Path::new(file), &sim.info().actuated_joints)?),
    };
    let mut log = match &args.out {
        Some(path) => {
            let file = File::create(path)
                .map_err(|e| Failure::Usage(format!("cannot create `{}`: {e}", path.display())))?;
            let log = CsvLog::new(BufWriter::new(file), &sim).map_err(|e| write_error(path, e))?;
            Some((path, log))
        }
        None => None,
    };
    let mut command = Command::new(sim.info());
    let steps = (args.duration / args.dt).round() as u64;
    let started = Instant::now();
    for tick in 0..steps {
        if let Some(table) = torques.as_mut() {
            table.torques_at(sim.time(), command.tau.as_mut_slice());
        }
        command.tick = tick;
        sim.send_command(&command)
            .and_then(|()| sim.advance())
            .map_err(|e| Failure::Input(miette::Report::new(e)))?;
        if let Some((path, log)) = log.as_mut() {
            log.write_row(&sim).map_err(|e| write_error(path, e))?;
            if tick % 256 == 255 {
                log.flush().map_err(|e| write_error(path, e))?;
            }
        }
    }
    let wall = started.elapsed().as_secs_f64();
    if let Some((path, log)) = log {
        log.into_inner().map_err(|e| write_error(path, e))?;
    }
    print_summary(&sim, steps, wall, args);
    Ok(())
}

/// The options for `model`: the soles and the sensors its URDF describes
/// (`SimOptions::for_model`), with the command line's step and ground.
fn options_for(model: &Model, args: &Args) -> SimOptions {
    SimOptions {
        dt: args.dt,
        period: args.dt,
        ground: (!args.no_ground).then_some(Ground {
            mu: args.mu,
            ..Ground::default()
        }),
        ..SimOptions::for_model(model)
    }
}

fn read_initial(path: &Path) -> Result<InitialState, Failure> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::Usage(format!("cannot read `{}`: {e}", path.display())))?;
    serde_json::from_str(&text).map_err(|e| {
        Failure::Input(miette::miette!(
            help = "write an object {\"q\": [...], \"v\": [...]} in the order `sotc model info` reports",
            "`{}`: line {}, column {}: {e}",
            path.display(),
            e.line(),
            e.column()
        ))
    })
}

fn read_torques(path: &Path, joints: &[String]) -> Result<TorqueTable, Failure> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        Failure::Usage(format!(
            "cannot read `{}`: {e} (`--torques` takes `zero` or a CSV file)",
            path.display()
        ))
    })?;
    TorqueTable::parse(&text, joints).map_err(|e| {
        Failure::Input(miette::miette!(
            help = e.help.clone(),
            "`{}`: line {}, column {}: {}",
            path.display(),
            e.line,
            e.column,
            e.message
        ))
    })
}

fn write_error(path: &Path, e: std::io::Error) -> Failure {
    Failure::Usage(format!("cannot write `{}`: {e}", path.display()))
}

fn print_summary(sim: &Simulator, steps: u64, wall: f64, args: &Args) {
    let mut out = std::io::stdout().lock();
    let simulated = sim.time();
    let _ = writeln!(
        out,
        "simulated {simulated} s in {steps} steps of {} s, {:.3} s wall time, {:.1}x real time",
        args.dt,
        wall,
        simulated / wall.max(1e-12)
    );
    if sim.fall_events().is_empty() {
        let _ = writeln!(out, "no fall");
    }
    for event in sim.fall_events() {
        let what = match event.kind {
            FallKind::BaseLow { height } => {
                format!("base below {} m (at {height} m)", sim.base_height_min())
            }
            FallKind::BodyTouch { body } => format!("`{}` touches the ground", sim.body_name(body)),
            FallKind::FootSlip { foot, distance } => format!(
                "foot `{}` slipped {distance} m",
                sim.options().feet[foot].frame
            ),
        };
        let _ = writeln!(out, "fall at {} s: {what}", event.t);
    }
    let faults: Vec<String> = sim
        .faults()
        .nonzero()
        .filter(|(kind, _)| *kind != FaultKind::CommandLost)
        .map(|(kind, count)| format!("{} {count}", kind.name()))
        .collect();
    if !faults.is_empty() {
        let _ = writeln!(out, "faults: {}", faults.join(", "));
    }
    if let Some(path) = &args.out {
        let _ = writeln!(out, "log: {}", path.display());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scratch directory for one test.
    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("sotc-sim-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn pendulum() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../runtime/sim/tests/models/double_pendulum.urdf")
    }

    fn args(urdf: PathBuf) -> Args {
        Args {
            urdf,
            base: Base::Fixed,
            initial: None,
            torques: "zero".into(),
            duration: 0.01,
            dt: 1e-3,
            mu: 0.8,
            no_ground: false,
            out: None,
        }
    }

    /// The exit status and the rendered message of a failure.
    fn failure(result: Result<(), Failure>) -> (u8, String) {
        match result {
            Ok(()) => panic!("expected a failure"),
            Err(Failure::Input(report)) => (1, format!("{report:?}")),
            Err(Failure::Usage(message)) => (2, message),
        }
    }

    #[test]
    fn a_run_writes_a_log_with_named_columns_and_one_row_per_step() {
        let dir = scratch("log");
        let torques = dir.join("torques.csv");
        std::fs::write(&torques, "t,elbow\n0,1.5\n").unwrap();
        let initial = dir.join("initial.json");
        std::fs::write(&initial, r#"{"q": [0.2, -0.1]}"#).unwrap();
        let out = dir.join("log.csv");
        let a = Args {
            initial: Some(initial),
            torques: torques.display().to_string(),
            out: Some(out.clone()),
            ..args(pendulum())
        };
        simulate(&a).unwrap_or_else(|_| panic!("the run succeeds"));
        let log = std::fs::read_to_string(&out).unwrap();
        let mut lines = log.lines();
        assert_eq!(
            lines.next().unwrap(),
            "t,q:shoulder,q:elbow,v:shoulder,v:elbow,fall"
        );
        let rows: Vec<&str> = lines.collect();
        assert_eq!(rows.len(), 10);
        let first: Vec<f64> = rows[0]
            .split(',')
            .take(5)
            .map(|x| x.parse().unwrap())
            .collect();
        assert_eq!(first[0], 0.001);
        assert!((first[1] - 0.2).abs() < 1e-3 && (first[2] + 0.1).abs() < 1e-3);
        assert!(first[4] > 0.0, "the elbow torque accelerates the elbow");
    }

    #[test]
    fn a_box_falls_through_without_ground_and_lands_with_it() {
        let urdf = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../runtime/sim/tests/models/box.urdf");
        let dir = scratch("ground");
        let run = |no_ground: bool| {
            let out = dir.join(format!("{no_ground}.csv"));
            let initial = dir.join("initial.json");
            std::fs::write(&initial, r#"{"q": [0, 0, 0.5, 0, 0, 0, 1]}"#).unwrap();
            let a = Args {
                base: Base::FreeFlyer,
                initial: Some(initial),
                duration: 1.0,
                no_ground,
                out: Some(out.clone()),
                ..args(urdf.clone())
            };
            simulate(&a).unwrap_or_else(|_| panic!("the run succeeds"));
            let log = std::fs::read_to_string(out).unwrap();
            let last = log.lines().last().unwrap().to_string();
            let z: f64 = last.split(',').nth(3).unwrap().parse().unwrap();
            (log.lines().next().unwrap().to_string(), z)
        };
        let (header, z) = run(false);
        assert!(
            header.contains("q:base_z") && header.contains("f:box:z"),
            "{header}"
        );
        assert!((z - 0.1).abs() < 1e-3, "rests on its face: z = {z}");
        let (header, z) = run(true);
        assert!(
            !header.contains("f:box"),
            "no candidates without ground: {header}"
        );
        assert!(z < 0.5 - 4.0, "falls freely: z = {z}");
    }

    #[test]
    fn bad_files_and_flags_get_clear_errors() {
        let dir = scratch("errors");
        let missing = dir.join("missing.urdf");
        let (code, message) = failure(simulate(&args(missing)));
        assert_eq!(code, 2, "{message}");
        assert!(message.contains("missing.urdf"), "{message}");

        let (code, message) = failure(simulate(&Args {
            dt: 0.01,
            ..args(pendulum())
        }));
        assert_eq!(code, 2);
        assert!(
            message.contains("`--dt`") && message.contains("0.001"),
            "{message}"
        );

        let (code, message) = failure(simulate(&Args {
            duration: -1.0,
            ..args(pendulum())
        }));
        assert_eq!(code, 2);
        assert!(message.contains("`--duration`"), "{message}");

        let json = dir.join("bad.json");
        std::fs::write(&json, "{\"q\": [0.1,\n oops]}").unwrap();
        let (code, message) = failure(simulate(&Args {
            initial: Some(json.clone()),
            ..args(pendulum())
        }));
        assert_eq!(code, 1);
        assert!(
            message.contains("bad.json") && message.contains("line 2"),
            "{message}"
        );

        std::fs::write(&json, r#"{"q": [0.1, 0.2, 0.3]}"#).unwrap();
        let (code, message) = failure(simulate(&Args {
            initial: Some(json),
            ..args(pendulum())
        }));
        assert_eq!(code, 1);
        assert!(
            message.contains("3 entries") && message.contains("needs 2"),
            "{message}"
        );

        let csv = dir.join("bad.csv");
        std::fs::write(&csv, "t,elbw\n0,1\n").unwrap();
        let (code, message) = failure(simulate(&Args {
            torques: csv.display().to_string(),
            ..args(pendulum())
        }));
        assert_eq!(code, 1);
        assert!(
            message.contains("bad.csv") && message.contains("line 1, column 2"),
            "{message}"
        );
        assert!(message.contains("`elbow`"), "did you mean: {message}");

        let (code, message) = failure(simulate(&Args {
            torques: "zer0".into(),
            ..args(pendulum())
        }));
        assert_eq!(code, 2);
        assert!(message.contains("`zero` or a CSV file"), "{message}");

        let (code, message) = failure(simulate(&Args {
            out: Some(dir.join("no/such/dir/log.csv")),
            ..args(pendulum())
        }));
        assert_eq!(code, 2);
        assert!(message.contains("cannot create"), "{message}");
    }
}
