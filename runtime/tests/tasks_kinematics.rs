//! Kinematic consistency of every task kernel on the free-flyer humanoid: the error's rate, the
//! task acceleration `J a + J̇ v`, and a kinematic closed loop against finite differences.

mod common_models;

use nalgebra::{DMatrix, DVector, Matrix6xX};
use sot_runtime::dynamics::{forward_kinematics, integrate, Data};
use sot_runtime::model::Model;
use sot_runtime::schedule::robot::{FrameRef, JointRef};
use sot_runtime::schedule::task::{Axis, Feature};
use sot_runtime::tasks::{TaskKernel, TaskSpace};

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
    ]
}

/// A kernel with its buffers.
struct Probe<'m> {
    model: &'m Model,
    data: Data,
    kernel: TaskKernel,
    jacobian6: Matrix6xX<f64>,
    space: TaskSpace,
    reference: Vec<f64>,
    zero_rate: Vec<f64>,
}

impl<'m> Probe<'m> {
    fn new(model: &'m Model, feature: &Feature) -> Probe<'m> {
        let kernel = TaskKernel::new(model, feature).expect("kernel");
        let dim = kernel.dim();
        Probe {
            model,
            data: Data::new(model),
            kernel,
            jacobian6: Matrix6xX::zeros(model.nv),
            space: TaskSpace::new(dim, model.nv),
            reference: vec![0.0; dim],
            zero_rate: vec![0.0; dim],
        }
    }

    /// Holds the reference at the feature's value at `(q, v)`.
    fn hold(&mut self, q: &DVector<f64>, v: &DVector<f64>) {
        let mut out = vec![0.0; self.kernel.dim()];
        self.kernel
            .value(self.model, &mut self.data, q, v, &mut out);
        self.reference = out;
    }

    /// Evaluates the kernel at `(q, v)` as the controller does.
    fn evaluate(&mut self, q: &DVector<f64>, v: &DVector<f64>) -> &TaskSpace {
        let zero = DVector::zeros(self.model.nv);
        forward_kinematics(self.model, &mut self.data, q, v, &zero);
        self.kernel.evaluate(
            self.model,
            &mut self.data,
            q,
            v,
            &self.reference,
            &self.zero_rate,
            &mut self.jacobian6,
            &mut self.space,
        );
        &self.space
    }

    /// The error at `(q, v)`.
    fn error(&mut self, q: &DVector<f64>, v: &DVector<f64>) -> DVector<f64> {
        self.evaluate(q, v).error.clone()
    }
}

fn random_state(model: &Model, rng: &mut Rng) -> (DVector<f64>, DVector<f64>) {
    let mut q = model.neutral();
    let mut offset = rng.vector(model.nv, 0.4);
    for k in 0..3 {
        offset[k] *= 2.0;
    }
    let q0 = q.clone();
    integrate(model, &q0, &offset, 1.0, &mut q);
    (q, rng.vector(model.nv, 0.8))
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
            probe.hold(&q, &v);
            let space = probe.evaluate(&q, &v);
            let jv = &space.jacobian * &v;
            let first_order = space.first_order;
            let rate = space.error_rate.clone();
            if first_order {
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
            let a = rng.vector(model.nv, 2.0);
            probe.hold(&q, &v);
            let space = probe.evaluate(&q, &v);
            let predicted = &space.jacobian * &a + &space.drift;
            let first_order = space.first_order;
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
        let zero = DVector::zeros(model.nv);
        probe.hold(&q_target, &zero);
        let mut q = shifted(&model, &q_target, &rng.vector(model.nv, 0.15));
        let mut v = rng.vector(model.nv, 0.3);
        let start = probe.error(&q, &v).norm();
        assert!(start > 0.0, "{name}: the perturbation moved nothing");
        let mut q_next = q.clone();
        for _ in 0..(duration / dt) as usize {
            let space = probe.evaluate(&q, &v);
            let desired = if space.first_order {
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
