//! Rigid-body inertias: the body form (mass, centre of mass, inertia about it) and the additive
//! spatial form about a frame origin that the world-frame algorithms accumulate.

use std::ops::{Add, AddAssign};

use nalgebra::{Matrix3, Matrix6, Vector3};

use super::{Force, Motion, Se3};

/// The inertia of a rigid body in its own frame B.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass `m` in kg.
    pub mass: f64,
    /// Centre of mass `p_BoBcm_B` in m.
    pub com: Vector3<f64>,
    /// Rotational inertia `I_Bcm_B` about the centre of mass, expressed in B, in kg m^2.
    pub inertia_com: Matrix3<f64>,
}

impl Default for Inertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl Inertia {
    /// The inertia of nothing: no mass, no rotational inertia.
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            com: Vector3::zeros(),
            inertia_com: Matrix3::zeros(),
        }
    }

    /// Builds an inertia from its mass, centre of mass and rotational inertia about the centre
    /// of mass.
    pub fn new(mass: f64, com: Vector3<f64>, inertia_com: Matrix3<f64>) -> Self {
        Self {
            mass,
            com,
            inertia_com,
        }
    }

    /// The same body seen from frame A, given `X_AB`.
    pub fn transformed(&self, X_AB: &Se3) -> Inertia {
        let R = &X_AB.rotation;
        Inertia {
            mass: self.mass,
            com: X_AB.act_point(&self.com),
            inertia_com: R * self.inertia_com * R.transpose(),
        }
    }

    /// The additive spatial form about the origin of frame A, given `X_AB`.
    ///
    /// Parallel-axis theorem: `I_Ao = I_cm + m (|c|^2 1 - c c^T)` (Featherstone, RBDA 2008,
    /// Eq. 2.63).
    #[inline]
    pub fn spatial_in(&self, X_AB: &Se3) -> SpatialInertia {
        let R = &X_AB.rotation;
        let c = X_AB.act_point(&self.com);
        let I_cm_A = R * self.inertia_com * R.transpose();
        SpatialInertia::from_com(self.mass, &c, &I_cm_A)
    }

    /// The additive spatial form about the origin of the body frame itself.
    pub fn spatial(&self) -> SpatialInertia {
        SpatialInertia::from_com(self.mass, &self.com, &self.inertia_com)
    }
}

impl From<SpatialInertia> for Inertia {
    fn from(Y: SpatialInertia) -> Self {
        if Y.mass <= 0.0 {
            return Inertia::new(0.0, Vector3::zeros(), Y.inertia_origin);
        }
        let c = Y.first_moment / Y.mass;
        let shift = (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * Y.mass;
        Inertia::new(Y.mass, c, Y.inertia_origin - shift)
    }
}

/// A spatial inertia in the additive form about the origin O of the frame it is expressed in:
/// sums of these are the inertias of composite bodies.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SpatialInertia {
    /// Mass `m` in kg.
    pub mass: f64,
    /// First moment of mass `h = m p_OBcm`, in kg m.
    pub first_moment: Vector3<f64>,
    /// Rotational inertia `I_O` about the origin, in kg m^2.
    pub inertia_origin: Matrix3<f64>,
}

impl SpatialInertia {
    /// The zero inertia.
    #[inline]
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            first_moment: Vector3::zeros(),
            inertia_origin: Matrix3::zeros(),
        }
    }

    /// Builds the form from the mass, the centre of mass `c` and the inertia about it.
    #[inline]
    pub fn from_com(mass: f64, c: &Vector3<f64>, I_cm: &Matrix3<f64>) -> Self {
        // I_O = I_cm + m (|c|^2 1 - c c^T) (Featherstone, RBDA 2008, Eq. 2.63).
        let h = c * mass;
        let mut I_O = *I_cm;
        let cc = c.norm_squared();
        for i in 0..3 {
            for j in 0..3 {
                I_O[(i, j)] -= h[i] * c[j];
            }
            I_O[(i, i)] += mass * cc;
        }
        Self {
            mass,
            first_moment: h,
            inertia_origin: I_O,
        }
    }

    /// The momentum `h = I V` of a body moving with twist `V`:
    /// `[m v + w x h_c; I_O w + h_c x v]` (Featherstone, RBDA 2008, Eq. 2.62).
    #[inline]
    pub fn mul_motion(&self, V: &Motion) -> Force {
        Force::new(
            V.linear * self.mass + V.angular.cross(&self.first_moment),
            self.inertia_origin * V.angular + self.first_moment.cross(&V.linear),
        )
    }

    /// The centre of mass, or the origin when the mass is zero.
    pub fn com(&self) -> Vector3<f64> {
        if self.mass > 0.0 {
            self.first_moment / self.mass
        } else {
            Vector3::zeros()
        }
    }

    /// The 6x6 matrix of the inertia, acting on [linear; angular] motions.
    #[inline]
    pub fn to_matrix(&self) -> Matrix6<f64> {
        let mut M = Matrix6::zeros();
        let H = self.first_moment.cross_matrix();
        for i in 0..3 {
            M[(i, i)] = self.mass;
        }
        M.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-H));
        M.fixed_view_mut::<3, 3>(3, 0).copy_from(&H);
        M.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&self.inertia_origin);
        M
    }
}

impl Add for SpatialInertia {
    type Output = SpatialInertia;
    #[inline]
    fn add(self, o: SpatialInertia) -> SpatialInertia {
        SpatialInertia {
            mass: self.mass + o.mass,
            first_moment: self.first_moment + o.first_moment,
            inertia_origin: self.inertia_origin + o.inertia_origin,
        }
    }
}

impl AddAssign for SpatialInertia {
    #[inline]
    fn add_assign(&mut self, o: SpatialInertia) {
        self.mass += o.mass;
        self.first_moment += o.first_moment;
        self.inertia_origin += o.inertia_origin;
    }
}
