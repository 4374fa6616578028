//! Helpers of the end-to-end scenarios: compile a piece, run it in the simulator from its start
//! state as `sotc run` does, and record what the simulator measured in every cycle.
#![allow(dead_code)]

use std::path::Path;
use std::sync::atomic::AtomicBool;

use nalgebra::{DVector, Vector3};
use sot_backend::{Backend, Command, RobotState};
use sot_control::controller::{Controller, ControllerOptions};
use sot_control::run::{RunOptions, RunSummary};
use sot_control::Session;
use sot_model::dynamics::{forward_kinematics_positions, frame_placement, Data};
use sot_model::model::{BaseKind, Model};
use sot_schedule::sampled::Trajectories;
use sot_schedule::Schedule;
use sot_sim::Simulator;
use sot_tests::{compile_file, rendered, workspace_root};

/// A compiled piece with its model and trajectory files.
pub struct Piece {
    /// The schedule.
    pub schedule: Schedule,
    /// The robot model the schedule was compiled against, with its derived frames.
    pub model: Model,
    /// The trajectory files the schedule names.
    pub trajectories: Trajectories,
    /// The bytes of the robot's URDF.
    pub urdf: String,
}

impl Piece {
    /// The run session `sotc run` builds for this piece, with the controller `options`.
    pub fn session(&self, options: ControllerOptions) -> Session {
        let (model, _) =
            Model::from_urdf_str(&self.urdf, BaseKind::FreeFlyer).expect("the piece's URDF loads");
        Session::new(
            self.schedule.clone(),
            self.urdf.as_bytes(),
            model,
            self.trajectories.clone(),
            options,
        )
        .expect("the session builds")
    }
}

/// Compiles the piece at `relative` (from the workspace root), which must have no errors.
pub fn compile(relative: &str) -> Piece {
    let path = workspace_root().join(relative);
    let (compiled, source) = compile_file(&path);
    let schedule = compiled.schedule.unwrap_or_else(|| {
        panic!(
            "{relative} does not compile:\n{}",
            rendered(&compiled.problems, relative, &source)
        )
    });
    let dir = path.parent().expect("a piece in a directory");
    let urdf =
        std::fs::read_to_string(dir.join(&schedule.robot.urdf)).expect("the piece's URDF is read");
    let trajectories = Trajectories::load(&schedule, dir).expect("the trajectory files load");
    let mut piece = Piece {
        schedule,
        model: Model::from_urdf_str(&urdf, BaseKind::FreeFlyer)
            .expect("the piece's URDF loads")
            .0,
        trajectories,
        urdf,
    };
    piece.model = piece.session(ControllerOptions::default()).model().clone();
    piece
}

/// What the simulator measured in one cycle.
#[derive(Debug, Clone)]
pub struct Measured {
    /// Time (s).
    pub t: f64,
    /// The controller's phase.
    pub phase: usize,
    /// The simulator's configuration, (nq).
    pub q: DVector<f64>,
    /// The ZMP from the simulator's force sensors (m), when a foot bears weight.
    pub zmp: Option<Vector3<f64>>,
    /// Signed distance of the ZMP inside the inset support polygon of the phase's contacts (m).
    pub zmp_margin: f64,
    /// The torques sent, (actuated joints).
    pub tau: DVector<f64>,
    /// The normal force (N) each force sensor measured: the left, then the right ankle.
    pub normal: Vec<f64>,
}

/// A run: its summary and every cycle's measurements.
pub struct Run {
    /// The run loop's summary.
    pub summary: RunSummary,
    /// One entry per cycle.
    pub cycles: Vec<Measured>,
}

/// Runs `piece` in the simulator `sotc run` builds, from its start state, with the controller
/// `options`, to the end of the schedule (or a fall).
pub fn run_piece(piece: &Piece, options: ControllerOptions) -> Run {
    let mut session = piece.session(options);
    let mut sim = session.simulator().expect("the simulator builds");
    assert_eq!(sim.info().period, piece.schedule.control_period);
    let stop = AtomicBool::new(false);
    let mut cycles = Vec::new();
    let summary = session
        .run(
            &mut sim,
            RunOptions::default(),
            None::<&mut std::io::Sink>,
            &stop,
            |sample| {
                cycles.push(Measured {
                    t: sample.t,
                    phase: sample.phase,
                    q: sample.state.q.clone(),
                    zmp: sample.zmp,
                    zmp_margin: sample.zmp_margin,
                    tau: sample.tau.clone(),
                    normal: sample.state.wrenches.iter().map(|w| w[2]).collect(),
                })
            },
        )
        .expect("the run completes");
    println!("{summary}");
    Run { summary, cycles }
}

/// A piece's controller driving the built-in simulator one cycle at a time, from the start
/// state, as the run loop does: for the benchmarks that record states or time single cycles.
pub struct ClosedLoop {
    session: Session,
    sim: Simulator,
    /// The controller's index of each of the simulator's actuated joints.
    backend_to_controller: Vec<Option<usize>>,
    /// The simulator's state of the current cycle, read by [`ClosedLoop::read`].
    pub state: RobotState,
    command: Command,
}

