//! Type and dimension inference of expressions, with constant folding in SI units.

use sot_lang::ast::{BinaryOp, Expr, ExprKind, Keyframe};
use sot_lang::suggest::did_you_mean;
use sot_lang::units::Dimension;
use sot_lang::{Ident, Span};
use sot_schedule::TimeExpr;

use super::builtin::Builtin;
use super::error::CheckError;
use super::scalar::{add, mul, number};
use super::scope::DeclKind;
use super::typed::Meaning;
use super::types::{si_text, Known, Shape, Ty, Value};
use super::{Checker, LetState};

/// Names every piece can use without declaring them: `t` (the time) and `pi`.
pub const BUILTIN_NAMES: &[&str] = &["t", "pi"];

/// The interpolation kinds of a spline.
pub const INTERPOLATIONS: &[&str] = &["linear", "cubic", "min_jerk", "step"];

impl Checker<'_> {
    /// Infers the type of `expr` and computes its value where it needs no robot, reporting
    /// the problems found inside it; records both for the lowering.
    pub(crate) fn infer(&mut self, expr: &Expr) -> Value {
        let value = self.infer_kind(expr);
        self.typed.set_value(expr, &value);
        value
    }

    fn infer_kind(&mut self, expr: &Expr) -> Value {
        match &expr.kind {
            ExprKind::Quantity { value, unit, .. } => {
                let (scale, dimension) = unit
                    .as_ref()
                    .map_or((1.0, Dimension::NONE), |unit| (unit.scale, unit.dimension));
                Value::known(
                    Ty::Quantity(dimension),
                    Known::Scalar(number(value * scale)),
                )
            }
            ExprKind::String(_) => Value::of(Ty::Text),
            ExprKind::Initial => Value::of(Ty::Reference(Shape::Any)),
            ExprKind::Path(path) => self.path(expr, path),
            ExprKind::Field(base, name) => self.field(expr, base, name),
            ExprKind::Call(callee, arguments) => self.call(expr, callee, arguments),
            ExprKind::Tuple(items) => self.tuple(items),
            ExprKind::List(items) => {
                let values: Vec<Value> = items.iter().map(|item| self.infer(item)).collect();
                let element = values.first().map_or(Ty::Unknown, |value| value.ty.clone());
                Value::of(Ty::List(Box::new(element)))
            }
            ExprKind::Paren(inner) => self.infer(inner),
            ExprKind::Neg(inner) => {
                let value = self.infer(inner);
                let negated = |x: &TimeExpr| mul(number(-1.0), x.clone());
                match value.ty {
                    Ty::Quantity(_) | Ty::Vector(..) | Ty::Unknown => Value {
                        known: match &value.known {
                            Some(Known::Scalar(x)) => Some(Known::Scalar(negated(x))),
                            Some(Known::Vector(xs)) => {
                                Some(Known::Vector(xs.iter().map(negated).collect()))
                            }
                            _ => None,
                        },
                        ty: value.ty,
                    },
                    other => self.wrong_type("a number", &other, inner.span, None),
                }
            }
            ExprKind::Binary(lhs, op, rhs) => self.binary(lhs, *op, rhs),
            ExprKind::Range(lo, hi) => {
                let lower = self.infer(lo);
                let upper = self.infer(hi);
                match (&lower.ty, &upper.ty) {
                    (Ty::Quantity(a), Ty::Quantity(b)) if a == b => {
                        self.ordered_bounds(&lower, lo.span, &upper, hi.span, *a);
                        Value::of(Ty::Range(*a))
                    }
                    (Ty::Quantity(a), Ty::Quantity(b)) => {
                        self.mismatch("combine", *a, lo.span, *b, hi.span)
                    }
                    (Ty::Unknown, _) | (_, Ty::Unknown) => Value::unknown(),
                    (Ty::Quantity(_), other) => self.wrong_type("a quantity", other, hi.span, None),
                    (other, _) => self.wrong_type("a quantity", other, lo.span, None),
                }
            }
            ExprKind::Size(parts) => {
                // A size is an extent (a sole's length and width): each part positive, wherever
                // the size is written (`size:` itself, or a `let` that a stdlib contact uses).
                let value = self.tuple_checked(parts, true);
                match value.ty {
                    Ty::Vector(dimension, count) => Value {
                        ty: Ty::Size(dimension, count),
                        known: value.known,
                    },
                    other => Value::of(other),
                }
            }
            ExprKind::Spline {
                interpolation,
                keys,
            } => {
                self.spline_keys(interpolation.as_ref(), keys);
                for key in keys {
                    self.infer(&key.value);
                }
                Value::of(Ty::Reference(Shape::Any))
            }
        }
    }

    /// Reports a lower bound above an upper bound when both are constants.
    pub(crate) fn ordered_bounds(
        &mut self,
        lower: &Value,
        lower_span: Span,
        upper: &Value,
        upper_span: Span,
        dimension: Dimension,
    ) {
        if let (Some(lo), Some(hi)) = (lower.constant(), upper.constant()) {
            if lo > hi {
                self.problems.push(CheckError::InvertedBounds {
                    lower_span,
                    lower: si_text(lo, dimension),
                    upper_span,
                    upper: si_text(hi, dimension),
                });
            }
        }
    }

    /// Checks the interpolation kind and the key times of a spline.
    pub(crate) fn spline_keys(&mut self, interpolation: Option<&Ident>, keys: &[Keyframe]) {
        if let Some(kind) = interpolation {
            if !INTERPOLATIONS.contains(&kind.name.as_str()) {
                self.unknown_option("interpolation", kind, INTERPOLATIONS);
            }
        }
        let mut previous: Option<(f64, Span)> = None;
        for key in keys {
            let Some(time) = self.constant_time(&key.time, "a spline key time") else {
                continue;
            };
            if let Some((previous_time, previous_span)) = previous {
                if time <= previous_time {
                    self.problems.push(CheckError::UnorderedKeys {
                        span: key.time.span,
                        time: si_text(time, Dimension::TIME),
                        previous: previous_span,
                        previous_time: si_text(previous_time, Dimension::TIME),
                    });
                }
            }
            previous = Some((time, key.time.span));
        }
    }

    /// Reports an unknown word among `choices`.
    pub(crate) fn unknown_option(&mut self, what: &'static str, word: &Ident, choices: &[&str]) {
        let quoted: Vec<String> = choices.iter().map(|choice| format!("`{choice}`")).collect();
        let help = match did_you_mean(&word.name, choices.iter().copied()) {
            Some(best) => format!("did you mean `{best}`? choose one of {}", quoted.join(", ")),
            None => format!("choose one of {}", quoted.join(", ")),
        };
        self.problems.push(CheckError::UnknownOption {
            what,
            value: word.name.clone(),
            span: word.span,
            help,
        });
    }

    /// Infers a duration that must be a constant; returns it in seconds.
    pub(crate) fn constant_time(&mut self, expr: &Expr, what: &'static str) -> Option<f64> {
        let value = self.expect_dimension(expr, Dimension::TIME);
        if value.ty != Ty::Quantity(Dimension::TIME) {
            return None;
        }
        if value.constant().is_none() {
            self.problems.push(CheckError::NotConstant {
                what,
                span: expr.span,
            });
        }
        value.constant()
    }

    /// Infers `expr` and reports it unless it is a quantity of `dimension`.
    pub(crate) fn expect_dimension(&mut self, expr: &Expr, dimension: Dimension) -> Value {
        let value = self.infer(expr);
        let expected = match dimension.example() {
            Some(example) => format!("{} like `{example}`", dimension.describe()),
            None => dimension.describe(),
        };
        match &value.ty {
            Ty::Quantity(found) if *found == dimension => value,
            Ty::Unknown => value,
            Ty::Quantity(found) => {
                let help = match &expr.kind {
                    ExprKind::Quantity {
                        text, unit: None, ..
                    } if dimension != Dimension::NONE => {
                        let with_unit = si_text(text.parse().unwrap_or(0.0), dimension);
                        Some(format!("add a unit: `{with_unit}`"))
                    }
                    _ => None,
                };
                self.problems.push(CheckError::WrongDimension {
                    expected,
                    found: found.describe(),
                    span: expr.span,
                    help,
                });
                Value::unknown()
            }
            other => self.wrong_type(&expected, &other.clone(), expr.span, None),
        }
    }

    /// Reports a value of the wrong type and returns an unknown value.
    pub(crate) fn wrong_type(
        &mut self,
        expected: &str,
        found: &Ty,
        span: Span,
        help: Option<String>,
    ) -> Value {
        if *found != Ty::Unknown {
            self.problems.push(CheckError::WrongType {
                expected: expected.to_string(),
                found: found.describe(),
                span,
                help,
            });
        }
        Value::unknown()
    }

    fn mismatch(
        &mut self,
        verb: &'static str,
        left: Dimension,
        left_span: Span,
        right: Dimension,
        right_span: Span,
    ) -> Value {
        self.problems.push(CheckError::MismatchedDimensions {
            verb,
            left: left.describe(),
            right: right.describe(),
            left_span,
            right_span,
        });
        Value::unknown()
    }

    fn tuple(&mut self, items: &[Expr]) -> Value {
        self.tuple_checked(items, false)
    }

    /// [`Self::tuple`], reporting each constant item that is not positive when `positive`.
    fn tuple_checked(&mut self, items: &[Expr], positive: bool) -> Value {
        let mut dimension = None;
        for item in items {
            let value = self.infer(item);
            if positive {
                self.positive(&value, item.span, "a size's dimension", "13 cm", false);
            }
            match value.ty {
                Ty::Quantity(found) => match dimension {
                    None => dimension = Some((found, item.span)),
                    Some((first, first_span)) if first != found => {
                        return self.mismatch("combine", first, first_span, found, item.span);
                    }
                    Some(_) => {}
                },
                Ty::Unknown => return Value::unknown(),
                other => return self.wrong_type("a quantity", &other, item.span, None),
            }
        }
        let dimension = dimension.map_or(Dimension::NONE, |(dimension, _)| dimension);
        Value {
            ty: Ty::Vector(dimension, items.len()),
            known: self.typed.scalars(items).map(Known::Vector),
        }
    }

    fn path(&mut self, expr: &Expr, path: &[Ident]) -> Value {
        let first = &path[0];
        if path.len() == 1 {
            if let Some(Builtin::Joint(feature)) = Builtin::from_name(&first.name) {
                self.typed
                    .set_meaning(expr, Meaning::Builtin(Builtin::Joint(feature)));
                return Value::of(Ty::Feature(feature.dimension()));
            }
        }
        if let Some(decl) = self.scope.use_name(&first.name) {
            if path.len() == 1 {
                self.typed.set_meaning(expr, Meaning::Decl(decl.kind));
            }
            if path.len() > 1 {
                return match decl.kind {
                    DeclKind::Import => Value::unknown(),
                    kind => self.wrong_type(
                        "a module before `::`",
                        &Ty::Unknown,
                        first.span,
                        Some(format!("`{}` is {}", first.name, kind.describe())),
                    ),
                };
            }
            return match decl.kind {
                DeclKind::Let(index) => self.let_value(first, index),
                DeclKind::Robot => Value::of(Ty::Robot),
                DeclKind::Frame => Value::of(Ty::Frame),
                DeclKind::Contact => Value::of(Ty::Contact),
                DeclKind::Task(Some(kind)) => Value::of(Ty::Task(kind)),
                DeclKind::Task(None) | DeclKind::Import => Value::unknown(),
                DeclKind::Limit => Value::of(Ty::Limit),
                DeclKind::Stack => Value::of(Ty::Stack),
            };
        }
        if path.len() == 1 {
            match first.name.as_str() {
                "t" => {
                    self.typed.set_meaning(expr, Meaning::Time);
                    return Value::known(
                        Ty::Quantity(Dimension::TIME),
                        Known::Scalar(TimeExpr::Time),
                    );
                }
                "pi" => {
                    self.typed.set_meaning(expr, Meaning::Pi);
                    return Value::known(
                        Ty::Quantity(Dimension::NONE),
                        Known::Scalar(number(std::f64::consts::PI)),
                    );
                }
                _ => {}
            }
        }
        self.undefined(first, None);
        Value::unknown()
    }

    /// Reports an undefined name, suggesting a declared name of the wanted kind.
    pub(crate) fn undefined(&mut self, name: &Ident, wanted: Option<fn(DeclKind) -> bool>) {
        let candidates: Vec<&str> = self
            .scope
            .order
            .iter()
            .filter(|candidate| {
                wanted.is_none_or(|wanted| wanted(self.scope.decls[candidate.as_str()].kind))
            })
            .map(String::as_str)
            .chain(
                if wanted.is_none() { BUILTIN_NAMES } else { &[] }
                    .iter()
                    .copied(),
            )
            .collect();
        let help = match did_you_mean(&name.name, candidates.iter().copied()) {
            Some(best) => format!("did you mean `{best}`?"),
            None => format!(
                "declare `{}` in this piece, or import it with `use`",
                name.name
            ),
        };
        let help = Some(help);
        self.problems.push(CheckError::UndefinedName {
            name: name.name.clone(),
            span: name.span,
            help,
        });
    }

    /// The value of a `let`, inferred once; reports cycles.
    pub(crate) fn let_value(&mut self, name: &Ident, index: usize) -> Value {
        match self.lets.get(&name.name) {
            Some(LetState::Done(value)) => return value.clone(),
            Some(LetState::InProgress) => {
                self.problems.push(CheckError::CyclicDefinition {
                    name: name.name.clone(),
                    span: name.span,
                });
                return Value::unknown();
            }
            None => {}
        }
        self.lets.insert(name.name.clone(), LetState::InProgress);
        let piece = self.piece;
        let value = match &piece.items[index].kind {
            sot_lang::ast::ItemKind::Let(binding) => self.infer(&binding.value),
            _ => Value::unknown(),
        };
        self.lets
            .insert(name.name.clone(), LetState::Done(value.clone()));
        value
    }

    fn field(&mut self, expr: &Expr, base: &Expr, name: &Ident) -> Value {
        let base_value = self.infer(base);
        match (&base_value.ty, name.name.as_str()) {
            (Ty::Robot, "joints") => {
                self.typed.set_meaning(expr, Meaning::AllJoints);
                Value::of(Ty::Joints)
            }
            (Ty::Robot, "link" | "frame") => self.wrong_type(
                "a frame",
                &Ty::Robot,
                name.span,
                Some(format!(
                    "name the {} in a call: `.{}(\"name\")`",
                    name.name, name.name
                )),
            ),
            (Ty::Task(kind), "ref") => {
                self.typed.set_meaning(expr, Meaning::TaskRef);
                Value::of(Ty::Reference(super::reference_shape(*kind)))
            }
            (Ty::Task(_), "x" | "y" | "z") => Value::of(Ty::Feature(Dimension::LENGTH)),
            (Ty::Unknown, _) => Value::unknown(),
            (other, _) => {
                let help = match other {
                    Ty::Robot => Some(
                        "a robot has `.link(\"name\")`, `.frame(\"name\")` and `.joints`"
                            .to_string(),
                    ),
                    Ty::Task(_) => {
                        Some("a task has `.ref`, and `.x`, `.y`, `.z` for its position".to_string())
                    }
                    _ => None,
                };
                self.problems.push(CheckError::WrongType {
                    expected: format!("a value with a field `{}`", name.name),
                    found: other.describe(),
                    span: name.span,
                    help,
                });
                Value::unknown()
            }
        }
    }

    fn binary(&mut self, lhs: &Expr, op: BinaryOp, rhs: &Expr) -> Value {
        let left = self.infer(lhs);
        let right = self.infer(rhs);
        let verb = match op {
            BinaryOp::Add => "add",
            BinaryOp::Sub => "subtract",
            BinaryOp::Mul => "multiply",
            BinaryOp::Div => "divide",
        };
        let ty = match (op, &left.ty, &right.ty) {
            (_, Ty::Unknown, _) | (_, _, Ty::Unknown) => return Value::unknown(),
            (BinaryOp::Add | BinaryOp::Sub, Ty::Quantity(a), Ty::Quantity(b)) => {
                if a != b {
                    return self.mismatch(verb, *a, lhs.span, *b, rhs.span);
                }
                Ty::Quantity(*a)
            }
            (BinaryOp::Add | BinaryOp::Sub, Ty::Vector(a, n), Ty::Vector(b, m)) => {
                if a != b || n != m {
                    let left = Ty::Vector(*a, *n).describe();
                    let right = Ty::Vector(*b, *m).describe();
                    self.problems.push(CheckError::MismatchedDimensions {
                        verb,
                        left,
                        right,
                        left_span: lhs.span,
                        right_span: rhs.span,
                    });
                    return Value::unknown();
                }
                Ty::Vector(*a, *n)
            }
            (BinaryOp::Add | BinaryOp::Sub, Ty::Reference(shape), Ty::Vector(dimension, _)) => {
                if *dimension == Dimension::LENGTH && *shape != Shape::Pose {
                    Ty::Reference(Shape::Point)
                } else {
                    Ty::Reference(*shape)
                }
            }
            (BinaryOp::Add | BinaryOp::Sub, Ty::Reference(_), Ty::Offset) => {
                Ty::Reference(Shape::Pose)
            }
            (BinaryOp::Add | BinaryOp::Sub, Ty::Frame, Ty::Offset) => Ty::Frame,
            (BinaryOp::Add | BinaryOp::Sub, Ty::Offset, Ty::Offset) => Ty::Offset,
            (BinaryOp::Mul, Ty::Quantity(a), Ty::Quantity(b)) => Ty::Quantity(a.times(*b)),
            (BinaryOp::Mul, Ty::Quantity(a), Ty::Vector(b, n))
            | (BinaryOp::Mul, Ty::Vector(b, n), Ty::Quantity(a)) => Ty::Vector(a.times(*b), *n),
            (BinaryOp::Div, Ty::Quantity(a), Ty::Quantity(b)) => Ty::Quantity(a.divided_by(*b)),
            (BinaryOp::Div, Ty::Vector(a, n), Ty::Quantity(b)) => Ty::Vector(a.divided_by(*b), *n),
            (_, left_ty, right_ty) => {
                self.problems.push(CheckError::MismatchedDimensions {
                    verb,
                    left: left_ty.describe(),
                    right: right_ty.describe(),
                    left_span: lhs.span,
                    right_span: rhs.span,
                });
                return Value::unknown();
            }
        };
        let known = match (left.known, right.known) {
            (Some(a), Some(b)) => combine(a, op, b),
            _ => None,
        };
        Value { ty, known }
    }
}

