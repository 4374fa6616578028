//! Geometric retargeting of one frame by nonlinear least squares (seed III-B: "the robot
//! configuration is adjusted to fit at best the measured body positions and orientations"):
//! Levenberg–Marquardt over the free-flyer base and the joints, with the joint limits as bounds
//! (projected steps), a warm start from the previous frame and a small velocity regularisation.
//! Every buffer is allocated once, in [`Solver::new`].

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6xX, Vector3};
use sot_model::dynamics::{
    difference, forward_kinematics_positions, frame_jacobian, frame_placement, integrate, Data,
    ReferenceFrame,
};
use sot_model::model::{FrameId, Model};
use sot_model::spatial::log3;

/// Weight of the velocity regularisation `λ |q ⊖ q_prev|²` against the targets' errors: small,
/// so that it only picks the smoothest of equally good fits (a joint the targets do not fix
/// keeps its previous value) and does not lag a fast motion (its pull is 1e-4 of a 1 m error).
const VELOCITY_WEIGHT: f64 = 1e-4;
/// Starting Levenberg–Marquardt damping, relative to the regularised normal matrix.
const INITIAL_DAMPING: f64 = 1e-3;
/// The damping's cap: steps are then a millionth of Gauss–Newton's, a stop in all but name.
const LARGEST_DAMPING: f64 = 1e6;
/// A step whose largest component is below this (rad or m) ends the iterations: far below
/// any capture's noise (0.1 mm, 1e-5 rad).
const STEP_TOLERANCE: f64 = 1e-5;

/// One target of the solver: a robot frame and its weights.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameTarget {
    /// The robot frame.
    pub frame: FrameId,
    /// The weight of the position error.
    pub position_weight: f64,
    /// The weight of the orientation error.
    pub orientation_weight: f64,
    /// `p_FP_F`: the point of the frame that follows the goal's position (zero: its origin).
    pub point: Vector3<f64>,
}

/// The goal of one target at one frame: `p_WF` and `R_WF`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Goal {
    /// The goal position in W.
    pub p_WF: Vector3<f64>,
    /// The goal orientation in W.
    pub R_WF: Matrix3<f64>,
}

/// What one frame's solve did.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct FrameFit {
    /// The number of iterations run.
    pub iterations: usize,
    /// The weighted cost at the end.
    pub cost: f64,
}

/// The retargeting solver of one robot and one set of targets.
#[derive(Clone, Debug)]
pub struct Solver {
    model: Model,
    data: Data,
    targets: Vec<FrameTarget>,
    /// The current configuration, (nq).
    q: DVector<f64>,
    /// The previous frame's solution, (nq).
    q_prev: DVector<f64>,
    /// A trial configuration, (nq).
    q_try: DVector<f64>,
    /// The step, (nv).
    dv: DVector<f64>,
    /// `q_prev ⊖ q`, (nv).
    dq_prev: DVector<f64>,
    /// The normal matrix `Jᵀ W J + λ I + μ D`, factorised in place, (nv x nv).
    H: DMatrix<f64>,
    /// The gradient `Jᵀ W e + λ (q_prev ⊖ q)`, (nv).
    g: DVector<f64>,
    /// One frame's Jacobian, local-world-aligned, (6 x nv).
    J: Matrix6xX<f64>,
    /// Levenberg–Marquardt damping.
    mu: f64,
}

impl Solver {
    /// A solver for `targets` on `model`, starting at `q0` (nq).
    pub fn new(model: &Model, targets: Vec<FrameTarget>, q0: &DVector<f64>) -> Solver {
        let nv = model.nv();
        Solver {
            data: Data::new(model),
            model: model.clone(),
            targets,
            q: q0.clone(),
            q_prev: q0.clone(),
            q_try: q0.clone(),
            dv: DVector::zeros(nv),
            dq_prev: DVector::zeros(nv),
            H: DMatrix::zeros(nv, nv),
            g: DVector::zeros(nv),
            J: Matrix6xX::zeros(nv),
            mu: INITIAL_DAMPING,
        }
    }

