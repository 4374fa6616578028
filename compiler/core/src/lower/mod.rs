//! The lowering of a checked piece to a [`Schedule`], with the checks that need the robot
//! model: names of the URDF, limits, trajectory files, the timeline's state and the budget.
//!
//! Like the rest of the core it does no IO: the CLI reads the URDF and the trajectory files
//! the piece names ([`files_named`]) and hands over their bytes.

mod anchor;
pub mod bvh;
pub mod error;
mod items;
mod mocap;
mod phase_checks;
mod reference;
pub mod robot;
pub mod srdf;
mod start;
mod task_ref;
mod timeline;
pub mod urdf_site;
mod values;

use std::collections::{BTreeMap, HashMap, HashSet};

use sot_lang::ast::{Binding, Expr, ExprKind, ItemKind, LimitItem, Piece, StackItem};
use sot_lang::Span;
use sot_model::model::{FrameId, JointId};
use sot_schedule::{
    BaseKind, Contact, FrameRef, JointRef, Limit, Robot as ScheduleRobot, Schedule,
    DEFAULT_CONTROL_PERIOD, SCHEMA_VERSION,
};

use crate::check::builtin::Builtin;
use crate::check::typed::Typed;
pub use error::LowerError;
use robot::Robot;
pub use robot::RobotInput;

/// A file the piece names (a trajectory), as the CLI loaded it.
#[derive(Clone, Debug)]
pub struct FileInput {
    /// The path as the schedule names it (relative to the schedule file, `/` separators).
    pub schedule_path: String,
    /// The bytes, or why they could not be read.
    pub bytes: Result<Vec<u8>, String>,
}

/// Everything the lowering needs besides the piece.
#[derive(Clone, Copy, Debug)]
pub struct Inputs<'a> {
    /// The robot.
    pub robot: RobotInput<'a>,
    /// The files the piece names, by the path written in the piece.
    pub files: &'a BTreeMap<String, FileInput>,
    /// The control period, s.
    pub control_period: f64,
}

impl<'a> Inputs<'a> {
    /// Inputs with the default control period.
    pub fn new(robot: RobotInput<'a>, files: &'a BTreeMap<String, FileInput>) -> Inputs<'a> {
        Inputs {
            robot,
            files,
            control_period: DEFAULT_CONTROL_PERIOD,
        }
    }
}

/// The robot item of a piece: its name, URDF path as written and base, for the CLI to load.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RobotRequest {
    /// The URDF path as written, relative to the piece.
    pub urdf: String,
    /// How the base is attached (`base: free_flyer` or `base: fixed`, the default).
    pub base: BaseKind,
    /// The span of the path, for IO errors.
    pub span: Span,
}

/// The robot the piece declares, if any.
pub fn robot_request(piece: &Piece) -> Option<RobotRequest> {
    piece.items.iter().find_map(|item| match &item.kind {
        ItemKind::Robot(robot) => Some(RobotRequest {
            urdf: robot.urdf.value.clone(),
            base: if robot.properties.iter().any(|property| {
                property.key.name == "base"
                    && matches!(&property.value.kind, ExprKind::Path(p) if p[0].name == "free_flyer")
            }) {
                BaseKind::FreeFlyer
            } else {
                BaseKind::Fixed
            },
            span: robot.urdf.span,
        }),
        _ => None,
    })
}

