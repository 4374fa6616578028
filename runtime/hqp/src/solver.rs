//! The solver: a workspace allocated once for given sizes, and the cascade of primal active-set
//! least-squares searches, one per level, that reaches the lexicographic optimum.
//!
//! At level `k` the iterate moves in the null space of the rows fixed above (equalities, and
//! inequalities violated at their level's optimum) and of the working set of inequality rows of
//! the levels above held at a bound. Level `k`'s own inequality rows are soft: the violated ones
//! enter its least-squares objective at their violated bound. Each search keeps every inequality
//! of the levels above satisfied, stops at the first row that a step would cross, and releases a
//! held row whose multiplier has the wrong sign (Nocedal and Wright, Numerical Optimization 2006,
//! Algorithm 16.3, on the piecewise-quadratic objective). Ties go to the lowest row index and a
//! degenerate step releases by the lowest index (Bland's rule), which prevents cycling.

// Triangular solves and sweeps read as in the book with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::factor::{Added, Factor, Tag};
use super::kernels::{axpy, dot, dot_rows, norm, norm_inf};
use super::least_squares::LeastSquares;
use super::{
    Bound, Defect, LevelCapacity, LevelReport, Problem, Regularization, RowKind, RowRef, Solution,
    Status, WarmStartReport,
};

mod line_search;
mod report;
mod warm_start;

/// Relative distance to a bound under which a row counts as at the bound.
const BOUND_TOL: f64 = 1e-12;
/// Relative `|c · p| / (‖c‖ ‖p‖)` under which a step does not move a row; above
/// [`super::factor::RANK_TOL`] so that a blocking row can always be added.
const STEP_TOL: f64 = 1e-9;
/// Relative step length under which a step is rounding noise and nothing blocks it.
const NOISE_STEP: f64 = 1e-14;
/// Relative multiplier under which a held row is not released.
const DUAL_TOL: f64 = 1e-9;
/// Relative violation above which a row, at its level's optimum, is fixed as an equality.
const FIX_TOL: f64 = 1e-9;
/// Relative violation of a held-above row that a warm start may leave.
const FEAS_TOL: f64 = 1e-9;
/// Relative slack of an undamped level under which it is at its least possible value, zero:
/// the search stops there without testing multipliers, which are then rounding noise.
const ZERO_SLACK_TOL: f64 = 1e-11;
/// Relative slack above which a level is reported infeasible with its conflicts.
const SLACK_TOL: f64 = 1e-9;
/// Relative multiplier weight above which a row is reported as a conflict.
const CONFLICT_TOL: f64 = 1e-7;

/// Options of the solver.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Settings {
    /// Largest number of iterations (least-squares steps and releases) per solve.
    pub max_iterations: usize,
    /// Whether a solve starts from the active set of the previous solve.
    pub warm_start: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            max_iterations: 1000,
            warm_start: true,
        }
    }
}

/// The role of an inequality row during a solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum RowState {
    /// Its level has not been reached.
    Pending,
    /// A row of the level being optimised: `Some(bound)` when violated (or at the bound) and in
    /// the objective at that bound.
    Soft(Option<Bound>),
    /// A row of a level above, satisfied at that level's optimum: `Some(bound)` when held.
    Hard(Option<Bound>),
    /// A row of a level above, violated at that level's optimum: fixed at its value.
    Fixed,
}

/// What is being optimised.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Objective {
    /// The slack of this level.
    Level(usize),
    /// The distance to the regularisation target, in the freedom left by all levels.
    Regularization,
}

/// A row that stops a step.
#[derive(Clone, Copy, Debug)]
enum Block {
    /// An inequality row of a level above reaches a bound and joins the working set.
    Hard(usize, Bound),
    /// A row of the current level starts to be violated and joins the objective.
    Soft(usize, Bound),
}

