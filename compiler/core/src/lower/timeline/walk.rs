//! Lowering of `walk { ... }`: the footsteps planned from the nominal stance by ZMP preview
//! control, then written into the timeline's state as the contact changes of each step (the
//! lift-off foot released over a ramp, the landing foot made), the flying foot's trajectory and
//! the footprint it then holds, and the CoM's planned spline. The checks that need the robot
//! come first: both feet in contact when the walk starts, each footprint within the leg's
//! reach, feet that do not overlap, steps long enough, and a walk that ends before the piece.

use sot_lang::ast::{Expr, ExprKind, Property};
use sot_lang::Span;
use sot_model::model::FrameId;
use sot_schedule::{Change, Feature, Transition};

use super::{seconds, Segment, Source, State};
use crate::lower::error::LowerError;
use crate::lower::Lowerer;
use crate::walk::plan::{self, Foot, Footprint, Footstep, Landing, Timing, WalkPlan};
use crate::walk::{expand, preview, swing, StepGroup};

/// Single support when the walk does not say (s): HRP-2's 0.8 s step with [`DOUBLE_SUPPORT`].
const SINGLE_SUPPORT: f64 = 0.6;
/// Double support when the walk does not say (s).
const DOUBLE_SUPPORT: f64 = 0.2;
/// The flying foot's clearance when the walk does not say (m).
const STEP_HEIGHT: f64 = 0.05;
/// The longest release ramp of a lifting foot (s): its force goes to zero over the end of the
/// double support, at most this long.
const RELEASE_RAMP: f64 = 0.1;
/// The longest make ramp of a landing foot (s): its share of the load comes in over the start
/// of the double support, at most this long, as a `contact … over` does; a foot whose force
/// bounds switch on at once at touch-down steps the legs' torques.
const MAKE_RAMP: f64 = 0.2;
/// The shortest single support (s): a swing faster than this asks the leg for more than
/// humanoid actuators give (the flying foot's peak acceleration grows as `1/T²`).
pub(super) const MIN_SINGLE_SUPPORT: f64 = 0.3;
/// The shortest double support (s): the ZMP's transfer between the feet.
pub(super) const MIN_DOUBLE_SUPPORT: f64 = 0.1;
/// The smallest sideways distance between the centres of the two footprints, as a fraction of
/// the sole's width: closer, the soles overlap by more than a quarter of their width (the
/// humanoid's own stance has its soles 12 cm apart for 13 cm wide soles).
const OVERLAP_FRACTION: f64 = 0.75;

