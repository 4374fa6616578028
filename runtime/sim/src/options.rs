//! Options of the simulator: time step, ground, contact, joints, servo, noise, latency, pushes.
//!
//! Every option has a documented default ([`SimOptions::default`]); [`SimOptions::validate`]
//! rejects values that would make the simulation meaningless, with a message naming the option.

use nalgebra::{Vector3, Vector6};

use crate::error::SimError;
use crate::solver::SolverSettings;
use nalgebra::Matrix3;
use sot_model::model::{FrameKind, Model, SensorKind, Shape};

/// The ground: the plane `{p : n·p = offset}` with Coulomb friction, solid on the side `n·p < offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ground {
    /// Unit normal `n` of the plane, pointing out of the ground, in the world frame.
    pub normal: Vector3<f64>,
    /// Signed distance of the plane from the world origin along `normal` (m).
    pub offset: f64,
    /// Coulomb friction coefficient μ between any body and the ground.
    pub mu: f64,
}

impl Default for Ground {
    /// The horizontal plane z = 0 with μ = 0.8 (rubber sole on a floor).
    fn default() -> Self {
        Self {
            normal: Vector3::z(),
            offset: 0.0,
            mu: 0.8,
        }
    }
}

impl Ground {
    /// A plane through the origin tilted by `angle` radians about the world y axis: a slope going
    /// down towards +x.
    pub fn slope(angle: f64, mu: f64) -> Self {
        Self {
            normal: Vector3::new(angle.sin(), 0.0, angle.cos()),
            offset: 0.0,
            mu,
        }
    }
}

/// A foot: a sole frame whose rectangle gives four contact corners.
#[derive(Debug, Clone, PartialEq)]
pub struct Foot {
    /// Name of the sole frame (its z axis points out of the sole, its origin at the sole centre).
    pub frame: String,
    /// Length of the sole along the frame's x axis (m).
    pub length: f64,
    /// Width of the sole along the frame's y axis (m).
    pub width: f64,
}

/// How far (m, and rad) a frame may be from the centre of a box's bottom face, and turned from
/// the box's axes, to be that box's sole.
pub const SOLE_FIT: f64 = 1e-3;

/// How much higher than the lowest sole (m, at the neutral configuration) another may be.
pub const SOLE_LEVEL: f64 = 0.01;

impl Foot {
    /// The soles `model`'s URDF describes: the link frames at the centre of the bottom face of a
    /// box collision of their own body, with the box's axes (within [`SOLE_FIT`]), that are the
    /// lowest of them at the neutral configuration (within [`SOLE_LEVEL`]: a hand's box has such
    /// a frame too, higher up). The sole is the box's length and width. humanoid30's `l_sole`
    /// and `r_sole` are such frames, under their feet's 0.23 m × 0.13 m boxes.
    #[allow(non_snake_case)] // monogram notation: X_JG
    pub fn soles_of(model: &Model) -> Vec<Foot> {
        let mut feet = Vec::new();
        for geometry in model.collisions() {
            let Shape::Box { size } = geometry.shape else {
                continue;
            };
            let X_JG = &geometry.placement;
            let centre = X_JG.translation + X_JG.rotation * Vector3::new(0.0, 0.0, -0.5 * size.z);
            let sole = model.frames().iter().find(|frame| {
                let turned = frame.placement.rotation.transpose() * X_JG.rotation;
                frame.joint == geometry.joint
                    && frame.kind == FrameKind::Body
                    && (frame.placement.translation - centre).norm() < SOLE_FIT
                    && (turned - Matrix3::identity()).amax() < SOLE_FIT
            });
            if let Some(frame) = sole {
                if !feet.iter().any(|f: &Foot| f.frame == frame.name) {
                    feet.push(Foot {
                        frame: frame.name.clone(),
                        length: size.x,
                        width: size.y,
                    });
                }
            }
        }
        // The lowest at the neutral configuration.
        let mut data = sot_model::dynamics::Data::new(model);
        sot_model::dynamics::forward_kinematics_positions(model, &mut data, &model.neutral());
        let height = |foot: &Foot| {
            model.frame_id(&foot.frame).map_or(f64::INFINITY, |f| {
                sot_model::dynamics::frame_placement(model, &data, f)
                    .translation
                    .z
            })
        };
        let lowest = feet.iter().map(height).fold(f64::INFINITY, f64::min);
        feet.retain(|foot| height(foot) < lowest + SOLE_LEVEL);
        feet
    }
}

