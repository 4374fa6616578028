//! Errors and warnings of loading a robot model from URDF. Each names the element and, where the
//! XML gives it, the file and line.

use std::fmt;

/// Where in a URDF something was found: the file (when loaded from a file) and the line.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Place {
    /// The URDF file, when the model was loaded from a file.
    pub file: Option<String>,
    /// The 1-based line of the element.
    pub line: Option<u32>,
}

impl Place {
    /// A place known by its line only.
    pub fn line(line: Option<u32>) -> Self {
        Self { file: None, line }
    }
}

impl fmt::Display for Place {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.file, self.line) {
            (Some(file), Some(line)) => write!(f, " at {file}:{line}"),
            (Some(file), None) => write!(f, " in {file}"),
            (None, Some(line)) => write!(f, " at line {line}"),
            (None, None) => Ok(()),
        }
    }
}

/// An error that stops a URDF from loading.
#[derive(Clone, Debug, PartialEq, thiserror::Error, miette::Diagnostic)]
pub enum ModelError {
    /// The file could not be read.
    #[error("cannot read `{path}`: {message}")]
    #[diagnostic(code(urdf::io), help("check that the file exists and is readable"))]
    Io {
        /// The path as given.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// The text is not well-formed XML.
    #[error("the URDF is not well-formed XML{at}: {message}")]
    #[diagnostic(code(urdf::xml), help("fix the XML syntax at the given line"))]
    Xml {
        /// Where the parser stopped.
        at: Place,
        /// The XML parser's message.
        message: String,
    },
    /// The XML is not a URDF that urdf-rs can read (a required element or attribute is missing).
    #[error("the URDF is invalid{at}: {message}")]
    #[diagnostic(
        code(urdf::invalid),
        help("compare with the URDF specification: every joint needs `parent`, `child` and, for revolute and prismatic joints, `<limit velocity effort>`")
    )]
    Invalid {
        /// The file, when known.
        at: Place,
        /// The reader's message.
        message: String,
    },
    /// Two links or two joints have the same name.
    #[error("{element} `{name}` is defined twice{at}")]
    #[diagnostic(code(urdf::duplicate_name), help("rename one of them"))]
    DuplicateName {
        /// `link` or `joint`.
        element: &'static str,
        /// The repeated name.
        name: String,
        /// The second definition.
        at: Place,
    },
    /// A joint names a link that does not exist.
    #[error("joint `{joint}` names {role} link `{link}`, which does not exist{at}")]
    #[diagnostic(
        code(urdf::missing_link),
        help("define a `<link name=\"{link}\">` or fix the name")
    )]
    MissingLink {
        /// The joint.
        joint: String,
        /// `parent` or `child`.
        role: &'static str,
        /// The missing link name.
        link: String,
        /// The joint element.
        at: Place,
    },
    /// A link is the child of two joints.
    #[error("link `{link}` is the child of both `{first}` and `{second}`{at}")]
    #[diagnostic(
        code(urdf::several_parents),
        help("a URDF is a tree: give each link one parent joint")
    )]
    SeveralParents {
        /// The link.
        link: String,
        /// The first parent joint.
        first: String,
        /// The second parent joint.
        second: String,
        /// The second joint element.
        at: Place,
    },
    /// More than one link has no parent.
    #[error("the URDF has several root links: {roots}{at}")]
    #[diagnostic(
        code(urdf::several_roots),
        help("connect the trees with joints so that one root link remains")
    )]
    SeveralRoots {
        /// The root links, in backticks, comma separated.
        roots: String,
        /// The file.
        at: Place,
    },
    /// The joints form a cycle.
    #[error("the joints form a cycle through link `{link}`{at}")]
    #[diagnostic(
        code(urdf::cycle),
        help("a URDF is a tree: remove one joint of the cycle")
    )]
    Cycle {
        /// A link on the cycle.
        link: String,
        /// The link element.
        at: Place,
    },
    /// The URDF has no link.
    #[error("the URDF has no link{at}")]
    #[diagnostic(code(urdf::empty), help("add at least one `<link>`"))]
    Empty {
        /// The file.
        at: Place,
    },
    /// A number is NaN or infinite.
    #[error("{element} `{name}` has a non-finite {what}{at}")]
    #[diagnostic(code(urdf::not_finite), help("write a finite number"))]
    NotFinite {
        /// `link` or `joint`.
        element: &'static str,
        /// The element name.
        name: String,
        /// Which value, e.g. `origin` or `mass`.
        what: &'static str,
        /// The element.
        at: Place,
    },
    /// A link has a negative mass.
    #[error("link `{link}` has negative mass {mass}{at}")]
    #[diagnostic(
        code(urdf::negative_mass),
        help("write a positive `<mass value>`, or 0 for a massless link")
    )]
    NegativeMass {
        /// The link.
        link: String,
        /// The mass read.
        mass: f64,
        /// The link element.
        at: Place,
    },
    /// A rotational inertia has a negative principal moment or breaks the triangle inequality.
    #[error("link `{link}` has a physically impossible inertia: {reason}{at}")]
    #[diagnostic(
        code(urdf::invalid_inertia),
        help("principal moments must be non-negative and each at most the sum of the other two; check the signs of `ixy`, `ixz`, `iyz`")
    )]
    InvalidInertia {
        /// The link.
        link: String,
        /// What is wrong, with the principal moments.
        reason: String,
        /// The link element.
        at: Place,
    },
    /// A joint moves a subtree that has no mass or inertia for its motion, so the mass matrix is
    /// singular.
    #[error(
        "joint `{joint}` moves a subtree with no {what}, which makes the mass matrix singular{at}"
    )]
    #[diagnostic(
        code(urdf::massless_subtree),
        help("give a link below `{joint}` an `<inertial>` with positive mass and inertia, or make the joint fixed")
    )]
    MasslessSubtree {
        /// The joint.
        joint: String,
        /// `mass` or `inertia about its axis`.
        what: &'static str,
        /// The joint element.
        at: Place,
    },
    /// A joint's `<limit lower>` is above its `upper`.
    #[error("joint `{joint}` has its lower limit {lower} above its upper limit {upper}{at}")]
    #[diagnostic(
        code(urdf::inverted_limit),
        help("swap `lower` and `upper` in the joint's `<limit>`")
    )]
    InvertedLimit {
        /// The joint.
        joint: String,
        /// The lower limit.
        lower: f64,
        /// The upper limit.
        upper: f64,
        /// The joint element.
        at: Place,
    },
    /// A joint's `<dynamics>` gives a negative or non-finite damping or friction.
    #[error("joint `{joint}` has `<dynamics damping=\"{damping}\" friction=\"{friction}\">`, which is not a passive joint{at}")]
    #[diagnostic(
        code(urdf::bad_dynamics),
        help("write a finite, non-negative `damping` and `friction`, or leave `<dynamics>` out")
    )]
    BadDynamics {
        /// The joint.
        joint: String,
        /// The damping written.
        damping: f64,
        /// The friction written.
        friction: f64,
        /// The joint element.
        at: Place,
    },
    /// The XML nests elements deeper than any robot description.
    #[error("the URDF nests elements more than {depth} levels deep{at}")]
    #[diagnostic(
        code(urdf::too_deep),
        help("a URDF is `<robot>` holding `<link>`s and `<joint>`s a few levels deep; check that the file is a robot description")
    )]
    TooDeep {
        /// The deepest nesting accepted.
        depth: usize,
        /// The first element beyond it.
        at: Place,
    },
    /// A revolute or prismatic joint has a zero axis.
    #[error("joint `{joint}` has a zero axis{at}")]
    #[diagnostic(code(urdf::zero_axis), help("write a non-zero `<axis xyz>`"))]
    ZeroAxis {
        /// The joint.
        joint: String,
        /// The joint element.
        at: Place,
    },
    /// A joint type that the dynamics does not support.
    #[error("joint `{joint}` has unsupported type `{kind}`{at}")]
    #[diagnostic(
        code(urdf::unsupported_joint),
        help("use revolute, continuous, prismatic, fixed or floating joints (build a planar joint from two prismatic and one revolute joint)")
    )]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// The URDF type.
        kind: String,
        /// The joint element.
        at: Place,
    },
}

