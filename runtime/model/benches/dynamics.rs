//! Divan benchmarks of the dynamics algorithms on the humanoid with a free-flyer base, on seeded
//! random states (the states that `benches/pinocchio/compare.py` also gives Pinocchio).

#![allow(non_snake_case)]

use divan::{black_box, Bencher};
use nalgebra::{DVector, Matrix6xX};
use sot_model::dynamics::{self, Data, ReferenceFrame, StateSampler};
use sot_model::model::{BaseKind, FrameId, Model};

/// Distinct random states cycled through, so that branch predictors cannot learn one state.
const STATES: usize = 16;

struct Fixture {
    model: Model,
    data: Data,
    q: Vec<DVector<f64>>,
    v: Vec<DVector<f64>>,
    a: Vec<DVector<f64>>,
    tau: Vec<DVector<f64>>,
    frame: FrameId,
    J: Matrix6xX<f64>,
    k: usize,
}

impl Fixture {
    fn new() -> Self {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../models/humanoid30/humanoid30.urdf"
        );
        let (model, _) =
            Model::from_urdf_file(path, BaseKind::FreeFlyer).expect("the humanoid loads");
        let mut s = StateSampler::new(1);
        let q = (0..STATES).map(|_| s.configuration(&model)).collect();
        let v = (0..STATES).map(|_| s.vector(model.nv(), 1.0)).collect();
        let a = (0..STATES).map(|_| s.vector(model.nv(), 1.0)).collect();
        let tau = (0..STATES).map(|_| s.vector(model.nv(), 10.0)).collect();
        let frame = model.frame_id("l_sole").expect("the humanoid has `l_sole`");
        Self {
            data: Data::new(&model),
            J: Matrix6xX::zeros(model.nv()),
            model,
            q,
            v,
            a,
            tau,
            frame,
            k: 0,
        }
    }

    fn next(&mut self) -> usize {
        self.k = (self.k + 1) % STATES;
        self.k
    }
}

fn run(bencher: Bencher, f: impl Fn(&mut Fixture, usize)) {
    let mut fx = Fixture::new();
    bencher.bench_local(|| {
        let k = fx.next();
        f(&mut fx, k);
        black_box(&fx.data);
    });
}

/// Samples per benchmark, and calls per sample: enough for stable medians of microsecond calls.
const SAMPLES: u32 = 1000;
const CALLS_PER_SAMPLE: u32 = 16;

fn main() {
    divan::Divan::from_args()
        .sample_count(SAMPLES)
        .sample_size(CALLS_PER_SAMPLE)
        .main();
}

#[divan::bench]
fn forward_kinematics_with_frames(bencher: Bencher) {
    run(bencher, |fx, k| {
        dynamics::forward_kinematics_positions(&fx.model, &mut fx.data, &fx.q[k]);
        dynamics::update_frame_placements(&fx.model, &mut fx.data);
    });
}

#[divan::bench]
fn joint_jacobians(bencher: Bencher) {
    run(bencher, |fx, k| {
        dynamics::compute_joint_jacobians(&fx.model, &mut fx.data, &fx.q[k])
    });
}

#[divan::bench]
fn frame_jacobian(bencher: Bencher) {
    run(bencher, |fx, k| {
        dynamics::compute_joint_jacobians(&fx.model, &mut fx.data, &fx.q[k]);
        dynamics::frame_jacobian(
            &fx.model,
            &fx.data,
            fx.frame,
            ReferenceFrame::LocalWorldAligned,
            &mut fx.J,
        );
        black_box(&fx.J);
    });
}

#[divan::bench]
fn rnea(bencher: Bencher) {
    run(bencher, |fx, k| {
        dynamics::rnea(&fx.model, &mut fx.data, &fx.q[k], &fx.v[k], &fx.a[k]);
    });
}

#[divan::bench]
fn crba(bencher: Bencher) {
    run(bencher, |fx, k| {
        dynamics::crba(&fx.model, &mut fx.data, &fx.q[k]);
    });
}

#[divan::bench]
fn aba(bencher: Bencher) {
    run(bencher, |fx, k| {
        dynamics::aba(&fx.model, &mut fx.data, &fx.q[k], &fx.v[k], &fx.tau[k]);
    });
}

#[divan::bench]
fn com_jacobian(bencher: Bencher) {
    run(bencher, |fx, k| {
        dynamics::com_jacobian(&fx.model, &mut fx.data, &fx.q[k]);
    });
}

#[divan::bench]
fn centroidal_map(bencher: Bencher) {
    run(bencher, |fx, k| {
        dynamics::centroidal_map(&fx.model, &mut fx.data, &fx.q[k]);
    });
}

#[divan::bench]
fn mass_factor_and_solve(bencher: Bencher) {
    let mut fx = Fixture::new();
    dynamics::crba(&fx.model, &mut fx.data, &fx.q[0]);
    let mut x = fx.tau[0].clone();
    bencher.bench_local(|| {
        dynamics::mass_factor(&fx.model, &mut fx.data);
        x.copy_from(&fx.tau[0]);
        dynamics::mass_solve(&fx.model, &fx.data, &mut x);
        black_box(&x);
    });
}
