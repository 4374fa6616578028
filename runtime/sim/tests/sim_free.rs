//! Simulator validation without contact: the free-fall parabola, a double pendulum against its
//! closed-form equations of motion, and energy conservation to integrator accuracy.

use crate::sim_support;

use nalgebra::{DVector, Matrix2, Vector2};
use sim_support::test_model;
use sot_model::model::BaseKind;
use sot_sim::{SimOptions, Simulator};

const G: f64 = 9.81;

/// Options without ground, with step `dt`.
fn free_options(dt: f64) -> SimOptions {
    SimOptions {
        dt,
        period: dt,
        ground: None,
        ..SimOptions::default()
    }
}

/// The semi-implicit Euler step gives `z_n = z0 + v0 t − g t²/2 − g h t/2` exactly, and `v` exactly
/// `v0 − g t`: the parabola up to the integrator's known first-order offset.
#[test]
fn free_fall_follows_the_parabola() {
    const EXACT: f64 = 1e-9;
    for dt in [1e-3, 2.5e-4] {
        let mut sim =
            Simulator::new(test_model("box", BaseKind::FreeFlyer), free_options(dt)).unwrap();
        let mut q = sim.q().clone();
        q[2] = 10.0;
        let v = DVector::from_column_slice(&[1.5, -0.5, 2.0, 0.0, 0.0, 0.0]);
        sim.set_state(&q, &v).unwrap();
        let steps = (1.0 / dt).round() as usize;
        for n in 1..=steps {
            sim.step();
            let t = n as f64 * dt;
            let (q, v) = (sim.q(), sim.v());
            let parabola = 10.0 + 2.0 * t - 0.5 * G * t * t;
            assert!(
                (q[0] - 1.5 * t).abs() < EXACT && (q[1] + 0.5 * t).abs() < EXACT,
                "{t} {q:?} {v:?}"
            );
            assert!(
                (q[2] - (parabola - 0.5 * G * dt * t)).abs() < EXACT,
                "z at {t}"
            );
            assert!((v[2] - (2.0 - G * t)).abs() < EXACT, "vz at {t}");
            assert!((q[6] - 1.0).abs() < EXACT, "the box does not rotate");
        }
        assert!((sim.time() - 1.0).abs() < 1e-9);
    }
}

/// Closed-form dynamics of the test double pendulum: two uniform rods of mass 1 kg and length
/// 1 m, angles from the downward vertical (Spong, Hutchinson and Vidyasagar 2006, Sec. 7.4).
struct Pendulum;

impl Pendulum {
    const M: f64 = 1.0;
    const L: f64 = 1.0;
    const LC: f64 = 0.5;
    const I: f64 = 1.0 / 12.0;

    fn mass_matrix(q: Vector2<f64>) -> Matrix2<f64> {
        let (m, l, lc, i) = (Self::M, Self::L, Self::LC, Self::I);
        let c2 = q[1].cos();
        let m11 = 2.0 * i + m * lc * lc + m * (l * l + lc * lc + 2.0 * l * lc * c2);
        let m12 = i + m * (lc * lc + l * lc * c2);
        let m22 = i + m * lc * lc;
        Matrix2::new(m11, m12, m12, m22)
    }

    fn potential(q: Vector2<f64>) -> f64 {
        let (m, l, lc) = (Self::M, Self::L, Self::LC);
        -m * G * lc * q[0].cos() - m * G * (l * q[0].cos() + lc * (q[0] + q[1]).cos())
    }

    fn energy(q: Vector2<f64>, v: Vector2<f64>) -> f64 {
        0.5 * v.dot(&(Self::mass_matrix(q) * v)) + Self::potential(q)
    }

    fn acceleration(q: Vector2<f64>, v: Vector2<f64>) -> Vector2<f64> {
        let (m, l, lc) = (Self::M, Self::L, Self::LC);
        let h = -m * l * lc * q[1].sin();
        let coriolis = Vector2::new(h * (2.0 * v[0] * v[1] + v[1] * v[1]), -h * v[0] * v[0]);
        let s12 = (q[0] + q[1]).sin();
        let gravity = Vector2::new(
            (m * lc + m * l) * G * q[0].sin() + m * lc * G * s12,
            m * lc * G * s12,
        );
        Self::mass_matrix(q).try_inverse().unwrap() * -(coriolis + gravity)
    }

