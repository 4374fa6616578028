//! Warm start of a level's search from the working set of the previous solve, repaired when
//! it crosses rows of the levels above.

use super::{Objective, RowState, Solver, FEAS_TOL};
use crate::factor::Tag;
use crate::kernels::{axpy, dot};
use crate::{Bound, Problem};

/// Rounds of repair of a warm start whose jump violates rows of the levels above: the violated
/// rows join the working set and the jump is taken again.
const WARM_REPAIRS: usize = 3;

/// Relative distance to its bound, at the start of a search, beyond which a row held at the
/// optimum of the level in the last solve is not held again: a level below moved the solution
/// off it, and holding it would drag the iterate back onto the bound.
const WARM_NEAR: f64 = 1e-2;

impl Solver {
    /// Tries the working set of the previous solve: releases the held rows it does not hold,
    /// holds its rows at their bounds, takes the least-squares step, and keeps the result when it
    /// satisfies every row of the levels above. When it does not, the rows it crosses are held
    /// too and the jump is taken again (at most [`WARM_REPAIRS`] times) before the search falls
    /// back to its start point. Returns whether the iterate is then at the minimum of its working
    /// set, `None` at the cap.
    pub(super) fn warm_jump(&mut self, problem: &Problem, objective: Objective) -> Option<bool> {
        let (slot, above) = match objective {
            Objective::Level(k) => (k, k),
            Objective::Regularization => (problem.levels.len(), problem.levels.len()),
        };
        self.released.clear();
        // From the last row down: a removal rotates only the rows after it, and the rows released
        // are mostly the ones added last.
        for position in (0..self.factor.rank()).rev() {
            if let Tag::Held { index, bound } = self.factor.tags()[position] {
                if !self.warm_held[slot].contains(&(index, bound)) {
                    self.factor.remove(position);
                    self.state[index] = RowState::Hard(None);
                    self.released.push((index, bound));
                }
            }
        }
        if !self.released.is_empty() {
            self.readd_skipped(problem);
        }
        let base = self.factor.rank();
        self.to_hold.clear();
        for w in 0..self.warm_held[slot].len() {
            let (index, bound) = self.warm_held[slot][w];
            let (level, row) = self.owner(index);
            if level >= above || row >= problem.levels[level].inequalities.rows() {
                continue;
            }
            let value = Self::bound_value(problem, level, row, bound);
            if self.state[index] != RowState::Hard(None) || !value.is_finite() {
                continue;
            }
            // A row that the levels below moved well off its bound is not needed here either.
            if (self.cx[index] - value).abs() > WARM_NEAR * (1.0 + value.abs()) {
                continue;
            }
            self.to_hold.push((index, bound));
        }
        // One block, in the order of the list, as many as the block takes at a time.
        let chunk = self.added.len().min(self.factor.block_capacity()).max(1);
        for start in (0..self.to_hold.len()).step_by(chunk) {
            let end = (start + chunk).min(self.to_hold.len());
            let (offsets, levels) = (&self.offsets, &problem.levels);
            let rows = self.to_hold[start..end].iter().map(|&(index, bound)| {
                let level = offsets.partition_point(|&o| o <= index) - 1;
                let c = levels[level].inequalities.c.row(index - offsets[level]);
                (c, Tag::Held { index, bound })
            });
            self.factor.add_rows(rows, &mut self.added);
            for (i, &(index, bound)) in self.to_hold[start..end].iter().enumerate() {
                if self.added[i] {
                    self.state[index] = RowState::Hard(Some(bound));
                }
            }
        }
        let mut soft_guess = false;
        if let Objective::Level(k) = objective {
            for w in 0..self.warm_soft[k].len() {
                let (index, bound) = self.warm_soft[k][w];
                let row = index - self.offsets[k];
                if row < problem.levels[k].inequalities.rows()
                    && self.state[index] == RowState::Soft(None)
                    && Self::bound_value(problem, k, row, bound).is_finite()
                {
                    self.state[index] = RowState::Soft(Some(bound));
                    soft_guess = true;
                }
            }
        }
        let added = self.factor.rank() - base;
        if added == 0 && !soft_guess && self.released.is_empty() {
            self.solution.warm_start.accepted += 1;
            return Some(false);
        }
        if self.iterations >= self.settings.max_iterations {
            return None;
        }
        self.iterations += 1;
        self.x_save.copy_from_slice(&self.x);
        for round in 0..=WARM_REPAIRS {
            self.x.copy_from_slice(&self.x_save);
            // Onto the bounds of the added rows: T d = [0; bounds − C x], least norm.
            let rank = self.factor.rank();
            self.nu[..base].fill(0.0);
            for j in base..rank {
                if let Tag::Held { index, bound } = self.factor.tags()[j] {
                    let (level, row) = self.owner(index);
                    let c = problem.levels[level].inequalities.c.row(row);
                    self.nu[j] = Self::bound_value(problem, level, row, bound) - dot(c, &self.x);
                }
            }
            self.factor.range_step(&mut self.nu, &mut self.d);
            axpy(1.0, &self.d, &mut self.x);
            self.direction(problem, objective);
            axpy(1.0, &self.p, &mut self.x);
            self.refresh_cx(problem, objective);
            if self.satisfies_rows_above(problem, above) {
                let report = &mut self.solution.warm_start;
                if round == 0 {
                    report.accepted += 1;
                } else {
                    report.repaired += 1;
                }
                let changed = self.update_soft(problem, objective);
                return Some(!changed);
            }
            if round == WARM_REPAIRS || self.iterations >= self.settings.max_iterations {
                break;
            }
            // Repair: hold the rows that the jump violates at the bound they cross, and jump
            // again from the same point.
            if !self.hold_violated_rows(problem, above) {
                break;
            }
            self.iterations += 1;
        }
        self.solution.warm_start.rejected += 1;
        self.x.copy_from_slice(&self.x_save);
        self.refresh_cx(problem, objective);
        for j in base..self.factor.rank() {
            if let Tag::Held { index, .. } = self.factor.tags()[j] {
                self.state[index] = RowState::Hard(None);
            }
        }
        self.factor.truncate(base);
        for w in (0..self.released.len()).rev() {
            let (index, bound) = self.released[w];
            let (level, row) = self.owner(index);
            let c = problem.levels[level].inequalities.c.row(row);
            if self.factor.add(c, Tag::Held { index, bound }) {
                self.state[index] = RowState::Hard(Some(bound));
            }
        }
        if let Objective::Level(k) = objective {
            for i in 0..problem.levels[k].inequalities.rows() {
                self.state[self.offsets[k] + i] = RowState::Soft(None);
            }
            self.update_soft(problem, objective);
        }
        Some(false)
    }

