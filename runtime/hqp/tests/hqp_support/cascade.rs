//! The reference: the lexicographic optimum as a cascade of convex QPs, one per level, solved by
//! the interior-point solver clarabel, followed by the least-norm QP in the optimal set.
//!
//! Level `k` solves `min ½‖w‖² + ½‖v‖²` over `(x, w, v)` with `A_k x − w = b_k`,
//! `l_k ≤ C_k x − v ≤ u_k`, and, for every level `j < k`, `A_j x = b_j + w_j*` and
//! `l_j ≤ C_j x − v_j* ≤ u_j`, where the optimal slacks `w_j*`, `v_j*` are recomputed from the
//! optimal `x` of level `j` so that it satisfies them exactly.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use sot_hqp::{Problem, Regularization};

/// The reference optimum.
#[derive(Clone, Debug)]
pub struct Reference {
    /// `x` after the least-norm QP, `(n)`.
    pub x: Vec<f64>,
    /// Slack norm of each level at `x`.
    pub slack_norms: Vec<f64>,
}

fn settings() -> DefaultSettings<f64> {
    DefaultSettings {
        verbose: false,
        tol_gap_abs: 1e-12,
        tol_gap_rel: 1e-12,
        tol_feas: 1e-12,
        tol_ktratio: 1e-10,
        max_iter: 400,
        ..DefaultSettings::default()
    }
}

/// Triplets of a constraint matrix being assembled row by row.
struct Rows {
    i: Vec<usize>,
    j: Vec<usize>,
    v: Vec<f64>,
    b: Vec<f64>,
}

impl Rows {
    fn new() -> Self {
        Rows {
            i: Vec::new(),
            j: Vec::new(),
            v: Vec::new(),
            b: Vec::new(),
        }
    }

    /// Appends `coefficients · x + extra · z[extra_col] (≤ or =) rhs`.
    fn push(&mut self, sign: f64, coefficients: &[f64], extra: Option<(usize, f64)>, rhs: f64) {
        let r = self.b.len();
        for (c, &a) in coefficients.iter().enumerate() {
            if a != 0.0 {
                self.i.push(r);
                self.j.push(c);
                self.v.push(sign * a);
            }
        }
        if let Some((col, a)) = extra {
            self.i.push(r);
            self.j.push(col);
            self.v.push(sign * a);
        }
        self.b.push(sign * rhs);
    }
}

/// Relative violation above which the reference takes a row as violated at its optimum; below
/// it, the difference is the interior-point solver's own accuracy.
const VIOLATED: f64 = 1e-7;

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Signed violation of `l ≤ v ≤ u`.
fn violation(v: f64, l: f64, u: f64) -> f64 {
    if v > u {
        v - u
    } else if v < l {
        v - l
    } else {
        0.0
    }
}

/// Slack norm of each level at `x`.
pub fn slack_norms(problem: &Problem, x: &[f64]) -> Vec<f64> {
    problem
        .levels
        .iter()
        .map(|level| {
            let eq = &level.equalities;
            let ineq = &level.inequalities;
            let mut s = 0.0;
            for i in 0..eq.rows() {
                let w = dot(eq.a.row(i), x) - eq.b[i];
                s += w * w;
            }
            for i in 0..ineq.rows() {
                let w = violation(dot(ineq.c.row(i), x), ineq.lower[i], ineq.upper[i]);
                s += w * w;
            }
            f64::sqrt(s)
        })
        .collect()
}

/// Adds the constraints that keep the optimum of `level` (fixed at the slacks of `x_opt`).
fn keep(problem: &Problem, level: usize, x_opt: &[f64], eq: &mut Rows, ineq: &mut Rows) {
    let l = &problem.levels[level];
    for i in 0..l.equalities.rows() {
        let a = l.equalities.a.row(i);
        eq.push(1.0, a, None, dot(a, x_opt));
    }
    for i in 0..l.inequalities.rows() {
        let c = l.inequalities.c.row(i);
        let (lo, up) = (l.inequalities.lower[i], l.inequalities.upper[i]);
        let value = dot(c, x_opt);
        let v = violation(value, lo, up);
        let bound = if v > 0.0 { up } else { lo };
        if v.abs() > VIOLATED * (1.0 + bound.abs()) {
            eq.push(1.0, c, None, value);
        } else {
            // Relaxed by the solver's own tiny violation, so that `x_opt` stays feasible.
            if up.is_finite() {
                ineq.push(1.0, c, None, up.max(value));
            }
            if lo.is_finite() {
                ineq.push(-1.0, c, None, lo.min(value));
            }
        }
    }
}

