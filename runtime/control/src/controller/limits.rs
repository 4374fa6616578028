//! Limits as inequality rows: joint positions through the one-step Taylor inequality (seed
//! paper, eq. 8) with a velocity damper near the limit, velocities over one period, torques and
//! torque rates through the actuated dynamics rows, and features (a task kernel's value) through
//! the same Taylor inequality.

use nalgebra::{DMatrix, DVector, Matrix6xX};

use crate::tasks::{FeatureOrder, KernelError, KinematicsNeed, TaskKernel, TaskSpace};
use sot_hqp::Level;
use sot_model::dynamics::Data;
use sot_model::model::{JointKind, Model};
use sot_schedule::eval::ReferenceSample;
use sot_schedule::limit::{JointBounds, Limit, LimitKind};
use sot_schedule::task::Feature;

use super::contacts::ContactBlock;
use super::diagnostics::{RowLabel, RowOwner};
use super::error::ControllerError;

/// How far a torque may step past a torque-rate limit's bound in one cycle before it counts as
/// a violation (N m): the HQP meets an inequality up to its own tolerances, about 1e-9 of the
/// rows' scale, and the torques of a humanoid reach 1e2 N m, so 1e-6 N m is round-off only.
pub const TORQUE_RATE_TOLERANCE: f64 = 1e-6;

/// The rate (1/s) at which a joint may close the distance to a position limit: its next
/// velocity towards the limit is at most this times the distance left (a velocity damper, as
/// Faverjon and Tournassoud's and Kanoun's). A joint then slows down over about 1/rate = 0.1 s
/// as it nears its limit instead of stopping within one cycle, which the one-step Taylor
/// bound alone asks for: a joint reaching its limit at 0.2 rad/s needed about 50 rad/s² for one
/// cycle, and the torques jumped by 160 N m on Talos's torso (`examples/talos_moves.sot`).
pub const JOINT_LIMIT_APPROACH_RATE: f64 = 10.0;

/// The rate (1/s) at which a joint's velocity may close the distance to the velocity it is
/// allowed (its velocity limit, or the position damper's `λ (upper − q)`): its acceleration
/// towards that bound is at most this times the velocity margin left. The bound on `q̈` then
/// moves by `κ δt` = 1/10 of itself per cycle as the joint approaches, so a joint comes onto
/// its velocity bound smoothly instead of stopping its acceleration within one cycle, which the
/// one-step bound `q̇ + δt q̈ ≤ upper` asks for and which no torque-rate limit allows.
pub const VELOCITY_BOUND_APPROACH_RATE: f64 = 20.0;

/// Bounds on a joint's `q̈` that keep its position within `[lower, upper]`, at position `q`,
/// velocity `v` and period `dt`: the one-step Taylor inequality `lower ≤ q + δt q̇ + ½ δt² q̈ ≤
/// upper` (seed paper, eq. 8), tightened by a damper of second order: the velocity the joint is
/// allowed towards a limit is `λ` times the distance left (`λ` =
/// [`JOINT_LIMIT_APPROACH_RATE`]), and the joint's velocity approaches that allowance at the
/// rate `κ` = [`VELOCITY_BOUND_APPROACH_RATE`]: with `w = λ (upper − q) − q̇`, `ẇ ≥ −κ w`, i.e.
/// `q̈ ≤ κ (λ (upper − q) − q̇) − λ q̇` (and alike below). Where the two disagree (a joint
/// rushing at its limit, or already past it) the Taylor bounds alone are kept: they are the
/// guarantee, the damper only smooths the approach.
pub fn position_bounds(lower: f64, upper: f64, q: f64, v: f64, dt: f64) -> (f64, f64) {
    let s = 2.0 / (dt * dt);
    let predicted = q + dt * v;
    let taylor = ((lower - predicted) * s, (upper - predicted) * s);
    let (rate, kappa) = (JOINT_LIMIT_APPROACH_RATE, VELOCITY_BOUND_APPROACH_RATE);
    let damper = (
        kappa * (rate * (lower - q) - v) - rate * v,
        kappa * (rate * (upper - q) - v) - rate * v,
    );
    let both = (taylor.0.max(damper.0), taylor.1.min(damper.1));
    if both.0 <= both.1 {
        both
    } else {
        taylor
    }
}

