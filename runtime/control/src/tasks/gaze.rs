//! The gaze task: a camera frame's optical axis pointing at a point, as image-plane coordinates.

use nalgebra::{DVector, Matrix3, Matrix6xX, Vector3};

use sot_model::dynamics::{frame_placement, Data};
use sot_model::model::{FrameId, Model};
use sot_schedule::eval::ReferenceSample;

use super::TaskSpace;

/// Half-angle (rad) of the cone about the optical axis inside which the error is the exact
/// image-plane projection; outside it (a target beside or behind the camera) the error is
/// saturated at `tan` of this angle (fading to zero over [`GAZE_BACK_FADE`] before the back
/// axis) and the rows turn the camera towards the target.
pub const GAZE_MAX_ANGLE: f64 = std::f64::consts::FRAC_PI_3;

/// The angle (rad) before the back axis over which the saturated error fades to zero. Right
/// behind the camera the error's direction on the image plane is undefined, and a target
/// crossing the back axis flips it: at the cone's full magnitude the task's command would flip
/// from turning one way at `kp tan 60°` to the other within one cycle, and a whole body turns
/// with it (`tests/scenarios/gaze_past_the_camera.sot`, measured when the saturated rows still
/// turned the base: 39 contact-solver cap hits with the full magnitude, none with the fade). Faded, the error is continuous across the axis; the
/// task's measure stays the true angle.
pub const GAZE_BACK_FADE: f64 = std::f64::consts::FRAC_PI_6;

/// The fastest the gaze's feedback may ask the camera to turn (rad/s, in image-plane units
/// inside the cone): `kp e` is scaled so that `kp ‖e‖ / kv` stays within it (the task-space
/// velocity saturation of Khatib 1987). A head turns at about this rate; without the bound a
/// gaze that has fallen behind its target (after it was out of reach) asks for `kp ‖e‖ / kv`,
/// 3.9 rad/s at the cone's edge with kp 20, and the whole body rushes to catch up
/// (`tests/scenarios/gaze_past_the_camera.sot`: 82 contact-solver cap hits as the pelvis twists
/// back towards the target at 6.1 s, none with the bound).
pub const GAZE_MAX_RATE: f64 = 1.0;

/// Below this distance (m) between the camera and its target the direction is undefined: the
/// rows are zero and the evaluation is counted singular.
pub const GAZE_TARGET_MIN: f64 = 1e-3;

/// The target `p` expressed in the camera basis `C = [u₁ u₂ n]` of frame F (n the optical
/// axis), `s = Cᵀ R_WFᵀ (p − p_WF)`, projected on the image plane: `e = (s₁/s₃, s₂/s₃)`
/// (Chaumette and Hutchinson 2006, visual servo control, the point feature). The reference is
/// the target point in W with its derivatives; the error's own reference is zero, so the
/// target's motion enters the error rate and the drift.
#[derive(Debug, Clone)]
pub struct GazeTask {
    /// The camera frame.
    pub frame: FrameId,
    /// The camera basis in F: the image axes `u₁`, `u₂` and the optical axis `n` as columns.
    pub basis: Matrix3<f64>,
}

impl GazeTask {
    /// A gaze task on `frame` with optical axis `axis` (in F, non-zero). The image axes are
    /// F's x and y for `axis = z`, and in general x (or y, when x is near the axis) made
    /// orthogonal to the axis, then `n × u₁`.
    pub fn new(frame: FrameId, axis: Vector3<f64>) -> GazeTask {
        let n = axis.normalize();
        let seed = if n.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let u1 = (seed - n * n.dot(&seed)).normalize();
        let u2 = n.cross(&u1);
        GazeTask {
            frame,
            basis: Matrix3::from_columns(&[u1, u2, n]),
        }
    }

    pub(super) fn value(&self, model: &Model, data: &mut Data, q: &DVector<f64>, out: &mut [f64]) {
        sot_model::dynamics::forward_kinematics_positions(model, data, q);
        let X_WF = frame_placement(model, data, self.frame);
        let p = X_WF.translation + X_WF.rotation * self.basis.column(2);
        out[..3].copy_from_slice(p.as_slice());
    }

