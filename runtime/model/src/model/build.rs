//! Builds the kinematic tree of a `Model` from a validated description: depth-first joint
//! order, fixed joints merged into their parent body with lumped inertia, frames for every link
//! and joint, and the checks that need the whole tree.

use std::collections::HashMap;

use nalgebra::{DVector, Vector3};

use crate::spatial::{Inertia, Se3, SpatialInertia};

use super::description::{Description, JointDescription, JointDescriptionKind};
use super::error::{ModelError, ModelWarning, Place};
use super::frame::{Frame, FrameKind};
use super::geometry::Geometry;
use super::joint::{Joint, JointKind};
use super::urdf::check_inertia;
use super::{BaseKind, JointId, LoadOptions, Model, Strictness};

/// Relative threshold below which a subtree's mass or inertia counts as absent.
const MASSLESS_TOLERANCE: f64 = 1e-12;

struct Builder<'a> {
    description: &'a Description,
    children: HashMap<&'a str, Vec<&'a JointDescription>>,
    links: HashMap<&'a str, usize>,
    joints: Vec<Joint>,
    joint_places: Vec<Place>,
    /// Additive inertia of each body about its joint origin, in the joint frame.
    inertias: Vec<SpatialInertia>,
    frames: Vec<Frame>,
    collisions: Vec<Geometry>,
    visuals: Vec<Geometry>,
    limits: Vec<Option<(f64, f64, f64, f64)>>,
    /// `(damping, friction)` of each joint, (njoints).
    dynamics: Vec<(f64, f64)>,
    warnings: Vec<ModelWarning>,
}

/// Builds a model and its warnings from a description.
pub(crate) fn build(
    description: &Description,
    options: &LoadOptions,
) -> Result<(Model, Vec<ModelWarning>), ModelError> {
    let base = options.base;
    let mut links = HashMap::new();
    for (i, link) in description.links.iter().enumerate() {
        if links.insert(link.name.as_str(), i).is_some() {
            return Err(ModelError::DuplicateName {
                element: "link",
                name: link.name.clone(),
                at: link.at.clone(),
            });
        }
    }
    let mut parent_joint: HashMap<&str, &JointDescription> = HashMap::new();
    let mut children: HashMap<&str, Vec<&JointDescription>> = HashMap::new();
    for joint in &description.joints {
        for (role, link) in [("parent", &joint.parent), ("child", &joint.child)] {
            if !links.contains_key(link.as_str()) {
                return Err(ModelError::MissingLink {
                    joint: joint.name.clone(),
                    role,
                    link: link.clone(),
                    at: joint.at.clone(),
                });
            }
        }
        if let Some(first) = parent_joint.insert(joint.child.as_str(), joint) {
            return Err(ModelError::SeveralParents {
                link: joint.child.clone(),
                first: first.name.clone(),
                second: joint.name.clone(),
                at: joint.at.clone(),
            });
        }
        children
            .entry(joint.parent.as_str())
            .or_default()
            .push(joint);
    }
    let roots: Vec<&str> = description
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|name| !parent_joint.contains_key(name))
        .collect();
    let root = match roots.as_slice() {
        [root] => *root,
        [] => match description.links.first() {
            Some(link) => {
                return Err(ModelError::Cycle {
                    link: link.name.clone(),
                    at: link.at.clone(),
                })
            }
            None => {
                return Err(ModelError::Empty {
                    at: Place::default(),
                })
            }
        },
        _ => {
            let names: Vec<String> = roots.iter().map(|r| format!("`{r}`")).collect();
            return Err(ModelError::SeveralRoots {
                roots: names.join(", "),
                at: Place::default(),
            });
        }
    };

    let mut b = Builder {
        description,
        children,
        links,
        joints: vec![Joint {
            name: "universe".into(),
            kind: JointKind::Universe,
            parent: JointId(0),
            placement: Se3::identity(),
            idx_q: 0,
            nq: 0,
            idx_v: 0,
            nv: 0,
            inertia: Inertia::zero(),
            child_link: String::new(),
            mimic: None,
        }],
        joint_places: vec![Place::default()],
        inertias: vec![SpatialInertia::zero()],
        frames: vec![Frame {
            name: "universe".into(),
            kind: FrameKind::Joint,
            joint: JointId(0),
            placement: Se3::identity(),
        }],
        collisions: Vec::new(),
        visuals: Vec::new(),
        limits: vec![None],
        dynamics: vec![(0.0, 0.0)],
        warnings: Vec::new(),
    };

    let root_has_floating_child = b
        .children
        .get(root)
        .is_some_and(|c| c.len() == 1 && c[0].kind == JointDescriptionKind::Floating);
    let mut depth_guard = 0usize;
    if base == BaseKind::FreeFlyer && !root_has_floating_child {
        let id = b.add_joint(
            "root_joint",
            JointKind::FreeFlyer,
            JointId(0),
            Se3::identity(),
            root,
            Place::default(),
            None,
            None,
        );
        b.visit(root, id, Se3::identity(), &mut depth_guard)?;
    } else {
        b.visit(root, JointId(0), Se3::identity(), &mut depth_guard)?;
    }
    let reached: usize = b
        .frames
        .iter()
        .filter(|f| f.kind == FrameKind::Body)
        .count();
    if reached != description.links.len() {
        let unreached = description
            .links
            .iter()
            .find(|l| {
                !b.frames
                    .iter()
                    .any(|f| f.kind == FrameKind::Body && f.name == l.name)
            })
            .expect("a link is unreached");
        return Err(ModelError::Cycle {
            link: unreached.name.clone(),
            at: unreached.at.clone(),
        });
    }
    b.finish(options.strictness)
}

