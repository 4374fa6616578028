//! Kinematic consistency of every task kernel on the free-flyer humanoid: the error's rate, the
//! task acceleration `J a + J̇ v`, and a kinematic closed loop against finite differences. The
//! gaze is also checked with a moving target, and outside its cone; the distance at zero.

use sot_testkit as common_models;

use nalgebra::{DMatrix, DVector, Matrix6xX, Vector3};
use sot_control::tasks::{FeatureOrder, TaskKernel, TaskSpace, GAZE_BACK_FADE, GAZE_MAX_ANGLE};
use sot_model::dynamics::{forward_kinematics, forward_kinematics_positions, integrate, Data};
use sot_model::model::Model;
use sot_schedule::eval::ReferenceSample;
use sot_schedule::robot::{FrameRef, JointRef};
use sot_schedule::task::{Axis, Feature};

/// Step of the central finite differences (s).
const FD_STEP: f64 = 1e-5;
/// Largest difference between `J v` and the error's finite-difference rate, relative to `|v|`.
const RATE_TOLERANCE: f64 = 1e-6;
/// Largest difference between `J a + J̇ v` and the second difference, relative to `|a| + |v|²`.
const ACCELERATION_TOLERANCE: f64 = 1e-4;
/// Error left after the closed loop, relative to the error at the start.
const DECAY_RATIO: f64 = 1e-3;
/// Seeded states per kernel.
const STATES: usize = 5;

/// SplitMix64: a seeded uniform generator for the test states.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }

    fn vector(&mut self, n: usize, scale: f64) -> DVector<f64> {
        DVector::from_fn(n, |_, _| scale * self.uniform())
    }
}

fn frame(model: &Model, name: &str) -> FrameRef {
    let id = model
        .frame_id(name)
        .unwrap_or_else(|| panic!("no frame `{name}`"));
    FrameRef {
        name: name.to_string(),
        index: id.0 as u32,
    }
}

/// The humanoid's camera frame with its optical axis along the frame's x axis (forward in the
/// neutral posture).
fn gaze(model: &Model) -> Feature {
    Feature::Gaze {
        frame: frame(model, "gaze"),
        axis: [1.0, 0.0, 0.0],
    }
}

/// Every kernel kind, with frames on the waist (the free-flyer base), a hand and a foot.
fn features(model: &Model) -> Vec<(&'static str, Feature)> {
    let xyz = vec![Axis::X, Axis::Y, Axis::Z];
    let rxyz = vec![Axis::Rx, Axis::Ry, Axis::Rz];
    let joints = ["chest_yaw", "r_elbow", "l_knee"]
        .iter()
        .map(|name| JointRef {
            name: name.to_string(),
            index: model.joint_id(name).expect("joint").0 as u32,
        })
        .collect();
    vec![
        ("com", Feature::Com { axes: xyz.clone() }),
        (
            "waist orientation",
            Feature::Orientation {
                frame: frame(model, "base_link"),
                axes: rxyz.clone(),
            },
        ),
        (
            "hand orientation",
            Feature::Orientation {
                frame: frame(model, "r_hand"),
                axes: rxyz.clone(),
            },
        ),
        (
            "hand position",
            Feature::Position {
                frame: frame(model, "r_hand"),
                axes: xyz.clone(),
            },
        ),
        (
            "waist position",
            Feature::Position {
                frame: frame(model, "base_link"),
                axes: xyz.clone(),
            },
        ),
        (
            "foot placement",
            Feature::Placement {
                frame: frame(model, "l_sole"),
                axes: vec![Axis::Rz, Axis::X, Axis::Ry, Axis::Y, Axis::Z, Axis::Rx],
            },
        ),
        ("posture", Feature::Posture { joints }),
        ("angular momentum", Feature::AngularMomentum { axes: xyz }),
        ("gaze", gaze(model)),
        (
            "hand distance",
            Feature::Distance {
                a: frame(model, "l_hand"),
                b: frame(model, "r_hand"),
            },
        ),
        (
            "foot to knee distance",
            Feature::Distance {
                a: frame(model, "r_sole"),
                b: frame(model, "l_knee_link"),
            },
        ),
    ]
}

