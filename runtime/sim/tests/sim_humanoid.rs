//! The humanoid in the simulator: it falls with zero torque and is reported fallen, and it
//! stands for 10 s held by a stiff joint servo about its initial posture, feet still.

use crate::sim_support;

use sim_support::humanoid_sim;
use sot_backend::{Backend, Command, CommandMode, FaultKind};
use sot_sim::{FallKind, SimOptions};

#[test]
fn humanoid_with_zero_torque_falls_and_is_reported_fallen() {
    let mut sim = humanoid_sim(SimOptions::for_model(&sim_support::humanoid()));
    let command = Command::new(sim.info());
    let start_height = sim.base_height().unwrap();
    // The joints stay within their URDF limits (solved as constraints, with erp correction).
    const LIMIT_TOLERANCE: f64 = 1e-2;
    let model = sim.model().clone();
    let mut worst_violation: f64 = 0.0;
    // Until 0.3 s after the base is reported low (or 3 s).
    let mut stop = 3.0;
    while sim.time() < stop {
        sim.send_command(&command).unwrap();
        sim.advance().unwrap();
        for &iq in sim.actuated_q_index() {
            let q = sim.q()[iq];
            let violation =
                (model.lower_position_limit()[iq] - q).max(q - model.upper_position_limit()[iq]);
            worst_violation = worst_violation.max(violation);
        }
        if let Some(e) = sim
            .fall_events()
            .iter()
            .find(|e| matches!(e.kind, FallKind::BaseLow { .. }))
        {
            stop = stop.min(e.t + 0.3);
        }
    }
    let events = sim.fall_events();
    println!(
        "base from {start_height} m to {} m",
        sim.base_height().unwrap()
    );
    for e in events {
        println!("{:.3} s {:?}", e.t, e.kind);
    }
    assert!(sim.fallen());
    let base_low = events
        .iter()
        .find(|e| matches!(e.kind, FallKind::BaseLow { .. }))
        .expect("the base drops below half its height");
    assert!(base_low.t > 0.1 && base_low.t < 3.0, "at {} s", base_low.t);
    assert!(
        events
            .iter()
            .any(|e| matches!(e.kind, FallKind::BodyTouch { .. })),
        "a body other than the feet hits the ground"
    );
    assert!(matches!(base_low.kind, FallKind::BaseLow { height } if height < 0.5 * start_height));
    assert_eq!(sim.faults().get(FaultKind::NonFinite), 0);
    assert!(
        worst_violation < LIMIT_TOLERANCE,
        "limit violated by {worst_violation}"
    );
}

#[test]
fn humanoid_held_by_a_stiff_servo_stands_ten_seconds_with_still_feet() {
    const MAX_FOOT_DRIFT: f64 = 1e-3;
    let mut sim = humanoid_sim(SimOptions::for_model(&sim_support::humanoid()));
    let mut command = Command::new(sim.info());
    command.mode = CommandMode::PositionVelocity;
    for (k, &iq) in sim.actuated_q_index().iter().enumerate() {
        command.q_ref[k] = sim.q()[iq];
    }
    let feet_start = [sim.foot_position(0), sim.foot_position(1)];
    let start_height = sim.base_height().unwrap();
    for tick in 0..10_000 {
        command.tick = tick;
        sim.send_command(&command).unwrap();
        sim.advance().unwrap();
    }
    let drift = [
        (sim.foot_position(0) - feet_start[0]).norm(),
        (sim.foot_position(1) - feet_start[1]).norm(),
    ];
    println!(
        "after {} s: feet drift {drift:?} m, base height {} m (from {start_height}), faults {:?}",
        sim.time(),
        sim.base_height().unwrap(),
        sim.faults().nonzero().collect::<Vec<_>>()
    );
    assert!((sim.time() - 10.0).abs() < 1e-9);
    assert!(!sim.fallen(), "{:?}", sim.fall_events());
    assert!(drift.iter().all(|&d| d < MAX_FOOT_DRIFT), "{drift:?}");
    assert!(sim.v().amax() < 1e-3, "at rest");
    assert_eq!(sim.faults().total(), 0);
}

#[test]
fn a_noisy_falling_run_is_deterministic_for_its_seed() {
    let run = |seed: u64| {
        let options = SimOptions {
            seed,
            noise: sot_sim::NoiseOptions {
                joint_position: 1e-3,
                ..Default::default()
            },
            command_loss: 0.2,
            ..SimOptions::for_model(&sim_support::humanoid())
        };
        let mut sim = humanoid_sim(options);
        let mut log = sot_sim::CsvLog::new(Vec::new(), &sim).unwrap();
        let mut state = sot_backend::RobotState::new(sim.info());
        let mut command = Command::new(sim.info());
        for tick in 0..600 {
            sim.read_state(&mut state).unwrap();
            // A command that depends on the noisy reading, so noise reaches the physics.
            command.tick = tick;
            command.tau[3] = -100.0 * state.q[7 + 3];
            sim.send_command(&command).unwrap();
            sim.advance().unwrap();
            log.write_row(&sim).unwrap();
        }
        log.into_inner().unwrap()
    };
    let a = run(11);
    assert_eq!(a, run(11), "same seed, same log, byte for byte");
    assert_ne!(a, run(12), "another seed changes the run");
}

