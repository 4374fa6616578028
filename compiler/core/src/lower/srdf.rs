//! The robot's SRDF, as robots publish it: its named joint states (`<group_state>`), read from
//! the raw XML with the line of each element, so that a piece's `start:` can name one and the
//! errors can point into the file.
//!
//! Only the parts the compiler uses are read: every `<group_state name="..." group="...">` with
//! its `<joint name="..." value="..."/>` children. Other elements (`<group>`,
//! `<disable_collisions>`, `<virtual_joint>`, ...) are valid SRDF and ignored.

/// The joint states of an SRDF, in file order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Srdf {
    /// The `<group_state>` elements.
    pub states: Vec<GroupState>,
}

/// One `<group_state>`: a named posture of some joints.
#[derive(Clone, Debug, PartialEq)]
pub struct GroupState {
    /// The state's name (`half_sitting`).
    pub name: String,
    /// The 1-based line of the element.
    pub line: u32,
    /// The joints it sets, in file order, each once.
    pub joints: Vec<StateJoint>,
}

/// One `<joint name="..." value="..."/>` of a state.
#[derive(Clone, Debug, PartialEq)]
pub struct StateJoint {
    /// The joint's name in the URDF.
    pub name: String,
    /// The 1-based line of the element.
    pub line: u32,
    /// The values of the `value` attribute (one for a revolute or prismatic joint), rad or m.
    pub values: Vec<f64>,
}

/// Why an SRDF cannot be read: the line, what is wrong and what to change.
#[derive(Clone, Debug, PartialEq)]
pub struct SrdfError {
    /// The 1-based line.
    pub line: u32,
    /// What is wrong.
    pub reason: String,
    /// What to change.
    pub help: String,
}

impl Srdf {
    /// Reads the joint states of SRDF text. Never panics.
    pub fn parse(text: &str) -> Result<Srdf, SrdfError> {
        let document = roxmltree::Document::parse(text).map_err(|error| SrdfError {
            line: error.pos().row,
            reason: format!("it is not well-formed XML: {error}"),
            help: "fix the XML syntax at this line".to_string(),
        })?;
        let line_of = |node: roxmltree::Node| document.text_pos_at(node.range().start).row;
        let root = document.root_element();
        if root.tag_name().name() != "robot" {
            return Err(SrdfError {
                line: line_of(root),
                reason: format!(
                    "the root element is `<{}>`, not `<robot>`",
                    root.tag_name().name()
                ),
                help: "an SRDF is a `<robot name=\"...\">` element holding `<group_state>`s"
                    .to_string(),
            });
        }
        let mut states: Vec<GroupState> = Vec::new();
        for node in root.children().filter(|n| n.has_tag_name("group_state")) {
            let line = line_of(node);
            let Some(name) = node.attribute("name") else {
                return Err(SrdfError {
                    line,
                    reason: "a `<group_state>` has no `name`".to_string(),
                    help:
                        "name the state, e.g. `<group_state name=\"half_sitting\" group=\"all\">`"
                            .to_string(),
                });
            };
            if let Some(first) = states.iter().find(|state| state.name == name) {
                return Err(SrdfError {
                    line,
                    reason: format!(
                        "the state `{name}` is defined twice (first at line {})",
                        first.line
                    ),
                    help: "rename or remove one of the two states".to_string(),
                });
            }
            let mut joints: Vec<StateJoint> = Vec::new();
            for joint in node.children().filter(|n| n.has_tag_name("joint")) {
                let joint = state_joint(joint, line_of(joint), name)?;
                if let Some(first) = joints.iter().find(|other| other.name == joint.name) {
                    return Err(SrdfError {
                        line: joint.line,
                        reason: format!(
                            "the state `{name}` sets joint `{}` twice (first at line {})",
                            joint.name, first.line
                        ),
                        help: "keep one `<joint>` element per joint in a state".to_string(),
                    });
                }
                joints.push(joint);
            }
            states.push(GroupState {
                name: name.to_string(),
                line,
                joints,
            });
        }
        Ok(Srdf { states })
    }