/// Solves one QP: `min ½ zᵀ P z + qᵀ z` with `P` diagonal on the columns `quad`.
fn solve_qp(
    nz: usize,
    quad: std::ops::Range<usize>,
    q: &[f64],
    eq: &Rows,
    ineq: &Rows,
) -> Option<Vec<f64>> {
    let idx: Vec<usize> = quad.collect();
    let p = CscMatrix::new_from_triplets(nz, nz, idx.clone(), idx.clone(), vec![1.0; idx.len()]);
    let (me, mi) = (eq.b.len(), ineq.b.len());
    let mut i = eq.i.clone();
    let mut j = eq.j.clone();
    let mut v = eq.v.clone();
    i.extend(ineq.i.iter().map(|r| r + me));
    j.extend(&ineq.j);
    v.extend(&ineq.v);
    let a = CscMatrix::new_from_triplets(me + mi, nz, i, j, v);
    let mut b = eq.b.clone();
    b.extend(&ineq.b);
    let mut cones = Vec::new();
    if me > 0 {
        cones.push(SupportedConeT::ZeroConeT(me));
    }
    if mi > 0 {
        cones.push(SupportedConeT::NonnegativeConeT(mi));
    }
    let mut solver = DefaultSolver::new(&p, q, &a, &b, &cones, settings()).ok()?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Some(solver.solution.x.clone()),
        _ => None,
    }
}

/// The cascade; `None` when clarabel fails on a level. Damping must be zero.
pub fn cascade(problem: &Problem) -> Option<Reference> {
    let n = problem.n();
    let mut keep_eq = Rows::new();
    let mut keep_ineq = Rows::new();
    let mut x = vec![0.0; n];
    for (k, level) in problem.levels.iter().enumerate() {
        assert_eq!(level.damping, 0.0, "the cascade reference has no damping");
        let (me, mi) = (level.equalities.rows(), level.inequalities.rows());
        let nz = n + me + mi;
        let mut eq = Rows::new();
        let mut ineq = Rows::new();
        eq.i.clone_from(&keep_eq.i);
        eq.j.clone_from(&keep_eq.j);
        eq.v.clone_from(&keep_eq.v);
        eq.b.clone_from(&keep_eq.b);
        ineq.i.clone_from(&keep_ineq.i);
        ineq.j.clone_from(&keep_ineq.j);
        ineq.v.clone_from(&keep_ineq.v);
        ineq.b.clone_from(&keep_ineq.b);
        for i in 0..me {
            eq.push(
                1.0,
                level.equalities.a.row(i),
                Some((n + i, -1.0)),
                level.equalities.b[i],
            );
        }
        for i in 0..mi {
            let c = level.inequalities.c.row(i);
            let (lo, up) = (level.inequalities.lower[i], level.inequalities.upper[i]);
            if up.is_finite() {
                ineq.push(1.0, c, Some((n + me + i, -1.0)), up);
            }
            if lo.is_finite() {
                ineq.push(-1.0, c, Some((n + me + i, -1.0)), lo);
            }
        }
        let z = solve_qp(nz, n..nz, &vec![0.0; nz], &eq, &ineq)?;
        x.copy_from_slice(&z[..n]);
        keep(problem, k, &x, &mut keep_eq, &mut keep_ineq);
    }
    let q: Vec<f64> = match &problem.regularization {
        Regularization::Target(t) => t.iter().map(|v| -v).collect(),
        _ => vec![0.0; n],
    };
    if problem.regularization != Regularization::Off {
        x = solve_qp(n, 0..n, &q, &keep_eq, &keep_ineq)?;
    }
    let slack_norms = slack_norms(problem, &x);
    Some(Reference { x, slack_norms })
}
