//! The types of values in a piece, and their descriptions for messages.

use sot_lang::units::Dimension;
use sot_model::spatial::Se3;
use sot_schedule::TimeExpr;

/// The kinds of tasks, named by the function that declares them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TaskKind {
    /// `com(axes: ...)`: the centre of mass along some axes.
    Com,
    /// `placement(frame)`: position and orientation of a frame (6D).
    Placement,
    /// `position(frame)`: position of a frame (3D).
    Position,
    /// `orientation(frame)`: orientation of a frame (3D).
    Orientation,
    /// `posture(joints)`: joint positions.
    Posture,
    /// `gaze(frame, at: point)`: a frame's axis pointing at a point.
    Gaze,
    /// `angular_momentum()`: the centroidal angular momentum.
    AngularMomentum,
    /// `force(contact)`: regularisation of a contact's force.
    Force,
}

impl TaskKind {
    /// The task kind for a function name.
    pub fn from_function(name: &str) -> Option<TaskKind> {
        Some(match name {
            "com" => TaskKind::Com,
            "placement" => TaskKind::Placement,
            "position" => TaskKind::Position,
            "orientation" => TaskKind::Orientation,
            "posture" => TaskKind::Posture,
            "gaze" => TaskKind::Gaze,
            "angular_momentum" => TaskKind::AngularMomentum,
            "force" => TaskKind::Force,
            _ => return None,
        })
    }

    /// The function name of the kind.
    pub fn name(self) -> &'static str {
        match self {
            TaskKind::Com => "com",
            TaskKind::Placement => "placement",
            TaskKind::Position => "position",
            TaskKind::Orientation => "orientation",
            TaskKind::Posture => "posture",
            TaskKind::Gaze => "gaze",
            TaskKind::AngularMomentum => "angular_momentum",
            TaskKind::Force => "force",
        }
    }

    /// What a reference of this kind of task may be, in words.
    pub fn accepted_references(self) -> &'static str {
        match self {
            TaskKind::Com | TaskKind::Position | TaskKind::Gaze => {
                "a point: lengths `(x, y, z)`, a frame, `above(contact)`, `initial` plus an offset, a spline or a trajectory"
            }
            TaskKind::Placement => {
                "a pose: a frame, `translate(...)` and `rpy(...)`, `initial` plus an offset, a spline or a trajectory"
            }
            TaskKind::Orientation => {
                "a rotation: a frame, `rpy(...)` or `quat(...)`, `initial`, a spline or a trajectory"
            }
            TaskKind::Posture => "`initial`, a list of angles, a spline or a trajectory",
            TaskKind::AngularMomentum => "`initial` or a trajectory (the default is zero)",
            TaskKind::Force => "forces `(fx, fy, fz)`, `initial` or a trajectory",
        }
    }
}

/// What a reference describes, as far as the checks can tell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// A point in space.
    Point,
    /// A pose (position and orientation).
    Pose,
    /// Any feature: `initial`, trajectory files, motion capture.
    Any,
}

/// The type of a value.
#[derive(Clone, Debug, PartialEq)]
pub enum Ty {
    /// A scalar quantity.
    Quantity(Dimension),
    /// A tuple of quantities of one dimension.
    Vector(Dimension, usize),
    /// `lo .. hi`.
    Range(Dimension),
    /// `a x b`.
    Size(Dimension, usize),
    /// A string.
    Text,
    /// `[a, b]`, with the type of its first element.
    List(Box<Ty>),
    /// A frame of the robot.
    Frame,
    /// A rigid offset: translation and rotation.
    Offset,
    /// The robot.
    Robot,
    /// A set of joints.
    Joints,
    /// A contact.
    Contact,
    /// The shape of a contact, `plane(...)` or `point(...)`.
    ContactShape,
    /// A task.
    Task(TaskKind),
    /// The kind of a task, `com(...)` and the like.
    TaskKind(TaskKind),
    /// A limit.
    Limit,
    /// A stack.
    Stack,
    /// A reference of a task.
    Reference(Shape),
    /// A quantity a limit can bound.
    Feature(Dimension),
    /// A bare word such as the axes `xy`.
    Word,
    /// An imported name or module, checked by a later phase; also the type after an error.
    Unknown,
}

