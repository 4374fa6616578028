//! Rigid contacts of the top level: acceleration rows, the force map and force inequalities.
//!
//! Every contact is discretised into points (the corners of a plane sole, or one point), each
//! with a force `f_k` in the contact frame: `f_k = (f_x, f_y, f_z)`, `z` along the normal into
//! the robot. A plane contact whose corner forces are all unilateral has its centre of pressure
//! inside the sole, so the CoP constraint is the corner-force positivity (seed paper, eq. 2).

use nalgebra::{DMatrix, DVector, Matrix6xX, Vector3, Vector6};

use sot_hqp::Level;
use sot_model::dynamics::{
    frame_classical_acceleration, frame_jacobian, frame_placement, Data, ReferenceFrame,
};
use sot_model::model::{FrameId, Model};
use sot_schedule::contact::{Contact, ContactShape, ForceBounds};

use super::diagnostics::{RowLabel, RowOwner};

/// One active contact of a phase, with its preallocated kinematics.
#[derive(Debug, Clone)]
pub struct ContactBlock {
    /// The contact's name.
    pub name: String,
    /// The contact frame (origin at the sole centre, z along the normal into the robot).
    pub frame: FrameId,
    /// Whether it is a plane (6 acceleration rows) or a point (3 rows).
    pub plane: bool,
    /// Contact points in the contact frame, `p_FP_F` (points).
    pub points: Vec<Vector3<f64>>,
    /// Column of the first force variable of this contact in `x`.
    pub offset: usize,
    /// Coulomb coefficient.
    pub friction: f64,
    /// Normal-force bounds of the whole contact (N).
    pub bounds: ForceBounds,
    /// Jacobian of the contact frame, local-world-aligned, (6 × nv).
    pub jacobian: Matrix6xX<f64>,
    /// Classical acceleration of the frame at zero q̈, `J̇ q̇`, local-world-aligned, (6).
    pub drift: Vector6<f64>,
    /// Rotation `R_WF` of the contact frame.
    pub rotation: nalgebra::Matrix3<f64>,
}

impl ContactBlock {
    /// A block for `contact` with force variables from column `offset`; the corners of a plane
    /// are moved inwards by `inset` (m, at most a quarter of each side), so the centre of
    /// pressure keeps that margin to the sole's edges.
    pub fn new(contact: &Contact, offset: usize, nv: usize, inset: f64) -> ContactBlock {
        let (plane, points) = match contact.shape {
            ContactShape::Plane { size } => {
                let hx = 0.5 * size[0] - inset.clamp(0.0, 0.25 * size[0]);
                let hy = 0.5 * size[1] - inset.clamp(0.0, 0.25 * size[1]);
                let corners = [(hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy)];
                (
                    true,
                    corners
                        .iter()
                        .map(|&(x, y)| Vector3::new(x, y, 0.0))
                        .collect(),
                )
            }
            ContactShape::Point => (false, vec![Vector3::zeros()]),
        };
        ContactBlock {
            name: contact.name.clone(),
            frame: FrameId(contact.frame.index as usize),
            plane,
            points,
            offset,
            friction: contact.friction,
            bounds: contact.normal_force,
            jacobian: Matrix6xX::zeros(nv),
            drift: Vector6::zeros(),
            rotation: nalgebra::Matrix3::identity(),
        }
    }

    /// Number of force variables (3 per point).
    pub fn force_dim(&self) -> usize {
        3 * self.points.len()
    }

    /// Number of acceleration rows.
    pub fn motion_rows(&self) -> usize {
        if self.plane {
            6
        } else {
            3
        }
    }

    /// Number of force inequality rows: per point the normal bounds and four pyramid faces,
    /// and the total normal force.
    pub fn force_rows(&self) -> usize {
        5 * self.points.len() + 1
    }