/// Parameters of the contact model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactOptions {
    /// A candidate closer to the ground than this distance enters the step's contact problem (m).
    pub margin: f64,
    /// Penetration tolerated without correction (m).
    pub slop: f64,
    /// Fraction of the penetration beyond `slop` removed per step (error reduction parameter).
    pub erp: f64,
    /// Stopping rule of the contact solver.
    pub solver: SolverSettings,
}

impl Default for ContactOptions {
    fn default() -> Self {
        Self {
            margin: 0.01,
            slop: 1e-5,
            erp: 0.2,
            solver: SolverSettings::default(),
        }
    }
}

/// Passive properties of a joint.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointProperties {
    /// Rotor inertia reflected through the gear, added to the mass matrix diagonal (kg·m²).
    pub armature: f64,
    /// Viscous friction coefficient (N·m·s/rad), integrated implicitly.
    pub damping: f64,
    /// Coulomb (dry) friction torque (N·m), solved exactly with the contacts.
    pub coulomb: f64,
}

/// Gains of the joint servo used in [`sot_backend::CommandMode::PositionVelocity`]:
/// `τ = τ_ff + kp (q_ref − q) + kd (v_ref − v)`, integrated implicitly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoGains {
    /// Stiffness (N·m/rad).
    pub kp: f64,
    /// Damping (N·m·s/rad).
    pub kd: f64,
}

impl Default for ServoGains {
    /// Stiff position servo of a geared humanoid joint: kp = 5000 N·m/rad, kd = 100 N·m·s/rad.
    fn default() -> Self {
        Self {
            kp: 5000.0,
            kd: 100.0,
        }
    }
}

/// Standard deviations of the Gaussian noise added to what [`sot_backend::Backend::read_state`]
/// reports. The simulated state itself is never perturbed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NoiseOptions {
    /// Joint positions (rad).
    pub joint_position: f64,
    /// Joint velocities (rad/s).
    pub joint_velocity: f64,
    /// Base position (m).
    pub base_position: f64,
    /// Base orientation, as a rotation vector applied on the right (rad).
    pub base_orientation: f64,
    /// Base linear velocity (m/s).
    pub base_linear_velocity: f64,
    /// Base angular velocity (rad/s).
    pub base_angular_velocity: f64,
    /// Force of the force/torque sensors (N).
    pub force: f64,
    /// Torque of the force/torque sensors (N·m).
    pub torque: f64,
    /// IMU angular velocity (rad/s).
    pub gyro: f64,
    /// IMU linear acceleration (m/s²).
    pub accelerometer: f64,
}

/// A push: an external wrench on a body during a time window.
#[derive(Debug, Clone, PartialEq)]
pub struct Push {
    /// Name of the link (or of a frame on it) that is pushed.
    pub body: String,
    /// Start time (s).
    pub start: f64,
    /// Duration (s).
    pub duration: f64,
    /// Wrench `[force; torque]` in the world frame, applied at the frame's origin (N, N·m).
    pub wrench: Vector6<f64>,
}

/// Thresholds of fall detection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FallOptions {
    /// The robot has fallen when its base origin is lower than this above the ground (m).
    /// `None` takes half of the initial height.
    pub base_height_min: Option<f64>,
    /// A candidate of a body other than a foot closer to the ground than this touches it (m).
    pub touch_distance: f64,
    /// A foot slips when it moves along the ground by more than this while in contact (m).
    pub slip_max: f64,
}

impl Default for FallOptions {
    fn default() -> Self {
        Self {
            base_height_min: None,
            touch_distance: 1e-3,
            slip_max: 0.01,
        }
    }
}

