//! The centre-of-mass task on selected world axes.

use nalgebra::DVector;

use sot_model::dynamics::{com_drift, com_jacobian, Data};
use sot_model::model::Model;

use super::TaskSpace;

/// The CoM `c(q)` in W on the selected axes; `J = J_com` rows, drift `J̇_com q̇`.
#[derive(Debug, Clone)]
pub struct ComTask {
    /// The selected world axes (0 = x, 1 = y, 2 = z), in reference order.
    pub axes: Vec<usize>,
}

impl ComTask {
    /// A CoM task on `axes`.
    pub fn new(axes: Vec<usize>) -> ComTask {
        ComTask { axes }
    }

    pub(super) fn value(&self, model: &Model, data: &mut Data, q: &DVector<f64>, out: &mut [f64]) {
        com_jacobian(model, data, q);
        for (row, &axis) in self.axes.iter().enumerate() {
            out[row] = data.com[axis];
        }
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) fn evaluate(
        &self,
        model: &Model,
        data: &mut Data,
        q: &DVector<f64>,
        v: &DVector<f64>,
        reference: &[f64],
        reference_rate: &[f64],
        space: &mut TaskSpace,
    ) {
        // e = c − c_ref, ė = J_com q̇ − ċ_ref (Sentis and Khatib 2005, centroidal tasks).
        let drift = com_drift(model, data, q, v);
        com_jacobian(model, data, q);
        for (row, &axis) in self.axes.iter().enumerate() {
            let mut rate = 0.0;
            for (col, vj) in v.iter().enumerate() {
                let jij = data.Jcom[(axis, col)];
                space.jacobian[(row, col)] = jij;
                rate += jij * vj;
            }
            space.drift[row] = drift[axis];
            space.error[row] = data.com[axis] - reference[row];
            space.error_rate[row] = rate - reference_rate[row];
        }
    }
}
