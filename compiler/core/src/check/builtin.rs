//! The built-in functions and names of sot as values of one type: the checks resolve a name to
//! one of them once, and everything after them (the lowering, the language server's checks)
//! matches on the enum, never on the text.

use sot_lang::units::Dimension;

use super::types::TaskKind;

/// A built-in function, `translate(...)` to `torque_rate(...)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Builtin {
    /// `translate(x, y, z)`: a rigid offset by three lengths.
    Translate,
    /// `rpy(roll, pitch, yaw)`: a rigid rotation by three angles.
    Rpy,
    /// `quat(w, x, y, z)`: a rigid rotation by a quaternion.
    Quat,
    /// `plane(frame)`: a flat rectangular contact.
    Plane,
    /// `point(frame)`: a point contact.
    Point,
    /// A task kind: `com(...)`, `placement(...)`, ...
    Task(TaskKind),
    /// `sin(x)`.
    Sin,
    /// `cos(x)`.
    Cos,
    /// `ramp(start, duration)`: a minimum-jerk rise from 0 to 1.
    Ramp,
    /// `track("file.csv", ...)`: a trajectory file.
    Track,
    /// `mocap("file.bvh", ...)`: a motion capture.
    Mocap,
    /// `above(contact, ...)`: the point above the centre of contacts.
    Above,
    /// `distance(frame_a, frame_b)`: the distance between two frames, for a limit.
    Distance,
    /// A joint feature a limit bounds: `joint_position(...)` to `torque_rate(...)`.
    Joint(JointFeature),
}

/// The joint features a limit can bound.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointFeature {
    /// `joint_position`.
    Position,
    /// `joint_velocity`.
    Velocity,
    /// `torque`.
    Torque,
    /// `torque_rate`.
    TorqueRate,
}

impl JointFeature {
    /// Every joint feature.
    pub const ALL: [JointFeature; 4] = [
        JointFeature::Position,
        JointFeature::Velocity,
        JointFeature::Torque,
        JointFeature::TorqueRate,
    ];

    /// The dimension of the feature's bounds.
    pub fn dimension(self) -> Dimension {
        match self {
            JointFeature::Position => Dimension::ANGLE,
            JointFeature::Velocity => Dimension::ANGULAR_VELOCITY,
            JointFeature::Torque => Dimension::TORQUE,
            JointFeature::TorqueRate => Dimension::TORQUE_RATE,
        }
    }
}

/// The task kinds, in the order of the table of built-ins.
const TASK_KINDS: [TaskKind; 8] = [
    TaskKind::Com,
    TaskKind::Placement,
    TaskKind::Position,
    TaskKind::Orientation,
    TaskKind::Posture,
    TaskKind::Gaze,
    TaskKind::AngularMomentum,
    TaskKind::Force,
];

impl Builtin {
    /// The function of a name, if it is a built-in one: the one place the names are read.
    pub fn from_name(name: &str) -> Option<Builtin> {
        if let Some(kind) = TaskKind::from_function(name) {
            return Some(Builtin::Task(kind));
        }
        Some(match name {
            "translate" => Builtin::Translate,
            "rpy" => Builtin::Rpy,
            "quat" => Builtin::Quat,
            "plane" => Builtin::Plane,
            "point" => Builtin::Point,
            "sin" => Builtin::Sin,
            "cos" => Builtin::Cos,
            "ramp" => Builtin::Ramp,
            "track" => Builtin::Track,
            "mocap" => Builtin::Mocap,
            "above" => Builtin::Above,
            "distance" => Builtin::Distance,
            "joint_position" => Builtin::Joint(JointFeature::Position),
            "joint_velocity" => Builtin::Joint(JointFeature::Velocity),
            "torque" => Builtin::Joint(JointFeature::Torque),
            "torque_rate" => Builtin::Joint(JointFeature::TorqueRate),
            _ => return None,
        })
    }

    /// The name of the function as written.
    pub fn name(self) -> &'static str {
        match self {
            Builtin::Translate => "translate",
            Builtin::Rpy => "rpy",
            Builtin::Quat => "quat",
            Builtin::Plane => "plane",
            Builtin::Point => "point",
            Builtin::Task(kind) => kind.name(),
            Builtin::Sin => "sin",
            Builtin::Cos => "cos",
            Builtin::Ramp => "ramp",
            Builtin::Track => "track",
            Builtin::Mocap => "mocap",
            Builtin::Above => "above",
            Builtin::Distance => "distance",
            Builtin::Joint(JointFeature::Position) => "joint_position",
            Builtin::Joint(JointFeature::Velocity) => "joint_velocity",
            Builtin::Joint(JointFeature::Torque) => "torque",
            Builtin::Joint(JointFeature::TorqueRate) => "torque_rate",
        }
    }

    /// Every built-in function.
    pub fn all() -> impl Iterator<Item = Builtin> {
        [
            Builtin::Translate,
            Builtin::Rpy,
            Builtin::Quat,
            Builtin::Plane,
            Builtin::Point,
        ]
        .into_iter()
        .chain(TASK_KINDS.into_iter().map(Builtin::Task))
        .chain([
            Builtin::Sin,
            Builtin::Cos,
            Builtin::Ramp,
            Builtin::Track,
            Builtin::Mocap,
            Builtin::Above,
            Builtin::Distance,
        ])
        .chain(JointFeature::ALL.into_iter().map(Builtin::Joint))
    }
}

/// A method of the robot: `rb.link("x")`, `rb.frame("x")`, `rb.joints("a", "b")`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RobotMethod {
    /// `rb.link("name")`.
    Link,
    /// `rb.frame("name")`.
    Frame,
    /// `rb.joints("a", "b")`: the named joints.
    Joints,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The table of built-ins that help texts and the editor read, and the enum, name the same
    /// functions, each once, in the same order.
    #[test]
    fn the_table_of_builtins_and_the_enum_agree() {
        let table: Vec<&str> = super::super::BUILTINS.iter().map(|b| b.0).collect();
        let enumerated: Vec<&str> = Builtin::all().map(Builtin::name).collect();
        assert_eq!(table, enumerated);
        for builtin in Builtin::all() {
            assert_eq!(Builtin::from_name(builtin.name()), Some(builtin));
        }
        assert_eq!(Builtin::from_name("translation"), None);
    }
}
