//! Collision and visual geometry attached to bodies, and resolution of mesh URIs.

use std::path::{Path, PathBuf};

use nalgebra::Vector3;

use crate::spatial::Se3;

use super::JointId;

/// A geometric shape in its own frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A sphere centred at the origin.
    Sphere {
        /// Radius in m.
        radius: f64,
    },
    /// A box centred at the origin.
    Box {
        /// Full side lengths along x, y and z, in m.
        size: Vector3<f64>,
    },
    /// A cylinder along z centred at the origin.
    Cylinder {
        /// Radius in m.
        radius: f64,
        /// Length along z in m.
        length: f64,
    },
    /// A capsule along z centred at the origin: a cylinder of `length` capped by two spheres.
    Capsule {
        /// Radius in m.
        radius: f64,
        /// Length of the cylindrical part along z in m.
        length: f64,
    },
    /// A mesh file, never needed for dynamics.
    Mesh {
        /// The URI as written in the URDF (`package://`, `file://` or relative).
        uri: String,
        /// Scale along x, y and z.
        scale: Vector3<f64>,
    },
}

/// One shape attached to a body.
#[derive(Clone, Debug, PartialEq)]
pub struct Geometry {
    /// The URDF link it belongs to.
    pub link: String,
    /// The joint whose body carries it.
    pub joint: JointId,
    /// `X_JG`: placement of the shape frame in the joint frame.
    pub placement: Se3,
    /// The shape.
    pub shape: Shape,
}

/// Resolves a mesh URI to a file, given the directory of the URDF and package search paths
/// (`--package-path`, then `ROS_PACKAGE_PATH`). Returns `None` when no file exists.
///
/// `package://pkg/rest` looks for `DIR/pkg/rest` and `DIR/rest` (when `DIR` is the package
/// itself) in each search path; `file://` is an absolute path; any other URI is relative to the
/// URDF's directory.
pub fn resolve_mesh_uri(uri: &str, urdf_dir: &Path, package_paths: &[PathBuf]) -> Option<PathBuf> {
    if let Some(rest) = uri.strip_prefix("package://") {
        let (package, inner) = rest.split_once('/')?;
        let mut paths: Vec<PathBuf> = package_paths.to_vec();
        if let Ok(ros) = std::env::var("ROS_PACKAGE_PATH") {
            paths.extend(std::env::split_paths(&ros));
        }
        for dir in paths {
            let nested = dir.join(package).join(inner);
            if nested.is_file() {
                return Some(nested);
            }
            if dir.file_name().is_some_and(|n| n == package) && dir.join(inner).is_file() {
                return Some(dir.join(inner));
            }
        }
        None
    } else if let Some(rest) = uri.strip_prefix("file://") {
        let path = PathBuf::from(rest);
        path.is_file().then_some(path)
    } else {
        let path = urdf_dir.join(uri);
        path.is_file().then_some(path)
    }
}
