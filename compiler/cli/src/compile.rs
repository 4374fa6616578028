//! `sotc compile`: checks a piece against its robot and writes its schedule (pretty JSON,
//! deterministic, versioned; see `docs/schedule.md`).

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use sot_compiler::report::{render_human, HumanStyle};
use sot_schedule::{Schedule, MAX_CONTROL_PERIOD, MIN_CONTROL_PERIOD};

use super::load;

/// Arguments of `sotc compile`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The piece to compile.
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// Where to write the schedule (`-` for standard output); default: the piece's path with
    /// `.schedule.json` in place of `.sot`.
    #[arg(short, long, value_name = "OUT")]
    output: Option<PathBuf>,
    /// The control period in milliseconds, from 1 to 50.
    #[arg(long, default_value_t = 5.0, value_name = "MS")]
    period_ms: f64,
}

/// The default output path of a piece: `dir/name.schedule.json`.
fn default_output(piece: &Path) -> PathBuf {
    let stem = piece
        .file_stem()
        .map_or_else(|| "piece".into(), |s| s.to_string_lossy().into_owned());
    piece.with_file_name(format!("{stem}.schedule.json"))
}

/// Runs `sotc compile`: exit 0 when written (warnings allowed), 1 on errors in the input, 2 on
/// usage or IO errors.
pub fn run(args: Args) -> ExitCode {
    let period = args.period_ms / 1000.0;
    if !(MIN_CONTROL_PERIOD..=MAX_CONTROL_PERIOD).contains(&period) {
        eprintln!(
            "error: a control period of {} ms is out of range\n  help: give `--period-ms` from 1 to 50",
            args.period_ms
        );
        return ExitCode::from(2);
    }
    let to_stdout = args.output.as_deref() == Some(Path::new("-"));
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| default_output(&args.file));
    let schedule_dir = if to_stdout {
        std::env::current_dir().unwrap_or_default()
    } else {
        output
            .parent()
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
    };
    let schedule = match compile_file(&args.file, period, &schedule_dir) {
        Ok(schedule) => schedule,
        Err(status) => return ExitCode::from(status),
    };
    let text = schedule.to_json_string();
    if to_stdout {
        let _ = std::io::stdout().lock().write_all(text.as_bytes());
        return ExitCode::SUCCESS;
    }
    if let Err(error) = std::fs::write(&output, text) {
        eprintln!("error: cannot write `{}`: {error}", output.display());
        return ExitCode::from(2);
    }
    eprintln!("wrote {}", output.display());
    ExitCode::SUCCESS
}

/// Checks and compiles the piece at `file` into a schedule whose relative paths start at
/// `schedule_dir`, printing its diagnostics (warnings too) on standard error.
///
/// On failure, returns the exit status: 1 for errors in the input, 2 for IO errors.
pub fn compile_file(file: &Path, period: f64, schedule_dir: &Path) -> Result<Schedule, u8> {
    let color = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none();
    let style = HumanStyle { color, width: 100 };
    let source = match std::fs::read_to_string(file) {
        Ok(source) => source,
        Err(error) => {
            eprintln!("error: cannot read `{}`: {error}", file.display());
            return Err(2);
        }
    };
    let name = file.display().to_string();
    let checked = sot_compiler::check_source(&source);
    if checked.has_errors() {
        eprint!("{}", render_human(&checked.problems, &name, &source, style));
        return Err(1);
    }
    let loaded = match load::load(file, &checked, schedule_dir) {
        Ok(Some(loaded)) => loaded,
        Ok(None) => {
            eprintln!(
                "error: `{name}` declares no robot\n  help: add `robot rb = urdf \"path/to/robot.urdf\" {{ base: free_flyer }}`"
            );
            return Err(1);
        }
        Err(failure) => {
            eprint!("{}", failure.message);
            return Err(failure.status);
        }
    };
    let mut inputs = loaded.inputs();
    inputs.control_period = period;
    let compiled = sot_compiler::compile_checked(checked, inputs);
    if !compiled.problems.is_empty() {
        eprint!(
            "{}",
            render_human(&compiled.problems, &name, &source, style)
        );
    }
    let Some(schedule) = compiled.schedule else {
        return Err(1);
    };
    // Trajectories converted from motion capture go beside the schedule, which names them.
    for (path, bytes) in &compiled.generated {
        let target = schedule_dir.join(path);
        let written = target
            .parent()
            .map_or(Ok(()), std::fs::create_dir_all)
            .and_then(|()| std::fs::write(&target, bytes));
        if let Err(error) = written {
            eprintln!(
                "error: cannot write `{}`: {error}\n  help: the schedule needs this trajectory converted from motion capture; choose a writable output directory",
                target.display()
            );
            return Err(2);
        }
    }
    if let Err(error) = schedule.validate() {
        eprintln!(
            "error: the compiled schedule is invalid: {error}\n  note: this is a bug of sotc; please report it with the piece"
        );
        return Err(1);
    }
    Ok(schedule)
}
