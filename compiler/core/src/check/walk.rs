//! Checks of a `walk { ... }` action without the robot: its properties, the names it uses
//! (contacts and tasks), and the footstep groups of `steps` with their arguments' units.

use sot_lang::ast::{Expr, ExprKind, Property};
use sot_lang::units::Dimension;
use sot_lang::Span;

use super::error::CheckError;
use super::scope::DeclKind;
use super::types::TaskKind;
use super::Checker;

/// The properties of `walk`, with whether each is required.
pub const WALK_PROPERTIES: &[(&str, bool)] = &[
    ("feet", true),
    ("swing", true),
    ("com", true),
    ("steps", true),
    ("single_support", false),
    ("double_support", false),
    ("height", false),
];

/// The footstep groups `steps: [...]` takes: name, argument dimensions, how many are optional
/// at the end, and the signature for help.
pub const STEP_GROUPS: &[(&str, &[Dimension], usize, &str)] = &[
    (
        "forward",
        &[Dimension::NONE, Dimension::LENGTH],
        0,
        "forward(count, length)",
    ),
    (
        "turn",
        &[Dimension::ANGLE, Dimension::NONE],
        0,
        "turn(angle, count)",
    ),
    (
        "side",
        &[Dimension::NONE, Dimension::LENGTH],
        0,
        "side(count, distance)",
    ),
    (
        "left",
        &[Dimension::LENGTH, Dimension::LENGTH, Dimension::ANGLE],
        1,
        "left(dx, dy, yaw), relative to the right foot",
    ),
    (
        "right",
        &[Dimension::LENGTH, Dimension::LENGTH, Dimension::ANGLE],
        1,
        "right(dx, dy, yaw), relative to the left foot",
    ),
];

