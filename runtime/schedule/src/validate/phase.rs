//! Checks of a phase's contents: contacts, tasks, limits and the indices they name.

use std::collections::{BTreeMap, BTreeSet};

use super::super::contact::{Contact, ContactShape};
use super::super::error::ScheduleError;
use super::super::limit::{JointBounds, LimitKind};
use super::super::reference::Generator;
use super::super::robot::{BaseKind, JointRef};
use super::super::task::{Feature, Tolerance};
use super::super::transition::Change;
use super::super::{Phase, Schedule};
use super::anchor::check_anchors;
use super::generator::{check_generator, check_offset_base};
use super::{finite, finite_item, invalid, non_negative, out_of_range, positive, Tables};

pub(super) fn check_phase(
    schedule: &Schedule,
    tables: &Tables,
    index: usize,
    phase: &Phase,
) -> Result<(), ScheduleError> {
    let at = format!("phases[{index}]");
    let mut contact_names = BTreeSet::new();
    for (position, contact) in phase.contacts.iter().enumerate() {
        let at = format!("{at}.contacts[{position}]");
        if !contact_names.insert(contact.name.as_str()) {
            return Err(ScheduleError::DuplicateName {
                at,
                what: "contact",
                name: contact.name.clone(),
            });
        }
        check_contact(tables, &at, contact)?;
    }
    if phase.flight && !phase.contacts.is_empty() {
        return Err(invalid(
            &format!("{at}.flight"),
            "a flight phase has contacts",
            "remove the contacts, or set `flight` to false",
        ));
    }
    if !phase.flight && phase.contacts.is_empty() && schedule.robot.base == BaseKind::FreeFlyer {
        return Err(ScheduleError::UndeclaredFlight {
            index,
            start: phase.start,
        });
    }
    let mut task_names: BTreeMap<&str, usize> = BTreeMap::new();
    let mut limit_names = BTreeSet::new();
    for (level_index, level) in phase.levels.iter().enumerate() {
        if let Some(damping) = level.damping {
            non_negative(&format!("{at}.levels[{level_index}]"), "damping", damping)?;
        }
        for (position, task) in level.tasks.iter().enumerate() {
            let at = format!("{at}.levels[{level_index}].tasks[{position}]");
            if let Some(&other) = task_names.get(task.name.as_str()) {
                if other == level_index || !moving(schedule, phase, &task.name) {
                    return Err(ScheduleError::DuplicateName {
                        at,
                        what: "task",
                        name: task.name.clone(),
                    });
                }
            }
            task_names.insert(&task.name, level_index);
            let dim = check_feature(tables, &format!("{at}.feature"), &task.feature, phase)?;
            non_negative(&at, "gains.kp", task.gains.kp)?;
            non_negative(&at, "gains.kv", task.gains.kv)?;
            positive(&at, "weight", task.weight)?;
            if let Some(tolerance) = &task.tolerance {
                check_tolerance(&at, tolerance)?;
            }
            let since = task.reference.since;
            finite(&at, "reference.since", since)?;
            if since > phase.start {
                return Err(out_of_range(
                    &format!("{at}.reference.since"),
                    since,
                    &format!("at most the phase's start, {} s", phase.start),
                ));
            }
            let generator_at = format!("{at}.reference.generator");
            check_generator(&generator_at, &task.reference.generator, dim, false)?;
            check_anchors(
                tables,
                &generator_at,
                &task.reference.generator,
                &task.feature,
            )?;
            if let Generator::Offset { task: base, .. } = &task.reference.generator {
                check_offset_base(&generator_at, phase, &task.name, base, dim)?;
            }
        }
        for (position, limit) in level.limits.iter().enumerate() {
            let at = format!("{at}.levels[{level_index}].limits[{position}]");
            if !limit_names.insert(limit.name.as_str()) {
                return Err(ScheduleError::DuplicateName {
                    at,
                    what: "limit",
                    name: limit.name.clone(),
                });
            }
            check_limit(tables, &at, &limit.kind, phase)?;
        }
    }
    if let Some(name) = limit_names
        .iter()
        .find(|name| task_names.contains_key(*name))
    {
        return Err(ScheduleError::DuplicateName {
            at,
            what: "task or limit",
            name: (*name).to_owned(),
        });
    }
    Ok(())
}

