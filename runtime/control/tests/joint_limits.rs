//! The bounds a joint position limit puts on `q̈`: the tighter of the seed paper's one-step
//! Taylor bounds and the velocity damper, which never binds away from the limit; near it, which leaves the joint a next
//! velocity proportional to the distance left; and the Taylor bounds alone where the two
//! disagree. The physical effect (no torque jump when a joint meets its limit) is judged in the
//! simulator by `tests/tests/walking.rs` and `tests/tests/public_robots.rs`.

use sot_control::controller::limits::{position_bounds, JOINT_LIMIT_APPROACH_RATE};

const DT: f64 = 0.005;
const LOWER: f64 = -0.5;
const UPPER: f64 = 1.0;

/// The one-step Taylor bounds on `q̈` (seed paper, eq. 8), written out independently.
fn taylor(q: f64, v: f64) -> (f64, f64) {
    let next = q + DT * v;
    (
        2.0 * (LOWER - next) / (DT * DT),
        2.0 * (UPPER - next) / (DT * DT),
    )
}

/// The velocity damper's bounds on `q̈`, written out independently.
fn damper(q: f64, v: f64) -> (f64, f64) {
    let rate = JOINT_LIMIT_APPROACH_RATE;
    ((rate * (LOWER - q) - v) / DT, (rate * (UPPER - q) - v) / DT)
}

/// Accelerations a humanoid's controller asks of a joint stay far below this (rad/s²).
const HUMANOID_ACCELERATION: f64 = 200.0;

#[test]
fn away_from_the_limits_the_bounds_never_bind() {
    for (q, v) in [
        (0.0_f64, 0.0_f64),
        (0.2, 1.0),
        (0.5, -2.0),
        (0.7, 0.5),
        (-0.2, -0.5),
    ] {
        let room = JOINT_LIMIT_APPROACH_RATE * (UPPER - q).min(q - LOWER);
        assert!(
            2.0 * v.abs() < room,
            "the case ({q}, {v}) is away from the limits"
        );
        let (lower, upper) = position_bounds(LOWER, UPPER, q, v, DT);
        let (t, d) = (taylor(q, v), damper(q, v));
        assert_eq!((lower, upper), (t.0.max(d.0), t.1.min(d.1)), "q {q}, v {v}");
        assert!(
            lower < -HUMANOID_ACCELERATION && upper > HUMANOID_ACCELERATION,
            "q {q}, v {v}: {lower} to {upper}"
        );
    }
}

#[test]
fn near_a_limit_the_next_velocity_is_at_most_the_rate_times_the_distance() {
    // 2 cm from the upper limit at 0.4 rad/s: the Taylor bound lets it go on, the damper
    // brakes it to 10/s x 0.02 rad = 0.2 rad/s over the next cycle.
    let (q, v) = (UPPER - 0.02, 0.4);
    let (lower, upper) = position_bounds(LOWER, UPPER, q, v, DT);
    assert!(upper < taylor(q, v).1, "the damper is the tighter bound");
    let next_velocity = v + DT * upper;
    let allowed = JOINT_LIMIT_APPROACH_RATE * (UPPER - q);
    assert!(
        (next_velocity - allowed).abs() < 1e-12,
        "{next_velocity} against {allowed}"
    );
    // Braking from 0.4 to 0.2 rad/s in one cycle is 40 rad/s²; stopping at the limit in one
    // cycle from 0.4 rad/s, as the Taylor bound would once the joint is there, is 160 rad/s².
    assert!(upper > -50.0 && lower < upper);
    // Moving away from the limit is left free.
    let (_, upper_away) = position_bounds(LOWER, UPPER, q, -0.4, DT);
    assert!(-0.4 + DT * upper_away > 0.0);
}

#[test]
fn where_damper_and_taylor_disagree_the_taylor_bounds_are_kept() {
    // At the lower limit, rushing at it: stopping within one cycle (the Taylor lower bound)
    // asks for more than the damper's upper bound allows, so the Taylor bounds stand alone.
    let (q, v) = (LOWER, -20.0);
    assert_eq!(position_bounds(LOWER, UPPER, q, v, DT), taylor(q, v));
    // Past a limit: the damper would pull the joint back slowly, the Taylor bound at once.
    let (q, v) = (UPPER + 0.01, 0.0);
    let (lower, upper) = position_bounds(LOWER, UPPER, q, v, DT);
    assert!(lower <= upper);
    assert_eq!(upper, taylor(q, v).1);
}

#[test]
fn a_joint_braked_by_the_damper_never_passes_its_limit() {
    // A joint coasting at 1 rad/s into its upper limit, braked only as the bound demands: the
    // position stays below the limit and the braking stays gentle.
    let (mut q, mut v) = (0.0, 1.0);
    let mut worst: f64 = 0.0;
    for _ in 0..2_000 {
        let (_, upper) = position_bounds(LOWER, UPPER, q, v, DT);
        let a = upper.min(0.0);
        worst = worst.max(a.abs());
        q += DT * v + 0.5 * DT * DT * a;
        v += DT * a;
        assert!(q <= UPPER + 1e-12, "passed the limit: {q}");
    }
    assert!(UPPER - q < 1e-3, "it reached the limit: {q}");
    // 1 rad/s braked over about 1/rate: some 10 rad/s², never the one-cycle stop (200 rad/s²).
    assert!(worst < 15.0, "largest acceleration {worst} rad/s²");
}
