//! The simulator: its own model, state, options and preallocated workspace.
//!
//! A [`Simulator`] owns a copy of the robot model and integrates its own state. It never reads
//! anything a controller computes except the commands it is sent (through
//! [`sot_backend::Backend`]), so a controller is judged by physics it does not control.
#![allow(non_snake_case)]

use nalgebra::{DMatrix, DVector, Isometry3, Matrix6xX, Vector3};

use crate::contact::{push_shape, push_sole_corners, Candidate};
use crate::error::{closest_name, SimError};
use crate::fall::{FallDetector, FallEvent};
use crate::noise::Rng;
use crate::options::{JointProperties, ServoGains, SimOptions};
use crate::robot::Robot;
use crate::solver::Block;
use sot_backend::{BackendInfo, Command, FaultCounts};
use sot_model::model::Model;

/// A frame fixed on a body: the body and the frame's placement in it, `X_BF`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct BodyFrame {
    /// Index of the body.
    pub body: usize,
    /// Placement of the frame in the body frame.
    pub X_BF: Isometry3<f64>,
}

/// A resolved push.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ResolvedPush {
    /// Where the wrench applies.
    pub at: BodyFrame,
    /// Start time (s).
    pub start: f64,
    /// End time (s).
    pub end: f64,
    /// Force in the world frame (N).
    pub force: Vector3<f64>,
    /// Torque in the world frame (N·m).
    pub torque: Vector3<f64>,
}

/// The command pipeline: a ring of pending commands, one slot per period of latency.
#[derive(Debug, Clone)]
pub(crate) struct CommandPipeline {
    /// Pending commands and the tick each is due at, (latency + 1).
    pub slots: Vec<(Option<u64>, Command)>,
    /// The command being applied.
    pub applied: Command,
}

/// The preallocated workspace of one step. Sizes: nv, and `rows` = 3 × candidates + joints.
#[derive(Debug, Clone)]
pub(crate) struct Workspace {
    /// Generalised force of the step, `τ − b(q, v)` with servo and damping terms, then the
    /// impulse `h f + Jᵀ λ`, then the velocity change, (nv).
    pub force: DVector<f64>,
    /// The inverse pivots `D⁻¹` of the factor of `M̃`, (nv).
    pub column: DVector<f64>,
    /// `L⁻ᵀ h f`, (nv).
    pub half: DVector<f64>,
    /// Velocity at the end of the step, (nv).
    pub v_next: DVector<f64>,
    /// Configuration at the end of the step, (nq).
    pub q_next: DVector<f64>,
    /// Jacobian of the current body, LOCAL_WORLD_ALIGNED at its origin, (6 × nv).
    pub J: Matrix6xX<f64>,
    /// Constraint rows as columns, `Jᵀ`, (nv × rows).
    pub Jt: DMatrix<f64>,
    /// `Z = L⁻ᵀ Jᵀ` with `M̃ = Lᵀ D L`, (nv × rows).
    pub Z: DMatrix<f64>,
    /// Column i of `Z` packed along row i's path read from the root: entry c is
    /// `Z[path[n − 1 − c], i]` for the path of length n, (nv × rows, n entries used).
    pub Zc: DMatrix<f64>,
    /// `D⁻¹ Z` packed like `Zc`, (nv × rows).
    pub Zs: DMatrix<f64>,
    /// Delassus matrix `J M̃⁻¹ Jᵀ`, top-left (m × m) used, (rows × rows).
    pub W: DMatrix<f64>,
    /// The deepest velocity index moving each row: the path from it to the root supports the
    /// row's Jacobian, (rows).
    pub row_dof: Vec<usize>,
    /// Free velocity of each row `J v_free`, (rows).
    pub b: Vec<f64>,
    /// Impulses of each row (N·s), (rows).
    pub lambda: Vec<f64>,
    /// Scratch of the contact solver: the row velocities and their values at the start of a
    /// sweep, `(2 rows)`.
    pub sweep: Vec<f64>,
    /// Blocks of the current problem.
    pub blocks: Vec<Block>,
    /// Candidate of each contact block of the current problem.
    pub active: Vec<usize>,
    /// Signed distance of each candidate to the ground at the start of the step (m).
    pub distance: Vec<f64>,
    /// Last impulse of each candidate in its contact frame, for warm starting (N·s).
    pub warm: Vec<[f64; 3]>,
    /// The pose at which each body's contacts stuck to the ground, while they stick: its
    /// friction anchor (`docs/simulator.md`, "Contact"), by body.
    pub anchor: Vec<Option<Isometry3<f64>>>,
    /// The tangential velocity (m/s, along the two tangents) that pulls each sticking candidate
    /// back to its anchor in this step.
    pub anchor_pull: Vec<[f64; 2]>,
    /// Whether any contact of each body pressed in this step, by body.
    pub body_presses: Vec<bool>,
    /// Last dry-friction impulse of each actuated joint, for warm starting (N·m·s).
    pub warm_joint: Vec<f64>,
    /// Actuated joint of each limit row of the current problem.
    pub limited: Vec<usize>,
    /// Last limit impulse of each actuated joint, for warm starting (N·m·s).
    pub warm_limit: Vec<f64>,
}