/// Whether a move transition of `task` covers `phase`.
/// A tolerance states a distance, an angle or both, each finite and greater than zero.
fn check_tolerance(at: &str, tolerance: &Tolerance) -> Result<(), ScheduleError> {
    if tolerance.distance.is_none() && tolerance.angle.is_none() {
        return Err(invalid(
            &format!("{at}.tolerance"),
            "the tolerance states neither a distance nor an angle",
            "give `distance` (m), `angle` (rad) or both, or leave `tolerance` out",
        ));
    }
    if let Some(distance) = tolerance.distance {
        positive(at, "tolerance.distance", distance)?;
    }
    if let Some(angle) = tolerance.angle {
        positive(at, "tolerance.angle", angle)?;
    }
    Ok(())
}

fn moving(schedule: &Schedule, phase: &Phase, task: &str) -> bool {
    schedule.transitions.iter().any(|transition| {
        matches!(&transition.change, Change::MoveTask { task: moved, .. } if moved == task)
            && transition.start <= phase.start
            && phase.end <= transition.end
    })
}

fn check_contact(tables: &Tables, at: &str, contact: &Contact) -> Result<(), ScheduleError> {
    tables.frame(&format!("{at}.frame"), &contact.frame)?;
    positive(at, "friction", contact.friction)?;
    let bounds = contact.normal_force;
    non_negative(at, "normal_force.min", bounds.min)?;
    finite(at, "normal_force.max", bounds.max)?;
    if bounds.max < bounds.min {
        return Err(out_of_range(
            &format!("{at}.normal_force.max"),
            bounds.max,
            &format!("at least `normal_force.min`, {} N", bounds.min),
        ));
    }
    match &contact.shape {
        ContactShape::Plane { size } => {
            positive(&format!("{at}.shape.size[0]"), "", size[0])?;
            positive(&format!("{at}.shape.size[1]"), "", size[1])?;
            if contact.points < 3 {
                return Err(out_of_range(
                    &format!("{at}.points"),
                    f64::from(contact.points),
                    "at least 3 for a plane contact",
                ));
            }
        }
        ContactShape::Point => {
            if contact.points != 1 {
                return Err(out_of_range(
                    &format!("{at}.points"),
                    f64::from(contact.points),
                    "1 for a point contact",
                ));
            }
        }
    }
    Ok(())
}

