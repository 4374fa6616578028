//! The pieces of the repository and a span stripper, for the front end's tests and, through a
//! `#[path]` module, for the end-to-end tests of `tests/`: both crates sit one folder below the
//! workspace root.

#![allow(dead_code)] // each test binary uses a part

use std::path::{Path, PathBuf};

/// The root of the workspace.
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the crate sits one folder below the workspace root")
        .to_path_buf()
}

/// The `.sot` files directly in `dir` (relative to the workspace root), sorted.
pub fn sot_files(dir: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(workspace_root().join(dir))
        .unwrap_or_else(|error| panic!("cannot read `{dir}`: {error}"))
        .map(|entry| entry.expect("a directory entry").path())
        .filter(|path| path.extension().is_some_and(|ext| ext == "sot"))
        .collect();
    files.sort();
    files
}

/// Every piece of the repository: the examples and the ui tests.
pub fn all_pieces() -> Vec<PathBuf> {
    let mut files = sot_files("examples");
    files.extend(sot_files("tests/ui/ok"));
    files.extend(sot_files("tests/ui/err"));
    files
}

/// A `Debug` dump of an AST with every span (`@start..end`) removed.
pub fn without_spans(debug: &str) -> String {
    let mut out = String::with_capacity(debug.len());
    let mut chars = debug.chars().peekable();
    while let Some(c) = chars.next() {
        if c == '@' && chars.peek().is_some_and(char::is_ascii_digit) {
            while chars
                .peek()
                .is_some_and(|c| c.is_ascii_digit() || *c == '.')
            {
                chars.next();
            }
        } else {
            out.push(c);
        }
    }
    out
}