    /// The state named `name`.
    pub fn state(&self, name: &str) -> Option<&GroupState> {
        self.states.iter().find(|state| state.name == name)
    }
}

/// Reads one `<joint>` of the state `state`.
fn state_joint(node: roxmltree::Node, line: u32, state: &str) -> Result<StateJoint, SrdfError> {
    let Some(name) = node.attribute("name") else {
        return Err(SrdfError {
            line,
            reason: format!("a `<joint>` of the state `{state}` has no `name`"),
            help: "write the URDF joint's name, e.g. `<joint name=\"l_knee\" value=\"0.87\"/>`"
                .to_string(),
        });
    };
    let Some(text) = node.attribute("value") else {
        return Err(SrdfError {
            line,
            reason: format!("joint `{name}` of the state `{state}` has no `value`"),
            help: format!("give its position, e.g. `<joint name=\"{name}\" value=\"0.0\"/>`"),
        });
    };
    let mut values = Vec::new();
    for word in text.split_whitespace() {
        match word.parse::<f64>() {
            Ok(value) if value.is_finite() => values.push(value),
            _ => {
                return Err(SrdfError {
                    line,
                    reason: format!("the value `{word}` of joint `{name}` is not a number"),
                    help: "write the position in radians (or metres), e.g. `value=\"0.87\"`"
                        .to_string(),
                })
            }
        }
    }
    if values.is_empty() {
        return Err(SrdfError {
            line,
            reason: format!("joint `{name}` of the state `{state}` has an empty `value`"),
            help: format!("give its position, e.g. `<joint name=\"{name}\" value=\"0.0\"/>`"),
        });
    }
    Ok(StateJoint {
        name: name.to_string(),
        line,
        values,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const SRDF: &str = r#"<?xml version="1.0"?>
<robot name="arm3">
  <group name="arm"><joint name="shoulder"/></group>
  <group_state name="ready" group="arm">
    <joint name="shoulder" value="0.5"/>
    <joint name="elbow" value="-1.2"/>
  </group_state>
  <disable_collisions link1="a" link2="b" reason="Adjacent"/>
  <group_state name="zero" group="arm"/>
</robot>
"#;

    #[test]
    fn group_states_are_read_with_their_lines() {
        let srdf = Srdf::parse(SRDF).expect("a valid SRDF");
        assert_eq!(srdf.states.len(), 2);
        let ready = srdf.state("ready").expect("the state `ready`");
        assert_eq!(ready.line, 4);
        assert_eq!(ready.joints[1].name, "elbow");
        assert_eq!(ready.joints[1].line, 6);
        assert_eq!(ready.joints[1].values, vec![-1.2]);
        assert!(srdf.state("zero").expect("`zero`").joints.is_empty());
    }

    #[test]
    fn malformed_srdfs_name_the_line() {
        let cases = [
            ("<robot>\n<group_state name=\"a\">\n</robot>", 3),
            ("<srdf/>", 1),
            ("<robot>\n<group_state group=\"arm\"/>\n</robot>", 2),
            ("<robot>\n<group_state name=\"a\">\n<joint name=\"j\" value=\"x\"/>\n</group_state>\n</robot>", 3),
            ("<robot>\n<group_state name=\"a\">\n<joint name=\"j\"/>\n</group_state>\n</robot>", 3),
            ("<robot>\n<group_state name=\"a\">\n<joint value=\"1\"/>\n</group_state>\n</robot>", 3),
            ("<robot>\n<group_state name=\"a\">\n<joint name=\"j\" value=\"1\"/>\n<joint name=\"j\" value=\"2\"/>\n</group_state>\n</robot>", 4),
            ("<robot>\n<group_state name=\"a\"/>\n<group_state name=\"a\"/>\n</robot>", 3),
            ("<robot>\n<group_state name=\"a\">\n<joint name=\"j\" value=\" \"/>\n</group_state>\n</robot>", 3),
        ];
        for (text, line) in cases {
            let error = Srdf::parse(text).expect_err(text);
            assert_eq!(error.line, line, "{text}: {}", error.reason);
            assert!(!error.help.is_empty());
        }
    }
}
