//! The capture skeleton and its forward kinematics: a BVH file's hierarchy, its units and up
//! axis (detected or given), and the world position and orientation of every capture joint at
//! every frame, in metres and in the robot's world axes (x forward, y left, z up).

use nalgebra::{Matrix3, Rotation3, Vector3};
use sot_compiler::lower::bvh::{Bvh, Channel};

use crate::error::RetargetError;

/// The length unit of a capture file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LengthUnit {
    /// Metres.
    Metre,
    /// Millimetres (most marker systems' C3D files).
    Millimetre,
    /// Centimetres (most BVH exporters, Mixamo among them).
    Centimetre,
    /// Inches (the CMU database's BVH conversions).
    Inch,
}

impl LengthUnit {
    /// Metres per unit.
    pub fn metres(self) -> f64 {
        match self {
            LengthUnit::Metre => 1.0,
            LengthUnit::Millimetre => 0.001,
            LengthUnit::Centimetre => 0.01,
            LengthUnit::Inch => 0.0254,
        }
    }

    /// Reads `m`, `mm`, `cm` or `in`.
    pub fn parse(word: &str) -> Option<LengthUnit> {
        match word {
            "m" => Some(LengthUnit::Metre),
            "mm" => Some(LengthUnit::Millimetre),
            "cm" => Some(LengthUnit::Centimetre),
            "in" => Some(LengthUnit::Inch),
            _ => None,
        }
    }
}

/// The vertical axis of a capture file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum UpAxis {
    /// Y up (most BVH exporters).
    Y,
    /// Z up (Blender, robotics tools).
    Z,
}

impl UpAxis {
    /// Reads `y` or `z`.
    pub fn parse(word: &str) -> Option<UpAxis> {
        match word {
            "y" | "Y" => Some(UpAxis::Y),
            "z" | "Z" => Some(UpAxis::Z),
            _ => None,
        }
    }
}

/// What the user says about a capture; what is `None` is detected.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CaptureOptions {
    /// The length unit, or `None` to detect it from the skeleton's height.
    pub unit: Option<LengthUnit>,
    /// The up axis, or `None` to detect it from the skeleton's rest pose.
    pub up: Option<UpAxis>,
}

/// Heights of a standing skeleton (rest pose, feet to head) that tell the unit apart: a body
/// taller than this many units is in centimetres, since no capture is of a body 10 m tall.
const CENTIMETRE_HEIGHT: f64 = 10.0 * 10.0;
/// A body taller than this many units (and not in centimetres) is in inches: 10 m is no body,
/// 10 in (25 cm) is no dancer.
const INCH_HEIGHT: f64 = 10.0;

/// A capture: the skeleton and the world pose of each joint at each frame, in metres and in the
/// robot's world axes.
#[derive(Clone, Debug)]
pub struct Capture {
    /// The joints' names, parents first, (njoints).
    pub names: Vec<String>,
    /// The parent of each joint, (njoints).
    pub parent: Vec<Option<usize>>,
    /// Seconds between frames.
    pub frame_time: f64,
    /// The unit of the file (detected or given).
    pub unit: LengthUnit,
    /// The up axis of the file (detected or given).
    pub up: UpAxis,
    /// `p_WJ` at rest (every rotation zero), (njoints).
    pub p_rest: Vec<Vector3<f64>>,
    /// `p_WJ` of every joint at every frame, frame-major, (nframes * njoints).
    pub p_WJ: Vec<Vector3<f64>>,
    /// `R_WJ` of every joint at every frame relative to its rest orientation, frame-major,
    /// (nframes * njoints).
    pub R_WJ: Vec<Matrix3<f64>>,
}

impl Capture {
    /// The number of joints.
    pub fn njoints(&self) -> usize {
        self.names.len()
    }

    /// The number of frames.
    pub fn nframes(&self) -> usize {
        self.p_WJ.len() / self.names.len().max(1)
    }