/// `a op b` of two known values, as the language defines it on scalars (functions of `t`
/// included), vectors and offsets; `None` where the value needs more than the checks know (a
/// quotient by a function of `t`).
fn combine(a: Known, op: BinaryOp, b: Known) -> Option<Known> {
    use BinaryOp::*;
    Some(match (a, op, b) {
        (Known::Scalar(x), Add, Known::Scalar(y)) => Known::Scalar(add(x, y)),
        (Known::Scalar(x), Sub, Known::Scalar(y)) => Known::Scalar(add(x, mul(number(-1.0), y))),
        (Known::Scalar(x), Mul, Known::Scalar(y)) => Known::Scalar(mul(x, y)),
        (Known::Scalar(x), Div, Known::Scalar(y)) => {
            let divisor = super::scalar::constant(&y)?;
            Known::Scalar(mul(x, number(1.0 / divisor)))
        }
        (Known::Vector(xs), Add | Sub, Known::Vector(ys)) if xs.len() == ys.len() => {
            let sign = if op == Add { 1.0 } else { -1.0 };
            Known::Vector(
                xs.into_iter()
                    .zip(ys)
                    .map(|(x, y)| add(x, mul(number(sign), y)))
                    .collect(),
            )
        }
        (Known::Scalar(s), Mul, Known::Vector(xs)) | (Known::Vector(xs), Mul, Known::Scalar(s)) => {
            Known::Vector(xs.into_iter().map(|x| mul(s.clone(), x)).collect())
        }
        (Known::Offset(first), Add, Known::Offset(second)) => Known::Offset(first.compose(&second)),
        _ => return None,
    })
}
