//! The bounds a joint position or velocity limit puts on `q̈`. Position: the tighter of the
//! seed paper's one-step Taylor bounds and a damper of second order, which leaves a joint in the
//! middle of its range free, near a limit lets the velocity margin `w = λ (upper − q) − q̇`
//! shrink by at most `κ δt` of itself per cycle, and gives way to the Taylor bounds where the
//! two disagree. Velocity: the velocity approaches its limit at the rate `κ`, so the bound on
//! `q̈` never drops to zero in one cycle. The physical effect (no torque jump when a joint meets
//! its limit) is judged in the simulator by `tests/tests/walking.rs`, `tests/tests/scenarios.rs`
//! and `tests/tests/public_robots.rs`.

use sot_control::controller::limits::{
    position_bounds, velocity_bounds, JOINT_LIMIT_APPROACH_RATE, VELOCITY_BOUND_APPROACH_RATE,
};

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

/// The damper's bounds on `q̈`, written out independently: `ẇ ≥ −κ w` for the velocity margin
/// `w = λ (upper − q) − q̇` (and `λ (q − lower) + q̇` below).
fn damper(q: f64, v: f64) -> (f64, f64) {
    let (l, k) = (JOINT_LIMIT_APPROACH_RATE, VELOCITY_BOUND_APPROACH_RATE);
    let w_upper = l * (UPPER - q) - v;
    let w_lower = l * (q - LOWER) + v;
    (-k * w_lower - l * v, k * w_upper - l * v)
}

/// What a humanoid's whole-body controller asks of a joint in the middle of its range, at
/// most (rad/s²): the damper must leave it free there.
const HUMANOID_ACCELERATION: f64 = 50.0;

#[test]
fn in_the_middle_of_the_range_the_bounds_leave_the_joint_free() {
    // At rest or moving slowly, at least a quarter of a radian from both limits.
    for (q, v) in [
        (0.25_f64, 0.0_f64),
        (0.2, 0.1),
        (0.3, -0.1),
        (0.5, -0.2),
        (0.0, 0.2),
    ] {
        assert!((UPPER - q).min(q - LOWER) >= 0.25 - 1e-12, "({q}, {v})");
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
fn near_a_limit_the_velocity_margin_shrinks_by_at_most_kappa_dt_per_cycle() {
    // 2 cm from the upper limit at 0.1 rad/s: the allowed velocity is 10/s x 0.02 rad =
    // 0.2 rad/s, a margin of 0.1 rad/s; at the damper's bound, the next margin is (1 − κ δt)
    // of it.
    let (q, v) = (UPPER - 0.02, 0.1);
    let (lower, upper) = position_bounds(LOWER, UPPER, q, v, DT);
    assert!(upper < taylor(q, v).1, "the damper is the tighter bound");
    let margin = |q: f64, v: f64| JOINT_LIMIT_APPROACH_RATE * (UPPER - q) - v;
    let (q_next, v_next) = (q + DT * v, v + DT * upper);
    let expected = (1.0 - VELOCITY_BOUND_APPROACH_RATE * DT) * margin(q, v);
    assert!(
        (margin(q_next, v_next) - expected).abs() < 1e-12,
        "{} against {expected}",
        margin(q_next, v_next)
    );
    // Faster than the allowance (0.4 rad/s, a margin of −0.2 rad/s): a gentle brake of
    // 8 rad/s², where stopping at the limit within one cycle would take 160 rad/s².
    let (_, upper) = position_bounds(LOWER, UPPER, q, 0.4, DT);
    assert!((-10.0..0.0).contains(&upper) && lower < upper, "{upper}");
    // Moving away from the limit: speeding away is left free, and turning back towards it
    // is allowed more than coming on towards it.
    let (lower_away, upper_away) = position_bounds(LOWER, UPPER, q, -0.4, DT);
    assert!(lower_away < -HUMANOID_ACCELERATION, "{lower_away}");
    assert!(upper_away > upper + 10.0, "{upper_away}");
}

#[test]
fn a_joint_driven_onto_its_velocity_limit_slows_its_acceleration_without_a_jump() {
    // A joint asked for 30 rad/s² from rest, with a velocity limit of 2 rad/s: the bound takes
    // the acceleration down by at most κ δt of it per cycle, and the velocity never passes
    // the limit. The one-step bound `(upper − q̇)/δt` would let it accelerate at 30 rad/s² to
    // 1.95 rad/s, then cut it to 10 rad/s², then to zero in the next cycle. From rest the
    // bound allows κ times the limit, 40 rad/s² here.
    let (limit, demand) = (2.0, 30.0);
    assert!(velocity_bounds(-limit, limit, 0.0).1 > demand);
    let (mut v, mut previous): (f64, f64) = (0.0, demand);
    let mut largest_step: f64 = 0.0;
    for _ in 0..400 {
        let (lower, upper) = velocity_bounds(-limit, limit, v);
        assert!(lower < upper);
        let a = demand.min(upper);
        largest_step = largest_step.max((a - previous).abs());
        previous = a;
        v += DT * a;
        assert!(v <= limit, "passed the limit: {v}");
    }
    assert!(limit - v < 1e-3, "it reached the limit: {v}");
    let bound = VELOCITY_BOUND_APPROACH_RATE * DT * demand;
    assert!(
        largest_step <= bound + 1e-9,
        "the acceleration stepped by {largest_step} rad/s² (at most {bound})"
    );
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