impl ClosedLoop {
    /// The loop of `piece` with the default controller options.
    pub fn new(piece: &Piece) -> ClosedLoop {
        let mut session = piece.session(ControllerOptions::default());
        let sim = session.simulator().expect("the simulator builds");
        let info = sim.info().clone();
        let controller = session.controller_mut();
        let backend_to_controller = info
            .actuated_v_index
            .iter()
            .map(|iv| controller.actuated_v_index().iter().position(|c| c == iv))
            .collect();
        ClosedLoop {
            session,
            sim,
            backend_to_controller,
            state: RobotState::new(&info),
            command: Command::new(&info),
        }
    }

    /// Reads the simulator's state of the cycle into [`ClosedLoop::state`].
    pub fn read(&mut self) -> &RobotState {
        self.sim
            .read_state(&mut self.state)
            .expect("the simulator reports its state");
        &self.state
    }

    /// Runs the controller on the state read, sends its torques and advances the simulator by
    /// one period; returns the time `Controller::step` took.
    pub fn step(&mut self) -> std::time::Duration {
        let controller = self.session.controller_mut();
        let start = std::time::Instant::now();
        let output = controller.step(self.state.t, &self.state.q, &self.state.v);
        let elapsed = start.elapsed();
        for (k, map) in self.backend_to_controller.iter().enumerate() {
            self.command.tau[k] = map.map(|c| output.tau[c]).unwrap_or(0.0);
        }
        self.command.tick = self.state.tick;
        self.sim
            .send_command(&self.command)
            .expect("the simulator takes the command");
        self.sim.advance().expect("the simulator advances");
        elapsed
    }

    /// The controller.
    pub fn controller(&mut self) -> &mut Controller {
        self.session.controller_mut()
    }

    /// The controller, as the loop leaves it.
    pub fn into_controller(self) -> Controller {
        self.session.into_controller()
    }
}

/// Positions of `frames` (by name) at each cycle's measured configuration (m).
pub fn frame_positions(model: &Model, run: &Run, frames: &[&str]) -> Vec<Vec<Vector3<f64>>> {
    let ids: Vec<_> = frames
        .iter()
        .map(|f| {
            model
                .frame_id(f)
                .unwrap_or_else(|| panic!("no frame `{f}`"))
        })
        .collect();
    let mut data = Data::new(model);
    run.cycles
        .iter()
        .map(|cycle| {
            forward_kinematics_positions(model, &mut data, &cycle.q);
            ids.iter()
                .map(|&id| frame_placement(model, &data, id).translation)
                .collect()
        })
        .collect()
}

/// Largest horizontal displacement (m) of each sole from where it stood at `from`, over the
/// cycles in `[from, to)` where `on_ground(cycle)` says it is a contact.
pub fn largest_slip(positions: &[Vec<Vector3<f64>>], from: usize, to: usize, foot: usize) -> f64 {
    let start = positions[from][foot];
    positions[from..to]
        .iter()
        .map(|p| (p[foot] - start).xy().norm())
        .fold(0.0, f64::max)
}

/// Largest change of any torque between consecutive cycles in `[from, to)` (N m).
pub fn largest_torque_step(run: &Run, from: usize, to: usize) -> f64 {
    (from.max(1)..to)
        .map(|k| (&run.cycles[k].tau - &run.cycles[k - 1].tau).amax())
        .fold(0.0, f64::max)
}

/// The cycle in `[from, to)` (from 1) whose torques changed most from the previous cycle: its
/// time (s) and the change (N m).
pub fn largest_torque_step_time(run: &Run, from: usize, to: usize) -> (f64, f64) {
    (from.max(1)..to)
        .map(|k| {
            let step = (&run.cycles[k].tau - &run.cycles[k - 1].tau).amax();
            (run.cycles[k].t, step)
        })
        .fold((f64::NAN, 0.0), |a, b| if b.1 > a.1 { b } else { a })
}

/// Index of the first cycle at or after `t` (s).
pub fn cycle_at(run: &Run, t: f64) -> usize {
    run.cycles
        .iter()
        .position(|c| c.t >= t - 1e-9)
        .unwrap_or(run.cycles.len())
}

/// The source path of an example, for messages.
pub fn example(name: &str) -> String {
    Path::new("examples").join(name).display().to_string()
}

/// Largest angle (rad) between the z axis of the frame `sole` and the vertical over the run.
pub fn sole_tilt(model: &Model, run: &Run, sole: &str) -> f64 {
    let id = model
        .frame_id(sole)
        .unwrap_or_else(|| panic!("no frame `{sole}`"));
    let mut data = Data::new(model);
    run.cycles
        .iter()
        .map(|cycle| {
            forward_kinematics_positions(model, &mut data, &cycle.q);
            let z = frame_placement(model, &data, id).rotation[(2, 2)];
            z.clamp(-1.0, 1.0).acos()
        })
        .fold(0.0, f64::max)
}
