//! Hand-made HQP cases with known answers, identities with other algorithms, optimality
//! conditions, warm-start equivalence, statuses and diagnostics.

use crate::hqp_support;

use hqp_support::cascade::{cascade, slack_norms};
use hqp_support::random::{humanoid_problem, random_problem, Rng};
use nalgebra::{DMatrix, DVector};
use sot_hqp::{
    Bound, Defect, LevelCapacity, Problem, Regularization, RowKind, RowRef, Settings, Solver,
    Status,
};

/// Agreement of closed-form answers.
const EXACT: f64 = 1e-10;

fn caps(levels: &[(usize, usize)]) -> Vec<LevelCapacity> {
    levels
        .iter()
        .map(|&(e, i)| LevelCapacity {
            equalities: e,
            inequalities: i,
        })
        .collect()
}

fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| (x - y).abs() <= tol * (1.0 + y.abs()))
}

#[test]
fn a_higher_level_wins_a_conflict_and_is_named_as_its_cause() {
    let mut p = Problem::new(2, &caps(&[(1, 0), (1, 0)]));
    p.levels[0].equalities.set_row(0, &[1.0, 0.0], 1.0);
    p.levels[1].equalities.set_row(0, &[1.0, 0.0], 3.0);
    let s = Solver::for_problem(&p).solve(&p).clone();
    assert_eq!(s.status, Status::Optimal);
    assert!(close(&s.x, &[1.0, 0.0], EXACT));
    assert!((s.levels[1].slack_norm - 2.0).abs() < EXACT);
    let blame = s.levels[1].conflicts[0];
    assert_eq!(
        blame.row,
        RowRef {
            level: 0,
            kind: RowKind::Equality,
            row: 0
        }
    );
    assert!(s.levels[0].conflicts.is_empty());
}

#[test]
fn an_infeasible_level_gets_least_squares_and_the_levels_below_still_optimise() {
    // Level 1 asks x₀ = 1 and x₀ = 3: x₀ = 2 with slack √2. Level 2 then gets x₁ = 5 exactly.
    let mut p = Problem::new(2, &caps(&[(2, 0), (1, 0)]));
    p.levels[0].equalities.set_row(0, &[1.0, 0.0], 1.0);
    p.levels[0].equalities.set_row(1, &[1.0, 0.0], 3.0);
    p.levels[1].equalities.set_row(0, &[0.0, 1.0], 5.0);
    let s = Solver::for_problem(&p).solve(&p).clone();
    assert!(close(&s.x, &[2.0, 5.0], EXACT));
    assert!((s.levels[0].slack_norm - 2f64.sqrt()).abs() < EXACT);
    assert!(s.levels[1].slack_norm < EXACT);
    // The conflict is inside level 1: no row of a level above is to blame.
    assert!(s.levels[0].conflicts.is_empty());
}

#[test]
fn an_inequality_of_a_lower_level_yields_to_the_levels_above() {
    // Level 1: x₀ + x₁ = 2. Level 2: x₀ ≥ 3. Level 3: x₁ ≥ 0, which costs slack 1.
    let mut p = Problem::new(2, &caps(&[(1, 0), (0, 1), (0, 1)]));
    p.levels[0].equalities.set_row(0, &[1.0, 1.0], 2.0);
    p.levels[1]
        .inequalities
        .set_row(0, &[1.0, 0.0], Some(3.0), None);
    p.levels[2]
        .inequalities
        .set_row(0, &[0.0, 1.0], Some(0.0), None);
    let s = Solver::for_problem(&p).solve(&p).clone();
    assert!(close(&s.x, &[3.0, -1.0], EXACT));
    assert!(s.levels[1].slack_norm < EXACT);
    assert!((s.levels[2].slack_norm - 1.0).abs() < EXACT);
    assert_eq!(s.levels[1].active[0].bound, Bound::Lower);
    let blamed: Vec<RowRef> = s.levels[2].conflicts.iter().map(|c| c.row).collect();
    assert!(blamed.contains(&RowRef {
        level: 1,
        kind: RowKind::Inequality,
        row: 0
    }));
    assert!(blamed.contains(&RowRef {
        level: 0,
        kind: RowKind::Equality,
        row: 0
    }));
}

