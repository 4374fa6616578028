//! The sot language server: `sotc lsp` speaks the Language Server Protocol over stdio.
//!
//! It gives editors the diagnostics of `sotc check` (the checks against the robot's URDF
//! included, with related information pointing into the URDF), hover, go to definition,
//! completion, formatting, document symbols, references, rename and semantic tokens, in
//! UTF-16 positions. [`run`] serves any [`lsp_server::Connection`]: stdio for editors,
//! [`lsp_server::Connection::memory`] for tests.
//!
//! ```no_run
//! let (connection, io_threads) = lsp_server::Connection::stdio();
//! sot_lsp::run(connection).expect("the client followed the protocol");
//! io_threads.join().expect("the client closed the streams");
//! ```

mod analysis;
mod capabilities;
mod diagnostics;
mod document;
mod features;
mod index;
mod robot;
mod server;
mod stdlib;
mod text;
mod tokens;

pub use server::{run, DEBOUNCE};

/// Serves `sotc lsp` on stdin and stdout until the client shuts the server down.
pub fn serve_stdio() -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let (connection, io_threads) = lsp_server::Connection::stdio();
    run(connection)?;
    io_threads.join()?;
    Ok(())
}
