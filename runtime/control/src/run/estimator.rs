//! The base estimator for a robot that reports an IMU but no base: the orientation and the
//! angular velocity from the IMU, the position and the linear velocity from the legs' kinematics
//! with the loaded contacts held still (leg odometry).
//!
//! Each cycle, for the IMU's orientation `R_WI` and angular velocity `ω_I`, and the IMU frame's
//! placement `(p_BI, R_BI)` in the base:
//!
//! - `R_WB = R_WI R_BIᵀ` and `ω_B = R_BI ω_I`;
//! - a contact frame `c` at `p_c⁰` from the base origin (world axes, from the joints) whose world
//!   position `a_c` is anchored gives `p_B = a_c − p_c⁰`; the base is the mean over the anchored
//!   contacts, weighted by the normal force the controller gave each in the previous cycle;
//! - a still contact gives `R_WB v_B + J_c,lin [ω_B; q̇] = 0`, so `v_B = −R_WBᵀ J_c,lin [ω_B; q̇]`,
//!   weighted likewise (`J_c` is the local-world-aligned Jacobian without its base-linear
//!   columns, which are `R_WB`).
//!
//! A contact is anchored where the estimate puts it when its share of the load rises above
//! [`ANCHOR_LOAD_SHARE`], and is released when it falls below [`RELEASE_LOAD_SHARE`]. Without any anchored contact (a
//! flight), the base moves at its last velocity. A contact that lands within [`GROUND_SNAP`] of
//! the start's floor is anchored on the floor. The first cycle anchors the first phase's
//! contacts at the start configuration's placements, which the robot was placed at.

use nalgebra::{DVector, Matrix6xX, Vector3};

use sot_backend::{ImuMount, RobotState};
use sot_model::dynamics::{
    compute_joint_jacobians, frame_jacobian, frame_placement, Data, ReferenceFrame,
};
use sot_model::model::{FrameId, Model};

use crate::controller::contacts::ContactBlock;

/// The share of the load (the normal force of the previous cycle over the sum of the phase's)
/// above which a contact is anchored: by then a landing foot is on the ground, where at a
/// twentieth of the load it may still be descending (anchored there, a walk of ten steps on
/// MuJoCo drifted 38 mm upwards; at a quarter, see `docs/bridge.md`).
pub const ANCHOR_LOAD_SHARE: f64 = 0.25;

/// A contact anchored within this height of the start's ground (the height of the start's
/// soles) is anchored on it. A loaded sole sinks into a compliant floor, a rubber sole or
/// MuJoCo's soft contact by a few millimetres more than a touching one: without this, each
/// step added it to the height (2.6 mm per step of the walk on MuJoCo).
pub const GROUND_SNAP: f64 = 0.02;

/// The share of the load below which an anchored contact is released: a lifting foot.
pub const RELEASE_LOAD_SHARE: f64 = 0.05;

/// A contact frame and, when anchored, its world position.
#[derive(Debug, Clone, Copy)]
struct Anchor {
    frame: FrameId,
    at: Option<Vector3<f64>>,
    weight: f64,
}

/// Leg odometry with the IMU's orientation; see the module's documentation.
#[derive(Debug)]
pub struct BaseEstimator {
    mount: ImuMount,
    base_q: usize,
    base_v: usize,
    data: Data,
    q: DVector<f64>,
    jacobian: Matrix6xX<f64>,
    anchors: Vec<Anchor>,
    position: Vector3<f64>,
    velocity_world: Vector3<f64>,
    started: bool,
    /// The height of the start's anchored contacts: the floor.
    ground: Option<f64>,
}

impl BaseEstimator {
    /// An estimator for `model`'s free-flyer base, or `None` for a fixed base. `contact_frames`
    /// are every frame a phase may hold in contact.
    pub fn new(model: &Model, mount: ImuMount, contact_frames: &[FrameId]) -> Option<Self> {
        let base = model.free_flyer()?;
        let mut anchors = Vec::with_capacity(contact_frames.len());
        for &frame in contact_frames {
            if !anchors.iter().any(|a: &Anchor| a.frame == frame) {
                anchors.push(Anchor {
                    frame,
                    at: None,
                    weight: 0.0,
                });
            }
        }
        Some(BaseEstimator {
            mount,
            base_q: base.idx_q,
            base_v: base.idx_v,
            data: Data::new(model),
            q: DVector::zeros(model.nq()),
            jacobian: Matrix6xX::zeros(model.nv()),
            anchors,
            position: Vector3::zeros(),
            velocity_world: Vector3::zeros(),
            started: false,
            ground: None,
        })
    }