/// The files a checked piece names besides the URDF, in order: the robot's SRDF
/// (`srdf: "..."`), then the trajectory files (the first argument of each `track(...)` and
/// `mocap(...)`).
pub fn files_named(checked: &crate::Checked) -> Vec<String> {
    fn visit(typed: &Typed, expr: &Expr, out: &mut Vec<String>) {
        match &expr.kind {
            ExprKind::Call(callee, arguments) => {
                if typed.calls(expr, Builtin::Track) || typed.calls(expr, Builtin::Mocap) {
                    if let Some(ExprKind::String(path)) = arguments.first().map(|a| &a.value.kind) {
                        if !out.contains(path) {
                            out.push(path.clone());
                        }
                    }
                }
                visit(typed, callee, out);
                for argument in arguments {
                    visit(typed, &argument.value, out);
                }
            }
            ExprKind::Field(inner, _) | ExprKind::Paren(inner) | ExprKind::Neg(inner) => {
                visit(typed, inner, out)
            }
            ExprKind::Tuple(items) | ExprKind::List(items) | ExprKind::Size(items) => {
                items.iter().for_each(|item| visit(typed, item, out))
            }
            ExprKind::Binary(a, _, b) | ExprKind::Range(a, b) => {
                visit(typed, a, out);
                visit(typed, b, out);
            }
            ExprKind::Spline { keys, .. } => {
                keys.iter().for_each(|key| visit(typed, &key.value, out))
            }
            _ => {}
        }
    }
    let (piece, typed) = (&checked.piece, &checked.typed);
    let mut out = Vec::new();
    for item in &piece.items {
        match &item.kind {
            ItemKind::Robot(robot) => {
                if let Some(path) = start::srdf_named(robot) {
                    if !out.contains(&path) {
                        out.push(path);
                    }
                }
            }
            ItemKind::Task(binding) | ItemKind::Let(binding) => {
                binding
                    .properties
                    .iter()
                    .for_each(|p| visit(typed, &p.value, &mut out));
                visit(typed, &binding.value, &mut out);
            }
            ItemKind::Timeline(timeline) => {
                for entry in &timeline.entries {
                    for action in &entry.actions {
                        if let sot_lang::ast::ActionKind::Follow { reference, .. } = &action.kind {
                            visit(typed, reference, &mut out);
                        }
                    }
                }
            }
            _ => {}
        }
    }
    out
}

/// A declared task, lowered but for its reference.
pub(crate) struct TaskDecl<'p> {
    /// The declaration.
    pub binding: &'p Binding,
    /// The lowered feature; `None` after an error.
    pub feature: Option<sot_schedule::Feature>,
    /// The gains.
    pub gains: sot_schedule::Gains,
    /// What the piece promises of the task's error, if it says.
    pub tolerance: Option<sot_schedule::Tolerance>,
    /// The order of declaration.
    pub order: usize,
}

/// The state of the lowering of one piece.
pub(crate) struct Lowerer<'p, 'r> {
    /// Whether the lowering builds the schedule (and not only its problems).
    pub schedule: bool,
    /// The piece.
    pub piece: &'p Piece,
    /// What the checks found of its expressions.
    pub typed: &'p Typed,
    /// The robot.
    pub robot: Robot<'r>,
    /// The loaded files.
    pub files: &'r BTreeMap<String, FileInput>,
    /// The values of the `let`s.
    pub lets: HashMap<String, &'p Expr>,
    /// The values of the `frame`s.
    pub frames: HashMap<String, &'p Expr>,
    /// The lowered contacts with their spans, by name.
    pub contacts: BTreeMap<String, (Contact, Span, usize)>,
    /// The tasks, by name.
    pub tasks: HashMap<String, TaskDecl<'p>>,
    /// The lowered limits with their spans and order, by name.
    pub limits: HashMap<String, (Limit, usize)>,
    /// The stacks, by name.
    pub stacks: HashMap<String, &'p StackItem>,
    /// Frames the schedule names.
    pub frame_table: BTreeMap<u32, String>,
    /// Joints the schedule names.
    pub joint_table: BTreeMap<u32, String>,
    /// The problems found.
    pub problems: Vec<LowerError>,
    reported: HashSet<(usize, usize, String)>,
    /// The tasks whose `ref` is being evaluated through `task.ref`, to detect cycles.
    pub ref_chain: Vec<String>,
    /// Files the lowering derives (trajectories converted from motion capture), by path
    /// relative to the schedule.
    pub generated: BTreeMap<String, Vec<u8>>,
}

/// Checks a piece against its robot and lowers it. The piece must have passed the checks
/// without errors. Returns the schedule when no error was found, and every problem found.
pub fn lower(
    piece: &Piece,
    typed: &Typed,
    inputs: Inputs<'_>,
) -> (Option<Schedule>, Vec<LowerError>) {
    let (schedule, problems, _) = lower_with_generated(piece, typed, inputs);
    (schedule, problems)
}

/// [`lower`], also returning the files the schedule references that the lowering derives
/// (trajectories converted from motion capture), by path relative to the schedule. The caller
/// writes them beside the schedule.
pub fn lower_with_generated(
    piece: &Piece,
    typed: &Typed,
    inputs: Inputs<'_>,
) -> (Option<Schedule>, Vec<LowerError>, BTreeMap<String, Vec<u8>>) {
    lower_inner(piece, typed, inputs, true)
}

