//! Hierarchical quadratic programming: strict priorities, equalities and two-sided inequalities
//! at every level, warm-started from the previous active set.
//!
//! Level `k` minimises the squared norm of its slack over the set of `x` that keeps the optimal
//! slacks of every level above; the remaining freedom gives the least-norm `x` (or a target).
//! The method is a cascade of primal active-set least-squares searches sharing one orthogonal
//! factorisation of the rows held by the levels above (see `docs/hqp.md`). Escande, Mansard and
//! Wieber, "Hierarchical quadratic programming", IJRR 2014, define the same optimum.
//!
//! ```
//! use sot_hqp::{LevelCapacity, Problem, Solver, Status};
//! // Level 1: x₀ + x₁ = 2. Level 2: x₀ ≤ 0.5. Least norm breaks the tie.
//! let caps = [
//!     LevelCapacity { equalities: 1, inequalities: 0 },
//!     LevelCapacity { equalities: 0, inequalities: 1 },
//! ];
//! let mut problem = Problem::new(2, &caps);
//! problem.levels[0].equalities.set_row(0, &[1.0, 1.0], 2.0);
//! problem.levels[1].inequalities.set_row(0, &[1.0, 0.0], None, Some(0.5));
//! let mut solver = Solver::new(2, &caps);
//! let solution = solver.solve(&problem);
//! assert_eq!(solution.status, Status::Optimal);
//! assert!((solution.x[0] - 0.5).abs() < 1e-12 && (solution.x[1] - 1.5).abs() < 1e-12);
//! ```

mod factor;
// The SIMD kernels are `unsafe fn`s whose bodies are intrinsics throughout; each carries its
// safety contract in its doc comment.
#[allow(unsafe_op_in_unsafe_fn)]
mod kernels;
mod least_squares;
mod problem;
mod problem_json;
mod solution;
mod solver;
mod wy;

pub use problem::{
    AdaptiveDamping, Defect, Equalities, Inequalities, Level, LevelCapacity, Problem,
    Regularization, RowMatrix,
};
pub use solution::{ActiveRow, Conflict, LevelReport, Solution, Status, WarmStartReport};
pub use solver::{Settings, Solver};

/// The block a row belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum RowKind {
    /// A row of `A x = b`.
    Equality,
    /// A row of `lower ≤ C x ≤ upper`.
    Inequality,
}

/// A side of a two-sided inequality row.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Bound {
    /// `lower ≤ C x`.
    Lower,
    /// `C x ≤ upper`.
    Upper,
}

/// A row of a problem: level (from 0), block and index in the block.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct RowRef {
    /// Level index, from 0 (the highest priority).
    pub level: usize,
    /// Block of the row.
    pub kind: RowKind,
    /// Row index in its block.
    pub row: usize,
}