/// The servo-held humanoid pushed at the chest for 0.1 s with `force` newtons along x, on ground
/// of friction `mu`, simulated for 2 s.
fn pushed(force: f64, mu: f64) -> sot_sim::Simulator {
    let mut wrench = nalgebra::Vector6::zeros();
    wrench[0] = force;
    let options = SimOptions {
        ground: Some(sot_sim::Ground {
            mu,
            ..Default::default()
        }),
        pushes: vec![sot_sim::Push {
            body: "chest_pitch_link".into(),
            start: 0.2,
            duration: 0.1,
            wrench,
        }],
        ..SimOptions::for_model(&sim_support::humanoid())
    };
    let mut sim = humanoid_sim(options);
    let mut command = Command::new(sim.info());
    command.mode = CommandMode::PositionVelocity;
    for (k, &iq) in sim.actuated_q_index().iter().enumerate() {
        command.q_ref[k] = sim.q()[iq];
    }
    for tick in 0..2000 {
        command.tick = tick;
        sim.send_command(&command).unwrap();
        sim.advance().unwrap();
    }
    sim
}

#[test]
fn a_light_push_is_withstood_and_a_strong_one_topples_the_humanoid() {
    let light = pushed(50.0, 0.8);
    assert!(!light.fallen(), "{:?}", light.fall_events());
    let strong = pushed(1500.0, 0.8);
    let events = strong.fall_events();
    assert!(strong.fallen());
    let first = events[0].t;
    assert!(first > 0.2, "nothing happens before the push: {events:?}");
    assert!(
        events.iter().any(|e| matches!(
            e.kind,
            FallKind::BaseLow { .. } | FallKind::BodyTouch { .. }
        )),
        "{events:?}"
    );
}

#[test]
fn a_push_on_ice_makes_the_feet_slip_and_it_is_reported() {
    let sim = pushed(300.0, 0.05);
    let slips: Vec<_> = sim
        .fall_events()
        .iter()
        .filter(|e| matches!(e.kind, FallKind::FootSlip { .. }))
        .collect();
    assert!(!slips.is_empty(), "{:?}", sim.fall_events());
    assert!(slips.iter().all(|e| e.t > 0.2));
}

/// The simulator's soles and sensors come from the URDF: humanoid30's soles are the frames at
/// the bottom of its feet's collision boxes, it declares its ankles' force/torque sensors and
/// its IMUs, and a model that declares no sensor is measured at its soles.
#[test]
fn the_soles_and_sensors_are_the_ones_the_urdf_describes() {
    let model = sim_support::humanoid();
    let options = SimOptions::for_model(&model);
    let feet: Vec<(&str, f64, f64)> = options
        .feet
        .iter()
        .map(|f| (f.frame.as_str(), f.length, f.width))
        .collect();
    assert_eq!(feet, [("l_sole", 0.23, 0.13), ("r_sole", 0.23, 0.13)]);
    assert_eq!(options.force_sensors, ["l_ankle_ft", "r_ankle_ft"]);
    assert_eq!(options.imu.as_deref(), Some("imu"));
    // The same URDF without its `<gazebo>` sensor tags.
    let urdf = std::fs::read_to_string(sot_testkit::repo_path("models/humanoid30/humanoid30.urdf"))
        .expect("the humanoid's URDF");
    let start = urdf.find("  <gazebo").expect("sensor tags");
    let end = urdf.rfind("</gazebo>").expect("sensor tags") + "</gazebo>".len();
    let bare_urdf = format!("{}{}", &urdf[..start], &urdf[end..]);
    let (bare, _) =
        sot_model::model::Model::from_urdf_str(&bare_urdf, sot_model::model::BaseKind::FreeFlyer)
            .expect("loads");
    assert!(bare.sensors().is_empty());
    let options = SimOptions::for_model(&bare);
    assert_eq!(options.force_sensors, ["l_sole", "r_sole"]);
    assert_eq!(options.imu, None);
}

/// A robot without boxes under frames has no soles: the arm stands on nothing.
#[test]
fn a_model_without_sole_boxes_has_no_feet() {
    let arm = sot_testkit::load("models/arm7/arm7.urdf", sot_model::model::BaseKind::Fixed);
    assert!(sot_sim::Foot::soles_of(&arm).is_empty());
}
