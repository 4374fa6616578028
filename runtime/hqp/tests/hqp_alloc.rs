//! Proves that `Solver::solve` allocates nothing once the solver is built: a counting global
//! allocator around cold, warm (repaired ones among them), infeasible, capped and ill-posed
//! solves.

use crate::hqp_support;
use sot_testkit::alloc as alloc_counter;

use hqp_support::random::{humanoid_problem, random_problem, Rng};
use sot_hqp::{Settings, Solver, Status};

use alloc_counter::allocations;

#[test]
fn solving_allocates_nothing_once_the_solver_is_built() {
    let cycles: Vec<_> = (0..6).map(|c| humanoid_problem(2, c, 1e-2)).collect();
    let mut solver = Solver::for_problem(&cycles[0]);
    let mut repaired = 0;
    let count = allocations(|| {
        for p in &cycles {
            let solution = solver.solve(p);
            assert_eq!(solution.status, Status::Optimal);
            repaired += solution.warm_start.repaired;
        }
        solver.forget_active_set();
        solver.solve(&cycles[0]);
        solver.set_settings(Settings {
            max_iterations: 5,
            ..solver.settings()
        });
        assert!(matches!(
            solver.solve(&cycles[1]).status,
            Status::IterationLimit { .. }
        ));
    });
    assert_eq!(count, 0, "{count} allocations in the humanoid solves");
    assert!(repaired > 0, "the warm starts counted took no repair");

    // Random problems with infeasible levels, dependent rows, ties and rows switched off.
    let mut rng = Rng::new(23);
    for _ in 0..200 {
        let mut p = random_problem(&mut rng, 8);
        let mut solver = Solver::for_problem(&p);
        let count = allocations(|| {
            solver.solve(&p);
            solver.solve(&p);
        });
        assert_eq!(count, 0, "{count} allocations in {p:?}");
        let Some(level) = p.levels.iter_mut().find(|l| l.inequalities.rows() > 1) else {
            continue;
        };
        level.inequalities.set_rows(level.inequalities.rows() - 1);
        level.inequalities.c.row_mut(0).fill(f64::NAN);
        let count = allocations(|| {
            assert!(matches!(solver.solve(&p).status, Status::InvalidInput(_)));
        });
        assert_eq!(count, 0);
    }
}
