//! Marker captures (C3D, marker CSV): the markers' trajectories with their gaps filled, and the
//! capture they make through a mapping. Each target of the mapping becomes one capture joint:
//! at the centroid of its markers, turned by the frame of its first three markers when it has
//! three, its parent the nearest target up the robot's tree. The first frame is the
//! calibration pose: the performer stands as the robot's neutral configuration, and the scaling
//! per segment is read from it.

use nalgebra::{Matrix3, Vector3};
use sot_model::model::{FrameId, Model};

use crate::capture::{Capture, CaptureOptions, LengthUnit, UpAxis};
use crate::error::RetargetError;
use crate::mapping::{ankles, JointName, Mapping, MappingSpec, Target};

/// Markers closer than this (m) to the line through the other two give no orientation.
const COLLINEAR: f64 = 1e-4;
/// Heights of the calibration pose (feet to head, file units) that tell the unit apart: taller
/// than this is millimetres (no dancer is 500 m tall)...
const MILLIMETRE_HEIGHT: f64 = 500.0;
/// ...taller than this centimetres (a body is over 1 m)...
const CENTIMETRE_HEIGHT: f64 = 100.0;
/// ...taller than this inches; else metres.
const INCH_HEIGHT: f64 = 10.0;

/// The markers of a capture file, in the file's axes and unit.
#[derive(Clone, Debug, PartialEq)]
pub struct Markers {
    /// The markers' labels, (nmarkers).
    pub names: Vec<String>,
    /// Seconds between frames.
    pub frame_time: f64,
    /// The unit the file states, if it states one.
    pub unit: Option<LengthUnit>,
    /// Every marker at every frame, frame-major, (nframes * nmarkers); NaN where a marker was
    /// not seen.
    pub p: Vec<Vector3<f64>>,
}

impl Markers {
    /// The number of frames.
    pub fn nframes(&self) -> usize {
        self.p.len() / self.names.len().max(1)
    }

    /// One marker's trajectory with its gaps filled: linear between the frames that saw it, held
    /// before the first and after the last; `None` when no frame saw it. Also gives how many
    /// frames were filled.
    pub fn filled(&self, marker: usize) -> Option<(Vec<Vector3<f64>>, usize)> {
        let n = self.names.len();
        let nframes = self.nframes();
        let seen = |f: usize| self.p[f * n + marker].iter().all(|v| v.is_finite());
        let known: Vec<usize> = (0..nframes).filter(|&f| seen(f)).collect();
        let (&first, &last) = (known.first()?, known.last()?);
        let mut out = Vec::with_capacity(nframes);
        let mut next = 0;
        for f in 0..nframes {
            while next < known.len() && known[next] < f {
                next += 1;
            }
            let at = |k: usize| self.p[k * n + marker];
            out.push(if f <= first {
                at(first)
            } else if f >= last {
                at(last)
            } else if known[next] == f {
                at(f)
            } else {
                let (a, b) = (known[next - 1], known[next]);
                let s = (f - a) as f64 / (b - a) as f64;
                at(a) * (1.0 - s) + at(b) * s
            });
        }
        Some((out, nframes - known.len()))
    }
}

/// A marker capture made ready for the retargeting.
#[derive(Clone, Debug)]
pub struct MarkerCapture {
    /// The capture: one joint per target.
    pub capture: Capture,
    /// The mapping resolved on it.
    pub mapping: Mapping,
    /// The markers whose gaps were filled, with the number of frames filled.
    pub filled: Vec<(String, usize)>,
}

fn robot_frame(
    model: &Model,
    file: &str,
    name: &str,
    line: usize,
) -> Result<FrameId, RetargetError> {
    model.frame_id(name).ok_or_else(|| {
        let help =
            match sot_suggest::did_you_mean(name, model.frames().iter().map(|f| f.name.as_str())) {
                Some(near) => format!("did you mean `{near}`?"),
                None => format!("name a link or joint of the robot `{}`", model.name()),
            };
        RetargetError::Mapping {
            file: file.to_string(),
            line,
            reason: format!("the robot has no frame `{name}`"),
            help,
        }
    })
}

