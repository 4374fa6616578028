//! The evaluation of each task kernel on the free-flyer humanoid after the cycle's forward
//! kinematics, at a fixed state: the new gaze, distance and contact-force kernels beside the
//! placement kernel (the baseline) and the others.

use nalgebra::{DVector, Matrix6xX, Vector3};
use sot_control::tasks::{TaskKernel, TaskSpace};
use sot_model::dynamics::{forward_kinematics, integrate, Data};
use sot_model::model::{BaseKind, Model};
use sot_schedule::eval::ReferenceSample;
use sot_schedule::robot::FrameRef;
use sot_schedule::task::{Axis, Feature};

fn main() {
    divan::main();
}

fn humanoid() -> Model {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../models/humanoid30/humanoid30.urdf");
    Model::from_urdf_file(path, BaseKind::FreeFlyer)
        .expect("humanoid loads")
        .0
}

fn frame(model: &Model, name: &str) -> FrameRef {
    FrameRef {
        name: name.to_string(),
        index: model.frame_id(name).expect("frame").0 as u32,
    }
}

/// A kernel evaluated at a fixed state, with its buffers.
struct Bench {
    model: Model,
    data: Data,
    q: DVector<f64>,
    v: DVector<f64>,
    kernel: TaskKernel,
    sample: ReferenceSample,
    scratch: Matrix6xX<f64>,
    space: TaskSpace,
}

impl Bench {
    fn new(feature: impl Fn(&Model) -> Feature) -> Bench {
        let model = humanoid();
        let kernel = match feature(&model) {
            Feature::ContactForce { .. } => {
                let corners = [(0.1, 0.05), (-0.1, 0.05), (-0.1, -0.05), (0.1, -0.05)]
                    .map(|(x, y)| Vector3::new(x, y, 0.0));
                TaskKernel::contact_force(&corners, true, 0, 24)
            }
            other => TaskKernel::new(&model, &other).expect("kernel"),
        };
        let nv = model.nv();
        let mut q = model.neutral();
        let q0 = q.clone();
        let offset = DVector::from_fn(nv, |i, _| 0.1 * ((i as f64) * 0.7).sin());
        integrate(&model, &q0, &offset, 1.0, &mut q);
        let v = DVector::from_fn(nv, |i, _| 0.3 * ((i as f64) * 1.3).cos());
        let mut data = Data::new(&model);
        forward_kinematics(&model, &mut data, &q, &v, &DVector::zeros(nv));
        let mut sample = ReferenceSample::new(kernel.reference_dim());
        if kernel.reference_dim() == 3 {
            sample.value.copy_from_slice(&[3.0, 0.2, 1.3]);
        }
        Bench {
            space: kernel.new_space(nv),
            scratch: Matrix6xX::zeros(nv),
            model,
            data,
            q,
            v,
            kernel,
            sample,
        }
    }

    fn run(&mut self, bencher: divan::Bencher) {
        bencher.bench_local(|| {
            self.kernel.evaluate(
                &self.model,
                &mut self.data,
                &self.q,
                &self.v,
                &self.sample,
                &mut self.scratch,
                &mut self.space,
            );
            divan::black_box(self.space.error[0]);
        });
    }
}

/// The baseline: the 3D position of the right hand.
#[divan::bench]
fn position(bencher: divan::Bencher) {
    Bench::new(|m| Feature::Position {
        frame: frame(m, "r_hand"),
        axes: vec![Axis::X, Axis::Y, Axis::Z],
    })
    .run(bencher);
}

/// The camera frame looking at a point 3 m ahead.
#[divan::bench]
fn gaze(bencher: divan::Bencher) {
    Bench::new(|m| Feature::Gaze {
        frame: frame(m, "gaze"),
        axis: [1.0, 0.0, 0.0],
    })
    .run(bencher);
}

/// The distance between the hands (two frame Jacobians).
#[divan::bench]
fn distance(bencher: divan::Bencher) {
    Bench::new(|m| Feature::Distance {
        a: frame(m, "l_hand"),
        b: frame(m, "r_hand"),
    })
    .run(bencher);
}

/// The wrench of a four-corner sole among 24 force variables.
#[divan::bench]
fn contact_force(bencher: divan::Bencher) {
    Bench::new(|_| Feature::ContactForce {
        contact: "foot".to_string(),
    })
    .run(bencher);
}

/// The CoM on three axes (its own passes over the tree).
#[divan::bench]
fn com(bencher: divan::Bencher) {
    Bench::new(|_| Feature::Com {
        axes: vec![Axis::X, Axis::Y, Axis::Z],
    })
    .run(bencher);
}
