//! What a solve returns: `x`, per-level slack norms, active rows and conflicts, and a status.

use super::{Bound, Defect, RowRef};

/// Outcome of a solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Every level is at its lexicographic optimum.
    Optimal,
    /// The iteration cap was hit while optimising this level (from 0, or the number of levels
    /// for the final regularisation). `x` is the last iterate: it keeps the optimum of every level
    /// above and the inequalities held from them; the levels from this one down are not optimal.
    IterationLimit {
        /// The level being optimised.
        level: usize,
    },
    /// The problem is ill-posed; nothing was solved and `x` is zero.
    InvalidInput(Defect),
}

/// An inequality row of a level that is at a bound or beyond it in the solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ActiveRow {
    /// Row index in the level's inequality block.
    pub row: usize,
    /// The bound the row is at (or violates).
    pub bound: Bound,
}

/// A row of a level above that keeps a level from reaching zero slack.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conflict {
    /// The blocking row.
    pub row: RowRef,
    /// Its Lagrange multiplier for the blocked level's objective, scaled by the row's norm: how
    /// much that objective would fall per unit of relaxation. Larger means more to blame.
    pub weight: f64,
}

/// Per-level results.
#[derive(Clone, Debug, PartialEq)]
pub struct LevelReport {
    /// `‖w_k‖`: the norm of the equality residuals and of the inequality violations.
    pub slack_norm: f64,
    /// Inequality rows at a bound (within a relative 1e-9) or beyond it, in row order.
    pub active: Vec<ActiveRow>,
    /// When the slack is not zero: rows of levels above whose multipliers for this level are not
    /// zero, largest weight first. Empty when the level's own rows conflict among themselves.
    pub conflicts: Vec<Conflict>,
}

/// How the searches of one solve (one per level, then the regularisation) used the working
/// sets remembered from the previous solve. All zero for a cold solve.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WarmStartReport {
    /// Searches whose remembered working set gave a point that keeps every row of the levels
    /// above (or that had nothing to change).
    pub accepted: usize,
    /// Searches whose first jump crossed rows of the levels above, and that held those rows and
    /// jumped again, successfully.
    pub repaired: usize,
    /// Searches that fell back to their start point and searched from there.
    pub rejected: usize,
}

/// The solution of a hierarchical problem; storage is reused from one solve to the next.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// The lexicographic optimum, `(n)`.
    pub x: Vec<f64>,
    /// One report per level.
    pub levels: Vec<LevelReport>,
    /// Least-squares steps and working-set removals taken.
    pub iterations: usize,
    /// How the searches used the working sets remembered from the previous solve.
    pub warm_start: WarmStartReport,
    /// Levels whose adaptive damping switched on in this solve (near a singularity of their
    /// projected rows, `Level::adaptive_damping`).
    pub adaptive_damped: usize,
    /// Outcome.
    pub status: Status,
}
