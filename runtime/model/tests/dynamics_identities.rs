//! Identities between the dynamics algorithms, and finite-difference checks of the Jacobians,
//! drifts and mass-matrix derivative, on seeded random states.

#![allow(non_snake_case)]

use sot_testkit as common_models;

use nalgebra::{DMatrix, DVector, Matrix6xX, Vector3};
use sot_model::dynamics::{self, Data, ReferenceFrame, StateSampler};
use sot_model::model::{BaseKind, Model};
use sot_model::spatial::{Force, Se3};

/// Tolerance of identities that hold to rounding.
const EXACT: f64 = 1e-9;
/// Tolerance of central finite differences with step `STEP`.
const FINITE_DIFFERENCE: f64 = 1e-6;
/// Step of central finite differences.
const STEP: f64 = 1e-6;
/// States per model.
const STATES: usize = 5;

fn models() -> Vec<(&'static str, Model)> {
    vec![
        ("humanoid30 free-flyer", common_models::humanoid()),
        (
            "humanoid30 fixed",
            common_models::load("models/humanoid30/humanoid30.urdf", BaseKind::Fixed),
        ),
        (
            "arm7",
            common_models::load("models/arm7/arm7.urdf", BaseKind::Fixed),
        ),
        (
            "planar2",
            common_models::load("models/planar2/planar2.urdf", BaseKind::Fixed),
        ),
        (
            "solo12 free-flyer",
            common_models::load(
                "runtime/model/tests/fixtures/pinocchio/robots/solo12/solo12.urdf",
                BaseKind::FreeFlyer,
            ),
        ),
    ]
}

fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

fn assert_close(what: &str, a: &[f64], b: &[f64], tolerance: f64) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    assert!(a.iter().all(|x| x.is_finite()), "{what}: non-finite result");
    let scale = max_abs(b).max(1.0);
    let err = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(
        err <= tolerance * scale,
        "{what}: error {err:e} > {tolerance:e} x {scale:e}"
    );
}

fn for_each_state(mut check: impl FnMut(&str, &Model, &mut Data, &mut StateSampler)) {
    for (name, model) in models() {
        let mut data = Data::new(&model);
        let mut sampler = StateSampler::new(7);
        for _ in 0..STATES {
            check(name, &model, &mut data, &mut sampler);
        }
    }
}

#[test]
fn rnea_inverts_aba() {
    for_each_state(|name, model, data, s| {
        let (q, v, tau) = (
            s.configuration(model),
            s.vector(model.nv(), 2.0),
            s.vector(model.nv(), 20.0),
        );
        let ddq = dynamics::aba(model, data, &q, &v, &tau).clone();
        let back = dynamics::rnea(model, data, &q, &v, &ddq).clone();
        assert_close(
            &format!("{name}: rnea(aba(tau)) = tau"),
            back.as_slice(),
            tau.as_slice(),
            EXACT,
        );
    });
}

