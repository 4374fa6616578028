//! The abstract syntax tree of a piece. Every node carries the byte span it was parsed from.
//!
//! The tree keeps parentheses ([`ExprKind::Paren`]) and number texts as written, so that the
//! formatter can print a piece back without changing its meaning.

use crate::span::{Ident, Span};
use crate::units::Unit;

/// A whole `.sot` file: its items in source order.
#[derive(Clone, Debug, PartialEq)]
pub struct Piece {
    /// The top-level items, in source order.
    pub items: Vec<Item>,
    /// The span of the whole file.
    pub span: Span,
}

/// A top-level item with its doc comment.
#[derive(Clone, Debug, PartialEq)]
pub struct Item {
    /// The lines of the `##` doc comment right above the item, without the `##` marker.
    pub docs: Vec<String>,
    /// What the item declares.
    pub kind: ItemKind,
    /// From the keyword to the end of the item (doc comment excluded).
    pub span: Span,
}

/// The kinds of top-level items.
#[derive(Clone, Debug, PartialEq)]
pub enum ItemKind {
    /// `use std::humanoid::{feet, balance}`.
    Use(UseItem),
    /// `robot rb = urdf "robot.urdf" { base: free_flyer }`.
    Robot(RobotItem),
    /// `let sway = 5 cm`.
    Let(Binding),
    /// `frame lsole = rb.link("l_ankle_roll_link") + translate(0 m, 0 m, -0.105 m)`.
    Frame(Binding),
    /// `contact left_foot = plane(lsole) { friction: 0.8 }`.
    Contact(Binding),
    /// `task com = com(axes: xy) { kp: 30 }`.
    Task(Binding),
    /// `limit joints = joint_position within urdf`.
    Limit(LimitItem),
    /// `stack main { level com  level posture }`.
    Stack(StackItem),
    /// `timeline { at 0 s: contact left_foot }`.
    Timeline(TimelineItem),
}

/// A `use` item.
#[derive(Clone, Debug, PartialEq)]
pub struct UseItem {
    /// The module path, e.g. `std`, `humanoid`.
    pub path: Vec<Ident>,
    /// The names imported with `::{a, b}`; `None` imports the module itself.
    pub names: Option<Vec<Ident>>,
    /// The `as` alias of the module.
    pub alias: Option<Ident>,
}

/// A `robot` item.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotItem {
    /// The robot's name in the piece.
    pub name: Ident,
    /// The URDF path, relative to the piece.
    pub urdf: StringLit,
    /// The `{ ... }` properties.
    pub properties: Vec<Property>,
}

/// A named declaration `KEYWORD name = value { properties }` (let, frame, contact, task).
#[derive(Clone, Debug, PartialEq)]
pub struct Binding {
    /// The declared name.
    pub name: Ident,
    /// The value after `=`.
    pub value: Expr,
    /// The `{ ... }` properties; empty when absent.
    pub properties: Vec<Property>,
    /// Whether a `{ ... }` block was written, even empty.
    pub has_block: bool,
}

/// A `key: value` property.
#[derive(Clone, Debug, PartialEq)]
pub struct Property {
    /// The key.
    pub key: Ident,
    /// The value.
    pub value: Expr,
    /// From the key to the end of the value.
    pub span: Span,
}

/// A `limit` item.
#[derive(Clone, Debug, PartialEq)]
pub struct LimitItem {
    /// The limit's name.
    pub name: Ident,
    /// The inequality it imposes.
    pub constraint: Constraint,
}

/// The inequality of a `limit`.
#[derive(Clone, Debug, PartialEq)]
pub enum Constraint {
    /// `feature within urdf`: the bounds written in the robot's URDF.
    WithinUrdf {
        /// The bounded feature.
        feature: Expr,
        /// The span of `urdf`.
        urdf_span: Span,
    },
    /// `feature within lo .. hi`.
    Within {
        /// The bounded feature.
        feature: Expr,
        /// The range, usually `lo .. hi`.
        range: Expr,
    },
    /// A chain of one or two comparisons, `lo <= feature <= hi` or `feature >= lo`.
    Compare {
        /// The first operand.
        first: Expr,
        /// Comparisons with their right operands.
        rest: Vec<(Comparison, Expr)>,
    },
}

