//! The simulator as a [`Backend`]: command latency and loss, substeps, sensors and their noise.
//!
//! - A command sent for period k is applied during period `max(k, now) + latency`; one sent for a
//!   period that has already begun counts as [`FaultKind::CommandLate`].
//! - A period with no command due holds the last applied command and counts
//!   [`FaultKind::CommandLost`] (not during the first `latency` periods, when nothing can have
//!   arrived yet). With [`crate::SimOptions::command_loss`] a command is dropped with that probability.
//! - [`Backend::advance`] integrates `period / dt` steps, then computes the sensors.
//! - [`Backend::read_state`] adds the seeded noise of [`crate::SimOptions::noise`] to what it reports,
//!   never to the simulated state.
#![allow(non_snake_case)]

use nalgebra::{UnitQuaternion, Vector3, Vector6};

use crate::Simulator;
use sot_backend::{
    Backend, BackendError, BackendInfo, Command, FaultCounts, FaultKind, RobotState,
};

impl Simulator {
    /// Takes the command due this period from the pipeline, or holds the last one.
    fn take_due_command(&mut self) {
        let len = self.pipeline.slots.len() as u64;
        let slot = &mut self.pipeline.slots[(self.tick % len) as usize];
        match slot.0 {
            Some(due) if due == self.tick => {
                self.pipeline.applied.mode = slot.1.mode;
                self.pipeline.applied.tick = slot.1.tick;
                self.pipeline.applied.tau.copy_from(&slot.1.tau);
                self.pipeline.applied.q_ref.copy_from(&slot.1.q_ref);
                self.pipeline.applied.v_ref.copy_from(&slot.1.v_ref);
                self.pipeline.applied.kp.copy_from(&slot.1.kp);
                self.pipeline.applied.kd.copy_from(&slot.1.kd);
                slot.0 = None;
            }
            _ if self.tick >= self.options.latency_periods as u64 => {
                self.faults.record(FaultKind::CommandLost);
            }
            _ => {}
        }
    }

    /// Computes the true sensor values at the current state.
    fn update_sensors(&mut self) {
        self.robot.kinematics(&self.q);
        if let Some(imu) = self.imu {
            // The body's twist [v_O; ω] at the world origin is Σ_k J_k v_k over its path (none for
            // the world body), and the IMU origin p moves at v_O + ω × p.
            let (mut linear, mut omega) = (Vector3::zeros(), Vector3::zeros());
            if imu.body != 0 {
                for &k in self.robot.path(self.robot.last_dof(imu.body)) {
                    let s = self.robot.world_column(k);
                    linear += s.linear * self.v[k];
                    omega += s.angular * self.v[k];
                }
            }
            let X_WB = self.robot.body_pose(imu.body);
            let p = X_WB * nalgebra::Point3::from(imu.X_BF.translation.vector);
            let velocity = linear + omega.cross(&p.coords);
            let R_WI = X_WB.rotation * imu.X_BF.rotation;
            let acceleration = (velocity - self.sensors_now.imu_velocity) / self.options.period;
            self.sensors_now.imu_velocity = velocity;
            self.sensors_now.imu.orientation = R_WI;
            self.sensors_now.imu.angular_velocity = R_WI.inverse_transform_vector(&omega);
            self.sensors_now.imu.linear_acceleration =
                R_WI.inverse_transform_vector(&(acceleration - self.options.gravity));
        }
        for (s, sensor) in self.sensors.iter().enumerate() {
            // Sum of the contact forces on the sensor's body, moved to the sensor frame.
            let p_WS = self
                .robot
                .body_point(sensor.body, &sensor.X_BF.translation.vector);
            let (mut force, mut torque) = (Vector3::zeros(), Vector3::zeros());
            for (c, f) in self.candidates.iter().zip(&self.contact_force) {
                if c.body == sensor.body && *f != Vector3::zeros() {
                    let p = self.robot.body_point(c.body, &c.p_BC);
                    force += f;
                    torque += (p - p_WS).cross(f);
                }
            }
            let mut w = Vector6::zeros();
            // R_WSᵀ x = R_BFᵀ R_WBᵀ x.
            let to_sensor = |x: &Vector3<f64>| {
                let x_B = self.robot.body_rotation(sensor.body).tr_mul(x);
                sensor.X_BF.rotation.inverse_transform_vector(&x_B)
            };
            w.fixed_rows_mut::<3>(0).copy_from(&to_sensor(&force));
            w.fixed_rows_mut::<3>(3).copy_from(&to_sensor(&torque));
            self.sensors_now.wrenches[s] = w;
        }
    }
}

impl Backend for Simulator {
    fn info(&self) -> &BackendInfo {
        &self.info
    }

