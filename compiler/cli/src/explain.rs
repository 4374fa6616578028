//! `sotc explain`: prints the long explanation of a diagnostic code.

use std::io::Write;
use std::process::ExitCode;

use sot_lang::codes::{lookup, CODES};
use sot_lang::suggest::did_you_mean;

/// Arguments of `sotc explain`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The code, e.g. `E0102` or `urdf::cycle` (case does not matter).
    code: String,
}

/// Runs `sotc explain`: exit 0 with the explanation, 2 for an unknown code.
pub fn run(args: Args) -> ExitCode {
    let wanted = args.code.trim();
    match lookup(wanted) {
        Some(code) => {
            let mut out = std::io::stdout().lock();
            // A closed pipe (e.g. `| head`) is not an error.
            let _ = writeln!(
                out,
                "{} ({}): {}\n",
                code.code,
                code.severity.word(),
                code.summary
            )
            .and_then(|()| write!(out, "{}", code.explanation));
            ExitCode::SUCCESS
        }
        None => {
            eprintln!("error: unknown diagnostic code `{}`", args.code);
            let upper = wanted.to_ascii_uppercase();
            let codes = || CODES.iter().map(|code| code.code);
            match did_you_mean(wanted, codes()).or_else(|| did_you_mean(&upper, codes())) {
                Some(best) => eprintln!("help: did you mean `{best}`?"),
                None => eprintln!(
                    "help: codes look like `E0102` or `urdf::cycle`; see `docs/language.md`"
                ),
            }
            ExitCode::from(2)
        }
    }
}