/// All options of the simulator.
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    /// Integration step (s), at most 1 ms.
    pub dt: f64,
    /// Control period (s): a whole number of steps.
    pub period: f64,
    /// Gravity in the world frame (m/s²).
    pub gravity: Vector3<f64>,
    /// The ground, or `None` for a world without ground.
    pub ground: Option<Ground>,
    /// The contact model.
    pub contact: ContactOptions,
    /// The feet; frames not in the model are an error.
    pub feet: Vec<Foot>,
    /// Passive properties of every actuated joint.
    pub joints: JointProperties,
    /// Whether the URDF's `<dynamics damping friction>` of each joint is added to `joints`
    /// (viscous damping to `damping`, dry friction to `coulomb`), as Gazebo and MuJoCo's URDF
    /// import do; `false` leaves the joints with `joints` alone.
    pub urdf_dynamics: bool,
    /// Per-joint overrides of `joints`, by joint name; an override replaces the joint's
    /// properties, the URDF's `<dynamics>` included.
    pub joint_overrides: Vec<(String, JointProperties)>,
    /// Whether the URDF position limits of the joints are enforced (as unilateral constraints
    /// solved with the contacts).
    pub joint_limits: bool,
    /// Gains of the position servo of every actuated joint.
    pub servo: ServoGains,
    /// Per-joint overrides of `servo`, by joint name.
    pub servo_overrides: Vec<(String, ServoGains)>,
    /// A command sent for period k is applied from period k + latency.
    pub latency_periods: usize,
    /// Probability that a command is lost on its way (seeded), to test a controller against a
    /// lossy link.
    pub command_loss: f64,
    /// Sensor noise.
    pub noise: NoiseOptions,
    /// Seed of the noise and loss generator.
    pub seed: u64,
    /// External pushes.
    pub pushes: Vec<Push>,
    /// Fall detection thresholds.
    pub fall: FallOptions,
    /// A velocity entry larger than this (rad/s or m/s) counts as an exploding velocity.
    pub max_velocity: f64,
    /// Frames of force/torque sensors reported in the state.
    pub force_sensors: Vec<String>,
    /// Frame of the IMU reported in the state.
    pub imu: Option<String>,
}

impl Default for SimOptions {
    /// 1 ms step and control period, gravity −9.81 z, the default [`Ground`], no feet, the
    /// URDF's joint damping and friction and no other, joint limits enforced, the default servo, no latency, loss or noise, no push,
    /// seed 0.
    fn default() -> Self {
        Self {
            dt: 1e-3,
            period: 1e-3,
            gravity: Vector3::new(0.0, 0.0, -9.81),
            ground: Some(Ground::default()),
            contact: ContactOptions::default(),
            feet: Vec::new(),
            joints: JointProperties::default(),
            urdf_dynamics: true,
            joint_overrides: Vec::new(),
            joint_limits: true,
            servo: ServoGains::default(),
            servo_overrides: Vec::new(),
            latency_periods: 0,
            command_loss: 0.0,
            noise: NoiseOptions::default(),
            seed: 0,
            pushes: Vec::new(),
            fall: FallOptions::default(),
            max_velocity: 100.0,
            force_sensors: Vec::new(),
            imu: None,
        }
    }
}

impl SimOptions {
    /// The options for a robot as its URDF describes it, loaded as `model`: the soles of
    /// [`Foot::soles_of`] and the sensors of [`SimOptions::with_sensors_of`]. For
    /// `models/humanoid30/humanoid30.urdf`: its two 0.23 m × 0.13 m soles, its ankles'
    /// force/torque sensors and its IMU.
    pub fn for_model(model: &Model) -> Self {
        Self {
            feet: Foot::soles_of(model),
            ..Self::default()
        }
        .with_sensors_of(model)
    }

    /// These options with the sensors `model`'s URDF declares (`Model::sensors`): for each
    /// foot, the force/torque sensor on the foot's body, else the foot's own frame (a sensor
    /// reads the contact forces on its body, so on a sole it reads the foot's ground wrench and
    /// the run's ZMP is always measured); and the first IMU, if the URDF declares one.
    pub fn with_sensors_of(mut self, model: &Model) -> Self {
        let body = |name: &str| model.frame_id(name).map(|f| model.frames()[f.0].joint);
        self.force_sensors = self
            .feet
            .iter()
            .map(|foot| {
                model
                    .sensors()
                    .iter()
                    .filter(|s| s.kind == SensorKind::ForceTorque)
                    .find(|s| Some(model.frames()[s.frame.0].joint) == body(&foot.frame))
                    .map_or_else(
                        || foot.frame.clone(),
                        |s| model.frames()[s.frame.0].name.clone(),
                    )
            })
            .collect();
        self.imu = model
            .sensors()
            .iter()
            .find(|s| s.kind == SensorKind::Imu)
            .map(|s| model.frames()[s.frame.0].name.clone());
        self
    }

