//! What the checks find about a piece, handed to the lowering: the type and the value of every
//! expression they inferred, what every name, field and call means, and each task's
//! tolerance, keyed by the expression's id. The language is evaluated once, by the checks; the
//! lowering reads these tables and resolves only what needs the robot model (its links,
//! frames and joints).

use std::collections::HashMap;

use sot_lang::ast::{Argument, Expr, ExprId, ExprKind};
use sot_schedule::{TimeExpr, Tolerance};

use super::builtin::{Builtin, RobotMethod};
use super::scope::DeclKind;
use super::types::{Known, Value};

/// What a name, a field or a call means.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Meaning {
    /// `t`: the time of the reference.
    Time,
    /// `pi`.
    Pi,
    /// A name the piece declares.
    Decl(DeclKind),
    /// `rb.joints`: every actuated joint of the robot.
    AllJoints,
    /// `task.ref`: the reference of another task.
    TaskRef,
    /// A call of a built-in function (on the call expression).
    Builtin(Builtin),
    /// A call of a robot method, `rb.link("x")` (on the call expression).
    Method(RobotMethod),
}

/// The checks' findings about one piece.
#[derive(Clone, Debug, Default)]
pub struct Typed {
    values: HashMap<ExprId, Value>,
    meanings: HashMap<ExprId, Meaning>,
    tolerances: HashMap<String, Tolerance>,
}

impl Typed {
    /// Records the value of an expression.
    pub(crate) fn set_value(&mut self, expr: &Expr, value: &Value) {
        self.values.insert(expr.id, value.clone());
    }

    /// Records what an expression means.
    pub(crate) fn set_meaning(&mut self, expr: &Expr, meaning: Meaning) {
        self.meanings.insert(expr.id, meaning);
    }

    /// Records a task's tolerance, in SI units.
    pub(crate) fn set_tolerance(&mut self, task: &str, tolerance: Tolerance) {
        self.tolerances.insert(task.to_string(), tolerance);
    }

    /// The type and value of an expression, if the checks inferred it.
    pub fn value(&self, expr: &Expr) -> Option<&Value> {
        self.values.get(&expr.id)
    }

    /// What the checks computed of an expression, if they could.
    pub fn known(&self, expr: &Expr) -> Option<&Known> {
        self.value(expr)?.known.as_ref()
    }

    /// The expression's value when it is a scalar known before the piece runs (a function of
    /// `t` or a constant).
    pub fn scalar(&self, expr: &Expr) -> Option<&TimeExpr> {
        self.value(expr)?.scalar()
    }

    /// The values of `exprs` when each is a known scalar, as the components of a vector.
    pub fn scalars(&self, exprs: &[Expr]) -> Option<Vec<TimeExpr>> {
        exprs
            .iter()
            .map(|expr| self.scalar(expr).cloned())
            .collect()
    }

    /// The expression's value when it is a constant scalar, in SI units.
    pub fn constant(&self, expr: &Expr) -> Option<f64> {
        self.value(expr)?.constant()
    }

    /// What a name, a field or a call means.
    pub fn meaning(&self, expr: &Expr) -> Option<Meaning> {
        self.meanings.get(&expr.id).copied()
    }

    /// The built-in function an expression calls, with the call's arguments, looking through
    /// parentheses.
    pub fn builtin_call<'e>(&self, expr: &'e Expr) -> Option<(Builtin, &'e [Argument])> {
        match &expr.kind {
            ExprKind::Paren(inner) => self.builtin_call(inner),
            ExprKind::Call(_, arguments) => match self.meaning(expr)? {
                Meaning::Builtin(builtin) => Some((builtin, arguments)),
                _ => None,
            },
            _ => None,
        }
    }

    /// Whether an expression calls `builtin`.
    pub fn calls(&self, expr: &Expr, builtin: Builtin) -> bool {
        self.builtin_call(expr)
            .is_some_and(|(called, _)| called == builtin)
    }

    /// The tolerance a task states, in SI units.
    pub fn tolerance(&self, task: &str) -> Option<Tolerance> {
        self.tolerances.get(task).copied()
    }
}
