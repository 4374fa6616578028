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
use sot_schedule::blend::Activation;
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

/// The normal force each contact of a schedule carried in the last solved cycle, and the scale
/// of each release under way: a contact released over a ramp sheds the load it carried when the
/// release started, `(1 − s) · F₀`, rather than `(1 − s) · max`. With `max` far above the
/// robot's weight (1200 N on a 60 kg humanoid), the scaled maximum would only meet the load in
/// the steep part of the ramp and tear it off in a few cycles; from `F₀` the load goes at the
/// ramp's own pace, which is what keeps the torques from jumping at a lift-off.
#[derive(Debug, Clone)]
pub struct ContactLoads {
    /// For each phase, the index of each of its contacts among the schedule's contacts.
    ids: Vec<Vec<usize>>,
    /// The normal force of each contact of the schedule in the last solved cycle (N); zero
    /// when it was not active.
    load: Vec<f64>,
    /// For each contact, `(start, F₀)` of its latest release.
    release: Vec<(f64, f64)>,
}

impl ContactLoads {
    /// For the contacts of `phases`, each phase's contacts by name.
    pub fn new<'a>(phases: impl Iterator<Item = &'a [ContactBlock]>) -> ContactLoads {
        let mut names: Vec<&str> = Vec::new();
        let ids = phases
            .map(|contacts| {
                contacts
                    .iter()
                    .map(
                        |contact| match names.iter().position(|n| *n == contact.name) {
                            Some(id) => id,
                            None => {
                                names.push(&contact.name);
                                names.len() - 1
                            }
                        },
                    )
                    .collect()
            })
            .collect();
        ContactLoads {
            ids,
            load: vec![0.0; names.len()],
            release: vec![(f64::NAN, 0.0); names.len()],
        }
    }

    /// The normal-force bounds at `t` of contact `index` of `phase`, of nominal `bounds`, under
    /// `activation`: scaled by `α(t)`, the maximum of a release from the load at its start.
    pub fn bounds(
        &mut self,
        phase: usize,
        index: usize,
        activation: Activation,
        bounds: ForceBounds,
        t: f64,
    ) -> ForceBounds {
        let Activation::RampOut { start, .. } = activation else {
            return activation.force_bounds(bounds, t);
        };
        let id = self.ids[phase][index];
        if self.release[id].0 != start {
            self.release[id] = (start, self.load[id].clamp(bounds.min, bounds.max));
        }
        let alpha = activation.factor(t).value;
        ForceBounds {
            min: bounds.min * alpha,
            max: self.release[id].1 * alpha,
        }
    }

    /// Records the normal forces of `phase`'s `contacts` in the solution `x`.
    pub fn record(&mut self, phase: usize, contacts: &[ContactBlock], x: &[f64]) {
        self.load.fill(0.0);
        for (contact, &id) in contacts.iter().zip(&self.ids[phase]) {
            self.load[id] = (0..contact.points.len())
                .map(|k| x[contact.offset + 3 * k + 2])
                .sum();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sot_schedule::robot::FrameRef;

    fn foot(name: &str) -> ContactBlock {
        let contact = Contact {
            name: name.into(),
            frame: FrameRef {
                name: "sole".into(),
                index: 0,
            },
            shape: ContactShape::Point,
            friction: 0.8,
            normal_force: ForceBounds {
                min: 5.0,
                max: 1200.0,
            },
            points: 1,
        };
        ContactBlock::new(&contact, 0, 1, 0.0)
    }

    #[test]
    fn a_release_ramps_down_from_the_load_it_carried_and_a_make_from_the_maximum() {
        let left = foot("left");
        let mut right = foot("right");
        right.offset = 3;
        // Phase 0 has both feet, phase 1 (the release's second half) only the left one.
        let phases = [vec![left.clone(), right.clone()], vec![left.clone()]];
        let mut loads = ContactLoads::new(phases.iter().map(|p| &p[..]));
        loads.record(0, &phases[0], &[0.0, 0.0, 250.0, 0.0, 0.0, 300.0]);
        let release = Activation::RampOut {
            start: 1.0,
            duration: 0.1,
        };
        let at_start = loads.bounds(0, 0, release, left.bounds, 1.0);
        assert_eq!((at_start.min, at_start.max), (5.0, 250.0));
        // The load read at the start holds for the whole ramp, across phases and cycles.
        loads.record(1, &phases[1], &[0.0, 0.0, 100.0]);
        let halfway = loads.bounds(1, 0, release, left.bounds, 1.05);
        assert!((halfway.max - 125.0).abs() < 1e-9, "{halfway:?}");
        assert!((halfway.min - 2.5).abs() < 1e-9, "{halfway:?}");
        // A later release reads the load again; one below the minimum ramps from the minimum.
        loads.record(0, &phases[0], &[0.0, 0.0, 1.0, 0.0, 0.0, 300.0]);
        let later = Activation::RampOut {
            start: 2.0,
            duration: 0.1,
        };
        assert_eq!(loads.bounds(0, 0, later, left.bounds, 2.0).max, 5.0);
        let make = Activation::RampIn {
            start: 3.0,
            duration: 0.2,
        };
        let made = loads.bounds(0, 1, make, right.bounds, 3.1);
        assert!((made.max - 600.0).abs() < 1e-9, "{made:?}");
    }
}
