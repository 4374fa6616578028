//! Proves that `Solver::solve` allocates nothing once the solver is built: a counting global
//! allocator around cold, warm, infeasible, capped and ill-posed solves.

mod hqp_support;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use hqp_support::random::{humanoid_problem, random_problem, Rng};
use sot_runtime::hqp::{Settings, Solver, Status};

/// The system allocator, counting the allocations of each thread (the test harness allocates
/// on its own threads meanwhile).
struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count_one() {
    // `try_with` fails only while the thread is being torn down.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: forwards to the system allocator unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_one();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_one();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made while running `f`.
fn allocations(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

#[test]
fn solving_allocates_nothing_once_the_solver_is_built() {
    let cycles: Vec<_> = (0..6).map(|c| humanoid_problem(2, c, 1e-2)).collect();
    let mut solver = Solver::for_problem(&cycles[0]);
    let count = allocations(|| {
        for p in &cycles {
            assert_eq!(solver.solve(p).status, Status::Optimal);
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