    /// Reads the frame's Jacobian, drift and rotation after `forward_kinematics(q, v, 0)`, and
    /// writes its columns `J_cᵀ w` of the force map (nv × nf): the generalised force of each
    /// unit force component.
    pub fn update(&mut self, model: &Model, data: &Data, force_map: &mut DMatrix<f64>) {
        frame_jacobian(
            model,
            data,
            self.frame,
            ReferenceFrame::LocalWorldAligned,
            &mut self.jacobian,
        );
        let A = frame_classical_acceleration(
            model,
            data,
            self.frame,
            ReferenceFrame::LocalWorldAligned,
        );
        self.drift = A.to_vector();
        let X_WF = frame_placement(model, data, self.frame);
        self.rotation = X_WF.rotation;
        for (k, p_FP) in self.points.iter().enumerate() {
            let r = self.rotation * p_FP;
            for axis in 0..3 {
                // Wrench at the frame origin of a unit force R e_axis at the point:
                // w = [R e; r × R e] (Featherstone, RBDA 2008, Eq. 2.22).
                let f = self.rotation.column(axis).into_owned();
                let n = r.cross(&f);
                let col = self.offset - self.jacobian.ncols() + 3 * k + axis;
                for i in 0..self.jacobian.ncols() {
                    let mut g = 0.0;
                    for l in 0..3 {
                        g += self.jacobian[(l, i)] * f[l] + self.jacobian[(3 + l, i)] * n[l];
                    }
                    force_map[(i, col)] = g;
                }
            }
        }
    }

    /// Writes the acceleration rows `J_c q̈ = −J̇_c q̇` (seed paper, eq. 3) from `row`; returns the
    /// next free row.
    pub fn write_motion_rows(
        &self,
        level: &mut Level,
        labels: &mut [RowLabel],
        contact: usize,
        mut row: usize,
    ) -> usize {
        let linear_first = if self.plane { 0..6 } else { 0..3 };
        for r in linear_first {
            let coefficients = level.equalities.a.row_mut(row);
            coefficients.fill(0.0);
            for (i, c) in coefficients
                .iter_mut()
                .take(self.jacobian.ncols())
                .enumerate()
            {
                *c = self.jacobian[(r, i)];
            }
            level.equalities.b[row] = -self.drift[r];
            labels[row] = RowLabel::new(RowOwner::ContactMotion(contact), r);
            row += 1;
        }
        row
    }

    /// Writes the force inequalities with the blended normal bounds `bounds`: per point
    /// `0 ≤ f_z ≤ max`, `|f_x|, |f_y| ≤ μ f_z / √2` (the friction pyramid inscribed in the cone), and
    /// `min ≤ Σ f_z ≤ max`; returns the next free row.
    pub fn write_force_rows(
        &self,
        level: &mut Level,
        labels: &mut [RowLabel],
        contact: usize,
        bounds: ForceBounds,
        mut row: usize,
    ) -> usize {
        // The pyramid inscribed in the Coulomb cone: its diagonal `√2 μ' f_z` stays within `μ f_z`.
        let mu = self.friction * std::f64::consts::FRAC_1_SQRT_2;
        let ineq = &mut level.inequalities;
        for k in 0..self.points.len() {
            let fz = self.offset + 3 * k + 2;
            let c = ineq.c.row_mut(row);
            c.fill(0.0);
            c[fz] = 1.0;
            ineq.lower[row] = 0.0;
            ineq.upper[row] = bounds.max;
            labels[row] = RowLabel::new(RowOwner::ContactForce(contact), 5 * k);
            row += 1;
            for tangent in 0..2 {
                let ft = self.offset + 3 * k + tangent;
                for (sign, face) in [(1.0, 0), (-1.0, 1)] {
                    // sign f_t + μ f_z ≥ 0
                    let c = ineq.c.row_mut(row);
                    c.fill(0.0);
                    c[ft] = sign;
                    c[fz] = mu;
                    ineq.lower[row] = 0.0;
                    ineq.upper[row] = f64::INFINITY;
                    labels[row] = RowLabel::new(
                        RowOwner::ContactForce(contact),
                        5 * k + 1 + 2 * tangent + face,
                    );
                    row += 1;
                }
            }
        }
        let c = ineq.c.row_mut(row);
        c.fill(0.0);
        for k in 0..self.points.len() {
            c[self.offset + 3 * k + 2] = 1.0;
        }
        ineq.lower[row] = bounds.min;
        ineq.upper[row] = bounds.max;
        labels[row] = RowLabel::new(RowOwner::ContactForce(contact), 5 * self.points.len());
        row + 1
    }

    /// The world force of point `k` for the solution `x`.
    pub fn world_force(&self, x: &[f64], k: usize) -> Vector3<f64> {
        let o = self.offset + 3 * k;
        self.rotation * Vector3::new(x[o], x[o + 1], x[o + 2])
    }
}

/// The sum `Σ_k f_z` of the normal forces of a contact in the solution `x`.
pub fn normal_force(block: &ContactBlock, x: &DVector<f64>) -> f64 {
    (0..block.points.len())
        .map(|k| x[block.offset + 3 * k + 2])
        .sum()
}