    /// The reference trajectory: classical RK4 with a 10 µs step.
    fn reference(q: Vector2<f64>, v: Vector2<f64>, duration: f64) -> (Vector2<f64>, Vector2<f64>) {
        let h = 1e-5;
        let (mut q, mut v) = (q, v);
        for _ in 0..(duration / h).round() as usize {
            let k1 = (v, Self::acceleration(q, v));
            let k2 = (
                v + k1.1 * h / 2.0,
                Self::acceleration(q + k1.0 * h / 2.0, v + k1.1 * h / 2.0),
            );
            let k3 = (
                v + k2.1 * h / 2.0,
                Self::acceleration(q + k2.0 * h / 2.0, v + k2.1 * h / 2.0),
            );
            let k4 = (v + k3.1 * h, Self::acceleration(q + k3.0 * h, v + k3.1 * h));
            q += (k1.0 + k2.0 * 2.0 + k3.0 * 2.0 + k4.0) * h / 6.0;
            v += (k1.1 + k2.1 * 2.0 + k3.1 * 2.0 + k4.1) * h / 6.0;
        }
        (q, v)
    }
}

fn simulate_pendulum(
    q0: Vector2<f64>,
    v0: Vector2<f64>,
    dt: f64,
    duration: f64,
) -> Vec<(Vector2<f64>, Vector2<f64>)> {
    let mut sim = Simulator::new(
        test_model("double_pendulum", BaseKind::Fixed),
        free_options(dt),
    )
    .unwrap();
    sim.set_state(
        &DVector::from_column_slice(q0.as_slice()),
        &DVector::from_column_slice(v0.as_slice()),
    )
    .unwrap();
    let mut states = vec![(q0, v0)];
    for _ in 0..(duration / dt).round() as usize {
        sim.step();
        states.push((
            Vector2::new(sim.q()[0], sim.q()[1]),
            Vector2::new(sim.v()[0], sim.v()[1]),
        ));
    }
    states
}

#[test]
fn double_pendulum_matches_the_closed_form_over_one_second() {
    // Semi-implicit Euler is first order: the error at 1 s scales with the step.
    const TOLERANCE_1MS: f64 = 1e-2;
    const TOLERANCE_100US: f64 = 1e-3;
    let (q0, v0) = (Vector2::new(1.0, -0.5), Vector2::new(0.0, 1.0));
    let (q_ref, v_ref) = Pendulum::reference(q0, v0, 1.0);
    let mut errors = Vec::new();
    for (dt, tolerance) in [(1e-3, TOLERANCE_1MS), (1e-4, TOLERANCE_100US)] {
        let (q, v) = *simulate_pendulum(q0, v0, dt, 1.0).last().unwrap();
        let error = (q - q_ref).amax();
        let v_error = (v - v_ref).amax();
        println!("dt {dt}: |q - q_ref| = {error:e} rad, |v - v_ref| = {v_error:e} rad/s");
        assert!(error < tolerance, "dt {dt}: position error {error}");
        assert!(
            v_error < 5.0 * tolerance,
            "dt {dt}: velocity error {v_error}"
        );
        errors.push(error);
    }
    let order = (errors[0] / errors[1]).log10();
    assert!(
        (0.8..1.3).contains(&order),
        "convergence order {order}, expected 1"
    );
}

#[test]
fn energy_is_conserved_to_integrator_accuracy() {
    let (q0, v0) = (Vector2::new(1.5, 0.5), Vector2::new(0.0, 0.0));
    let e0 = Pendulum::energy(q0, v0);
    let mut drifts = Vec::new();
    let mut scale: f64 = 0.0;
    for dt in [1e-3, 5e-4] {
        let states = simulate_pendulum(q0, v0, dt, 2.0);
        let drift = states
            .iter()
            .map(|(q, v)| (Pendulum::energy(*q, *v) - e0).abs())
            .fold(0.0, f64::max);
        // The energy exchanged between kinetic and potential: the scale of the motion.
        scale = states
            .iter()
            .map(|(q, v)| 0.5 * v.dot(&(Pendulum::mass_matrix(*q) * v)))
            .fold(scale, f64::max);
        println!("dt {dt}: max |E - E0| = {drift:e} J, kinetic energy up to {scale} J");
        drifts.push(drift);
    }
    // Symplectic Euler keeps the energy error bounded and proportional to the step.
    const RELATIVE_DRIFT_1MS: f64 = 2e-2;
    assert!(drifts[0] < RELATIVE_DRIFT_1MS * scale, "{drifts:?}");
    let ratio = drifts[0] / drifts[1];
    assert!(
        (1.6..2.5).contains(&ratio),
        "halving the step divides the error by {ratio}"
    );
}