#[test]
fn rows_repeated_within_and_across_levels_do_not_blow_up() {
    let mut p = Problem::new(2, &caps(&[(2, 0), (2, 0), (1, 0)]));
    p.levels[0].equalities.set_row(0, &[1.0, 0.0], 1.0);
    p.levels[0].equalities.set_row(1, &[2.0, 0.0], 2.0);
    p.levels[1].equalities.set_row(0, &[-3.0, 0.0], -3.0);
    p.levels[1].equalities.set_row(1, &[0.0, 1.0], 1.0);
    p.levels[2].equalities.set_row(0, &[2.0, 0.0], 5.0);
    let s = Solver::for_problem(&p).solve(&p).clone();
    assert!(close(&s.x, &[1.0, 1.0], EXACT));
    assert!(s.levels[0].slack_norm < EXACT && s.levels[1].slack_norm < EXACT);
    assert!((s.levels[2].slack_norm - 3.0).abs() < EXACT);
}

#[test]
fn tied_copies_of_one_inequality_are_all_active_without_cycling() {
    let mut p = Problem::new(2, &caps(&[(0, 10), (1, 0)]));
    for i in 0..10 {
        p.levels[0]
            .inequalities
            .set_row(i, &[1.0, 0.0], None, Some(1.0));
    }
    p.levels[1].equalities.set_row(0, &[1.0, 1.0], 4.0);
    let s = Solver::for_problem(&p).solve(&p).clone();
    assert_eq!(s.status, Status::Optimal);
    assert!(close(&s.x, &[1.0, 3.0], EXACT), "{:?}", s.x);
    assert_eq!(s.levels[0].active.len(), 10);
    assert!(s.iterations < 10, "{} iterations", s.iterations);
}

#[test]
fn damping_gives_the_damped_least_squares_step() {
    // x = Aᵀ (A Aᵀ + μ² I)⁻¹ b for a single damped level.
    let (n, m, mu) = (4, 3, 0.3);
    let mut rng = Rng::new(7);
    let a = DMatrix::from_fn(m, n, |_, _| rng.uniform(-1.0, 1.0));
    let b = DVector::from_fn(m, |_, _| rng.uniform(-1.0, 1.0));
    let gram = &a * a.transpose() + DMatrix::identity(m, m) * (mu * mu);
    let expected = a.transpose() * gram.try_inverse().unwrap() * &b;
    let mut p = Problem::new(n, &caps(&[(m, 0)]));
    for i in 0..m {
        let row: Vec<f64> = a.row(i).iter().copied().collect();
        p.levels[0].equalities.set_row(i, &row, b[i]);
    }
    p.levels[0].damping = mu;
    let s = Solver::for_problem(&p).solve(&p).clone();
    assert!(
        close(&s.x, expected.as_slice(), EXACT),
        "{:?} vs {expected}",
        s.x
    );
}

#[test]
fn the_remaining_freedom_goes_to_the_regularisation_target() {
    let mut p = Problem::new(2, &caps(&[(1, 0)]));
    p.levels[0].equalities.set_row(0, &[1.0, 1.0], 2.0);
    p.regularization = Regularization::Target(vec![3.0, 0.0]);
    let s = Solver::for_problem(&p).solve(&p).clone();
    assert!(close(&s.x, &[2.5, -0.5], EXACT));
    p.regularization = Regularization::LeastNorm;
    let s = Solver::for_problem(&p).solve(&p).clone();
    assert!(close(&s.x, &[1.0, 1.0], EXACT));
}

#[test]
fn the_iteration_cap_returns_a_status_and_an_iterate_that_keeps_the_levels_above() {
    let (n, caps) = hqp_support::random::humanoid_capacities();
    let p = humanoid_problem(3, 0, 0.0);
    let mut solver = Solver::new(n, &caps);
    solver.set_settings(Settings {
        max_iterations: 8,
        warm_start: false,
    });
    let s = solver.solve(&p).clone();
    let Status::IterationLimit { level } = s.status else {
        panic!("{:?}", s.status)
    };
    assert!(level > 0);
    // The top level (feasible) is kept by the capped iterate.
    assert!(s.levels[0].slack_norm < 1e-9);
    assert!(s.x.iter().all(|v| v.is_finite()));
}

#[test]
fn ill_posed_input_is_reported_not_solved() {
    let mut p = Problem::new(2, &caps(&[(1, 1)]));
    p.levels[0].equalities.set_row(0, &[f64::NAN, 0.0], 1.0);
    let mut solver = Solver::for_problem(&p);
    let status = solver.solve(&p).status;
    let expected = Defect::NonFinite {
        level: 0,
        kind: RowKind::Equality,
        row: 0,
    };
    assert_eq!(status, Status::InvalidInput(expected));
    p.levels[0].equalities.set_row(0, &[1.0, 0.0], 1.0);
    p.levels[0]
        .inequalities
        .set_row(0, &[1.0, 0.0], Some(2.0), Some(1.0));
    let status = solver.solve(&p).status;
    assert_eq!(
        status,
        Status::InvalidInput(Defect::EmptyInterval { level: 0, row: 0 })
    );
    let other = Problem::new(3, &caps(&[(1, 1)]));
    assert_eq!(
        solver.solve(&other).status,
        Status::InvalidInput(Defect::Shape)
    );
}

