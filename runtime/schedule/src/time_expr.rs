//! Evaluation of time expressions with their derivatives, by recursion over the expression.

use std::f64::consts::TAU;

use super::blend::min_jerk_ramp;
use super::jet::Jet;
use super::reference::{RampLaw, TimeExpr};

impl TimeExpr {
    /// The expression's value and derivatives at local time `tau`. Allocates nothing.
    pub fn eval(&self, tau: f64) -> Jet {
        match self {
            TimeExpr::Const { value } => Jet::constant(*value),
            TimeExpr::Time => Jet {
                value: tau,
                d1: 1.0,
                d2: 0.0,
            },
            TimeExpr::Sin {
                amplitude,
                frequency,
                phase,
            } => {
                // d/dτ A sin(ωτ + φ) = A ω cos(ωτ + φ); d² = −A ω² sin(ωτ + φ).
                let omega = TAU * frequency;
                let (sin, cos) = (omega * tau + phase).sin_cos();
                Jet {
                    value: amplitude * sin,
                    d1: amplitude * omega * cos,
                    d2: -amplitude * omega * omega * sin,
                }
            }
            TimeExpr::Ramp {
                start,
                duration,
                law,
            } => match law {
                RampLaw::MinJerk => min_jerk_ramp(*start, *duration, tau),
                RampLaw::Linear => {
                    let u = (tau - start) / duration;
                    if u <= 0.0 {
                        Jet::constant(0.0)
                    } else if u >= 1.0 {
                        Jet::constant(1.0)
                    } else {
                        Jet {
                            value: u,
                            d1: 1.0 / duration,
                            d2: 0.0,
                        }
                    }
                }
            },
            TimeExpr::Sum { terms } => terms
                .iter()
                .fold(Jet::constant(0.0), |sum, term| sum + term.eval(tau)),
            TimeExpr::Product { factors } => {
                factors.iter().fold(Jet::constant(1.0), |product, factor| {
                    product * factor.eval(tau)
                })
            }
        }
    }

    /// The nesting depth of the expression (1 for a leaf).
    pub fn depth(&self) -> usize {
        match self {
            TimeExpr::Sum { terms: children } | TimeExpr::Product { factors: children } => {
                1 + children.iter().map(TimeExpr::depth).max().unwrap_or(0)
            }
            _ => 1,
        }
    }
}
