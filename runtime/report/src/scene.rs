//! The 3D replay's data: the URDF's visual shapes and, for each displayed frame, the body poses
//! from the project's forward kinematics, the CoM, the ZMP, the support corners, the contact
//! forces and the task targets.

use nalgebra::{DVector, UnitQuaternion, Vector3};
use serde::Serialize;
use sot_model::dynamics::{com, forward_kinematics_positions, frame_placement, Data};
use sot_model::model::{FrameId, Model, Shape};
use sot_schedule::{ContactShape, Schedule};

use crate::mesh::{self, MeshData, MeshProblem};
use crate::series::{Run, FIXED};

/// One visual shape, attached to a body of [`Scene::bodies`].
#[derive(Debug, Serialize)]
pub struct ShapeData {
    /// Index into [`Scene::bodies`].
    pub body: usize,
    /// `box`, `cylinder` (along z), `sphere`, `capsule` (along z), or `mesh` drawn as a box.
    pub kind: &'static str,
    /// Box: side lengths; cylinder and capsule: radius, length; sphere: radius (m).
    pub size: Vec<f64>,
    /// `X_JG`: position then quaternion `x y z w` of the shape in its body frame.
    pub pose: [f64; 7],
    /// The mesh URI as written, when the shape is a mesh.
    pub mesh: Option<String>,
    /// A mesh's triangles: index into [`Scene::meshes`]; absent when the mesh did not resolve
    /// or read, and it is drawn as a 5 cm box.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub geometry: Option<usize>,
    /// A mesh's scale along x, y and z.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scale: Option<[f64; 3]>,
}

/// The replay: shapes, and per displayed frame the state of the scene.
#[derive(Debug, Serialize)]
pub struct Scene {
    /// The body (joint) names that carry shapes.
    pub bodies: Vec<String>,
    /// The shapes.
    pub shapes: Vec<ShapeData>,
    /// The STL meshes the shapes draw ([`crate::mesh`]).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub meshes: Vec<MeshData>,
    /// The meshes drawn as boxes, and why.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub mesh_problems: Vec<MeshProblem>,
    /// Time of each displayed frame (s).
    pub t: Vec<f64>,
    /// Index of each displayed frame's log row.
    pub row: Vec<usize>,
    /// Body poses, `X_WB` as position and quaternion `x y z w` per body, frames × bodies × 7,
    /// flattened, rounded to 0.1 mm and 1e-4.
    pub poses: Vec<f64>,
    /// Measured CoM per frame, frames × 3.
    pub com: Vec<f64>,
    /// Measured ZMP per frame, `null` without a normal force.
    pub zmp: Vec<Option<[f64; 2]>>,
    /// The soles' corners and point contacts of the frame's phase, `[x, y, x, y, …]` (m).
    pub support: Vec<Vec<f64>>,
    /// Contact forces of the controller per frame: `[px, py, pz, fx, fy, fz]` per contact
    /// (the point of the contact frame's origin, the total force in the world, N).
    pub forces: Vec<Vec<[f64; 6]>>,
    /// Task targets per frame: the world positions that CoM, position and placement tasks
    /// with `x y z` aim at, `[x, y, z]` each.
    pub targets: Vec<Vec<[f64; 3]>>,
}

fn round(x: f64) -> f64 {
    (x * FIXED).round() / FIXED
}

fn pose(translation: &Vector3<f64>, rotation: &nalgebra::Matrix3<f64>) -> [f64; 7] {
    let q = UnitQuaternion::from_matrix(rotation);
    let q = q.coords;
    [
        round(translation.x),
        round(translation.y),
        round(translation.z),
        round(q.x),
        round(q.y),
        round(q.z),
        round(q.w),
    ]
}

/// The corners of a contact in its frame: a sole's four corners, or the point itself.
pub fn contact_corners(shape: &ContactShape) -> Vec<Vector3<f64>> {
    match shape {
        ContactShape::Plane { size } => {
            let (hx, hy) = (0.5 * size[0], 0.5 * size[1]);
            [(hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy)]
                .iter()
                .map(|&(x, y)| Vector3::new(x, y, 0.0))
                .collect()
        }
        ContactShape::Point => vec![Vector3::zeros()],
    }
}

