//! The rows of feature limits and contact-force tasks against independent computations: a
//! feature limit's Taylor row, held at its bound for one period, lands the feature on the
//! bound; a contact-force kernel's wrench, mapped through the contact Jacobian, is the
//! controller's generalised contact force; unsupported limit features are refused by name.
#![allow(non_snake_case)]

use sot_testkit as common_models;

use nalgebra::{DMatrix, DVector, Matrix6xX, Vector3, Vector6};
use sot_control::controller::contacts::ContactBlock;
use sot_control::controller::limits::LimitBlock;
use sot_control::controller::{ControllerError, RowLabel, RowOwner};
use sot_control::tasks::{KinematicsNeed, TaskKernel, TaskSpace};
use sot_hqp::{LevelCapacity, Problem};
use sot_model::dynamics::{
    com, forward_kinematics, forward_kinematics_positions, frame_jacobian, frame_placement,
    integrate, Data, ReferenceFrame,
};
use sot_model::model::Model;
use sot_schedule::contact::Contact;
use sot_schedule::limit::Limit;

/// Control period of the Taylor check (s).
const PERIOD: f64 = 0.005;
/// Largest distance of the feature after one period at its row's bound to the bound (m): the
/// expansion's third-order remainder at velocities of 0.2 per entry, well below what a missing
/// drift (`½ δt² J̇ q̇`, 2e-7 m and more at these states) would leave.
const TAYLOR_TOLERANCE: f64 = 1e-7;
/// Largest difference between the kernel's wrench through `J_cᵀ` and the force map (N, N m).
const WRENCH_TOLERANCE: f64 = 1e-9;

/// SplitMix64: a seeded uniform generator in [-1, 1).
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

fn frame(model: &Model, name: &str) -> String {
    format!(
        r#"{{"name": "{name}", "index": {}}}"#,
        model.frame_id(name).expect("frame").0
    )
}

fn limit(text: &str) -> Limit {
    serde_json::from_str(text).expect("limit JSON")
}

fn contact(model: &Model, shape: &str) -> Contact {
    serde_json::from_str(&format!(
        r#"{{"name": "foot", "frame": {}, "shape": {shape}, "friction": 0.8,
            "normal_force": {{"min": 5.0, "max": 800.0}}, "points": 4}}"#,
        frame(model, "l_sole")
    ))
    .expect("contact JSON")
}

/// The feature value the limit bounds, computed without the kernels.
fn measured(model: &Model, q: &DVector<f64>, which: &str) -> f64 {
    let mut data = Data::new(model);
    let place = |data: &Data, name: &str| {
        frame_placement(model, data, model.frame_id(name).unwrap()).translation
    };
    match which {
        "com" => com(model, &mut data, q).z,
        "hand height" => {
            forward_kinematics_positions(model, &mut data, q);
            place(&data, "r_hand").z
        }
        "knee" => q[model.joints()[model.joint_id("l_knee").unwrap().0].idx_q],
        _ => {
            forward_kinematics_positions(model, &mut data, q);
            (place(&data, "l_hand") - place(&data, "r_hand")).norm()
        }
    }
}

#[test]
fn a_feature_limit_row_at_its_bound_lands_the_feature_on_the_bound_after_one_period() {
    let model = common_models::humanoid();
    let nv = model.nv();
    let mut rng = Rng(0x5eed_0101);
    let knee = format!(
        r#"{{"kind": "posture", "joints": [{{"name": "l_knee", "index": {}}}]}}"#,
        model.joint_id("l_knee").unwrap().0
    );
    let hand = format!(
        r#"{{"kind": "position", "frame": {}, "axes": ["z"]}}"#,
        frame(&model, "r_hand")
    );
    for (which, component, feature) in [
        ("com", "z", r#"{"kind": "com", "axes": ["z"]}"#.to_string()),
        ("hand height", "z", hand),
        ("knee", "l_knee", knee),
        (
            "distance",
            "distance",
            format!(
                r#"{{"kind": "distance", "a": {}, "b": {}}}"#,
                frame(&model, "l_hand"),
                frame(&model, "r_hand")
            ),
        ),
    ] {
        for state in 0..4 {
            let mut q = model.neutral();
            let q0 = q.clone();
            integrate(&model, &q0, &rng.vector(nv, 0.3), 1.0, &mut q);
            let v = rng.vector(nv, 0.2);
            let x0 = measured(&model, &q, which);
            // The bound sits 0.1 mm short of where the feature goes without acceleration, from
            // a central difference of the measured feature along v.
            let h = 1e-6;
            let along = |t: f64| {
                let mut out = q.clone();
                integrate(&model, &q, &(&v * t), 1.0, &mut out);
                measured(&model, &out, which)
            };
            let x_dot = (along(h) - along(-h)) / (2.0 * h);
            let bound = x0 + PERIOD * x_dot - 1e-4;
            let spec = limit(&format!(
                r#"{{"name": "bound", "kind": {{"kind": "feature", "feature": {feature},
                    "lower": [{bound:?}], "upper": [null]}}}}"#
            ));
            let mut block = LimitBlock::new(&model, &spec, &[], 0).expect("limit lowers");
            let mut data = Data::new(&model);
            forward_kinematics(&model, &mut data, &q, &v, &DVector::zeros(nv));
            let mut scratch = Matrix6xX::zeros(nv);
            for pass in [KinematicsNeed::Frames, KinematicsNeed::OwnPasses] {
                block.evaluate(&model, &mut data, (&q, &v), pass, &mut scratch);
            }
            let mut problem = Problem::new(
                nv,
                &[LevelCapacity {
                    equalities: 0,
                    inequalities: 1,
                }],
            );
            let mut labels = vec![RowLabel::UNUSED; 1];
            let owner = RowOwner::Limit { level: 0, slot: 0 };
            let rows = block.write_rows(
                &mut problem.levels[0],
                &mut labels,
                owner,
                (&q, &v, PERIOD),
                (
                    &DMatrix::zeros(nv, nv),
                    &DVector::zeros(nv),
                    &DMatrix::zeros(nv, 0),
                ),
                None,
                0,
            );
            assert_eq!(rows, 1);
            assert_eq!(labels[0], RowLabel::new(owner, 0));
            assert_eq!(block.joints, [component]);
            let ineq = &problem.levels[0].inequalities;
            let c = DVector::from_row_slice(ineq.c.row(0));
            // The smallest q̈ on the bound: c q̈ = lower.
            let ddq = &c * (ineq.lower[0] / c.norm_squared());
            let mut q1 = q.clone();
            integrate(
                &model,
                &q,
                &(&v * PERIOD + &ddq * (0.5 * PERIOD * PERIOD)),
                1.0,
                &mut q1,
            );
            let x1 = measured(&model, &q1, which);
            assert!(
                (x1 - bound).abs() <= TAYLOR_TOLERANCE,
                "{which}, state {state}: from {x0} to {x1} in one period, bound {bound}"
            );
        }
    }
}

