//! The sot compiler core: name resolution and checks over a parsed piece, the checks against
//! the robot model and the lowering to a schedule. It does no IO: it takes source text, the
//! URDF text with its loaded model and the bytes of the files the piece names, and returns
//! diagnostics and a schedule; only the `sotc` binary reads files and prints.

pub mod check;
pub mod lower;
pub mod paths;
pub mod plan;
pub mod report;
pub mod stdlib;
pub mod walk;

use miette::Diagnostic;
use sot_lang::ast::Piece;
use sot_lang::{Span, SyntaxError};
use thiserror::Error;

pub use check::error::CheckError;
pub use check::typed::Typed;
pub use lower::{FileInput, Inputs, LowerError, RobotInput};
use sot_schedule::Schedule;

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
    /// An error or warning of the checks against the robot and the lowering.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Lower(#[from] LowerError),
}

impl Problem {
    /// The primary span of the problem.
    pub fn span(&self) -> Span {
        match self {
            Problem::Syntax(error) => error.span(),
            Problem::Check(error) => error.span(),
            Problem::Lower(error) => error.span(),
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
    /// What the checks found of each expression of `piece`: its type, its value and what its
    /// names mean. The lowering reads it instead of evaluating the piece again.
    pub typed: Typed,
}

impl Checked {
    /// Whether any problem is an error.
    pub fn has_errors(&self) -> bool {
        self.problems.iter().any(Problem::is_error)
    }
}

/// Parses and checks the source text of a piece.
pub fn check_source(source: &str) -> Checked {
    check_parsed(sot_lang::parse(source))
}

/// Checks a parsed piece, as [`check_source`] does after its parse (an editor parses with
/// [`sot_lang::parse_reusing`]).
pub fn check_parsed(mut parsed: sot_lang::Parsed) -> Checked {
    let (problems, typed) = if parsed.errors.is_empty() {
        let qualifiers = check::qualified::qualifiers(&parsed.piece);
        let (use_spans, unknown_modules) = stdlib::expand(&mut parsed.piece);
        let mut problems: Vec<Problem> = unknown_modules.into_iter().map(Problem::from).collect();
        let (unknown_members, qualifier_spans) =
            check::qualified::resolve(&mut parsed.piece, &qualifiers);
        problems.extend(unknown_members.into_iter().map(Problem::from));
        // The modules' items came from parses of their own: number the whole piece again.
        parsed.piece.number_expressions();
        let (checked, typed) = check::check_piece(&parsed.piece);
        // What a module declares and the piece does not use is not worth a warning.
        problems.extend(
            checked
                .into_iter()
                .filter(|problem| {
                    !(matches!(problem, CheckError::Unused { .. })
                        && use_spans.contains(&problem.span()))
                })
                .filter(|problem| {
                    !(matches!(problem, CheckError::UndefinedName { .. })
                        && qualifier_spans.contains(&problem.span()))
                })
                .map(Problem::from),
        );
        problems.sort_by_key(Problem::span);
        (problems, typed)
    } else {
        let errors = parsed.errors.into_iter().map(Problem::from).collect();
        (errors, Typed::default())
    };
    Checked {
        piece: parsed.piece,
        problems,
        typed,
    }
}

/// The outcome of compiling one piece against its robot.
#[derive(Clone, Debug)]
pub struct Compiled {
    /// The items that parsed.
    pub piece: Piece,
    /// Every problem, of the checks and of the lowering, sorted by place.
    pub problems: Vec<Problem>,
    /// The schedule, when the piece has no error.
    pub schedule: Option<Schedule>,
    /// Files the schedule references that the compiler derives (trajectories converted from
    /// motion capture), by path relative to the schedule; the CLI writes them beside it.
    pub generated: std::collections::BTreeMap<String, Vec<u8>>,
}

impl Compiled {
    /// Whether any problem is an error.
    pub fn has_errors(&self) -> bool {
        self.problems.iter().any(Problem::is_error)
    }
}

/// Checks a piece against its robot and lowers it to a schedule. The lowering runs only when
/// the checks found no error, so that its problems are not consequences of earlier ones.
pub fn compile_checked(checked: Checked, inputs: Inputs<'_>) -> Compiled {
    let Checked {
        piece,
        mut problems,
        typed,
    } = checked;
    if problems.iter().any(Problem::is_error) {
        return Compiled {
            piece,
            problems,
            schedule: None,
            generated: Default::default(),
        };
    }
    let (schedule, lowered, generated) = lower::lower_with_generated(&piece, &typed, inputs);
    problems.extend(lowered.into_iter().map(Problem::from));
    problems.sort_by_key(Problem::span);
    Compiled {
        piece,
        problems,
        schedule,
        generated,
    }
}

/// The problems [`compile_checked`] finds, the same ones in the same order, without building
/// the schedule: what an editor shows after each edit, in a fraction of the time.
pub fn check_against_robot(checked: Checked, inputs: Inputs<'_>) -> Checked {
    let Checked {
        piece,
        mut problems,
        typed,
    } = checked;
    if !problems.iter().any(Problem::is_error) {
        let lowered = lower::lower_problems(&piece, &typed, inputs);
        problems.extend(lowered.into_iter().map(Problem::from));
        problems.sort_by_key(Problem::span);
    }
    Checked {
        piece,
        problems,
        typed,
    }
}