impl<'a> Builder<'a> {
    #[allow(clippy::too_many_arguments)]
    fn add_joint(
        &mut self,
        name: &str,
        kind: JointKind,
        parent: JointId,
        placement: Se3,
        child_link: &str,
        at: Place,
        limit: Option<(f64, f64, f64, f64)>,
        mimic: Option<super::joint::Mimic>,
    ) -> JointId {
        let id = JointId(self.joints.len());
        self.joints.push(Joint {
            name: name.to_string(),
            kind,
            parent,
            placement,
            idx_q: 0,
            nq: kind.nq(),
            idx_v: 0,
            nv: kind.nv(),
            inertia: Inertia::zero(),
            child_link: child_link.to_string(),
            mimic,
        });
        self.joint_places.push(at);
        self.inertias.push(SpatialInertia::zero());
        self.limits.push(limit);
        self.dynamics.push((0.0, 0.0));
        self.frames.push(Frame {
            name: name.to_string(),
            kind: FrameKind::Joint,
            joint: id,
            placement: Se3::identity(),
        });
        id
    }

    /// Depth-first visit of `link`, which is rigidly attached to `joint` at `X_JL`.
    fn visit(
        &mut self,
        link_name: &'a str,
        joint: JointId,
        X_JL: Se3,
        depth: &mut usize,
    ) -> Result<(), ModelError> {
        *depth += 1;
        let link = &self.description.links[self.links[link_name]];
        if *depth > self.description.links.len() + 1 {
            return Err(ModelError::Cycle {
                link: link.name.clone(),
                at: link.at.clone(),
            });
        }
        self.frames.push(Frame {
            name: link.name.clone(),
            kind: FrameKind::Body,
            joint,
            placement: X_JL,
        });
        if let Some(inertia) = &link.inertia {
            self.inertias[joint.0] += inertia.spatial_in(&X_JL);
        }
        let moved_by_joint = joint.0 > 0 && self.joints[joint.0].child_link == link.name;
        let massless = link.inertia.is_none_or(|i| i.mass == 0.0);
        if moved_by_joint && massless {
            self.warnings.push(ModelWarning::MasslessLink {
                link: link.name.clone(),
                at: link.at.clone(),
            });
        }
        for (X_LG, shape) in &link.collisions {
            self.collisions.push(Geometry {
                link: link.name.clone(),
                joint,
                placement: X_JL.compose(X_LG),
                shape: shape.clone(),
            });
        }
        for (X_LG, shape) in &link.visuals {
            self.visuals.push(Geometry {
                link: link.name.clone(),
                joint,
                placement: X_JL.compose(X_LG),
                shape: shape.clone(),
            });
        }
        let children = self.children.get(link_name).cloned().unwrap_or_default();
        for child in children {
            let X_JC = X_JL.compose(&child.origin);
            let kind = match child.kind {
                JointDescriptionKind::Fixed => {
                    self.frames.push(Frame {
                        name: child.name.clone(),
                        kind: FrameKind::FixedJoint,
                        joint,
                        placement: X_JC,
                    });
                    self.visit(&child.child, joint, X_JC, depth)?;
                    continue;
                }
                JointDescriptionKind::Revolute => JointKind::Revolute { axis: child.axis },
                JointDescriptionKind::Continuous => JointKind::Continuous { axis: child.axis },
                JointDescriptionKind::Prismatic => JointKind::Prismatic { axis: child.axis },
                JointDescriptionKind::Floating => JointKind::FreeFlyer,
            };
            let limit = self.limits_of(child, kind);
            if let Some(mimic) = &child.mimic {
                self.warnings.push(ModelWarning::MimicIndependent {
                    joint: child.name.clone(),
                    mimicked: mimic.mimicked.clone(),
                    at: child.at.clone(),
                });
            }
            let id = self.add_joint(
                &child.name,
                kind,
                joint,
                X_JC,
                &child.child,
                child.at.clone(),
                limit,
                child.mimic.clone(),
            );
            self.dynamics[id.0] = child.dynamics;
            self.visit(&child.child, id, Se3::identity(), depth)?;
        }
        *depth -= 1;
        Ok(())
    }

