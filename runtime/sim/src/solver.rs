//! The per-step contact problem and its projected Gauss–Seidel solver.
//!
//! The unknowns are impulses λ (N·s) on rows whose velocity is `u = W λ + b`, with `W` the
//! Delassus matrix `J M̃⁻¹ Jᵀ`. Rows come in blocks:
//!
//! - a [`Block::Contact`] of three rows (normal, tangent 1, tangent 2) obeys non-penetration
//!   `0 ≤ λn ⟂ un − target ≥ 0` and the Coulomb cone `‖λt‖ ≤ μ λn` with maximal dissipation;
//! - a [`Block::Unilateral`] row (a joint limit) obeys `0 ≤ λ ⟂ u − target ≥ 0`;
//! - a [`Block::Bounded`] row (Coulomb joint friction) obeys `|λ| ≤ limit` with `u = 0` inside.
//!
//! This is the velocity-level time-stepping scheme of Stewart and Trinkle (1996) and Anitescu and
//! Potra (1997), with the exact friction cone in the projection of Jourdan, Alart and Jean (1998).
//! Each block is solved against its diagonal with the others frozen; warm starting from the
//! previous step makes resting contact converge in a few sweeps.

use nalgebra::DMatrix;

/// Diagonal entries of `W` below this are rows no velocity can move (m/s per N·s).
const MIN_DIAGONAL: f64 = 1e-12;

/// A group of rows of the contact problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Block {
    /// Rows `row`, `row + 1`, `row + 2`: normal, first tangent, second tangent of a point contact.
    Contact {
        /// The normal row.
        row: usize,
        /// Coulomb friction coefficient.
        mu: f64,
        /// The least normal velocity allowed after the step (m/s); negative closes a gap.
        target: f64,
    },
    /// One row with `0 ≤ λ ⟂ u − target ≥ 0`: a joint position limit.
    Unilateral {
        /// The row.
        row: usize,
        /// The least velocity allowed after the step; negative closes a gap.
        target: f64,
    },
    /// One row with impulse bounded by `±limit` (N·s) and zero velocity when inside the bounds.
    Bounded {
        /// The row.
        row: usize,
        /// Bound on the impulse magnitude.
        limit: f64,
    },
}

/// Velocity change over a sweep, as a fraction of the tolerance, under which the iteration has
/// stopped making progress.
pub const STALL_FRACTION: f64 = 1e-3;

/// Largest fixed-point residual, as a multiple of the tolerance, at which a solve that has
/// stopped making progress counts as converged.
pub const STALL_FACTOR: f64 = 10.0;

/// Stopping rule of the solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverSettings {
    /// Iteration cap; reaching it without convergence is a counted fault.
    pub max_iterations: usize,
    /// Converged when no update of a sweep moved its row's own velocity by more than this (m/s
    /// or rad/s): `|Δλ_i| W_ii ≤ tolerance`, the fixed-point residual of the iteration.
    ///
    /// Redundant contacts (the four coplanar corners of a sole) can settle into a cycle in
    /// which every sweep moves the impulses along directions that change no velocity while each
    /// update stays near the tolerance: on the yoga piece's double support at 3.13 s, updates of
    /// 1.07e-7 m/s forever, with `‖W Δλ‖∞` at 1e-16. When the velocities no longer change over a
    /// sweep (by less than [`STALL_FRACTION`] of the tolerance) and the updates are within
    /// [`STALL_FACTOR`] times the tolerance, the solve stops there as converged.
    pub tolerance: f64,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            max_iterations: 1000,
            tolerance: 1e-7,
        }
    }
}

/// What one solve did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveReport {
    /// Sweeps performed.
    pub iterations: usize,
    /// Whether the tolerance was met before the cap.
    pub converged: bool,
}