/// Siciliano and Slotine, "A general framework for managing multiple tasks in highly redundant
/// robotic systems", ICAR 1991: `x_k = x_{k−1} + (A_k P_{k−1})⁺ (b_k − A_k x_{k−1})`, with
/// `P_k = I − Â_k⁺ Â_k` the projector on the null space of the rows `Â_k` of levels 1…k: the
/// least-norm lexicographic optimum of a hierarchy of equalities.
fn recursive_pseudo_inverse(p: &Problem) -> Vec<f64> {
    let n = p.n();
    let mut x = DVector::zeros(n);
    let mut proj = DMatrix::identity(n, n);
    let mut stacked: Vec<f64> = Vec::new();
    for level in &p.levels {
        let eq = &level.equalities;
        let m = eq.rows();
        let a = DMatrix::from_row_slice(m, n, eq.a.as_slice());
        let b = DVector::from_column_slice(&eq.b[..m]);
        let pinv = (&a * &proj).pseudo_inverse(1e-10).unwrap();
        x += &pinv * (b - &a * &x);
        stacked.extend_from_slice(eq.a.as_slice());
        let all = DMatrix::from_row_slice(stacked.len() / n, n, &stacked);
        proj = DMatrix::identity(n, n) - all.clone().pseudo_inverse(1e-10).unwrap() * all;
    }
    x.as_slice().to_vec()
}

#[test]
fn an_equality_hierarchy_equals_the_recursive_pseudo_inverse() {
    let mut rng = Rng::new(11);
    for case in 0..300 {
        // At most n rows in all, so that every level is feasible and well conditioned.
        let n = rng.int(1, 8);
        let levels = rng.int(1, n.min(5));
        let mut left = n;
        let c: Vec<LevelCapacity> = (0..levels)
            .map(|k| {
                let m = rng.int(1, left - (levels - k - 1));
                left -= m;
                LevelCapacity {
                    equalities: m,
                    inequalities: 0,
                }
            })
            .collect();
        let mut p = Problem::new(n, &c);
        for level in &mut p.levels {
            for i in 0..level.equalities.rows() {
                let row: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
                level.equalities.set_row(i, &row, rng.uniform(-1.0, 1.0));
            }
        }
        let s = Solver::for_problem(&p).solve(&p).clone();
        let expected = recursive_pseudo_inverse(&p);
        assert!(
            close(&s.x, &expected, 1e-7),
            "case {case}: {:?} vs {expected:?}",
            s.x
        );
    }
}

#[test]
fn the_top_level_is_stationary_at_the_solution() {
    // Level 1 has no constraint above it: ∇f₁ = A₁ᵀ(A₁x − b₁) + C₁ᵀ w₁ = 0 at any optimum.
    let mut rng = Rng::new(13);
    for case in 0..1000 {
        let p = random_problem(&mut rng, 8);
        let s = Solver::for_problem(&p).solve(&p).clone();
        let level = &p.levels[0];
        let mut g = vec![0.0; p.n()];
        let mut scale = 1.0f64;
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        for i in 0..level.equalities.rows() {
            let row = level.equalities.a.row(i);
            let w = dot(row, &s.x) - level.equalities.b[i];
            scale = scale.max(w.abs());
            g.iter_mut().zip(row).for_each(|(gj, a)| *gj += w * a);
        }
        let ineq = &level.inequalities;
        for i in 0..ineq.rows() {
            let v = dot(ineq.c.row(i), &s.x);
            let w = (v - ineq.upper[i]).max(0.0) + (v - ineq.lower[i]).min(0.0);
            scale = scale.max(w.abs());
            g.iter_mut()
                .zip(ineq.c.row(i))
                .for_each(|(gj, a)| *gj += w * a);
        }
        let gn = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(gn < 1e-8 * scale, "case {case}: ‖∇f₁‖ = {gn:e}");
    }
}

/// Shifts every target and bound of a problem by a small seeded amount.
fn perturb(p: &Problem, rng: &mut Rng, size: f64) -> Problem {
    let mut q = p.clone();
    for level in &mut q.levels {
        for i in 0..level.equalities.rows() {
            level.equalities.b[i] += rng.uniform(-size, size);
        }
        let ineq = &mut level.inequalities;
        for i in 0..ineq.rows() {
            let shift = rng.uniform(-size, size);
            ineq.lower[i] += shift;
            ineq.upper[i] += shift;
        }
    }
    q
}