/// A hierarchical least-squares solver with its workspace, built once for given sizes.
///
/// [`Solver::solve`] allocates nothing. Consecutive solves warm-start from the previous active
/// set when [`Settings::warm_start`] is set.
#[derive(Clone, Debug)]
pub struct Solver {
    /// Number of variables.
    n: usize,
    /// Row capacities of each level.
    capacities: Vec<LevelCapacity>,
    /// Global index of each level's first inequality row, `(levels + 1)`.
    offsets: Vec<usize>,
    /// Options.
    settings: Settings,
    /// `T Q = [L 0]` of the rows held.
    factor: Factor,
    /// Storage of the least-squares step.
    ls: LeastSquares,
    /// The rows of the current level's objective projected on `Z`, `(max_rows × n)`: kept from
    /// the last step so that fixing the rows at the level's end reuses them.
    jz: Vec<f64>,
    /// Objective and factorisation version that `jz` was projected with.
    jz_source: Option<(Objective, u64)>,
    /// The inequality rows (level indices) in the objective that `jz` holds after the equality
    /// rows.
    jz_rows: Vec<usize>,
    /// The inequality rows in the objective now, scratch of the same capacity.
    soft_now: Vec<usize>,
    /// Which rows a block addition took, `(max_rows)`.
    added: Vec<bool>,
    /// `C p` of each inequality row of the levels in the last ratio test, by global index.
    cp: Vec<f64>,
    /// `A p` of the current level's equality rows in a line search, `(max equality rows)`.
    eq_ap: Vec<f64>,
    /// The kinks of a line search, `(2 × max inequality rows)` capacity.
    kinks: Vec<f64>,
    /// `C x` of each inequality row of the levels up to the one being optimised, by global
    /// index: computed when a search starts or jumps, then updated by `α C p` at each step.
    cx: Vec<f64>,
    /// Role of each inequality row, by global index.
    state: Vec<RowState>,
    /// Norm of each inequality row, by global index.
    row_norm: Vec<f64>,
    /// Iterate, `(n)`.
    x: Vec<f64>,
    /// Iterate at the start of the current level, `(n)`.
    x0: Vec<f64>,
    /// Saved iterate, `(n)`.
    x_save: Vec<f64>,
    /// Step, `(n)`.
    p: Vec<f64>,
    /// Gradient of the current objective, `(n)`.
    g: Vec<f64>,
    /// Sum of the magnitudes of the terms of `g`: the scale of the multipliers, which does not
    /// vanish by cancellation when the level's rows conflict among themselves.
    g_scale: f64,
    /// Whether the current objective is a level's slack at zero (within [`ZERO_SLACK_TOL`]):
    /// its global minimum, whatever the multipliers.
    zero_slack: bool,
    /// The damping of the level being searched: its own, or the adaptive law's once decided.
    mu: f64,
    /// Whether the level being searched still has to decide its adaptive damping (at its first
    /// least-squares step).
    mu_open: bool,
    /// Scratch in the range or the null space, `(n)`.
    d: Vec<f64>,
    /// Step in the null space, `(n)`.
    dz: Vec<f64>,
    /// Multipliers of the held rows, `(n)`.
    nu: Vec<f64>,
    /// Rows to fix that depended on the rows held when their level ended.
    skipped: Vec<RowRef>,
    /// Held rows (global index, bound) at the optimum of each level and of the regularisation in
    /// the last solve, `(levels + 1)`.
    warm_held: Vec<Vec<(usize, Bound)>>,
    /// Rows of each level in its objective at its optimum in the last solve, `(levels)`.
    warm_soft: Vec<Vec<(usize, Bound)>>,
    /// Rows released by a warm start, to hold again if it fails, `(n)` capacity.
    released: Vec<(usize, Bound)>,
    /// Rows a warm start holds again, added as one block, `(total inequality rows)` capacity.
    to_hold: Vec<(usize, Bound)>,
    /// Whether the warm-start lists come from a solve.
    has_warm: bool,
    /// Iterations of the current solve.
    iterations: usize,
    /// The result.
    solution: Solution,
}

