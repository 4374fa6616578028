//! The urdf-rs adapter: the only module that sees `urdf_rs` types. It reads the raw XML once with
//! roxmltree, for line numbers and for what urdf-rs cannot tell apart (an absent `<inertial>` or
//! `<limit>` is filled with zeros), and hands urdf-rs only what the dynamics reads: the `<link>`s
//! and `<joint>`s, without `<material>`s. `<gazebo>`, `<transmission>`, materials (a `<texture/>`
//! without a filename) and unknown elements never stop a load, as in Pinocchio. Each element is
//! converted with `TryFrom`.

use std::collections::HashMap;

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use crate::spatial::{Inertia, Se3};

use super::description::{
    Description, JointDescription, JointDescriptionKind, LimitDescription, LinkDescription,
    SensorDescription,
};
use super::error::{ModelError, Place};
use super::geometry::Shape;
use super::joint::Mimic;
use super::SensorKind;

/// Relative tolerance of the inertia checks (principal moments and triangle inequality).
const INERTIA_TOLERANCE: f64 = 1e-9;

/// The deepest element nesting accepted; a URDF needs six levels
/// (`robot/link/visual/geometry/mesh`), so deeper text is not a robot description.
pub(crate) const MAX_DEPTH: usize = 256;

/// What the raw XML says about one element.
#[derive(Clone, Copy, Debug, Default)]
struct RawElement {
    line: Option<u32>,
    has_inertial: bool,
    has_limit: bool,
}