    /// The current configuration, (nq).
    pub fn q(&self) -> &DVector<f64> {
        &self.q
    }

    /// Sets the current configuration (the warm start of the next frame), (nq).
    pub fn set_q(&mut self, q: &DVector<f64>) {
        self.q.copy_from(q);
        self.q_prev.copy_from(q);
    }

    /// `sum w_p |e_p|² + w_o |e_o|²` at the kinematics in `data`.
    fn target_cost(&self, goals: &[Goal]) -> f64 {
        let mut cost = 0.0;
        for (target, goal) in self.targets.iter().zip(goals) {
            let X_WF = frame_placement(&self.model, &self.data, target.frame);
            if target.position_weight > 0.0 {
                let p = X_WF.translation + X_WF.rotation * target.point;
                cost += target.position_weight * (goal.p_WF - p).norm_squared();
            }
            if target.orientation_weight > 0.0 {
                let e_o = log3(&(goal.R_WF * X_WF.rotation.transpose()));
                cost += target.orientation_weight * e_o.norm_squared();
            }
        }
        cost
    }

    fn regularisation(&mut self, q: usize) -> f64 {
        let from = if q == 0 { &self.q } else { &self.q_try };
        difference(&self.model, from, &self.q_prev, &mut self.dq_prev);
        VELOCITY_WEIGHT * self.dq_prev.norm_squared()
    }

    /// Fits the robot to `goals` (one per target), warm-started from the current configuration,
    /// in at most `max_iterations` iterations; the result is [`Solver::q`].
    pub fn solve(&mut self, goals: &[Goal], max_iterations: usize) -> FrameFit {
        debug_assert_eq!(goals.len(), self.targets.len());
        self.q_prev.copy_from(&self.q);
        // Each frame starts with the same damping: a frame that sat at its optimum (where
        // every trial is rejected by rounding) must not leave the next one crawling.
        self.mu = INITIAL_DAMPING;
        forward_kinematics_positions(&self.model, &mut self.data, &self.q);
        let mut cost = self.target_cost(goals) + self.regularisation(0);
        let mut iterations = 0;
        while iterations < max_iterations {
            iterations += 1;
            self.linearise(goals);
            // (H + μ diag(H)) dv = g.
            for k in 0..self.H.nrows() {
                let d = self.H[(k, k)];
                self.H[(k, k)] = d + self.mu * d.max(1e-9);
            }
            if !cholesky_solve(&mut self.H, &mut self.g) {
                self.mu = (self.mu * 10.0).min(LARGEST_DAMPING);
                continue;
            }
            self.dv.copy_from(&self.g);
            integrate(&self.model, &self.q, &self.dv, 1.0, &mut self.q_try);
            for k in 0..self.q_try.len() {
                let (lo, hi) = (
                    self.model.lower_position_limit()[k],
                    self.model.upper_position_limit()[k],
                );
                if lo < hi {
                    self.q_try[k] = self.q_try[k].clamp(lo, hi);
                }
            }
            forward_kinematics_positions(&self.model, &mut self.data, &self.q_try);
            let trial = self.target_cost(goals) + self.regularisation(1);
            let step = self.dv.amax();
            if trial <= cost {
                std::mem::swap(&mut self.q, &mut self.q_try);
                let gain = cost - trial;
                cost = trial;
                self.mu = (self.mu * 0.3).max(1e-9);
                if step < STEP_TOLERANCE || gain < 1e-14 {
                    break;
                }
            } else {
                self.mu = (self.mu * 10.0).min(LARGEST_DAMPING);
                forward_kinematics_positions(&self.model, &mut self.data, &self.q);
                if step < STEP_TOLERANCE {
                    break;
                }
            }
        }
        FrameFit { iterations, cost }
    }