/// Solves for `lambda` (warm start on entry), using the top-left `m × m` block of `w` and the
/// first `m` entries of `b` and `lambda`, where `m` is the number of rows the blocks cover.
/// `scratch` holds at least `2 m` entries: the velocities `u = b + W λ`, kept current as the
/// impulses change (each update adds a column of `W`), and their values at the start of a sweep.
pub fn solve(
    w: &DMatrix<f64>,
    b: &[f64],
    blocks: &[Block],
    lambda: &mut [f64],
    scratch: &mut [f64],
    settings: SolverSettings,
) -> SolveReport {
    let m = lambda.len();
    debug_assert!(w.nrows() >= m && w.ncols() >= m && b.len() >= m && scratch.len() >= 2 * m);
    if !b[..m].iter().all(|x| x.is_finite()) {
        return SolveReport {
            iterations: 0,
            converged: false,
        };
    }
    let (u, start) = scratch[..2 * m].split_at_mut(m);
    // Column j of W (W symmetric: also row j), the velocity change per unit impulse on row j.
    let column = |j: usize| &w.as_slice()[j * w.nrows()..j * w.nrows() + m];
    for (i, ui) in u.iter_mut().enumerate() {
        *ui = b[i]
            + column(i)
                .iter()
                .zip(&*lambda)
                .map(|(a, l)| a * l)
                .sum::<f64>();
    }
    // λ_j ← value, and every velocity with it; returns the change of row j's own velocity.
    let set = |lambda: &mut [f64], u: &mut [f64], j: usize, value: f64| -> f64 {
        let change = value - lambda[j];
        lambda[j] = value;
        if change != 0.0 {
            for (ui, a) in u.iter_mut().zip(column(j)) {
                *ui += a * change;
            }
        }
        (change * w[(j, j)]).abs()
    };
    for iteration in 1..=settings.max_iterations {
        start.copy_from_slice(u);
        let mut max_update: f64 = 0.0;
        for block in blocks {
            match *block {
                Block::Contact { row, mu, target } => {
                    let (n, t1, t2) = (row, row + 1, row + 2);
                    if w[(n, n)].is_nan() || w[(n, n)] <= MIN_DIAGONAL {
                        // A point the joints cannot move: no impulse can act on it.
                        continue;
                    }
                    // Normal: project the diagonal Newton step on λn ≥ 0.
                    let new_n = (lambda[n] - (u[n] - target) / w[(n, n)]).max(0.0);
                    max_update = max_update.max(set(lambda, u, n, new_n));
                    // Tangent: a projected step with one step size for both directions, the
                    // largest eigenvalue of the 2×2 block. Its fixed points are exactly the
                    // maximal-dissipation friction impulses: the slip opposes the friction
                    // (a Newton step on an anisotropic block would not have that property).
                    let (a, c, d) = (w[(t1, t1)], w[(t1, t2)], w[(t2, t2)]);
                    let step = 0.5 * (a + d) + (0.25 * (a - d) * (a - d) + c * c).sqrt();
                    let (mut l1, mut l2) = (lambda[t1] - u[t1] / step, lambda[t2] - u[t2] / step);
                    let radius = mu * new_n;
                    let norm = (l1 * l1 + l2 * l2).sqrt();
                    if norm > radius {
                        let scale = if norm > 0.0 { radius / norm } else { 0.0 };
                        l1 *= scale;
                        l2 *= scale;
                    }
                    max_update = max_update.max(set(lambda, u, t1, l1));
                    max_update = max_update.max(set(lambda, u, t2, l2));
                }
                Block::Unilateral { row, target } => {
                    if w[(row, row)].is_nan() || w[(row, row)] <= MIN_DIAGONAL {
                        continue;
                    }
                    let value = (lambda[row] - (u[row] - target) / w[(row, row)]).max(0.0);
                    max_update = max_update.max(set(lambda, u, row, value));
                }
                Block::Bounded { row, limit } => {
                    if w[(row, row)].is_nan() || w[(row, row)] <= MIN_DIAGONAL {
                        continue;
                    }
                    let value = (lambda[row] - u[row] / w[(row, row)]).clamp(-limit, limit);
                    max_update = max_update.max(set(lambda, u, row, value));
                }
            }
        }
        if !max_update.is_finite() {
            return SolveReport {
                iterations: iteration,
                converged: false,
            };
        }
        // The change of every row's velocity over the whole sweep, W Δλ.
        let stalled = || {
            let moved = u
                .iter()
                .zip(&*start)
                .fold(0.0f64, |acc, (now, before)| acc.max((now - before).abs()));
            moved <= STALL_FRACTION * settings.tolerance
        };
        if max_update <= settings.tolerance
            || (max_update <= STALL_FACTOR * settings.tolerance && stalled())
        {
            return SolveReport {
                iterations: iteration,
                converged: true,
            };
        }
    }
    SolveReport {
        iterations: settings.max_iterations,
        converged: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TOLERANCE: f64 = 1e-8;

    /// [`solve`] with the default settings and its own scratch.
    fn solve_default(
        w: &DMatrix<f64>,
        b: &[f64],
        blocks: &[Block],
        lambda: &mut [f64],
    ) -> SolveReport {
        let mut scratch = vec![0.0; 2 * lambda.len()];
        solve(
            w,
            b,
            blocks,
            lambda,
            &mut scratch,
            SolverSettings::default(),
        )
    }

    fn velocity(w: &DMatrix<f64>, b: &[f64], lambda: &[f64]) -> Vec<f64> {
        (0..lambda.len())
            .map(|i| {
                b[i] + (0..lambda.len())
                    .map(|j| w[(i, j)] * lambda[j])
                    .sum::<f64>()
            })
            .collect()
    }

    /// A point mass m on the ground: W = I/m. Approaching at 1 m/s with tangential 0.5 m/s.
    #[test]
    fn point_mass_sticks_inside_cone_and_slides_on_its_border() {
        let mass = 2.0;
        let w = DMatrix::identity(3, 3) / mass;
        let blocks = [Block::Contact {
            row: 0,
            mu: 1.0,
            target: 0.0,
        }];
        // Inside the cone: the impulse stops the mass entirely.
        let b = [-1.0, 0.5, 0.0];
        let mut lambda = [0.0; 3];
        let report = solve_default(&w, &b, &blocks, &mut lambda);
        assert!(report.converged);
        let u = velocity(&w, &b, &lambda);
        assert!(u.iter().all(|x| x.abs() < TOLERANCE), "{u:?}");
        // Outside the cone (μ = 0.2): normal stopped, friction saturated and opposing the slip.
        let blocks = [Block::Contact {
            row: 0,
            mu: 0.2,
            target: 0.0,
        }];
        let mut lambda = [0.0; 3];
        let report = solve_default(&w, &b, &blocks, &mut lambda);
        assert!(report.converged);
        assert!((lambda[0] - mass).abs() < TOLERANCE);
        assert!((lambda[1] + 0.2 * mass).abs() < TOLERANCE);
        let u = velocity(&w, &b, &lambda);
        assert!((u[1] - (0.5 - 0.2)).abs() < TOLERANCE, "{u:?}");
    }

    #[test]
    fn separating_contact_has_no_impulse() {
        let w = DMatrix::identity(3, 3);
        let blocks = [Block::Contact {
            row: 0,
            mu: 0.5,
            target: -0.1,
        }];
        let b = [0.3, 1.0, -1.0];
        let mut lambda = [1.0, 0.2, 0.1];
        let report = solve_default(&w, &b, &blocks, &mut lambda);
        assert!(report.converged);
        assert_eq!(lambda, [0.0, 0.0, 0.0]);
    }

    /// Two coupled contacts of a rod resting on its two ends: the complementarity conditions hold.
    #[test]
    fn coupled_contacts_satisfy_complementarity() {
        let w = DMatrix::from_row_slice(
            6,
            6,
            &[
                2.0, 0.1, 0.0, 1.0, 0.0, 0.3, //
                0.1, 2.0, 0.0, 0.0, 1.0, 0.0, //
                0.0, 0.0, 2.0, 0.3, 0.0, 1.0, //
                1.0, 0.0, 0.3, 2.0, 0.1, 0.0, //
                0.0, 1.0, 0.0, 0.1, 2.0, 0.0, //
                0.3, 0.0, 1.0, 0.0, 0.0, 2.0,
            ],
        );
        let blocks = [
            Block::Contact {
                row: 0,
                mu: 0.6,
                target: 0.0,
            },
            Block::Contact {
                row: 3,
                mu: 0.6,
                target: 0.0,
            },
        ];
        let b = [-1.0, 0.2, 0.0, -0.5, -0.1, 0.05];
        let mut lambda = [0.0; 6];
        let report = solve_default(&w, &b, &blocks, &mut lambda);
        assert!(report.converged);
        let u = velocity(&w, &b, &lambda);
        for row in [0, 3] {
            assert!(lambda[row] >= 0.0 && u[row] >= -TOLERANCE);
            assert!((lambda[row] * u[row]).abs() < TOLERANCE);
            let friction = (lambda[row + 1].powi(2) + lambda[row + 2].powi(2)).sqrt();
            let slip = (u[row + 1].powi(2) + u[row + 2].powi(2)).sqrt();
            assert!(friction <= 0.6 * lambda[row] + TOLERANCE);
            // Either sticking, or sliding with saturated friction opposing the slip.
            if slip > TOLERANCE {
                assert!((friction - 0.6 * lambda[row]).abs() < 1e-6);
                let dot = lambda[row + 1] * u[row + 1] + lambda[row + 2] * u[row + 2];
                assert!(
                    (dot + friction * slip).abs() < 1e-6,
                    "not opposing the slip"
                );
            }
        }
    }

    #[test]
    fn unilateral_row_only_pushes() {
        let w = DMatrix::from_element(1, 1, 2.0);
        let blocks = [Block::Unilateral {
            row: 0,
            target: 0.0,
        }];
        let mut lambda = [0.0];
        solve_default(&w, &[-1.0], &blocks, &mut lambda);
        assert!((lambda[0] - 0.5).abs() < TOLERANCE);
        let mut lambda = [3.0];
        solve_default(&w, &[1.0], &blocks, &mut lambda);
        assert_eq!(lambda[0], 0.0);
    }

    #[test]
    fn bounded_row_sticks_or_saturates() {
        let w = DMatrix::from_element(1, 1, 0.5);
        let blocks = [Block::Bounded { row: 0, limit: 1.0 }];
        let mut lambda = [0.0];
        solve_default(&w, &[0.2], &blocks, &mut lambda);
        assert!((lambda[0] + 0.4).abs() < TOLERANCE);
        let mut lambda = [0.0];
        solve_default(&w, &[2.0], &blocks, &mut lambda);
        assert_eq!(lambda[0], -1.0);
    }

    #[test]
    fn nan_input_is_reported_not_converged() {
        let w = DMatrix::identity(3, 3);
        let blocks = [Block::Contact {
            row: 0,
            mu: 0.5,
            target: 0.0,
        }];
        let mut lambda = [0.0; 3];
        let report = solve_default(&w, &[f64::NAN, 0.0, 0.0], &blocks, &mut lambda);
        assert!(!report.converged);
    }
}