/// Bounds on a joint's `q̈` that keep its velocity `v` within `[lower, upper]`: the velocity
/// approaches a limit at the rate `κ` = [`VELOCITY_BOUND_APPROACH_RATE`], `κ (lower − q̇) ≤ q̈ ≤
/// κ (upper − q̇)`. With `κ δt < 1` the next velocity `q̇ + δt q̈` stays within the limits
/// whenever this one is, as the one-step bound `(upper − q̇)/δt` guarantees, but the bound on
/// `q̈` never jumps from a large value to zero in one cycle.
pub fn velocity_bounds(lower: f64, upper: f64, v: f64) -> (f64, f64) {
    let kappa = VELOCITY_BOUND_APPROACH_RATE;
    (kappa * (lower - v), kappa * (upper - v))
}

/// The quantity a limit bounds.
#[derive(Debug, Clone)]
pub enum LimitQuantity {
    /// Joint position.
    Position,
    /// Joint velocity.
    Velocity,
    /// Joint torque.
    Torque,
    /// Joint torque rate, against the previous cycle's torque.
    TorqueRate,
    /// Components of a feature, evaluated by its task kernel.
    Feature(Box<FeatureBound>),
}

/// A feature limit's kernel, evaluated each cycle with a zero reference, so that its error is
/// the feature's value `x` and its error rate `ẋ`.
#[derive(Debug, Clone)]
pub struct FeatureBound {
    /// The feature's kernel.
    pub kernel: TaskKernel,
    /// The linearised feature at the current state.
    pub space: TaskSpace,
    /// The zero reference.
    pub zero: ReferenceSample,
    /// The kernel row of each bounded component, (m).
    pub rows: Vec<usize>,
}

