//! The sot compiler core: name resolution and checks over a parsed piece. It does no IO: it
//! takes source text and returns diagnostics; only the `sotc` binary reads files and prints.

pub mod check;
pub mod report;

use miette::Diagnostic;
use sot_lang::ast::Piece;
use sot_lang::{Span, SyntaxError};
use thiserror::Error;

pub use check::error::CheckError;

/// Any problem of a piece, from any phase.
#[derive(Clone, Debug, PartialEq, Error, Diagnostic)]
pub enum Problem {
    /// A syntax error.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Syntax(#[from] SyntaxError),
    /// An error or warning of the checks.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Check(#[from] CheckError),
}

impl Problem {
    /// The primary span of the problem.
    pub fn span(&self) -> Span {
        match self {
            Problem::Syntax(error) => error.span(),
            Problem::Check(error) => error.span(),
        }
    }

    /// Whether the problem is an error (and not a warning).
    pub fn is_error(&self) -> bool {
        !matches!(
            self.severity(),
            Some(miette::Severity::Warning | miette::Severity::Advice)
        )
    }
}

/// The outcome of checking one piece.
#[derive(Clone, Debug)]
pub struct Checked {
    /// The items that parsed.
    pub piece: Piece,
    /// The problems, sorted by place. The checks run only when the piece has no syntax error.
    pub problems: Vec<Problem>,
}

impl Checked {
    /// Whether any problem is an error.
    pub fn has_errors(&self) -> bool {
        self.problems.iter().any(Problem::is_error)
    }
}

/// Parses and checks the source text of a piece.
pub fn check_source(source: &str) -> Checked {
    let parsed = sot_lang::parse(source);
    let problems: Vec<Problem> = if parsed.errors.is_empty() {
        check::check_piece(&parsed.piece)
            .into_iter()
            .map(Problem::from)
            .collect()
    } else {
        parsed.errors.into_iter().map(Problem::from).collect()
    };
    Checked {
        piece: parsed.piece,
        problems,
    }
}