/// Checks a feature and returns its dimension.
fn check_feature(
    tables: &Tables,
    at: &str,
    feature: &Feature,
    phase: &Phase,
) -> Result<usize, ScheduleError> {
    for frame in feature.frames() {
        tables.frame(at, frame)?;
    }
    check_joint_list(
        tables,
        at,
        feature.joints(),
        matches!(feature, Feature::Posture { .. }),
    )?;
    if let (Some(axes), Some(allowed)) = (feature.axes(), feature.allowed_axes()) {
        if axes.is_empty() {
            return Err(invalid(
                &format!("{at}.axes"),
                "no axis is selected",
                "select at least one axis",
            ));
        }
        for (position, axis) in axes.iter().enumerate() {
            if !allowed.contains(axis) {
                return Err(invalid(
                    &format!("{at}.axes[{position}]"),
                    &format!(
                        "a `{}` feature has no axis `{}`",
                        feature.kind_name(),
                        axis.as_str()
                    ),
                    &format!(
                        "use axes among {}",
                        allowed
                            .iter()
                            .map(|axis| format!("`{}`", axis.as_str()))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ));
            }
            if axes[..position].contains(axis) {
                return Err(invalid(
                    &format!("{at}.axes[{position}]"),
                    &format!("axis `{}` is selected twice", axis.as_str()),
                    "select each axis once",
                ));
            }
        }
    }
    if let Feature::Gaze { axis, .. } = feature {
        for (component, value) in axis.iter().enumerate() {
            finite_item(at, "axis", component, *value)?;
        }
        if axis.iter().all(|value| *value == 0.0) {
            return Err(invalid(
                &format!("{at}.axis"),
                "the optical axis is zero",
                "give the camera's optical axis in its frame, like `[0.0, 0.0, 1.0]`",
            ));
        }
    }
    feature.dim(&phase.contacts).ok_or_else(|| {
        let name = match feature {
            Feature::ContactForce { contact } => contact.clone(),
            _ => String::new(),
        };
        ScheduleError::UnknownName {
            at: format!("{at}.contact"),
            what: "contact",
            name,
            place: "the phase".into(),
        }
    })
}

fn check_joint_list(
    tables: &Tables,
    at: &str,
    joints: &[JointRef],
    required: bool,
) -> Result<(), ScheduleError> {
    if required && joints.is_empty() {
        return Err(invalid(
            &format!("{at}.joints"),
            "no joint is listed",
            "list at least one joint",
        ));
    }
    for (position, joint) in joints.iter().enumerate() {
        let joint_at = || format!("{at}.joints[{position}]");
        if tables.joints.get(&joint.name) != Some(&joint.index) {
            tables.joint(&joint_at(), joint)?;
        }
        if joints[..position]
            .iter()
            .any(|other| other.name == joint.name)
        {
            return Err(ScheduleError::DuplicateName {
                at: joint_at(),
                what: "joint",
                name: joint.name.clone(),
            });
        }
    }
    Ok(())
}

fn check_limit(
    tables: &Tables,
    at: &str,
    kind: &LimitKind,
    phase: &Phase,
) -> Result<(), ScheduleError> {
    match kind {
        LimitKind::JointPosition { joints, bounds }
        | LimitKind::JointVelocity { joints, bounds }
        | LimitKind::JointTorque { joints, bounds }
        | LimitKind::JointTorqueRate { joints, bounds } => {
            // An empty list with URDF bounds means every actuated joint.
            let explicit = matches!(bounds, JointBounds::Explicit { .. });
            if !explicit && matches!(kind, LimitKind::JointTorqueRate { .. }) {
                return Err(invalid(
                    &format!("{at}.kind.bounds"),
                    "a URDF has no torque rate",
                    "give explicit bounds in N m/s, e.g. `{\"from\": \"explicit\", \"lower\": [-1500], \"upper\": [1500]}`",
                ));
            }
            check_joint_list(tables, &format!("{at}.kind"), joints, explicit)?;
            if let JointBounds::Explicit { lower, upper } = bounds {
                for (name, list) in [("lower", lower), ("upper", upper)] {
                    if list.len() != joints.len() {
                        return Err(ScheduleError::DimensionMismatch {
                            at: format!("{at}.kind.bounds.{name}"),
                            expected: joints.len(),
                            found: list.len(),
                        });
                    }
                }
                for (position, (lo, hi)) in lower.iter().zip(upper).enumerate() {
                    finite_item(at, "kind.bounds.lower", position, *lo)?;
                    finite_item(at, "kind.bounds.upper", position, *hi)?;
                    if hi < lo {
                        return Err(out_of_range(
                            &format!("{at}.kind.bounds.upper[{position}]"),
                            *hi,
                            &format!("at least the lower bound {lo}"),
                        ));
                    }
                }
            }
        }
        LimitKind::Feature {
            feature,
            lower,
            upper,
        } => {
            let dim = check_feature(tables, &format!("{at}.kind.feature"), feature, phase)?;
            for (name, list) in [("lower", lower), ("upper", upper)] {
                if list.len() != dim {
                    return Err(ScheduleError::DimensionMismatch {
                        at: format!("{at}.kind.{name}"),
                        expected: dim,
                        found: list.len(),
                    });
                }
            }
            for (position, (lo, hi)) in lower.iter().zip(upper).enumerate() {
                if let Some(lo) = lo {
                    finite_item(at, "kind.lower", position, *lo)?;
                }
                if let Some(hi) = hi {
                    finite_item(at, "kind.upper", position, *hi)?;
                }
                if let (Some(lo), Some(hi)) = (lo, hi) {
                    if hi < lo {
                        return Err(out_of_range(
                            &format!("{at}.kind.upper[{position}]"),
                            *hi,
                            &format!("at least the lower bound {lo}"),
                        ));
                    }
                }
                if lo.is_none() && hi.is_none() {
                    return Err(invalid(
                        &format!("{at}.kind"),
                        &format!("component {position} has neither bound"),
                        "give a lower or an upper bound for every component",
                    ));
                }
            }
        }
    }
    Ok(())
}
