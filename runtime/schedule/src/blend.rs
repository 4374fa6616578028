//! The blend laws of the format: the minimum-jerk ramp, the activation of tasks and contacts, and
//! the decay that carries a reference's value, velocity and acceleration into a new one.

use super::contact::ForceBounds;
use super::jet::Jet;

/// The minimum-jerk law `s(u) = 10u³ − 15u⁴ + 6u⁵` on `u ∈ [0, 1]`, clamped outside, with its
/// derivatives with respect to `u` (Flash and Hogan, J. Neurosci. 1985, eq. 7 with zero boundary
/// velocity and acceleration).
pub fn min_jerk_unit(u: f64) -> Jet {
    if u <= 0.0 {
        return Jet::constant(0.0);
    }
    if u >= 1.0 {
        return Jet::constant(1.0);
    }
    let u2 = u * u;
    Jet {
        value: u2 * u * (10.0 + u * (-15.0 + 6.0 * u)),
        d1: 30.0 * u2 * (1.0 + u * (-2.0 + u)),
        d2: 60.0 * u * (1.0 + u * (-3.0 + 2.0 * u)),
    }
}

/// The minimum-jerk ramp from 0 at `start` to 1 at `start + duration`, as a function of time.
/// A zero duration is a step at `start`.
pub fn min_jerk_ramp(start: f64, duration: f64, t: f64) -> Jet {
    if duration <= 0.0 {
        return Jet::constant(if t >= start { 1.0 } else { 0.0 });
    }
    let unit = min_jerk_unit((t - start) / duration);
    Jet {
        value: unit.value,
        d1: unit.d1 / duration,
        d2: unit.d2 / (duration * duration),
    }
}

/// The quintic `h(τ)` on `[0, duration]` that starts with the value, velocity and acceleration of
/// `start` and comes to rest at zero with zero velocity and acceleration at `τ = duration`; zero
/// after, `start` itself before. Added to a new reference, it makes the switch from the previous
/// one continuous in position, velocity and acceleration (the quintic boundary-value problem of
/// Craig, *Introduction to Robotics*, 3rd ed. 2005, eqs. 7.18–7.19, with the end state at rest).
pub fn quintic_to_rest(start: Jet, duration: f64, tau: f64) -> Jet {
    if duration <= 0.0 || tau >= duration {
        return Jet::constant(0.0);
    }
    if tau <= 0.0 {
        return start;
    }
    let (p, v, a, d) = (start.value, start.d1, start.d2, duration);
    let c3 = (-20.0 * p - 12.0 * v * d - 3.0 * a * d * d) / (2.0 * d.powi(3));
    let c4 = (30.0 * p + 16.0 * v * d + 3.0 * a * d * d) / (2.0 * d.powi(4));
    let c5 = (-12.0 * p - 6.0 * v * d - a * d * d) / (2.0 * d.powi(5));
    let c2 = a / 2.0;
    let t = tau;
    Jet {
        value: p + t * (v + t * (c2 + t * (c3 + t * (c4 + t * c5)))),
        d1: v + t * (2.0 * c2 + t * (3.0 * c3 + t * (4.0 * c4 + t * 5.0 * c5))),
        d2: 2.0 * c2 + t * (6.0 * c3 + t * (12.0 * c4 + t * 20.0 * c5)),
    }
}

/// How present an item (task or contact) is during one phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Activation {
    /// Fully present: factor 1.
    Steady,
    /// Ramping in over `[start, start + duration]`: factor `s`.
    RampIn {
        /// The start of the ramp, in seconds.
        start: f64,
        /// The length of the ramp, in seconds.
        duration: f64,
    },
    /// Ramping out over `[start, start + duration]`: factor `1 − s`.
    RampOut {
        /// The start of the ramp, in seconds.
        start: f64,
        /// The length of the ramp, in seconds.
        duration: f64,
    },
}

impl Activation {
    /// The activation factor `α(t)` in `[0, 1]` with its derivatives.
    ///
    /// For a task, the runtime blends the desired feature acceleration as
    /// `ẍ_d = α ẍ* + (1 − α) ẍ₀`, where `ẍ₀` is the feature's acceleration under the previous
    /// cycle's solution, and scales its weight in the level by `α`.
    pub fn factor(&self, t: f64) -> Jet {
        match *self {
            Activation::Steady => Jet::constant(1.0),
            Activation::RampIn { start, duration } => min_jerk_ramp(start, duration, t),
            Activation::RampOut { start, duration } => {
                min_jerk_ramp(start, duration, t).complement()
            }
        }
    }

    /// The normal-force bounds of a contact with this activation at time `t`: both bounds are
    /// scaled by `α(t)`, so a released contact carries no force when it is dropped and a new
    /// contact takes its load gradually.
    pub fn force_bounds(&self, bounds: ForceBounds, t: f64) -> ForceBounds {
        let alpha = self.factor(t).value;
        ForceBounds {
            min: bounds.min * alpha,
            max: bounds.max * alpha,
        }
    }
}