    /// `H = Jᵀ W J + λ I`, `g = Jᵀ W e + λ (q_prev ⊖ q)` at the kinematics in `data`.
    fn linearise(&mut self, goals: &[Goal]) {
        let nv = self.model.nv();
        self.H.fill(0.0);
        difference(&self.model, &self.q, &self.q_prev, &mut self.dq_prev);
        for k in 0..nv {
            self.H[(k, k)] = VELOCITY_WEIGHT;
            self.g[k] = VELOCITY_WEIGHT * self.dq_prev[k];
        }
        for (target, goal) in self.targets.iter().zip(goals) {
            frame_jacobian(
                &self.model,
                &self.data,
                target.frame,
                ReferenceFrame::LocalWorldAligned,
                &mut self.J,
            );
            let X_WF = frame_placement(&self.model, &self.data, target.frame);
            let r = X_WF.rotation * target.point;
            if target.point != Vector3::zeros() {
                // The point's velocity is v + ω × r: its rows are J_v + J_ω × r, column by column.
                for a in 0..nv {
                    let w = Vector3::new(self.J[(3, a)], self.J[(4, a)], self.J[(5, a)]);
                    let add = w.cross(&r);
                    for k in 0..3 {
                        self.J[(k, a)] += add[k];
                    }
                }
            }
            let e_p = goal.p_WF - (X_WF.translation + r);
            let e_o = log3(&(goal.R_WF * X_WF.rotation.transpose()));
            let rows: [(usize, f64, f64); 6] = [
                (0, target.position_weight, e_p.x),
                (1, target.position_weight, e_p.y),
                (2, target.position_weight, e_p.z),
                (3, target.orientation_weight, e_o.x),
                (4, target.orientation_weight, e_o.y),
                (5, target.orientation_weight, e_o.z),
            ];
            for (row, w, e) in rows {
                if w == 0.0 {
                    continue;
                }
                // Only the columns of the frame's supporting joints are non-zero.
                for a in 0..nv {
                    let ja = self.J[(row, a)];
                    if ja == 0.0 {
                        continue;
                    }
                    let wja = w * ja;
                    self.g[a] += wja * e;
                    for b in 0..=a {
                        self.H[(a, b)] += wja * self.J[(row, b)];
                    }
                }
            }
        }
    }
}

/// Solves `H x = b` in place (x into `b`) by the Cholesky factorisation of the symmetric
/// positive definite `H`, of which only the lower triangle is read; false when `H` is not
/// positive definite.
fn cholesky_solve(H: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
    let n = H.nrows();
    // H = L Lᵀ (Golub and Van Loan 2013, Alg. 4.2.2), L in the lower triangle.
    for j in 0..n {
        let mut d = H[(j, j)];
        for k in 0..j {
            d -= H[(j, k)] * H[(j, k)];
        }
        if d <= 0.0 || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        H[(j, j)] = d;
        for i in j + 1..n {
            let mut s = H[(i, j)];
            for k in 0..j {
                s -= H[(i, k)] * H[(j, k)];
            }
            H[(i, j)] = s / d;
        }
    }
    // L y = b, then Lᵀ x = y.
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= H[(i, k)] * b[k];
        }
        b[i] = s / H[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= H[(k, i)] * b[k];
        }
        b[i] = s / H[(i, i)];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves_a_known_system() {
        let mut H = DMatrix::from_row_slice(3, 3, &[4.0, 0.0, 0.0, 2.0, 5.0, 0.0, 0.6, 1.0, 3.0]);
        let full = DMatrix::from_row_slice(3, 3, &[4.0, 2.0, 0.6, 2.0, 5.0, 1.0, 0.6, 1.0, 3.0]);
        let x = DVector::from_vec(vec![1.0, -2.0, 0.5]);
        let mut b = &full * &x;
        assert!(cholesky_solve(&mut H, &mut b));
        assert!((b - x).amax() < 1e-12);
        let mut singular = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 1.0, 1.0]);
        let mut b = DVector::from_vec(vec![1.0, 1.0]);
        assert!(!cholesky_solve(&mut singular, &mut b));
    }
}
