//! The least-squares step of one level in the null space of the rows held above it.
//!
//! Undamped: `min ‖J dz − e‖` with the least-norm `dz`, through a complete orthogonal
//! decomposition `Π J H = [L₁₁ 0; L₂₁ 0]` (row-pivoted LQ; Golub and Van Loan, Matrix
//! Computations 2013, §5.4.2), so dependent and conflicting rows give the least-squares
//! residual instead of a blow-up. Damped by `μ > 0`: `min ‖J dz − e‖² + μ²‖dz − d‖²`, solved as
//! `dz = d + Jᵀ (J Jᵀ + μ² I)⁻¹ (e − J d)` with a Cholesky factorisation.

// Triangular solves and sweeps read as in the book with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::kernels::{axpy, dot, householder, reflect_row, reflect_rows};

/// Relative row norm under which the remaining rows of `J` count as dependent.
pub const LS_RANK_TOL: f64 = 1e-10;

/// Preallocated storage for the step of a level with at most `max_rows` rows on `n` variables.
#[derive(Clone, Debug)]
pub struct LeastSquares {
    /// `J`, row-major `(max_rows × n)` with row stride the null-space dimension; overwritten.
    pub j: Vec<f64>,
    /// `e`, `(max_rows)`; overwritten.
    pub e: Vec<f64>,
    /// Row permutation `Π`, `(max_rows)`.
    perm: Vec<usize>,
    /// Householder coefficients, `(n)`.
    tau: Vec<f64>,
    /// Diagonal of `L₁₁`, `(n)`.
    diag: Vec<f64>,
    /// Column-major copy of `[L₁₁; L₂₁]` for the rank-deficient case, `(max_rows × n)`.
    b: Vec<f64>,
    /// `J Jᵀ + μ² I`, `(max_rows × max_rows)`.
    gram: Vec<f64>,
    /// Scratch, `(max(max_rows, n))`.
    w: Vec<f64>,
    /// Squared norms of the remaining part of each row, downdated at each step, `(max_rows)`.
    norms: Vec<f64>,
    /// Squared norms of the rows before the decomposition, `(max_rows)`.
    norms0: Vec<f64>,
    /// Smallest pivot magnitude `|L_kk|` of the last undamped solve (infinite without rows).
    min_pivot: f64,
    /// Largest pivot magnitude of the last undamped solve, the first (zero without rows).
    max_pivot: f64,
}

impl LeastSquares {
    /// Allocates the storage.
    pub fn new(max_rows: usize, n: usize) -> Self {
        LeastSquares {
            j: vec![0.0; max_rows * n],
            e: vec![0.0; max_rows],
            perm: vec![0; max_rows],
            tau: vec![0.0; n],
            diag: vec![0.0; n],
            b: vec![0.0; max_rows * n],
            gram: vec![0.0; max_rows * max_rows],
            w: vec![0.0; max_rows.max(n)],
            norms: vec![0.0; max_rows],
            norms0: vec![0.0; max_rows],
            min_pivot: f64::INFINITY,
            max_pivot: 0.0,
        }
    }

    /// Solves for `dz (r)` given `J (m × r)` in `self.j` and `e (m)` in `self.e`, with damping
    /// `mu` towards `d (r)`. `row_scale` is the largest norm of the rows before their projection
    /// on the null space: a projected row much smaller than it is dependent on the rows held.
    /// Returns the numerical rank of `J` (`m` when damped).
    pub fn solve(
        &mut self,
        m: usize,
        r: usize,
        mu: f64,
        d: &[f64],
        row_scale: f64,
        dz: &mut [f64],
    ) -> usize {
        let dz = &mut dz[..r];
        self.min_pivot = f64::INFINITY;
        self.max_pivot = 0.0;
        if m == 0 || r == 0 {
            dz.copy_from_slice(&d[..r]);
            if mu == 0.0 {
                dz.fill(0.0);
            }
            return 0;
        }
        if mu > 0.0 {
            self.damped(m, r, mu, &d[..r], dz);
            m
        } else {
            self.least_norm(m, r, row_scale, dz)
        }
    }

