//! The simulator through the `Backend` trait: latency, lost, late and rejected commands, the
//! position servo, seeded sensor noise, and the IMU and force sensors at rest; and the typed
//! errors of building a simulator and setting its state.

use crate::sim_support;

use nalgebra::DVector;
use sim_support::test_model;
use sot_backend::{Backend, BackendError, Command, CommandMode, FaultKind, RobotState};
use sot_model::model::BaseKind;
use sot_sim::{NoiseOptions, ServoGains, SimError, SimOptions, Simulator};

fn pendulum(options: SimOptions) -> Simulator {
    Simulator::new(
        test_model("double_pendulum", BaseKind::Fixed),
        SimOptions {
            ground: None,
            ..options
        },
    )
    .unwrap()
}

#[test]
fn latency_delays_commands_by_whole_periods() {
    let mut sim = pendulum(SimOptions {
        latency_periods: 2,
        period: 5e-3,
        ..SimOptions::default()
    });
    let mut command = Command::new(sim.info());
    let mut applied = Vec::new();
    for tick in 0..6u64 {
        command.tick = tick;
        command.tau[0] = tick as f64 + 1.0;
        sim.send_command(&command).unwrap();
        sim.advance().unwrap();
        applied.push(sim.applied_command().tau[0]);
    }
    assert_eq!(applied, vec![0.0, 0.0, 1.0, 2.0, 3.0, 4.0]);
    assert_eq!(
        sim.faults().total(),
        0,
        "nothing is lost while the pipe fills"
    );
    assert!(
        (sim.time() - 6.0 * 5e-3).abs() < 1e-12,
        "5 substeps of 1 ms per period"
    );
}

#[test]
fn lost_late_and_rejected_commands_are_counted() {
    let mut sim = pendulum(SimOptions::default());
    let mut command = Command::new(sim.info());
    command.tau[1] = 0.5;
    sim.send_command(&command).unwrap();
    sim.advance().unwrap();
    assert_eq!(sim.applied_command().tau[1], 0.5);
    // Nothing sent: the last command is held, and the loss counted.
    sim.advance().unwrap();
    assert_eq!(sim.faults().get(FaultKind::CommandLost), 1);
    assert_eq!(sim.applied_command().tau[1], 0.5);
    // A command for a period that has begun is late but applied.
    command.tick = 0;
    command.tau[1] = 0.25;
    sim.send_command(&command).unwrap();
    sim.advance().unwrap();
    assert_eq!(sim.faults().get(FaultKind::CommandLate), 1);
    assert_eq!(sim.applied_command().tau[1], 0.25);
    // Non-finite values are rejected, and the period counts as lost.
    command.tick = sim.tick();
    command.tau[0] = f64::NAN;
    sim.send_command(&command).unwrap();
    sim.advance().unwrap();
    assert_eq!(sim.faults().get(FaultKind::CommandRejected), 1);
    assert_eq!(sim.faults().get(FaultKind::CommandLost), 2);
    assert!(sim.applied_command().tau.iter().all(|x| x.is_finite()));
    // A wrongly sized command is an error.
    command.tau = DVector::zeros(3);
    assert!(matches!(
        sim.send_command(&command),
        Err(BackendError::CommandSize {
            name: "tau",
            got: 3,
            expected: 2
        })
    ));
}

#[test]
fn seeded_command_loss_is_reproducible() {
    let run = |seed: u64| {
        let mut sim = pendulum(SimOptions {
            command_loss: 0.3,
            seed,
            ..SimOptions::default()
        });
        let mut command = Command::new(sim.info());
        for tick in 0..1000 {
            command.tick = tick;
            sim.send_command(&command).unwrap();
            sim.advance().unwrap();
        }
        sim.faults().get(FaultKind::CommandLost)
    };
    let lost = run(5);
    assert_eq!(lost, run(5));
    assert_ne!(lost, run(6));
    // Binomial(1000, 0.3): mean 300, standard deviation 14.5.
    assert!((250..350).contains(&lost), "{lost}");
}

#[test]
fn the_position_servo_tracks_a_posture_with_stiff_gains() {
    // Stiff gains on a 1 kg link would be unstable explicitly at 1 ms (kd h / m_eff ≫ 2).
    let gains = ServoGains { kp: 1e5, kd: 2e3 };
    let mut sim = pendulum(SimOptions {
        servo: gains,
        ..SimOptions::default()
    });
    let mut command = Command::new(sim.info());
    command.mode = CommandMode::PositionVelocity;
    command.q_ref[0] = 0.5;
    command.q_ref[1] = -0.3;
    for tick in 0..2000 {
        command.tick = tick;
        sim.send_command(&command).unwrap();
        sim.advance().unwrap();
    }
    // Steady state: kp e = gravity torque, at most (m lc + m l + m lc) g = 19.6 N·m.
    let bound = 19.7 / gains.kp;
    assert!(
        (sim.q()[0] - 0.5).abs() < bound && (sim.q()[1] + 0.3).abs() < bound,
        "{:?}",
        sim.q()
    );
    assert!(sim.v().amax() < 1e-6);
    assert_eq!(sim.faults().total(), 0);
}