    /// The joint with this name.
    pub fn joint(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Keeps the frames from `from` to `to` (seconds from the first frame, both included);
    /// `None` keeps the capture's start or end. Errors when the window holds no frame.
    pub fn window(&mut self, from: Option<f64>, to: Option<f64>) -> Result<(), String> {
        let n = self.njoints();
        let last = self.nframes().saturating_sub(1);
        let first = from.map_or(0, |t| (t / self.frame_time).ceil().max(0.0) as usize);
        let end = to.map_or(last, |t| {
            ((t / self.frame_time).floor().max(0.0) as usize).min(last)
        });
        if first > end || self.nframes() == 0 {
            let length = last as f64 * self.frame_time;
            return Err(format!(
                "the window holds no frame of the capture, which lasts {length:.3} s"
            ));
        }
        self.p_WJ = self.p_WJ[first * n..(end + 1) * n].to_vec();
        self.R_WJ = self.R_WJ[first * n..(end + 1) * n].to_vec();
        Ok(())
    }

    /// Reads a BVH file's text (`file` names it in errors) and runs the forward kinematics of
    /// every frame.
    pub fn from_bvh(
        text: &str,
        file: &str,
        options: &CaptureOptions,
    ) -> Result<Capture, RetargetError> {
        let bvh = Bvh::parse(text).map_err(|e| RetargetError::Capture {
            file: file.to_string(),
            line: e.line,
            reason: e.reason,
            help: e.fix,
        })?;
        Ok(Capture::from_parsed(&bvh, options))
    }

    /// The forward kinematics of a parsed BVH file.
    pub fn from_parsed(bvh: &Bvh, options: &CaptureOptions) -> Capture {
        let n = bvh.joints.len();
        let names: Vec<String> = bvh.joints.iter().map(|j| j.name.clone()).collect();
        let parent: Vec<Option<usize>> = bvh.joints.iter().map(|j| j.parent).collect();
        // Rest pose in the file's axes and unit: offsets composed without rotation.
        let mut rest = vec![Vector3::zeros(); n];
        let mut tips = Vec::new();
        for (i, joint) in bvh.joints.iter().enumerate() {
            let offset = Vector3::from(joint.offset);
            rest[i] = match joint.parent {
                Some(p) => rest[p] + offset,
                None => offset,
            };
            tips.push(rest[i]);
            if let Some(end) = joint.end_site {
                tips.push(rest[i] + Vector3::from(end));
            }
        }
        let extent = |axis: usize| {
            let (lo, hi) = tips
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                    (lo.min(p[axis]), hi.max(p[axis]))
                });
            if lo.is_finite() {
                hi - lo
            } else {
                0.0
            }
        };
        let up = options.up.unwrap_or(if extent(2) > extent(1) {
            UpAxis::Z
        } else {
            UpAxis::Y
        });
        let up_index = match up {
            UpAxis::Y => 1,
            UpAxis::Z => 2,
        };
        let height = extent(up_index);
        let unit = options.unit.unwrap_or(if height > CENTIMETRE_HEIGHT {
            LengthUnit::Centimetre
        } else if height > INCH_HEIGHT {
            LengthUnit::Inch
        } else {
            LengthUnit::Metre
        });
        let A = axes(&names, &rest, up_index);
        let scale = unit.metres();
        let p_rest = rest.iter().map(|p| A * p * scale).collect();

        let nframes = bvh.frames.len();
        let mut p_WJ = Vec::with_capacity(nframes * n);
        let mut R_WJ = Vec::with_capacity(nframes * n);
        let mut p_file = vec![Vector3::zeros(); n];
        let mut R_file = vec![Matrix3::identity(); n];
        for values in &bvh.frames {
            for (i, joint) in bvh.joints.iter().enumerate() {
                let mut translation = Vector3::from(joint.offset);
                let mut rotation = Matrix3::identity();
                for (k, channel) in joint.channels.iter().enumerate() {
                    let value = values.get(joint.first_channel + k).copied().unwrap_or(0.0);
                    match *channel {
                        Channel::Position(axis) => translation[axis] = value,
                        Channel::Rotation(axis) => {
                            // R = R_c1 R_c2 R_c3, the channels in file order (intrinsic).
                            let mut unit_axis = Vector3::zeros();
                            unit_axis[axis] = 1.0;
                            rotation *= Rotation3::from_scaled_axis(unit_axis * value.to_radians())
                                .into_inner();
                        }
                    }
                }
                // p_WJ = p_WP + R_WP t_PJ, R_WJ = R_WP R_PJ.
                match joint.parent {
                    Some(p) => {
                        p_file[i] = p_file[p] + R_file[p] * translation;
                        R_file[i] = R_file[p] * rotation;
                    }
                    None => {
                        p_file[i] = translation;
                        R_file[i] = rotation;
                    }
                }
            }
            for i in 0..n {
                p_WJ.push(A * p_file[i] * scale);
                R_WJ.push(A * R_file[i] * A.transpose());
            }
        }
        Capture {
            names,
            parent,
            frame_time: bvh.frame_time,
            unit,
            up,
            p_rest,
            p_WJ,
            R_WJ,
        }
    }
}

/// The rotation from the file's axes to the robot's world axes (rows: forward, left, up). Left
/// is read off the rest pose, from the right hip to the left one, when the skeleton names them;
/// otherwise the exporters' usual convention is taken (Y up with Z forward, Z up with X
/// forward).
fn axes(names: &[String], rest: &[Vector3<f64>], up_index: usize) -> Matrix3<f64> {
    let mut up = Vector3::zeros();
    up[up_index] = 1.0;
    let find =
        |side: crate::naming::Side| crate::naming::find_role(names, crate::naming::Role::Hip(side));
    let mut left = match (
        find(crate::naming::Side::Left),
        find(crate::naming::Side::Right),
    ) {
        (Some(l), Some(r)) => {
            let d = rest[l] - rest[r];
            d - up * up.dot(&d)
        }
        _ => Vector3::zeros(),
    };
    if left.norm() < 1e-9 {
        left = if up_index == 1 {
            Vector3::x()
        } else {
            Vector3::y()
        };
    }
    let left = left.normalize();
    let forward = left.cross(&up);
    Matrix3::from_rows(&[forward.transpose(), left.transpose(), up.transpose()])
}
