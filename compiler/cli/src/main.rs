//! `sotc`, the command-line front end of sot. Only this binary reads files, prints and exits.

fn main() -> std::process::ExitCode {
    restore_default_sigpipe();
    sot_cli::main()
}

/// Lets `sotc … | head` end quietly when the reader closes the pipe.
///
/// Rust ignores `SIGPIPE`, so a closed pipe turns every `println!` into a panic. Restoring the
/// default action makes the process end the way other command-line tools do, with nothing lost:
/// files the command was writing have been flushed as it went.
fn restore_default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called once at start-up, before any thread exists; `SIG_DFL` is a valid action.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
