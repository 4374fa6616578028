//! Values with their first and second time derivatives, combined by the chain and product rules.

use std::ops::{Add, Mul};

/// A scalar function of time sampled at one instant: its value and first two derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Jet {
    /// The value.
    pub value: f64,
    /// The first time derivative.
    pub d1: f64,
    /// The second time derivative.
    pub d2: f64,
}

impl Jet {
    /// A constant: zero derivatives.
    pub const fn constant(value: f64) -> Jet {
        Jet {
            value,
            d1: 0.0,
            d2: 0.0,
        }
    }

    /// The jet `1 − self`.
    pub fn complement(self) -> Jet {
        Jet {
            value: 1.0 - self.value,
            d1: -self.d1,
            d2: -self.d2,
        }
    }

    /// The jet scaled by a constant.
    pub fn scale(self, factor: f64) -> Jet {
        Jet {
            value: self.value * factor,
            d1: self.d1 * factor,
            d2: self.d2 * factor,
        }
    }
}

impl Add for Jet {
    type Output = Jet;

    fn add(self, other: Jet) -> Jet {
        Jet {
            value: self.value + other.value,
            d1: self.d1 + other.d1,
            d2: self.d2 + other.d2,
        }
    }
}

impl Mul for Jet {
    type Output = Jet;

    /// The product rule: `(fg)' = f'g + fg'`, `(fg)'' = f''g + 2f'g' + fg''`.
    fn mul(self, other: Jet) -> Jet {
        Jet {
            value: self.value * other.value,
            d1: self.d1 * other.value + self.value * other.d1,
            d2: self.d2 * other.value + 2.0 * self.d1 * other.d1 + self.value * other.d2,
        }
    }
}
