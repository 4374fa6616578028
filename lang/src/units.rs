//! Physical units and dimensions: the units a quantity can be written in and their SI scale.
//!
//! Angles are a dimension of their own (unlike in SI), so that `5 cm + 30 deg` is an error.

use std::fmt;

use crate::span::Span;

/// The exponents of the base dimensions of a quantity.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Dimension {
    /// Exponent of length (m).
    pub length: i8,
    /// Exponent of mass (kg).
    pub mass: i8,
    /// Exponent of time (s).
    pub time: i8,
    /// Exponent of angle (rad).
    pub angle: i8,
}

impl Dimension {
    /// A plain number.
    pub const NONE: Dimension = Dimension::new(0, 0, 0, 0);
    /// A length, in m.
    pub const LENGTH: Dimension = Dimension::new(1, 0, 0, 0);
    /// A mass, in kg.
    pub const MASS: Dimension = Dimension::new(0, 1, 0, 0);
    /// A duration, in s.
    pub const TIME: Dimension = Dimension::new(0, 0, 1, 0);
    /// An angle, in rad.
    pub const ANGLE: Dimension = Dimension::new(0, 0, 0, 1);
    /// A frequency, in Hz.
    pub const FREQUENCY: Dimension = Dimension::new(0, 0, -1, 0);
    /// A force, in N.
    pub const FORCE: Dimension = Dimension::new(1, 1, -2, 0);
    /// A torque, in Nm.
    pub const TORQUE: Dimension = Dimension::new(2, 1, -2, 0);
    /// A linear velocity, in m/s.
    pub const VELOCITY: Dimension = Dimension::new(1, 0, -1, 0);
    /// An angular velocity, in rad/s.
    pub const ANGULAR_VELOCITY: Dimension = Dimension::new(0, 0, -1, 1);
    /// A torque rate, in Nm/s.
    pub const TORQUE_RATE: Dimension = Dimension::new(2, 1, -3, 0);

    /// Creates a dimension from its exponents of length, mass, time and angle.
    pub const fn new(length: i8, mass: i8, time: i8, angle: i8) -> Self {
        Dimension {
            length,
            mass,
            time,
            angle,
        }
    }

    /// The dimension of a product.
    pub fn times(self, other: Dimension) -> Dimension {
        Dimension::new(
            self.length.saturating_add(other.length),
            self.mass.saturating_add(other.mass),
            self.time.saturating_add(other.time),
            self.angle.saturating_add(other.angle),
        )
    }

    /// The dimension of a quotient.
    pub fn divided_by(self, other: Dimension) -> Dimension {
        Dimension::new(
            self.length.saturating_sub(other.length),
            self.mass.saturating_sub(other.mass),
            self.time.saturating_sub(other.time),
            self.angle.saturating_sub(other.angle),
        )
    }

    /// The dimension raised to an integer power.
    pub fn powi(self, exponent: i8) -> Dimension {
        Dimension::new(
            self.length.saturating_mul(exponent),
            self.mass.saturating_mul(exponent),
            self.time.saturating_mul(exponent),
            self.angle.saturating_mul(exponent),
        )
    }

    /// A phrase naming the dimension, e.g. "a length".
    pub fn describe(self) -> String {
        match NAMED.iter().find(|named| named.0 == self) {
            Some((_, name, _)) => (*name).to_string(),
            None => format!("a quantity in {self}"),
        }
    }

    /// A plural noun for quantities of this dimension, e.g. "lengths".
    pub fn plural(self) -> String {
        let plural = match self {
            Dimension::NONE => "plain numbers",
            Dimension::LENGTH => "lengths",
            Dimension::MASS => "masses",
            Dimension::TIME => "durations",
            Dimension::ANGLE => "angles",
            Dimension::FREQUENCY => "frequencies",
            Dimension::FORCE => "forces",
            Dimension::TORQUE => "torques",
            Dimension::VELOCITY => "velocities",
            Dimension::ANGULAR_VELOCITY => "angular velocities",
            Dimension::TORQUE_RATE => "torque rates",
            _ => return format!("quantities in {self}"),
        };
        plural.to_string()
    }

    /// An example quantity of this dimension, e.g. `5 cm`, when it has a common unit.
    pub fn example(self) -> Option<&'static str> {
        NAMED
            .iter()
            .find(|named| named.0 == self)
            .map(|named| named.2)
    }
}

