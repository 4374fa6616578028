//! The simulator does not allocate per step: a counting global allocator watches the humanoid
//! standing (servo), falling (many contacts, joint limits, events) and being logged.

use crate::sim_support;
use sot_testkit::alloc as alloc_counter;

use sim_support::humanoid_sim;
use sot_backend::{Backend, Command, CommandMode, RobotState};
use sot_sim::{CsvLog, NoiseOptions, SimOptions};

#[test]
fn control_periods_and_logging_do_not_allocate() {
    let options = SimOptions {
        noise: NoiseOptions {
            joint_position: 1e-4,
            gyro: 1e-3,
            force: 0.1,
            ..NoiseOptions::default()
        },
        latency_periods: 1,
        period: 2e-3,
        ..SimOptions::for_model(&sim_support::humanoid())
    };
    let mut sim = humanoid_sim(options);
    let mut state = RobotState::new(sim.info());
    let mut command = Command::new(sim.info());
    let mut log = CsvLog::new(std::io::sink(), &sim).unwrap();
    command.mode = CommandMode::PositionVelocity;
    for (k, &iq) in sim.actuated_q_index().iter().enumerate() {
        command.q_ref[k] = sim.q()[iq];
    }
    let mut cycle = |sim: &mut sot_sim::Simulator, command: &mut Command, tick: u64| {
        command.tick = tick;
        sim.read_state(&mut state).unwrap();
        sim.send_command(command).unwrap();
        sim.advance().unwrap();
        log.write_row(sim).unwrap();
    };
    assert!(alloc_counter::count() > 0, "the counter sees the setup");
    // Standing.
    for tick in 0..50 {
        cycle(&mut sim, &mut command, tick);
    }
    let before = alloc_counter::count();
    for tick in 50..250 {
        cycle(&mut sim, &mut command, tick);
    }
    assert_eq!(alloc_counter::count() - before, 0, "standing");
    // Falling: zero torque, the robot crumples onto the ground.
    command.mode = CommandMode::Torque;
    command.tau.fill(0.0);
    let before = alloc_counter::count();
    for tick in 250..1000 {
        cycle(&mut sim, &mut command, tick);
    }
    assert_eq!(alloc_counter::count() - before, 0, "falling");
    assert!(sim.fallen());
}