#[test]
fn noise_is_seeded_and_never_touches_the_simulated_state() {
    const SIGMA: f64 = 0.01;
    let run = |seed: u64, sigma: f64| {
        let mut sim = pendulum(SimOptions {
            noise: NoiseOptions {
                joint_position: sigma,
                joint_velocity: sigma,
                ..NoiseOptions::default()
            },
            seed,
            ..SimOptions::default()
        });
        let mut state = RobotState::new(sim.info());
        let mut readings = Vec::new();
        for _ in 0..2000 {
            sim.advance().unwrap();
            sim.read_state(&mut state).unwrap();
            readings.push(state.q[0] - sim.q()[0]);
        }
        (readings, sim.q().clone())
    };
    let (a, q_a) = run(1, SIGMA);
    let (b, _) = run(1, SIGMA);
    let (c, _) = run(2, SIGMA);
    let (_, q_clean) = run(1, 0.0);
    assert_eq!(a, b);
    assert_ne!(a, c);
    assert_eq!(q_a, q_clean, "noise only affects what is read");
    let rms = (a.iter().map(|x| x * x).sum::<f64>() / a.len() as f64).sqrt();
    assert!((rms - SIGMA).abs() < 0.1 * SIGMA, "rms {rms}");
}

#[test]
fn imu_and_force_sensor_of_a_box_at_rest_read_gravity() {
    const TOLERANCE: f64 = 1e-6;
    let mut sim = Simulator::new(
        test_model("box", BaseKind::FreeFlyer),
        SimOptions {
            imu: Some("box".into()),
            force_sensors: vec!["box".into()],
            ..SimOptions::default()
        },
    )
    .unwrap();
    let mut state = RobotState::new(sim.info());
    for _ in 0..200 {
        sim.advance().unwrap();
    }
    sim.read_state(&mut state).unwrap();
    let imu = state.imu.unwrap();
    assert!((imu.linear_acceleration - nalgebra::Vector3::new(0.0, 0.0, 9.81)).norm() < TOLERANCE);
    assert!(imu.angular_velocity.norm() < TOLERANCE);
    let wrench = state.wrenches[0];
    assert!((wrench[2] - 9.81).abs() < TOLERANCE && wrench.fixed_rows::<2>(0).norm() < TOLERANCE);
    // The four corners carry the weight symmetrically: no torque about the centre.
    assert!(wrench.fixed_rows::<3>(3).norm() < 1e-5, "{wrench:?}");
}

#[test]
fn wrongly_sized_state_buffers_are_an_error() {
    let mut sim = pendulum(SimOptions::default());
    let mut state = RobotState::new(sim.info());
    state.q = DVector::zeros(5);
    assert!(matches!(
        sim.read_state(&mut state),
        Err(BackendError::StateSize { .. })
    ));
}

#[test]
fn a_bad_option_is_named_before_the_simulator_is_built() {
    let error = Simulator::new(
        test_model("double_pendulum", BaseKind::Fixed),
        SimOptions {
            dt: 2e-3,
            ..SimOptions::default()
        },
    )
    .unwrap_err();
    assert!(
        matches!(error, SimError::BadOption { option: "dt", value, .. } if value == 2e-3),
        "{error:?}"
    );
}

#[test]
fn unknown_frames_and_joints_of_the_options_get_the_closest_name() {
    let model = || test_model("double_pendulum", BaseKind::Fixed);
    let error = Simulator::new(
        model(),
        SimOptions {
            force_sensors: vec!["lowr".into()],
            ..SimOptions::default()
        },
    )
    .unwrap_err();
    assert_eq!(
        error,
        SimError::UnknownFrame {
            role: "force sensor",
            name: "lowr".into(),
            suggestion: Some("lower".into()),
        }
    );
    let properties = SimOptions::default().joints;
    let error = Simulator::new(
        model(),
        SimOptions {
            joint_overrides: vec![("elbw".into(), properties)],
            ..SimOptions::default()
        },
    )
    .unwrap_err();
    assert_eq!(
        error,
        SimError::UnknownJoint {
            name: "elbw".into(),
            suggestion: Some("elbow".into()),
        }
    );
}

#[test]
fn a_bad_initial_state_is_refused_and_the_state_kept() {
    let mut sim = pendulum(SimOptions::default());
    let (nq, nv) = (sim.info().nq, sim.info().nv);
    assert_eq!(
        sim.set_state(&DVector::zeros(nq + 1), &DVector::zeros(nv)),
        Err(SimError::StateSize {
            vector: "q",
            got: nq + 1,
            expected: nq
        })
    );
    let mut v = DVector::zeros(nv);
    v[1] = f64::INFINITY;
    assert_eq!(
        sim.set_state(&DVector::zeros(nq), &v),
        Err(SimError::NonFiniteState {
            vector: "v",
            index: 1
        })
    );
    let mut state = RobotState::new(sim.info());
    sim.read_state(&mut state).unwrap();
    assert!(state.v.iter().all(|x| x.is_finite()));

    let mut free = Simulator::new(
        test_model("box", BaseKind::FreeFlyer),
        SimOptions::default(),
    )
    .unwrap();
    let q = DVector::zeros(free.info().nq);
    let v = DVector::zeros(free.info().nv);
    assert_eq!(
        free.set_state(&q, &v),
        Err(SimError::QuaternionNorm { norm: 0.0 })
    );
}
