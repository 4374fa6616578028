//! Where the URDF text defines its links and joints: the raw-XML index built once, with the
//! model, from the same parse the model is loaded from. The compiler's diagnostics point into
//! the URDF with it, and it tells an absent `<limit>` attribute from a zero one (urdf-rs fills
//! what is absent with zeros).

use std::collections::HashMap;

/// Which limits a URDF `<joint>` element really writes (absent is not zero).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WrittenLimits {
    /// `lower` and `upper` are written.
    pub position: bool,
    /// `velocity` is written.
    pub velocity: bool,
    /// `effort` is written.
    pub effort: bool,
}

/// Where the URDF defines its links and joints, from the raw XML.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct UrdfIndex {
    /// The 1-based line of each `<link>`.
    pub link_lines: HashMap<String, u32>,
    /// The 1-based line of each `<joint>` and the limits it writes.
    pub joints: HashMap<String, (u32, WrittenLimits)>,
    /// The byte range of the `name` value of each `<link>`.
    pub link_names: HashMap<String, (usize, usize)>,
    /// The byte range of the `name` value of each `<joint>`.
    pub joint_names: HashMap<String, (usize, usize)>,
}

impl UrdfIndex {
    /// The byte range of the `name` value of the element that defines `name`: a link, a joint,
    /// or the fixed joint `<name>_joint` that a frame of that name comes from.
    pub fn name_range(&self, name: &str) -> Option<(usize, usize)> {
        self.link_names
            .get(name)
            .or_else(|| self.joint_names.get(name))
            .or_else(|| self.joint_names.get(&format!("{name}_joint")))
            .copied()
    }

    /// The 1-based line of the element that defines `name`, as [`UrdfIndex::name_range`] finds
    /// it.
    pub fn line(&self, name: &str) -> Option<u32> {
        self.link_lines
            .get(name)
            .or_else(|| self.joints.get(name).map(|(line, _)| line))
            .or_else(|| {
                self.joints
                    .get(&format!("{name}_joint"))
                    .map(|(line, _)| line)
            })
            .copied()
    }

    /// Indexes the `<link>` and `<joint>` children of the document's `<robot>`.
    pub(crate) fn of(document: &roxmltree::Document) -> UrdfIndex {
        let mut index = UrdfIndex::default();
        for node in document
            .root_element()
            .children()
            .filter(|n| n.is_element())
        {
            let Some(name) = node.attribute("name") else {
                continue;
            };
            let line = document.text_pos_at(node.range().start).row;
            let range = node
                .attribute_node("name")
                .map(|attribute| attribute.range_value())
                .map_or((0, 0), |range| (range.start, range.end));
            match node.tag_name().name() {
                "link" => {
                    index.link_lines.insert(name.to_string(), line);
                    index.link_names.insert(name.to_string(), range);
                }
                "joint" => {
                    let mut written = WrittenLimits::default();
                    if let Some(limit) = node.children().find(|c| c.has_tag_name("limit")) {
                        written.position =
                            limit.has_attribute("lower") && limit.has_attribute("upper");
                        written.velocity = limit.has_attribute("velocity");
                        written.effort = limit.has_attribute("effort");
                    }
                    index.joints.insert(name.to_string(), (line, written));
                    index.joint_names.insert(name.to_string(), range);
                }
                _ => {}
            }
        }
        index
    }
}
