//! Benchmark of the simulator: the humanoid standing, held by its joint servo, at a 1 ms step.
//!
//! The real-time factor is the simulated time of one benchmark sample (one control period of
//! 1 ms, or 5 substeps of 1 ms in `period_5ms`) divided by its median wall time.

use std::path::PathBuf;

use sot_backend::{Backend, Command, CommandMode};
use sot_model::model::{BaseKind, Model};
use sot_sim::{SimOptions, Simulator};

fn main() {
    divan::main();
}

/// The humanoid standing still, settled for 0.5 s, with a position command holding its posture.
fn standing(period: f64) -> (Simulator, Command) {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models/humanoid30/humanoid30.urdf");
    let (model, _) = Model::from_urdf_file(path, BaseKind::FreeFlyer).expect("humanoid loads");
    let options = SimOptions {
        period,
        ..SimOptions::for_model(&model)
    };
    let mut sim = Simulator::new(model, options).expect("simulator builds");
    let mut command = Command::new(sim.info());
    command.mode = CommandMode::PositionVelocity;
    for (k, &iq) in sim.actuated_q_index().iter().enumerate() {
        command.q_ref[k] = sim.q()[iq];
    }
    for _ in 0..(0.5 / period) as usize {
        sim.send_command(&command).unwrap();
        sim.advance().unwrap();
    }
    (sim, command)
}

/// One 1 ms step of the standing humanoid (command, step, sensors).
#[divan::bench]
fn humanoid_standing_step_1ms(bencher: divan::Bencher) {
    let (mut sim, mut command) = standing(1e-3);
    bencher.bench_local(|| {
        command.tick = sim.tick();
        sim.send_command(&command).unwrap();
        sim.advance().unwrap();
    });
    assert!(!sim.fallen());
}

/// One 5 ms control period of the standing humanoid: five 1 ms substeps.
#[divan::bench]
fn humanoid_standing_period_5ms(bencher: divan::Bencher) {
    let (mut sim, mut command) = standing(5e-3);
    bencher.bench_local(|| {
        command.tick = sim.tick();
        sim.send_command(&command).unwrap();
        sim.advance().unwrap();
    });
    assert!(!sim.fallen());
}
