//! The dynamics algorithms allocate nothing once `Data` exists: a counting global allocator
//! proves it on the humanoid with a free-flyer base.

#![allow(non_snake_case)]

use sot_testkit as common_models;
use sot_testkit::alloc as alloc_counter;

use nalgebra::{DVector, Matrix6xX};
use sot_model::dynamics::{self, ContactWrench, Data, ReferenceFrame, StateSampler};
use sot_model::spatial::Force;

#[test]
fn no_algorithm_allocates_on_a_preallocated_data() {
    let model = common_models::humanoid();
    let mut data = Data::new(&model);
    let mut s = StateSampler::new(1);
    let (q, v, a) = (
        s.configuration(&model),
        s.vector(model.nv(), 1.0),
        s.vector(model.nv(), 1.0),
    );
    let tau = s.vector(model.nv(), 10.0);
    let mut q_out = DVector::zeros(model.nq());
    let mut v_out = DVector::zeros(model.nv());
    let mut J = Matrix6xX::zeros(model.nv());
    let mut x = DVector::zeros(model.nv());
    let frame = model.frame_id("l_sole").expect("the humanoid has `l_sole`");
    let contacts = [ContactWrench {
        wrench: Force::zero(),
    }];
    let f_ext = vec![Force::zero(); model.njoints()];

    let before = alloc_counter::count();
    for _ in 0..3 {
        dynamics::forward_kinematics(&model, &mut data, &q, &v, &a);
        dynamics::update_frame_placements(&model, &mut data);
        let _ = dynamics::frame_placement(&model, &data, frame);
        let _ = dynamics::frame_velocity(&model, &data, frame, ReferenceFrame::Local);
        let _ = dynamics::frame_classical_acceleration(&model, &data, frame, ReferenceFrame::World);
        let _ = dynamics::frame_drift(
            &model,
            &mut data,
            &q,
            &v,
            frame,
            ReferenceFrame::LocalWorldAligned,
        );
        dynamics::compute_joint_jacobians(&model, &mut data, &q);
        for reference in [
            ReferenceFrame::Local,
            ReferenceFrame::World,
            ReferenceFrame::LocalWorldAligned,
        ] {
            dynamics::frame_jacobian(&model, &data, frame, reference, &mut J);
        }
        dynamics::rnea(&model, &mut data, &q, &v, &a);
        dynamics::nle(&model, &mut data, &q, &v);
        dynamics::gravity(&model, &mut data, &q);
        dynamics::crba(&model, &mut data, &q);
        dynamics::mass_factor(&model, &mut data);
        x.copy_from(&tau);
        dynamics::mass_solve(&model, &data, &mut x);
        dynamics::aba(&model, &mut data, &q, &v, &tau);
        dynamics::aba_with_forces(&model, &mut data, &q, &v, &tau, &f_ext);
        dynamics::rnea_with_forces(&model, &mut data, &q, &v, &a, &f_ext);
        let _ = dynamics::zmp(&model, &mut data, &q, &v, &a, 0.0);
        dynamics::com(&model, &mut data, &q);
        dynamics::com_velocity(&model, &mut data, &q, &v);
        dynamics::com_jacobian(&model, &mut data, &q);
        dynamics::com_drift(&model, &mut data, &q, &v);
        dynamics::centroidal_map(&model, &mut data, &q);
        dynamics::centroidal_momentum(&model, &mut data, &q, &v);
        dynamics::centroidal_drift(&model, &mut data, &q, &v);
        dynamics::integrate(&model, &q, &v, 0.001, &mut q_out);
        dynamics::difference(&model, &q, &q_out, &mut v_out);
        dynamics::normalize(&model, &mut q_out);
        let _ = dynamics::center_of_pressure(&contacts, 0.0);
    }
    let after = alloc_counter::count();
    assert_eq!(
        after - before,
        0,
        "the algorithms allocated {} times",
        after - before
    );
    assert_eq!(data.singular_count, 0);
}