    /// The smallest pivot `|L_kk|` of the row-pivoted LQ factorisation of the last undamped
    /// solve: an estimate of the smallest singular value of the rows it kept (infinite when it
    /// kept none, or the solve was damped).
    pub fn min_pivot(&self) -> f64 {
        self.min_pivot
    }

    /// The largest pivot of the last undamped solve: an estimate of the largest singular value
    /// of the rows it kept (zero when it kept none, or the solve was damped).
    pub fn max_pivot(&self) -> f64 {
        self.max_pivot
    }

    fn damped(&mut self, m: usize, r: usize, mu: f64, d: &[f64], dz: &mut [f64]) {
        let j = &self.j[..m * r];
        // f = e − J d
        for a in 0..m {
            self.e[a] -= dot(&j[a * r..(a + 1) * r], d);
        }
        // G = J Jᵀ + μ² I, lower triangle, then G = C Cᵀ (Cholesky, GVL 2013 Alg. 4.2.1).
        let g = &mut self.gram;
        for a in 0..m {
            for b in 0..=a {
                g[a * m + b] = dot(&j[a * r..(a + 1) * r], &j[b * r..(b + 1) * r]);
            }
            g[a * m + a] += mu * mu;
        }
        for a in 0..m {
            for b in 0..=a {
                let s = g[a * m + b] - dot(&g[a * m..a * m + b], &g[b * m..b * m + b]);
                g[a * m + b] = if a == b {
                    s.max(f64::MIN_POSITIVE).sqrt()
                } else {
                    s / g[b * m + b]
                };
            }
        }
        let y = &mut self.e[..m];
        for a in 0..m {
            y[a] = (y[a] - dot(&g[a * m..a * m + a], &y[..a])) / g[a * m + a];
        }
        for a in (0..m).rev() {
            let mut s = y[a];
            for b in a + 1..m {
                s -= g[b * m + a] * y[b];
            }
            y[a] = s / g[a * m + a];
        }
        dz.copy_from_slice(d);
        for a in 0..m {
            axpy(y[a], &j[a * r..(a + 1) * r], dz);
        }
    }