/// Sensor values derived at the end of each period.
#[derive(Debug, Clone)]
pub(crate) struct Sensors {
    /// Linear velocity of the IMU origin in the world at the end of the previous period (m/s).
    pub imu_velocity: Vector3<f64>,
    /// The true (noise-free) IMU reading.
    pub imu: sot_backend::ImuReading,
    /// The true wrench of each force sensor, in the sensor frame.
    pub wrenches: Vec<nalgebra::Vector6<f64>>,
}

/// The built-in physics simulator. See `docs/simulator.md` for its model and limits.
#[derive(Debug, Clone)]
pub struct Simulator {
    pub(crate) robot: Robot,
    pub(crate) options: SimOptions,
    pub(crate) info: BackendInfo,
    /// Index in q of each actuated joint, (n_actuated).
    pub(crate) act_q: Vec<usize>,
    /// Passive properties of each actuated joint, (n_actuated).
    pub(crate) props: Vec<JointProperties>,
    /// Servo gains of each actuated joint, (n_actuated).
    pub(crate) gains: Vec<ServoGains>,
    /// Position limits `(lower, upper)` of each actuated joint, infinite when unbounded,
    /// (n_actuated).
    pub(crate) limits: Vec<(f64, f64)>,
    /// Contact candidates, grouped by body in increasing body order.
    pub(crate) candidates: Vec<Candidate>,
    /// The candidates of each body with any: `(body, start..end in candidates, bound)`, where
    /// `bound` is the radius around the body origin that holds them all (m).
    pub(crate) body_groups: Vec<(usize, std::ops::Range<usize>, f64)>,
    /// The sole frame of each foot.
    pub(crate) feet: Vec<BodyFrame>,
    /// Whether each body carries a foot, (nbodies).
    pub(crate) body_is_foot: Vec<bool>,
    /// Force/torque sensor frames.
    pub(crate) sensors: Vec<BodyFrame>,
    /// IMU frame.
    pub(crate) imu: Option<BodyFrame>,
    /// Pushes.
    pub(crate) pushes: Vec<ResolvedPush>,
    /// Configuration, (nq).
    pub(crate) q: DVector<f64>,
    /// Velocity, (nv).
    pub(crate) v: DVector<f64>,
    /// Simulated time (s).
    pub(crate) t: f64,
    /// Steps integrated so far.
    pub(crate) steps: u64,
    /// Current control period.
    pub(crate) tick: u64,
    pub(crate) pipeline: CommandPipeline,
    pub(crate) ws: Workspace,
    pub(crate) sensors_now: Sensors,
    /// Contact force of each candidate in the world frame during the last step (N).
    pub(crate) contact_force: Vec<Vector3<f64>>,
    pub(crate) fall: FallDetector,
    pub(crate) faults: FaultCounts,
    pub(crate) rng: Rng,
    /// Contact-solver sweeps of the last step.
    pub(crate) last_iterations: usize,
}

