//! Benchmarks of the HQP solver on a humanoid-size stack (n = 70; 18 equality rows on top, 130
//! two-sided inequality rows, then tasks of 3, 6, 6 and 30 rows), cold and warm-started from the
//! previous cycle's active set, beside the baseline: the same optimum as a cascade of QPs solved
//! by clarabel. The controller's own stack (`tests/hqp_support/controller_stack.json`: 60
//! variables, 18 + 42 rows on top, 90 limit rows, CoM 2 and posture 30 rows) runs cold and
//! warm too; clarabel's cascade fails on it (a numerical error at the CoM level), so it has no
//! baseline here.
//!
//! `qr_of_active_set` is a floor, not a baseline: one Householder QR (nalgebra, no `Q` formed)
//! of the rows that hold the benchmark stack's optimum (every equality row and every active
//! inequality row, 73 × 70). Any exact active-set method factorises those rows at least once per
//! solve, since every coefficient changes from one cycle to the next.

#[path = "../tests/hqp_support/mod.rs"]
mod hqp_support;

use divan::Bencher;
use hqp_support::cascade::cascade;
use hqp_support::fixture::controller_stack;
use hqp_support::random::humanoid_problem;
use sot_hqp::Solver;

/// Seed of the benchmark stack.
const SEED: u64 = 1;
/// Change of every coefficient, target and bound from one cycle to the next.
const PERTURBATION: f64 = 1e-3;

fn main() {
    divan::main();
}

/// Every solve starts from an empty active set.
#[divan::bench]
fn hqp_cold(bencher: Bencher) {
    let problem = humanoid_problem(SEED, 0, 0.0);
    let mut solver = Solver::for_problem(&problem);
    bencher.bench_local(|| {
        solver.forget_active_set();
        solver.solve(&problem).iterations
    });
}

/// Each solve is the next cycle, a slightly perturbed problem, warm-started from the active set
/// of the previous one.
#[divan::bench]
fn hqp_warm(bencher: Bencher) {
    let cycles: Vec<_> = (0..16)
        .map(|c| humanoid_problem(SEED, c, PERTURBATION))
        .collect();
    let mut solver = Solver::for_problem(&cycles[0]);
    solver.solve(&cycles[0]);
    let mut cycle = 0;
    bencher.bench_local(|| {
        cycle = (cycle + 1) % cycles.len();
        solver.solve(&cycles[cycle]).iterations
    });
}

/// One QR of the rows active at the benchmark stack's optimum (see the module comment).
#[divan::bench]
fn qr_of_active_set(bencher: Bencher) {
    let problem = humanoid_problem(SEED, 0, 0.0);
    let mut solver = Solver::for_problem(&problem);
    let solution = solver.solve(&problem);
    let mut rows: Vec<&[f64]> = Vec::new();
    for (level, report) in problem.levels.iter().zip(&solution.levels) {
        rows.extend((0..level.equalities.rows()).map(|i| level.equalities.a.row(i)));
        rows.extend(
            report
                .active
                .iter()
                .map(|a| level.inequalities.c.row(a.row)),
        );
    }
    let n = problem.n();
    let active = nalgebra::DMatrix::from_fn(rows.len(), n, |i, j| rows[i][j]);
    bencher
        .with_inputs(|| active.clone())
        .bench_local_values(|m| m.qr());
}

/// The baseline: one clarabel QP per level, then the least-norm QP.
#[divan::bench(sample_count = 10, sample_size = 1)]
fn cascade_clarabel(bencher: Bencher) {
    let problem = humanoid_problem(SEED, 0, 0.0);
    bencher.bench_local(|| cascade(&problem).map(|r| r.x.len()));
}

/// The controller's stack, every solve from an empty active set.
#[divan::bench]
fn controller_stack_cold(bencher: Bencher) {
    let problem = controller_stack();
    let mut solver = Solver::for_problem(&problem);
    bencher.bench_local(|| {
        solver.forget_active_set();
        solver.solve(&problem).iterations
    });
}

/// The controller's stack solved again, warm-started from the previous solve.
#[divan::bench]
fn controller_stack_warm(bencher: Bencher) {
    let problem = controller_stack();
    let mut solver = Solver::for_problem(&problem);
    solver.solve(&problem);
    bencher.bench_local(|| solver.solve(&problem).iterations);
}