/// Parses URDF text into a validated description.
pub(crate) fn parse(xml: &str) -> Result<Description, ModelError> {
    let doc = document(xml)?;
    let raw = raw_elements(&doc)?;
    let kept = dynamics_text(&doc);
    let robot = urdf_rs::read_from_string(&kept).map_err(|e| locate(&doc, e))?;
    let links = robot
        .links
        .iter()
        .map(|link| {
            let element = raw
                .get(&("link", link.name.clone()))
                .copied()
                .unwrap_or_default();
            LinkDescription::try_from((link, element))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let joints = robot
        .joints
        .iter()
        .map(|joint| {
            let element = raw
                .get(&("joint", joint.name.clone()))
                .copied()
                .unwrap_or_default();
            JointDescription::try_from((joint, element))
        })
        .collect::<Result<Vec<_>, _>>()?;
    // urdf-rs groups links before joints; restore document order within each kind by line.
    Ok(Description {
        name: robot.name,
        links: sorted_by_line(links, |l| l.at.line),
        joints: sorted_by_line(joints, |j| j.at.line),
        sensors: sensors(&doc),
        index: super::UrdfIndex::of(&doc),
    })
}

/// The force/torque sensors and IMUs of the document: `<gazebo reference="R"><sensor
/// type="force_torque|imu" name="N">` (Gazebo's), and `<sensor type="…" name="N"><parent
/// link|joint="R"/></sensor>` children of `<robot>` (iDynTree's). Other sensor types (cameras,
/// lidars) are not the dynamics' business.
fn sensors(doc: &roxmltree::Document) -> Vec<SensorDescription> {
    let kind = |node: roxmltree::Node| match node.attribute("type") {
        Some("force_torque") => Some(SensorKind::ForceTorque),
        Some("imu") | Some("accelerometer") => Some(SensorKind::Imu),
        _ => None,
    };
    let mut out = Vec::new();
    for node in doc.root_element().children().filter(|n| n.is_element()) {
        let found: Vec<(roxmltree::Node, String)> = match node.tag_name().name() {
            "gazebo" => match node.attribute("reference") {
                Some(reference) => node
                    .children()
                    .filter(|c| c.has_tag_name("sensor"))
                    .map(|c| (c, reference.to_string()))
                    .collect(),
                None => Vec::new(),
            },
            "sensor" => node
                .children()
                .find(|c| c.has_tag_name("parent"))
                .and_then(|p| p.attribute("link").or(p.attribute("joint")))
                .map(|reference| vec![(node, reference.to_string())])
                .unwrap_or_default(),
            _ => Vec::new(),
        };
        for (sensor, reference) in found {
            if let Some(kind) = kind(sensor) {
                out.push(SensorDescription {
                    name: sensor.attribute("name").unwrap_or(&reference).to_string(),
                    kind,
                    reference,
                    at: Place::line(Some(doc.text_pos_at(sensor.range().start).row)),
                });
            }
        }
    }
    out
}

/// The XML document, refused when it is not well-formed or nested deeper than [`MAX_DEPTH`]
/// (checked without recursion, so no nesting overflows the stack).
fn document(xml: &str) -> Result<roxmltree::Document<'_>, ModelError> {
    let doc = roxmltree::Document::parse(xml).map_err(|e| ModelError::Xml {
        at: Place::line(Some(e.pos().row)),
        message: e.to_string(),
    })?;
    let mut depth = vec![0usize; doc.descendants().count() + 1];
    for node in doc.descendants() {
        let d = node
            .parent()
            .map_or(0, |p| depth[p.id().get() as usize] + 1);
        depth[node.id().get() as usize] = d;
        if d > MAX_DEPTH {
            return Err(ModelError::TooDeep {
                depth: MAX_DEPTH,
                at: Place::line(Some(doc.text_pos_at(node.range().start).row)),
            });
        }
    }
    Ok(doc)
}

/// The text urdf-rs reads: `<robot>` with its `<link>` and `<joint>` children only, every
/// `<material>` left out, attributes as written.
fn dynamics_text(doc: &roxmltree::Document) -> String {
    let mut out = String::from("<robot");
    attributes(&mut out, doc.root_element());
    out.push('>');
    for node in doc.root_element().children() {
        if node.has_tag_name("link") || node.has_tag_name("joint") {
            element(&mut out, node);
        }
    }
    out.push_str("</robot>");
    out
}

/// Writes `node` and its element children, without `<material>`s; the depth is bounded by
/// [`MAX_DEPTH`].
fn element(out: &mut String, node: roxmltree::Node) {
    if node.has_tag_name("material") {
        return;
    }
    let tag = node.tag_name().name();
    out.push('<');
    out.push_str(tag);
    attributes(out, node);
    out.push('>');
    for child in node.children().filter(|c| c.is_element()) {
        element(out, child);
    }
    out.push_str("</");
    out.push_str(tag);
    out.push('>');
}

fn attributes(out: &mut String, node: roxmltree::Node) {
    for attribute in node.attributes() {
        out.push(' ');
        out.push_str(attribute.name());
        out.push_str("=\"");
        for c in attribute.value().chars() {
            match c {
                '&' => out.push_str("&amp;"),
                '<' => out.push_str("&lt;"),
                '"' => out.push_str("&quot;"),
                c => out.push(c),
            }
        }
        out.push('"');
    }
}

/// Turns a urdf-rs error into one that names the element and its line: each `<link>` and
/// `<joint>` is read alone until the one urdf-rs refuses is found.
fn locate(doc: &roxmltree::Document, error: urdf_rs::UrdfError) -> ModelError {
    for node in doc.root_element().children() {
        if !(node.has_tag_name("link") || node.has_tag_name("joint")) {
            continue;
        }
        let mut alone = String::from("<robot name=\"r\">");
        element(&mut alone, node);
        alone.push_str("</robot>");
        if let Err(e) = urdf_rs::read_from_string(&alone) {
            return ModelError::Invalid {
                at: Place::line(Some(doc.text_pos_at(node.range().start).row)),
                message: format!(
                    "`<{} name=\"{}\">`: {e}",
                    node.tag_name().name(),
                    node.attribute("name").unwrap_or_default()
                ),
            };
        }
    }
    ModelError::Invalid {
        at: Place::default(),
        message: error.to_string(),
    }
}

fn sorted_by_line<T>(mut items: Vec<T>, line: impl Fn(&T) -> Option<u32>) -> Vec<T> {
    items.sort_by_key(|item| line(item).unwrap_or(u32::MAX));
    items
}

/// Reads line numbers and presence flags of the `<link>` and `<joint>` children of `<robot>`.
fn raw_elements(
    doc: &roxmltree::Document,
) -> Result<HashMap<(&'static str, String), RawElement>, ModelError> {
    let mut map = HashMap::new();
    let robot = doc.root_element();
    for node in robot.children().filter(|n| n.is_element()) {
        let tag = match node.tag_name().name() {
            "link" => "link",
            "joint" => "joint",
            _ => continue,
        };
        let name = node.attribute("name").unwrap_or_default().to_string();
        let line = Some(doc.text_pos_at(node.range().start).row);
        let has = |child: &str| node.children().any(|c| c.has_tag_name(child));
        let element = RawElement {
            line,
            has_inertial: has("inertial"),
            has_limit: has("limit"),
        };
        if map.insert((tag, name.clone()), element).is_some() {
            return Err(ModelError::DuplicateName {
                element: tag,
                name,
                at: Place::line(line),
            });
        }
    }
    Ok(map)
}

fn pose(p: &urdf_rs::Pose) -> Option<Se3> {
    let finite = p.xyz.0.iter().chain(p.rpy.0.iter()).all(|x| x.is_finite());
    finite.then(|| Se3::from_xyz_rpy(p.xyz.0, p.rpy.0))
}

fn shape(g: &urdf_rs::Geometry) -> Shape {
    match g {
        urdf_rs::Geometry::Box { size } => Shape::Box {
            size: Vector3::from(size.0),
        },
        urdf_rs::Geometry::Cylinder { radius, length } => Shape::Cylinder {
            radius: *radius,
            length: *length,
        },
        urdf_rs::Geometry::Capsule { radius, length } => Shape::Capsule {
            radius: *radius,
            length: *length,
        },
        urdf_rs::Geometry::Sphere { radius } => Shape::Sphere { radius: *radius },
        urdf_rs::Geometry::Mesh { filename, scale } => Shape::Mesh {
            uri: filename.clone(),
            scale: scale.map_or(Vector3::repeat(1.0), |s| Vector3::from(s.0)),
        },
    }
}

impl TryFrom<(&urdf_rs::Link, RawElement)> for LinkDescription {
    type Error = ModelError;

    fn try_from((link, raw): (&urdf_rs::Link, RawElement)) -> Result<Self, ModelError> {
        let at = Place::line(raw.line);
        let not_finite = |what| ModelError::NotFinite {
            element: "link",
            name: link.name.clone(),
            what,
            at: at.clone(),
        };
        let mut inertia_error = None;
        let inertia = if raw.has_inertial {
            let inertial = &link.inertial;
            let X_LI = pose(&inertial.origin).ok_or_else(|| not_finite("inertial origin"))?;
            let mass = inertial.mass.value;
            if !mass.is_finite() {
                return Err(not_finite("mass"));
            }
            if mass < 0.0 {
                return Err(ModelError::NegativeMass {
                    link: link.name.clone(),
                    mass,
                    at,
                });
            }
            let i = &inertial.inertia;
            let I = Matrix3::new(
                i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
            );
            if I.iter().any(|x| !x.is_finite()) {
                return Err(not_finite("inertia"));
            }
            inertia_error = check_inertia(&link.name, mass, &I, &at).err();
            let R = X_LI.rotation;
            Some(Inertia::new(mass, X_LI.translation, R * I * R.transpose()))
        } else {
            None
        };
        let shapes = |items: Vec<(&urdf_rs::Pose, &urdf_rs::Geometry)>| {
            items
                .into_iter()
                .map(|(p, g)| {
                    Ok((
                        pose(p).ok_or_else(|| not_finite("geometry origin"))?,
                        shape(g),
                    ))
                })
                .collect::<Result<Vec<_>, ModelError>>()
        };
        let collisions = shapes(
            link.collision
                .iter()
                .map(|c| (&c.origin, &c.geometry))
                .collect(),
        )?;
        let visuals = shapes(
            link.visual
                .iter()
                .map(|v| (&v.origin, &v.geometry))
                .collect(),
        )?;
        Ok(LinkDescription {
            name: link.name.clone(),
            at,
            inertia,
            inertia_error,
            collisions,
            visuals,
        })
    }
}

/// The smallest inertia scale of the checks, per kilogram of the link (m²): a link whose
/// moments are all below `mass · INERTIA_FLOOR` is a point mass, and rounding noise in it
/// (iCub's head writes `ixz="2.40741e-35"` and zeros) is not an impossible inertia.
const INERTIA_FLOOR: f64 = 1e-6;

/// Checks that a rotational inertia is positive semi-definite and meets the triangle
/// inequality of its principal moments, to [`INERTIA_TOLERANCE`] of its largest moment (or of
/// `mass · INERTIA_FLOOR` for a point mass).
pub(super) fn check_inertia(
    link: &str,
    mass: f64,
    I: &Matrix3<f64>,
    at: &Place,
) -> Result<(), ModelError> {
    let eig = SymmetricEigen::new(*I).eigenvalues;
    let scale = eig
        .abs()
        .max()
        .max(mass * INERTIA_FLOOR)
        .max(f64::MIN_POSITIVE);
    let tol = INERTIA_TOLERANCE * scale;
    let moments = format!(
        "principal moments {:.6e}, {:.6e}, {:.6e}",
        eig[0], eig[1], eig[2]
    );
    let invalid = |reason: String| ModelError::InvalidInertia {
        link: link.to_string(),
        reason,
        at: at.clone(),
    };
    if eig.iter().any(|&l| l < -tol) {
        return Err(invalid(format!(
            "it is not positive semi-definite ({moments})"
        )));
    }
    for k in 0..3 {
        if eig[k] > eig[(k + 1) % 3] + eig[(k + 2) % 3] + tol {
            return Err(invalid(format!(
                "it breaks the triangle inequality ({moments})"
            )));
        }
    }
    Ok(())
}

impl TryFrom<(&urdf_rs::Joint, RawElement)> for JointDescription {
    type Error = ModelError;

    fn try_from((joint, raw): (&urdf_rs::Joint, RawElement)) -> Result<Self, ModelError> {
        let at = Place::line(raw.line);
        let not_finite = |what| ModelError::NotFinite {
            element: "joint",
            name: joint.name.clone(),
            what,
            at: at.clone(),
        };
        let kind = match joint.joint_type {
            urdf_rs::JointType::Revolute => JointDescriptionKind::Revolute,
            urdf_rs::JointType::Continuous => JointDescriptionKind::Continuous,
            urdf_rs::JointType::Prismatic => JointDescriptionKind::Prismatic,
            urdf_rs::JointType::Fixed => JointDescriptionKind::Fixed,
            urdf_rs::JointType::Floating => JointDescriptionKind::Floating,
            urdf_rs::JointType::Planar | urdf_rs::JointType::Spherical => {
                return Err(ModelError::UnsupportedJoint {
                    joint: joint.name.clone(),
                    kind: format!("{:?}", joint.joint_type).to_lowercase(),
                    at,
                })
            }
        };
        let origin = pose(&joint.origin).ok_or_else(|| not_finite("origin"))?;
        let axis = Vector3::from(joint.axis.xyz.0);
        if axis.iter().any(|x| !x.is_finite()) {
            return Err(not_finite("axis"));
        }
        let moving_axis = matches!(
            kind,
            JointDescriptionKind::Revolute
                | JointDescriptionKind::Continuous
                | JointDescriptionKind::Prismatic
        );
        if moving_axis && axis.norm() < 1e-12 {
            return Err(ModelError::ZeroAxis {
                joint: joint.name.clone(),
                at,
            });
        }
        let limit = if raw.has_limit {
            let l = &joint.limit;
            if [l.lower, l.upper, l.velocity, l.effort]
                .iter()
                .any(|x| x.is_nan())
            {
                return Err(not_finite("limit"));
            }
            if l.lower > l.upper {
                return Err(ModelError::InvertedLimit {
                    joint: joint.name.clone(),
                    lower: l.lower,
                    upper: l.upper,
                    at,
                });
            }
            Some(LimitDescription {
                lower: l.lower,
                upper: l.upper,
                velocity: l.velocity,
                effort: l.effort,
            })
        } else {
            None
        };
        let dynamics = joint
            .dynamics
            .as_ref()
            .map_or((0.0, 0.0), |d| (d.damping, d.friction));
        if !(dynamics.0 >= 0.0
            && dynamics.1 >= 0.0
            && dynamics.0.is_finite()
            && dynamics.1.is_finite())
        {
            return Err(ModelError::BadDynamics {
                joint: joint.name.clone(),
                damping: dynamics.0,
                friction: dynamics.1,
                at,
            });
        }
        let mimic = joint.mimic.as_ref().map(|m| Mimic {
            mimicked: m.joint.clone(),
            multiplier: m.multiplier.unwrap_or(1.0),
            offset: m.offset.unwrap_or(0.0),
        });
        Ok(JointDescription {
            name: joint.name.clone(),
            at,
            kind,
            origin,
            parent: joint.parent.link.clone(),
            child: joint.child.link.clone(),
            axis: if moving_axis { axis.normalize() } else { axis },
            limit,
            mimic,
            dynamics,
        })
    }
}