    fn least_norm(&mut self, m: usize, r: usize, row_scale: f64, dz: &mut [f64]) -> usize {
        let j = &mut self.j[..m * r];
        for (a, p) in self.perm[..m].iter_mut().enumerate() {
            *p = a;
        }
        let threshold = (LS_RANK_TOL * row_scale).powi(2);
        for a in 0..m {
            let t = &j[a * r..(a + 1) * r];
            self.norms[a] = dot(t, t);
            self.norms0[a] = self.norms[a];
        }
        let mut rank = 0;
        let steps = m.min(r);
        while rank < steps {
            let k = rank;
            // Pivot: the remaining row with the largest norm on the columns k..r.
            let (mut best, mut best_norm) = (k, -1.0);
            for a in k..m {
                if self.norms[a] > best_norm {
                    best = a;
                    best_norm = self.norms[a];
                }
            }
            if best_norm <= threshold || best_norm == 0.0 {
                break;
            }
            if best != k {
                for c in 0..r {
                    j.swap(k * r + c, best * r + c);
                }
                self.e.swap(k, best);
                self.perm.swap(k, best);
                self.norms.swap(k, best);
                self.norms0.swap(k, best);
            }
            let (head, tail) = j.split_at_mut((k + 1) * r);
            let v = &mut head[k * r + k..(k + 1) * r];
            let (tau, beta) = householder(v);
            self.tau[k] = tau;
            self.diag[k] = beta;
            reflect_rows(tail, r, 0..m - k - 1, k, v, tau);
            for a in 0..m - k - 1 {
                let t = &tail[a * r + k..(a + 1) * r];
                // Downdate the norm of columns k + 1..r; recompute it when cancellation looms
                // (as LAPACK's xGEQP3 does).
                let row = k + 1 + a;
                self.norms[row] -= t[0] * t[0];
                if self.norms[row] <= 1e-6 * self.norms0[row] {
                    self.norms[row] = dot(&t[1..], &t[1..]);
                }
            }
            rank += 1;
        }
        self.min_pivot = self.diag[..rank]
            .iter()
            .fold(f64::INFINITY, |least, d| least.min(d.abs()));
        self.max_pivot = self.diag[..rank]
            .iter()
            .fold(0.0, |most, d| most.max(d.abs()));
        let y = &mut self.w[..r];
        y.fill(0.0);
        if rank == m {
            // L₁₁ y = Π e by forward substitution.
            for k in 0..rank {
                let s = self.e[k] - dot(&j[k * r..k * r + k], &y[..k]);
                y[k] = s / self.diag[k];
            }
        } else if rank > 0 {
            // min ‖[L₁₁; L₂₁] y − Π e‖ by Householder QR from the left (GVL 2013 Alg. 5.2.1).
            let b = &mut self.b[..m * rank];
            for c in 0..rank {
                for a in 0..m {
                    b[c * m + a] = match a.cmp(&c) {
                        std::cmp::Ordering::Less => 0.0,
                        std::cmp::Ordering::Equal => self.diag[c],
                        std::cmp::Ordering::Greater => j[a * r + c],
                    };
                }
            }
            let e = &mut self.e[..m];
            for c in 0..rank {
                let (left, right) = b.split_at_mut((c + 1) * m);
                let v = &mut left[c * m + c..(c + 1) * m];
                let (tau, beta) = householder(v);
                for col in 0..rank - c - 1 {
                    reflect_row(&mut right[col * m + c..(col + 1) * m], v, tau);
                }
                reflect_row(&mut e[c..m], v, tau);
                v[0] = beta;
            }
            for c in (0..rank).rev() {
                let mut s = e[c];
                for k in c + 1..rank {
                    s -= b[k * m + c] * y[k];
                }
                y[c] = s / b[c * m + c];
            }
        }
        // dz = H₀ H₁ … H_{ρ−1} [y; 0]
        for k in (0..rank).rev() {
            reflect_row(&mut y[k..r], &j[k * r + k..(k + 1) * r], self.tau[k]);
        }
        dz.copy_from_slice(y);
        rank
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn residual(j: &[f64], e: &[f64], m: usize, r: usize, dz: &[f64]) -> Vec<f64> {
        (0..m)
            .map(|a| dot(&j[a * r..(a + 1) * r], dz) - e[a])
            .collect()
    }

    #[test]
    fn consistent_wide_system_gets_the_least_norm_solution() {
        // [1 1 0] dz = 2: least norm is (1, 1, 0).
        let mut ls = LeastSquares::new(1, 3);
        ls.j[..3].copy_from_slice(&[1.0, 1.0, 0.0]);
        ls.e[0] = 2.0;
        let mut dz = [0.0; 3];
        assert_eq!(ls.solve(1, 3, 0.0, &[0.0; 3], 1.0, &mut dz), 1);
        assert!((dz[0] - 1.0).abs() < 1e-14 && (dz[1] - 1.0).abs() < 1e-14 && dz[2].abs() < 1e-14);
    }

    #[test]
    fn conflicting_duplicate_rows_get_the_average() {
        // dz₀ = 1 and dz₀ = 3: least squares gives 2, and dz₁ stays 0.
        let j = [1.0, 0.0, 1.0, 0.0];
        let e = [1.0, 3.0];
        let mut ls = LeastSquares::new(2, 2);
        ls.j[..4].copy_from_slice(&j);
        ls.e[..2].copy_from_slice(&e);
        let mut dz = [0.0; 2];
        assert_eq!(ls.solve(2, 2, 0.0, &[0.0; 2], 1.0, &mut dz), 1);
        assert!((dz[0] - 2.0).abs() < 1e-14 && dz[1].abs() < 1e-14);
        let res = residual(&j, &e, 2, 2, &dz);
        assert!((res[0] - 1.0).abs() < 1e-14 && (res[1] + 1.0).abs() < 1e-14);
    }

    #[test]
    fn damped_step_matches_the_closed_form() {
        // min (dz - 4)² + μ² dz², μ = 1: dz = 2.
        let mut ls = LeastSquares::new(1, 1);
        ls.j[0] = 1.0;
        ls.e[0] = 4.0;
        let mut dz = [0.0];
        ls.solve(1, 1, 1.0, &[0.0], 1.0, &mut dz);
        assert!((dz[0] - 2.0).abs() < 1e-14);
    }
}