    /// Limits (lower, upper, velocity, effort) of a moving joint, with the warnings they call for.
    fn limits_of(
        &mut self,
        joint: &JointDescription,
        kind: JointKind,
    ) -> Option<(f64, f64, f64, f64)> {
        let inf = f64::INFINITY;
        match (kind, joint.limit) {
            (JointKind::FreeFlyer, _) => None,
            (JointKind::Continuous { .. }, limit) => {
                limit.map(|l| (-inf, inf, l.velocity, l.effort))
            }
            (_, None) => {
                self.warnings.push(ModelWarning::MissingLimit {
                    joint: joint.name.clone(),
                    at: joint.at.clone(),
                });
                None
            }
            (_, Some(l)) => {
                if l.lower == l.upper {
                    self.warnings.push(ModelWarning::ZeroRange {
                        joint: joint.name.clone(),
                        lower: l.lower,
                        upper: l.upper,
                        at: joint.at.clone(),
                    });
                    // No position limit, as the exporter meant (`ModelWarning::ZeroRange`).
                    return Some((-inf, inf, l.velocity, l.effort));
                }
                Some((l.lower, l.upper, l.velocity, l.effort))
            }
        }
    }

    /// Judges each link whose own inertia is impossible by the body it belongs to. The
    /// dynamics sees bodies, the links welded by fixed joints lumped into one inertia: a link
    /// fixed to the world never enters it, and a dummy link welded to a real one (a `base`
    /// with a token inertia on a quadruped's trunk, a camera on a head) is harmless when the
    /// lumped body is a real one. Both load with `ModelWarning::LumpedInertia`. An impossible
    /// link alone in its body, or in an impossible body, stops a strict load as before.
    fn check_link_inertias(&mut self, strictness: Strictness) -> Result<(), ModelError> {
        for link in &self.description.links {
            let Some(error) = &link.inertia_error else {
                continue;
            };
            let body = self
                .frames
                .iter()
                .find(|f| f.kind == FrameKind::Body && f.name == link.name)
                .map(|f| f.joint)
                .expect("every link was visited");
            let links_in_body = self
                .frames
                .iter()
                .filter(|f| f.kind == FrameKind::Body && f.joint == body)
                .count();
            let lumped = &self.joints[body.0].inertia;
            let lumped_is_real = links_in_body > 1
                && check_inertia(&link.name, lumped.mass, &lumped.inertia_com, &link.at).is_ok();
            if body.0 == 0 || lumped_is_real {
                // The body is named by its heaviest other link: the trunk a token `base` is
                // welded to, the head under a camera.
                let heaviest = self
                    .frames
                    .iter()
                    .filter(|f| f.kind == FrameKind::Body && f.joint == body && f.name != link.name)
                    .filter_map(|f| {
                        let other = &self.description.links[self.links[f.name.as_str()]];
                        Some((other.inertia.as_ref()?.mass, other.name.clone()))
                    })
                    .max_by(|a, b| a.0.total_cmp(&b.0))
                    .map(|(_, name)| name);
                self.warnings.push(ModelWarning::LumpedInertia {
                    link: link.name.clone(),
                    body: if body.0 == 0 { None } else { heaviest },
                    at: link.at.clone(),
                });
                continue;
            }
            match strictness {
                Strictness::Strict => return Err(error.clone()),
                Strictness::Lenient => self
                    .warnings
                    .push(ModelWarning::Accepted(Box::new(error.clone()))),
            }
        }
        Ok(())
    }