impl Solver {
    /// Allocates a solver for `n` variables and levels of the given row capacities.
    pub fn new(n: usize, capacities: &[LevelCapacity]) -> Self {
        let mut offsets = Vec::with_capacity(capacities.len() + 1);
        offsets.push(0);
        for c in capacities {
            offsets.push(offsets.last().copied().unwrap_or(0) + c.inequalities);
        }
        let total_ineq = *offsets.last().unwrap_or(&0);
        let total_eq: usize = capacities.iter().map(|c| c.equalities).sum();
        let max_eq = capacities.iter().map(|c| c.equalities).max().unwrap_or(0);
        let max_ineq = capacities.iter().map(|c| c.inequalities).max().unwrap_or(0);
        let max_rows = capacities
            .iter()
            .map(|c| c.equalities + c.inequalities)
            .max()
            .unwrap_or(0);
        let levels = capacities
            .iter()
            .map(|c| LevelReport {
                slack_norm: 0.0,
                active: Vec::with_capacity(c.inequalities),
                conflicts: Vec::with_capacity(n),
            })
            .collect();
        Solver {
            n,
            capacities: capacities.to_vec(),
            offsets,
            settings: Settings::default(),
            factor: Factor::new(n, max_rows.max(1)),
            ls: LeastSquares::new(max_rows.max(1), n),
            jz: vec![0.0; max_rows.max(1) * n],
            jz_source: None,
            jz_rows: Vec::with_capacity(max_rows.max(1)),
            soft_now: Vec::with_capacity(max_rows.max(1)),
            added: vec![false; max_rows.max(1)],
            cp: vec![0.0; total_ineq],
            eq_ap: vec![0.0; max_eq],
            kinks: Vec::with_capacity(2 * max_ineq),
            cx: vec![0.0; total_ineq],
            state: vec![RowState::Pending; total_ineq],
            row_norm: vec![0.0; total_ineq],
            x: vec![0.0; n],
            x0: vec![0.0; n],
            x_save: vec![0.0; n],
            p: vec![0.0; n],
            g: vec![0.0; n],
            g_scale: 0.0,
            zero_slack: false,
            mu: 0.0,
            mu_open: false,
            d: vec![0.0; n],
            dz: vec![0.0; n],
            nu: vec![0.0; n],
            skipped: Vec::with_capacity(total_eq + total_ineq),
            warm_held: (0..=capacities.len())
                .map(|_| Vec::with_capacity(total_ineq))
                .collect(),
            warm_soft: capacities
                .iter()
                .map(|c| Vec::with_capacity(c.inequalities))
                .collect(),
            released: Vec::with_capacity(n),
            to_hold: Vec::with_capacity(total_ineq),
            has_warm: false,
            iterations: 0,
            solution: Solution {
                x: vec![0.0; n],
                levels,
                iterations: 0,
                warm_start: WarmStartReport::default(),
                adaptive_damped: 0,
                status: Status::Optimal,
            },
        }
    }

    /// Allocates a solver for the sizes of `problem`.
    pub fn for_problem(problem: &Problem) -> Self {
        Solver::new(problem.n(), &problem.capacities())
    }

    /// The options.
    pub fn settings(&self) -> Settings {
        self.settings
    }

    /// Changes the options.
    pub fn set_settings(&mut self, settings: Settings) {
        self.settings = settings;
    }

    /// Forgets the active set of the previous solve, so that the next one starts cold.
    pub fn forget_active_set(&mut self) {
        self.has_warm = false;
    }

    /// The result of the last solve.
    pub fn solution(&self) -> &Solution {
        &self.solution
    }

    /// Solves `problem`, which must have the sizes the solver was built for (otherwise the
    /// status is [`Status::InvalidInput`] with [`Defect::Shape`]). Allocates nothing.
    pub fn solve(&mut self, problem: &Problem) -> &Solution {
        self.iterations = 0;
        self.solution.warm_start = WarmStartReport::default();
        for report in &mut self.solution.levels {
            report.conflicts.clear();
            report.active.clear();
            report.slack_norm = 0.0;
        }
        if let Some(defect) = self.shape_defect(problem).or_else(|| problem.defect()) {
            self.solution.x.fill(0.0);
            self.solution.iterations = 0;
            self.solution.status = Status::InvalidInput(defect);
            return &self.solution;
        }
        for (k, level) in problem.levels.iter().enumerate() {
            let c = &level.inequalities.c;
            for i in 0..c.rows() {
                self.row_norm[self.offsets[k] + i] = norm(c.row(i));
            }
        }
        self.factor.reset();
        self.jz_source = None;
        // A warm start begins at the previous solution: on a slightly changed problem the
        // remembered working sets then land near it, and the levels whose optimum is not a point
        // keep it. A damped level depends on where the levels above end, so it starts from zero.
        let warm = self.settings.warm_start && self.has_warm;
        if warm && problem.levels.iter().all(|level| level.damping == 0.0) {
            self.x.copy_from_slice(&self.solution.x);
        } else {
            self.x.fill(0.0);
        }
        self.state.fill(RowState::Pending);
        self.skipped.clear();
        self.solution.adaptive_damped = 0;
        let levels = problem.levels.len();
        let mut status = Status::Optimal;
        for k in 0..levels {
            if !self.search(problem, Objective::Level(k)) {
                status = Status::IterationLimit { level: k };
                break;
            }
            self.fix_level(problem, k);
        }
        if status == Status::Optimal
            && problem.regularization != Regularization::Off
            && !self.search(problem, Objective::Regularization)
        {
            status = Status::IterationLimit { level: levels };
        }
        self.has_warm = true;
        if status == Status::Optimal {
            self.keep_final_objective_rows();
        }
        self.report(problem);
        self.solution.iterations = self.iterations;
        self.solution.status = status;
        &self.solution
    }

