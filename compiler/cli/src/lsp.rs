//! `sotc lsp`: the language server over stdin and stdout, for editors.

use std::process::ExitCode;

/// Arguments of `sotc lsp`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Accepted for the editors that pass it (VS Code's client does); stdio is the only
    /// transport.
    #[arg(long)]
    stdio: bool,
}

/// Runs `sotc lsp` until the client sends `shutdown` and `exit`: exit 0, or 2 when the client
/// broke the protocol (the reason goes to stderr, which editors show in their server log).
pub fn run(args: Args) -> ExitCode {
    let _ = args.stdio;
    match sot_lsp::serve_stdio() {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: the language server stopped: {error}");
            ExitCode::from(2)
        }
    }
}