    fn finish(mut self, strictness: Strictness) -> Result<(Model, Vec<ModelWarning>), ModelError> {
        // Each sensor on its link's frame, else on its joint's.
        let mut sensors = Vec::with_capacity(self.description.sensors.len());
        for sensor in &self.description.sensors {
            let named = |f: &Frame| f.name == sensor.reference;
            let frame = self
                .frames
                .iter()
                .position(|f| named(f) && f.kind == FrameKind::Body)
                .or_else(|| self.frames.iter().position(named));
            match frame {
                Some(index) => sensors.push(super::Sensor {
                    name: sensor.name.clone(),
                    kind: sensor.kind,
                    frame: super::FrameId(index),
                }),
                None => self.warnings.push(ModelWarning::SensorFrame {
                    sensor: sensor.name.clone(),
                    reference: sensor.reference.clone(),
                    at: sensor.at.clone(),
                }),
            }
        }
        let njoints = self.joints.len();
        let (mut nq, mut nv) = (0, 0);
        for joint in self.joints.iter_mut().skip(1) {
            joint.idx_q = nq;
            joint.idx_v = nv;
            nq += joint.nq;
            nv += joint.nv;
        }
        for (joint, Y) in self.joints.iter_mut().zip(&self.inertias) {
            joint.inertia = Inertia::from(*Y);
        }
        let parents: Vec<usize> = self.joints.iter().map(|j| j.parent.0).collect();
        // Subtrees are contiguous in depth-first order: the subtree of i is i..subtree_end[i].
        let mut subtree_end: Vec<usize> = (1..=njoints).collect();
        for i in (1..njoints).rev() {
            let p = parents[i];
            subtree_end[p] = subtree_end[p].max(subtree_end[i]);
        }
        let nv_subtree: Vec<usize> = (0..njoints)
            .map(|i| (i..subtree_end[i]).map(|k| self.joints[k].nv).sum())
            .collect();
        self.check_link_inertias(strictness)?;
        for e in self.check_subtree_masses(&parents) {
            match strictness {
                Strictness::Strict => return Err(e),
                Strictness::Lenient => self.warnings.push(ModelWarning::Accepted(Box::new(e))),
            }
        }

        let inf = f64::INFINITY;
        let mut lower = DVector::from_element(nq, -inf);
        let mut upper = DVector::from_element(nq, inf);
        let mut velocity = DVector::from_element(nv, inf);
        let mut effort = DVector::from_element(nv, inf);
        let mut damping = DVector::zeros(nv);
        let mut friction = DVector::zeros(nv);
        for (joint, &(d, f)) in self.joints.iter().zip(&self.dynamics) {
            if joint.nv == 1 {
                damping[joint.idx_v] = d;
                friction[joint.idx_v] = f;
            }
        }
        for (joint, limit) in self.joints.iter().zip(&self.limits) {
            if let (Some((lo, up, vel, eff)), 1) = (limit, joint.nv) {
                lower[joint.idx_q] = *lo;
                upper[joint.idx_q] = *up;
                velocity[joint.idx_v] = *vel;
                effort[joint.idx_v] = *eff;
            }
        }
        // Parent of each velocity index in the tree sparsity of M (Featherstone, RBDA 2008,
        // Sec. 6.5, the lambda array).
        let mut v_parent = vec![None; nv];
        for joint in self.joints.iter().skip(1) {
            for k in 0..joint.nv {
                let i = joint.idx_v + k;
                v_parent[i] = if k > 0 {
                    Some(i - 1)
                } else {
                    let p = &self.joints[joint.parent.0];
                    (p.nv > 0).then(|| p.idx_v + p.nv - 1)
                };
            }
        }
        let mut v_ancestors = Vec::new();
        let mut v_ancestors_start = vec![0];
        for k in 0..nv {
            let mut i = v_parent[k];
            while let Some(ii) = i {
                v_ancestors.push(ii);
                i = v_parent[ii];
            }
            v_ancestors_start.push(v_ancestors.len());
        }
        let model = Model {
            name: self.description.name.clone(),
            nq,
            nv,
            joints: self.joints,
            frames: self.frames,
            collisions: self.collisions,
            visuals: self.visuals,
            sensors,
            urdf_index: self.description.index.clone(),
            lower_position_limit: lower,
            upper_position_limit: upper,
            velocity_limit: velocity,
            effort_limit: effort,
            damping,
            friction,
            gravity: Vector3::new(0.0, 0.0, -9.81),
            subtree_end,
            nv_subtree,
            v_parent,
            v_ancestors,
            v_ancestors_start,
            joint_places: self.joint_places,
        };
        Ok((model, self.warnings))
    }