/// A walk's written parameters, evaluated.
struct WalkInput<'p> {
    feet: [&'p sot_lang::Ident; 2],
    swing: [&'p sot_lang::Ident; 2],
    com: &'p sot_lang::Ident,
    groups: Vec<(StepGroup, Span)>,
    single: (f64, Option<Span>),
    double: (f64, Option<Span>),
    height: f64,
}

/// Where a walk left the feet and the CoM.
#[derive(Debug, Clone)]
pub(super) struct WalkEnd {
    /// The feet's contacts, left then right.
    pub(super) contacts: [String; 2],
    /// The final footprints, left then right.
    pub(super) feet: [Footprint; 2],
    /// The CoM's ground projection at the end, at rest (m, world).
    pub(super) com: [f64; 2],
}

fn names(value: &Expr) -> Vec<&sot_lang::Ident> {
    match &value.kind {
        ExprKind::Tuple(items) => items
            .iter()
            .filter_map(|item| match &item.kind {
                ExprKind::Path(path) if path.len() == 1 => Some(&path[0]),
                _ => None,
            })
            .collect(),
        ExprKind::Path(path) if path.len() == 1 => vec![&path[0]],
        _ => Vec::new(),
    }
}

impl<'p> Lowerer<'p, '_> {
    fn walk_input(&mut self, properties: &'p [Property]) -> Option<WalkInput<'p>> {
        let get = |key: &str| properties.iter().find(|p| p.key.name == key);
        let feet = names(&get("feet")?.value);
        let swing_tasks = names(&get("swing")?.value);
        let com = names(&get("com")?.value);
        let (&[left, right], &[lswing, rswing], &[com]) =
            (feet.as_slice(), swing_tasks.as_slice(), com.as_slice())
        else {
            return None;
        };
        let mut groups = Vec::new();
        let ExprKind::List(items) = &get("steps")?.value.kind else {
            return None;
        };
        for item in items {
            let ExprKind::Call(callee, arguments) = &item.kind else {
                return None;
            };
            let ExprKind::Path(path) = &callee.kind else {
                return None;
            };
            let mut values = Vec::new();
            for argument in arguments {
                values.push(self.typed.constant(&argument.value)?);
            }
            let at = |i: usize| values.get(i).copied().unwrap_or(0.0);
            let count = |i: usize| at(i).round().max(0.0) as usize;
            let group = match path[0].name.as_str() {
                "forward" => StepGroup::Forward {
                    count: count(0),
                    length: at(1),
                },
                "turn" => StepGroup::Turn {
                    angle: at(0),
                    count: count(1),
                },
                "side" => StepGroup::Side {
                    count: count(0),
                    distance: at(1),
                },
                name => StepGroup::One(Footstep {
                    foot: if name == "left" {
                        Foot::Left
                    } else {
                        Foot::Right
                    },
                    landing: Landing::Relative {
                        dx: at(0),
                        dy: at(1),
                        yaw: at(2),
                    },
                }),
            };
            groups.push((group, item.span));
        }
        let duration = |key: &str, default: f64| match get(key) {
            Some(property) => self
                .typed
                .constant(&property.value)
                .map(|value| (value, Some(property.value.span))),
            None => Some((default, None)),
        };
        let single = duration("single_support", SINGLE_SUPPORT)?;
        let double = duration("double_support", DOUBLE_SUPPORT)?;
        let height = duration("height", STEP_HEIGHT)?.0;
        Some(WalkInput {
            feet: [left, right],
            swing: [lswing, rswing],
            com,
            groups,
            single,
            double,
            height,
        })
    }

    /// The footprint of a contact's sole at the nominal stance, and the sole's height.
    fn nominal_footprint(&self, contact: &str) -> Option<(Footprint, f64, FrameId)> {
        let (contact, _, _) = self.contacts.get(contact)?;
        let frame = FrameId(contact.frame.index as usize);
        let pose = self.robot.placement(frame);
        let rotation = &pose.rotation;
        let footprint = Footprint {
            x: pose.translation.x,
            y: pose.translation.y,
            yaw: rotation[(1, 0)].atan2(rotation[(0, 0)]),
        };
        Some((footprint, pose.translation.z, frame))
    }

    /// Lowers `walk { ... }` starting at `start`.
    pub(super) fn walk(
        &mut self,
        state: &mut State<'p>,
        properties: &'p [Property],
        span: Span,
        start: f64,
        horizon: f64,
    ) {
        let Some(input) = self.walk_input(properties) else {
            return;
        };
        // The walk starts from the nominal stance with both feet down.
        for foot in input.feet {
            if !state.contacts.contains_key(&foot.name) {
                self.report(LowerError::WalkWithoutSupport {
                    contact: foot.name.clone(),
                    time: seconds(start),
                    span: foot.span,
                });
                return;
            }
        }
        for task in input.swing.iter().chain([&input.com]) {
            if !state.open.contains_key(&task.name) {
                self.not_present(&task.name, task.span, start, "walk with");
                return;
            }
        }
        let (Some((nominal_left, ground, left_frame)), Some((nominal_right, _, right_frame))) = (
            self.nominal_footprint(&input.feet[0].name),
            self.nominal_footprint(&input.feet[1].name),
        ) else {
            return;
        };
        // The first walk starts from the nominal stance; a later walk of the same feet starts
        // where the last one left them, with the CoM at rest over them.
        let feet_names = [input.feet[0].name.clone(), input.feet[1].name.clone()];
        let previous = state
            .walked
            .as_ref()
            .filter(|end| end.contacts == feet_names)
            .cloned();
        let (left, right) = match &previous {
            Some(end) => (end.feet[0], end.feet[1]),
            None => (nominal_left, nominal_right),
        };
        for (value, minimum, what) in [
            (input.single, MIN_SINGLE_SUPPORT, "single_support"),
            (input.double, MIN_DOUBLE_SUPPORT, "double_support"),
        ] {
            if value.0 < minimum {
                self.report(LowerError::StepTooShort {
                    what,
                    value: seconds(value.0),
                    minimum: seconds(minimum),
                    span: value.1.unwrap_or(span),
                });
                return;
            }
        }
        let com = self.robot.com();
        let com_height = com.z - ground;
        let com_xy = previous.as_ref().map_or([com.x, com.y], |end| end.com);
        let Ok(gains) = preview::PreviewGains::new(preview::PreviewParams::kajita(com_height))
        else {
            return;
        };
        let start_feet = [left, right];
        // Expand group by group, to name the group of a footprint that fails a check.
        let mut steps: Vec<Footstep> = Vec::new();
        let mut spans: Vec<Span> = Vec::new();
        for (group, group_span) in &input.groups {
            let before = plan::place(start_feet, &steps);
            let mut feet = start_feet;
            for (foot, _, to) in &before {
                feet[usize::from(*foot == Foot::Right)] = *to;
            }
            let more = expand(std::slice::from_ref(group), feet);
            spans.extend(std::iter::repeat_n(*group_span, more.len()));
            steps.extend(more);
        }
        if !self.check_footprints(start_feet, &steps, &spans, [left_frame, right_frame]) {
            return;
        }
        let timing = Timing {
            single_support: input.single.0,
            double_support: input.double.0,
            lead: gains.params.horizon as f64 * gains.params.dt,
            first_transfer: (2.0 * input.double.0).max(0.5),
            final_transfer: (2.0 * input.double.0).max(0.5),
        };
        let planned = plan::plan(start_feet, com_xy, &steps, timing, &gains);
        if start + planned.duration > horizon {
            self.report(LowerError::WalkPastEnd {
                end: seconds(plan::round_time(start + planned.duration)),
                horizon: seconds(horizon),
                span,
            });
            return;
        }
        self.write_walk(state, &input, &planned, start, ground);
        let last = planned.com.last().map_or(com_xy, |c| [c[0][0], c[1][0]]);
        state.walked = Some(WalkEnd {
            contacts: feet_names,
            feet: planned.final_feet,
            com: last,
        });
    }

    /// Checks each footprint against the other foot's: reach and overlap.
    fn check_footprints(
        &mut self,
        start: [Footprint; 2],
        steps: &[Footstep],
        spans: &[Span],
        frames: [FrameId; 2],
    ) -> bool {
        let reach = self.step_reach(frames);
        let width = self
            .contacts
            .values()
            .filter(|(contact, _, _)| frames.contains(&FrameId(contact.frame.index as usize)))
            .find_map(|(contact, _, _)| match contact.shape {
                sot_schedule::contact::ContactShape::Plane { size } => Some(size[1]),
                _ => None,
            })
            .unwrap_or(0.0);
        let mut feet = start;
        let mut ok = true;
        for (i, (foot, _, to)) in plan::place(start, steps).into_iter().enumerate() {
            let other = feet[usize::from(foot.other() == Foot::Right)];
            // The landing point in the support foot's frame.
            let (sin, cos) = other.yaw.sin_cos();
            let (ex, ey) = (to.x - other.x, to.y - other.y);
            let (dx, dy) = (cos * ex + sin * ey, -sin * ex + cos * ey);
            let distance = dx.hypot(dy);
            if let Some((reach, hips)) = reach {
                // The leg reaches `reach` horizontally from under its hip; the hips are
                // `hips` apart across the body.
                let beyond = dx.hypot((dy.abs() - hips).max(0.0));
                if beyond > 2.0 * reach {
                    self.report(LowerError::FootprintOutOfReach {
                        step: i + 1,
                        distance: format!("{:.3} m", distance),
                        reach: format!("{:.3} m", 2.0 * reach),
                        span: spans[i],
                    });
                    ok = false;
                }
            }
            // The side of the body the foot must stay on.
            let wrong_side = dy * foot.side() < OVERLAP_FRACTION * width;
            if width > 0.0 && wrong_side {
                self.report(LowerError::FeetOverlap {
                    step: i + 1,
                    foot: match foot {
                        Foot::Left => "left",
                        Foot::Right => "right",
                    },
                    gap: format!("{:.3} m", dy.abs()),
                    width: format!("{:.3} m", OVERLAP_FRACTION * width),
                    span: spans[i],
                });
                ok = false;
            }
            if !ok {
                // One problem, one error: the footsteps after it follow from it.
                return false;
            }
            feet[usize::from(foot == Foot::Right)] = to;
        }
        ok
    }

    /// How far a leg reaches horizontally from under its hip at the nominal hip height, from the
    /// URDF's kinematics (the sum of the link lengths from the hip joint to the sole), and the
    /// distance between the hips.
    fn step_reach(&self, frames: [FrameId; 2]) -> Option<(f64, f64)> {
        let model = &self.robot.input.model;
        // The hip is the joint whose parent is the base's joint.
        let root = if model.base() == sot_schedule::BaseKind::FreeFlyer {
            sot_model::model::JointId(1)
        } else {
            sot_model::model::JointId(0)
        };
        let mut chains = Vec::new();
        for frame in frames {
            let sole = self.robot.placement(frame).translation;
            let mut points = vec![sole];
            let mut joint = model.frame(frame).joint;
            while joint.0 > root.0 {
                points.push(self.robot.joint_placement(joint).translation);
                if model.joint(joint).parent == root {
                    break;
                }
                joint = model.joint(joint).parent;
            }
            let hip = *points.last()?;
            let length: f64 = points
                .windows(2)
                .map(|pair| (pair[1] - pair[0]).norm())
                .sum();
            let height = hip.z - sole.z;
            if length <= height {
                return None;
            }
            chains.push((hip, (length * length - height * height).sqrt()));
        }
        let hips = (chains[0].0 - chains[1].0).xy().norm();
        Some((chains[0].1.min(chains[1].1), hips))
    }

    /// Writes the plan into the timeline's state.
    fn write_walk(
        &mut self,
        state: &mut State<'p>,
        input: &WalkInput<'p>,
        planned: &WalkPlan,
        start: f64,
        ground: f64,
    ) {
        let com = swing::com_spline(planned);
        self.planned_follow(state, &input.com.name, start, com);
        let release = RELEASE_RAMP.min(input.double.0 / 2.0);
        let make = MAKE_RAMP.min(input.double.0);
        for step in &planned.steps {
            let index = usize::from(step.foot == Foot::Right);
            let contact = &input.feet[index].name;
            let task = &input.swing[index].name;
            let (lift, land) = (
                plan::round_time(start + step.lift),
                plan::round_time(start + step.land),
            );
            if let Some(from) = state.contacts.remove(contact) {
                self.close_contact(state, contact, from, lift);
            }
            state.transitions.push(Transition {
                start: plan::round_time(lift - release),
                end: lift,
                change: Change::ReleaseContact {
                    contact: contact.clone(),
                },
            });
            self.planned_follow(state, task, lift, swing::swing(step, ground, input.height));
            self.planned_follow(state, task, land, swing::hold(&step.to, ground));
            state.contacts.insert(contact.clone(), land);
            if let Some((made, _, _)) = self.contacts.get(contact.as_str()) {
                state.footprints.push(sot_schedule::Footprint {
                    contact: contact.clone(),
                    frame: made.frame.clone(),
                    time: land,
                    position: [step.to.x, step.to.y, ground],
                    yaw: step.to.yaw,
                });
            }
            state.transitions.push(Transition {
                start: land,
                end: plan::round_time(land + make),
                change: Change::MakeContact {
                    contact: contact.clone(),
                },
            });
        }
    }

    /// `task follows` a planned generator from `at`.
    fn planned_follow(
        &mut self,
        state: &mut State<'p>,
        task: &str,
        at: f64,
        generator: sot_schedule::Generator,
    ) {
        let Some(segment) = state.open.get(task).copied() else {
            return;
        };
        if let Some(decl) = self.tasks.get(task) {
            if !matches!(
                decl.feature,
                Some(Feature::Placement { .. } | Feature::Com { .. })
            ) {
                return;
            }
        }
        self.close(state, task, at);
        state.planned.push(generator);
        state.open.insert(
            task.to_string(),
            Segment {
                from: at,
                since: at,
                source: Source::Planned(state.planned.len() - 1),
                ..segment
            },
        );
    }
}