#[test]
fn warm_starts_reach_the_optimum_of_a_cold_start() {
    let mut rng = Rng::new(17);
    for case in 0..1000 {
        let p = random_problem(&mut rng, 8);
        let mut warm = Solver::for_problem(&p);
        warm.solve(&p);
        for step in 0..3 {
            let q = perturb(&p, &mut rng, [1e-3, 1e-1, 1.0][step]);
            let w = warm.solve(&q).clone();
            let c = Solver::for_problem(&q).solve(&q).clone();
            assert_eq!(w.status, Status::Optimal);
            for (k, (a, b)) in w.levels.iter().zip(&c.levels).enumerate() {
                assert!(
                    (a.slack_norm - b.slack_norm).abs() <= 1e-8 * (1.0 + b.slack_norm),
                    "case {case} step {step} level {k}: {} vs {}",
                    a.slack_norm,
                    b.slack_norm
                );
            }
            assert!(close(&w.x, &c.x, 1e-6), "case {case} step {step}");
        }
    }
}

#[test]
fn rows_switched_off_between_solves_are_ignored_by_the_warm_start() {
    let p = humanoid_problem(5, 0, 0.0);
    let mut solver = Solver::for_problem(&p);
    solver.solve(&p);
    let mut q = p.clone();
    q.levels[1].inequalities.set_rows(90);
    q.levels[5].equalities.set_rows(12);
    let warm = solver.solve(&q).clone();
    let cold = Solver::for_problem(&q).solve(&q).clone();
    assert_eq!(warm.status, Status::Optimal);
    assert!(close(&warm.x, &cold.x, 1e-8));
}

#[test]
fn the_humanoid_stack_matches_the_cascade_cold_and_along_warm_cycles() {
    let mut solver = Solver::for_problem(&humanoid_problem(1, 0, 0.0));
    for cycle in 0..8 {
        let p = humanoid_problem(1, cycle, 1e-3);
        let s = solver.solve(&p).clone();
        assert_eq!(s.status, Status::Optimal);
        let reference = cascade(&p).expect("clarabel solves the humanoid stack");
        let ours = slack_norms(&p, &s.x);
        for (a, b) in ours.iter().zip(&reference.slack_norms) {
            assert!(
                (a - b).abs() <= 1e-6 * (1.0 + b),
                "cycle {cycle}: {ours:?} vs {b}"
            );
        }
        assert!(close(&s.x, &reference.x, 1e-5), "cycle {cycle}");
        assert!(
            !s.levels[1].active.is_empty(),
            "limits must be active in the benchmark stack"
        );
    }
}

#[test]
fn a_regularisation_target_matches_the_cascade_on_random_problems() {
    let mut rng = Rng::new(19);
    let mut compared = 0;
    for case in 0..300 {
        let mut p = random_problem(&mut rng, 6);
        let target: Vec<f64> = (0..p.n()).map(|_| rng.uniform(-2.0, 2.0)).collect();
        p.regularization = Regularization::Target(target);
        let s = Solver::for_problem(&p).solve(&p).clone();
        assert_eq!(s.status, Status::Optimal);
        let Some(reference) = cascade(&p) else {
            continue;
        };
        let ours = slack_norms(&p, &s.x);
        let agree = ours
            .iter()
            .zip(&reference.slack_norms)
            .all(|(a, b)| (a - b).abs() <= 1e-6 * (1.0 + b));
        // Only where the reference reached the optimum of every level is `x` comparable.
        if agree {
            assert!(
                close(&s.x, &reference.x, 1e-5),
                "case {case}: {:?} vs {:?}",
                s.x,
                reference.x
            );
            compared += 1;
        }
    }
    assert!(compared > 280, "{compared} problems compared");
}

#[test]
fn a_problem_written_as_json_reads_back_the_same() {
    let mut rng = Rng::new(23);
    for case in 0..200 {
        let mut p = random_problem(&mut rng, 8);
        if case % 3 == 0 {
            p.levels[0].damping = rng.uniform(0.0, 1.0);
        }
        let text = p.to_json().expect("a least-norm problem has a JSON form");
        assert_eq!(hqp_support::fixture::parse(&text), p, "case {case}: {text}");
    }
    let mut p = humanoid_problem(3, 0, 0.0);
    assert_eq!(hqp_support::fixture::parse(&p.to_json().unwrap()), p);
    p.regularization = Regularization::Off;
    assert_eq!(p.to_json(), None, "the format has no regularisation");
}