    /// Keeps, in the rows remembered in each level's objective, only those still at their
    /// bound at the end of the solve: violated (fixed), or held at that bound by a level below.
    /// A row that a level aimed at and a level below moved off its bound lies inside its bounds
    /// at the optimum, where the next solve starts: on a slightly changed problem the search
    /// does not need it, and guessing it would drag the iterate onto its bound for the levels
    /// below to drag it back.
    fn keep_final_objective_rows(&mut self) {
        let state = &self.state;
        for soft in &mut self.warm_soft {
            soft.retain(|&(index, bound)| {
                matches!(state[index], RowState::Fixed)
                    || state[index] == RowState::Hard(Some(bound))
            });
        }
    }

    fn shape_defect(&self, problem: &Problem) -> Option<Defect> {
        let fits = problem.n() == self.n
            && problem.levels.len() == self.capacities.len()
            && problem
                .levels
                .iter()
                .zip(&self.capacities)
                .all(|(level, cap)| {
                    level.equalities.rows() <= cap.equalities
                        && level.inequalities.rows() <= cap.inequalities
                        && level.equalities.a.cols() == self.n
                        && level.inequalities.c.cols() == self.n
                });
        (!fits).then_some(Defect::Shape)
    }

    /// Coefficients of a row of the problem.
    fn row(problem: &Problem, r: RowRef) -> &[f64] {
        let level = &problem.levels[r.level];
        match r.kind {
            RowKind::Equality => level.equalities.a.row(r.row),
            RowKind::Inequality => level.inequalities.c.row(r.row),
        }
    }

    /// Level and row of a global inequality index.
    fn owner(&self, index: usize) -> (usize, usize) {
        let level = self.offsets.partition_point(|&o| o <= index) - 1;
        (level, index - self.offsets[level])
    }

    /// Adds the global inequality row `index` at `bound` to the working set, and marks it held
    /// when the factorisation takes it (a row dependent on the held ones is not added).
    fn hold(&mut self, problem: &Problem, index: usize, bound: Bound) {
        let (level, row) = self.owner(index);
        let coefficients = problem.levels[level].inequalities.c.row(row);
        if self.factor.add(coefficients, Tag::Held { index, bound }) {
            self.state[index] = RowState::Hard(Some(bound));
        }
    }

    /// Value of a bound of a global inequality row.
    fn bound_value(problem: &Problem, level: usize, row: usize, bound: Bound) -> f64 {
        let ineq = &problem.levels[level].inequalities;
        match bound {
            Bound::Lower => ineq.lower[row],
            Bound::Upper => ineq.upper[row],
        }
    }

    /// Number of levels whose inequality rows a search on `objective` tests: those above and its
    /// own.
    fn tested_levels(problem: &Problem, objective: Objective) -> usize {
        match objective {
            Objective::Level(k) => k + 1,
            Objective::Regularization => problem.levels.len(),
        }
    }

    /// `C x` of the inequality rows of the levels that a search on `objective` tests.
    fn refresh_cx(&mut self, problem: &Problem, objective: Objective) {
        self.refresh_cx_levels(problem, 0..Self::tested_levels(problem, objective));
    }

    /// `C x` of the inequality rows of the levels `levels`.
    fn refresh_cx_levels(&mut self, problem: &Problem, levels: std::ops::Range<usize>) {
        for k in levels {
            let ineq = &problem.levels[k].inequalities;
            let at = self.offsets[k];
            let cx = &mut self.cx[at..at + ineq.rows()];
            dot_rows(cx, ineq.c.as_slice(), self.n, 0, &self.x);
        }
    }

    /// `x += α p`, with `C x += α C p` from the ratio test (or afresh when it computed no
    /// `C p`).
    fn take_step(&mut self, problem: &Problem, objective: Objective, alpha: f64, tested: bool) {
        axpy(alpha, &self.p, &mut self.x);
        if !tested {
            self.refresh_cx(problem, objective);
            return;
        }
        for k in 0..Self::tested_levels(problem, objective) {
            let at = self.offsets[k];
            let rows = problem.levels[k].inequalities.rows();
            axpy(alpha, &self.cp[at..at + rows], &mut self.cx[at..at + rows]);
        }
    }

