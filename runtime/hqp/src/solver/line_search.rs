//! The exact line search of a level's step on its piecewise-quadratic objective: a step that
//! crosses the level's own satisfied inequality rows goes on past them to the minimum along
//! its direction, instead of stopping at the first one.
//!
//! Along `x + α p`, level `k`'s objective is `φ(α) = ½ Σ (aᵢ·x + α aᵢ·p − bᵢ)² + ½ Σ
//! dist(cⱼ·x + α cⱼ·p, [lⱼ, uⱼ])² + ½ μ² ‖x + α p − x₀‖²`: convex and piecewise quadratic, with
//! a kink where a row of the level reaches a bound. Its derivative is piecewise linear and
//! nondecreasing, so the minimum over an interval is found by a bisection over the sorted kinks
//! and one linear solve on the segment where the derivative changes sign (the exact line search
//! of the finite Newton method, Mangasarian 2002, on the level's least-squares objective).

use super::{RowState, Solver};
use crate::kernels::{dot, dot_rows};
use crate::Problem;

/// The linear piece `φ'(α) = a + b α` of the derivative of a level's objective on one segment.
#[derive(Clone, Copy, Debug)]
struct Piece {
    /// `φ'(0)` of the piece.
    a: f64,
    /// Slope of the piece, `≥ 0`.
    b: f64,
}

impl Solver {
    /// The minimiser of level `k`'s objective along `x + α p` over `[lo, hi]` (`hi` may be
    /// infinite): `lo` is the step at which the first satisfied row of the level starts to be
    /// violated, `hi` the step at which a row of a level above blocks. Needs `C p` and `C x` of
    /// the level's rows in `cp` and `cx` (the ratio test computed them). Returns `lo` when the
    /// objective does not decrease past it.
    pub(super) fn soft_line_search(
        &mut self,
        problem: &Problem,
        k: usize,
        lo: f64,
        hi: f64,
    ) -> f64 {
        let level = &problem.levels[k];
        let (eq, ineq) = (&level.equalities, &level.inequalities);
        // The parts that have no kink: the equality rows and the damping.
        let (mut a0, mut b0) = (0.0, 0.0);
        let rows = eq.rows();
        dot_rows(&mut self.eq_ap[..rows], eq.a.as_slice(), self.n, 0, &self.p);
        for i in 0..rows {
            let s = self.eq_ap[i];
            a0 += (dot(eq.a.row(i), &self.x) - eq.b[i]) * s;
            b0 += s * s;
        }
        let mu2 = self.mu * self.mu;
        if mu2 > 0.0 {
            for ((xi, x0i), pi) in self.x.iter().zip(&self.x0).zip(&self.p) {
                a0 += mu2 * (xi - x0i) * pi;
                b0 += mu2 * pi * pi;
            }
        }
        let base = Piece { a: a0, b: b0 };
        // The kinks strictly inside the interval, sorted.
        let offset = self.offsets[k];
        self.kinks.clear();
        for i in 0..ineq.rows() {
            let index = offset + i;
            if !matches!(self.state[index], RowState::Soft(_)) {
                continue;
            }
            let s = self.cp[index];
            if s == 0.0 {
                continue;
            }
            for bound in [ineq.lower[i], ineq.upper[i]] {
                if bound.is_finite() {
                    let t = (bound - self.cx[index]) / s;
                    if t > lo && t < hi {
                        self.kinks.push(t);
                    }
                }
            }
        }
        self.kinks.sort_unstable_by(f64::total_cmp);
        // Segment `j` runs from corner `j` to corner `j + 1`: `lo`, the kinks, then `hi`.
        let segments = self.kinks.len() + 1;
        let corner = |kinks: &[f64], j: usize| {
            if j == 0 {
                lo
            } else if j <= kinks.len() {
                kinks[j - 1]
            } else {
                hi
            }
        };
        // The first segment at whose end the derivative is not negative; the derivative at the
        // segments' ends grows with the segment, so a bisection finds it.
        let (mut first, mut past) = (0, segments);
        while first < past {
            let j = (first + past) / 2;
            let (start, end) = (corner(&self.kinks, j), corner(&self.kinks, j + 1));
            let piece = self.piece(problem, k, base, start, end);
            let rises = if end.is_finite() {
                piece.a + piece.b * end >= 0.0
            } else {
                piece.b > 0.0 || piece.a >= 0.0
            };
            if rises {
                past = j;
            } else {
                first = j + 1;
            }
        }
        if first == segments {
            // The objective falls all the way to `hi`.
            return if hi.is_finite() { hi } else { lo };
        }
        let (start, end) = (corner(&self.kinks, first), corner(&self.kinks, first + 1));
        let piece = self.piece(problem, k, base, start, end);
        if piece.b > 0.0 {
            (-piece.a / piece.b).clamp(start, end)
        } else {
            start
        }
    }

    /// The linear piece of the derivative of level `k`'s objective on the segment `[start,
    /// end]`, which no kink crosses: `base` plus the level's inequality rows violated inside it.
    fn piece(&self, problem: &Problem, k: usize, base: Piece, start: f64, end: f64) -> Piece {
        let ineq = &problem.levels[k].inequalities;
        let inside = if end.is_finite() {
            0.5 * (start + end)
        } else {
            2.0 * start + 1.0
        };
        let mut piece = base;
        let offset = self.offsets[k];
        for i in 0..ineq.rows() {
            let index = offset + i;
            if !matches!(self.state[index], RowState::Soft(_)) {
                continue;
            }
            let (v, s) = (self.cx[index], self.cp[index]);
            let w = v + inside * s;
            let bound = if w > ineq.upper[i] {
                ineq.upper[i]
            } else if w < ineq.lower[i] {
                ineq.lower[i]
            } else {
                continue;
            };
            piece.a += (v - bound) * s;
            piece.b += s * s;
        }
        piece
    }
}

