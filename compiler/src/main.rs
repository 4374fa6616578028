//! `sotc`, the command-line front end of sot. Only this binary reads files, prints and exits.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