#[test]
fn a_contact_force_kernel_gives_the_wrench_the_force_map_applies() {
    let model = common_models::humanoid();
    let nv = model.nv();
    let mut rng = Rng(0x5eed_0102);
    for (shape, dim) in [
        (r#"{"kind": "plane", "size": [0.23, 0.13]}"#, 6),
        (r#"{"kind": "point"}"#, 3),
    ] {
        let spec = contact(&model, shape);
        let mut block = ContactBlock::new(&spec, nv, nv, 0.01);
        let nf = block.force_dim();
        let mut q = model.neutral();
        let q0 = q.clone();
        integrate(&model, &q0, &rng.vector(nv, 0.3), 1.0, &mut q);
        let mut data = Data::new(&model);
        forward_kinematics(
            &model,
            &mut data,
            &q,
            &DVector::zeros(nv),
            &DVector::zeros(nv),
        );
        let mut force_map = DMatrix::zeros(nv, nf);
        block.update(&model, &data, &mut force_map);
        let kernel = TaskKernel::contact_force(&block.points, block.plane, 0, nf);
        assert_eq!(kernel.dim(), dim);
        let mut space: TaskSpace = kernel.new_space(nv);
        let sample = sot_schedule::eval::ReferenceSample::new(dim);
        let mut scratch = Matrix6xX::zeros(nv);
        kernel.evaluate(
            &model,
            &mut data,
            &q,
            &DVector::zeros(nv),
            &sample,
            &mut scratch,
            &mut space,
        );
        assert!(space.jacobian.iter().all(|x| *x == 0.0));
        let f = rng.vector(nf, 100.0);
        kernel.record_solution(f.as_slice(), &vec![0.0; dim], &mut space);
        // The wrench at the frame origin in F, rotated to W, through J_cᵀ (local-world-aligned).
        let R = frame_placement(&model, &data, block.frame).rotation;
        let mut w = Vector6::zeros();
        w.fixed_rows_mut::<3>(0)
            .copy_from(&(R * Vector3::new(space.error[0], space.error[1], space.error[2])));
        if dim == 6 {
            w.fixed_rows_mut::<3>(3)
                .copy_from(&(R * Vector3::new(space.error[3], space.error[4], space.error[5])));
        }
        let mut J = Matrix6xX::zeros(nv);
        frame_jacobian(
            &model,
            &data,
            block.frame,
            ReferenceFrame::LocalWorldAligned,
            &mut J,
        );
        let from_kernel = J.transpose() * w;
        let from_map = &force_map * &f;
        let difference = (&from_kernel - &from_map).norm();
        assert!(
            difference <= WRENCH_TOLERANCE * f.norm(),
            "{shape}: J_cᵀ W f differs from G f by {difference}"
        );
    }
}

#[test]
fn limits_on_orientations_and_gazes_are_refused_by_name() {
    let model = common_models::humanoid();
    for (name, feature) in [
        (
            "tilt",
            format!(
                r#"{{"kind": "orientation", "frame": {}, "axes": ["rx"]}}"#,
                frame(&model, "base_link")
            ),
        ),
        (
            "view",
            format!(
                r#"{{"kind": "gaze", "frame": {}, "axis": [1.0, 0.0, 0.0]}}"#,
                frame(&model, "gaze")
            ),
        ),
    ] {
        let dim = if name == "tilt" { 1 } else { 3 };
        let bounds = vec!["1.0"; dim].join(", ");
        let spec = limit(&format!(
            r#"{{"name": "{name}", "kind": {{"kind": "feature", "feature": {feature},
                "lower": [{bounds}], "upper": [null]}}}}"#
        ));
        match LimitBlock::new(&model, &spec, &[], 0) {
            Err(ControllerError::UnsupportedLimit { limit, kind }) => {
                assert_eq!(limit, name);
                assert!(kind.ends_with("feature"), "{kind}");
            }
            other => panic!("`{name}` is refused, got {other:?}"),
        }
    }
}
