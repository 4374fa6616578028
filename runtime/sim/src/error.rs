//! Errors of building a simulator or reading its inputs.

/// A problem with the options, the model or the initial state of a simulator.
#[derive(Debug, Clone, PartialEq, thiserror::Error, miette::Diagnostic)]
pub enum SimError {
    /// An option has a value out of its range.
    #[error("simulator option `{option}` is {value}, expected {expected}")]
    #[diagnostic(code(sot::sim::bad_option), help("set `{option}` to {expected}"))]
    BadOption {
        /// The option's name.
        option: &'static str,
        /// Its value.
        value: f64,
        /// What is expected.
        expected: &'static str,
    },
    /// A frame named by an option is not in the model.
    #[error("the {role} frame `{name}` is not in the model")]
    #[diagnostic(
        code(sot::sim::unknown_frame),
        help("name a link or frame of the URDF{}", suggestion_text(.suggestion))
    )]
    UnknownFrame {
        /// What the frame was for (foot, force sensor, imu, push).
        role: &'static str,
        /// The name given.
        name: String,
        /// The closest name in the model.
        suggestion: Option<String>,
    },
    /// A joint named by an option is not an actuated joint of the model.
    #[error("`{name}` is not an actuated joint of the model")]
    #[diagnostic(
        code(sot::sim::unknown_joint),
        help("name a revolute, continuous or prismatic joint of the URDF{}", suggestion_text(.suggestion))
    )]
    UnknownJoint {
        /// The name given.
        name: String,
        /// The closest name in the model.
        suggestion: Option<String>,
    },
    /// A state vector has the wrong length.
    #[error("the initial `{vector}` has {got} entries, the model needs {expected}")]
    #[diagnostic(
        code(sot::sim::state_size),
        help("give `{vector}` exactly {expected} entries, in the model's order: base position, base quaternion (x, y, z, w), joints")
    )]
    StateSize {
        /// `q` or `v`.
        vector: &'static str,
        /// Its length.
        got: usize,
        /// The model's size.
        expected: usize,
    },
    /// The base quaternion of the initial state is not of unit norm.
    #[error("the base quaternion of the initial `q` has norm {norm}, expected 1")]
    #[diagnostic(
        code(sot::sim::quaternion_norm),
        help("normalise q[3..7] (x, y, z, w)")
    )]
    QuaternionNorm {
        /// The norm found.
        norm: f64,
    },
    /// A state entry is NaN or infinite.
    #[error("the initial `{vector}` has a non-finite entry at index {index}")]
    #[diagnostic(code(sot::sim::non_finite_state), help("give finite numbers"))]
    NonFiniteState {
        /// `q` or `v`.
        vector: &'static str,
        /// Index of the entry.
        index: usize,
    },
}

fn suggestion_text(suggestion: &Option<String>) -> String {
    match suggestion {
        Some(name) => format!(", such as `{name}`"),
        None => String::new(),
    }
}

/// The name in `candidates` closest to `name` by edit distance, when it is close enough to be a
/// plausible typo.
pub fn closest_name<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<String> {
    let best = candidates
        .into_iter()
        .map(|c| (edit_distance(name, c), c))
        .min_by_key(|&(d, _)| d)?;
    (best.0 <= name.len().max(3) / 3 + 1).then(|| best.1.to_string())
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut previous = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let substitution = previous + usize::from(ca != cb);
            previous = row[j + 1];
            row[j + 1] = substitution.min(row[j] + 1).min(previous + 1);
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggests_close_names_only() {
        let names = ["l_sole", "r_sole", "imu"];
        assert_eq!(closest_name("l_sol", names), Some("l_sole".into()));
        assert_eq!(closest_name("left_foot_frame", names), None);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }
}
