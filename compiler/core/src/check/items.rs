//! Checks of each top-level item: its value, its properties and its bounds.

use std::collections::HashMap;

use sot_lang::ast::{
    Argument, Binding, Comparison, Constraint, Expr, ExprKind, Item, ItemKind, LimitItem, Property,
    StackItem,
};
use sot_lang::suggest::did_you_mean;
use sot_lang::units::Dimension;
use sot_lang::Span;

use super::builtin::Builtin;
use super::error::CheckError;
use super::scope::DeclKind;
use super::types::{si_text, Known, TaskKind, Ty, Value};
use super::Checker;

/// The arguments of a `start: joints(...)` posture, if the value is one.
pub(crate) fn start_joints(value: &Expr) -> Option<&[Argument]> {
    match &value.kind {
        ExprKind::Call(callee, arguments) => match &callee.kind {
            ExprKind::Path(path) if path.len() == 1 && path[0].name == "joints" => Some(arguments),
            _ => None,
        },
        _ => None,
    }
}

/// The base types of a robot.
const BASE_TYPES: &[&str] = &["free_flyer", "fixed"];

impl Checker<'_> {
    /// Checks one item.
    pub(crate) fn item(&mut self, item: &Item) {
        match &item.kind {
            ItemKind::Use(_) | ItemKind::Timeline(_) => {}
            ItemKind::Robot(robot) => {
                let properties = self.properties(
                    &robot.properties,
                    "a robot",
                    &["base", "srdf", "start"],
                    &[],
                    robot.name.span,
                );
                if let Some(property) = properties.get("srdf") {
                    self.expect(
                        &property.value,
                        |ty| *ty == Ty::Text,
                        "a string like \"robot.srdf\"",
                    );
                }
                if let Some(property) = properties.get("start") {
                    match start_joints(&property.value) {
                        Some(arguments) => self.start_joints(arguments),
                        None => {
                            self.expect(
                                &property.value,
                                |ty| *ty == Ty::Text,
                                "a string like \"half_sitting\" or `joints(l_knee: 40 deg, ...)`",
                            );
                        }
                    }
                }
                if let Some(base) = properties.get("base") {
                    match &base.value.kind {
                        ExprKind::Path(path) if path.len() == 1 => {
                            if !BASE_TYPES.contains(&path[0].name.as_str()) {
                                self.unknown_option("base type", &path[0], BASE_TYPES);
                            }
                        }
                        _ => {
                            let value = self.infer(&base.value);
                            self.wrong_type(
                                "`free_flyer` or `fixed`",
                                &value.ty,
                                base.value.span,
                                None,
                            );
                        }
                    }
                }
            }
            ItemKind::Let(binding) => {
                self.let_value(&binding.name, self.index_of(item));
            }
            ItemKind::Frame(binding) => {
                self.expect(
                    &binding.value,
                    |ty| *ty == Ty::Frame,
                    "a frame like `rb.link(\"name\")`",
                );
            }
            ItemKind::Contact(binding) => self.contact(binding),
            ItemKind::Task(binding) => self.task(binding),
            ItemKind::Limit(limit) => self.limit(limit),
            ItemKind::Stack(stack) => self.stack(stack),
        }
    }

    /// Checks the arguments of `start: joints(...)`: each named by a joint, with an angle (or
    /// a length, for a prismatic joint) as value; the names are checked against the URDF later.
    fn start_joints(&mut self, arguments: &[Argument]) {
        for argument in arguments {
            let value = self.expect(
                &argument.value,
                |ty| matches!(ty, Ty::Quantity(Dimension::ANGLE | Dimension::LENGTH)),
                "an angle like `40 deg` (or a length, for a prismatic joint)",
            );
            if argument.name.is_none() && value.ty != Ty::Unknown {
                self.wrong_type(
                    "a joint's start position named by the joint, like `l_knee: 40 deg`",
                    &value.ty,
                    argument.value.span,
                    Some(
                        "write the joint's name before its value: `joints(l_knee: 40 deg)`"
                            .to_string(),
                    ),
                );
            }
        }
    }

    fn index_of(&self, item: &Item) -> usize {
        self.piece
            .items
            .iter()
            .position(|candidate| std::ptr::eq(candidate, item))
            .unwrap_or(0)
    }

    /// Checks the keys of a block; returns the properties by key.
    fn properties<'p>(
        &mut self,
        properties: &'p [Property],
        owner: &'static str,
        allowed: &[&'static str],
        required: &[&'static str],
        name_span: Span,
    ) -> HashMap<&'p str, &'p Property> {
        let mut by_key: HashMap<&str, &Property> = HashMap::new();
        for property in properties {
            let key = property.key.name.as_str();
            if !allowed.contains(&key) {
                let list: Vec<String> = allowed.iter().map(|key| format!("`{key}`")).collect();
                let help = match did_you_mean(key, allowed.iter().copied()) {
                    Some(best) => {
                        format!("did you mean `{best}`? {owner} takes {}", list.join(", "))
                    }
                    None => format!("{owner} takes {}", list.join(", ")),
                };
                self.problems.push(CheckError::UnknownProperty {
                    key: key.to_string(),
                    owner,
                    span: property.key.span,
                    help,
                });
                self.infer(&property.value);
            } else if let Some(first) = by_key.get(key) {
                self.problems.push(CheckError::DuplicateProperty {
                    key: key.to_string(),
                    span: property.key.span,
                    first: first.key.span,
                });
            } else {
                by_key.insert(key, property);
            }
        }
        for key in required {
            if !by_key.contains_key(key) {
                self.problems.push(CheckError::MissingProperty {
                    key,
                    owner,
                    span: name_span,
                    help: format!("add `{key}: ...` to the `{{ ... }}` block"),
                });
            }
        }
        by_key
    }

    /// Reports a constant that is not positive.
    pub(super) fn positive(
        &mut self,
        value: &Value,
        span: Span,
        what: &str,
        example: &str,
        gain: bool,
    ) {
        let Some(constant) = value.constant() else {
            return;
        };
        if constant > 0.0 {
            return;
        }
        let dimension = match value.ty {
            Ty::Quantity(dimension) => dimension,
            _ => Dimension::NONE,
        };
        let help = format!("use a positive value, e.g. `{example}`");
        let what = what.to_string();
        let value = si_text(constant, dimension);
        self.problems.push(if gain {
            CheckError::NonPositiveGain {
                what,
                span,
                value,
                help,
            }
        } else {
            CheckError::NonPositiveParameter {
                what,
                span,
                value,
                help,
            }
        });
    }

    fn contact(&mut self, binding: &Binding) {
        let value = self.expect(
            &binding.value,
            |ty| *ty == Ty::ContactShape,
            "a contact shape like `plane(frame)`",
        );
        let is_plane = self.typed.calls(&binding.value, Builtin::Plane);
        if value.ty == Ty::Unknown && !is_plane {
            return;
        }
        let (allowed, required): (&[&str], &[&str]) = if is_plane {
            (
                &["size", "friction", "normal_force", "points"],
                &["size", "friction"],
            )
        } else {
            (&["friction", "normal_force"], &["friction"])
        };
        let properties = self.properties(
            &binding.properties,
            "a contact",
            allowed,
            required,
            binding.name.span,
        );
        if let Some(size) = properties.get("size") {
            match &size.value.kind {
                ExprKind::Size(parts) if parts.len() == 2 => {
                    for part in parts {
                        let value = self.expect_dimension(part, Dimension::LENGTH);
                        self.positive(&value, part.span, "a sole dimension", "13 cm", false);
                    }
                    let value = Value {
                        ty: Ty::Size(Dimension::LENGTH, 2),
                        known: self.typed.scalars(parts).map(Known::Vector),
                    };
                    self.typed.set_value(&size.value, &value);
                }
                _ => {
                    let value = self.infer(&size.value);
                    if !matches!(value.ty, Ty::Size(Dimension::LENGTH, 2) | Ty::Unknown) {
                        self.wrong_type(
                            "a size like `23 cm x 13 cm`",
                            &value.ty,
                            size.value.span,
                            None,
                        );
                    }
                }
            }
        }
        if let Some(friction) = properties.get("friction") {
            let value = self.expect_dimension(&friction.value, Dimension::NONE);
            self.positive(
                &value,
                friction.value.span,
                "the friction coefficient",
                "friction: 0.8",
                false,
            );
        }
        if let Some(force) = properties.get("normal_force") {
            let value = self.infer(&force.value);
            if !matches!(value.ty, Ty::Range(Dimension::FORCE) | Ty::Unknown) {
                self.wrong_type(
                    "a range of forces like `5 N .. 800 N`",
                    &value.ty,
                    force.value.span,
                    None,
                );
            }
        }
        if let Some(points) = properties.get("points") {
            let value = self.expect_dimension(&points.value, Dimension::NONE);
            let count = value.constant().unwrap_or(1.0);
            if count < 1.0 {
                self.problems.push(CheckError::NonPositiveParameter {
                    what: "the number of contact points".to_string(),
                    span: points.value.span,
                    value: format!("{count}"),
                    help: "use a whole number of points, e.g. `points: 4`".to_string(),
                });
            } else if count.fract() != 0.0 {
                self.problems.push(CheckError::WrongType {
                    expected: "a whole number of points".to_string(),
                    found: format!("`{count}`"),
                    span: points.value.span,
                    help: Some("use a whole number of points, e.g. `points: 4`".to_string()),
                });
            } else if count < 3.0 {
                self.problems.push(CheckError::TooFewPoints {
                    count: count as usize,
                    span: points.value.span,
                });
            }
        }
    }

    fn task(&mut self, binding: &Binding) {
        let value = self.expect(
            &binding.value,
            |ty| matches!(ty, Ty::TaskKind(_)),
            "a task kind like `com(axes: xy)`",
        );
        let kind = match value.ty {
            Ty::TaskKind(kind) => Some(kind),
            _ => None,
        };
        let properties = self.properties(
            &binding.properties,
            "a task",
            &["kp", "kv", "ref", "tolerance"],
            &["kp"],
            binding.name.span,
        );
        for (key, example) in [("kp", "kp: 10"), ("kv", "kv: 6")] {
            if let Some(gain) = properties.get(key) {
                let value = self.expect_dimension(&gain.value, Dimension::NONE);
                self.positive(
                    &value,
                    gain.value.span,
                    &format!("the gain `{key}`"),
                    example,
                    true,
                );
            }
        }
        if let Some(reference) = properties.get("ref") {
            match kind {
                Some(kind) => self.reference(kind, &reference.value),
                None => {
                    self.infer(&reference.value);
                }
            }
        }
        if let Some(tolerance) = properties.get("tolerance") {
            match kind {
                Some(kind) => {
                    if let Some(stated) = self.tolerance(kind, &tolerance.value) {
                        self.typed.set_tolerance(&binding.name.name, stated);
                    }
                }
                None => {
                    self.infer(&tolerance.value);
                }
            }
        }
    }

    fn limit(&mut self, limit: &LimitItem) {
        match &limit.constraint {
            Constraint::WithinUrdf { feature, .. } => {
                self.expect(
                    feature,
                    |ty| matches!(ty, Ty::Feature(d) if *d == Dimension::ANGLE || *d == Dimension::ANGULAR_VELOCITY || *d == Dimension::TORQUE),
                    "a joint feature (`joint_position`, `joint_velocity` or `torque`)",
                );
            }
            Constraint::Within { feature, range } => {
                let feature_dimension = self.feature(feature);
                let value = self.infer(range);
                match (feature_dimension, &value.ty) {
                    (Some(expected), Ty::Range(found)) if expected != *found => {
                        self.problems.push(CheckError::WrongDimension {
                            expected: format!("a range of {}", expected.plural()),
                            found: format!("a range of {}", found.plural()),
                            span: range.span,
                            help: None,
                        });
                    }
                    (_, Ty::Range(_) | Ty::Unknown) => {}
                    // `torque_rate within 1500 Nm/s`: a rate is bounded symmetrically by a
                    // magnitude, since a torque may fall as fast as it rises.
                    (Some(Dimension::TORQUE_RATE), Ty::Quantity(Dimension::TORQUE_RATE)) => {
                        if let Some(rate) = value.constant().filter(|rate| *rate <= 0.0) {
                            self.problems.push(CheckError::NonPositiveParameter {
                                what: "a torque-rate bound".to_string(),
                                span: range.span,
                                value: format!("{rate} Nm/s"),
                                help: "use a positive rate, e.g. `within 1500 Nm/s`".to_string(),
                            });
                        }
                    }
                    (_, other) => {
                        self.wrong_type(
                            "a range like `-1 rad .. 1 rad`",
                            &other.clone(),
                            range.span,
                            None,
                        );
                    }
                }
            }
            Constraint::Compare { first, rest } => {
                let span = first
                    .span
                    .to(rest.last().map_or(first.span, |(_, e)| e.span));
                match rest.as_slice() {
                    [(_, second)] => {
                        let first_value = self.infer(first);
                        let (feature_value, bound) =
                            if matches!(first_value.ty, Ty::Feature(_) | Ty::Task(_)) {
                                (first_value, second)
                            } else {
                                (self.infer(second), first)
                            };
                        match feature_dimension_of(&feature_value.ty) {
                            Some(dimension) => {
                                self.expect_dimension(bound, dimension);
                            }
                            None => {
                                self.wrong_type(
                                    "a feature like `distance(a, b)`",
                                    &feature_value.ty,
                                    span,
                                    None,
                                );
                            }
                        }
                    }
                    [(op1, middle), (op2, last)] => {
                        if op1 != op2 {
                            self.problems.push(CheckError::MixedComparisons { span });
                            return;
                        }
                        let Some(dimension) = self.feature(middle) else {
                            return;
                        };
                        let a = self.expect_dimension(first, dimension);
                        let b = self.expect_dimension(last, dimension);
                        if *op1 == Comparison::AtMost {
                            self.ordered_bounds(&a, first.span, &b, last.span, dimension);
                        } else {
                            self.ordered_bounds(&b, last.span, &a, first.span, dimension);
                        }
                    }
                    _ => {}
                }
            }
        }
    }

    /// Infers a bounded feature and returns its dimension.
    fn feature(&mut self, feature: &sot_lang::ast::Expr) -> Option<Dimension> {
        let value = self.infer(feature);
        let dimension = feature_dimension_of(&value.ty);
        if dimension.is_none() && value.ty != Ty::Unknown {
            self.wrong_type(
                "a feature like `joint_position` or `distance(a, b)`",
                &value.ty,
                feature.span,
                None,
            );
        }
        dimension
    }

    fn stack(&mut self, stack: &StackItem) {
        let mut seen: HashMap<&str, Span> = HashMap::new();
        for level in &stack.levels {
            for entry in &level.entries {
                self.expect_decl(&entry.name, "a task or limit", |kind| {
                    matches!(kind, DeclKind::Task(_) | DeclKind::Limit)
                });
                if let Some(first) = seen.get(entry.name.name.as_str()) {
                    self.problems.push(CheckError::DuplicateEntry {
                        name: entry.name.name.clone(),
                        stack: stack.name.name.clone(),
                        span: entry.name.span,
                        first: *first,
                    });
                } else {
                    seen.insert(&entry.name.name, entry.name.span);
                }
                if let Some(weight) = &entry.weight {
                    let value = self.expect_dimension(weight, Dimension::NONE);
                    self.positive(&value, weight.span, "the weight", "weight 0.5", true);
                }
            }
            if let Some(damping) = &level.damping {
                let value = self.expect_dimension(damping, Dimension::NONE);
                self.positive(&value, damping.span, "the damping", "damping 0.05", false);
            }
        }
    }
}

/// The dimension of a bounded feature: a feature, or a task's feature.
fn feature_dimension_of(ty: &Ty) -> Option<Dimension> {
    match ty {
        Ty::Feature(dimension) => Some(*dimension),
        Ty::Task(TaskKind::Com | TaskKind::Position | TaskKind::Placement) => {
            Some(Dimension::LENGTH)
        }
        Ty::Task(TaskKind::Orientation | TaskKind::Posture) => Some(Dimension::ANGLE),
        Ty::Task(TaskKind::Force) => Some(Dimension::FORCE),
        _ => None,
    }
}