impl Checker<'_> {
    /// Checks a `walk { ... }` action.
    pub(crate) fn walk(&mut self, properties: &[Property], span: Span) {
        let mut seen: Vec<(&str, Span)> = Vec::new();
        for property in properties {
            let key = property.key.name.as_str();
            if let Some((_, first)) = seen.iter().find(|(name, _)| *name == key) {
                self.problems.push(CheckError::DuplicateProperty {
                    key: key.to_string(),
                    span: property.key.span,
                    first: *first,
                });
                continue;
            }
            seen.push((key, property.key.span));
            match key {
                "feet" => {
                    self.name_pair(&property.value, "contact", |kind| kind == DeclKind::Contact)
                }
                "swing" => self.name_pair(&property.value, "placement task", |kind| {
                    kind == DeclKind::Task(Some(TaskKind::Placement))
                }),
                "com" => self.walk_name(&property.value, "a CoM task", |kind| {
                    kind == DeclKind::Task(Some(TaskKind::Com))
                }),
                "steps" => self.steps(&property.value),
                "single_support" | "double_support" => {
                    self.walk_positive(&property.value, Dimension::TIME, key);
                }
                "height" => self.walk_positive(&property.value, Dimension::LENGTH, key),
                _ => {
                    let known: Vec<String> = WALK_PROPERTIES
                        .iter()
                        .map(|(name, _)| format!("`{name}`"))
                        .collect();
                    self.problems.push(CheckError::UnknownProperty {
                        key: key.to_string(),
                        owner: "a walk",
                        span: property.key.span,
                        help: format!("a walk takes {}", known.join(", ")),
                    });
                }
            }
        }
        for (key, required) in WALK_PROPERTIES {
            if *required && !seen.iter().any(|(name, _)| name == key) {
                self.problems.push(CheckError::MissingProperty {
                    key,
                    owner: "a walk",
                    span,
                    help: match *key {
                        "feet" => "name the sole contacts: `feet: (left_foot, right_foot)`",
                        "swing" => "name the feet's placement tasks: `swing: (lfoot, rfoot)`",
                        "com" => "name the CoM task the plan drives: `com: com`",
                        _ => "list the footsteps: `steps: [forward(4, 20 cm)]`",
                    }
                    .to_string(),
                });
            }
        }
    }

    /// A value that names a declaration of one kind.
    fn walk_name(&mut self, value: &Expr, expected: &'static str, accepts: fn(DeclKind) -> bool) {
        match &value.kind {
            ExprKind::Path(path) if path.len() == 1 => {
                self.expect_decl(&path[0], expected, accepts);
            }
            _ => self.problems.push(CheckError::WrongType {
                expected: format!("the name of {expected}"),
                found: "an expression".to_string(),
                span: value.span,
                help: None,
            }),
        }
    }

    /// `(left, right)`: two names of one kind.
    fn name_pair(&mut self, value: &Expr, what: &'static str, accepts: fn(DeclKind) -> bool) {
        let expected = match what {
            "contact" => "a contact",
            _ => "a placement task",
        };
        match &value.kind {
            ExprKind::Tuple(items) if items.len() == 2 => {
                for item in items {
                    self.walk_name(item, expected, accepts);
                }
            }
            _ => self.problems.push(CheckError::WrongType {
                expected: format!("a pair `(left, right)` of {what}s"),
                found: "something else".to_string(),
                span: value.span,
                help: Some(format!(
                    "write the left foot's {what}, then the right foot's"
                )),
            }),
        }
    }

    /// A positive constant of a dimension.
    fn walk_positive(&mut self, value: &Expr, dimension: Dimension, what: &str) {
        let found = self.expect_dimension(value, dimension);
        if let Some(number) = found.constant() {
            if number <= 0.0 {
                self.problems.push(CheckError::NonPositiveParameter {
                    what: format!("the walk's `{what}`"),
                    span: value.span,
                    value: format!("{number}"),
                    help: "give a positive value".to_string(),
                });
            }
        }
    }

    /// `steps: [group, ...]`.
    fn steps(&mut self, value: &Expr) {
        let ExprKind::List(groups) = &value.kind else {
            self.problems.push(CheckError::WrongType {
                expected: "a list of footsteps `[...]`".to_string(),
                found: "something else".to_string(),
                span: value.span,
                help: Some("write `steps: [forward(4, 20 cm)]`".to_string()),
            });
            return;
        };
        for group in groups {
            let ExprKind::Call(callee, arguments) = &group.kind else {
                self.problems.push(CheckError::WrongType {
                    expected: "a footstep group like `forward(4, 20 cm)`".to_string(),
                    found: "something else".to_string(),
                    span: group.span,
                    help: Some(step_help()),
                });
                continue;
            };
            let name = match &callee.kind {
                ExprKind::Path(path) if path.len() == 1 => path[0].name.as_str(),
                _ => "",
            };
            let Some((function, dimensions, optional, signature)) =
                STEP_GROUPS.iter().find(|(known, ..)| *known == name)
            else {
                self.problems.push(CheckError::UnknownFunction {
                    name: name.to_string(),
                    span: callee.span,
                    help: step_help(),
                });
                continue;
            };
            let count = arguments.len();
            if count > dimensions.len() || count + optional < dimensions.len() {
                self.problems.push(CheckError::BadArguments {
                    function: function.to_string(),
                    problem: format!("{count} arguments"),
                    span: group.span,
                    help: format!("write `{signature}`"),
                });
                continue;
            }
            for (argument, dimension) in arguments.iter().zip(dimensions.iter()) {
                let found = self.expect_dimension(&argument.value, *dimension);
                if *dimension == Dimension::NONE {
                    if let Some(number) = found.constant() {
                        if number.fract() != 0.0 {
                            self.problems.push(CheckError::WrongType {
                                expected: "a whole number of steps".to_string(),
                                found: format!("`{number}`"),
                                span: argument.value.span,
                                help: Some("count the steps with a whole number".to_string()),
                            });
                        } else if number < 1.0 {
                            self.problems.push(CheckError::NonPositiveParameter {
                                what: "a step count".to_string(),
                                span: argument.value.span,
                                value: format!("{number}"),
                                help: "count the steps with a whole number from 1".to_string(),
                            });
                        }
                    }
                }
            }
        }
    }
}

fn step_help() -> String {
    let signatures: Vec<String> = STEP_GROUPS
        .iter()
        .map(|(_, _, _, signature)| format!("`{signature}`"))
        .collect();
    format!("the footstep groups are {}", signatures.join(", "))
}