/// Dimensions with a name and an example, for messages.
const NAMED: &[(Dimension, &str, &str)] = &[
    (Dimension::NONE, "a plain number", "0.8"),
    (Dimension::LENGTH, "a length", "5 cm"),
    (Dimension::MASS, "a mass", "2 kg"),
    (Dimension::TIME, "a duration", "200 ms"),
    (Dimension::ANGLE, "an angle", "30 deg"),
    (Dimension::FREQUENCY, "a frequency", "2 Hz"),
    (Dimension::FORCE, "a force", "50 N"),
    (Dimension::TORQUE, "a torque", "10 Nm"),
    (Dimension::VELOCITY, "a velocity", "0.5 m/s"),
    (
        Dimension::ANGULAR_VELOCITY,
        "an angular velocity",
        "2 rad/s",
    ),
    (Dimension::TORQUE_RATE, "a torque rate", "1500 Nm/s"),
];

impl fmt::Display for Dimension {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts = [
            ("m", self.length),
            ("kg", self.mass),
            ("s", self.time),
            ("rad", self.angle),
        ];
        let mut wrote = false;
        for (symbol, exponent) in parts {
            if exponent == 0 {
                continue;
            }
            if wrote {
                f.write_str(" ")?;
            }
            wrote = true;
            if exponent == 1 {
                write!(f, "{symbol}")?;
            } else {
                write!(f, "{symbol}^{exponent}")?;
            }
        }
        if !wrote {
            f.write_str("1")?;
        }
        Ok(())
    }
}

impl fmt::Debug for Dimension {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[{self}]")
    }
}

/// A unit written after a number, e.g. `cm` or `rad/s`.
#[derive(Clone, Debug, PartialEq)]
pub struct Unit {
    /// The unit as written.
    pub text: String,
    /// The factor from this unit to SI (with rad for angles).
    pub scale: f64,
    /// The dimension of the unit.
    pub dimension: Dimension,
    /// Where the unit is written.
    pub span: Span,
}

/// The unit symbols a piece may use: symbol, SI scale and dimension.
pub const UNIT_SYMBOLS: &[(&str, f64, Dimension)] = &[
    ("s", 1.0, Dimension::TIME),
    ("ms", 1e-3, Dimension::TIME),
    ("m", 1.0, Dimension::LENGTH),
    ("cm", 1e-2, Dimension::LENGTH),
    ("mm", 1e-3, Dimension::LENGTH),
    ("rad", 1.0, Dimension::ANGLE),
    ("deg", std::f64::consts::PI / 180.0, Dimension::ANGLE),
    ("N", 1.0, Dimension::FORCE),
    ("Nm", 1.0, Dimension::TORQUE),
    ("kg", 1.0, Dimension::MASS),
    ("Hz", 1.0, Dimension::FREQUENCY),
];

/// Why a unit text is not a unit.
#[derive(Clone, Debug, PartialEq)]
pub struct UnknownUnit {
    /// The unknown symbol.
    pub symbol: String,
    /// Its byte offset within the unit text.
    pub offset: usize,
}

/// Parses a unit text such as `cm`, `rad/s` or `m/s^2`.
pub fn parse_unit(text: &str, span: Span) -> Result<Unit, UnknownUnit> {
    let mut scale = 1.0;
    let mut dimension = Dimension::NONE;
    let mut offset = 0;
    for (index, atom) in text.split('/').enumerate() {
        let (symbol, exponent) = match atom.split_once('^') {
            Some((symbol, exponent)) => (symbol, exponent.parse::<i8>().unwrap_or(1)),
            None => (atom, 1),
        };
        let Some(&(_, atom_scale, atom_dimension)) =
            UNIT_SYMBOLS.iter().find(|unit| unit.0 == symbol)
        else {
            return Err(UnknownUnit {
                symbol: symbol.to_string(),
                offset,
            });
        };
        let atom_scale = atom_scale.powi(i32::from(exponent));
        let atom_dimension = atom_dimension.powi(exponent);
        if index == 0 {
            scale *= atom_scale;
            dimension = dimension.times(atom_dimension);
        } else {
            scale /= atom_scale;
            dimension = dimension.divided_by(atom_dimension);
        }
        offset += atom.len() + 1;
    }
    Ok(Unit {
        text: text.to_string(),
        scale,
        dimension,
        span,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compound_units_combine_scale_and_dimension() {
        let unit = parse_unit("cm/s^2", Span::default()).expect("a valid unit");
        assert_eq!(unit.dimension, Dimension::new(1, 0, -2, 0));
        assert!((unit.scale - 0.01).abs() < 1e-15);
        let unit = parse_unit("deg/s", Span::default()).expect("a valid unit");
        assert_eq!(unit.dimension, Dimension::ANGULAR_VELOCITY);
    }

    #[test]
    fn an_unknown_symbol_is_reported_with_its_offset() {
        let error = parse_unit("m/hr", Span::default()).expect_err("not a unit");
        assert_eq!(error.symbol, "hr");
        assert_eq!(error.offset, 2);
    }
}