impl ModelError {
    /// Sets the file of the error's place.
    pub fn in_file(mut self, file: &str) -> Self {
        match &mut self {
            ModelError::Io { .. } => {}
            ModelError::Xml { at, .. }
            | ModelError::Invalid { at, .. }
            | ModelError::DuplicateName { at, .. }
            | ModelError::MissingLink { at, .. }
            | ModelError::SeveralParents { at, .. }
            | ModelError::SeveralRoots { at, .. }
            | ModelError::Cycle { at, .. }
            | ModelError::Empty { at }
            | ModelError::NotFinite { at, .. }
            | ModelError::NegativeMass { at, .. }
            | ModelError::InvalidInertia { at, .. }
            | ModelError::MasslessSubtree { at, .. }
            | ModelError::ZeroAxis { at, .. }
            | ModelError::InvertedLimit { at, .. }
            | ModelError::TooDeep { at, .. }
            | ModelError::BadDynamics { at, .. }
            | ModelError::UnsupportedJoint { at, .. } => at.file = Some(file.to_string()),
        }
        self
    }
}

/// A problem that does not stop the model from loading.
#[derive(Clone, Debug, PartialEq, thiserror::Error, miette::Diagnostic)]
pub enum ModelWarning {
    /// A physically impossible inertia or a massless moving subtree, accepted because the model
    /// was loaded with [`Strictness::Lenient`](super::Strictness::Lenient).
    #[error("accepted in lenient mode: {0}")]
    #[diagnostic(
        code(urdf::accepted),
        severity(Warning),
        help("fix the URDF: the dynamics of this model may be wrong, and its mass matrix may be singular")
    )]
    Accepted(Box<ModelError>),
    /// A link's own inertia is impossible, but the dynamics never sees it alone: the link is
    /// fixed to the world (`body` is `None`), or welded by fixed joints into a body whose lumped
    /// inertia is a real one (`body` names the heaviest other link of that body).
    #[error(
        "link `{link}` has a physically impossible inertia of its own, but it is {}{at}",
        match body {
            Some(body) => format!("fixed to `{body}`, and their lumped inertia is a real one"),
            None => "fixed to the world, so it never enters the dynamics".to_string(),
        }
    )]
    #[diagnostic(
        code(urdf::lumped_inertia),
        severity(Warning),
        help("fix the link's `<inertia>` if it is a real body; a placeholder link can keep it")
    )]
    LumpedInertia {
        /// The link.
        link: String,
        /// The heaviest other link of the body it is welded into, or `None` for the world.
        body: Option<String>,
        /// The link element.
        at: Place,
    },
    /// A revolute or prismatic joint has no `<limit>`; its range is taken as unbounded.
    #[error(
        "joint `{joint}` has no `<limit>`, so its position, velocity and effort are unbounded{at}"
    )]
    #[diagnostic(
        code(urdf::missing_limit),
        severity(Warning),
        help("add `<limit lower upper velocity effort>`")
    )]
    MissingLimit {
        /// The joint.
        joint: String,
        /// The joint element.
        at: Place,
    },
    /// A joint's lower and upper limits are equal (CAD exporters write `lower="0" upper="0"`):
    /// the joint is taken to have no position limit, in the checks, the controller and the
    /// simulator alike, as the exporter meant.
    #[error(
        "joint `{joint}` has a zero range ({lower} to {upper}), taken as no position limit{at}"
    )]
    #[diagnostic(
        code(urdf::zero_range),
        severity(Warning),
        help("set `lower` below `upper` to limit the joint, or make the joint fixed")
    )]
    ZeroRange {
        /// The joint.
        joint: String,
        /// The lower limit.
        lower: f64,
        /// The upper limit.
        upper: f64,
        /// The joint element.
        at: Place,
    },
    /// A link moved by a joint has no mass (legitimate inside a chain, e.g. to build a spherical
    /// joint from three revolute joints).
    #[error("link `{link}` is massless{at}")]
    #[diagnostic(
        code(urdf::massless_link),
        severity(Warning),
        help("add an `<inertial>` if the link is a real body")
    )]
    MasslessLink {
        /// The link.
        link: String,
        /// The link element.
        at: Place,
    },
    /// A sensor sits on a link or joint the URDF does not have; it is left out.
    #[error(
        "sensor `{sensor}` sits on `{reference}`, which is not a link or joint of the robot{at}"
    )]
    #[diagnostic(
        code(urdf::sensor_frame),
        severity(Warning),
        help("name a link or a joint of the URDF in the sensor's `reference` (or `<parent>`)")
    )]
    SensorFrame {
        /// The sensor.
        sensor: String,
        /// The link or joint it names.
        reference: String,
        /// The sensor element.
        at: Place,
    },
    /// A mimic joint is loaded as an independent joint.
    #[error("joint `{joint}` mimics `{mimicked}`; it is loaded as an independent joint{at}")]
    #[diagnostic(
        code(urdf::mimic),
        severity(Warning),
        help("couple the two joints with an equality task if needed")
    )]
    MimicIndependent {
        /// The mimic joint.
        joint: String,
        /// The joint it follows.
        mimicked: String,
        /// The joint element.
        at: Place,
    },
}

impl ModelWarning {
    /// Sets the file of the warning's place.
    pub fn in_file(mut self, file: &str) -> Self {
        match &mut self {
            ModelWarning::Accepted(error) => **error = (**error).clone().in_file(file),
            ModelWarning::MissingLimit { at, .. }
            | ModelWarning::LumpedInertia { at, .. }
            | ModelWarning::ZeroRange { at, .. }
            | ModelWarning::MasslessLink { at, .. }
            | ModelWarning::SensorFrame { at, .. }
            | ModelWarning::MimicIndependent { at, .. } => at.file = Some(file.to_string()),
        }
        self
    }
}
