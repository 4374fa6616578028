//! The per-level results of a solve: slack norms, active rows, conflicts, and the lists that
//! warm-start the next solve.

use super::{Objective, RowState, Solver, CONFLICT_TOL, FIX_TOL, SLACK_TOL};
use crate::factor::Tag;
use crate::kernels::{dot, norm, norm_inf};
use crate::{ActiveRow, Bound, Conflict, Problem, RowKind, RowRef};

impl Solver {
    /// Records the conflicts of an infeasible level and the warm-start lists at its optimum.
    pub(super) fn converged(&mut self, problem: &Problem, objective: Objective) {
        let slot = match objective {
            Objective::Level(k) => k,
            Objective::Regularization => problem.levels.len(),
        };
        let held = &mut self.warm_held[slot];
        held.clear();
        for tag in self.factor.tags() {
            if let Tag::Held { index, bound } = *tag {
                held.push((index, bound));
            }
        }
        let Objective::Level(k) = objective else {
            return;
        };
        let soft = &mut self.warm_soft[k];
        soft.clear();
        let rows = problem.levels[k].inequalities.rows();
        for i in 0..rows {
            if let RowState::Soft(Some(bound)) = self.state[self.offsets[k] + i] {
                soft.push((self.offsets[k] + i, bound));
            }
        }
        let (slack, scale) = self.level_slack(problem, k);
        if slack <= SLACK_TOL * (1.0 + scale) {
            return;
        }
        let gn = self.g_scale;
        let conflicts = &mut self.solution.levels[k].conflicts;
        for (position, tag) in self.factor.tags().iter().enumerate() {
            let row = match *tag {
                Tag::Fixed(r) => r,
                Tag::Held { index, .. } => {
                    let level = self.offsets.partition_point(|&o| o <= index) - 1;
                    RowRef {
                        level,
                        kind: RowKind::Inequality,
                        row: index - self.offsets[level],
                    }
                }
            };
            let weight = self.nu[position].abs() * norm(Self::row(problem, row));
            if weight > CONFLICT_TOL * gn {
                conflicts.push(Conflict { row, weight });
            }
        }
        conflicts.sort_unstable_by(|a, b| b.weight.total_cmp(&a.weight).then(a.row.cmp(&b.row)));
    }

    /// Slack norm of level `k` at `x`, and the largest target magnitude as its scale. Reads
    /// `C x` of the level's inequality rows from `cx`, which must be current.
    pub(super) fn level_slack(&self, problem: &Problem, k: usize) -> (f64, f64) {
        let level = &problem.levels[k];
        let (eq, ineq) = (&level.equalities, &level.inequalities);
        let mut sum = 0.0;
        let mut scale = norm_inf(&eq.b[..eq.rows()]);
        for i in 0..eq.rows() {
            let w = dot(eq.a.row(i), &self.x) - eq.b[i];
            sum += w * w;
        }
        for i in 0..ineq.rows() {
            let v = self.cx[self.offsets[k] + i];
            let w = (v - ineq.upper[i]).max(ineq.lower[i] - v).max(0.0);
            sum += w * w;
            for b in [ineq.lower[i], ineq.upper[i]] {
                if b.is_finite() {
                    scale = scale.max(b.abs());
                }
            }
        }
        (sum.sqrt(), scale)
    }

    /// Fills the solution from the final iterate.
    pub(super) fn report(&mut self, problem: &Problem) {
        self.solution.x.copy_from_slice(&self.x);
        // C x of every level afresh, for the slacks and the active rows.
        self.refresh_cx(problem, Objective::Regularization);
        for k in 0..problem.levels.len() {
            let (slack, _) = self.level_slack(problem, k);
            let ineq = &problem.levels[k].inequalities;
            let report = &mut self.solution.levels[k];
            report.slack_norm = slack;
            for i in 0..ineq.rows() {
                let v = self.cx[self.offsets[k] + i];
                let (l, u) = (ineq.lower[i], ineq.upper[i]);
                let bound = if v >= u - FIX_TOL * (1.0 + u.abs()) {
                    Some(Bound::Upper)
                } else if v <= l + FIX_TOL * (1.0 + l.abs()) {
                    Some(Bound::Lower)
                } else {
                    None
                };
                if let Some(bound) = bound {
                    report.active.push(ActiveRow { row: i, bound });
                }
            }
        }
    }
}
