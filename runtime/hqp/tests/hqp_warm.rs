//! Warm starts: perturbed cycles of the controller's own stack (`hqp_support/controller_stack.json`,
//! whose optimality conditions `hqp_kkt.rs` checks) warm-started from the previous one reach the
//! cold optimum within a small iteration budget, using the remembered working sets; warm starts
//! that need a repair reach it too.

use crate::hqp_support;

use hqp_support::fixture::controller_stack;
use hqp_support::random::{humanoid_problem, Rng};
use sot_hqp::{Problem, Solver, Status};

/// Relative change of every target and bound from one cycle to the next.
const CYCLE_CHANGE: f64 = 1e-3;
/// Agreement of a warm solve with a cold one.
const WARM_X: f64 = 1e-6;
/// Agreement of slack norms between a warm and a cold solve.
const WARM_SLACK: f64 = 1e-8;
/// Iterations a warm cycle of the controller's stack may take; a cold solve of the fixture takes
/// 161, so a budget this small fails when the remembered working sets are not used.
const WARM_BUDGET: usize = 24;

fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| (x - y).abs() <= tol * (1.0 + y.abs()))
}

/// The next cycle: every equality target and every non-zero bound moved by a seeded relative
/// `size`, as the state moves between control cycles. Zero bounds stay: they are structural
/// (unilateral normal forces, friction faces), and the controller writes them as exact zeros.
fn next_cycle(p: &Problem, rng: &mut Rng, size: f64) -> Problem {
    let mut q = p.clone();
    for level in &mut q.levels {
        for b in level.equalities.b.iter_mut() {
            *b += size * (1.0 + b.abs()) * rng.uniform(-1.0, 1.0);
        }
        let ineq = &mut level.inequalities;
        for i in 0..ineq.rows() {
            // The same shift of both bounds keeps equal bounds equal; infinite ones stay.
            let shift = size * rng.uniform(-1.0, 1.0);
            for bound in [&mut ineq.lower[i], &mut ineq.upper[i]] {
                if bound.is_finite() && *bound != 0.0 {
                    *bound += shift * (1.0 + bound.abs());
                }
            }
        }
    }
    q
}

#[test]
fn warm_cycles_of_the_controller_stack_reach_the_cold_optimum_within_the_budget() {
    let mut rng = Rng::new(23);
    let mut p = controller_stack();
    let mut warm = Solver::for_problem(&p);
    let first = warm.solve(&p).clone();
    assert_eq!(first.warm_start.accepted + first.warm_start.repaired, 0);
    let levels = p.levels.len() + 1;
    for cycle in 0..20 {
        p = next_cycle(&p, &mut rng, CYCLE_CHANGE);
        let w = warm.solve(&p).clone();
        let c = Solver::for_problem(&p).solve(&p).clone();
        assert_eq!(w.status, Status::Optimal, "cycle {cycle}");
        for (k, (a, b)) in w.levels.iter().zip(&c.levels).enumerate() {
            assert!(
                (a.slack_norm - b.slack_norm).abs() <= WARM_SLACK * (1.0 + b.slack_norm),
                "cycle {cycle} level {k}: {} vs {}",
                a.slack_norm,
                b.slack_norm
            );
        }
        assert!(close(&w.x, &c.x, WARM_X), "cycle {cycle}");
        assert!(
            w.iterations <= WARM_BUDGET,
            "cycle {cycle}: {} iterations warm, {} cold, {:?}",
            w.iterations,
            c.iterations,
            w.warm_start
        );
        assert_eq!(
            w.warm_start.rejected, 0,
            "cycle {cycle}: {:?}",
            w.warm_start
        );
        assert_eq!(
            w.warm_start.accepted + w.warm_start.repaired,
            levels,
            "cycle {cycle}"
        );
    }
}

#[test]
fn repaired_warm_starts_reach_the_cold_optimum() {
    // Cycles of the benchmark stack moved ten times more than in the benchmark: the remembered
    // working sets cross rows of the levels above, which then join the working set.
    let mut solver = Solver::for_problem(&humanoid_problem(1, 0, 0.0));
    solver.solve(&humanoid_problem(1, 0, 0.0));
    let (mut repaired, mut warm_iterations, mut cold_iterations) = (0, 0, 0);
    for cycle in 1..24 {
        let p = humanoid_problem(1, cycle, 1e-2);
        let w = solver.solve(&p).clone();
        let c = Solver::for_problem(&p).solve(&p).clone();
        assert_eq!(w.status, Status::Optimal);
        for (k, (a, b)) in w.levels.iter().zip(&c.levels).enumerate() {
            assert!(
                (a.slack_norm - b.slack_norm).abs() <= WARM_SLACK * (1.0 + b.slack_norm),
                "cycle {cycle} level {k}: {} vs {}",
                a.slack_norm,
                b.slack_norm
            );
        }
        assert!(close(&w.x, &c.x, WARM_X), "cycle {cycle}");
        warm_iterations += w.iterations;
        cold_iterations += c.iterations;
        repaired += w.warm_start.repaired;
    }
    assert!(repaired > 0, "no warm start needed a repair");
    // Moved this far, a cycle's warm path can take a few more iterations than the cold one
    // (29 against 26 in one of these cycles); over the cycles the warm starts save a quarter
    // at least (about half, 327 against 649).
    assert!(
        4 * warm_iterations <= 3 * cold_iterations,
        "{warm_iterations} iterations warm, {cold_iterations} cold"
    );
}