    /// One active-set search; `false` when the iteration cap is hit.
    fn search(&mut self, problem: &Problem, objective: Objective) -> bool {
        self.x0.copy_from_slice(&self.x);
        (self.mu, self.mu_open) = match objective {
            Objective::Level(k) => {
                let level = &problem.levels[k];
                let open = level.damping == 0.0 && level.adaptive_damping.is_some();
                (level.damping, open)
            }
            Objective::Regularization => (0.0, false),
        };
        // The search above kept `C x` of its levels current, and `x` has not moved since: only
        // the rows of a new level need it.
        match objective {
            Objective::Level(k) => self.refresh_cx_levels(problem, k..k + 1),
            Objective::Regularization => {}
        }
        if let Objective::Level(k) = objective {
            let rows = problem.levels[k].inequalities.rows();
            for i in 0..rows {
                self.state[self.offsets[k] + i] = RowState::Soft(None);
            }
            self.update_soft(problem, objective);
        }
        let mut at_minimum = false;
        if self.settings.warm_start && self.has_warm {
            match self.warm_jump(problem, objective) {
                Some(at) => at_minimum = at,
                None => return false,
            }
        }
        let mut degenerate = false;
        loop {
            if !at_minimum {
                if self.iterations >= self.settings.max_iterations {
                    return false;
                }
                self.iterations += 1;
                self.direction(problem, objective);
                let (mut alpha, block, tested, hard) = self.ratio_test(problem, objective);
                let mut reached = None;
                if let (Some(Block::Soft(..)), Objective::Level(k)) = (block, objective) {
                    // Past the first row of the level that the step makes violated, the
                    // objective may still fall: go on to its minimum along `p`, up to the first
                    // row of a level above. The row that stopped the step joins the objective
                    // as before, and a row above reached at the end joins the working set.
                    let hard_alpha = hard.map_or(f64::INFINITY, |(h, _)| h);
                    let further = self.soft_line_search(problem, k, alpha, hard_alpha);
                    if further > alpha {
                        alpha = further;
                        if further == hard_alpha {
                            reached = hard.map(|(_, b)| b);
                        }
                    }
                }
                self.take_step(problem, objective, alpha, tested);
                let changed = self.update_soft(problem, objective);
                degenerate = alpha == 0.0;
                if let Some(Block::Hard(index, bound)) = reached {
                    self.hold(problem, index, bound);
                }
                match block {
                    Some(Block::Hard(index, bound)) => {
                        self.hold(problem, index, bound);
                        continue;
                    }
                    Some(Block::Soft(index, bound)) => {
                        self.state[index] = RowState::Soft(Some(bound));
                        continue;
                    }
                    None if changed => continue,
                    None => {}
                }
            }
            self.gradient(problem, objective);
            self.factor.multipliers(&self.g, &mut self.nu);
            match self.release_candidate(degenerate) {
                None => {
                    self.converged(problem, objective);
                    return true;
                }
                Some(position) => {
                    if self.iterations >= self.settings.max_iterations {
                        return false;
                    }
                    self.iterations += 1;
                    if let Tag::Held { index, .. } = self.factor.tags()[position] {
                        self.state[index] = RowState::Hard(None);
                    }
                    self.factor.remove(position);
                    self.readd_skipped(problem);
                    at_minimum = false;
                }
            }
        }
    }

    /// Re-classifies the current level's rows at `x`; returns whether any changed.
    fn update_soft(&mut self, problem: &Problem, objective: Objective) -> bool {
        let Objective::Level(k) = objective else {
            return false;
        };
        let ineq = &problem.levels[k].inequalities;
        let mut changed = false;
        for i in 0..ineq.rows() {
            let index = self.offsets[k] + i;
            let RowState::Soft(current) = self.state[index] else {
                continue;
            };
            let v = self.cx[index];
            let (l, u) = (ineq.lower[i], ineq.upper[i]);
            let tol_u = BOUND_TOL * (1.0 + u.abs());
            let tol_l = BOUND_TOL * (1.0 + l.abs());
            let next = if v > u + tol_u {
                Some(Bound::Upper)
            } else if v < l - tol_l {
                Some(Bound::Lower)
            } else if current == Some(Bound::Upper) && v >= u - tol_u {
                Some(Bound::Upper)
            } else if current == Some(Bound::Lower) && v <= l + tol_l {
                Some(Bound::Lower)
            } else {
                None
            };
            if next != current {
                self.state[index] = RowState::Soft(next);
                changed = true;
            }
        }
        changed
    }

