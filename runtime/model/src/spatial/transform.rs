//! Rigid transforms `X_AB` in SE(3), their action on spatial vectors, and the exponential map.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use super::{Force, Motion};

/// A rigid transform `X_AB`: the placement of frame B in frame A.
///
/// A point with coordinates `p_B` in B has coordinates `p_A = rotation * p_B + translation` in A.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Se3 {
    /// Rotation `R_AB`, whose columns are the axes of B expressed in A.
    pub rotation: Matrix3<f64>,
    /// Translation `p_AoBo_A`, the origin of B expressed in A.
    pub translation: Vector3<f64>,
}

impl Default for Se3 {
    fn default() -> Self {
        Self::identity()
    }
}

impl Se3 {
    /// The identity transform.
    pub fn identity() -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// Builds a transform from a rotation and a translation.
    pub fn new(rotation: Matrix3<f64>, translation: Vector3<f64>) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// Builds a transform from a translation and roll-pitch-yaw angles (URDF convention:
    /// `R = Rz(yaw) Ry(pitch) Rx(roll)`).
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let rotation =
            UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]).to_rotation_matrix();
        Self::new(*rotation.matrix(), Vector3::from(xyz))
    }

    /// Composition `X_AC = X_AB * X_BC`.
    #[inline]
    pub fn compose(&self, X_BC: &Se3) -> Se3 {
        Se3 {
            rotation: self.rotation * X_BC.rotation,
            translation: self.rotation * X_BC.translation + self.translation,
        }
    }

    /// Inverse transform `X_BA`.
    #[inline]
    pub fn inverse(&self) -> Se3 {
        let R_BA = self.rotation.transpose();
        Se3 {
            rotation: R_BA,
            translation: -(R_BA * self.translation),
        }
    }

    /// Transforms a point: `p_A = X_AB * p_B`.
    #[inline]
    pub fn act_point(&self, p_B: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p_B + self.translation
    }

    /// Changes the frame of a motion vector: `V_A = Ad(X_AB) V_B`
    /// (Featherstone, RBDA 2008, Eq. 2.24).
    #[inline]
    pub fn act_motion(&self, V_B: &Motion) -> Motion {
        let w = self.rotation * V_B.angular;
        let v = self.rotation * V_B.linear + self.translation.cross(&w);
        Motion::new(v, w)
    }

    /// Inverse change of frame of a motion vector: `V_B = Ad(X_AB)^-1 V_A`.
    #[inline]
    pub fn act_inv_motion(&self, V_A: &Motion) -> Motion {
        let Rt = self.rotation.transpose();
        let v = Rt * (V_A.linear - self.translation.cross(&V_A.angular));
        Motion::new(v, Rt * V_A.angular)
    }

    /// Changes the frame of a force vector: `F_A = Ad(X_AB)^-T F_B`
    /// (Featherstone, RBDA 2008, Eq. 2.25).
    #[inline]
    pub fn act_force(&self, F_B: &Force) -> Force {
        let f = self.rotation * F_B.linear;
        let n = self.rotation * F_B.angular + self.translation.cross(&f);
        Force::new(f, n)
    }

    /// Inverse change of frame of a force vector: `F_B = Ad(X_AB)^T F_A`.
    #[inline]
    pub fn act_inv_force(&self, F_A: &Force) -> Force {
        let Rt = self.rotation.transpose();
        let f = Rt * F_A.linear;
        let n = Rt * (F_A.angular - self.translation.cross(&F_A.linear));
        Force::new(f, n)
    }

    /// The homogeneous 4x4 matrix of the transform.
    pub fn to_homogeneous(&self) -> nalgebra::Matrix4<f64> {
        let mut m = nalgebra::Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.translation);
        m
    }

    /// The exponential map of SE(3): the transform reached after a unit time at constant
    /// body twist `V` (Murray, Li and Sastry 1994, Prop. 2.9; [linear; angular] ordering).
    pub fn exp(V: &Motion) -> Se3 {
        let w = V.angular;
        let theta2 = w.norm_squared();
        let theta = theta2.sqrt();
        let W = w.cross_matrix();
        let W2 = W * W;
        // Taylor expansions below the threshold keep the coefficients accurate near zero.
        let (a, b, c) = if theta < 1e-4 {
            (
                1.0 - theta2 / 6.0,
                0.5 - theta2 / 24.0,
                1.0 / 6.0 - theta2 / 120.0,
            )
        } else {
            let (s, co) = theta.sin_cos();
            (
                s / theta,
                (1.0 - co) / theta2,
                (theta - s) / (theta2 * theta),
            )
        };
        let rotation = Matrix3::identity() + W * a + W2 * b;
        let V_left = Matrix3::identity() + W * b + W2 * c;
        Se3::new(rotation, V_left * V.linear)
    }

    /// The logarithm of SE(3): the body twist `V` with `exp(V) = self`, for rotation angles
    /// in [0, pi].
    pub fn log(&self) -> Motion {
        let w = log3(&self.rotation);
        let theta2 = w.norm_squared();
        let theta = theta2.sqrt();
        let W = w.cross_matrix();
        // Inverse of the left Jacobian of SO(3) (Murray, Li and Sastry 1994, Sec. 2.3).
        let coeff = if theta < 1e-4 {
            1.0 / 12.0 + theta2 / 720.0
        } else {
            let (s, c) = theta.sin_cos();
            (1.0 - theta * s / (2.0 * (1.0 - c))) / theta2
        };
        let V_inv = Matrix3::identity() - W * 0.5 + W * W * coeff;
        Motion::new(V_inv * self.translation, w)
    }
}

/// The logarithm of SO(3): the rotation vector `theta * axis` of a rotation matrix, with
/// `theta` in [0, pi], accurate for small angles and near pi.
pub fn log3(R: &Matrix3<f64>) -> Vector3<f64> {
    // sin(theta) a = vee(R - R^T) / 2 and cos(theta) = (tr R - 1) / 2 (Murray, Li and Sastry
    // 1994, Eq. 2.17), combined with atan2 for accuracy at every angle.
    let s = Vector3::new(
        R[(2, 1)] - R[(1, 2)],
        R[(0, 2)] - R[(2, 0)],
        R[(1, 0)] - R[(0, 1)],
    ) * 0.5;
    let c = ((R.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    let sin = s.norm();
    let theta = sin.atan2(c);
    if c > -0.99 {
        // theta / sin(theta) is well conditioned away from pi.
        let ratio = if sin < 1e-8 {
            1.0 + sin * sin / 6.0
        } else {
            theta / sin
        };
        return s * ratio;
    }
    // Near pi: (R + R^T) / 2 - cos(theta) 1 = (1 - cos(theta)) a a^T.
    let B = (R + R.transpose()) * 0.5 - Matrix3::identity() * c;
    let k = (0..3)
        .max_by(|&i, &j| B[(i, i)].total_cmp(&B[(j, j)]))
        .unwrap_or(0);
    let mut a: Vector3<f64> = B.column(k).into();
    a /= a.norm();
    if a.dot(&s) < 0.0 {
        a = -a;
    }
    a * theta
}