    /// Fills the base entries of `state.q` and `state.v` from its IMU reading and joints. The
    /// phase's `contacts` carry the controller's last normal `forces` (one per contact point, in
    /// the contacts' order; empty on the first cycle), and `q_start` is the configuration the
    /// run started from. A state without an IMU reading is left as it is.
    pub fn update(
        &mut self,
        model: &Model,
        state: &mut RobotState,
        contacts: &[ContactBlock],
        forces: &[Vector3<f64>],
        q_start: &DVector<f64>,
        period: f64,
    ) {
        let Some(imu) = state.imu else {
            return;
        };
        let (iq, iv) = (self.base_q, self.base_v);
        let R_WB = imu.orientation * self.mount.rotation.inverse();
        let omega_B = self.mount.rotation * imu.angular_velocity;

        // Each anchorable contact's share of the load in the previous cycle.
        for anchor in &mut self.anchors {
            anchor.weight = 0.0;
        }
        let mut offset = 0;
        let mut total = 0.0;
        for contact in contacts {
            let n = contact.points.len();
            let normal: f64 = forces
                .get(offset..offset + n)
                .map_or(1.0, |f| f.iter().map(|f| f.z.max(0.0)).sum());
            offset += n;
            if let Some(anchor) = self.anchors.iter_mut().find(|a| a.frame == contact.frame) {
                anchor.weight = normal;
                total += normal;
            }
        }
        if total > 0.0 {
            for anchor in &mut self.anchors {
                anchor.weight /= total;
            }
        }

        if !self.started {
            // The robot starts at the start configuration: anchor the loaded contacts there.
            self.q.copy_from(q_start);
            compute_joint_jacobians(model, &mut self.data, &self.q);
            for anchor in &mut self.anchors {
                if anchor.weight > RELEASE_LOAD_SHARE {
                    let at = frame_placement(model, &self.data, anchor.frame).translation;
                    self.ground = Some(self.ground.map_or(at.z, |g: f64| g.min(at.z)));
                    anchor.at = Some(at);
                }
            }
            self.position = q_start.fixed_rows::<3>(iq).into_owned();
            self.started = true;
        }

        // The configuration with the base at the origin, in the IMU's orientation.
        self.q.copy_from(&state.q);
        let quaternion = R_WB.quaternion();
        for k in 0..3 {
            self.q[iq + k] = 0.0;
        }
        self.q[iq + 3] = quaternion.i;
        self.q[iq + 4] = quaternion.j;
        self.q[iq + 5] = quaternion.k;
        self.q[iq + 6] = quaternion.w;
        compute_joint_jacobians(model, &mut self.data, &self.q);

        // The base position from the anchored, loaded contacts.
        let mut sum = Vector3::zeros();
        let mut weight = 0.0;
        for anchor in &self.anchors {
            if let (Some(at), true) = (anchor.at, anchor.weight > RELEASE_LOAD_SHARE) {
                let p = frame_placement(model, &self.data, anchor.frame).translation;
                sum += anchor.weight * (at - p);
                weight += anchor.weight;
            }
        }
        let previous = self.position;
        self.position = if weight > 0.0 {
            sum / weight
        } else {
            previous + period * self.velocity_world
        };

        // The linear velocity from the still contacts.
        let mut velocity = Vector3::zeros();
        let mut weight = 0.0;
        for anchor in &self.anchors {
            if anchor.at.is_none() || anchor.weight <= RELEASE_LOAD_SHARE {
                continue;
            }
            frame_jacobian(
                model,
                &self.data,
                anchor.frame,
                ReferenceFrame::LocalWorldAligned,
                &mut self.jacobian,
            );
            // The contact's velocity from everything but the base's linear velocity: the base's
            // rate from the IMU, the joints' from the state (the free-flyer root leads v).
            let mut v_c = Vector3::zeros();
            for c in iv + 3..model.nv() {
                let rate = if c < iv + 6 {
                    omega_B[c - iv - 3]
                } else {
                    state.v[c]
                };
                v_c += self.jacobian.fixed_view::<3, 1>(0, c) * rate;
            }
            velocity -= anchor.weight * v_c;
            weight += anchor.weight;
        }
        if weight > 0.0 {
            self.velocity_world = velocity / weight;
        }

        // Anchor the contacts that took load this cycle, release those that gave it up.
        for anchor in &mut self.anchors {
            if anchor.weight > ANCHOR_LOAD_SHARE && anchor.at.is_none() {
                let p = frame_placement(model, &self.data, anchor.frame).translation;
                let mut at = self.position + p;
                if let Some(ground) = self.ground.filter(|g| (at.z - g).abs() < GROUND_SNAP) {
                    at.z = ground;
                }
                anchor.at = Some(at);
            } else if anchor.weight <= RELEASE_LOAD_SHARE {
                anchor.at = None;
            }
        }

        let v_B = R_WB.inverse() * self.velocity_world;
        for k in 0..3 {
            state.q[iq + k] = self.position[k];
            state.v[iv + k] = v_B[k];
            state.v[iv + 3 + k] = omega_B[k];
        }
        state.q[iq + 3] = quaternion.i;
        state.q[iq + 4] = quaternion.j;
        state.q[iq + 5] = quaternion.k;
        state.q[iq + 6] = quaternion.w;
    }
}