impl Simulator {
    /// A simulator of `model` with `options`, at the model's neutral configuration and at rest
    /// (placed on the ground when the base is free: see [`Simulator::place_on_ground`]).
    pub fn new(model: Model, options: SimOptions) -> Result<Self, SimError> {
        options.validate()?;
        let robot = Robot::new(model, options.gravity);
        let joints = robot.actuated_joints();
        let names: Vec<String> = joints.iter().map(|j| j.name.clone()).collect();
        let find_joint = |name: &str| -> Result<usize, SimError> {
            names
                .iter()
                .position(|n| n == name)
                .ok_or_else(|| SimError::UnknownJoint {
                    name: name.to_string(),
                    suggestion: closest_name(name, names.iter().map(String::as_str)),
                })
        };
        let mut props: Vec<JointProperties> = joints
            .iter()
            .map(|j| {
                let mut p = options.joints;
                if options.urdf_dynamics {
                    p.damping += j.damping;
                    p.coulomb += j.friction;
                }
                p
            })
            .collect();
        for (name, p) in &options.joint_overrides {
            props[find_joint(name)?] = *p;
        }
        let mut gains = vec![options.servo; names.len()];
        for (name, g) in &options.servo_overrides {
            gains[find_joint(name)?] = *g;
        }
        let frame = |role: &'static str, name: &str| -> Result<BodyFrame, SimError> {
            robot.frame(name).ok_or_else(|| SimError::UnknownFrame {
                role,
                name: name.to_string(),
                suggestion: closest_name(name, robot.frame_names()),
            })
        };
        let feet = options
            .feet
            .iter()
            .map(|f| frame("foot", &f.frame))
            .collect::<Result<Vec<_>, _>>()?;
        let sensors = options
            .force_sensors
            .iter()
            .map(|name| frame("force sensor", name))
            .collect::<Result<Vec<_>, _>>()?;
        let imu = options
            .imu
            .as_deref()
            .map(|name| frame("imu", name))
            .transpose()?;
        let pushes = options
            .pushes
            .iter()
            .map(|p| {
                Ok(ResolvedPush {
                    at: frame("push", &p.body)?,
                    start: p.start,
                    end: p.start + p.duration,
                    force: p.wrench.fixed_rows::<3>(0).into(),
                    torque: p.wrench.fixed_rows::<3>(3).into(),
                })
            })
            .collect::<Result<Vec<_>, SimError>>()?;
        let n_bodies = robot.body_count();
        let mut body_is_foot = vec![false; n_bodies];
        for foot in &feet {
            body_is_foot[foot.body] = true;
        }
        let mut candidates = Vec::new();
        for (i, (foot, spec)) in feet.iter().zip(&options.feet).enumerate() {
            push_sole_corners(
                &mut candidates,
                foot.body,
                i,
                &foot.X_BF,
                spec.length,
                spec.width,
            );
        }
        for (body, X_BG, shape) in robot.collision_shapes() {
            if body != 0 && !body_is_foot[body] {
                push_shape(&mut candidates, body, &X_BG, &shape);
            }
        }
        candidates.sort_by_key(|c| c.body);
        if options.ground.is_none() {
            candidates.clear();
        }
        let mut body_groups: Vec<(usize, std::ops::Range<usize>, f64)> = Vec::new();
        for (i, c) in candidates.iter().enumerate() {
            let reach = c.p_BC.norm() + c.radius;
            match body_groups.last_mut() {
                Some((body, range, bound)) if *body == c.body => {
                    range.end = i + 1;
                    *bound = bound.max(reach);
                }
                _ => body_groups.push((c.body, i..i + 1, reach)),
            }
        }
        let (nq, nv) = (robot.nq(), robot.nv());
        let rows = 3 * candidates.len() + 2 * names.len();
        let info = BackendInfo {
            nq,
            nv,
            actuated_joints: names,
            actuated_v_index: joints.iter().map(|j| j.idx_v).collect(),
            period: options.period,
            wrench_frames: options.force_sensors.clone(),
            imu_frame: options.imu.clone(),
            // The IMU's placement on the base link (body 1, the free flyer's child), when it is
            // on it.
            imu_mount: imu
                .filter(|i| robot.model().free_flyer().is_some() && i.body == 1)
                .map(|i| sot_backend::ImuMount {
                    position: i.X_BF.translation.vector,
                    rotation: i.X_BF.rotation,
                }),
            base_estimated: true,
        };
        let command = Command::new(&info);
        let latency = options.latency_periods;
        let base_height_min = options.fall.base_height_min.unwrap_or(0.0);
        let mut sim = Self {
            act_q: joints.iter().map(|j| j.idx_q).collect(),
            limits: joints.iter().map(|j| (j.lower, j.upper)).collect(),
            props,
            gains,
            body_is_foot,
            sensors,
            imu,
            pushes,
            q: robot.neutral(),
            v: DVector::zeros(nv),
            t: 0.0,
            steps: 0,
            tick: 0,
            pipeline: CommandPipeline {
                slots: vec![(None, command.clone()); latency + 1],
                applied: command,
            },
            ws: Workspace {
                force: DVector::zeros(nv),
                column: DVector::zeros(nv),
                half: DVector::zeros(nv),
                v_next: DVector::zeros(nv),
                q_next: DVector::zeros(nq),
                J: Matrix6xX::zeros(nv),
                Jt: DMatrix::zeros(nv, rows),
                Z: DMatrix::zeros(nv, rows),
                Zc: DMatrix::zeros(nv, rows),
                Zs: DMatrix::zeros(nv, rows),
                W: DMatrix::zeros(rows, rows),
                row_dof: vec![0; rows],
                b: vec![0.0; rows],
                lambda: vec![0.0; rows],
                sweep: vec![0.0; 2 * rows],
                blocks: Vec::with_capacity(rows),
                active: Vec::with_capacity(candidates.len()),
                distance: vec![0.0; candidates.len()],
                warm: vec![[0.0; 3]; candidates.len()],
                anchor: vec![None; n_bodies],
                anchor_pull: vec![[0.0; 2]; candidates.len()],
                body_presses: vec![false; n_bodies],
                warm_joint: vec![0.0; info.actuated_joints.len()],
                limited: Vec::with_capacity(info.actuated_joints.len()),
                warm_limit: vec![0.0; info.actuated_joints.len()],
            },
            sensors_now: Sensors {
                imu_velocity: Vector3::zeros(),
                imu: Default::default(),
                wrenches: vec![Default::default(); options.force_sensors.len()],
            },
            contact_force: vec![Vector3::zeros(); candidates.len()],
            fall: FallDetector::new(base_height_min, options.fall.slip_max, n_bodies, feet.len()),
            faults: FaultCounts::default(),
            rng: Rng::new(options.seed),
            last_iterations: 0,
            feet,
            candidates,
            body_groups,
            info,
            robot,
            options,
        };
        sim.place_on_ground();
        Ok(sim)
    }

    /// Sets the state, checking sizes, finiteness and the base quaternion's norm, then restarts
    /// fall detection with the new initial height. Time and faults are kept.
    pub fn set_state(&mut self, q: &DVector<f64>, v: &DVector<f64>) -> Result<(), SimError> {
        let (nq, nv) = (self.robot.nq(), self.robot.nv());
        for (vector, x, expected) in [("q", q, nq), ("v", v, nv)] {
            if x.len() != expected {
                return Err(SimError::StateSize {
                    vector,
                    got: x.len(),
                    expected,
                });
            }
            if let Some(index) = x.iter().position(|e| !e.is_finite()) {
                return Err(SimError::NonFiniteState { vector, index });
            }
        }
        if self.robot.has_free_flyer() {
            let norm = q.fixed_rows::<4>(3).norm();
            if (norm - 1.0).abs() > 1e-6 {
                return Err(SimError::QuaternionNorm { norm });
            }
        }
        self.q.copy_from(q);
        self.v.copy_from(v);
        // A state set from outside is a new placement: no contact remembers where it stuck.
        self.ws.anchor.iter_mut().for_each(|anchor| *anchor = None);
        self.restart_fall_detection();
        Ok(())
    }

    /// Moves a free base along the ground normal so that the lowest candidate just touches the
    /// ground, and restarts fall detection. Does nothing for a fixed base or without ground.
    pub fn place_on_ground(&mut self) {
        if let (true, Some(ground)) = (self.robot.has_free_flyer(), self.options.ground) {
            self.robot.kinematics(&self.q);
            let lowest = self
                .candidates
                .iter()
                .map(|c| self.distance_of(c, &ground))
                .fold(f64::INFINITY, f64::min);
            if lowest.is_finite() {
                for k in 0..3 {
                    self.q[k] -= lowest * ground.normal[k];
                }
            }
        }
        self.restart_fall_detection();
    }

    fn restart_fall_detection(&mut self) {
        let height = self.base_height();
        let threshold = self
            .options
            .fall
            .base_height_min
            .unwrap_or(0.5 * height.unwrap_or(0.0));
        self.fall = FallDetector::new(
            threshold,
            self.options.fall.slip_max,
            self.robot.body_count(),
            self.feet.len(),
        );
    }

    /// Height of the base origin above the ground (m), for a free base on a ground.
    pub fn base_height(&self) -> Option<f64> {
        let ground = self.options.ground?;
        self.robot
            .has_free_flyer()
            .then(|| ground.normal.dot(&self.q.fixed_rows::<3>(0).into_owned()) - ground.offset)
    }

    /// Signed distance of candidate `c` to `ground`, after [`Robot::kinematics`] (m).
    pub(crate) fn distance_of(&self, c: &Candidate, ground: &crate::options::Ground) -> f64 {
        let p_WC = self.robot.body_point(c.body, &c.p_BC);
        ground.normal.dot(&p_WC) - ground.offset - c.radius
    }

    /// The model the simulator integrates.
    pub fn model(&self) -> &Model {
        self.robot.model()
    }

    /// The options.
    pub fn options(&self) -> &SimOptions {
        &self.options
    }

    /// Configuration, (nq).
    pub fn q(&self) -> &DVector<f64> {
        &self.q
    }

    /// Velocity, (nv).
    pub fn v(&self) -> &DVector<f64> {
        &self.v
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The contact candidates, grouped by body.
    pub fn candidates(&self) -> &[Candidate] {
        &self.candidates
    }

    /// Contact force of each candidate during the last step, in the world frame (N).
    pub fn contact_forces(&self) -> &[Vector3<f64>] {
        &self.contact_force
    }

    /// Name of each body, by body index.
    pub fn body_names(&self) -> Vec<&str> {
        (0..self.robot.body_count())
            .map(|b| self.robot.body_name(b))
            .collect()
    }

    /// Name of body `body`.
    pub fn body_name(&self, body: usize) -> &str {
        self.robot.body_name(body)
    }

    /// The fall events so far, in time order.
    pub fn fall_events(&self) -> &[FallEvent] {
        self.fall.events()
    }

    /// Whether the robot has fallen.
    pub fn fallen(&self) -> bool {
        self.fall.fallen()
    }

    /// Base height under which the robot counts as fallen (m).
    pub fn base_height_min(&self) -> f64 {
        self.fall.base_height_min()
    }

    /// Index in q of each actuated joint, in the order of command vectors, (n_actuated).
    pub fn actuated_q_index(&self) -> &[usize] {
        &self.act_q
    }

    /// Number of candidates in the contact problem of the last step.
    pub fn last_active_contacts(&self) -> usize {
        self.ws.active.len()
    }

    /// Number of joints at a position limit in the problem of the last step.
    pub fn last_active_limits(&self) -> usize {
        self.ws.limited.len()
    }

    /// Contact-solver sweeps of the last step.
    pub fn last_solver_iterations(&self) -> usize {
        self.last_iterations
    }

    /// World position of the origin of foot `foot`'s sole frame, at the current state.
    pub fn foot_position(&mut self, foot: usize) -> Vector3<f64> {
        self.robot.kinematics(&self.q);
        let f = self.feet[foot];
        (self.robot.body_pose(f.body) * f.X_BF).translation.vector
    }
}