    fn read_state(&mut self, state: &mut RobotState) -> Result<(), BackendError> {
        let (nq, nv) = (self.info.nq, self.info.nv);
        if state.q.len() != nq || state.v.len() != nv || state.wrenches.len() != self.sensors.len()
        {
            return Err(BackendError::StateSize {
                got_nq: state.q.len(),
                got_nv: state.v.len(),
                nq,
                nv,
            });
        }
        let noise = self.options.noise;
        let rng = &mut self.rng;
        state.t = self.t;
        state.tick = self.tick;
        state.q.copy_from(&self.q);
        state.v.copy_from(&self.v);
        if self.robot.has_free_flyer() {
            for k in 0..3 {
                state.q[k] += rng.gaussian(noise.base_position);
            }
            if noise.base_orientation > 0.0 {
                let quat = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                    state.q[6], state.q[3], state.q[4], state.q[5],
                ));
                let delta = Vector3::new(
                    rng.gaussian(noise.base_orientation),
                    rng.gaussian(noise.base_orientation),
                    rng.gaussian(noise.base_orientation),
                );
                let noisy = quat * UnitQuaternion::from_scaled_axis(delta);
                let c = noisy.quaternion().coords;
                state.q.fixed_rows_mut::<4>(3).copy_from(&c);
            }
            for k in 0..3 {
                state.v[k] += rng.gaussian(noise.base_linear_velocity);
                state.v[k + 3] += rng.gaussian(noise.base_angular_velocity);
            }
        }
        for (k, &iv) in self.info.actuated_v_index.iter().enumerate() {
            state.q[self.act_q[k]] += rng.gaussian(noise.joint_position);
            state.v[iv] += rng.gaussian(noise.joint_velocity);
        }
        for (out, w) in state.wrenches.iter_mut().zip(&self.sensors_now.wrenches) {
            *out = *w;
            for k in 0..3 {
                out[k] += rng.gaussian(noise.force);
                out[k + 3] += rng.gaussian(noise.torque);
            }
        }
        if let Some(imu) = state.imu.as_mut() {
            *imu = self.sensors_now.imu;
            for k in 0..3 {
                imu.angular_velocity[k] += rng.gaussian(noise.gyro);
                imu.linear_acceleration[k] += rng.gaussian(noise.accelerometer);
            }
        }
        Ok(())
    }

    fn send_command(&mut self, command: &Command) -> Result<(), BackendError> {
        let n = self.info.n_actuated();
        for (name, x) in [
            ("tau", &command.tau),
            ("q_ref", &command.q_ref),
            ("v_ref", &command.v_ref),
            ("kp", &command.kp),
            ("kd", &command.kd),
        ] {
            if x.len() != n {
                return Err(BackendError::CommandSize {
                    name,
                    got: x.len(),
                    expected: n,
                });
            }
        }
        let finite = command.tau.iter().all(|x| x.is_finite())
            && command.q_ref.iter().all(|x| x.is_finite())
            && command.v_ref.iter().all(|x| x.is_finite())
            && command.kp.iter().all(|x| x.is_finite())
            && command.kd.iter().all(|x| x.is_finite());
        if !finite {
            self.faults.record(FaultKind::CommandRejected);
            return Ok(());
        }
        if self.options.command_loss > 0.0 && self.rng.uniform() <= self.options.command_loss {
            return Ok(());
        }
        if command.tick < self.tick {
            self.faults.record(FaultKind::CommandLate);
        }
        let due = command.tick.max(self.tick) + self.options.latency_periods as u64;
        let len = self.pipeline.slots.len() as u64;
        let slot = &mut self.pipeline.slots[(due % len) as usize];
        slot.0 = Some(due);
        slot.1.mode = command.mode;
        slot.1.tick = command.tick;
        slot.1.tau.copy_from(&command.tau);
        slot.1.q_ref.copy_from(&command.q_ref);
        slot.1.v_ref.copy_from(&command.v_ref);
        slot.1.kp.copy_from(&command.kp);
        slot.1.kd.copy_from(&command.kd);
        Ok(())
    }

    fn advance(&mut self) -> Result<(), BackendError> {
        self.take_due_command();
        for _ in 0..self.options.substeps() {
            self.step();
        }
        self.tick += 1;
        self.update_sensors();
        Ok(())
    }

    fn faults(&self) -> &FaultCounts {
        &self.faults
    }
}

impl Simulator {
    /// The faults counted so far.
    pub fn fault_counts(&self) -> &FaultCounts {
        &self.faults
    }

    /// Current control period index.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// The command currently applied.
    pub fn applied_command(&self) -> &Command {
        &self.pipeline.applied
    }
}

impl sot_backend::FallWatch for crate::Simulator {
    fn first_fall(&self) -> Option<(f64, String)> {
        self.fall_events().first().map(|event| {
            let what = match event.kind {
                crate::FallKind::BaseLow { height } => {
                    format!("the base went down to {height:.3} m")
                }
                crate::FallKind::BodyTouch { body } => {
                    format!("`{}` touched the ground", self.body_name(body))
                }
                crate::FallKind::FootSlip { foot, distance } => format!(
                    "foot `{}` slipped {:.1} mm",
                    self.options().feet[foot].frame,
                    distance * 1e3
                ),
            };
            (event.t, what)
        })
    }
}