/// The problems of [`lower_with_generated`], the same ones, without building the schedule:
/// the checks against the robot, for editors.
pub fn lower_problems(piece: &Piece, typed: &Typed, inputs: Inputs<'_>) -> Vec<LowerError> {
    lower_inner(piece, typed, inputs, false).1
}

/// The lowering, building the schedule when `schedule` is set.
fn lower_inner(
    piece: &Piece,
    typed: &Typed,
    inputs: Inputs<'_>,
    schedule: bool,
) -> (Option<Schedule>, Vec<LowerError>, BTreeMap<String, Vec<u8>>) {
    let mut lowerer = Lowerer {
        schedule,
        piece,
        typed,
        robot: Robot::new(inputs.robot),
        files: inputs.files,
        lets: HashMap::new(),
        frames: HashMap::new(),
        contacts: BTreeMap::new(),
        tasks: HashMap::new(),
        limits: HashMap::new(),
        stacks: HashMap::new(),
        frame_table: BTreeMap::new(),
        joint_table: BTreeMap::new(),
        problems: Vec::new(),
        ref_chain: Vec::new(),
        generated: BTreeMap::new(),
        reported: HashSet::new(),
    };
    let start = lowerer.start_posture();
    lowerer.collect();
    let plan = lowerer.timeline();
    let mut problems = lowerer.dedup();
    problems.sort_by_key(|problem| (problem.span(), problem.to_string()));
    let has_errors = problems.iter().any(|problem| {
        !matches!(
            miette::Diagnostic::severity(problem),
            Some(miette::Severity::Warning)
        )
    });
    let schedule = match plan {
        Some(plan) if schedule && !has_errors => {
            let base = inputs.robot.model.base();
            Some(Schedule {
                schema_version: SCHEMA_VERSION,
                robot: ScheduleRobot {
                    urdf: inputs.robot.schedule_path.to_string(),
                    sha256: sot_schedule::robot::content_hash(inputs.robot.urdf_text.as_bytes()),
                    base,
                    start,
                },
                control_period: inputs.control_period,
                horizon: plan.horizon,
                frames: lowerer
                    .frame_table
                    .iter()
                    .map(|(index, name)| FrameRef {
                        name: name.clone(),
                        index: *index,
                    })
                    .collect(),
                derived_frames: lowerer.derived_frames(),
                joints: lowerer
                    .joint_table
                    .iter()
                    .map(|(index, name)| JointRef {
                        name: name.clone(),
                        index: *index,
                    })
                    .collect(),
                phases: plan.phases,
                transitions: plan.transitions,
                footprints: plan.footprints,
            })
        }
        _ => None,
    };
    (schedule, problems, std::mem::take(&mut lowerer.generated))
}

/// The lowered timeline.
pub(crate) struct Lowered {
    /// The end of the piece.
    pub horizon: f64,
    /// The phases.
    pub phases: Vec<sot_schedule::Phase>,
    /// The transitions, sorted by start.
    pub transitions: Vec<sot_schedule::Transition>,
    /// The footprints of the walks, sorted by time.
    pub footprints: Vec<sot_schedule::Footprint>,
}

