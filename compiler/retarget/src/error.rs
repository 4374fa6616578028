//! `RetargetError`: why a capture, a mapping or a robot cannot be retargeted, with the file, the
//! place and what to change.

use thiserror::Error;

/// A problem that stops the retargeting. Each names the file and the place, and says what to
/// change.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum RetargetError {
    /// The capture file is malformed.
    #[error("{file}:{line}: {reason}\nhelp: {help}")]
    Capture {
        /// The capture file.
        file: String,
        /// The 1-based line (0 when the file ends early).
        line: usize,
        /// What is wrong.
        reason: String,
        /// What to change.
        help: String,
    },
    /// A binary capture file (C3D) is malformed.
    #[error("{file}: byte {offset}: {reason}\nhelp: {help}")]
    Binary {
        /// The capture file.
        file: String,
        /// The byte offset where the problem is.
        offset: usize,
        /// What is wrong.
        reason: String,
        /// What to change.
        help: String,
    },
    /// The mapping file is malformed or names what does not exist.
    #[error("{file}:{line}: {reason}\nhelp: {help}")]
    Mapping {
        /// The mapping file (`built-in:<name>` for a built-in mapping).
        file: String,
        /// The 1-based line (0 when unknown).
        line: usize,
        /// What is wrong.
        reason: String,
        /// What to change.
        help: String,
    },
    /// The robot lacks what the retargeting needs.
    #[error("{reason}\nhelp: {help}")]
    Robot {
        /// What is wrong.
        reason: String,
        /// What to change.
        help: String,
    },
}
