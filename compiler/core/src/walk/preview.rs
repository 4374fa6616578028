//! ZMP preview control on the cart-table model (Kajita et al., ICRA 2003): the gains of the
//! discrete LQ tracker with preview, and the CoM that the gains plan from a ZMP reference.
//!
//! The cart-table model is the linear inverted pendulum at a constant CoM height `z_c`: per
//! horizontal axis the state is `x = [c, ċ, c̈]`, the input the jerk `u = c⃛`, and the output the
//! ZMP `p = c − (z_c / g) c̈` (Kajita 2003, eq. 4–5). The tracker is the one of Katayama et al.
//! (1985) that Kajita uses: an integrator of the ZMP error is appended to the state, the
//! discrete algebraic Riccati equation of the augmented system gives the feedback gains
//! `(G_i, G_x)`, and its closed loop gives the preview gains `G_p(j)` (Kajita 2003, eq. 8–11).

use nalgebra::{Matrix3, Matrix4, RowVector3, Vector3, Vector4};

/// Standard gravity (m/s²), the value the model and the simulator use.
const GRAVITY: f64 = 9.81;

/// Largest change of an entry of the Riccati solution between two iterations that counts as
/// converged, relative to the largest entry: far below the gains' last printed digit.
const RICCATI_TOLERANCE: f64 = 1e-12;

/// Iterations of the Riccati recursion before it is declared divergent. At a 5 ms step with
/// Kajita's weights it converges in about 2,000.
const RICCATI_MAX_ITERATIONS: usize = 200_000;

/// The parameters of the preview controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreviewParams {
    /// The sampling period (s).
    pub dt: f64,
    /// The CoM height above the ground, constant in the model (m).
    pub com_height: f64,
    /// The preview horizon, in samples.
    pub horizon: usize,
    /// The weight of the ZMP tracking error, `Q_e`.
    pub error_weight: f64,
    /// The weight of the jerk, `R`.
    pub jerk_weight: f64,
}

impl PreviewParams {
    /// Kajita's values at a CoM height: a 5 ms step, a 1.6 s preview, `Q_e = 1`, `R = 1e-6`.
    pub fn kajita(com_height: f64) -> PreviewParams {
        PreviewParams {
            dt: 0.005,
            com_height,
            horizon: 320,
            error_weight: 1.0,
            jerk_weight: 1e-6,
        }
    }
}

/// The gains of the preview controller, and the model they were computed for.
#[derive(Debug, Clone, PartialEq)]
pub struct PreviewGains {
    /// The parameters the gains were computed for.
    pub params: PreviewParams,
    /// The state transition `A` of one axis.
    pub a: Matrix3<f64>,
    /// The input vector `b` of one axis.
    pub b: Vector3<f64>,
    /// The output row `c = [1, 0, −z_c/g]`.
    pub c: RowVector3<f64>,
    /// The gain on the integral of the ZMP error, `G_i`.
    pub integral: f64,
    /// The state feedback gain, `G_x`.
    pub state: RowVector3<f64>,
    /// The preview gains `G_p(1) … G_p(N)` on the future ZMP reference, (horizon).
    pub preview: Vec<f64>,
}

/// Why the gains could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PreviewError {
    /// A parameter is not finite and positive.
    #[error("the preview parameter `{0}` must be finite and positive")]
    Parameter(&'static str),
    /// The Riccati recursion did not converge.
    #[error("the Riccati recursion of the preview controller did not converge")]
    Riccati,
}