impl<'p> Lowerer<'p, '_> {
    /// Reports a problem once per place and message (a `let` evaluated twice reports once).
    pub(crate) fn report(&mut self, problem: LowerError) {
        self.problems.push(problem);
    }

    fn dedup(&mut self) -> Vec<LowerError> {
        let mut kept = Vec::new();
        for problem in std::mem::take(&mut self.problems) {
            let span = problem.span();
            if self
                .reported
                .insert((span.start, span.end, problem.to_string()))
            {
                kept.push(problem);
            }
        }
        kept
    }

    /// Resolves a link or frame name and reports an unknown one.
    pub(crate) fn resolve_frame(&mut self, name: &str, span: Span) -> Option<FrameId> {
        match self.robot.frame(name) {
            Ok(id) => Some(id),
            Err(unknown) => {
                self.report(LowerError::UnknownFrame {
                    name: name.to_string(),
                    span,
                    help: unknown.help,
                    urdf: unknown.urdf,
                });
                None
            }
        }
    }

    /// Resolves a joint name and reports an unknown one.
    pub(crate) fn resolve_joint(&mut self, name: &str, span: Span) -> Option<JointId> {
        match self.robot.joint(name) {
            Ok(id) => Some(id),
            Err(unknown) => {
                self.report(LowerError::UnknownJoint {
                    name: name.to_string(),
                    span,
                    help: unknown.help,
                    urdf: unknown.urdf,
                });
                None
            }
        }
    }

    /// The schedule's reference to a frame, listed in the frame table (a derived frame's
    /// parent is listed there, and the frame itself in the derived frames).
    pub(crate) fn frame_ref(&mut self, id: FrameId) -> FrameRef {
        if let Some((name, parent, _)) = self.robot.derived_frame(id).cloned() {
            self.frame_ref(parent);
            return FrameRef {
                name,
                index: id.0 as u32,
            };
        }
        let name = self.robot.input.model.frame(id).name.clone();
        self.frame_table.insert(id.0 as u32, name.clone());
        FrameRef {
            name,
            index: id.0 as u32,
        }
    }

    /// The derived frames of the schedule, in index order.
    pub(crate) fn derived_frames(&self) -> Vec<sot_schedule::DerivedFrame> {
        let first = self.robot.input.model.frames().len();
        self.robot
            .derived
            .iter()
            .enumerate()
            .map(|(k, (name, parent, offset))| {
                let r = sot_model::spatial::log3(&offset.rotation);
                let p = offset.translation;
                sot_schedule::DerivedFrame {
                    name: name.clone(),
                    index: (first + k) as u32,
                    parent: FrameRef {
                        name: self.robot.input.model.frame(*parent).name.clone(),
                        index: parent.0 as u32,
                    },
                    offset: sot_schedule::RigidOffset {
                        translation: [p.x, p.y, p.z],
                        rotation: [r.x, r.y, r.z],
                    },
                }
            })
            .collect()
    }

    /// The schedule's reference to a joint, listed in the joint table.
    pub(crate) fn joint_ref(&mut self, id: JointId) -> JointRef {
        let name = self.robot.input.model.joint(id).name.clone();
        self.joint_table.insert(id.0 as u32, name.clone());
        JointRef {
            name,
            index: id.0 as u32,
        }
    }

    /// Collects the declarations and lowers contacts, task features and limits.
    fn collect(&mut self) {
        let piece = self.piece;
        for item in &piece.items {
            match &item.kind {
                ItemKind::Let(binding) => {
                    self.lets.insert(binding.name.name.clone(), &binding.value);
                }
                ItemKind::Frame(binding) => {
                    self.frames
                        .insert(binding.name.name.clone(), &binding.value);
                }
                ItemKind::Stack(stack) => {
                    self.stacks.insert(stack.name.name.clone(), stack);
                }
                _ => {}
            }
        }
        for (order, item) in piece.items.iter().enumerate() {
            let before = self.problems.len();
            let (lowered, name) = match &item.kind {
                ItemKind::Contact(binding) => {
                    self.contact(binding, order);
                    (
                        self.contacts.contains_key(&binding.name.name),
                        &binding.name,
                    )
                }
                ItemKind::Task(binding) => {
                    self.task(binding, order);
                    let lowered = self.tasks[&binding.name.name].feature.is_some();
                    (lowered, &binding.name)
                }
                ItemKind::Limit(limit) => {
                    self.limit(limit as &LimitItem, order);
                    (self.limits.contains_key(&limit.name.name), &limit.name)
                }
                _ => continue,
            };
            // Nothing is dropped silently: an item that could not be lowered is reported.
            if !lowered && self.problems.len() == before {
                self.report(LowerError::Unsupported {
                    what: format!("{} `{}`", item.keyword(), name.name),
                    span: name.span,
                    help: "see `docs/language.md`, section 10, for what compiles".to_string(),
                });
            }
        }
        // The nominal stance: the soles of the contacts made at time zero on the ground.
        let first: Vec<(FrameId, bool)> = self.contacts_at_start();
        let soles: Vec<FrameId> = first.iter().map(|(frame, _)| *frame).collect();
        let flat: Vec<FrameId> = first
            .iter()
            .filter(|(_, plane)| *plane)
            .map(|(frame, _)| *frame)
            .collect();
        self.robot.stand_on(&soles, &flat);
    }
}
