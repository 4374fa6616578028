//! Adaptive damping of a level near a singularity: bounded steps there, the damped least-squares
//! closed form on a hand-made case, and the strict optimum, bit for bit, away from
//! singularities (the controller's own stack).

use crate::hqp_support;

use hqp_support::fixture::controller_stack;
use nalgebra::{DMatrix, DVector};
use sot_hqp::{AdaptiveDamping, LevelCapacity, Problem, Solver, Status};

/// Agreement with a closed form.
const EXACT: f64 = 1e-10;

/// The law the controller uses by default (`sot_control::controller::DEFAULT_ADAPTIVE_DAMPING`).
const LAW: AdaptiveDamping = AdaptiveDamping {
    threshold: 0.005,
    max: 0.01,
};

/// One level of two rows on two variables, `x₀ = 1` and `x₀ + δ x₁ = 2`: the strict solution
/// `x = (1, 1/δ)` grows without bound as `δ → 0`.
fn near_singular(delta: f64, adaptive: Option<AdaptiveDamping>) -> Problem {
    let mut p = Problem::new(
        2,
        &[LevelCapacity {
            equalities: 2,
            inequalities: 0,
        }],
    );
    p.levels[0].equalities.set_row(0, &[1.0, 0.0], 1.0);
    p.levels[0].equalities.set_row(1, &[1.0, delta], 2.0);
    p.levels[0].adaptive_damping = adaptive;
    p
}

#[test]
fn a_near_singular_level_gets_bounded_steps_equal_to_the_damped_closed_form() {
    for delta in [1e-4, 1e-6] {
        let strict = Solver::for_problem(&near_singular(delta, None))
            .solve(&near_singular(delta, None))
            .clone();
        let problem = near_singular(delta, Some(LAW));
        let damped = Solver::for_problem(&problem).solve(&problem).clone();
        assert_eq!(damped.status, Status::Optimal);
        assert_eq!(damped.adaptive_damped, 1, "δ = {delta}: the damping is on");
        // The row-pivoted LQ takes the longer row first, its pivot √(1 + δ²); the other's
        // remaining part is δ / √(1 + δ²).
        let scale = (1.0 + delta * delta).sqrt();
        let mu = LAW.damping(delta / scale, scale);
        assert!(mu > 0.0);
        // x = Jᵀ (J Jᵀ + μ² I)⁻¹ e (Nakamura and Hanafusa 1986), from x₀ = 0.
        let j = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 1.0, delta]);
        let e = DVector::from_column_slice(&[1.0, 2.0]);
        let gram = &j * j.transpose() + DMatrix::identity(2, 2) * (mu * mu);
        let x = j.transpose() * gram.cholesky().expect("SPD").solve(&e);
        for (a, b) in damped.x.iter().zip(x.iter()) {
            assert!(
                (a - b).abs() <= EXACT * (1.0 + b.abs()),
                "δ = {delta}: {a} vs {b}"
            );
        }
        // Bounded by ‖e‖ / (2 μ) along the singular direction, where the strict step is 1/δ.
        let bound = e.norm() / (2.0 * mu) + e.norm();
        let norm = DVector::from_column_slice(&damped.x).norm();
        println!(
            "δ = {delta:e}: strict ‖x‖ {:.3e}, damped ‖x‖ {norm:.3e} (μ = {mu:.3e})",
            DVector::from_column_slice(&strict.x).norm()
        );
        assert!(norm <= bound, "δ = {delta}: ‖x‖ = {norm} > {bound}");
        assert!(
            (strict.x[1] - 1.0 / delta).abs() <= 1e-6 / delta,
            "the strict step is 1/δ"
        );
    }
}

#[test]
fn a_well_conditioned_level_keeps_its_strict_optimum_bit_for_bit() {
    // A pivot of 0.5 against a row norm of 1: far above the threshold.
    let mut problem = near_singular(0.5, Some(LAW));
    let adaptive = Solver::for_problem(&problem).solve(&problem).clone();
    problem.levels[0].adaptive_damping = None;
    let strict = Solver::for_problem(&problem).solve(&problem).clone();
    assert_eq!(adaptive.adaptive_damped, 0);
    assert_eq!(adaptive.x, strict.x);
    assert!((strict.x[1] - 2.0).abs() < EXACT);
}

#[test]
fn the_controllers_stack_keeps_its_strict_optimum_with_every_level_adaptive() {
    let strict_problem = controller_stack();
    let mut problem = strict_problem.clone();
    // As the controller sets it: on the levels of tasks (equalities), not on the top level of
    // the dynamics and contacts nor on the levels of limits.
    for level in problem.levels.iter_mut().skip(1) {
        if level.equalities.rows() > 0 {
            level.adaptive_damping = Some(LAW);
        }
    }
    let mut solver = Solver::for_problem(&problem);
    let mut strict_solver = Solver::for_problem(&strict_problem);
    // Cold, then warm from the first solve.
    for _ in 0..2 {
        let adaptive = solver.solve(&problem).clone();
        let strict = strict_solver.solve(&strict_problem).clone();
        assert_eq!(adaptive.status, Status::Optimal);
        let dx = adaptive
            .x
            .iter()
            .zip(&strict.x)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        let slacks: Vec<(f64, f64)> = adaptive
            .levels
            .iter()
            .zip(&strict.levels)
            .map(|(a, b)| (a.slack_norm, b.slack_norm))
            .collect();
        println!(
            "damped levels {}, max |Δx| {dx:e}, slacks {slacks:?}",
            adaptive.adaptive_damped
        );
        assert_eq!(adaptive.adaptive_damped, 0);
        assert_eq!(adaptive.x, strict.x);
    }
}

#[test]
fn an_adaptive_law_out_of_range_is_refused() {
    for law in [
        AdaptiveDamping {
            threshold: 0.0,
            max: 0.01,
        },
        AdaptiveDamping {
            threshold: 0.01,
            max: f64::NAN,
        },
    ] {
        let problem = near_singular(1e-6, Some(law));
        let solution = Solver::for_problem(&problem).solve(&problem).clone();
        assert!(matches!(solution.status, Status::InvalidInput(_)));
    }
}
