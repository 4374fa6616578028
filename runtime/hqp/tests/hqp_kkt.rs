//! Direct check of the optimality conditions of every level at the solver's `x`: the KKT
//! conditions of level `k`'s least-squares problem restricted to the optimal set of the levels
//! above, and of the least-norm regularisation restricted to the optimal set of all levels.
//!
//! At the optimum of level `k`, the gradient `g_k = Σ aᵢ (aᵢ x − bᵢ) + Σ cᵢ wᵢ` (with `wᵢ` the
//! signed violation of an inequality row) must be a combination `−Σ νᵢ rᵢ` of the rows that the
//! levels above hold: free multipliers for their equality rows and the inequality rows violated
//! at their level's optimum (fixed at their values), and multipliers of the right sign for the
//! satisfied inequality rows at a bound (Nocedal and Wright, Numerical Optimization 2006,
//! Theorem 12.1). The multipliers are found by an independent solver, clarabel, as the
//! sign-constrained least-squares problem `min ½‖g + Rᵀν‖²`; the test asserts that the residual
//! vanishes. (The cascade test checks the slacks, hence the feasibility of the optimal sets.)

use crate::hqp_support;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use hqp_support::random::{humanoid_problem, random_problem, Rng};
use sot_hqp::{Problem, Solver, Status};

/// Relative distance to a bound under which an inequality row counts as at that bound, and
/// relative violation above which it counts as violated (fixed) at its level's optimum.
const ACTIVE_TOL: f64 = 1e-8;
/// Stationarity residual relative to the scale of the gradient's terms.
const STATIONARITY_TOL: f64 = 1e-6;

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// How a row of a level above enters the multiplier problem.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Sign {
    /// An equality row, a row violated at its level's optimum, or `lower = upper`: any sign.
    Free,
    /// At its upper bound: `ν ≥ 0` in `g + Σ νᵢ rᵢ = 0`.
    Upper,
    /// At its lower bound: `ν ≤ 0`.
    Lower,
}

/// The gradient of level `k`'s objective at `x` and the sum of the magnitudes of its terms.
fn gradient(problem: &Problem, k: usize, x: &[f64]) -> (Vec<f64>, f64) {
    let level = &problem.levels[k];
    let (eq, ineq) = (&level.equalities, &level.inequalities);
    let mut g = vec![0.0; x.len()];
    let mut scale = 0.0;
    for i in 0..eq.rows() {
        let row = eq.a.row(i);
        let w = dot(row, x) - eq.b[i];
        g.iter_mut().zip(row).for_each(|(gj, a)| *gj += w * a);
        scale += w.abs() * norm(row);
    }
    for i in 0..ineq.rows() {
        let row = ineq.c.row(i);
        let v = dot(row, x);
        let w = (v - ineq.upper[i]).max(0.0) - (ineq.lower[i] - v).max(0.0);
        g.iter_mut().zip(row).for_each(|(gj, c)| *gj += w * c);
        scale += w.abs() * norm(row);
    }
    (g, scale)
}

/// The rows that the levels above `k` hold at `x`, with the signs of their multipliers.
fn held_rows(problem: &Problem, k: usize, x: &[f64]) -> Vec<(Vec<f64>, Sign)> {
    let mut rows = Vec::new();
    for level in problem.levels.iter().take(k) {
        let (eq, ineq) = (&level.equalities, &level.inequalities);
        for i in 0..eq.rows() {
            rows.push((eq.a.row(i).to_vec(), Sign::Free));
        }
        for i in 0..ineq.rows() {
            let row = ineq.c.row(i);
            let v = dot(row, x);
            let (l, u) = (ineq.lower[i], ineq.upper[i]);
            let tol_u = ACTIVE_TOL * (1.0 + u.abs());
            let tol_l = ACTIVE_TOL * (1.0 + l.abs());
            let sign = if v > u + tol_u || v < l - tol_l || l == u {
                Sign::Free
            } else if v >= u - tol_u {
                Sign::Upper
            } else if v <= l + tol_l {
                Sign::Lower
            } else {
                continue;
            };
            rows.push((row.to_vec(), sign));
        }
    }
    rows
}

