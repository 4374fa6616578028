//! The contact-force task: the wrench of one contact, on the force variables of its points.

use nalgebra::Vector3;

use super::{FeatureOrder, TaskSpace};

/// The wrench of a contact in its frame F from its point forces `f_k` (in F, at `p_FP_F`):
/// `F = Σ f_k`, and for a plane also `M = Σ p_k × f_k` (Featherstone, RBDA 2008, Eq. 2.22).
/// It is linear in the force variables, `w = W f`, so the rows are `W f = w_ref`, with no
/// gains: the law prescribes the value (`FeatureOrder::Value`). Its error is that of the last
/// solution, `W f − w_ref`.
#[derive(Debug, Clone)]
pub struct ContactForceTask {
    /// The contact points in F, `p_FP_F`, (points).
    pub points: Vec<Vector3<f64>>,
    /// Whether the wrench has 6 components (force, then moment); otherwise the 3D force.
    pub plane: bool,
    /// The first of the contact's force variables among the phase's `nf`.
    pub offset: usize,
    /// The number of force variables of the phase.
    pub nf: usize,
}

impl ContactForceTask {
    /// The wrench of the contact at `points` whose forces start at `offset` of `nf`.
    pub fn new(points: Vec<Vector3<f64>>, plane: bool, offset: usize, nf: usize) -> Self {
        ContactForceTask {
            points,
            plane,
            offset,
            nf,
        }
    }

    /// The number of wrench components.
    pub fn dim(&self) -> usize {
        if self.plane {
            6
        } else {
            3
        }
    }

    pub(super) fn evaluate(&self, space: &mut TaskSpace) {
        space.order = FeatureOrder::Value;
        space.jacobian.fill(0.0);
        space.drift.fill(0.0);
        space.error_rate.fill(0.0);
        let w = &mut space.force_jacobian;
        w.fill(0.0);
        for (k, p) in self.points.iter().enumerate() {
            let col = self.offset + 3 * k;
            for axis in 0..3 {
                // F = Σ f_k.
                w[(axis, col + axis)] = 1.0;
            }
            if self.plane {
                // M = Σ p_k × f_k: [p]× on (f_x, f_y, f_z).
                w[(3, col + 1)] = -p.z;
                w[(3, col + 2)] = p.y;
                w[(4, col)] = p.z;
                w[(4, col + 2)] = -p.x;
                w[(5, col)] = -p.y;
                w[(5, col + 1)] = p.x;
            }
        }
    }

    pub(super) fn record_solution(&self, forces: &[f64], reference: &[f64], space: &mut TaskSpace) {
        for (row, target) in reference.iter().enumerate().take(self.dim()) {
            let mut value = 0.0;
            for (col, f) in forces.iter().enumerate().take(self.nf) {
                value += space.force_jacobian[(row, col)] * f;
            }
            space.error[row] = value - target;
        }
    }
}