    /// Adds to the working set, at the bound it crosses, every row of the levels above `above`
    /// that `x` violates and that is neither held nor fixed; returns whether any was added.
    fn hold_violated_rows(&mut self, problem: &Problem, above: usize) -> bool {
        let mut any = false;
        for k in 0..above {
            let ineq = &problem.levels[k].inequalities;
            for i in 0..ineq.rows() {
                let index = self.offsets[k] + i;
                if self.state[index] != RowState::Hard(None) {
                    continue;
                }
                let v = self.cx[index];
                let (l, u) = (ineq.lower[i], ineq.upper[i]);
                let bound = if v - u > FEAS_TOL * (1.0 + u.abs()) {
                    Bound::Upper
                } else if l - v > FEAS_TOL * (1.0 + l.abs()) {
                    Bound::Lower
                } else {
                    continue;
                };
                if self.factor.add(ineq.c.row(i), Tag::Held { index, bound }) {
                    self.state[index] = RowState::Hard(Some(bound));
                    any = true;
                }
            }
        }
        any
    }

    /// Whether `x` satisfies, within tolerance, every inequality row of the levels above `above`
    /// that is not fixed.
    fn satisfies_rows_above(&self, problem: &Problem, above: usize) -> bool {
        for k in 0..above {
            let ineq = &problem.levels[k].inequalities;
            for i in 0..ineq.rows() {
                if !matches!(self.state[self.offsets[k] + i], RowState::Hard(_)) {
                    continue;
                }
                let v = self.cx[self.offsets[k] + i];
                let (l, u) = (ineq.lower[i], ineq.upper[i]);
                if v - u > FEAS_TOL * (1.0 + u.abs()) || l - v > FEAS_TOL * (1.0 + l.abs()) {
                    return false;
                }
            }
        }
        true
    }
}