/// A kernel with its buffers. The reference moves as `r₀ + ṙ t + ½ r̈ t²` (static unless a
/// test sets the rates).
struct Probe<'m> {
    model: &'m Model,
    data: Data,
    kernel: TaskKernel,
    jacobian6: Matrix6xX<f64>,
    space: TaskSpace,
    base: ReferenceSample,
    sample: ReferenceSample,
}

impl<'m> Probe<'m> {
    fn new(model: &'m Model, feature: &Feature) -> Probe<'m> {
        let kernel = TaskKernel::new(model, feature).expect("kernel");
        let dim = kernel.reference_dim();
        Probe {
            model,
            data: Data::new(model),
            space: kernel.new_space(model.nv()),
            kernel,
            jacobian6: Matrix6xX::zeros(model.nv()),
            base: ReferenceSample::new(dim),
            sample: ReferenceSample::new(dim),
        }
    }

    /// Holds the reference at the feature's value at `(q, v)`; a gaze looks at `gaze_target`
    /// (in the camera basis of its frame at q).
    fn hold(&mut self, q: &DVector<f64>, v: &DVector<f64>, gaze_target: Vector3<f64>) {
        let mut out = vec![0.0; self.kernel.reference_dim()];
        self.kernel
            .value(self.model, &mut self.data, q, v, &mut out);
        if let TaskKernel::Gaze(g) = &self.kernel {
            forward_kinematics_positions(self.model, &mut self.data, q);
            let placement = sot_model::dynamics::frame_placement(self.model, &self.data, g.frame);
            let p = placement.translation + placement.rotation * g.basis * gaze_target;
            out.copy_from_slice(p.as_slice());
        }
        self.base.value = out;
        self.base.d1.fill(0.0);
        self.base.d2.fill(0.0);
    }

    /// Evaluates the kernel at `(q, v)` and time `t` of the reference, as the controller does.
    fn evaluate_at(&mut self, q: &DVector<f64>, v: &DVector<f64>, t: f64) -> &TaskSpace {
        for k in 0..self.base.value.len() {
            let (r0, r1, r2) = (self.base.value[k], self.base.d1[k], self.base.d2[k]);
            self.sample.value[k] = r0 + r1 * t + 0.5 * r2 * t * t;
            self.sample.d1[k] = r1 + r2 * t;
            self.sample.d2[k] = r2;
        }
        let zero = DVector::zeros(self.model.nv());
        forward_kinematics(self.model, &mut self.data, q, v, &zero);
        self.kernel.evaluate(
            self.model,
            &mut self.data,
            q,
            v,
            &self.sample,
            &mut self.jacobian6,
            &mut self.space,
        );
        &self.space
    }

    fn evaluate(&mut self, q: &DVector<f64>, v: &DVector<f64>) -> &TaskSpace {
        self.evaluate_at(q, v, 0.0)
    }

    /// The error at `(q, v)`.
    fn error(&mut self, q: &DVector<f64>, v: &DVector<f64>) -> DVector<f64> {
        self.evaluate(q, v).error.clone()
    }

    /// The error at `(q, v)` and reference time `t`.
    fn error_at(&mut self, q: &DVector<f64>, v: &DVector<f64>, t: f64) -> DVector<f64> {
        self.evaluate_at(q, v, t).error.clone()
    }
}

/// A gaze target inside the camera's cone, in the camera basis: within 0.4 of the depth
/// sideways, 0.5 m to 2 m ahead.
fn target_in_view(rng: &mut Rng) -> Vector3<f64> {
    let depth = 1.25 + 0.75 * rng.uniform();
    Vector3::new(
        0.4 * depth * rng.uniform(),
        0.4 * depth * rng.uniform(),
        depth,
    )
}

fn random_state(model: &Model, rng: &mut Rng) -> (DVector<f64>, DVector<f64>) {
    let mut q = model.neutral();
    let mut offset = rng.vector(model.nv(), 0.4);
    for k in 0..3 {
        offset[k] *= 2.0;
    }
    let q0 = q.clone();
    integrate(model, &q0, &offset, 1.0, &mut q);
    (q, rng.vector(model.nv(), 0.8))
}

fn shifted(model: &Model, q: &DVector<f64>, dq: &DVector<f64>) -> DVector<f64> {
    let mut out = q.clone();
    integrate(model, q, dq, 1.0, &mut out);
    out
}

#[test]
fn error_rate_is_jacobian_times_velocity() {
    let model = common_models::humanoid();
    let mut rng = Rng(0x5eed_0001);
    for (name, feature) in features(&model) {
        let mut probe = Probe::new(&model, &feature);
        for state in 0..STATES {
            let (q, v) = random_state(&model, &mut rng);
            // The reference is held at the current value, where the SO(3) log is unbiased.
            let target = target_in_view(&mut rng);
            probe.hold(&q, &v, target);
            let space = probe.evaluate(&q, &v);
            let jv = &space.jacobian * &v;
            let order = space.order;
            let rate = space.error_rate.clone();
            if order != FeatureOrder::Acceleration {
                continue;
            }
            let plus = shifted(&model, &q, &(&v * FD_STEP));
            let minus = shifted(&model, &q, &(&v * -FD_STEP));
            let fd = (probe.error(&plus, &v) - probe.error(&minus, &v)) / (2.0 * FD_STEP);
            let scale = v.norm();
            assert!(
                (&jv - &fd).norm() <= RATE_TOLERANCE * scale,
                "{name}, state {state}: J v = {jv:?}, finite difference {fd:?}"
            );
            assert!(
                (&rate - &jv).norm() <= RATE_TOLERANCE * scale,
                "{name}, state {state}: error rate {rate:?} is not J v {jv:?}"
            );
        }
    }
}

#[test]
fn task_acceleration_is_jacobian_times_acceleration_plus_drift() {
    let model = common_models::humanoid();
    let mut rng = Rng(0x5eed_0002);
    let h = 1e-4;
    for (name, feature) in features(&model) {
        let mut probe = Probe::new(&model, &feature);
        for state in 0..STATES {
            let (q, v) = random_state(&model, &mut rng);
            let a = rng.vector(model.nv(), 2.0);
            let target = target_in_view(&mut rng);
            probe.hold(&q, &v, target);
            let space = probe.evaluate(&q, &v);
            let predicted = &space.jacobian * &a + &space.drift;
            let first_order = space.order == FeatureOrder::Rate;
            // q(t) = q ⊕ (v t + a t²/2) has velocity v and acceleration a at t = 0.
            let at = |t: f64| shifted(&model, &q, &(&v * t + &a * (0.5 * t * t)));
            let v_at = |t: f64| &v + &a * t;
            let fd = if first_order {
                (probe.error(&at(h), &v_at(h)) - probe.error(&at(-h), &v_at(-h))) / (2.0 * h)
            } else {
                (probe.error(&at(h), &v) - probe.error(&q, &v) * 2.0 + probe.error(&at(-h), &v))
                    / (h * h)
            };
            let scale = a.norm() + v.norm_squared();
            assert!(
                (&predicted - &fd).norm() <= ACCELERATION_TOLERANCE * scale,
                "{name}, state {state}: J a + drift = {predicted:?}, finite difference {fd:?}"
            );
        }
    }
}

#[test]
fn kinematic_closed_loop_drives_each_error_to_zero() {
    let model = common_models::humanoid();
    let mut rng = Rng(0x5eed_0003);
    let (kp, kv) = (100.0, 20.0);
    let dt = 1e-3;
    let duration = 1.5;
    for (name, feature) in features(&model) {
        let mut probe = Probe::new(&model, &feature);
        let (q_target, _) = random_state(&model, &mut rng);
        let zero = DVector::zeros(model.nv());
        probe.hold(&q_target, &zero, Vector3::new(0.0, 0.0, 1.2));
        let mut q = shifted(&model, &q_target, &rng.vector(model.nv(), 0.15));
        let mut v = rng.vector(model.nv(), 0.3);
        let start = probe.error(&q, &v).norm();
        assert!(start > 0.0, "{name}: the perturbation moved nothing");
        let mut q_next = q.clone();
        for _ in 0..(duration / dt) as usize {
            let space = probe.evaluate(&q, &v);
            let desired = if space.order == FeatureOrder::Rate {
                -kp * &space.error
            } else {
                -kp * &space.error - kv * &space.error_rate
            };
            let jacobian: DMatrix<f64> = space.jacobian.clone();
            let pinv = jacobian.pseudo_inverse(1e-9).expect("pseudo-inverse");
            let ddq = pinv * (desired - &space.drift);
            v += ddq * dt;
            integrate(&model, &q, &v, dt, &mut q_next);
            q.copy_from(&q_next);
        }
        let end = probe.error(&q, &v).norm();
        assert!(
            end <= DECAY_RATIO * start,
            "{name}: error {start:.3e} at the start, {end:.3e} after {duration} s"
        );
    }
}

/// Gaze with a moving target: the error rate and `J a + drift` include the target's velocity
/// and acceleration, against finite differences in time of the error along `q(t)` and `p(t)`.
#[test]
fn gaze_follows_a_moving_target_to_second_order() {
    let model = common_models::humanoid();
    let mut rng = Rng(0x5eed_0004);
    let h = 1e-4;
    let mut probe = Probe::new(&model, &gaze(&model));
    for state in 0..STATES {
        let (q, v) = random_state(&model, &mut rng);
        let a = rng.vector(model.nv(), 2.0);
        let target = target_in_view(&mut rng);
        probe.hold(&q, &v, target);
        for k in 0..3 {
            probe.base.d1[k] = 0.5 * rng.uniform();
            probe.base.d2[k] = 2.0 * rng.uniform();
        }
        let space = probe.evaluate(&q, &v);
        assert_eq!(
            space.singular_evaluations, 0,
            "state {state}: target in view"
        );
        // In view, the angle off the target is that of the image-plane error, `atan ‖e‖`.
        assert!(
            (space.angle - space.error.norm().atan()).abs() < 1e-12,
            "state {state}: angle {} rad, error {}",
            space.angle,
            space.error.norm()
        );
        let rate = space.error_rate.clone();
        let predicted = &space.jacobian * &a + &space.drift;
        let at = |t: f64| shifted(&model, &q, &(&v * t + &a * (0.5 * t * t)));
        let fd_rate = (probe.error_at(&at(h), &v, h) - probe.error_at(&at(-h), &v, -h)) / (2.0 * h);
        let fd_acceleration = (probe.error_at(&at(h), &v, h) - probe.error_at(&q, &v, 0.0) * 2.0
            + probe.error_at(&at(-h), &v, -h))
            / (h * h);
        let scale = v.norm() + 1.0;
        assert!(
            (&rate - &fd_rate).norm() <= RATE_TOLERANCE * scale * 10.0,
            "state {state}: error rate {rate:?}, finite difference {fd_rate:?}"
        );
        let scale = a.norm() + v.norm_squared() + 3.0;
        assert!(
            (&predicted - &fd_acceleration).norm() <= ACCELERATION_TOLERANCE * scale,
            "state {state}: J a + drift = {predicted:?}, finite difference {fd_acceleration:?}"
        );
    }
}

/// Outside the cone (beside or behind the camera) the error saturates at the cone's
/// magnitude, faded to zero at the back axis so that it is continuous across it, with no NaN, the evaluation is counted, and the rows are turning rates on the base whose
/// drift is consistent: `J a + drift` is the time derivative of the error rate.
#[test]
fn gaze_outside_its_cone_saturates_and_counts() {
    let model = common_models::humanoid();
    let mut rng = Rng(0x5eed_0005);
    let h = 1e-4;
    let mut probe = Probe::new(&model, &gaze(&model));
    let targets = [
        Vector3::new(0.3, -0.2, -1.0),
        Vector3::new(0.0, 0.0, -1.5),
        Vector3::new(-1.0, 0.1, 0.2),
    ];
    for (state, target) in targets.into_iter().enumerate() {
        let (q, v) = random_state(&model, &mut rng);
        let a = rng.vector(model.nv(), 2.0);
        probe.hold(&q, &v, target);
        let before = probe.space.singular_evaluations;
        let space = probe.evaluate(&q, &v);
        assert_eq!(
            space.singular_evaluations,
            before + 1,
            "state {state}: counted"
        );
        // The measure is the true angle off the target, up to 180°, not the saturated error's.
        let angle = target.x.hypot(target.y).atan2(target.z);
        // The cone's magnitude, fading to zero over the last GAZE_BACK_FADE before the back
        // axis, where the direction on the image plane is undefined.
        let expected =
            GAZE_MAX_ANGLE.tan() * ((std::f64::consts::PI - angle) / GAZE_BACK_FADE).min(1.0);
        let magnitude = space.error.norm();
        assert!(
            (magnitude - expected).abs() < 1e-12,
            "state {state}: saturated error {magnitude}, expected {expected}"
        );
        assert!(
            (space.angle - angle).abs() < 1e-12,
            "state {state}: angle {} rad, target at {angle} rad",
            space.angle
        );
        assert!(space.jacobian.iter().all(|x| x.is_finite()));
        assert!(space.drift.iter().all(|x| x.is_finite()));
        // Out of reach, the rows turn the head on the trunk: nothing on the free-flyer's
        // velocities, so the finite difference below checks the rate relative to the base.
        assert!(
            (0..6).all(|col| space.jacobian.column(col).iter().all(|x| *x == 0.0)),
            "state {state}: the rows move the base"
        );
        let predicted = &space.jacobian * &a + &space.drift;
        let at = |t: f64| shifted(&model, &q, &(&v * t + &a * (0.5 * t * t)));
        let v_at = |t: f64| &v + &a * t;
        let rate_plus = probe.evaluate(&at(h), &v_at(h)).error_rate.clone();
        let rate_minus = probe.evaluate(&at(-h), &v_at(-h)).error_rate.clone();
        let fd = (rate_plus - rate_minus) / (2.0 * h);
        let scale = a.norm() + v.norm_squared();
        assert!(
            (&predicted - &fd).norm() <= ACCELERATION_TOLERANCE * scale,
            "state {state}: J a + drift = {predicted:?}, finite difference {fd:?}"
        );
    }
    // Across the back axis the saturated error's direction flips; its magnitude has faded to
    // zero there, so the error is continuous: two targets 0.1° off the axis on either side
    // give errors `2 tan 60° · 0.1°/30°` = 0.0115 apart, where the full cone's magnitude would
    // flip by 2 tan 60° = 3.46.
    let (q, v) = random_state(&model, &mut rng);
    let side = (0.1_f64).to_radians().tan();
    let mut errors = Vec::new();
    for target in [
        Vector3::new(side, 0.0, -1.0),
        Vector3::new(-side, 0.0, -1.0),
    ] {
        probe.hold(&q, &v, target);
        errors.push(probe.evaluate(&q, &v).error.clone());
    }
    let bound = 2.0 * GAZE_MAX_ANGLE.tan() * (0.1_f64).to_radians() / GAZE_BACK_FADE;
    assert!(
        (&errors[0] - &errors[1]).norm() <= bound + 1e-12,
        "across the back axis: {:?} and {:?}",
        errors[0],
        errors[1]
    );
    // A target at the camera's origin: zero rows, counted, no NaN.
    let (q, v) = random_state(&model, &mut rng);
    probe.hold(&q, &v, Vector3::zeros());
    let before = probe.space.singular_evaluations;
    let space = probe.evaluate(&q, &v);
    assert_eq!(space.singular_evaluations, before + 1);
    assert!(space
        .error
        .iter()
        .chain(space.jacobian.iter())
        .all(|x| *x == 0.0));
}

/// Two frames at the same place: the distance kernel counts the evaluation and gives finite
/// rows.
#[test]
fn distance_between_coincident_frames_is_counted_not_nan() {
    let model = common_models::humanoid();
    let mut rng = Rng(0x5eed_0006);
    let feature = Feature::Distance {
        a: frame(&model, "r_hand"),
        b: frame(&model, "r_hand"),
    };
    let mut probe = Probe::new(&model, &feature);
    let (q, v) = random_state(&model, &mut rng);
    probe.hold(&q, &v, Vector3::zeros());
    let space = probe.evaluate(&q, &v);
    assert_eq!(space.singular_evaluations, 1);
    assert_eq!(space.error[0], 0.0);
    assert!(space
        .jacobian
        .iter()
        .chain(space.drift.iter())
        .chain(space.error_rate.iter())
        .all(|x| x.is_finite()));
}
