//! The HQP solver against an independent reference, a cascade of QPs solved by clarabel, on
//! thousands of seeded random problems: feasible and infeasible levels, rank-deficient rows,
//! inequalities at every level, ties, and 1 to 8 levels.

use crate::hqp_support;

use hqp_support::cascade::{cascade, slack_norms, Reference};
use hqp_support::random::{random_problem, Rng};
use sot_hqp::{Solver, Status};

/// Relative agreement of the per-level slack norms.
const SLACK_TOL: f64 = 1e-6;
/// Relative margin by which a lower slack of the solver at a level shows that the reference gave
/// that level up (within its own accuracy) for the levels below.
const BETTER_TOL: f64 = 1e-7;
/// Relative agreement of `x`, unique through the least-norm regularisation.
const X_TOL: f64 = 1e-5;

/// How the solver's optimum compares with the reference's, level by level.
enum Verdict {
    /// Same slack norms everywhere (and the same `x`).
    Agree,
    /// At a level where the slacks agree so far, the solver's is smaller by more than
    /// `BETTER_TOL`: its `x` certifies that the interior-point cascade stopped short there.
    ReferenceWorse,
    /// At a level where the slacks agree so far, the solver's is larger by more than
    /// `SLACK_TOL`: a defect of the solver.
    SolverWorse(String),
}

fn compare(case: usize, ours: &[f64], x: &[f64], reference: &Reference) -> Verdict {
    for (k, (s, s_ref)) in ours.iter().zip(&reference.slack_norms).enumerate() {
        if *s < s_ref - BETTER_TOL * (1.0 + s_ref) {
            return Verdict::ReferenceWorse;
        }
        if *s > s_ref + SLACK_TOL * (1.0 + s_ref) {
            return Verdict::SolverWorse(format!(
                "case {case} level {k}: slack {s:e} vs {s_ref:e}"
            ));
        }
    }
    let scale = 1.0 + reference.x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let dx = x
        .iter()
        .zip(&reference.x)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    if dx > X_TOL * scale {
        // Equal slacks: a larger norm of x is the solver's defect, a smaller one the reference's.
        let norm = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>().sqrt();
        if norm(x) < norm(&reference.x) {
            return Verdict::ReferenceWorse;
        }
        return Verdict::SolverWorse(format!("case {case}: |x - x_ref| = {dx:e}"));
    }
    Verdict::Agree
}

#[test]
fn random_problems_match_the_clarabel_cascade() {
    run(0x50_7C0DE, 8, 3000, 1);
}

/// Larger problems, where the interior-point reference fails more often (about 4 % at up to 20
/// variables); the solver must still never be worse.
#[test]
fn larger_random_problems_match_the_clarabel_cascade() {
    run(0xB16_5EED, 20, 400, 8);
}

/// Compares `problems` seeded problems of up to `max_n` variables, allowing the reference to fail
/// or stop short on at most `reference_percent` % of them.
fn run(seed: u64, max_n: usize, problems: usize, reference_percent: usize) {
    let mut rng = Rng::new(seed);
    let mut reference_failed = 0;
    let mut reference_worse = 0;
    let mut defects = Vec::new();
    let mut infeasible_levels = 0;
    let mut active_rows = 0;
    for case in 0..problems {
        let problem = random_problem(&mut rng, max_n);
        let mut solver = Solver::for_problem(&problem);
        let solution = solver.solve(&problem).clone();
        assert_eq!(solution.status, Status::Optimal, "case {case}: {problem:?}");
        // The solver's own slack norms must be those of its x.
        let ours = slack_norms(&problem, &solution.x);
        for (report, s) in solution.levels.iter().zip(&ours) {
            assert!(
                (report.slack_norm - s).abs() <= 1e-12 * (1.0 + s),
                "case {case}"
            );
            infeasible_levels += usize::from(*s > 1e-6);
            active_rows += report.active.len();
        }
        let Some(reference) = cascade(&problem) else {
            reference_failed += 1;
            continue;
        };
        match compare(case, &ours, &solution.x, &reference) {
            Verdict::Agree => {}
            Verdict::ReferenceWorse => reference_worse += 1,
            Verdict::SolverWorse(message) => defects.push(message),
        }
    }
    assert!(
        defects.is_empty(),
        "{} defects:\n{}",
        defects.len(),
        defects.join("\n")
    );
    assert!(
        (reference_failed + reference_worse) * 100 <= reference_percent * problems,
        "clarabel failed on {reference_failed} problems and stopped short on {reference_worse}"
    );
    // The generator must exercise infeasible levels and active inequalities.
    assert!(
        infeasible_levels > problems / 2,
        "{infeasible_levels} infeasible levels"
    );
    assert!(active_rows > problems, "{active_rows} active rows");
    eprintln!(
        "{problems} problems: {infeasible_levels} infeasible levels, {active_rows} active rows, \
         reference failed on {reference_failed} and stopped short on {reference_worse}"
    );
}
