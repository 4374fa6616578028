//! The built-in functions of sot and the checks of their arguments.

use sot_lang::ast::{Argument, Expr, ExprKind};
use sot_lang::suggest::did_you_mean;
use sot_lang::units::Dimension;
use std::f64::consts::{FRAC_PI_2, TAU};

use sot_lang::{Ident, Span};

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use sot_model::spatial::Se3;
use sot_schedule::reference::RampLaw;
use sot_schedule::TimeExpr;

use super::builtin::{Builtin, RobotMethod};
use super::error::CheckError;
use super::scalar::{affine, number, rpy};
use super::typed::Meaning;
use super::types::{Known, Shape, TaskKind, Ty, Value};
use super::Checker;

/// Each built-in function: name, signature and what it takes, for help texts and suggestions.
pub const BUILTINS: &[(&str, &str, &str)] = &[
    ("translate", "translate(x, y, z)", "three lengths"),
    ("rpy", "rpy(roll, pitch, yaw)", "three angles"),
    ("quat", "quat(w, x, y, z)", "four plain numbers"),
    (
        "plane",
        "plane(frame)",
        "the sole frame of a flat rectangular contact",
    ),
    ("point", "point(frame)", "the frame of a point contact"),
    (
        "com",
        "com(axes: xy)",
        "the axes of the centre of mass (default `xyz`)",
    ),
    (
        "placement",
        "placement(frame)",
        "the frame whose pose is controlled",
    ),
    (
        "position",
        "position(frame)",
        "the frame whose position is controlled",
    ),
    (
        "orientation",
        "orientation(frame)",
        "the frame whose orientation is controlled",
    ),
    (
        "posture",
        "posture(rb.joints)",
        "all joints, or a subset `rb.joints(\"a\", \"b\")`",
    ),
    (
        "gaze",
        "gaze(frame, at: point)",
        "a frame and the point it looks at",
    ),
    ("angular_momentum", "angular_momentum()", "no argument"),
    (
        "force",
        "force(contact)",
        "the contact whose force is regularised",
    ),
    ("sin", "sin(x)", "a plain number or an angle"),
    ("cos", "cos(x)", "a plain number or an angle"),
    (
        "ramp",
        "ramp(start, duration)",
        "two durations; it rises from 0 to 1",
    ),
    (
        "track",
        "track(\"file.csv\", columns: [\"x\"], time: \"t\")",
        "a CSV file, its columns and its time column",
    ),
    (
        "mocap",
        "mocap(\"file.bvh\", joint: \"LeftHand\")",
        "a BVH file and a `joint:`, or a marker CSV and a `marker:`",
    ),
    (
        "above",
        "above(contact, ...)",
        "one or more contacts; the point above their centre",
    ),
    ("distance", "distance(frame_a, frame_b)", "two frames"),
    (
        "joint_position",
        "joint_position(joints)",
        "optionally a set of joints",
    ),
    (
        "joint_velocity",
        "joint_velocity(joints)",
        "optionally a set of joints",
    ),
    ("torque", "torque(joints)", "optionally a set of joints"),
    (
        "torque_rate",
        "torque_rate(joints)",
        "optionally a set of joints",
    ),
];

/// The call arguments split into positional and named ones.
struct Arguments<'e> {
    positional: Vec<&'e Expr>,
    named: Vec<(&'e Ident, &'e Expr)>,
}

