//! What the simulator takes from a URDF joint besides its kinematics: `<dynamics damping
//! friction>` is applied, exactly as the same values given as options (the option
//! `urdf_dynamics` turns it off), and a zero-range `<limit lower="0" upper="0">` is no position
//! limit (the joint swings through 0 instead of hitting a hard stop).

use nalgebra::DVector;
use sot_backend::{Backend, Command};
use sot_model::model::{BaseKind, Model};
use sot_sim::{JointProperties, SimOptions, Simulator};

/// The double pendulum of the simulator's tests.
const PENDULUM: &str = include_str!("models/double_pendulum.urdf");

/// Same trajectory, two routes (f64 rounding of the same operations).
const SAME: f64 = 1e-12;

/// The pendulum with `extra` written inside its `shoulder` joint and its type set to `kind`.
fn pendulum_with(kind: &str, extra: &str) -> Model {
    let shoulder = "<joint name=\"shoulder\" type=\"continuous\">";
    assert!(
        PENDULUM.contains(shoulder),
        "the fixture has a continuous shoulder"
    );
    let text = PENDULUM.replacen(
        shoulder,
        &format!("<joint name=\"shoulder\" type=\"{kind}\">{extra}"),
        1,
    );
    Model::from_urdf_str(&text, BaseKind::Fixed)
        .expect("the pendulum loads")
        .0
}

/// The shoulder angle over 3 s of free swing from 0.5 rad, at zero torque.
fn swing(model: Model, options: SimOptions) -> Vec<f64> {
    let mut sim = Simulator::new(
        model,
        SimOptions {
            ground: None,
            ..options
        },
    )
    .expect("the simulator builds");
    sim.set_state(&DVector::from_vec(vec![0.5, 0.0]), &DVector::zeros(2))
        .expect("a valid state");
    let mut command = Command::new(sim.info());
    (0..3000u64)
        .map(|tick| {
            command.tick = tick;
            sim.send_command(&command).expect("a command");
            sim.advance().expect("a step");
            sim.q()[0]
        })
        .collect()
}

fn largest_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn urdf_damping_and_friction_act_as_the_same_options_and_can_be_turned_off() {
    let damped = pendulum_with("continuous", "<dynamics damping=\"0.7\" friction=\"0.2\"/>");
    assert_eq!(damped.damping().as_slice(), &[0.7, 0.0]);
    assert_eq!(damped.friction().as_slice(), &[0.2, 0.0]);
    let plain = pendulum_with("continuous", "");
    assert_eq!(plain.damping().as_slice(), &[0.0, 0.0]);

    let from_urdf = swing(damped.clone(), SimOptions::default());
    let from_options = swing(
        plain.clone(),
        SimOptions {
            joint_overrides: vec![(
                "shoulder".to_string(),
                JointProperties {
                    armature: 0.0,
                    damping: 0.7,
                    coulomb: 0.2,
                },
            )],
            ..SimOptions::default()
        },
    );
    assert!(largest_difference(&from_urdf, &from_options) < SAME);

    let off = swing(
        damped,
        SimOptions {
            urdf_dynamics: false,
            ..SimOptions::default()
        },
    );
    let free = swing(plain, SimOptions::default());
    assert!(largest_difference(&off, &free) < SAME);
    // Damping and friction take energy out: the free swing comes back further than the damped.
    let amplitude = |q: &[f64]| q[1500..].iter().fold(0.0, |m: f64, x| m.max(x.abs()));
    assert!(amplitude(&from_urdf) < amplitude(&free) - 0.05);
}

#[test]
fn a_zero_range_limit_is_no_hard_stop() {
    let model = pendulum_with(
        "revolute",
        "<limit lower=\"0\" upper=\"0\" effort=\"10\" velocity=\"10\"/>",
    );
    assert_eq!(model.lower_position_limit()[0], f64::NEG_INFINITY);
    assert_eq!(model.upper_position_limit()[0], f64::INFINITY);
    let q = swing(model, SimOptions::default());
    let lowest = q.iter().copied().fold(f64::INFINITY, f64::min);
    // From 0.5 rad at rest, the swing goes through 0 to about -0.5 rad.
    assert!(lowest < -0.3, "the shoulder stopped at {lowest} rad");
}