impl PreviewGains {
    /// Computes the gains of the cart-table preview controller for `params`.
    pub fn new(params: PreviewParams) -> Result<PreviewGains, PreviewError> {
        for (name, value) in [
            ("dt", params.dt),
            ("com_height", params.com_height),
            ("error_weight", params.error_weight),
            ("jerk_weight", params.jerk_weight),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(PreviewError::Parameter(name));
            }
        }
        if params.horizon == 0 {
            return Err(PreviewError::Parameter("horizon"));
        }
        let t = params.dt;
        // The cart-table model sampled at `t` (Kajita 2003, eq. 6).
        let a = Matrix3::new(1.0, t, t * t / 2.0, 0.0, 1.0, t, 0.0, 0.0, 1.0);
        let b = Vector3::new(t * t * t / 6.0, t * t / 2.0, t);
        let c = RowVector3::new(1.0, 0.0, -params.com_height / GRAVITY);
        // The augmented system of the error integral and the state increment:
        // Ã = [1, cA; 0, A], b̃ = [cb; b], Q̃ = diag(Q_e, 0, 0, 0).
        let ca = c * a;
        let mut a1 = Matrix4::zeros();
        a1[(0, 0)] = 1.0;
        for j in 0..3 {
            a1[(0, j + 1)] = ca[j];
            for i in 0..3 {
                a1[(i + 1, j + 1)] = a[(i, j)];
            }
        }
        let b1 = Vector4::new((c * b)[0], b[0], b[1], b[2]);
        let mut q1 = Matrix4::zeros();
        q1[(0, 0)] = params.error_weight;
        let r = params.jerk_weight;
        // P = Q̃ + ÃᵀPÃ − ÃᵀPb̃ (R + b̃ᵀPb̃)⁻¹ b̃ᵀPÃ, iterated from Q̃ to its fixed point.
        let mut p = q1;
        let mut converged = false;
        for _ in 0..RICCATI_MAX_ITERATIONS {
            let pb = p * b1;
            let s = r + b1.dot(&pb);
            let pa = p * a1;
            let next = q1 + a1.transpose() * pa - (a1.transpose() * pb) * (pb.transpose() * a1) / s;
            let scale = next.amax().max(1.0);
            let change = (next - p).amax();
            p = next;
            if !p.iter().all(|v| v.is_finite()) {
                return Err(PreviewError::Riccati);
            }
            if change <= RICCATI_TOLERANCE * scale {
                converged = true;
                break;
            }
        }
        if !converged {
            return Err(PreviewError::Riccati);
        }
        // K = (R + b̃ᵀPb̃)⁻¹ b̃ᵀPÃ = [G_i, G_x].
        let pb = p * b1;
        let s = r + b1.dot(&pb);
        let k = (pb.transpose() * a1) / s;
        let integral = k[0];
        let state = RowVector3::new(k[1], k[2], k[3]);
        // The preview gains: X₁ = −Ã_cᵀ P Ĩ, G_p(j) = (R + b̃ᵀPb̃)⁻¹ b̃ᵀ X_j, X_{j+1} = Ã_cᵀ X_j,
        // with the closed loop Ã_c = Ã − b̃K and Ĩ = [1, 0, 0, 0]ᵀ (Kajita 2003, eq. 11).
        let closed = a1 - b1 * k;
        let mut x = -(closed.transpose() * p * Vector4::new(1.0, 0.0, 0.0, 0.0));
        let mut preview = Vec::with_capacity(params.horizon);
        for _ in 0..params.horizon {
            preview.push(b1.dot(&x) / s);
            x = closed.transpose() * x;
        }
        Ok(PreviewGains {
            params,
            a,
            b,
            c,
            integral,
            state,
            preview,
        })
    }

    /// Plans one axis: the CoM states `[c, ċ, c̈]` at every sample of `zmp_reference`, starting
    /// at rest at `start` (samples past the end of the reference repeat its last value).
    pub fn plan_axis(&self, start: f64, zmp_reference: &[f64]) -> Vec<Vector3<f64>> {
        let n = zmp_reference.len();
        let last = zmp_reference.last().copied().unwrap_or(start);
        let reference = |k: usize| zmp_reference.get(k).copied().unwrap_or(last);
        let mut x = Vector3::new(start, 0.0, 0.0);
        let mut error_sum = 0.0;
        let mut states = Vec::with_capacity(n);
        for k in 0..n {
            states.push(x);
            // u(k) = −G_i Σ (p(i) − p_ref(i)) − G_x x(k) − Σ_j G_p(j) p_ref(k + j).
            error_sum += (self.c * x)[0] - reference(k);
            let mut previewed = 0.0;
            for (j, gain) in self.preview.iter().enumerate() {
                previewed += gain * reference(k + 1 + j);
            }
            let u = -self.integral * error_sum - (self.state * x)[0] - previewed;
            x = self.a * x + self.b * u;
        }
        states
    }

    /// The cart-table ZMP `c − (z_c/g) c̈` of a CoM state.
    pub fn zmp(&self, state: &Vector3<f64>) -> f64 {
        (self.c * state)[0]
    }
}