impl Checker<'_> {
    /// Infers a call, either a robot method `rb.link("x")` or a built-in function.
    pub(crate) fn call(&mut self, call: &Expr, callee: &Expr, arguments: &[Argument]) -> Value {
        match &callee.kind {
            ExprKind::Field(base, method) => self.method(call, base, method, arguments),
            ExprKind::Path(path) if path.len() == 1 => self.builtin(call, &path[0], arguments),
            _ => {
                let callee_value = self.infer(callee);
                self.wrong_type("a function name", &callee_value.ty, callee.span, None)
            }
        }
    }

    fn method(
        &mut self,
        call: &Expr,
        base: &Expr,
        method: &Ident,
        arguments: &[Argument],
    ) -> Value {
        let span = call.span;
        let base_value = self.infer(base);
        if base_value.ty == Ty::Unknown {
            return Value::unknown();
        }
        if base_value.ty != Ty::Robot {
            return self.wrong_type("a robot before `.`", &base_value.ty, base.span, None);
        }
        let signature = "`rb.link(\"name\")`, `rb.frame(\"name\")` or `rb.joints(\"a\", \"b\")`";
        match method.name.as_str() {
            "link" | "frame" => {
                let Some(args) =
                    self.arguments(&method.name, arguments, 1..=1, &[], span, signature)
                else {
                    return Value::unknown();
                };
                self.expect_text(args.positional[0]);
                let method = if method.name == "link" {
                    RobotMethod::Link
                } else {
                    RobotMethod::Frame
                };
                self.typed.set_meaning(call, Meaning::Method(method));
                Value::of(Ty::Frame)
            }
            "joints" => {
                let Some(args) = self.arguments(
                    &method.name,
                    arguments,
                    0..=usize::MAX,
                    &[],
                    span,
                    signature,
                ) else {
                    return Value::unknown();
                };
                for argument in args.positional {
                    self.expect_text(argument);
                }
                self.typed
                    .set_meaning(call, Meaning::Method(RobotMethod::Joints));
                Value::of(Ty::Joints)
            }
            other => {
                let help = match did_you_mean(other, ["link", "frame", "joints"]) {
                    Some(best) => format!("did you mean `{best}`? a robot has {signature}"),
                    None => format!("a robot has {signature}"),
                };
                self.problems.push(CheckError::UnknownFunction {
                    name: other.to_string(),
                    span: method.span,
                    help,
                });
                Value::unknown()
            }
        }
    }

    /// Splits the arguments and checks their number and names.
    fn arguments<'e>(
        &mut self,
        function: &str,
        arguments: &'e [Argument],
        positional: std::ops::RangeInclusive<usize>,
        named: &[&str],
        span: Span,
        signature: &str,
    ) -> Option<Arguments<'e>> {
        let mut split = Arguments {
            positional: Vec::new(),
            named: Vec::new(),
        };
        let mut ok = true;
        for argument in arguments {
            match &argument.name {
                None => split.positional.push(&argument.value),
                Some(name) => {
                    if !named.contains(&name.name.as_str()) {
                        let problem = format!("no argument named `{}`", name.name);
                        let help = match did_you_mean(&name.name, named.iter().copied()) {
                            Some(best) => format!("did you mean `{best}`? write {signature}"),
                            None => format!("write {signature}"),
                        };
                        self.bad_arguments(function, problem, name.span, help);
                        ok = false;
                    } else if split.named.iter().any(|(seen, _)| seen.name == name.name) {
                        let problem = format!("`{}` is given twice", name.name);
                        self.bad_arguments(
                            function,
                            problem,
                            name.span,
                            format!("write {signature}"),
                        );
                        ok = false;
                    } else {
                        split.named.push((name, &argument.value));
                    }
                }
            }
        }
        if !positional.contains(&split.positional.len()) {
            let (low, high) = (*positional.start(), *positional.end());
            let count = if low == high {
                format!("{low}")
            } else if high == usize::MAX {
                format!("at least {low}")
            } else {
                format!("{low} to {high}")
            };
            let problem = format!(
                "takes {count} positional argument{}, found {}",
                if high == 1 { "" } else { "s" },
                split.positional.len()
            );
            self.bad_arguments(function, problem, span, format!("write {signature}"));
            ok = false;
        }
        ok.then_some(split)
    }

    fn bad_arguments(&mut self, function: &str, problem: String, span: Span, help: String) {
        self.problems.push(CheckError::BadArguments {
            function: function.to_string(),
            problem,
            span,
            help,
        });
    }

    fn expect_text(&mut self, expr: &Expr) {
        let value = self.infer(expr);
        if !matches!(value.ty, Ty::Text | Ty::Unknown) {
            self.wrong_type("a string in double quotes", &value.ty, expr.span, None);
        }
    }

    /// Infers `expr` and reports it unless `accepts` its type.
    pub(crate) fn expect(
        &mut self,
        expr: &Expr,
        accepts: fn(&Ty) -> bool,
        expected: &str,
    ) -> Value {
        let value = self.infer(expr);
        if value.ty == Ty::Unknown || accepts(&value.ty) {
            return value;
        }
        let help = match &expr.kind {
            ExprKind::String(name) if accepts(&Ty::Frame) => {
                let robot = self.robot_name();
                Some(format!(
                    "name a frame of the robot: `{robot}.frame(\"{name}\")` or `{robot}.link(\"{name}\")`"
                ))
            }
            _ => None,
        };
        self.wrong_type(expected, &value.ty, expr.span, help)
    }

    /// The name of the first robot of the piece, for examples in help texts.
    fn robot_name(&self) -> String {
        self.piece
            .items
            .iter()
            .find_map(|item| match &item.kind {
                sot_lang::ast::ItemKind::Robot(robot) => Some(robot.name.name.clone()),
                _ => None,
            })
            .unwrap_or_else(|| "rb".to_string())
    }

    fn builtin(&mut self, call: &Expr, name: &Ident, arguments: &[Argument]) -> Value {
        let span = call.span;
        let (Some(builtin), Some((_, signature, takes))) = (
            Builtin::from_name(&name.name),
            BUILTINS.iter().find(|builtin| builtin.0 == name.name),
        ) else {
            let help = match did_you_mean(&name.name, BUILTINS.iter().map(|builtin| builtin.0)) {
                Some(best) => format!("did you mean `{best}`?"),
                None => "see `docs/language.md` for the functions of sot".to_string(),
            };
            self.problems.push(CheckError::UnknownFunction {
                name: name.name.clone(),
                span: name.span,
                help,
            });
            for argument in arguments {
                self.infer(&argument.value);
            }
            return Value::unknown();
        };
        let signature = format!("`{signature}` with {takes}");
        let function = builtin.name();
        let (positional, named): (std::ops::RangeInclusive<usize>, &[&str]) = match builtin {
            Builtin::Translate | Builtin::Rpy => (3..=3, &[]),
            Builtin::Quat => (4..=4, &[]),
            Builtin::Task(TaskKind::Com) => (0..=0, &["axes"]),
            Builtin::Task(TaskKind::Gaze) => (1..=1, &["at"]),
            Builtin::Task(TaskKind::AngularMomentum) => (0..=0, &[]),
            Builtin::Ramp | Builtin::Distance => (2..=2, &[]),
            Builtin::Above => (1..=usize::MAX, &[]),
            Builtin::Track => (1..=1, &["columns", "time"]),
            Builtin::Mocap => (1..=1, &["joint", "marker"]),
            Builtin::Joint(_) => (0..=1, &[]),
            _ => (1..=1, &[]),
        };
        self.typed.set_meaning(call, Meaning::Builtin(builtin));
        let Some(args) = self.arguments(function, arguments, positional, named, span, &signature)
        else {
            return Value::unknown();
        };
        let frame = |ty: &Ty| *ty == Ty::Frame;
        let ty = match builtin {
            Builtin::Translate | Builtin::Rpy | Builtin::Quat => {
                let dimension = match builtin {
                    Builtin::Translate => Dimension::LENGTH,
                    Builtin::Rpy => Dimension::ANGLE,
                    _ => Dimension::NONE,
                };
                for argument in &args.positional {
                    self.expect_dimension(argument, dimension);
                }
                let constants: Option<Vec<f64>> = args
                    .positional
                    .iter()
                    .map(|argument| self.typed.constant(argument))
                    .collect();
                let known = constants.map(|c| {
                    Known::Offset(match builtin {
                        Builtin::Translate => {
                            Se3::new(Matrix3::identity(), Vector3::new(c[0], c[1], c[2]))
                        }
                        Builtin::Rpy => Se3::new(rpy(c[0], c[1], c[2]), Vector3::zeros()),
                        _ => {
                            let q = UnitQuaternion::from_quaternion(Quaternion::new(
                                c[0], c[1], c[2], c[3],
                            ));
                            Se3::new(*q.to_rotation_matrix().matrix(), Vector3::zeros())
                        }
                    })
                });
                return Value {
                    ty: Ty::Offset,
                    known,
                };
            }
            Builtin::Plane | Builtin::Point => {
                self.expect(args.positional[0], frame, "a frame");
                Ty::ContactShape
            }
            Builtin::Task(TaskKind::Com) => {
                if let Some((_, axes)) = args.named.first() {
                    self.axes(axes);
                }
                Ty::TaskKind(TaskKind::Com)
            }
            Builtin::Task(
                kind @ (TaskKind::Placement | TaskKind::Position | TaskKind::Orientation),
            ) => {
                self.expect(args.positional[0], frame, "a frame");
                Ty::TaskKind(kind)
            }
            Builtin::Task(TaskKind::Posture) => {
                self.expect(
                    args.positional[0],
                    |ty| *ty == Ty::Joints,
                    "a set of joints like `rb.joints`",
                );
                Ty::TaskKind(TaskKind::Posture)
            }
            Builtin::Task(TaskKind::Gaze) => {
                self.expect(args.positional[0], frame, "a frame");
                match args.named.first() {
                    Some((_, target)) => {
                        self.expect(
                            target,
                            |ty| matches!(ty, Ty::Frame | Ty::Vector(Dimension::LENGTH, 3)),
                            "a point: a frame or three lengths",
                        );
                    }
                    None => self.bad_arguments(
                        function,
                        "needs `at: point`".to_string(),
                        span,
                        format!("write {signature}"),
                    ),
                }
                Ty::TaskKind(TaskKind::Gaze)
            }
            Builtin::Task(TaskKind::AngularMomentum) => Ty::TaskKind(TaskKind::AngularMomentum),
            Builtin::Task(TaskKind::Force) => {
                self.expect(args.positional[0], |ty| *ty == Ty::Contact, "a contact");
                Ty::TaskKind(TaskKind::Force)
            }
            Builtin::Sin | Builtin::Cos => {
                let value = self.expect(
                    args.positional[0],
                    |ty| matches!(ty, Ty::Quantity(Dimension::NONE | Dimension::ANGLE)),
                    "a plain number or an angle",
                );
                // `cos x` is `sin(x + π/2)`. An argument that is not affine in `t` has no
                // closed form in a schedule: the lowering reports it where it needs the value.
                let shift = if builtin == Builtin::Cos {
                    FRAC_PI_2
                } else {
                    0.0
                };
                let known = match value.scalar().and_then(affine) {
                    Some((0.0, b)) => Some(number((b + shift).sin())),
                    Some((a, b)) => Some(TimeExpr::Sin {
                        amplitude: 1.0,
                        frequency: a / TAU,
                        phase: b + shift,
                    }),
                    None => None,
                };
                return Value {
                    ty: Ty::Quantity(Dimension::NONE),
                    known: known.map(Known::Scalar),
                };
            }
            Builtin::Ramp => {
                for argument in &args.positional {
                    self.expect_dimension(argument, Dimension::TIME);
                }
                let constants: Option<Vec<f64>> = args
                    .positional
                    .iter()
                    .map(|argument| self.typed.constant(argument))
                    .collect();
                let known = match constants.as_deref() {
                    Some(&[_, duration]) if duration <= 0.0 => Some(number(0.0)),
                    Some(&[start, duration]) => Some(TimeExpr::Ramp {
                        start,
                        duration,
                        law: RampLaw::MinJerk,
                    }),
                    _ => None,
                };
                return Value {
                    ty: Ty::Quantity(Dimension::NONE),
                    known: known.map(Known::Scalar),
                };
            }
            Builtin::Track | Builtin::Mocap => {
                self.expect_text(args.positional[0]);
                for (key, value) in &args.named {
                    if key.name == "columns" {
                        let list = self.infer(value);
                        if !matches!(list.ty, Ty::List(ref element) if matches!(**element, Ty::Text | Ty::Unknown))
                        {
                            self.wrong_type(
                                "a list of column names like `[\"x\", \"y\"]`",
                                &list.ty,
                                value.span,
                                None,
                            );
                        }
                    } else {
                        self.expect_text(value);
                    }
                }
                if builtin == Builtin::Track
                    && !args.named.iter().any(|(key, _)| key.name == "columns")
                {
                    self.bad_arguments(
                        function,
                        "needs `columns: [...]`".to_string(),
                        span,
                        format!("write {signature}"),
                    );
                }
                if builtin == Builtin::Mocap && args.named.is_empty() {
                    self.bad_arguments(
                        function,
                        "needs `joint:` or `marker:`".to_string(),
                        span,
                        format!("write {signature}"),
                    );
                }
                Ty::Reference(Shape::Any)
            }
            Builtin::Above => {
                for contact in &args.positional {
                    self.expect(contact, |ty| *ty == Ty::Contact, "a contact");
                }
                Ty::Reference(Shape::Point)
            }
            Builtin::Distance => {
                for argument in &args.positional {
                    self.expect(argument, frame, "a frame");
                }
                Ty::Feature(Dimension::LENGTH)
            }
            Builtin::Joint(feature) => {
                if let Some(joints) = args.positional.first() {
                    self.expect(
                        joints,
                        |ty| *ty == Ty::Joints,
                        "a set of joints like `rb.joints`",
                    );
                }
                Ty::Feature(feature.dimension())
            }
        };
        Value::of(ty)
    }

    fn axes(&mut self, axes: &Expr) {
        let ExprKind::Path(path) = &axes.kind else {
            let value = self.infer(axes);
            self.wrong_type("axes like `xy`", &value.ty, axes.span, None);
            return;
        };
        let text: String = path.iter().map(|ident| ident.name.as_str()).collect();
        let mut seen = [false; 3];
        let valid = path.len() == 1
            && !text.is_empty()
            && text.chars().all(|axis| match axis {
                'x' | 'y' | 'z' => {
                    let index = (axis as u8 - b'x') as usize;
                    !std::mem::replace(&mut seen[index], true)
                }
                _ => false,
            });
        if !valid {
            self.problems.push(CheckError::UnknownAxes {
                axes: text,
                span: axes.span,
            });
        }
    }
}