/// One limit lowered to model indices; every row bounds one joint or feature component.
#[derive(Debug, Clone)]
pub struct LimitBlock {
    /// The limit's name.
    pub name: String,
    /// What is bounded.
    pub quantity: LimitQuantity,
    /// Name of each bounded joint or feature component (`x`, `distance`, `fz`…), (m).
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
    /// Lowers a schedule limit for `model`, in a phase with `contacts` (whose force variables
    /// number `nf`).
    pub fn new(
        model: &Model,
        limit: &Limit,
        contacts: &[ContactBlock],
        nf: usize,
    ) -> Result<LimitBlock, ControllerError> {
        let (quantity, joints, bounds) = match &limit.kind {
            LimitKind::JointPosition { joints, bounds } => {
                (LimitQuantity::Position, joints, bounds)
            }
            LimitKind::JointVelocity { joints, bounds } => {
                (LimitQuantity::Velocity, joints, bounds)
            }
            LimitKind::JointTorque { joints, bounds } => (LimitQuantity::Torque, joints, bounds),
            LimitKind::JointTorqueRate { joints, bounds } => {
                (LimitQuantity::TorqueRate, joints, bounds)
            }
            LimitKind::Feature {
                feature,
                lower,
                upper,
            } => return LimitBlock::feature(model, limit, feature, (lower, upper), contacts, nf),
        };
        let ids: Vec<usize> = if joints.is_empty() {
            (1..model.njoints())
                .filter(|&j| {
                    model.joints()[j].nv == 1 && model.joints()[j].kind != JointKind::FreeFlyer
                })
                .collect()
        } else {
            let mut ids = Vec::with_capacity(joints.len());
            for joint in joints {
                let id = joint.index as usize;
                if model.joints().get(id).map(|j| j.nv) != Some(1) {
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
            let joint = &model.joints()[id];
            let (lower, upper) = match bounds {
                JointBounds::Explicit { lower, upper } => (lower[k], upper[k]),
                JointBounds::Urdf => match block.quantity {
                    LimitQuantity::Position => (
                        model.lower_position_limit()[joint.idx_q],
                        model.upper_position_limit()[joint.idx_q],
                    ),
                    LimitQuantity::Velocity => {
                        let v = model.velocity_limit()[joint.idx_v];
                        (-v, v)
                    }
                    LimitQuantity::Torque => {
                        let e = model.effort_limit()[joint.idx_v];
                        (-e, e)
                    }
                    // A URDF has no torque rate (the schedule's validation refuses the pair).
                    LimitQuantity::TorqueRate | LimitQuantity::Feature(_) => {
                        (f64::NEG_INFINITY, f64::INFINITY)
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

    /// A limit on the components of `feature`; components without bounds get no row.
    fn feature(
        model: &Model,
        limit: &Limit,
        feature: &Feature,
        (lower, upper): (&[Option<f64>], &[Option<f64>]),
        contacts: &[ContactBlock],
        nf: usize,
    ) -> Result<LimitBlock, ControllerError> {
        let unsupported = |kind: &'static str| ControllerError::UnsupportedLimit {
            limit: limit.name.clone(),
            kind,
        };
        // The orientation kernels' error is the rotation vector relative to the reference,
        // whose rate is the angular velocity only at the reference, and the gaze's reference
        // is a target point rather than bounds on the image plane.
        let names: Vec<String> = match feature {
            Feature::Orientation { .. } => return Err(unsupported("orientation feature")),
            Feature::Placement { axes, .. } if axes.iter().any(|a| a.is_rotation()) => {
                return Err(unsupported("orientation feature"))
            }
            Feature::Gaze { .. } => return Err(unsupported("gaze feature")),
            Feature::Posture { joints } => joints.iter().map(|j| j.name.clone()).collect(),
            Feature::Distance { .. } => vec!["distance".to_string()],
            Feature::ContactForce { .. } => ["fx", "fy", "fz", "mx", "my", "mz"]
                .iter()
                .map(|name| name.to_string())
                .collect(),
            other => other
                .axes()
                .unwrap_or(&[])
                .iter()
                .map(|axis| axis.as_str().to_string())
                .collect(),
        };
        let kernel = match feature {
            Feature::ContactForce { contact } => {
                let block = contacts
                    .iter()
                    .find(|c| &c.name == contact)
                    .ok_or_else(|| ControllerError::BadIndex {
                        item: limit.name.clone(),
                        name: contact.clone(),
                    })?;
                TaskKernel::contact_force(&block.points, block.plane, block.offset - model.nv(), nf)
            }
            _ => TaskKernel::new(model, feature).map_err(|error| match error {
                KernelError::Unsupported(kind) => unsupported(kind),
                KernelError::BadIndex(name) | KernelError::UnknownContact(name) => {
                    ControllerError::BadIndex {
                        item: limit.name.clone(),
                        name,
                    }
                }
            })?,
        };
        let dim = kernel.dim();
        let mut bound = FeatureBound {
            space: kernel.new_space(model.nv()),
            zero: ReferenceSample::new(kernel.reference_dim()),
            kernel,
            rows: Vec::new(),
        };
        let mut block = LimitBlock {
            name: limit.name.clone(),
            quantity: LimitQuantity::Position,
            joints: Vec::new(),
            q_index: Vec::new(),
            v_index: Vec::new(),
            lower: Vec::new(),
            upper: Vec::new(),
        };
        for row in 0..dim.min(lower.len()).min(upper.len()) {
            if lower[row].is_none() && upper[row].is_none() {
                continue;
            }
            bound.rows.push(row);
            block
                .joints
                .push(names.get(row).cloned().unwrap_or_else(|| row.to_string()));
            block.lower.push(lower[row].unwrap_or(f64::NEG_INFINITY));
            block.upper.push(upper[row].unwrap_or(f64::INFINITY));
        }
        block.quantity = LimitQuantity::Feature(Box::new(bound));
        Ok(block)
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.joints.len()
    }

    /// For a torque-rate limit, the number of joints whose torque `tau` (nv) moved from
    /// `tau_prev` (nv) by more than the bounds allow over `dt` (by more than
    /// [`TORQUE_RATE_TOLERANCE`]); 0 for the other kinds. Allocates nothing.
    pub fn rate_violations(&self, tau: &DVector<f64>, tau_prev: &DVector<f64>, dt: f64) -> u64 {
        if !matches!(self.quantity, LimitQuantity::TorqueRate) {
            return 0;
        }
        let mut count = 0;
        for k in 0..self.rows() {
            let iv = self.v_index[k];
            let delta = tau[iv] - tau_prev[iv];
            if delta < dt * self.lower[k] - TORQUE_RATE_TOLERANCE
                || delta > dt * self.upper[k] + TORQUE_RATE_TOLERANCE
            {
                count += 1;
            }
        }
        count
    }

    /// Evaluates a feature limit's kernel at `(q, v)` when its kinematics need is `pass` (see
    /// [`TaskKernel::evaluate`]); joint limits need nothing. Returns 1 when the feature was
    /// evaluated at a singular point, else 0. Allocates nothing.
    pub fn evaluate(
        &mut self,
        model: &Model,
        data: &mut Data,
        (q, v): (&DVector<f64>, &DVector<f64>),
        pass: KinematicsNeed,
        frame_jacobian: &mut Matrix6xX<f64>,
    ) -> u64 {
        let LimitQuantity::Feature(bound) = &mut self.quantity else {
            return 0;
        };
        let before = bound.space.singular_evaluations;
        if bound.kernel.need().runs_in(pass) {
            bound.kernel.evaluate(
                model,
                data,
                q,
                v,
                &bound.zero,
                frame_jacobian,
                &mut bound.space,
            );
        }
        bound.space.singular_evaluations - before
    }

    /// Writes the rows from `row`, with `M` and `b` of the dynamics and the force map `G`
    /// (`τ = M q̈ + b − G f`), at state `(q, v)` and period `dt`, and the torques of the previous
    /// cycle `τ_prev` (nv, none in the first cycle); returns the next free row.
    #[allow(clippy::too_many_arguments)]
    pub fn write_rows(
        &self,
        level: &mut Level,
        labels: &mut [RowLabel],
        owner: RowOwner,
        (q, v, dt): (&DVector<f64>, &DVector<f64>, f64),
        (mass, bias, force_map): (&DMatrix<f64>, &DVector<f64>, &DMatrix<f64>),
        tau_prev: Option<&DVector<f64>>,
        mut row: usize,
    ) -> usize {
        let nv = v.len();
        let ineq = &mut level.inequalities;
        for k in 0..self.rows() {
            let c = ineq.c.row_mut(row);
            c.fill(0.0);
            let (iq, iv) = match &self.quantity {
                LimitQuantity::Feature(_) => (0, 0),
                _ => (self.q_index[k], self.v_index[k]),
            };
            let (lower, upper) = match &self.quantity {
                LimitQuantity::Position => {
                    c[iv] = 1.0;
                    position_bounds(self.lower[k], self.upper[k], q[iq], v[iv], dt)
                }
                LimitQuantity::Velocity => {
                    c[iv] = 1.0;
                    velocity_bounds(self.lower[k], self.upper[k], v[iv])
                }
                LimitQuantity::Torque | LimitQuantity::TorqueRate => {
                    // τ_i = M_i q̈ + b_i − G_i f (seed paper, eq. 1, actuated rows).
                    for j in 0..nv {
                        c[j] = mass[(iv, j)];
                    }
                    for j in 0..force_map.ncols() {
                        c[nv + j] = -force_map[(iv, j)];
                    }
                    // A torque within its bounds; a torque rate as τ_prev + δt lower ≤ τ_i ≤
                    // τ_prev + δt upper, unbounded in the first cycle.
                    let (lower, upper) = match (&self.quantity, tau_prev) {
                        (LimitQuantity::Torque, _) => (self.lower[k], self.upper[k]),
                        (_, Some(tau_prev)) => (
                            tau_prev[iv] + dt * self.lower[k],
                            tau_prev[iv] + dt * self.upper[k],
                        ),
                        (_, None) => (f64::NEG_INFINITY, f64::INFINITY),
                    };
                    (lower - bias[iv], upper - bias[iv])
                }
                LimitQuantity::Feature(bound) => {
                    let space = &bound.space;
                    let r = bound.rows[k];
                    for j in 0..nv {
                        c[j] = space.jacobian[(r, j)];
                    }
                    for j in 0..space.force_jacobian.ncols() {
                        c[nv + j] = space.force_jacobian[(r, j)];
                    }
                    let (x, x_dot, drift) = (space.error[r], space.error_rate[r], space.drift[r]);
                    match space.order {
                        FeatureOrder::Acceleration => {
                            // lower ≤ x + δt ẋ + ½ δt² (J q̈ + J̇ q̇) ≤ upper (seed paper,
                            // eq. 8, for a feature), scaled by 2/δt².
                            let s = 2.0 / (dt * dt);
                            let predicted = x + dt * x_dot;
                            (
                                (self.lower[k] - predicted) * s - drift,
                                (self.upper[k] - predicted) * s - drift,
                            )
                        }
                        FeatureOrder::Rate => {
                            // lower ≤ x + δt (J q̈ + J̇ q̇) ≤ upper, scaled by 1/δt.
                            (
                                (self.lower[k] - x) / dt - drift,
                                (self.upper[k] - x) / dt - drift,
                            )
                        }
                        // lower ≤ W f ≤ upper.
                        FeatureOrder::Value => (self.lower[k], self.upper[k]),
                    }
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