    /// The least-squares step `p` of the objective in the null space of the rows held.
    fn direction(&mut self, problem: &Problem, objective: Objective) {
        let r = self.factor.nullity();
        if r == 0 {
            self.p.fill(0.0);
            return;
        }
        match objective {
            Objective::Level(k) => {
                let level = &problem.levels[k];
                let (eq, ineq) = (&level.equalities, &level.inequalities);
                let offset = self.offsets[k];
                self.soft_now.clear();
                for i in 0..ineq.rows() {
                    if matches!(self.state[offset + i], RowState::Soft(Some(_))) {
                        self.soft_now.push(i);
                    }
                }
                // After a row joins the working set, the same rows' projection is updated by
                // that row's reflection rather than formed again.
                let updated = match self.jz_source {
                    Some((source, since))
                        if source == objective && self.jz_rows == self.soft_now =>
                    {
                        let m = eq.rows() + self.soft_now.len();
                        self.factor.update_projection(since, m, &mut self.jz)
                    }
                    _ => false,
                };
                if !updated {
                    let rows = (0..eq.rows())
                        .map(|i| eq.a.row(i))
                        .chain(self.soft_now.iter().map(|&i| ineq.c.row(i)));
                    self.factor.project_rows(rows, &mut self.jz);
                    self.jz_rows.clear();
                    self.jz_rows.extend_from_slice(&self.soft_now);
                }
                self.jz_source = Some((objective, self.factor.version()));
                let (m, row_scale) = self.level_targets(problem, k);
                self.damped_step(m, r, row_scale);
                if self.mu_open {
                    // The first step of the level decides its adaptive damping from the
                    // smallest pivot of its projected rows; away from a singularity the strict
                    // step just taken stands.
                    self.mu_open = false;
                    let (sigma, scale) = (self.ls.min_pivot(), self.ls.max_pivot());
                    let mu = level
                        .adaptive_damping
                        .map_or(0.0, |law| law.damping(sigma, scale));
                    if mu > 0.0 {
                        self.mu = mu;
                        self.solution.adaptive_damped += 1;
                        self.level_targets(problem, k);
                        self.damped_step(m, r, row_scale);
                    }
                }
            }
            Objective::Regularization => {
                match &problem.regularization {
                    Regularization::Target(t) => {
                        for (di, (a, b)) in self.d.iter_mut().zip(t.iter().zip(&self.x)) {
                            *di = a - b;
                        }
                    }
                    _ => {
                        for (di, b) in self.d.iter_mut().zip(&self.x) {
                            *di = -b;
                        }
                    }
                }
                self.factor.full_to_null(&self.d, &mut self.dz);
            }
        }
        self.factor.null_to_full(&self.dz[..r], &mut self.p);
    }

    /// Writes the targets `e = b − A x` of level `k`'s rows in the objective (equalities, then
    /// the inequalities at a bound) into the least-squares storage, with their projected rows
    /// from `jz`; returns their number and the largest norm of the rows before projection.
    fn level_targets(&mut self, problem: &Problem, k: usize) -> (usize, f64) {
        let level = &problem.levels[k];
        let (eq, ineq) = (&level.equalities, &level.inequalities);
        let offset = self.offsets[k];
        let mut m = 0;
        let mut row_scale = 0.0f64;
        for i in 0..eq.rows() {
            self.ls.e[m] = eq.b[i] - dot(eq.a.row(i), &self.x);
            row_scale = row_scale.max(norm(eq.a.row(i)));
            m += 1;
        }
        for i in 0..ineq.rows() {
            if let RowState::Soft(Some(bound)) = self.state[offset + i] {
                let target = Self::bound_value(problem, k, i, bound);
                self.ls.e[m] = target - dot(ineq.c.row(i), &self.x);
                row_scale = row_scale.max(self.row_norm[offset + i]);
                m += 1;
            }
        }
        let r = self.factor.nullity();
        self.ls.j[..m * r].copy_from_slice(&self.jz[..m * r]);
        (m, row_scale)
    }

    /// The least-squares step `dz` of the `m` rows in the storage, damped by the level's `μ`
    /// towards `x₀` (the optimum of the levels above) when it is positive.
    fn damped_step(&mut self, m: usize, r: usize, row_scale: f64) {
        let mu = self.mu;
        if mu > 0.0 {
            for (di, (a, b)) in self.d.iter_mut().zip(self.x0.iter().zip(&self.x)) {
                *di = a - b;
            }
            self.factor.full_to_null(&self.d, &mut self.dz);
            self.d[..r].copy_from_slice(&self.dz[..r]);
        }
        self.ls.solve(m, r, mu, &self.d, row_scale, &mut self.dz);
    }

