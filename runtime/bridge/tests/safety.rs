//! The safety contract rung by rung: the watchdog ladder, the stops and every clamp.

use sot_bridge::message::{Command, JointLimits, Mode, Watchdog};
use sot_bridge::safety::{Cause, FallbackGains, Rung, Safety};

const WATCHDOG: Watchdog = Watchdog {
    repeat: 3,
    hold: 4,
    damp: 5,
};

fn limits() -> Vec<JointLimits> {
    (0..2)
        .map(|i| JointLimits {
            name: format!("j{i}"),
            q_min: -1.0,
            q_max: 1.0,
            v_max: 2.0,
            tau_max: 10.0,
        })
        .collect()
}

fn safety() -> Safety {
    let gains = FallbackGains {
        hold_kp: vec![100.0; 2],
        hold_kd: vec![10.0; 2],
        damp_kd: vec![3.0; 2],
    };
    let mut safety = Safety::new(limits(), WATCHDOG, gains);
    safety.start(&[0.1, -0.2]);
    safety
}

fn torque_command(tick: u64, tau: [f64; 2]) -> Command {
    let mut command = Command::new(2);
    command.tick = tick;
    command.tau.copy_from_slice(&tau);
    command
}

fn torque(safety: &mut Safety, q: [f64; 2], v: [f64; 2]) -> [f64; 2] {
    let mut tau = [0.0; 2];
    safety.torque(&q, &v, 0.0, &mut tau);
    tau
}

#[test]
fn before_the_first_command_the_start_posture_is_held() {
    let mut s = safety();
    assert_eq!(s.rung(), Rung::Active);
    let tau = torque(&mut s, [0.05, -0.15], [0.0, 0.0]);
    assert!((tau[0] - 100.0 * 0.05).abs() < 1e-12 && (tau[1] - 100.0 * -0.05).abs() < 1e-12);
}

#[test]
fn a_fresh_command_is_applied_as_its_law_says() {
    let mut s = safety();
    let mut c = torque_command(0, [1.0, -1.0]);
    c.mode = Mode::Mixed;
    c.kp = vec![0.0, 20.0];
    c.kd = vec![0.0, 2.0];
    c.q_ref = vec![0.0, 0.5];
    c.v_ref = vec![0.0, 0.1];
    assert!(s.offer(&c, 0));
    assert_eq!(s.settle(0, &[0.0, 0.0]), None);
    let tau = torque(&mut s, [0.0, 0.4], [0.0, 0.0]);
    assert_eq!(tau[0], 1.0);
    assert!((tau[1] - (-1.0 + 20.0 * 0.1 + 2.0 * 0.1)).abs() < 1e-12);
    // Within the period, the position reference moves at the velocity reference.
    let mut later = [0.0; 2];
    s.torque(&[0.0, 0.4], &[0.0, 0.0], 0.004, &mut later);
    assert_eq!(later[0], 1.0);
    assert!((later[1] - (-1.0 + 20.0 * (0.1 + 0.1 * 0.004) + 2.0 * 0.1)).abs() < 1e-12);
}

#[test]
fn the_watchdog_repeats_then_holds_then_damps_then_disables() {
    let mut s = safety();
    assert!(s.offer(&torque_command(0, [2.0, 3.0]), 0));
    s.settle(0, &[0.0, 0.0]);
    let q = [0.3, -0.4];
    let mut rungs = Vec::new();
    for tick in 1..=20 {
        if let Some(t) = s.settle(tick, &q) {
            rungs.push((t.tick, t.to, t.cause));
        }
        if s.rung() == Rung::Repeat {
            assert_eq!(
                torque(&mut s, q, [0.0; 2]),
                [2.0, 3.0],
                "the last command repeated"
            );
        }
        if s.rung() == Rung::Hold {
            let tau = torque(&mut s, [0.35, -0.4], [0.1, 0.0]);
            assert!(
                (tau[0] - (100.0 * -0.05 - 1.0)).abs() < 1e-12,
                "held at the entry posture"
            );
        }
        if s.rung() == Rung::Damp {
            assert_eq!(torque(&mut s, q, [1.0, -2.0]), [-3.0, 6.0]);
        }
        if s.rung() == Rung::Disabled {
            assert_eq!(torque(&mut s, q, [1.0, -2.0]), [0.0, 0.0]);
        }
    }
    let w = Some(Cause::Watchdog);
    assert_eq!(
        rungs,
        vec![
            (1, Rung::Repeat, None),
            (4, Rung::Hold, w),
            (8, Rung::Damp, w),
            (13, Rung::Disabled, w),
        ]
    );
    assert_eq!(s.entries[Rung::Hold as usize], 1);
    assert!(s.is_disabled());
}

