//! The registry of every diagnostic code of sot, with its long explanation.
//!
//! Every phase (syntax, checks, and the checks against the robot added later) takes its codes
//! from this one list. A code is never reused; `sotc explain CODE` prints the explanation,
//! which lives in `codes/CODE.md`. The URDF loader (in the runtime, which does not depend on
//! this crate) names its codes `urdf::*`; they are listed here under those names, with their
//! explanations in `codes/urdf_NAME.md`.

/// Whether a code is an error or a warning.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    /// The piece cannot be compiled.
    Error,
    /// The piece compiles, but probably does not do what its author means.
    Warning,
}

impl Severity {
    /// The severity as a word.
    pub fn word(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
        }
    }
}

/// One diagnostic code.
#[derive(Clone, Copy, Debug)]
pub struct Code {
    /// The code, e.g. `E0102`.
    pub code: &'static str,
    /// Whether it is an error or a warning.
    pub severity: Severity,
    /// A few words naming the problem.
    pub summary: &'static str,
    /// The long explanation, in Markdown, with an example and its fix.
    pub explanation: &'static str,
}

/// Every code, in order.
pub const CODES: &[Code] = &[
    Code {
        code: "E0001",
        severity: Severity::Error,
        summary: "syntax error",
        explanation: include_str!("codes/E0001.md"),
    },
    Code {
        code: "E0002",
        severity: Severity::Error,
        summary: "unterminated string",
        explanation: include_str!("codes/E0002.md"),
    },
    Code {
        code: "E0003",
        severity: Severity::Error,
        summary: "unknown unit",
        explanation: include_str!("codes/E0003.md"),
    },
    Code {
        code: "E0004",
        severity: Severity::Error,
        summary: "number too large",
        explanation: include_str!("codes/E0004.md"),
    },
    Code {
        code: "E0101",
        severity: Severity::Error,
        summary: "duplicate name",
        explanation: include_str!("codes/E0101.md"),
    },
    Code {
        code: "E0102",
        severity: Severity::Error,
        summary: "undefined name",
        explanation: include_str!("codes/E0102.md"),
    },
    Code {
        code: "E0103",
        severity: Severity::Error,
        summary: "unknown function",
        explanation: include_str!("codes/E0103.md"),
    },
    Code {
        code: "E0104",
        severity: Severity::Error,
        summary: "wrong kind of name",
        explanation: include_str!("codes/E0104.md"),
    },
    Code {
        code: "E0105",
        severity: Severity::Error,
        summary: "unknown property",
        explanation: include_str!("codes/E0105.md"),
    },
    Code {
        code: "E0106",
        severity: Severity::Error,
        summary: "missing property",
        explanation: include_str!("codes/E0106.md"),
    },
    Code {
        code: "E0107",
        severity: Severity::Error,
        summary: "duplicate property",
        explanation: include_str!("codes/E0107.md"),
    },
    Code {
        code: "E0108",
        severity: Severity::Error,
        summary: "wrong arguments",
        explanation: include_str!("codes/E0108.md"),
    },
    Code {
        code: "E0109",
        severity: Severity::Error,
        summary: "cyclic definition",
        explanation: include_str!("codes/E0109.md"),
    },
    Code {
        code: "E0110",
        severity: Severity::Error,
        summary: "unknown module",
        explanation: include_str!("codes/E0110.md"),
    },
    Code {
        code: "E0201",
        severity: Severity::Error,
        summary: "mismatched dimensions",
        explanation: include_str!("codes/E0201.md"),
    },
    Code {
        code: "E0202",
        severity: Severity::Error,
        summary: "wrong dimension",
        explanation: include_str!("codes/E0202.md"),
    },
    Code {
        code: "E0203",
        severity: Severity::Error,
        summary: "wrong type",
        explanation: include_str!("codes/E0203.md"),
    },
    Code {
        code: "E0204",
        severity: Severity::Error,
        summary: "unknown axes",
        explanation: include_str!("codes/E0204.md"),
    },
    Code {
        code: "E0205",
        severity: Severity::Error,
        summary: "unknown option",
        explanation: include_str!("codes/E0205.md"),
    },
    Code {
        code: "E0206",
        severity: Severity::Error,
        summary: "reference does not fit the task",
        explanation: include_str!("codes/E0206.md"),
    },
    Code {
        code: "E0207",
        severity: Severity::Error,
        summary: "not a constant",
        explanation: include_str!("codes/E0207.md"),
    },
    Code {
        code: "E0301",
        severity: Severity::Error,
        summary: "lower bound above upper bound",
        explanation: include_str!("codes/E0301.md"),
    },
    Code {
        code: "E0302",
        severity: Severity::Error,
        summary: "non-positive gain",
        explanation: include_str!("codes/E0302.md"),
    },
    Code {
        code: "E0303",
        severity: Severity::Error,
        summary: "non-positive parameter",
        explanation: include_str!("codes/E0303.md"),
    },
    Code {
        code: "E0304",
        severity: Severity::Error,
        summary: "mixed comparisons",
        explanation: include_str!("codes/E0304.md"),
    },
    Code {
        code: "E0305",
        severity: Severity::Error,
        summary: "too few contact points",
        explanation: include_str!("codes/E0305.md"),
    },
    Code {
        code: "E0401",
        severity: Severity::Error,
        summary: "timeline out of order",
        explanation: include_str!("codes/E0401.md"),
    },
    Code {
        code: "E0402",
        severity: Severity::Error,
        summary: "empty interval",
        explanation: include_str!("codes/E0402.md"),
    },
    Code {
        code: "E0403",
        severity: Severity::Error,
        summary: "overlapping transitions",
        explanation: include_str!("codes/E0403.md"),
    },
    Code {
        code: "E0404",
        severity: Severity::Error,
        summary: "spline keys out of order",
        explanation: include_str!("codes/E0404.md"),
    },
    Code {
        code: "E0405",
        severity: Severity::Error,
        summary: "entry after the end",
        explanation: include_str!("codes/E0405.md"),
    },
    Code {
        code: "E0406",
        severity: Severity::Error,
        summary: "second timeline",
        explanation: include_str!("codes/E0406.md"),
    },
    Code {
        code: "E0407",
        severity: Severity::Error,
        summary: "duplicate stack entry",
        explanation: include_str!("codes/E0407.md"),
    },
    Code {
        code: "E0420",
        severity: Severity::Error,
        summary: "flight without a time window",
        explanation: include_str!("codes/E0420.md"),
    },
    Code {
        code: "E0421",
        severity: Severity::Error,
        summary: "piece of zero length",
        explanation: include_str!("codes/E0421.md"),
    },
    Code {
        code: "E0501",
        severity: Severity::Error,
        summary: "unknown link or frame of the URDF",
        explanation: include_str!("codes/E0501.md"),
    },
    Code {
        code: "E0502",
        severity: Severity::Error,
        summary: "unknown joint of the URDF",
        explanation: include_str!("codes/E0502.md"),
    },
    Code {
        code: "E0503",
        severity: Severity::Error,
        summary: "posture reference outside the URDF range",
        explanation: include_str!("codes/E0503.md"),
    },
    Code {
        code: "E0504",
        severity: Severity::Error,
        summary: "joint bound outside the URDF limit",
        explanation: include_str!("codes/E0504.md"),
    },
    Code {
        code: "E0505",
        severity: Severity::Error,
        summary: "URDF limit missing for `within urdf`",
        explanation: include_str!("codes/E0505.md"),
    },
    Code {
        code: "E0506",
        severity: Severity::Error,
        summary: "unusable trajectory file",
        explanation: include_str!("codes/E0506.md"),
    },
    Code {
        code: "E0507",
        severity: Severity::Error,
        summary: "trajectory shorter than its use",
        explanation: include_str!("codes/E0507.md"),
    },
    Code {
        code: "E0508",
        severity: Severity::Error,
        summary: "reference with the wrong number of components",
        explanation: include_str!("codes/E0508.md"),
    },
    Code {
        code: "E0509",
        severity: Severity::Error,
        summary: "task or limit not in the stack",
        explanation: include_str!("codes/E0509.md"),
    },
    Code {
        code: "E0510",
        severity: Severity::Error,
        summary: "contact in the wrong state",
        explanation: include_str!("codes/E0510.md"),
    },
    Code {
        code: "E0511",
        severity: Severity::Error,
        summary: "contact on a body that does not move",
        explanation: include_str!("codes/E0511.md"),
    },
    Code {
        code: "E0512",
        severity: Severity::Error,
        summary: "not supported by the schedule yet",
        explanation: include_str!("codes/E0512.md"),
    },
    Code {
        code: "E0513",
        severity: Severity::Error,
        summary: "timeline without end",
        explanation: include_str!("codes/E0513.md"),
    },
    Code {
        code: "E0514",
        severity: Severity::Error,
        summary: "joint listed twice",
        explanation: include_str!("codes/E0514.md"),
    },
    Code {
        code: "E0520",
        severity: Severity::Error,
        summary: "contact during a declared flight",
        explanation: include_str!("codes/E0520.md"),
    },
    Code {
        code: "E0521",
        severity: Severity::Error,
        summary: "flight of a fixed-base robot",
        explanation: include_str!("codes/E0521.md"),
    },
    Code {
        code: "E0601",
        severity: Severity::Error,
        summary: "SRDF cannot be read",
        explanation: include_str!("codes/E0601.md"),
    },
    Code {
        code: "E0602",
        severity: Severity::Error,
        summary: "malformed SRDF",
        explanation: include_str!("codes/E0602.md"),
    },
    Code {
        code: "E0603",
        severity: Severity::Error,
        summary: "unknown SRDF state",
        explanation: include_str!("codes/E0603.md"),
    },
    Code {
        code: "E0604",
        severity: Severity::Error,
        summary: "unknown joint in the start state",
        explanation: include_str!("codes/E0604.md"),
    },
    Code {
        code: "E0605",
        severity: Severity::Error,
        summary: "start state outside the URDF limits",
        explanation: include_str!("codes/E0605.md"),
    },
    Code {
        code: "E0606",
        severity: Severity::Error,
        summary: "`start` without `srdf`",
        explanation: include_str!("codes/E0606.md"),
    },
    Code {
        code: "E0607",
        severity: Severity::Error,
        summary: "start posture outside the URDF limits",
        explanation: include_str!("codes/E0607.md"),
    },
    Code {
        code: "E0608",
        severity: Severity::Error,
        summary: "start posture gives a joint twice",
        explanation: include_str!("codes/E0608.md"),
    },
    Code {
        code: "W0001",
        severity: Severity::Warning,
        summary: "unused declaration",
        explanation: include_str!("codes/W0001.md"),
    },
    Code {
        code: "W0002",
        severity: Severity::Warning,
        summary: "instantaneous transition",
        explanation: include_str!("codes/W0002.md"),
    },
    Code {
        code: "W0501",
        severity: Severity::Warning,
        summary: "no contact on a free-flyer robot",
        explanation: include_str!("codes/W0501.md"),
    },
    Code {
        code: "W0502",
        severity: Severity::Warning,
        summary: "level without freedom",
        explanation: include_str!("codes/W0502.md"),
    },
    Code {
        code: "urdf::accepted",
        severity: Severity::Warning,
        summary: "defect accepted in lenient mode",
        explanation: include_str!("codes/urdf_accepted.md"),
    },
    Code {
        code: "urdf::bad_dynamics",
        severity: Severity::Error,
        summary: "negative or non-finite joint damping or friction",
        explanation: include_str!("codes/urdf_bad_dynamics.md"),
    },
    Code {
        code: "urdf::cycle",
        severity: Severity::Error,
        summary: "joints form a cycle",
        explanation: include_str!("codes/urdf_cycle.md"),
    },
    Code {
        code: "urdf::duplicate_name",
        severity: Severity::Error,
        summary: "name defined twice",
        explanation: include_str!("codes/urdf_duplicate_name.md"),
    },
    Code {
        code: "urdf::empty",
        severity: Severity::Error,
        summary: "URDF without links",
        explanation: include_str!("codes/urdf_empty.md"),
    },
    Code {
        code: "urdf::invalid",
        severity: Severity::Error,
        summary: "invalid URDF",
        explanation: include_str!("codes/urdf_invalid.md"),
    },
    Code {
        code: "urdf::invalid_inertia",
        severity: Severity::Error,
        summary: "physically impossible inertia",
        explanation: include_str!("codes/urdf_invalid_inertia.md"),
    },
    Code {
        code: "urdf::inverted_limit",
        severity: Severity::Error,
        summary: "lower limit above the upper limit",
        explanation: include_str!("codes/urdf_inverted_limit.md"),
    },
    Code {
        code: "urdf::io",
        severity: Severity::Error,
        summary: "URDF file unreadable",
        explanation: include_str!("codes/urdf_io.md"),
    },
    Code {
        code: "urdf::massless_link",
        severity: Severity::Warning,
        summary: "massless moving link",
        explanation: include_str!("codes/urdf_massless_link.md"),
    },
    Code {
        code: "urdf::massless_subtree",
        severity: Severity::Error,
        summary: "joint moves a massless subtree",
        explanation: include_str!("codes/urdf_massless_subtree.md"),
    },
    Code {
        code: "urdf::mimic",
        severity: Severity::Warning,
        summary: "mimic joint loaded as independent",
        explanation: include_str!("codes/urdf_mimic.md"),
    },
    Code {
        code: "urdf::missing_limit",
        severity: Severity::Warning,
        summary: "joint without limits",
        explanation: include_str!("codes/urdf_missing_limit.md"),
    },
    Code {
        code: "urdf::missing_link",
        severity: Severity::Error,
        summary: "joint names a missing link",
        explanation: include_str!("codes/urdf_missing_link.md"),
    },
    Code {
        code: "urdf::negative_mass",
        severity: Severity::Error,
        summary: "negative mass",
        explanation: include_str!("codes/urdf_negative_mass.md"),
    },
    Code {
        code: "urdf::not_finite",
        severity: Severity::Error,
        summary: "non-finite number",
        explanation: include_str!("codes/urdf_not_finite.md"),
    },
    Code {
        code: "urdf::several_parents",
        severity: Severity::Error,
        summary: "link with two parent joints",
        explanation: include_str!("codes/urdf_several_parents.md"),
    },
    Code {
        code: "urdf::several_roots",
        severity: Severity::Error,
        summary: "several root links",
        explanation: include_str!("codes/urdf_several_roots.md"),
    },
    Code {
        code: "urdf::too_deep",
        severity: Severity::Error,
        summary: "elements nested too deep",
        explanation: include_str!("codes/urdf_too_deep.md"),
    },
    Code {
        code: "urdf::unsupported_joint",
        severity: Severity::Error,
        summary: "unsupported joint type",
        explanation: include_str!("codes/urdf_unsupported_joint.md"),
    },
    Code {
        code: "urdf::xml",
        severity: Severity::Error,
        summary: "malformed XML",
        explanation: include_str!("codes/urdf_xml.md"),
    },
    Code {
        code: "urdf::zero_axis",
        severity: Severity::Error,
        summary: "zero joint axis",
        explanation: include_str!("codes/urdf_zero_axis.md"),
    },
    Code {
        code: "urdf::zero_range",
        severity: Severity::Warning,
        summary: "joint with a zero range",
        explanation: include_str!("codes/urdf_zero_range.md"),
    },
];

/// The code with this name, e.g. `lookup("E0102")` or `lookup("urdf::cycle")`; case does not
/// matter.
pub fn lookup(code: &str) -> Option<&'static Code> {
    CODES
        .iter()
        .find(|candidate| candidate.code.eq_ignore_ascii_case(code))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_unique_and_sorted_within_their_severity() {
        for pair in CODES.windows(2) {
            assert!(
                pair[0].code != pair[1].code,
                "duplicate code {}",
                pair[0].code
            );
            if pair[0].code[..1] == pair[1].code[..1] {
                assert!(
                    pair[0].code < pair[1].code,
                    "{} before {}",
                    pair[0].code,
                    pair[1].code
                );
            }
        }
    }

    #[test]
    fn severity_follows_the_prefix() {
        // The URDF loader's codes (`urdf::*`) keep the loader's names and severities.
        for code in CODES.iter().filter(|code| !code.code.starts_with("urdf::")) {
            let expected = if code.code.starts_with('W') {
                Severity::Warning
            } else {
                Severity::Error
            };
            assert_eq!(code.severity, expected, "{}", code.code);
        }
    }
}
