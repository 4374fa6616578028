//! From motion capture to a sot piece (seed section III): the capture skeleton's forward
//! kinematics ([`capture`]), marker captures from C3D ([`c3d`]) and marker CSV ([`marker_csv`])
//! made into a capture through a mapping ([`markers`]), the mapping of capture joints onto robot frames ([`mapping`],
//! [`naming`]), the scaling of the capture to the robot ([`scale`]), geometric retargeting by
//! nonlinear least squares on the project's own frame Jacobians ([`solve`]), contact extraction
//! ([`contacts`]), the measured quality of the result ([`quality`]) and the written piece
//! ([`piece`]), chained by [`pipeline`]. Like the compiler core it does no IO: the CLI reads and writes the files.

#![allow(non_snake_case)]
// Loops over the two feet and over the joints index several arrays at once.
#![allow(clippy::needless_range_loop)]

pub mod c3d;
pub mod capture;
pub mod contacts;
pub mod error;
pub mod mapping;
pub mod marker_csv;
pub mod markers;
pub mod naming;
pub mod piece;
pub mod pipeline;
pub mod quality;
pub mod scale;
pub mod solve;

use nalgebra::DVector;
use sot_model::model::Model;

pub use capture::{Capture, CaptureOptions, LengthUnit, UpAxis};
pub use error::RetargetError;
pub use mapping::{Mapping, MappingSpec};
pub use markers::{MarkerCapture, Markers};

/// Iterations of the first frame, which starts from the rest pose: enough to converge from a
/// capture far from it (the arms of a T-pose against arms down take about 20).
const FIRST_FRAME_ITERATIONS: usize = 60;
/// Iterations of every later frame, warm-started from the previous one: one frame of a 120 Hz
/// capture moves little, and two or three iterations reach the step tolerance.
const FRAME_ITERATIONS: usize = 6;

/// The retargeted trajectory: one configuration per capture frame.
#[derive(Clone, Debug)]
pub struct Retargeted {
    /// The configuration of every frame, (nframes), each (nq).
    pub q: Vec<DVector<f64>>,
    /// Seconds between frames.
    pub frame_time: f64,
    /// The scaled goals it was fitted to.
    pub goals: scale::Goals,
    /// The iterations of every frame, (nframes).
    pub iterations: Vec<usize>,
}

/// Retargets every frame of `capture` onto `model` through `mapping`; the robot's rest
/// configuration `q_rest` (nq) is the pose in which the capture's rest pose is taken to match it.
/// `progress` is called after each frame with the frames done and the total.
pub fn retarget(
    model: &Model,
    capture: &Capture,
    mapping: &Mapping,
    q_rest: &DVector<f64>,
    progress: &mut dyn FnMut(usize, usize),
) -> Retargeted {
    let goals = scale::goals(model, q_rest, capture, mapping);
    let targets = mapping
        .targets
        .iter()
        .map(|t| solve::FrameTarget {
            frame: t.frame,
            position_weight: t.position_weight,
            orientation_weight: t.orientation_weight,
            point: t.point,
        })
        .collect();
    let mut q0 = q_rest.clone();
    // The first guess: the rest pose with the base under the pelvis goal.
    if model.base() == sot_model::model::BaseKind::FreeFlyer && goals.ntargets > 0 {
        if let Some(i) = mapping
            .targets
            .iter()
            .position(|t| model.frames()[t.frame.0].joint.0 == 1)
        {
            let p = goals.frame(0)[i].p_WF;
            for k in 0..3 {
                q0[k] = p[k];
            }
        }
    }
    let mut solver = solve::Solver::new(model, targets, &q0);
    let nframes = capture.nframes();
    let mut q = Vec::with_capacity(nframes);
    let mut iterations = Vec::with_capacity(nframes);
    for f in 0..nframes {
        let budget = if f == 0 {
            FIRST_FRAME_ITERATIONS
        } else {
            FRAME_ITERATIONS
        };
        let mut fit = solver.solve(goals.frame(f), budget);
        if f == 0 {
            // The regularisation pulled the first fit towards the rest pose; solve again around
            // the first fit, so that it pulls towards the fit itself.
            fit = solver.solve(goals.frame(f), budget);
        }
        q.push(solver.q().clone());
        iterations.push(fit.iterations);
        progress(f + 1, nframes);
    }
    Retargeted {
        q,
        frame_time: capture.frame_time,
        goals,
        iterations,
    }
}
