//! The checks of a parsed piece that need no robot model: names, types and units, property
//! blocks, bounds and gains, stacks and the timeline. They collect every problem found.

pub mod builtin;
mod calls;
pub mod error;
mod infer;
pub(crate) mod items;
pub(crate) mod qualified;
pub(crate) mod scalar;
pub mod scope;
mod timeline;
pub(crate) mod tolerance;
pub mod typed;
pub mod types;
pub mod walk;

use std::collections::HashMap;

use sot_lang::ast::{Expr, ExprKind, ItemKind, Piece};

use error::CheckError;
use scope::{DeclKind, Scope};
use typed::Typed;
use types::{Shape, TaskKind, Ty, Value};

pub use calls::BUILTINS;

/// The state of a `let` during inference.
pub(crate) enum LetState {
    /// Being inferred: meeting it again is a cycle.
    InProgress,
    /// Inferred.
    Done(Value),
}

/// The state of the checks over one piece.
pub(crate) struct Checker<'a> {
    /// The piece.
    pub piece: &'a Piece,
    /// Its declarations.
    pub scope: Scope,
    /// The values of its `let`s.
    pub lets: HashMap<String, LetState>,
    /// The problems found so far.
    pub problems: Vec<CheckError>,
    /// What the checks found of each expression, for the lowering.
    pub typed: Typed,
}

/// Checks a parsed piece; returns its errors and warnings sorted by place, and what the checks
/// found of each expression (its type, its value and what its names mean).
pub fn check_piece(piece: &Piece) -> (Vec<CheckError>, Typed) {
    let mut problems = Vec::new();
    let scope = Scope::collect(piece, &mut problems);
    let mut checker = Checker {
        piece,
        scope,
        lets: HashMap::new(),
        problems,
        typed: Typed::default(),
    };
    for item in &piece.items {
        checker.item(item);
    }
    checker.timeline();
    // An unused name is often the consequence of an error (a misspelt use), so the warning
    // waits until the errors are fixed.
    if checker.problems.is_empty() {
        checker.unused();
    }
    let mut problems = checker.problems;
    problems.sort_by_key(CheckError::span);
    (problems, checker.typed)
}

/// The shape of a task's reference.
pub(crate) fn reference_shape(kind: TaskKind) -> Shape {
    match kind {
        TaskKind::Com | TaskKind::Position | TaskKind::Gaze => Shape::Point,
        TaskKind::Placement | TaskKind::Orientation => Shape::Pose,
        TaskKind::Posture | TaskKind::AngularMomentum | TaskKind::Force => Shape::Any,
    }
}

impl Checker<'_> {
    /// Checks that `expr` can be the reference of a task of `kind`.
    pub(crate) fn reference(&mut self, kind: TaskKind, expr: &Expr) {
        if let ExprKind::Spline {
            interpolation,
            keys,
        } = &expr.kind
        {
            self.spline_keys(interpolation.as_ref(), keys);
            for key in keys {
                self.reference(kind, &key.value);
            }
            return;
        }
        let value = self.infer(expr);
        let accepted = match (&value.ty, kind) {
            (Ty::Unknown | Ty::Reference(Shape::Any), _) => true,
            (Ty::Vector(dimension, count), TaskKind::Com | TaskKind::Position | TaskKind::Gaze) => {
                *dimension == sot_lang::units::Dimension::LENGTH && (1..=3).contains(count)
            }
            (
                Ty::Frame | Ty::Reference(Shape::Point),
                TaskKind::Com | TaskKind::Position | TaskKind::Gaze,
            ) => true,
            (
                Ty::Frame | Ty::Offset | Ty::Reference(Shape::Pose),
                TaskKind::Placement | TaskKind::Orientation,
            ) => true,
            (Ty::List(element), TaskKind::Posture) => matches!(
                **element,
                Ty::Quantity(sot_lang::units::Dimension::ANGLE) | Ty::Unknown
            ),
            (Ty::Vector(dimension, 3), TaskKind::Force) => {
                *dimension == sot_lang::units::Dimension::FORCE
            }
            _ => false,
        };
        if !accepted {
            self.problems.push(CheckError::ReferenceMismatch {
                task_kind: kind.name(),
                found: value.ty.describe(),
                span: expr.span,
                help: format!(
                    "a `{}` task follows {}",
                    kind.name(),
                    kind.accepted_references()
                ),
            });
        }
    }

    /// Warns about declarations nothing refers to. The first stack is the default one.
    fn unused(&mut self) {
        let first_stack = self.piece.items.iter().find_map(|item| match &item.kind {
            ItemKind::Stack(stack) => Some(stack.name.name.clone()),
            _ => None,
        });
        for name in &self.scope.order {
            let decl = &self.scope.decls[name];
            let warn = match decl.kind {
                DeclKind::Robot | DeclKind::Import => false,
                DeclKind::Stack => Some(name) != first_stack.as_ref(),
                _ => true,
            };
            if warn && !decl.used {
                self.problems.push(CheckError::Unused {
                    kind: decl.kind.keyword(),
                    name: name.clone(),
                    span: decl.span,
                });
            }
        }
    }
}