    /// Gradient `g` of the current objective at `x`.
    fn gradient(&mut self, problem: &Problem, objective: Objective) {
        match objective {
            Objective::Level(k) => {
                let level = &problem.levels[k];
                let (eq, ineq) = (&level.equalities, &level.inequalities);
                let mu2 = self.mu * self.mu;
                let mut scale = 0.0;
                for (gi, (a, b)) in self.g.iter_mut().zip(self.x.iter().zip(&self.x0)) {
                    *gi = mu2 * (a - b);
                    scale += gi.abs();
                }
                let (mut slack, mut targets) = (0.0, 0.0f64);
                for i in 0..eq.rows() {
                    let w = dot(eq.a.row(i), &self.x) - eq.b[i];
                    axpy(w, eq.a.row(i), &mut self.g);
                    scale += w.abs() * norm(eq.a.row(i));
                    slack += w * w;
                    targets = targets.max(eq.b[i].abs());
                }
                for i in 0..ineq.rows() {
                    let index = self.offsets[k] + i;
                    if let RowState::Soft(Some(bound)) = self.state[index] {
                        let target = Self::bound_value(problem, k, i, bound);
                        let w = dot(ineq.c.row(i), &self.x) - target;
                        axpy(w, ineq.c.row(i), &mut self.g);
                        scale += w.abs() * self.row_norm[index];
                        slack += w * w;
                        targets = targets.max(target.abs());
                    }
                }
                self.g_scale = scale;
                self.zero_slack = mu2 == 0.0 && slack.sqrt() <= ZERO_SLACK_TOL * (1.0 + targets);
            }
            Objective::Regularization => {
                self.g.copy_from_slice(&self.x);
                if let Regularization::Target(t) = &problem.regularization {
                    axpy(-1.0, t, &mut self.g);
                }
                self.g_scale = norm(&self.g);
                self.zero_slack = false;
            }
        }
    }

    /// Largest step `α ≤ 1` along `p` that no satisfied row crosses, the row that stops it,
    /// whether `C p` was computed, and the step at which a row of a level above blocks, however
    /// long (infinite when none does).
    fn ratio_test(
        &mut self,
        problem: &Problem,
        objective: Objective,
    ) -> (f64, Option<Block>, bool, Option<(f64, Block)>) {
        let pn = norm(&self.p);
        let mut alpha = 1.0;
        let mut block = None;
        let mut hard = None;
        if pn <= NOISE_STEP * (1.0 + norm_inf(&self.x)) {
            return (alpha, block, false, hard);
        }
        let (above, current) = match objective {
            Objective::Level(k) => (k, Some(k)),
            Objective::Regularization => (problem.levels.len(), None),
        };
        let levels = (0..above).chain(current);
        for k in levels {
            let ineq = &problem.levels[k].inequalities;
            let at = self.offsets[k];
            dot_rows(
                &mut self.cp[at..at + ineq.rows()],
                ineq.c.as_slice(),
                self.n,
                0,
                &self.p,
            );
            for i in 0..ineq.rows() {
                let index = self.offsets[k] + i;
                let soft = match self.state[index] {
                    RowState::Hard(None) => false,
                    RowState::Soft(None) => true,
                    _ => continue,
                };
                let cp = self.cp[index];
                let threshold = STEP_TOL * self.row_norm[index] * pn;
                let (bound, limit) = if cp > threshold && ineq.upper[i].is_finite() {
                    (Bound::Upper, ineq.upper[i])
                } else if cp < -threshold && ineq.lower[i].is_finite() {
                    (Bound::Lower, ineq.lower[i])
                } else {
                    continue;
                };
                let a = ((limit - self.cx[index]) / cp).max(0.0);
                if !soft && hard.is_none_or(|(h, _)| a < h) {
                    hard = Some((a, Block::Hard(index, bound)));
                }
                if a < alpha {
                    alpha = a;
                    block = Some(if soft {
                        Block::Soft(index, bound)
                    } else {
                        Block::Hard(index, bound)
                    });
                }
            }
        }
        (alpha, block, true, hard)
    }

    /// Position of the held row to release: the most negative scaled multiplier, or after a
    /// degenerate step the lowest row index among the negative ones (Bland's rule).
    fn release_candidate(&self, degenerate: bool) -> Option<usize> {
        let gn = self.g_scale;
        if gn == 0.0 || self.zero_slack {
            return None;
        }
        let mut best: Option<(usize, usize, f64)> = None;
        for (position, tag) in self.factor.tags().iter().enumerate() {
            let Tag::Held { index, bound } = *tag else {
                continue;
            };
            let sign = match bound {
                Bound::Upper => 1.0,
                Bound::Lower => -1.0,
            };
            let lambda = sign * self.nu[position] * self.row_norm[index];
            if lambda >= -DUAL_TOL * gn {
                continue;
            }
            let better = match best {
                None => true,
                Some((_, best_index, best_lambda)) => {
                    if degenerate {
                        index < best_index
                    } else {
                        lambda < best_lambda
                    }
                }
            };
            if better {
                best = Some((position, index, lambda));
            }
        }
        best.map(|(position, _, _)| position)
    }