impl Ty {
    /// A phrase naming the type, e.g. "a length" or "a frame".
    pub fn describe(&self) -> String {
        match self {
            Ty::Quantity(dimension) => dimension.describe(),
            Ty::Vector(dimension, count) => format!("a vector of {count} {}", dimension.plural()),
            Ty::Range(dimension) => format!("a range of {}", dimension.plural()),
            Ty::Size(dimension, count) => format!("a size of {count} {}", dimension.plural()),
            Ty::Text => "a string".to_string(),
            Ty::List(element) => format!("a list of {}", strip_article(&element.describe())),
            Ty::Frame => "a frame".to_string(),
            Ty::Offset => "an offset".to_string(),
            Ty::Robot => "a robot".to_string(),
            Ty::Joints => "a set of joints".to_string(),
            Ty::Contact => "a contact".to_string(),
            Ty::ContactShape => "a contact shape".to_string(),
            Ty::Task(kind) => format!("a `{}` task", kind.name()),
            Ty::TaskKind(kind) => format!("a `{}` task kind", kind.name()),
            Ty::Limit => "a limit".to_string(),
            Ty::Stack => "a stack".to_string(),
            Ty::Reference(Shape::Point) => "a reference point".to_string(),
            Ty::Reference(Shape::Pose) => "a reference pose".to_string(),
            Ty::Reference(Shape::Any) => "a reference".to_string(),
            Ty::Feature(dimension) => format!("a feature ({})", dimension.describe()),
            Ty::Word => "a bare word".to_string(),
            Ty::Unknown => "an unknown value".to_string(),
        }
    }
}

fn strip_article(phrase: &str) -> String {
    phrase
        .strip_prefix("a ")
        .or_else(|| phrase.strip_prefix("an "))
        .unwrap_or(phrase)
        .to_string()
}

/// A typed value, with what the checks computed of it: every value that needs no robot model
/// (numbers in SI units, functions of the time `t`, vectors, rigid offsets). The lowering reads
/// it back and resolves only the robot's names.
#[derive(Clone, Debug, PartialEq)]
pub struct Value {
    /// The type.
    pub ty: Ty,
    /// The value, when the checks can compute it before the piece runs.
    pub known: Option<Known>,
}

/// A value computed by the checks.
#[derive(Clone, Debug, PartialEq)]
pub enum Known {
    /// A scalar in SI units (rad for angles), possibly a function of `t`.
    Scalar(TimeExpr),
    /// A tuple of scalars.
    Vector(Vec<TimeExpr>),
    /// A rigid offset, `translate(...)`, `rpy(...)`, `quat(...)` and their sums.
    Offset(Se3),
}

impl Value {
    /// A value of type `ty` that is not known before the piece runs.
    pub fn of(ty: Ty) -> Value {
        Value { ty, known: None }
    }

    /// A value of type `ty` known as `known`.
    pub fn known(ty: Ty, known: Known) -> Value {
        Value {
            ty,
            known: Some(known),
        }
    }

    /// The value after an error: unknown, so that no further error follows from it.
    pub fn unknown() -> Value {
        Value::of(Ty::Unknown)
    }

    /// The value in SI units (rad for angles) when it is a constant scalar.
    pub fn constant(&self) -> Option<f64> {
        match &self.known {
            Some(Known::Scalar(scalar)) => super::scalar::constant(scalar),
            _ => None,
        }
    }

    /// The scalar, possibly a function of `t`, when it is known.
    pub fn scalar(&self) -> Option<&TimeExpr> {
        match &self.known {
            Some(Known::Scalar(scalar)) => Some(scalar),
            _ => None,
        }
    }
}

/// Prints a value in SI units in its shortest round-trip form, e.g. `0.05 m`.
pub fn si_text(value: f64, dimension: Dimension) -> String {
    let unit = match dimension {
        Dimension::NONE => return format!("{value}"),
        Dimension::LENGTH => "m",
        Dimension::MASS => "kg",
        Dimension::TIME => "s",
        Dimension::ANGLE => "rad",
        Dimension::FREQUENCY => "Hz",
        Dimension::FORCE => "N",
        Dimension::TORQUE => "Nm",
        _ => return format!("{value} {dimension}"),
    };
    format!("{value} {unit}")
}