/// Builds the replay at the log rows `rows`, with the meshes of the URDF at `urdf` (`None`: every
/// mesh a box).
pub fn build(
    model: &Model,
    schedule: &Schedule,
    run: &Run,
    rows: &[usize],
    urdf: Option<&std::path::Path>,
) -> Scene {
    let mut bodies: Vec<usize> = Vec::new();
    let mut shapes = Vec::new();
    let packages = urdf.map(mesh::package_dirs).unwrap_or_default();
    let mut meshes: Vec<MeshData> = Vec::new();
    let mut mesh_problems: Vec<MeshProblem> = Vec::new();
    let mut loaded: std::collections::HashMap<String, Option<usize>> = Default::default();
    for geometry in model.visuals() {
        let body = match bodies.iter().position(|&b| b == geometry.joint.0) {
            Some(b) => b,
            None => {
                bodies.push(geometry.joint.0);
                bodies.len() - 1
            }
        };
        let (kind, size, mesh) = match &geometry.shape {
            Shape::Box { size } => ("box", vec![size.x, size.y, size.z], None),
            Shape::Cylinder { radius, length } => ("cylinder", vec![*radius, *length], None),
            Shape::Capsule { radius, length } => ("capsule", vec![*radius, *length], None),
            Shape::Sphere { radius } => ("sphere", vec![*radius], None),
            Shape::Mesh { uri, .. } => ("mesh", vec![0.05, 0.05, 0.05], Some(uri.clone())),
        };
        let (geometry_index, scale) = match (&geometry.shape, urdf) {
            (Shape::Mesh { uri, scale }, Some(urdf)) => {
                let largest = scale.iter().fold(0.0_f64, |m, s| m.max(s.abs()));
                let index = *loaded.entry(format!("{uri} {largest}")).or_insert_with(|| {
                    match mesh::load(uri, largest, urdf, &packages) {
                        Ok(data) => {
                            meshes.push(data);
                            Some(meshes.len() - 1)
                        }
                        Err(problem) => {
                            mesh_problems.push(MeshProblem {
                                uri: uri.clone(),
                                problem,
                            });
                            None
                        }
                    }
                });
                (index, Some([scale.x, scale.y, scale.z]))
            }
            _ => (None, None),
        };
        shapes.push(ShapeData {
            body,
            kind,
            size,
            pose: pose(
                &geometry.placement.translation,
                &geometry.placement.rotation,
            ),
            mesh,
            geometry: geometry_index,
            scale: geometry_index.and(scale),
        });
    }
    let mut data = Data::new(model);
    let mut q = DVector::zeros(model.nq());
    let mut scene = Scene {
        bodies: bodies
            .iter()
            .map(|&b| model.joints()[b].name.clone())
            .collect(),
        shapes,
        meshes,
        mesh_problems,
        t: Vec::with_capacity(rows.len()),
        row: rows.to_vec(),
        poses: Vec::with_capacity(rows.len() * bodies.len() * 7),
        com: Vec::with_capacity(rows.len() * 3),
        zmp: Vec::with_capacity(rows.len()),
        support: Vec::with_capacity(rows.len()),
        forces: Vec::with_capacity(rows.len()),
        targets: Vec::with_capacity(rows.len()),
    };
    for &row in rows {
        run.configuration(row, &mut q);
        scene.t.push(round(run.t[row]));
        let c = *com(model, &mut data, &q);
        forward_kinematics_positions(model, &mut data, &q);
        for &b in &bodies {
            let X_WB = &data.oMi[b];
            scene
                .poses
                .extend_from_slice(&pose(&X_WB.translation, &X_WB.rotation));
        }
        scene.com.extend([round(c.x), round(c.y), round(c.z)]);
        scene.zmp.push(match (run.zmp[0][row], run.zmp[1][row]) {
            (x, y) if x.is_finite() && y.is_finite() => Some([round(x), round(y)]),
            _ => None,
        });
        let phase = &schedule.phases[run.phase[row]];
        let mut support = Vec::new();
        let mut forces = Vec::new();
        let mut point = 0;
        for contact in &phase.contacts {
            let X_WF = frame_placement(model, &data, FrameId(contact.frame.index as usize));
            for corner in contact_corners(&contact.shape) {
                let p = X_WF.act_point(&corner);
                support.extend([round(p.x), round(p.y)]);
            }
            let points = match contact.shape {
                ContactShape::Plane { .. } => 4,
                ContactShape::Point => 1,
            };
            let mut f = Vector3::zeros();
            for k in point..point + points {
                if let Some(force) = run.forces.get(k) {
                    let value = Vector3::new(force[0][row], force[1][row], force[2][row]);
                    if value.iter().all(|x| x.is_finite()) {
                        f += value;
                    }
                }
            }
            point += points;
            let o = X_WF.translation;
            forces.push([
                round(o.x),
                round(o.y),
                round(o.z),
                round(f.x),
                round(f.y),
                round(f.z),
            ]);
        }
        scene.support.push(support);
        scene.forces.push(forces);
        scene.targets.push(
            run.targets
                .iter()
                .filter_map(|target| {
                    let p = [target[0][row], target[1][row], target[2][row]];
                    p.iter()
                        .all(|x| x.is_finite())
                        .then(|| [round(p[0]), round(p[1]), round(p[2])])
                })
                .collect(),
        );
    }
    scene
}