#[test]
fn a_command_within_the_repeat_rung_recovers_but_not_after_it() {
    let mut s = safety();
    s.settle(0, &[0.0; 2]);
    assert_eq!(s.rung(), Rung::Repeat);
    assert!(s.offer(&torque_command(1, [0.0; 2]), 1));
    s.settle(1, &[0.0; 2]);
    assert_eq!(s.rung(), Rung::Active);
    for tick in 2..=5 {
        s.settle(tick, &[0.0; 2]);
    }
    assert_eq!(s.rung(), Rung::Hold);
    assert!(!s.offer(&torque_command(6, [5.0; 2]), 6));
    assert_eq!(s.ignored, 1);
    s.settle(6, &[0.0; 2]);
    assert_eq!(s.rung(), Rung::Hold, "the ladder never climbs back");
}

#[test]
fn late_commands_are_dropped_and_counted() {
    let mut s = safety();
    assert!(!s.offer(&torque_command(3, [1.0; 2]), 5));
    assert_eq!(s.late, 1);
    assert_eq!(s.settle(5, &[0.0; 2]).map(|t| t.to), Some(Rung::Repeat));
}

#[test]
fn a_clean_stop_holds_then_damps_then_disables() {
    let mut s = safety();
    let t = s.stop(0, &[0.5, 0.5]).unwrap();
    assert_eq!((t.to, t.cause), (Rung::Hold, Some(Cause::CleanStop)));
    let mut seen = vec![s.rung()];
    for tick in 1..=12 {
        s.settle(tick, &[0.0; 2]);
        if seen.last() != Some(&s.rung()) {
            seen.push(s.rung());
        }
    }
    assert_eq!(seen, vec![Rung::Hold, Rung::Damp, Rung::Disabled]);
    assert!(!s.offer(&torque_command(13, [1.0; 2]), 13));
}

#[test]
fn an_emergency_stop_damps_at_once() {
    let mut s = safety();
    s.stop(0, &[0.0; 2]);
    let t = s.estop(1, &[0.0; 2]).unwrap();
    assert_eq!(
        (t.from, t.to, t.cause),
        (Rung::Hold, Rung::Damp, Some(Cause::EStop))
    );
    assert_eq!(torque(&mut s, [0.0; 2], [1.0, 1.0]), [-3.0, -3.0]);
    assert!(s.estop(2, &[0.0; 2]).is_none(), "already damping");
}

#[test]
fn rungs_of_zero_length_are_skipped() {
    let gains = FallbackGains {
        hold_kp: vec![1.0; 2],
        hold_kd: vec![1.0; 2],
        damp_kd: vec![1.0; 2],
    };
    let watchdog = Watchdog {
        repeat: 0,
        hold: 0,
        damp: 2,
    };
    let mut s = Safety::new(limits(), watchdog, gains);
    s.start(&[0.0; 2]);
    assert_eq!(s.settle(0, &[0.0; 2]).map(|t| t.to), Some(Rung::Damp));
}

#[test]
fn torques_are_clamped_to_the_effort_limit_and_counted() {
    let mut s = safety();
    s.offer(&torque_command(0, [50.0, -5.0]), 0);
    s.settle(0, &[0.0; 2]);
    assert_eq!(torque(&mut s, [0.0; 2], [0.0; 2]), [10.0, -5.0]);
    assert_eq!(s.clamps.torque, 1);
}

#[test]
fn position_references_and_outward_torques_are_clamped_and_counted() {
    let mut s = safety();
    let mut c = torque_command(0, [0.0, 4.0]);
    c.mode = Mode::Position;
    c.kp = vec![10.0, 10.0];
    c.kd = vec![1.0, 1.0];
    c.q_ref = vec![3.0, 1.2];
    assert!(s.offer(&c, 0));
    assert_eq!(s.clamps.position, 2);
    assert_eq!(s.last_command().q_ref, vec![1.0, 1.0]);
    s.settle(0, &[0.0; 2]);
    // The second joint is beyond its upper limit and its torque pushes further out.
    let tau = torque(&mut s, [0.5, 1.1], [0.0, 0.0]);
    assert_eq!(tau, [5.0, 0.0]);
    assert_eq!(s.clamps.position, 3);
}

#[test]
fn velocity_references_and_overspeed_are_clamped_and_counted() {
    let mut s = safety();
    let mut c = torque_command(0, [1.0, 1.0]);
    c.mode = Mode::Position;
    c.kp = vec![1.0, 1.0];
    c.v_ref = vec![5.0, 0.0];
    s.offer(&c, 0);
    assert_eq!(s.clamps.velocity, 1);
    assert_eq!(s.last_command().v_ref[0], 2.0);
    s.settle(0, &[0.0; 2]);
    let tau = torque(&mut s, [0.0; 2], [0.0, 3.0]);
    assert_eq!(tau[1], -9.0, "a joint over its speed limit is damped");
    assert_eq!(s.clamps.velocity, 2);
}