/// A comparison operator of a limit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Comparison {
    /// `<=`.
    AtMost,
    /// `>=`.
    AtLeast,
}

/// A named priority stack.
#[derive(Clone, Debug, PartialEq)]
pub struct StackItem {
    /// The stack's name.
    pub name: Ident,
    /// The levels, highest priority first.
    pub levels: Vec<Level>,
}

/// One priority level of a stack.
#[derive(Clone, Debug, PartialEq)]
pub struct Level {
    /// The tasks and limits in the level.
    pub entries: Vec<LevelEntry>,
    /// The damping of the level's least-squares problem (`damping 0.05`), if given.
    pub damping: Option<Expr>,
    /// From `level` to the end of the last entry, or of the damping.
    pub span: Span,
}

/// A task or limit in a level, with its optional weight.
#[derive(Clone, Debug, PartialEq)]
pub struct LevelEntry {
    /// The task or limit.
    pub name: Ident,
    /// The weight within the level (default 1).
    pub weight: Option<Expr>,
    /// The span of the entry.
    pub span: Span,
}

/// The timeline of a piece.
#[derive(Clone, Debug, PartialEq)]
pub struct TimelineItem {
    /// The entries, which must be in time order.
    pub entries: Vec<Entry>,
}

/// When a timeline entry happens.
#[derive(Clone, Debug, PartialEq)]
pub enum When {
    /// `at t`.
    At(Expr),
    /// `from t0 to t1`.
    During(Expr, Expr),
}

/// A timeline entry: a time and the actions that happen then.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// When the actions happen.
    pub when: When,
    /// The actions, separated by `;` in the source.
    pub actions: Vec<Action>,
    /// The span of the entry.
    pub span: Span,
}

/// One action of the timeline.
#[derive(Clone, Debug, PartialEq)]
pub struct Action {
    /// What the action does.
    pub kind: ActionKind,
    /// The blend or release duration, `over d`.
    pub blend: Option<Expr>,
    /// The span of the action.
    pub span: Span,
}

/// The kinds of timeline actions.
#[derive(Clone, Debug, PartialEq)]
pub enum ActionKind {
    /// `contact a, b`: make contacts.
    MakeContact(Vec<Ident>),
    /// `release a, b`: break contacts.
    Release(Vec<Ident>),
    /// `insert task [position]`.
    Insert {
        /// The task or limit inserted.
        task: Ident,
        /// Where it goes; `None` appends a new lowest level.
        position: Option<Position>,
    },
    /// `remove task`.
    Remove(Ident),
    /// `move task position`.
    Move {
        /// The task or limit moved.
        task: Ident,
        /// Where it goes.
        position: Position,
    },
    /// `task follows reference`: a reference change.
    Follow {
        /// The task.
        task: Ident,
        /// Its new reference.
        reference: Expr,
    },
    /// `stack name`: switch to another stack.
    SwitchStack(Ident),
    /// `end`: the piece ends.
    End,
    /// `flight`: the robot is meant to have no contact during the entry's `from ... to` window.
    Flight,
    /// `walk { ... }`: footsteps planned by the walking pattern generator (`docs/walking.md`).
    Walk(Vec<Property>),
}

/// Where an inserted or moved task goes in the current stack.
#[derive(Clone, Debug, PartialEq)]
pub enum Position {
    /// A new level just above the level of the named task.
    Before(Ident),
    /// A new level just below the level of the named task.
    After(Ident),
    /// The level of the named task.
    With(Ident),
    /// The level with the given 1-based index.
    AtLevel(Expr),
}

/// A string literal.
#[derive(Clone, Debug, PartialEq)]
pub struct StringLit {
    /// The text with escapes resolved.
    pub value: String,
    /// The span including the quotes.
    pub span: Span,
}

