//! A run session: everything a run needs, built once from a validated schedule, its robot and
//! its trajectories, so that `sotc run` and the tests build runs the same way.
//!
//! ```text
//! schedule + URDF bytes + model + trajectories ──Session::new──▶ Session
//!     Session::simulator()   the built-in backend for this schedule (period, feet, sensors)
//!     Session::start_state() the schedule's start posture on the first contacts' soles
//!     Session::run(backend)  the run loop, its log and its summary
//! ```

use std::io::Write;
use std::sync::atomic::AtomicBool;

use miette::Diagnostic;
use nalgebra::DVector;
use sot_backend::{Backend, FallWatch};
use sot_model::model::Model;
use sot_schedule::sampled::Trajectories;
use sot_schedule::{ContactShape, ModelMismatch, Schedule};
use sot_sim::{Foot, SimError, SimOptions, Simulator};
use thiserror::Error;

use crate::controller::{Controller, ControllerError, ControllerOptions};
use crate::run::{run, start_state, CycleSample, RunError, RunOptions, RunSummary};

/// Why a session could not be built.
#[derive(Debug, Error, Diagnostic)]
pub enum SessionError {
    /// The schedule was compiled against another robot model, or its derived frames do not
    /// fit the model.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Model(#[from] ModelMismatch),
    /// The controller cannot execute the schedule.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Controller(#[from] ControllerError),
    /// The start state or the run itself failed.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Run(#[from] RunError),
    /// The built-in simulator rejected its options or the start state.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Sim(#[from] SimError),
}

/// A schedule ready to run: its model (with the schedule's derived frames), its trajectories and
/// the controller built for it.
pub struct Session {
    schedule: Schedule,
    model: Model,
    trajectories: Trajectories,
    controller: Controller,
}

impl Session {
    /// Builds a session from a validated schedule, the bytes of its URDF, the model loaded from
    /// them and the trajectory files the schedule names.
    ///
    /// It checks that the schedule was compiled against this URDF, adds the schedule's derived
    /// frames (frames with an offset, such as a contact on a heel point) to the model, and
    /// builds the controller with `options`.
    pub fn new(
        schedule: Schedule,
        urdf: &[u8],
        mut model: Model,
        trajectories: Trajectories,
        options: ControllerOptions,
    ) -> Result<Session, SessionError> {
        schedule.check_model(
            urdf,
            |frame| model.frame_id(frame).map(|id| id.0 as u32),
            |joint| model.joint_id(joint).map(|id| id.0 as u32),
        )?;
        schedule.add_derived_frames(&mut model)?;
        let controller = Controller::new(model.clone(), &schedule, &trajectories, options)?;
        Ok(Session {
            schedule,
            model,
            trajectories,
            controller,
        })
    }

    /// The schedule.
    pub fn schedule(&self) -> &Schedule {
        &self.schedule
    }

    /// The model, with the schedule's derived frames.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The trajectories the schedule names.
    pub fn trajectories(&self) -> &Trajectories {
        &self.trajectories
    }

    /// The controller.
    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    /// The controller, to step it by hand (benchmarks, custom loops).
    pub fn controller_mut(&mut self) -> &mut Controller {
        &mut self.controller
    }

    /// The controller, taken out of the session.
    pub fn into_controller(self) -> Controller {
        self.controller
    }

    /// The start state `(q, v)`, (nq) and (nv): the schedule's start posture, at rest, on the
    /// soles of the first phase's contacts.
    pub fn start_state(&self) -> Result<(DVector<f64>, DVector<f64>), SessionError> {
        Ok(start_state(&self.model, &self.schedule)?)
    }

    /// The built-in simulator's options for this schedule: the schedule's control period, a
    /// physics step of at most 1 ms that divides it, the plane contacts as feet, and the sensors
    /// the URDF declares (`SimOptions::with_sensors_of`: a force/torque sensor on each foot's
    /// body, else one on the foot's frame; the first IMU).
    pub fn simulator_options(&self) -> SimOptions {
        let mut feet: Vec<Foot> = Vec::new();
        for contact in self.schedule.phases.iter().flat_map(|p| &p.contacts) {
            if let ContactShape::Plane { size } = contact.shape {
                if !feet.iter().any(|f| f.frame == contact.frame.name) {
                    feet.push(Foot {
                        frame: contact.frame.name.clone(),
                        length: size[0],
                        width: size[1],
                    });
                }
            }
        }
        let period = self.schedule.control_period;
        SimOptions {
            period,
            dt: period / (period / 1e-3).ceil(),
            feet,
            ..SimOptions::default()
        }
        .with_sensors_of(&self.model)
    }

    /// The built-in simulator with `options`, in the start state.
    pub fn simulator_with(&self, options: SimOptions) -> Result<Simulator, SessionError> {
        let (q0, v0) = self.start_state()?;
        let mut sim = Simulator::new(self.model.clone(), options)?;
        sim.set_state(&q0, &v0)?;
        Ok(sim)
    }

    /// The built-in simulator for this schedule ([`Session::simulator_options`]), in the start
    /// state.
    pub fn simulator(&self) -> Result<Simulator, SessionError> {
        self.simulator_with(self.simulator_options())
    }

    /// Runs the schedule on `backend` with `options`, writing the log to `log` when given and
    /// calling `observe` every cycle; the run stops early, with a summary, when `stop` is set.
    pub fn run<B, W, O>(
        &mut self,
        backend: &mut B,
        options: RunOptions,
        log: Option<&mut W>,
        stop: &AtomicBool,
        observe: O,
    ) -> Result<RunSummary, SessionError>
    where
        B: Backend + FallWatch,
        W: Write,
        O: FnMut(&CycleSample),
    {
        Ok(run(
            &mut self.controller,
            backend,
            &self.schedule,
            options,
            log,
            stop,
            observe,
        )?)
    }
}
