//! The posture task on a subset of joints.

use nalgebra::DVector;

use super::TaskSpace;

/// Joint positions `q_i` of the selected one-degree-of-freedom joints; `J` selects their
/// velocity entries and the drift is zero.
#[derive(Debug, Clone)]
pub struct PostureTask {
    /// Configuration index of each selected joint, (m).
    pub q_index: Vec<usize>,
    /// Velocity index of each selected joint, (m).
    pub v_index: Vec<usize>,
}

impl PostureTask {
    /// A posture task on the joints at these configuration and velocity indices.
    pub fn new(q_index: Vec<usize>, v_index: Vec<usize>) -> PostureTask {
        PostureTask { q_index, v_index }
    }

    pub(super) fn value(&self, q: &DVector<f64>, out: &mut [f64]) {
        for (row, &i) in self.q_index.iter().enumerate() {
            out[row] = q[i];
        }
    }

    pub(super) fn evaluate(
        &self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        reference: &[f64],
        reference_rate: &[f64],
        space: &mut TaskSpace,
    ) {
        space.jacobian.fill(0.0);
        for (row, (&iq, &iv)) in self.q_index.iter().zip(&self.v_index).enumerate() {
            space.jacobian[(row, iv)] = 1.0;
            space.drift[row] = 0.0;
            space.error[row] = q[iq] - reference[row];
            space.error_rate[row] = v[iv] - reference_rate[row];
        }
    }
}
