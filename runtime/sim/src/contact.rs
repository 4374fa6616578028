//! Contact candidates: points and spheres on the bodies that may touch the ground plane.
//!
//! Candidates come from the feet (the four corners of each sole rectangle) and from the collision
//! geometry of every other body: a sphere is one candidate with its radius, a capsule two (its
//! end spheres), a box its eight corners, a cylinder eight points on the rim of each cap. A body
//! that carries a sole frame contributes its sole corners only, so that a foot's collision box
//! does not duplicate them.
#![allow(non_snake_case)]

use nalgebra::{Isometry3, Point3, Vector3};

/// A collision shape in its own frame `G` (the shape is centred at the origin of `G`; the axis of
/// a capsule or cylinder is `G`'s z axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// A sphere of radius `radius` (m).
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A box of half extents `half` along x, y, z (m).
    Box {
        /// Half extents (m).
        half: Vector3<f64>,
    },
    /// A capsule: a cylinder of radius `radius` and length `length` capped by half spheres.
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Length of the cylindrical part (m).
        length: f64,
    },
    /// A cylinder of radius `radius` and length `length`.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length (m).
        length: f64,
    },
}

/// Number of rim points per cap of a cylinder.
pub const CYLINDER_RIM_POINTS: usize = 8;

/// A point (or sphere) of a body that may touch the ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// Index of the body the point is fixed to.
    pub body: usize,
    /// Centre of the point's sphere in the body frame, `p_BoC_B` (m).
    pub p_BC: Vector3<f64>,
    /// Radius of the sphere, 0 for a point (m).
    pub radius: f64,
    /// Index of the foot the point belongs to, if it is a sole corner.
    pub foot: Option<usize>,
}

/// Appends the four corners of a sole of `length × width`, with the sole frame at `X_BS` on
/// `body`.
pub fn push_sole_corners(
    out: &mut Vec<Candidate>,
    body: usize,
    foot: usize,
    X_BS: &Isometry3<f64>,
    length: f64,
    width: f64,
) {
    for (sx, sy) in [(1.0, 1.0), (1.0, -1.0), (-1.0, -1.0), (-1.0, 1.0)] {
        let p_SC = Point3::new(sx * 0.5 * length, sy * 0.5 * width, 0.0);
        out.push(Candidate {
            body,
            p_BC: (X_BS * p_SC).coords,
            radius: 0.0,
            foot: Some(foot),
        });
    }
}

/// Appends the candidates of `shape`, placed at `X_BG` on `body`.
pub fn push_shape(out: &mut Vec<Candidate>, body: usize, X_BG: &Isometry3<f64>, shape: &Shape) {
    let mut point = |p_GC: Point3<f64>, radius: f64| {
        out.push(Candidate {
            body,
            p_BC: (X_BG * p_GC).coords,
            radius,
            foot: None,
        })
    };
    match *shape {
        Shape::Sphere { radius } => point(Point3::origin(), radius),
        Shape::Capsule { radius, length } => {
            point(Point3::new(0.0, 0.0, 0.5 * length), radius);
            point(Point3::new(0.0, 0.0, -0.5 * length), radius);
        }
        Shape::Box { half } => {
            for sx in [-1.0, 1.0] {
                for sy in [-1.0, 1.0] {
                    for sz in [-1.0, 1.0] {
                        point(Point3::new(sx * half.x, sy * half.y, sz * half.z), 0.0);
                    }
                }
            }
        }
        Shape::Cylinder { radius, length } => {
            for sz in [-1.0, 1.0] {
                for k in 0..CYLINDER_RIM_POINTS {
                    let angle = std::f64::consts::TAU * k as f64 / CYLINDER_RIM_POINTS as f64;
                    point(
                        Point3::new(
                            radius * angle.cos(),
                            radius * angle.sin(),
                            sz * 0.5 * length,
                        ),
                        0.0,
                    );
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Translation3;

    #[test]
    fn shapes_give_their_extreme_points() {
        let mut out = Vec::new();
        let X_BG = Isometry3::from_parts(Translation3::new(0.0, 0.0, 1.0), Default::default());
        push_shape(
            &mut out,
            3,
            &X_BG,
            &Shape::Box {
                half: Vector3::new(0.1, 0.2, 0.3),
            },
        );
        assert_eq!(out.len(), 8);
        let lowest = out.iter().map(|c| c.p_BC.z).fold(f64::INFINITY, f64::min);
        assert!((lowest - 0.7).abs() < 1e-15);
        out.clear();
        push_shape(
            &mut out,
            0,
            &X_BG,
            &Shape::Capsule {
                radius: 0.05,
                length: 0.4,
            },
        );
        assert_eq!(out.len(), 2);
        assert!((out[1].p_BC.z - 0.8).abs() < 1e-15 && out[1].radius == 0.05);
        out.clear();
        push_shape(
            &mut out,
            0,
            &Isometry3::identity(),
            &Shape::Cylinder {
                radius: 0.1,
                length: 0.2,
            },
        );
        assert_eq!(out.len(), 2 * CYLINDER_RIM_POINTS);
        assert!(out
            .iter()
            .all(|c| ((c.p_BC.x.hypot(c.p_BC.y)) - 0.1).abs() < 1e-15));
    }

    #[test]
    fn sole_corners_span_the_rectangle() {
        let mut out = Vec::new();
        let X_BS = Isometry3::from_parts(Translation3::new(0.01, 0.0, -0.105), Default::default());
        push_sole_corners(&mut out, 5, 1, &X_BS, 0.23, 0.13);
        assert_eq!(out.len(), 4);
        assert!(out
            .iter()
            .all(|c| c.foot == Some(1) && c.body == 5 && c.p_BC.z == -0.105));
        let xs: Vec<f64> = out.iter().map(|c| c.p_BC.x).collect();
        assert!((xs.iter().cloned().fold(f64::MIN, f64::max) - 0.125).abs() < 1e-15);
    }
}