/// `min ‖g + Rᵀν‖` over the multipliers with their signs, by clarabel. Returns the residual of
/// clarabel's multipliers clipped onto their signs, which bounds the minimum from above (a
/// certificate when it is small), and whether clarabel reported convergence.
fn stationarity_residual(g: &[f64], rows: &[(Vec<f64>, Sign)]) -> (f64, bool) {
    let g_norm = norm(g);
    if g_norm == 0.0 {
        return (0.0, true);
    }
    // Unit rows and a unit gradient keep the multiplier problem well scaled; the signs of the
    // multipliers do not change.
    let g: Vec<f64> = g.iter().map(|v| v / g_norm).collect();
    let rows: Vec<(Vec<f64>, Sign)> = rows
        .iter()
        .filter(|(r, _)| norm(r) > 0.0)
        .map(|(r, sign)| (r.iter().map(|v| v / norm(r)).collect(), *sign))
        .collect();
    let m = rows.len();
    if m == 0 {
        return (g_norm, true);
    }
    // min t over (ν, t) with −νᵢ ≤ 0 (upper) or νᵢ ≤ 0 (lower), and (t, g + Rᵀν) in the
    // second-order cone: the interior-point accuracy then bounds the residual itself.
    let n = g.len();
    let (mut ai, mut aj, mut av) = (Vec::new(), Vec::new(), Vec::new());
    let mut b = Vec::new();
    for (a, (_, sign)) in rows.iter().enumerate() {
        let coefficient = match sign {
            Sign::Free => continue,
            Sign::Upper => -1.0,
            Sign::Lower => 1.0,
        };
        ai.push(b.len());
        aj.push(a);
        av.push(coefficient);
        b.push(0.0);
    }
    let signed = b.len();
    ai.push(signed);
    aj.push(m);
    av.push(-1.0);
    b.push(0.0);
    for (a, (row, _)) in rows.iter().enumerate() {
        for (c, &v) in row.iter().enumerate() {
            if v != 0.0 {
                ai.push(signed + 1 + c);
                aj.push(a);
                av.push(-v);
            }
        }
    }
    b.extend_from_slice(&g);
    let a = CscMatrix::new_from_triplets(signed + 1 + n, m + 1, ai, aj, av);
    let p = CscMatrix::new_from_triplets(m + 1, m + 1, vec![], vec![], vec![]);
    let mut q = vec![0.0; m + 1];
    q[m] = 1.0;
    let mut cones = Vec::new();
    if signed > 0 {
        cones.push(SupportedConeT::NonnegativeConeT(signed));
    }
    cones.push(SupportedConeT::SecondOrderConeT(n + 1));
    let settings = DefaultSettings {
        verbose: false,
        tol_gap_abs: 1e-13,
        tol_gap_rel: 1e-13,
        tol_feas: 1e-13,
        max_iter: 400,
        ..DefaultSettings::default()
    };
    let Ok(mut solver) = DefaultSolver::new(&p, &q, &a, &b, &cones, settings) else {
        return (g_norm, false);
    };
    solver.solve();
    let solved = matches!(
        solver.solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    );
    let nu = &solver.solution.x;
    let mut residual = g.clone();
    for ((row, sign), &v) in rows.iter().zip(nu) {
        // Clip the interior-point multipliers onto their signs before forming the residual.
        let v = match sign {
            Sign::Free => v,
            Sign::Upper => v.max(0.0),
            Sign::Lower => v.min(0.0),
        };
        residual.iter_mut().zip(row).for_each(|(r, c)| *r += v * c);
    }
    // ν = 0 is feasible too: the residual is at most ‖g‖.
    (norm(&residual).min(1.0) * g_norm, solved)
}

/// Checks the stationarity, with multipliers of the right signs, of every level and of the
/// least-norm regularisation at `x`; returns `false` when clarabel failed on a multiplier
/// problem.
fn check_kkt(problem: &Problem, x: &[f64], case: &str) -> bool {
    let levels = problem.levels.len();
    for k in 0..=levels {
        let rows = held_rows(problem, k, x);
        let (g, scale) = if k < levels {
            gradient(problem, k, x)
        } else {
            (x.to_vec(), norm(x))
        };
        let (residual, solved) = stationarity_residual(&g, &rows);
        if residual <= STATIONARITY_TOL * (1.0 + scale) {
            continue;
        }
        if !solved {
            return false;
        }
        assert!(
            residual <= STATIONARITY_TOL * (1.0 + scale),
            "{case}: level {k} is not stationary: residual {residual:e}, gradient scale {scale:e}"
        );
    }
    true
}

fn run(seed: u64, max_n: usize, count: usize, allowed_failures: f64) {
    let mut rng = Rng::new(seed);
    let mut failures = 0;
    for case in 0..count {
        let problem = random_problem(&mut rng, max_n);
        let mut solver = Solver::for_problem(&problem);
        let solution = solver.solve(&problem);
        assert_eq!(solution.status, Status::Optimal, "case {case}");
        if !check_kkt(&problem, &solution.x, &format!("case {case}")) {
            failures += 1;
        }
    }
    assert!(
        (failures as f64) <= allowed_failures * count as f64,
        "clarabel failed on {failures} of {count} multiplier problems"
    );
}

#[test]
fn every_level_satisfies_its_optimality_conditions_on_random_problems() {
    run(0x004B_4B54, 8, 1500, 0.01);
    run(0x004B_4B55, 20, 200, 0.02);
}

#[test]
fn the_humanoid_stack_satisfies_its_optimality_conditions_over_warm_cycles() {
    let first = humanoid_problem(1, 0, 0.0);
    let mut solver = Solver::for_problem(&first);
    for cycle in 0..4 {
        let problem = humanoid_problem(1, cycle, 1e-3);
        let solution = solver.solve(&problem);
        assert_eq!(solution.status, Status::Optimal);
        assert!(check_kkt(&problem, &solution.x, &format!("cycle {cycle}")));
    }
}

#[test]
fn the_controller_stack_satisfies_its_optimality_conditions() {
    let problem = hqp_support::fixture::controller_stack();
    let solution = Solver::for_problem(&problem).solve(&problem).clone();
    assert_eq!(solution.status, Status::Optimal);
    assert!(check_kkt(&problem, &solution.x, "controller stack"));
}
