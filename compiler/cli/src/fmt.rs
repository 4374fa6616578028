//! `sotc fmt`: rewrites pieces in canonical style, or lists those that would change.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use sot_compiler::report::{render_human, HumanStyle};
use sot_compiler::Problem;

/// Arguments of `sotc fmt`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The files to format.
    #[arg(required = true, value_name = "FILE")]
    files: Vec<PathBuf>,
    /// Change nothing; list the files that are not formatted and exit 1 if there are any.
    #[arg(long)]
    check: bool,
}

/// Runs `sotc fmt`: exit 0 when done, 1 when a file has syntax errors or (with `--check`)
/// would change, 2 on IO errors.
pub fn run(args: Args) -> ExitCode {
    let mut failed = false;
    for path in &args.files {
        let source = match std::fs::read_to_string(path) {
            Ok(source) => source,
            Err(error) => {
                eprintln!("error: cannot read `{}`: {error}", path.display());
                return ExitCode::from(2);
            }
        };
        let formatted = match sot_lang::format::format_source(&source) {
            Ok(formatted) => formatted,
            Err(errors) => {
                let problems: Vec<Problem> = errors.into_iter().map(Problem::from).collect();
                let style = HumanStyle {
                    color: false,
                    width: 100,
                };
                eprint!(
                    "{}",
                    render_human(&problems, &path.display().to_string(), &source, style)
                );
                eprintln!(
                    "error: `{}` has syntax errors; it is left unchanged",
                    path.display()
                );
                failed = true;
                continue;
            }
        };
        if formatted == source {
            continue;
        }
        if args.check {
            let _ = writeln!(std::io::stdout().lock(), "{}", path.display());
            failed = true;
        } else if let Err(error) = std::fs::write(path, formatted) {
            eprintln!("error: cannot write `{}`: {error}", path.display());
            return ExitCode::from(2);
        }
    }
    if failed {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}