    pub(super) fn evaluate(
        &self,
        model: &Model,
        data: &mut Data,
        v: &DVector<f64>,
        sample: &ReferenceSample,
        jacobian: &mut Matrix6xX<f64>,
        space: &mut TaskSpace,
    ) {
        let (X_WF, V, A) = super::frame_motion(model, data, self.frame, jacobian);
        // Camera axes in W, a_i = R_WF C e_i.
        let axes = X_WF.rotation * self.basis;
        let p = Vector3::new(sample.value[0], sample.value[1], sample.value[2]);
        let p_dot = Vector3::new(sample.d1[0], sample.d1[1], sample.d1[2]);
        let p_ddot = Vector3::new(sample.d2[0], sample.d2[1], sample.d2[2]);
        let (omega, v_o) = (V.angular, V.linear);
        let r = p - X_WF.translation;
        let distance = r.norm();
        if distance.is_nan() || distance < GAZE_TARGET_MIN {
            space.singular_evaluations += 1;
            space.jacobian.fill(0.0);
            space.drift.fill(0.0);
            space.error.fill(0.0);
            space.error_rate.fill(0.0);
            space.angle = 0.0;
            return;
        }
        // s_i = a_i·r, ṡ_i = a_i·w with w = r × ω + ṙ, ṙ = ṗ − v_o (ȧ_i = ω × a_i);
        // s̈_i = J_s,i q̈ + a_i·(w × ω + ṙ × ω + r × α_ω − α_v + p̈), J_s,i = a_iᵀ([r]× J_ω − J_v).
        let r_dot = p_dot - v_o;
        let w = r.cross(&omega) + r_dot;
        let curvature =
            w.cross(&omega) + r_dot.cross(&omega) + r.cross(&A.angular) - A.linear + p_ddot;
        let s = axes.transpose() * r;
        let s_dot = axes.transpose() * w;
        let s_drift = axes.transpose() * curvature;
        let z = s.z;
        // The angle between the optical axis and the target, the task's measure (`atan2`, which
        // stays accurate next to 0 and 180°, where `acos` does not).
        space.angle = s.x.hypot(s.y).atan2(z);
        if z >= distance * GAZE_MAX_ANGLE.cos() {
            // e_k = s_k/z, ė_k = (ṡ_k − e_k ż)/z, ë_k = (s̈_k − e_k z̈ − 2 ė_k ż)/z.
            for k in 0..2 {
                let e = s[k] / z;
                let e_dot = (s_dot[k] - e * s_dot.z) / z;
                space.error[k] = e;
                space.error_rate[k] = e_dot;
                space.drift[k] = (s_drift[k] - e * s_drift.z - 2.0 * e_dot * s_dot.z) / z;
            }
            for col in 0..jacobian.ncols() {
                let jv = Vector3::new(jacobian[(0, col)], jacobian[(1, col)], jacobian[(2, col)]);
                let jw = Vector3::new(jacobian[(3, col)], jacobian[(4, col)], jacobian[(5, col)]);
                let js = axes.transpose() * (r.cross(&jw) - jv);
                for k in 0..2 {
                    space.jacobian[(k, col)] = (js[k] - space.error[k] * js.z) / z;
                }
            }
        } else {
            // Outside the cone: the error keeps its direction on the image plane at the cone's
            // magnitude (faded to zero at the back axis), and the rows are the camera's turning
            // rates on the robot's base, (−a₂·ω_r, a₁·ω_r) with ω_r = ω − ω_B, which move the
            // image point like ė near the axis. The target is out of the gaze's reach there:
            // the rows turn the head on the trunk (the joints between the base and the camera)
            // and leave the base's orientation, hence the legs, to the balance levels; with the
            // base's columns, a target behind the head pitched the whole body back at 3.7 rad/s
            // (`tests/scenarios/gaze_past_the_camera.sot`). With ȧ = ω × a and a free-flyer
            // root, whose angular acceleration at q̈ = 0 is zero, the drift is
            // c_k·(α_ω + ω × ω_B).
            space.singular_evaluations += 1;
            let rho = s.x.hypot(s.y);
            let direction = if rho > 1e-12 * distance {
                (s.x / rho, s.y / rho)
            } else {
                (1.0, 0.0)
            };
            let magnitude = GAZE_MAX_ANGLE.tan()
                * ((std::f64::consts::PI - space.angle) / GAZE_BACK_FADE).clamp(0.0, 1.0);
            space.error[0] = magnitude * direction.0;
            space.error[1] = magnitude * direction.1;
            let c = [-axes.column(1).into_owned(), axes.column(0).into_owned()];
            // The base's velocity columns, and its angular velocity in W (the base's share of
            // the camera's, J_ω on those columns times v).
            let base = model
                .free_flyer()
                .map_or(0..0, |joint| joint.idx_v..joint.idx_v + joint.nv);
            let mut omega_base = Vector3::zeros();
            for col in base.clone() {
                omega_base +=
                    Vector3::new(jacobian[(3, col)], jacobian[(4, col)], jacobian[(5, col)])
                        * v[col];
            }
            let omega_r = omega - omega_base;
            let alpha_r = A.angular + omega.cross(&omega_base);
            for (k, c_k) in c.iter().enumerate() {
                space.error_rate[k] = c_k.dot(&omega_r);
                space.drift[k] = c_k.dot(&alpha_r);
            }
            for col in 0..jacobian.ncols() {
                let jw = Vector3::new(jacobian[(3, col)], jacobian[(4, col)], jacobian[(5, col)]);
                for (k, c_k) in c.iter().enumerate() {
                    space.jacobian[(k, col)] = if base.contains(&col) {
                        0.0
                    } else {
                        c_k.dot(&jw)
                    };
                }
            }
        }
    }
}
