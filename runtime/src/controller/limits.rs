//! Joint limits as inequality rows: position through the one-step Taylor inequality (seed
//! paper, eq. 8), velocity over one period, and torque through the actuated dynamics rows.

use nalgebra::{DMatrix, DVector};

use crate::hqp::Level;
use crate::model::{JointKind, Model};
use crate::schedule::limit::{JointBounds, Limit, LimitKind};

use super::diagnostics::{RowLabel, RowOwner};
use super::error::ControllerError;

/// The quantity a joint limit bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LimitQuantity {
    /// Joint position.
    Position,
    /// Joint velocity.
    Velocity,
    /// Joint torque.
    Torque,
}

/// One joint limit lowered to model indices; every row bounds one joint.
#[derive(Debug, Clone)]
pub struct LimitBlock {
    /// The limit's name.
    pub name: String,
    /// What is bounded.
    pub quantity: LimitQuantity,
    /// Name of each bounded joint, (m).
    pub joints: Vec<String>,
    /// Configuration index of each joint, (m).
    pub q_index: Vec<usize>,
    /// Velocity index of each joint, (m).
    pub v_index: Vec<usize>,
    /// Lower bounds, `-inf` when absent, (m).
    pub lower: Vec<f64>,
    /// Upper bounds, `inf` when absent, (m).
    pub upper: Vec<f64>,
}

impl LimitBlock {
    /// Lowers a schedule limit for `model`.
    pub fn new(model: &Model, limit: &Limit) -> Result<LimitBlock, ControllerError> {
        let (quantity, joints, bounds) = match &limit.kind {
            LimitKind::JointPosition { joints, bounds } => {
                (LimitQuantity::Position, joints, bounds)
            }
            LimitKind::JointVelocity { joints, bounds } => {
                (LimitQuantity::Velocity, joints, bounds)
            }
            LimitKind::JointTorque { joints, bounds } => (LimitQuantity::Torque, joints, bounds),
            other => {
                return Err(ControllerError::UnsupportedLimit {
                    limit: limit.name.clone(),
                    kind: other.kind_name(),
                })
            }
        };
        let ids: Vec<usize> = if joints.is_empty() {
            (1..model.njoints())
                .filter(|&j| {
                    model.joints[j].nv == 1 && model.joints[j].kind != JointKind::FreeFlyer
                })
                .collect()
        } else {
            let mut ids = Vec::with_capacity(joints.len());
            for joint in joints {
                let id = joint.index as usize;
                if model.joints.get(id).map(|j| j.nv) != Some(1) {
                    return Err(ControllerError::BadIndex {
                        item: limit.name.clone(),
                        name: joint.name.clone(),
                    });
                }
                ids.push(id);
            }
            ids
        };
        let mut block = LimitBlock {
            name: limit.name.clone(),
            quantity,
            joints: Vec::new(),
            q_index: Vec::new(),
            v_index: Vec::new(),
            lower: Vec::new(),
            upper: Vec::new(),
        };
        for (k, &id) in ids.iter().enumerate() {
            let joint = &model.joints[id];
            let (lower, upper) = match bounds {
                JointBounds::Explicit { lower, upper } => (lower[k], upper[k]),
                JointBounds::Urdf => match quantity {
                    LimitQuantity::Position => (
                        model.lower_position_limit[joint.idx_q],
                        model.upper_position_limit[joint.idx_q],
                    ),
                    LimitQuantity::Velocity => {
                        let v = model.velocity_limit[joint.idx_v];
                        (-v, v)
                    }
                    LimitQuantity::Torque => {
                        let e = model.effort_limit[joint.idx_v];
                        (-e, e)
                    }
                },
            };
            if lower.is_finite() || upper.is_finite() {
                block.joints.push(joint.name.clone());
                block.q_index.push(joint.idx_q);
                block.v_index.push(joint.idx_v);
                block.lower.push(lower);
                block.upper.push(upper);
            }
        }
        Ok(block)
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.joints.len()
    }

    /// Writes the rows from `row`, with `M` and `b` of the dynamics and the force map `G`
    /// (`τ = M q̈ + b − G f`), at state `(q, v)` and period `dt`; returns the next free row.
    #[allow(clippy::too_many_arguments)]
    pub fn write_rows(
        &self,
        level: &mut Level,
        labels: &mut [RowLabel],
        owner: RowOwner,
        (q, v, dt): (&DVector<f64>, &DVector<f64>, f64),
        mass: &DMatrix<f64>,
        bias: &DVector<f64>,
        force_map: &DMatrix<f64>,
        mut row: usize,
    ) -> usize {
        let nv = v.len();
        let ineq = &mut level.inequalities;
        for k in 0..self.rows() {
            let (iq, iv) = (self.q_index[k], self.v_index[k]);
            let c = ineq.c.row_mut(row);
            c.fill(0.0);
            let (lower, upper) = match self.quantity {
                LimitQuantity::Position => {
                    // lower ≤ q + δt q̇ + ½ δt² q̈ ≤ upper (seed paper, eq. 8), scaled by 2/δt².
                    c[iv] = 1.0;
                    let s = 2.0 / (dt * dt);
                    let predicted = q[iq] + dt * v[iv];
                    (
                        (self.lower[k] - predicted) * s,
                        (self.upper[k] - predicted) * s,
                    )
                }
                LimitQuantity::Velocity => {
                    // lower ≤ q̇ + δt q̈ ≤ upper, scaled by 1/δt.
                    c[iv] = 1.0;
                    ((self.lower[k] - v[iv]) / dt, (self.upper[k] - v[iv]) / dt)
                }
                LimitQuantity::Torque => {
                    // τ_i = M_i q̈ + b_i − G_i f (seed paper, eq. 1, actuated rows).
                    for j in 0..nv {
                        c[j] = mass[(iv, j)];
                    }
                    for j in 0..force_map.ncols() {
                        c[nv + j] = -force_map[(iv, j)];
                    }
                    (self.lower[k] - bias[iv], self.upper[k] - bias[iv])
                }
            };
            ineq.lower[row] = lower;
            ineq.upper[row] = upper;
            labels[row] = RowLabel::new(owner, k);
            row += 1;
        }
        row
    }
}