/// Makes the capture of `markers` through the mapping `spec` on `model`; `options` override the
/// unit and the up axis.
pub fn capture(
    spec: &MappingSpec,
    model: &Model,
    markers: &Markers,
    options: &CaptureOptions,
) -> Result<MarkerCapture, RetargetError> {
    let error = |line: usize, reason: String, help: String| RetargetError::Mapping {
        file: spec.file.clone(),
        line,
        reason,
        help,
    };
    let nframes = markers.nframes();
    if nframes == 0 {
        return Err(error(
            0,
            "the marker capture has no frame".to_string(),
            "give a capture with at least one frame".to_string(),
        ));
    }
    // The targets in the order of the robot's tree, so that parents come first.
    let mut order: Vec<(usize, FrameId)> = Vec::new();
    for (i, t) in spec.targets.iter().enumerate() {
        order.push((i, robot_frame(model, &spec.file, &t.frame, t.line)?));
    }
    order.sort_by_key(|&(i, f)| (model.frames()[f.0].joint.0, i));
    let mut filled = Vec::new();
    let mut tracks: Vec<Vec<Vec<Vector3<f64>>>> = Vec::new();
    let mut targets = Vec::new();
    let mut names = Vec::new();
    for &(i, frame) in &order {
        let t = &spec.targets[i];
        let JointName::Markers(labels) = &t.joint else {
            return Err(error(
                t.line,
                format!(
                    "the target of `{}` names a skeleton's joint, but the capture is of markers",
                    t.frame
                ),
                "name the capture's markers with `marker = \"LKNE\"` or `markers = [\"LASI\", \"RASI\", \"SACR\"]`"
                    .to_string(),
            ));
        };
        if t.orientation_weight > 0.0 && labels.len() < 3 {
            return Err(error(
                t.line,
                format!(
                    "the target of `{}` has an orientation weight but {} marker(s)",
                    t.frame,
                    labels.len()
                ),
                "give three markers of the segment with `markers = [...]`, or drop `orientation`"
                    .to_string(),
            ));
        }
        let mut track = Vec::new();
        for label in labels {
            let Some(m) = markers.names.iter().position(|n| n == label) else {
                let help = match sot_suggest::did_you_mean(
                    label,
                    markers.names.iter().map(String::as_str),
                ) {
                    Some(near) => format!("did you mean `{near}`?"),
                    None => format!("the capture's markers are `{}`", markers.names.join("`, `")),
                };
                return Err(error(
                    t.line,
                    format!("the capture has no marker `{label}`"),
                    help,
                ));
            };
            let Some((points, gaps)) = markers.filled(m) else {
                return Err(error(
                    t.line,
                    format!("the marker `{label}` is not seen in any frame of the capture"),
                    format!("follow `{}` with other markers", t.frame),
                ));
            };
            if gaps > 0 && !filled.iter().any(|(n, _)| n == label) {
                filled.push((label.clone(), gaps));
            }
            track.push(points);
        }
        tracks.push(track);
        names.push(labels.join("+"));
        targets.push(Target {
            frame,
            frame_name: t.frame.clone(),
            joint: targets.len(),
            position_weight: t.position_weight,
            orientation_weight: t.orientation_weight,
            offset: Vector3::zeros(),
            // A single marker sits on the robot's segment at `−offset` from the frame's origin.
            point: if tracks.last().map_or(0, Vec::len) < 3 {
                -t.offset
            } else {
                Vector3::zeros()
            },
        });
    }
    let feet = [
        robot_frame(model, &spec.file, &spec.feet[0], 0)?,
        robot_frame(model, &spec.file, &spec.feet[1], 0)?,
    ];
    let ankle_joints = ankles(model, &spec.file, feet, &targets)?;
    // The parent of each target: the nearest position target up the robot's tree.
    let parent: Vec<Option<usize>> = targets
        .iter()
        .map(|t| {
            let mut joint = model.frames()[t.frame.0].joint;
            while joint.0 != 0 {
                joint = model.joints()[joint.0].parent;
                if let Some(p) = targets.iter().position(|o| {
                    o.position_weight > 0.0 && model.frames()[o.frame.0].joint == joint
                }) {
                    return Some(p);
                }
            }
            None
        })
        .collect();

    let centroid = |k: usize, f: usize| {
        let track = &tracks[k];
        track.iter().map(|p| p[f]).sum::<Vector3<f64>>() / track.len() as f64
    };
    // The up axis: from the ankles to the other targets, in the calibration pose.
    let feet_mean = (centroid(ankle_joints[0], 0) + centroid(ankle_joints[1], 0)) / 2.0;
    let body_mean = (0..targets.len())
        .map(|k| centroid(k, 0))
        .sum::<Vector3<f64>>()
        / targets.len().max(1) as f64;
    let rise = body_mean - feet_mean;
    let up = options.up.unwrap_or(if rise.z >= rise.y {
        UpAxis::Z
    } else {
        UpAxis::Y
    });
    let up_index = if up == UpAxis::Y { 1 } else { 2 };
    let unit = match options.unit.or(markers.unit) {
        Some(unit) => unit,
        None => {
            let heights = (0..targets.len()).flat_map(|k| tracks[k].iter().map(|p| p[0][up_index]));
            let (lo, hi) = heights.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), h| {
                (lo.min(h), hi.max(h))
            });
            let height = hi - lo;
            if height > MILLIMETRE_HEIGHT {
                LengthUnit::Millimetre
            } else if height > CENTIMETRE_HEIGHT {
                LengthUnit::Centimetre
            } else if height > INCH_HEIGHT {
                LengthUnit::Inch
            } else {
                LengthUnit::Metre
            }
        }
    };
    // The robot's axes: left from the right ankle to the left one, in the calibration pose.
    let mut up_vector = Vector3::zeros();
    up_vector[up_index] = 1.0;
    let across = centroid(ankle_joints[0], 0) - centroid(ankle_joints[1], 0);
    let mut left = across - up_vector * up_vector.dot(&across);
    if left.norm() < COLLINEAR {
        left = if up_index == 1 {
            Vector3::x()
        } else {
            Vector3::y()
        };
    }
    let left = left.normalize();
    let forward = left.cross(&up_vector);
    let A = Matrix3::from_rows(&[forward.transpose(), left.transpose(), up_vector.transpose()]);
    let scale = unit.metres();

    let ntargets = targets.len();
    let mut p_WJ = Vec::with_capacity(nframes * ntargets);
    let mut R_WJ = Vec::with_capacity(nframes * ntargets);
    let mut R_first = vec![Matrix3::identity(); ntargets];
    let mut R_last = vec![Matrix3::identity(); ntargets];
    for f in 0..nframes {
        for k in 0..ntargets {
            let track = &tracks[k];
            let R = if track.len() >= 3 {
                let (a, b, c) = (
                    A * track[0][f] * scale,
                    A * track[1][f] * scale,
                    A * track[2][f] * scale,
                );
                match triad(a, b, c) {
                    Some(R_abs) => {
                        if f == 0 {
                            R_first[k] = R_abs;
                        }
                        R_abs * R_first[k].transpose()
                    }
                    None if f == 0 => {
                        return Err(error(
                            spec.targets[order[k].0].line,
                            format!(
                                "the first three markers of `{}` lie on a line in the first frame",
                                targets[k].frame_name
                            ),
                            "give three markers of the segment that make a triangle".to_string(),
                        ))
                    }
                    None => R_last[k],
                }
            } else {
                Matrix3::identity()
            };
            R_last[k] = R;
            // A triad's offset turns with its frame; a single marker's is the robot-side point.
            let offset = if track.len() >= 3 {
                spec.targets[order[k].0].offset
            } else {
                Vector3::zeros()
            };
            p_WJ.push(A * centroid(k, f) * scale + R * offset);
            R_WJ.push(R);
        }
    }
    let p_rest = p_WJ[..ntargets].to_vec();
    let capture = Capture {
        names,
        parent,
        frame_time: markers.frame_time,
        unit,
        up,
        p_rest,
        p_WJ,
        R_WJ,
    };
    let mapping = Mapping {
        file: spec.file.clone(),
        feet,
        foot_size: spec.foot_size,
        ankles: ankle_joints,
        targets,
    };
    Ok(MarkerCapture {
        capture,
        mapping,
        filled,
    })
}

/// The frame of three markers: x from the first to the second, z normal to their plane.
fn triad(a: Vector3<f64>, b: Vector3<f64>, c: Vector3<f64>) -> Option<Matrix3<f64>> {
    let x = b - a;
    let normal = x.cross(&(c - a));
    if x.norm() < COLLINEAR || normal.norm() < COLLINEAR * x.norm() {
        return None;
    }
    let x = x.normalize();
    let z = normal.normalize();
    Some(Matrix3::from_columns(&[x, z.cross(&x), z]))
}