    /// Number of integration steps per control period.
    pub fn substeps(&self) -> usize {
        (self.period / self.dt).round().max(1.0) as usize
    }

    /// Checks every option, naming the first bad one.
    pub fn validate(&self) -> Result<(), SimError> {
        let bad = |option: &'static str, value: f64, expected: &'static str| {
            Err(SimError::BadOption {
                option,
                value,
                expected,
            })
        };
        if !(self.dt > 0.0 && self.dt <= 1e-3) {
            return bad("dt", self.dt, "a time step in (0, 0.001] s");
        }
        let ratio = self.period / self.dt;
        if !(ratio >= 1.0 - 1e-9 && (ratio - ratio.round()).abs() < 1e-6) {
            return bad("period", self.period, "a whole multiple of `dt`");
        }
        if !self.gravity.iter().all(|g| g.is_finite()) {
            return bad("gravity", f64::NAN, "finite components");
        }
        if let Some(ground) = &self.ground {
            let error = (ground.normal.norm() - 1.0).abs();
            if error.is_nan() || error >= 1e-9 {
                return bad("ground.normal", ground.normal.norm(), "a unit vector");
            }
            if !ground.offset.is_finite() {
                return bad("ground.offset", ground.offset, "a finite distance");
            }
            if !(ground.mu >= 0.0 && ground.mu.is_finite()) {
                return bad("ground.mu", ground.mu, "a friction coefficient ≥ 0");
            }
        }
        let c = &self.contact;
        if !(c.margin >= 0.0 && c.slop >= 0.0 && c.margin.is_finite() && c.slop.is_finite()) {
            return bad("contact.margin", c.margin, "non-negative distances");
        }
        if !(c.erp > 0.0 && c.erp <= 1.0) {
            return bad("contact.erp", c.erp, "a fraction in (0, 1]");
        }
        if c.solver.max_iterations == 0 || c.solver.tolerance.is_nan() || c.solver.tolerance <= 0.0
        {
            return bad(
                "contact.solver",
                c.solver.tolerance,
                "at least one iteration and a positive tolerance",
            );
        }
        for foot in &self.feet {
            if !(foot.length > 0.0 && foot.width > 0.0) {
                return bad("feet.length", foot.length, "positive sole dimensions");
            }
        }
        let joints =
            std::iter::once(&self.joints).chain(self.joint_overrides.iter().map(|(_, p)| p));
        for p in joints {
            if !(p.armature >= 0.0 && p.damping >= 0.0 && p.coulomb >= 0.0) {
                return bad(
                    "joints",
                    p.armature.min(p.damping).min(p.coulomb),
                    "non-negative armature, damping and friction",
                );
            }
        }
        let gains = std::iter::once(&self.servo).chain(self.servo_overrides.iter().map(|(_, g)| g));
        for g in gains {
            if !(g.kp >= 0.0 && g.kd >= 0.0 && g.kp.is_finite() && g.kd.is_finite()) {
                return bad("servo", g.kp.min(g.kd), "non-negative finite gains");
            }
        }
        if !(0.0..=1.0).contains(&self.command_loss) {
            return bad("command_loss", self.command_loss, "a probability in [0, 1]");
        }
        for push in &self.pushes {
            if !(push.start.is_finite()
                && push.duration >= 0.0
                && push.wrench.iter().all(|x| x.is_finite()))
            {
                return bad(
                    "pushes",
                    push.duration,
                    "a finite start, duration ≥ 0 and finite wrench",
                );
            }
        }
        if !(self.fall.touch_distance >= 0.0 && self.fall.slip_max > 0.0) {
            return bad(
                "fall.slip_max",
                self.fall.slip_max,
                "a positive slip threshold",
            );
        }
        if self.max_velocity.is_nan() || self.max_velocity <= 0.0 {
            return bad("max_velocity", self.max_velocity, "a positive bound");
        }
        Ok(())
    }
}
