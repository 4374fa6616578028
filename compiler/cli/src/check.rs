//! `sotc check`: parses and checks pieces, against their robot when they have no error
//! without it, and prints their diagnostics.

use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use sot_compiler::report::{render_human, render_json, HumanStyle};

/// Output formats of the diagnostics.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// miette's graphical report, coloured on a terminal unless `NO_COLOR` is set.
    Human,
    /// One JSON document with every diagnostic, for editors.
    Json,
}

/// Arguments of `sotc check`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The pieces to check.
    #[arg(required = true, value_name = "FILE")]
    files: Vec<PathBuf>,
    /// How to print the diagnostics.
    #[arg(long, value_enum, default_value_t = Format::Human)]
    format: Format,
}

/// Runs `sotc check`: exit 0 when clean (warnings allowed), 1 on errors, 2 on IO errors.
pub fn run(args: Args) -> ExitCode {
    let color = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none();
    let width = std::env::var("COLUMNS")
        .ok()
        .and_then(|columns| columns.parse().ok())
        .unwrap_or(100);
    let style = HumanStyle { color, width };
    let mut any_error = false;
    let mut json = Vec::new();
    let (mut errors, mut warnings) = (0usize, 0usize);
    for path in &args.files {
        let source = match std::fs::read_to_string(path) {
            Ok(source) => source,
            Err(error) => {
                eprintln!("error: cannot read `{}`: {error}", path.display());
                return ExitCode::from(2);
            }
        };
        let name = path.display().to_string();
        let checked = sot_compiler::check_source(&source);
        let problems = if checked.has_errors() {
            checked.problems
        } else {
            // Without errors, check the piece against its robot, as `sotc compile` would.
            let piece_dir = path.parent().unwrap_or(std::path::Path::new("."));
            match super::load::load(path, &checked, piece_dir) {
                Ok(Some(loaded)) => {
                    sot_compiler::compile_checked(checked, loaded.inputs()).problems
                }
                Ok(None) => checked.problems,
                Err(failure) => {
                    eprint!("{}", failure.message);
                    if failure.status == 2 {
                        return ExitCode::from(2);
                    }
                    any_error = true;
                    errors += 1;
                    checked.problems
                }
            }
        };
        any_error |= problems.iter().any(|p| p.is_error());
        let error_count = problems.iter().filter(|p| p.is_error()).count();
        errors += error_count;
        warnings += problems.len() - error_count;
        match args.format {
            Format::Human => eprint!("{}", render_human(&problems, &name, &source, style)),
            Format::Json => json.extend(render_json(&problems, &name, &source)),
        }
    }
    match args.format {
        Format::Json => {
            let document = serde_json::json!({ "diagnostics": json });
            let text = serde_json::to_string_pretty(&document).unwrap_or_default();
            // A closed pipe (e.g. `| head`) is not an error of the input.
            let _ = writeln!(std::io::stdout().lock(), "{text}");
        }
        Format::Human if errors + warnings > 0 => {
            eprintln!(
                "{} file(s) checked: {errors} error(s), {warnings} warning(s)",
                args.files.len()
            );
        }
        Format::Human => {}
    }
    if any_error {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}