#[test]
fn rnea_at_zero_acceleration_is_nle_and_at_rest_is_gravity() {
    for_each_state(|name, model, data, s| {
        let (q, v) = (s.configuration(model), s.vector(model.nv(), 2.0));
        let zero = DVector::zeros(model.nv());
        let r = dynamics::rnea(model, data, &q, &v, &zero).clone();
        let b = dynamics::nle(model, data, &q, &v).clone();
        assert_close(
            &format!("{name}: rnea(q, v, 0) = nle"),
            r.as_slice(),
            b.as_slice(),
            EXACT,
        );
        let r = dynamics::rnea(model, data, &q, &zero, &zero).clone();
        let g = dynamics::gravity(model, data, &q).clone();
        assert_close(
            &format!("{name}: rnea(q, 0, 0) = g"),
            r.as_slice(),
            g.as_slice(),
            EXACT,
        );
    });
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_and_consistent_with_rnea() {
    for_each_state(|name, model, data, s| {
        let (q, v, a) = (
            s.configuration(model),
            s.vector(model.nv(), 2.0),
            s.vector(model.nv(), 2.0),
        );
        let M = dynamics::crba(model, data, &q).clone();
        assert_close(
            &format!("{name}: M symmetric"),
            M.as_slice(),
            M.transpose().as_slice(),
            EXACT,
        );
        assert!(
            M.clone().cholesky().is_some(),
            "{name}: M is not positive definite"
        );
        let b = dynamics::nle(model, data, &q, &v).clone();
        let tau = dynamics::rnea(model, data, &q, &v, &a).clone();
        let Ma_b = &M * &a + b;
        assert_close(
            &format!("{name}: M a + b = rnea"),
            Ma_b.as_slice(),
            tau.as_slice(),
            EXACT,
        );
        dynamics::crba(model, data, &q);
        assert!(
            dynamics::mass_factor(model, data),
            "{name}: factorisation failed"
        );
        let mut x = &M * &a;
        dynamics::mass_solve(model, data, &mut x);
        assert_close(
            &format!("{name}: M^-1 M a = a"),
            x.as_slice(),
            a.as_slice(),
            EXACT,
        );
    });
}

/// Configurations `q ⊕ (±STEP e_k)`.
fn perturbed(model: &Model, q: &DVector<f64>, k: usize, sign: f64) -> DVector<f64> {
    let mut dv = DVector::zeros(model.nv());
    dv[k] = sign * STEP;
    let mut out = DVector::zeros(model.nq());
    dynamics::integrate(model, q, &dv, 1.0, &mut out);
    out
}

/// The rotation vector of `R_a R_b^T` (a small rotation, world axes).
fn rotation_delta(a: &Se3, b: &Se3) -> Vector3<f64> {
    sot_model::spatial::log3(&(a.rotation * b.rotation.transpose()))
}

#[test]
fn frame_jacobians_match_finite_differences_of_placements() {
    for_each_state(|name, model, data, s| {
        let q = s.configuration(model);
        let frame = sot_model::model::FrameId(model.frames().len() - 1);
        dynamics::compute_joint_jacobians(model, data, &q);
        let mut J = Matrix6xX::zeros(model.nv());
        dynamics::frame_jacobian(
            model,
            data,
            frame,
            ReferenceFrame::LocalWorldAligned,
            &mut J,
        );
        let mut J_local = Matrix6xX::zeros(model.nv());
        dynamics::frame_jacobian(model, data, frame, ReferenceFrame::Local, &mut J_local);
        let X = dynamics::frame_placement(model, data, frame);
        for k in 0..model.nv() {
            let mut plus = Data::new(model);
            dynamics::forward_kinematics_positions(model, &mut plus, &perturbed(model, &q, k, 1.0));
            let Xp = dynamics::frame_placement(model, &plus, frame);
            dynamics::forward_kinematics_positions(
                model,
                &mut plus,
                &perturbed(model, &q, k, -1.0),
            );
            let Xm = dynamics::frame_placement(model, &plus, frame);
            let lin = (Xp.translation - Xm.translation) / (2.0 * STEP);
            let ang = rotation_delta(&Xp, &Xm) / (2.0 * STEP);
            let fd = [lin.x, lin.y, lin.z, ang.x, ang.y, ang.z];
            let col: Vec<f64> = J.column(k).iter().copied().collect();
            assert_close(
                &format!("{name}: LWA Jacobian column {k}"),
                &col,
                &fd,
                FINITE_DIFFERENCE,
            );
            // LOCAL = rotate both parts by R_WF^T.
            let Rt = X.rotation.transpose();
            let (l, a) = (Rt * lin, Rt * ang);
            let col: Vec<f64> = J_local.column(k).iter().copied().collect();
            assert_close(
                &format!("{name}: LOCAL Jacobian column {k}"),
                &col,
                &[l.x, l.y, l.z, a.x, a.y, a.z],
                FINITE_DIFFERENCE,
            );
        }
    });
}

#[test]
fn com_jacobian_matches_finite_differences() {
    for_each_state(|name, model, data, s| {
        let q = s.configuration(model);
        let Jc = dynamics::com_jacobian(model, data, &q).clone();
        for k in 0..model.nv() {
            let cp = *dynamics::com(model, data, &perturbed(model, &q, k, 1.0));
            let cm = *dynamics::com(model, data, &perturbed(model, &q, k, -1.0));
            let fd = (cp - cm) / (2.0 * STEP);
            let col: Vec<f64> = Jc.column(k).iter().copied().collect();
            assert_close(
                &format!("{name}: CoM Jacobian column {k}"),
                &col,
                fd.as_slice(),
                FINITE_DIFFERENCE,
            );
        }
    });
}

#[test]
fn drifts_match_finite_differences_of_jacobian_times_velocity() {
    for_each_state(|name, model, data, s| {
        let (q, v) = (s.configuration(model), s.vector(model.nv(), 1.0));
        let frame = sot_model::model::FrameId(model.frames().len() - 1);
        let drift = dynamics::frame_drift(
            model,
            data,
            &q,
            &v,
            frame,
            ReferenceFrame::LocalWorldAligned,
        );
        let com_drift = dynamics::com_drift(model, data, &q, &v);
        let h_drift = dynamics::centroidal_drift(model, data, &q, &v);
        let mut J = Matrix6xX::zeros(model.nv());
        let mut at = |t: f64, data: &mut Data| {
            let mut qt = DVector::zeros(model.nq());
            dynamics::integrate(model, &q, &v, t, &mut qt);
            dynamics::compute_joint_jacobians(model, data, &qt);
            dynamics::frame_jacobian(
                model,
                data,
                frame,
                ReferenceFrame::LocalWorldAligned,
                &mut J,
            );
            let Jv = &J * &v;
            let vcom = *dynamics::com_velocity(model, data, &qt, &v);
            let h = dynamics::centroidal_momentum(model, data, &qt, &v);
            (Jv, vcom, h)
        };
        let (Jv_p, vc_p, h_p) = at(STEP, data);
        let (Jv_m, vc_m, h_m) = at(-STEP, data);
        let fd = (Jv_p - Jv_m) / (2.0 * STEP);
        assert_close(
            &format!("{name}: frame drift"),
            drift.to_vector().as_slice(),
            fd.as_slice(),
            FINITE_DIFFERENCE,
        );
        let fd = (vc_p - vc_m) / (2.0 * STEP);
        assert_close(
            &format!("{name}: CoM drift"),
            com_drift.as_slice(),
            fd.as_slice(),
            FINITE_DIFFERENCE,
        );
        let fd = (h_p - h_m) * (0.5 / STEP);
        assert_close(
            &format!("{name}: centroidal drift"),
            h_drift.to_vector().as_slice(),
            fd.to_vector().as_slice(),
            FINITE_DIFFERENCE,
        );
    });
}

#[test]
fn mass_matrix_derivative_balances_coriolis_power() {
    // Without gravity, d/dt (v^T M v / 2) = v^T (tau - b) = 0 at tau = 0, so
    // v^T M qdd + v^T Mdot v / 2 = 0 (the skew symmetry of Mdot - 2C along v).
    for_each_state(|name, model, _, s| {
        let mut model = model.clone();
        model.set_gravity(Vector3::zeros());
        let mut data = Data::new(&model);
        let (q, v) = (s.configuration(&model), s.vector(model.nv(), 1.0));
        let zero = DVector::zeros(model.nv());
        let M = dynamics::crba(&model, &mut data, &q).clone();
        let ddq = dynamics::aba(&model, &mut data, &q, &v, &zero).clone();
        let mut qt = DVector::zeros(model.nq());
        dynamics::integrate(&model, &q, &v, STEP, &mut qt);
        let Mp: DMatrix<f64> = dynamics::crba(&model, &mut data, &qt).clone();
        dynamics::integrate(&model, &q, &v, -STEP, &mut qt);
        let Mm: DMatrix<f64> = dynamics::crba(&model, &mut data, &qt).clone();
        let Mdot = (Mp - Mm) / (2.0 * STEP);
        let power = v.dot(&(&M * &ddq)) + 0.5 * v.dot(&(&Mdot * &v));
        let scale = v.dot(&(&M * &v)).max(1.0);
        assert!(
            power.abs() <= FINITE_DIFFERENCE * scale,
            "{name}: power {power:e}"
        );
    });
}

#[test]
fn energy_is_conserved_without_gravity_or_torque() {
    let mut model = common_models::load("models/arm7/arm7.urdf", BaseKind::Fixed);
    model.set_gravity(Vector3::zeros());
    let mut data = Data::new(&model);
    let mut s = StateSampler::new(3);
    let (mut q, mut v) = (s.configuration(&model), s.vector(model.nv(), 1.0));
    let zero = DVector::zeros(model.nv());
    let energy = |data: &mut Data, q: &DVector<f64>, v: &DVector<f64>| {
        0.5 * v.dot(&(dynamics::crba(&model, data, q) * v))
    };
    let e0 = energy(&mut data, &q, &v);
    // Classical RK4 on (q, v) with dt = 1 ms for 0.5 s.
    let dt = 1e-3;
    let mut tmp = DVector::zeros(model.nq());
    for _ in 0..500 {
        let k1v = dynamics::aba(&model, &mut data, &q, &v, &zero).clone();
        let k1q = v.clone();
        dynamics::integrate(&model, &q, &k1q, dt / 2.0, &mut tmp);
        let v2 = &v + &k1v * (dt / 2.0);
        let k2v = dynamics::aba(&model, &mut data, &tmp, &v2, &zero).clone();
        dynamics::integrate(&model, &q, &v2, dt / 2.0, &mut tmp);
        let v3 = &v + &k2v * (dt / 2.0);
        let k3v = dynamics::aba(&model, &mut data, &tmp, &v3, &zero).clone();
        dynamics::integrate(&model, &q, &v3, dt, &mut tmp);
        let v4 = &v + &k3v * dt;
        let k4v = dynamics::aba(&model, &mut data, &tmp, &v4, &zero).clone();
        let dq = (&k1q + &v2 * 2.0 + &v3 * 2.0 + &v4) / 6.0;
        dynamics::integrate(&model, &q, &dq, dt, &mut tmp);
        q.copy_from(&tmp);
        v += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (dt / 6.0);
    }
    let e1 = energy(&mut data, &q, &v);
    assert!(
        (e1 - e0).abs() <= 1e-8 * e0,
        "energy drifted from {e0} to {e1}"
    );
}

#[test]
fn centroidal_momentum_is_the_sum_of_body_momenta() {
    for_each_state(|name, model, data, s| {
        let (q, v) = (s.configuration(model), s.vector(model.nv(), 1.0));
        let zero = DVector::zeros(model.nv());
        let Ag = dynamics::centroidal_map(model, data, &q).clone();
        let c = data.com;
        let h = dynamics::centroidal_momentum(model, data, &q, &v);
        dynamics::forward_kinematics(model, data, &q, &v, &zero);
        let mut sum = Force::zero();
        for (i, joint) in model.joints().iter().enumerate().skip(1) {
            sum += joint
                .inertia
                .spatial_in(&data.oMi[i])
                .mul_motion(&data.ov[i]);
        }
        let sum = Force::new(sum.linear, sum.angular_at(&c));
        assert_close(
            &format!("{name}: h = sum of body momenta"),
            h.to_vector().as_slice(),
            sum.to_vector().as_slice(),
            EXACT,
        );
        let Agv = &Ag * &v;
        assert_close(
            &format!("{name}: A_g v = h"),
            Agv.as_slice(),
            h.to_vector().as_slice(),
            EXACT,
        );
        let Jc = dynamics::com_jacobian(model, data, &q).clone();
        let vcom = *dynamics::com_velocity(model, data, &q, &v);
        assert_close(
            &format!("{name}: J_com v = vcom"),
            (&Jc * &v).as_slice(),
            vcom.as_slice(),
            EXACT,
        );
    });
}

#[test]
fn integrate_and_difference_are_inverse() {
    for_each_state(|name, model, _, s| {
        let (q, v) = (s.configuration(model), s.vector(model.nv(), 1.0));
        let mut q1 = DVector::zeros(model.nq());
        dynamics::integrate(model, &q, &v, 1.0, &mut q1);
        let mut back = DVector::zeros(model.nv());
        dynamics::difference(model, &q, &q1, &mut back);
        assert_close(
            &format!("{name}: (q ⊕ v) ⊖ q = v"),
            back.as_slice(),
            v.as_slice(),
            EXACT,
        );
    });
}

#[test]
fn centre_of_pressure_of_a_static_robot_is_below_its_centre_of_mass() {
    let model = common_models::humanoid();
    let mut data = Data::new(&model);
    let q = model.neutral();
    let c = *dynamics::com(&model, &mut data, &q);
    // The ground holds the robot up: f = m g at the CoM, moment c x f about the world origin.
    let f = Vector3::new(0.0, 0.0, model.total_mass() * 9.81);
    let wrench = Force::new(f, c.cross(&f));
    let cop =
        dynamics::center_of_pressure(&[dynamics::ContactWrench { wrench }], 0.0).expect("a CoP");
    assert!((cop.x - c.x).abs() < EXACT && (cop.y - c.y).abs() < EXACT && cop.z == 0.0);
    let up = Force::new(-f, Vector3::zeros());
    assert!(dynamics::center_of_pressure(&[dynamics::ContactWrench { wrench: up }], 0.0).is_none());
}

#[test]
fn zmp_of_a_static_robot_is_below_its_centre_of_mass_and_moves_against_acceleration() {
    let model = common_models::humanoid();
    let mut data = Data::new(&model);
    let mut s = StateSampler::new(9);
    let q = s.configuration(&model);
    let zero = DVector::zeros(model.nv());
    let c = *dynamics::com(&model, &mut data, &q);
    let p = dynamics::zmp(&model, &mut data, &q, &zero, &zero, 0.0).expect("a ZMP");
    assert!((p.x - c.x).abs() < EXACT && (p.y - c.y).abs() < EXACT);
    // Accelerating the whole robot forward along world x at 1 m/s^2 (base frame axes rotated):
    // the ZMP moves back by z_com * 1 / 9.81 (the cart-table model, Kajita et al. 2003).
    let mut a = DVector::zeros(model.nv());
    let R = dynamics::frame_placement(&model, &data, model.frame_id("base_link").unwrap()).rotation;
    let a_local = R.transpose() * Vector3::new(1.0, 0.0, 0.0);
    a.rows_mut(0, 3).copy_from(&a_local);
    let p = dynamics::zmp(&model, &mut data, &q, &zero, &a, 0.0).expect("a ZMP");
    assert!((p.x - (c.x - c.z / 9.81)).abs() < EXACT && (p.y - c.y).abs() < EXACT);
    let fixed = common_models::load("models/arm7/arm7.urdf", BaseKind::Fixed);
    let mut fixed_data = Data::new(&fixed);
    let z = DVector::zeros(fixed.nv());
    assert!(dynamics::zmp(&fixed, &mut fixed_data, &fixed.neutral(), &z, &z, 0.0).is_none());
}

#[test]
fn joint_jacobians_equal_the_jacobians_of_joint_frames() {
    for_each_state(|name, model, data, s| {
        let q = s.configuration(model);
        dynamics::compute_joint_jacobians(model, data, &q);
        let (mut a, mut b) = (Matrix6xX::zeros(model.nv()), Matrix6xX::zeros(model.nv()));
        for (i, joint) in model.joints().iter().enumerate().skip(1) {
            let frame = model
                .frame_id(&joint.name)
                .expect("every joint has a frame");
            for reference in [
                ReferenceFrame::Local,
                ReferenceFrame::World,
                ReferenceFrame::LocalWorldAligned,
            ] {
                dynamics::joint_jacobian(
                    model,
                    data,
                    sot_model::model::JointId(i),
                    reference,
                    &mut a,
                );
                dynamics::frame_jacobian(model, data, frame, reference, &mut b);
                if model.frame(frame).joint.0 == i {
                    assert_close(
                        &format!("{name}: joint {}", joint.name),
                        a.as_slice(),
                        b.as_slice(),
                        EXACT,
                    );
                }
            }
        }
    });
}

#[test]
fn external_wrenches_act_as_jacobian_transpose_torques() {
    for_each_state(|name, model, data, s| {
        let (q, v, tau) = (
            s.configuration(model),
            s.vector(model.nv(), 1.0),
            s.vector(model.nv(), 5.0),
        );
        // A wrench on the last frame's body, given in LOCAL_WORLD_ALIGNED at the frame origin.
        let frame = sot_model::model::FrameId(model.frames().len() - 1);
        let joint = model.frame(frame).joint.0;
        let w = Force::new(Vector3::new(3.0, -2.0, 5.0), Vector3::new(0.4, 0.1, -0.3));
        dynamics::compute_joint_jacobians(model, data, &q);
        let mut J = Matrix6xX::zeros(model.nv());
        dynamics::frame_jacobian(
            model,
            data,
            frame,
            ReferenceFrame::LocalWorldAligned,
            &mut J,
        );
        let p = dynamics::frame_placement(model, data, frame).translation;
        let jt_w = J.transpose() * w.to_vector();
        // The same wrench at the world origin: n_O = n_p + p x f.
        let mut f_ext = vec![Force::zero(); model.njoints()];
        f_ext[joint] = Force::new(w.linear, w.angular + p.cross(&w.linear));
        let with = dynamics::aba_with_forces(model, data, &q, &v, &tau, &f_ext).clone();
        let plain = dynamics::aba(model, data, &q, &v, &(&tau + &jt_w)).clone();
        assert_close(
            &format!("{name}: aba with f_ext"),
            with.as_slice(),
            plain.as_slice(),
            EXACT,
        );
        let with = dynamics::rnea_with_forces(model, data, &q, &v, &plain, &f_ext).clone();
        assert_close(
            &format!("{name}: rnea with f_ext"),
            with.as_slice(),
            tau.as_slice(),
            EXACT,
        );
    });
}

#[test]
fn a_singular_mass_matrix_is_counted_not_panicked() {
    let model = common_models::load("models/arm7/arm7.urdf", BaseKind::Fixed);
    let mut data = Data::new(&model);
    dynamics::crba(&model, &mut data, &model.neutral());
    data.M.fill(0.0);
    assert!(!dynamics::mass_factor(&model, &mut data));
    assert_eq!(data.singular_count, 1);
    let mut x = DVector::from_element(model.nv(), 1.0);
    dynamics::mass_solve(&model, &data, &mut x);
}