/// An expression.
#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    /// What the expression is.
    pub kind: ExprKind,
    /// Where it is written.
    pub span: Span,
    /// Which expression of its piece it is: the key of what the checks find about it.
    pub id: ExprId,
}

/// The identity of an expression in its piece, numbered in the order of the text by
/// [`Piece::number_expressions`]; the checks key the type, the value and the meaning they find
/// for each expression by it, and the lowering reads them back.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ExprId(pub u32);

impl ExprId {
    /// The id of an expression not numbered yet (the parser numbers a piece when it is done).
    pub const UNSET: ExprId = ExprId(u32::MAX);
}

/// The kinds of expressions.
#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// A number with an optional unit, `5 cm`.
    Quantity {
        /// The number as written.
        text: String,
        /// Its value in the written unit.
        value: f64,
        /// The unit, if any.
        unit: Option<Unit>,
    },
    /// A string literal.
    String(String),
    /// A name, or a module path `humanoid::balance`.
    Path(Vec<Ident>),
    /// `initial`: the value of the task's feature when it starts.
    Initial,
    /// `base.field`.
    Field(Box<Expr>, Ident),
    /// `callee(arguments)`.
    Call(Box<Expr>, Vec<Argument>),
    /// `(a, b, c)`.
    Tuple(Vec<Expr>),
    /// `[a, b]`.
    List(Vec<Expr>),
    /// `(e)`.
    Paren(Box<Expr>),
    /// `-e`.
    Neg(Box<Expr>),
    /// `a + b`, `a * b`, ...
    Binary(Box<Expr>, BinaryOp, Box<Expr>),
    /// `lo .. hi`.
    Range(Box<Expr>, Box<Expr>),
    /// `23 cm x 13 cm`.
    Size(Vec<Expr>),
    /// `spline kind { t: value, ... }`.
    Spline {
        /// The interpolation kind, e.g. `cubic`.
        interpolation: Option<Ident>,
        /// The keyframes.
        keys: Vec<Keyframe>,
    },
}

/// A call argument, positional or named.
#[derive(Clone, Debug, PartialEq)]
pub struct Argument {
    /// The name of a named argument.
    pub name: Option<Ident>,
    /// The value.
    pub value: Expr,
}

/// A keyframe `time: value` of a spline.
#[derive(Clone, Debug, PartialEq)]
pub struct Keyframe {
    /// The time of the key, relative to the start of the reference.
    pub time: Expr,
    /// The value at that time.
    pub value: Expr,
}

/// Binary operators.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinaryOp {
    /// `+`.
    Add,
    /// `-`.
    Sub,
    /// `*`.
    Mul,
    /// `/`.
    Div,
}

impl BinaryOp {
    /// The operator as written.
    pub fn symbol(self) -> &'static str {
        match self {
            BinaryOp::Add => "+",
            BinaryOp::Sub => "-",
            BinaryOp::Mul => "*",
            BinaryOp::Div => "/",
        }
    }
}

impl Item {
    /// The name the item declares, if any.
    pub fn name(&self) -> Option<&Ident> {
        match &self.kind {
            ItemKind::Use(_) | ItemKind::Timeline(_) => None,
            ItemKind::Robot(robot) => Some(&robot.name),
            ItemKind::Let(binding)
            | ItemKind::Frame(binding)
            | ItemKind::Contact(binding)
            | ItemKind::Task(binding) => Some(&binding.name),
            ItemKind::Limit(limit) => Some(&limit.name),
            ItemKind::Stack(stack) => Some(&stack.name),
        }
    }

    /// The item's keyword, e.g. `task`.
    pub fn keyword(&self) -> &'static str {
        match &self.kind {
            ItemKind::Use(_) => "use",
            ItemKind::Robot(_) => "robot",
            ItemKind::Let(_) => "let",
            ItemKind::Frame(_) => "frame",
            ItemKind::Contact(_) => "contact",
            ItemKind::Task(_) => "task",
            ItemKind::Limit(_) => "limit",
            ItemKind::Stack(_) => "stack",
            ItemKind::Timeline(_) => "timeline",
        }
    }
}