#[cfg(test)]
mod tests {
    use super::super::{RowState, Solver};
    use crate::kernels::dot;
    use crate::{LevelCapacity, Problem};

    /// Agreement of the line search's objective value with the reference minimiser's,
    /// relative to `1 + φ`: the reference's own accuracy is about `1e-14` of `φ`.
    const VALUE_TOL: f64 = 1e-10;
    /// Golden-section steps of the reference: the bracket shrinks by `0.618` per step.
    const GOLDEN_STEPS: usize = 200;

    /// A xorshift64* generator: deterministic, seeded, dependency-free.
    struct Rng(u64);

    impl Rng {
        fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            let bits = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
            lo + (hi - lo) * ((bits >> 11) as f64 / (1u64 << 53) as f64)
        }
    }

    /// Level 0's objective at `x + α p`, written directly from its definition.
    fn phi(problem: &Problem, solver: &Solver, alpha: f64) -> f64 {
        let level = &problem.levels[0];
        let point: Vec<f64> = (solver.x.iter().zip(&solver.p))
            .map(|(x, p)| x + alpha * p)
            .collect();
        let mut value = 0.0;
        for i in 0..level.equalities.rows() {
            let w = dot(level.equalities.a.row(i), &point) - level.equalities.b[i];
            value += 0.5 * w * w;
        }
        let ineq = &level.inequalities;
        for i in 0..ineq.rows() {
            let v = dot(ineq.c.row(i), &point);
            let w = (v - ineq.upper[i]).max(ineq.lower[i] - v).max(0.0);
            value += 0.5 * w * w;
        }
        let mu2 = solver.mu * solver.mu;
        for (a, b) in point.iter().zip(&solver.x0) {
            value += 0.5 * mu2 * (a - b) * (a - b);
        }
        value
    }

    /// The minimiser of the convex `φ` on `[lo, hi]` by golden-section search: an independent
    /// reference that knows nothing of the kinks.
    fn golden(problem: &Problem, solver: &Solver, mut lo: f64, mut hi: f64) -> f64 {
        let ratio = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..GOLDEN_STEPS {
            let a = hi - ratio * (hi - lo);
            let b = lo + ratio * (hi - lo);
            if phi(problem, solver, a) <= phi(problem, solver, b) {
                hi = b;
            } else {
                lo = a;
            }
        }
        0.5 * (lo + hi)
    }

    #[test]
    fn the_step_reaches_the_minimum_of_the_piecewise_quadratic_objective() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let (n, equalities, inequalities) = (6, 2, 10);
        let caps = [LevelCapacity {
            equalities,
            inequalities,
        }];
        let mut past_first_kink = 0;
        for seed in 0..300 {
            let mut problem = Problem::new(n, &caps);
            let level = &mut problem.levels[0];
            level.equalities.set_rows(seed % (equalities + 1));
            for i in 0..equalities {
                let row: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
                level.equalities.set_row(i, &row, rng.uniform(-1.0, 1.0));
            }
            for i in 0..inequalities {
                let row: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
                let lower = rng.uniform(-1.0, 0.5);
                let upper = lower + rng.uniform(0.0, 1.0);
                // Some sides absent, some rows equal-bounded.
                let lower = (i % 4 != 1).then_some(lower);
                let upper = (i % 4 != 2).then_some(if i % 5 == 3 {
                    lower.unwrap_or(upper)
                } else {
                    upper
                });
                level.inequalities.set_row(i, &row, lower, upper);
            }
            let mut solver = Solver::for_problem(&problem);
            solver.x = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
            solver.p = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
            solver.x0 = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
            solver.mu = if seed % 3 == 0 {
                rng.uniform(0.0, 0.5)
            } else {
                0.0
            };
            let ineq = &problem.levels[0].inequalities;
            for i in 0..ineq.rows() {
                solver.cx[i] = dot(ineq.c.row(i), &solver.x);
                solver.cp[i] = dot(ineq.c.row(i), &solver.p);
                solver.state[i] = RowState::Soft(None);
            }
            let lo = if seed % 2 == 0 {
                0.0
            } else {
                rng.uniform(0.0, 0.5)
            };
            let hi = if seed % 4 == 1 {
                lo + rng.uniform(0.0, 2.0)
            } else {
                f64::INFINITY
            };
            // A descent direction at `lo`, mostly: the search then has somewhere to go.
            if phi(&problem, &solver, lo + 1e-6) > phi(&problem, &solver, lo) {
                for i in 0..n {
                    solver.p[i] = -solver.p[i];
                }
                for i in 0..ineq.rows() {
                    solver.cp[i] = -solver.cp[i];
                }
            }
            let alpha = solver.soft_line_search(&problem, 0, lo, hi);
            assert!(
                alpha >= lo && alpha <= hi,
                "seed {seed}: {alpha} outside [{lo}, {hi}]"
            );
            let reference = golden(&problem, &solver, lo, hi.min(lo + 1e3));
            let (found, best) = (
                phi(&problem, &solver, alpha),
                phi(&problem, &solver, reference),
            );
            assert!(
                found - best <= VALUE_TOL * (1.0 + best),
                "seed {seed}: φ({alpha}) = {found} above φ({reference}) = {best}"
            );
            past_first_kink += usize::from(alpha > lo);
        }
        // The search went past its start on most problems: the test is not vacuous.
        assert!(past_first_kink > 150, "{past_first_kink}");
    }
}
