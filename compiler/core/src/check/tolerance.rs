//! Checks of a task's `tolerance:`: a distance, an angle or both, by the task's feature.

use sot_lang::ast::{Expr, ExprKind};
use sot_lang::units::Dimension;
use sot_schedule::Tolerance;

use super::error::CheckError;
use super::types::{TaskKind, Ty};
use super::Checker;

/// Which measures a task kind's tolerance may state.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Measures {
    /// A distance only.
    Distance,
    /// An angle only.
    Angle,
    /// A distance, an angle, or both.
    Either,
    /// None: the task regularises the motion.
    None,
}

impl Measures {
    fn of(kind: TaskKind) -> Measures {
        match kind {
            TaskKind::Com | TaskKind::Position => Measures::Distance,
            TaskKind::Orientation | TaskKind::Gaze | TaskKind::Posture => Measures::Angle,
            TaskKind::Placement => Measures::Either,
            TaskKind::AngularMomentum | TaskKind::Force => Measures::None,
        }
    }

    fn expected(self) -> &'static str {
        match self {
            Measures::Distance => "a distance like `1 cm`",
            Measures::Angle => "an angle like `2 deg`",
            Measures::Either => "a distance, an angle, or both like `(1 cm, 2 deg)`",
            Measures::None => "nothing",
        }
    }

    fn help(self) -> String {
        match self {
            Measures::Distance => "write a distance, e.g. `tolerance: 1 cm`".to_string(),
            Measures::Angle => "write an angle, e.g. `tolerance: 2 deg`".to_string(),
            Measures::Either => {
                "write a distance, an angle, or one of each, e.g. `tolerance: (1 cm, 2 deg)`"
                    .to_string()
            }
            Measures::None => String::new(),
        }
    }
}

impl Checker<'_> {
    /// Checks the `tolerance:` of a task of `kind` and returns it in SI units; `None` after an
    /// error (reported) or when a value is not known.
    pub(crate) fn tolerance(&mut self, kind: TaskKind, expr: &Expr) -> Option<Tolerance> {
        let measures = Measures::of(kind);
        let items: Vec<&Expr> = match &expr.kind {
            ExprKind::Tuple(items) => items.iter().collect(),
            _ => vec![expr],
        };
        let mismatch = |found: String| CheckError::ToleranceMismatch {
            kind: kind.name().to_string(),
            expected: measures.expected().to_string(),
            found,
            span: expr.span,
            help: measures.help(),
        };
        if measures == Measures::None {
            self.problems.push(CheckError::ToleranceWithoutMeasure {
                kind: kind.name().to_string(),
                span: expr.span,
            });
            return None;
        }
        if items.len() > 2 || (items.len() == 2 && measures != Measures::Either) {
            self.problems
                .push(mismatch(format!("a tuple of {} values", items.len())));
            return None;
        }
        let mut tolerance = Tolerance {
            distance: None,
            angle: None,
        };
        let mut known = true;
        for item in items {
            let value = self.infer(item);
            let dimension = match value.ty {
                Ty::Quantity(dimension) => dimension,
                Ty::Unknown => return None,
                other => {
                    let found = match other {
                        Ty::Vector(..) => "a tuple".to_string(),
                        _ => format!("`{}`", self.text_of(item)),
                    };
                    self.problems.push(mismatch(found));
                    return None;
                }
            };
            let slot = match (dimension, measures) {
                (Dimension::LENGTH, Measures::Distance | Measures::Either) => {
                    &mut tolerance.distance
                }
                (Dimension::ANGLE, Measures::Angle | Measures::Either) => &mut tolerance.angle,
                _ => {
                    self.problems.push(mismatch(dimension.describe()));
                    return None;
                }
            };
            if slot.is_some() {
                let two = if dimension == Dimension::LENGTH {
                    "two distances"
                } else {
                    "two angles"
                };
                self.problems.push(mismatch(two.to_string()));
                return None;
            }
            let example = if dimension == Dimension::LENGTH {
                "tolerance: 1 cm"
            } else {
                "tolerance: 2 deg"
            };
            match value.constant() {
                Some(constant) if constant > 0.0 => *slot = Some(constant),
                Some(_) => {
                    self.positive(&value, item.span, "a tolerance", example, false);
                    return None;
                }
                None => known = false,
            }
        }
        known.then_some(tolerance)
    }

    /// The source text of an expression, for a message.
    fn text_of(&self, expr: &Expr) -> String {
        let _ = self;
        match &expr.kind {
            ExprKind::Path(path) => path
                .iter()
                .map(|p| p.name.as_str())
                .collect::<Vec<_>>()
                .join("::"),
            _ => "this value".to_string(),
        }
    }
}