    /// The joints that move no mass or inertia along their motion.
    fn check_subtree_masses(&self, parents: &[usize]) -> Vec<ModelError> {
        let mut errors = Vec::new();
        let n = self.joints.len();
        // Composite inertia of each subtree about the joint origin, in the joint frame, at q = 0.
        let mut composite = self.inertias.clone();
        for i in (1..n).rev() {
            let X_PJ = &self.joints[i].placement;
            let Y_in_parent = Inertia::from(composite[i]).spatial_in(X_PJ);
            composite[parents[i]] += Y_in_parent;
        }
        let total_mass = composite[0]
            .mass
            .max(composite.get(1).map_or(0.0, |c| c.mass));
        let scale = total_mass.max(1.0) * MASSLESS_TOLERANCE;
        for i in 1..n {
            let joint = &self.joints[i];
            let Y = &composite[i];
            let what = match joint.kind {
                JointKind::Universe => None,
                JointKind::Revolute { axis } | JointKind::Continuous { axis } => {
                    (axis.dot(&(Y.inertia_origin * axis)) <= scale)
                        .then_some("inertia about its axis")
                }
                JointKind::Prismatic { .. } => (Y.mass <= scale).then_some("mass"),
                JointKind::FreeFlyer => {
                    let I_cm = Inertia::from(*Y).inertia_com;
                    let min = nalgebra::SymmetricEigen::new(I_cm).eigenvalues.min();
                    if Y.mass <= scale {
                        Some("mass")
                    } else if min <= scale {
                        Some("rotational inertia")
                    } else {
                        None
                    }
                }
            };
            if let Some(what) = what {
                errors.push(ModelError::MasslessSubtree {
                    joint: joint.name.clone(),
                    what,
                    at: self.joint_places[i].clone(),
                });
            }
        }
        errors
    }
}