    /// Ends level `k`: its equality rows and violated inequality rows are fixed at their values,
    /// its satisfied inequality rows become hard for the levels below.
    fn fix_level(&mut self, problem: &Problem, k: usize) {
        let level = &problem.levels[k];
        let (eq, ineq) = (&level.equalities, &level.inequalities);
        let offset = self.offsets[k];
        let violated = |i: usize, x: &[f64]| {
            let v = dot(ineq.c.row(i), x);
            let (l, u) = (ineq.lower[i], ineq.upper[i]);
            v - u > FIX_TOL * (1.0 + u.abs()) || l - v > FIX_TOL * (1.0 + l.abs())
        };
        let in_objective = |state: RowState| matches!(state, RowState::Soft(Some(_)));
        let current = Some((Objective::Level(k), self.factor.version()));
        let z = self.factor.nullity();
        let reuse = self.jz_source == current && z > 0;
        if reuse {
            // The last step projected the objective rows on the current `Z`: the equalities
            // first, then the inequality rows in the objective, in index order.
            let (state, jz, x) = (&self.state, &self.jz, &self.x);
            let equalities = (0..eq.rows()).map(|i| {
                let r = RowRef {
                    level: k,
                    kind: RowKind::Equality,
                    row: i,
                };
                (eq.a.row(i), &jz[i * z..(i + 1) * z], Tag::Fixed(r))
            });
            let inequalities = (0..ineq.rows())
                .filter(|&i| in_objective(state[offset + i]))
                .enumerate()
                .filter(|&(_, i)| violated(i, x))
                .map(|(position, i)| {
                    let a = eq.rows() + position;
                    let r = RowRef {
                        level: k,
                        kind: RowKind::Inequality,
                        row: i,
                    };
                    (ineq.c.row(i), &jz[a * z..(a + 1) * z], Tag::Fixed(r))
                });
            self.factor
                .add_block(equalities.chain(inequalities), &mut self.added);
        }
        // Rows the block did not take (or all rows without a block) go one by one, in place of
        // a held row they depend on if need be.
        let mut b = 0;
        for i in 0..eq.rows() {
            if !(reuse && self.added[b]) {
                self.fix_row(
                    problem,
                    RowRef {
                        level: k,
                        kind: RowKind::Equality,
                        row: i,
                    },
                );
            }
            b += 1;
        }
        for i in 0..ineq.rows() {
            let index = offset + i;
            let in_block = reuse && in_objective(self.state[index]);
            if violated(i, &self.x) {
                let taken = in_block && self.added[b];
                b += usize::from(in_block);
                self.state[index] = RowState::Fixed;
                if !taken {
                    self.fix_row(
                        problem,
                        RowRef {
                            level: k,
                            kind: RowKind::Inequality,
                            row: i,
                        },
                    );
                }
            } else {
                self.state[index] = RowState::Hard(None);
            }
        }
    }

    /// Fixes one row, in place of a held row it depends on if need be.
    fn fix_row(&mut self, problem: &Problem, r: RowRef) {
        match self
            .factor
            .add_or_swap(Self::row(problem, r), Tag::Fixed(r))
        {
            Added::Yes => {}
            Added::Swapped(Tag::Held { index, .. }) => self.state[index] = RowState::Hard(None),
            Added::Lost(Tag::Held { index, bound }) => {
                let (level, row) = self.owner(index);
                let c = problem.levels[level].inequalities.c.row(row);
                if !self.factor.add(c, Tag::Held { index, bound }) {
                    self.state[index] = RowState::Hard(None);
                }
                self.skipped.push(r);
            }
            Added::Swapped(Tag::Fixed(_)) | Added::Lost(Tag::Fixed(_)) | Added::Dependent => {
                self.skipped.push(r);
            }
        }
    }

    /// After a release, fixes the rows that the released row made independent again.
    fn readd_skipped(&mut self, problem: &Problem) {
        let mut i = 0;
        while i < self.skipped.len() {
            let r = self.skipped[i];
            if self.factor.add(Self::row(problem, r), Tag::Fixed(r)) {
                self.skipped.swap_remove(i);
            } else {
                i += 1;
            }
        }
    }
}
