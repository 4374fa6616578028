//! Lowering of `mocap(...)` references to the schedule's sampled trajectories.
//!
//! - `mocap("markers.csv", marker: "LHAND")`: a CSV with a header, a time column `t` (s) and
//!   three columns per marker, `LHAND:x`, `LHAND:y`, `LHAND:z` (m, world frame). The file itself
//!   is the sampled trajectory of a point task (`position`, `com`, `gaze`), with the columns of
//!   the task's axes.
//! - `mocap("dance.bvh", joint: "LeftArm")`: the joint's rotation channels, in degrees, are
//!   converted at compile time into a CSV that the schedule references with its hash, at
//!   `mocap/<file>-<hash>.<joint>.<kind>.csv` beside the schedule. For an `orientation` task,
//!   the joint's rotation `R = R_c1 R_c2 R_c3` (the channels in file order) gives the rotation
//!   vector `log(R)`; for a `posture` task of k joints, the k rotation channels give the k
//!   angles in channel order (radians).

use nalgebra::{Rotation3, Vector3};
use sot_lang::ast::{Argument, Expr, ExprKind};
use sot_lang::suggest::did_you_mean;
use sot_model::spatial::log3;
use sot_schedule::robot::content_hash;
use sot_schedule::sampled::SampledTable;
use sot_schedule::{Feature, Generator, Interpolation};

use super::bvh::{Bvh, Channel};
use super::error::LowerError;
use super::Lowerer;

/// What a `mocap(...)` call takes from its file.
enum Target<'a> {
    /// A joint of a BVH file.
    Joint(&'a str),
    /// A marker of a CSV file.
    Marker(&'a str),
}

/// The indices among `x, y, z` (or `rx, ry, rz`) of a point or rotation feature's axes.
fn axis_indices(feature: &Feature) -> Vec<usize> {
    feature.axes().map_or(vec![0, 1, 2], |axes| {
        axes.iter().map(|axis| axis.component()).collect()
    })
}

impl Lowerer<'_, '_> {
    /// Lowers `mocap(file, joint: ... | marker: ...)` for a task with `feature`, used over
    /// local times `[0, span]`.
    pub(super) fn mocap(
        &mut self,
        feature: &Feature,
        expr: &Expr,
        arguments: &[Argument],
        span: f64,
    ) -> Option<Generator> {
        let ExprKind::String(path) = &arguments.first()?.value.kind else {
            return None;
        };
        let mut target = None;
        let mut target_span = expr.span;
        for argument in arguments.iter().skip(1) {
            let (Some(key), ExprKind::String(value)) = (&argument.name, &argument.value.kind)
            else {
                continue;
            };
            target_span = argument.value.span;
            target = match key.name.as_str() {
                "joint" => Some(Target::Joint(value)),
                "marker" => Some(Target::Marker(value)),
                _ => target,
            };
        }
        // The checks require `joint:` or `marker:`.
        let target = target?;
        let bad = |reason: String, help: String, span| LowerError::BadTrajectory {
            file: path.clone(),
            reason,
            span,
            help,
        };
        let Some(file) = self.files.get(path) else {
            self.report(bad(
                "it was not loaded".to_string(),
                "check the path, relative to the piece".to_string(),
                expr.span,
            ));
            return None;
        };
        let bytes = match &file.bytes {
            Ok(bytes) => bytes.clone(),
            Err(error) => {
                let problem = bad(
                    error.clone(),
                    "check the path, relative to the piece".to_string(),
                    expr.span,
                );
                self.report(problem);
                return None;
            }
        };
        let schedule_path = file.schedule_path.clone();
        let text = String::from_utf8_lossy(&bytes).into_owned();
        let (table_path, sha256, columns, last) = match target {
            Target::Marker(marker) => {
                if !matches!(
                    feature,
                    Feature::Com { .. } | Feature::Position { .. } | Feature::Gaze { .. }
                ) {
                    self.report(LowerError::Unsupported {
                        what: format!("a marker as the reference of a `{}` task", feature.kind_name()),
                        span: expr.span,
                        help: "use a marker for a point task (`position`, `com`, `gaze`), and a BVH joint for `orientation` or `posture`".to_string(),
                    });
                    return None;
                }
                let table = match SampledTable::from_csv_str(&text, path, "t") {
                    Ok(table) => table,
                    Err(error) => {
                        self.report(bad(
                            error.to_string(),
                            "write a header with the time column `t` and the columns `NAME:x`, `NAME:y`, `NAME:z` of each marker, then one row of numbers per sample".to_string(),
                            expr.span,
                        ));
                        return None;
                    }
                };
                let markers: Vec<&str> = table
                    .names()
                    .iter()
                    .filter_map(|name| name.strip_suffix(":x"))
                    .collect();
                let wanted: Vec<String> = ["x", "y", "z"]
                    .iter()
                    .map(|axis| format!("{marker}:{axis}"))
                    .collect();
                if wanted.iter().any(|column| !table.names().contains(column)) {
                    let help = match did_you_mean(marker, markers.iter().copied()) {
                        Some(best) => format!("did you mean `{best}`?"),
                        None if markers.is_empty() => {
                            "name a marker's columns `NAME:x`, `NAME:y`, `NAME:z` in the header"
                                .to_string()
                        }
                        None => format!("the file has the markers `{}`", markers.join("`, `")),
                    };
                    self.report(bad(
                        format!("it has no marker `{marker}` (columns `{marker}:x`, `{marker}:y`, `{marker}:z`)"),
                        help,
                        target_span,
                    ));
                    return None;
                }
                let columns: Vec<String> = axis_indices(feature)
                    .into_iter()
                    .map(|index| wanted[index].clone())
                    .collect();
                let last = table
                    .column("t", path)
                    .ok()
                    .and_then(|times| times.last().copied())
                    .unwrap_or(0.0);
                (schedule_path, content_hash(&bytes), columns, last)
            }
            Target::Joint(joint) => {
                let bvh = match Bvh::parse(&text) {
                    Ok(bvh) => bvh,
                    Err(error) => {
                        let place = if error.line > 0 {
                            format!("line {}: ", error.line)
                        } else {
                            String::new()
                        };
                        self.report(bad(
                            format!("{place}{}", error.reason),
                            error.fix,
                            expr.span,
                        ));
                        return None;
                    }
                };
                let Some(found) = bvh.joint(joint) else {
                    let names = bvh.joints.iter().map(|j| j.name.as_str());
                    let help = match did_you_mean(joint, names) {
                        Some(best) => format!("did you mean `{best}`?"),
                        None => format!(
                            "the file has the joints `{}`",
                            bvh.joints
                                .iter()
                                .map(|j| j.name.as_str())
                                .collect::<Vec<_>>()
                                .join("`, `")
                        ),
                    };
                    self.report(bad(format!("it has no joint `{joint}`"), help, target_span));
                    return None;
                };
                let rotations: Vec<(usize, usize)> = found
                    .channels
                    .iter()
                    .enumerate()
                    .filter_map(|(k, channel)| match channel {
                        Channel::Rotation(axis) => Some((found.first_channel + k, *axis)),
                        Channel::Position(_) => None,
                    })
                    .collect();
                if rotations.is_empty() {
                    self.report(bad(
                        format!("joint `{joint}` has no rotation channel"),
                        "name a joint with `Xrotation`, `Yrotation` or `Zrotation` channels"
                            .to_string(),
                        target_span,
                    ));
                    return None;
                }
                let (kind, names, rows): (&str, Vec<String>, Vec<Vec<f64>>) = match feature {
                    Feature::Orientation { .. } => {
                        let axes = axis_indices(feature);
                        let rows: Vec<Vec<f64>> = bvh
                            .frames
                            .iter()
                            .map(|frame| {
                                let mut rotation = Rotation3::identity();
                                for &(index, axis) in &rotations {
                                    let unit = Vector3::ith_axis(axis);
                                    rotation *= Rotation3::from_axis_angle(
                                        &unit,
                                        frame[index].to_radians(),
                                    );
                                }
                                let log = log3(rotation.matrix());
                                axes.iter().map(|&k| log[k]).collect()
                            })
                            .collect();
                        let names = axes
                            .iter()
                            .map(|&k| format!("{joint}:{}", ["rx", "ry", "rz"][k]))
                            .collect();
                        ("orientation", names, rows)
                    }
                    Feature::Posture { joints } => {
                        if joints.len() != rotations.len() {
                            self.report(LowerError::ReferenceDimension {
                                found: super::error::components(rotations.len()),
                                expected: super::error::components(joints.len()),
                                span: expr.span,
                                help: format!(
                                    "BVH joint `{joint}` has {} rotation channels: give the posture as many robot joints, in the channels' order",
                                    rotations.len()
                                ),
                            });
                            return None;
                        }
                        let rows = bvh
                            .frames
                            .iter()
                            .map(|frame| {
                                rotations
                                    .iter()
                                    .map(|&(index, _)| frame[index].to_radians())
                                    .collect()
                            })
                            .collect();
                        let names = rotations
                            .iter()
                            .map(|&(index, _)| {
                                format!(
                                    "{joint}:{}",
                                    found.channels[index - found.first_channel].name()
                                )
                            })
                            .collect();
                        ("posture", names, rows)
                    }
                    _ => {
                        self.report(LowerError::Unsupported {
                            what: format!("a BVH joint as the reference of a `{}` task", feature.kind_name()),
                            span: expr.span,
                            help: "use a BVH joint for an `orientation` or `posture` task, and a marker file for a point".to_string(),
                        });
                        return None;
                    }
                };
                let csv = sampled_csv(&names, bvh.frame_time, &rows);
                let stem = std::path::Path::new(path)
                    .file_name()
                    .map_or_else(|| path.clone(), |name| name.to_string_lossy().into_owned());
                let source_hash = content_hash(&bytes);
                let generated = format!("mocap/{stem}-{}.{joint}.{kind}.csv", &source_hash[..8]);
                let sha256 = content_hash(csv.as_bytes());
                self.generated.insert(generated.clone(), csv.into_bytes());
                let last = (bvh.frames.len() - 1) as f64 * bvh.frame_time;
                (generated, sha256, names, last)
            }
        };
        self.check_coverage(path, last, span, expr.span);
        Some(Generator::Sampled {
            path: table_path,
            sha256,
            time_column: "t".to_string(),
            columns,
            interpolation: Interpolation::Cubic,
        })
    }
}

/// The CSV text of a sampled trajectory: a header `t,<names>` and one row per frame, with
/// numbers in their shortest round-trip form.
fn sampled_csv(names: &[String], frame_time: f64, rows: &[Vec<f64>]) -> String {
    let mut out = String::from("t");
    for name in names {
        out.push(',');
        out.push_str(name);
    }
    out.push('\n');
    for (k, row) in rows.iter().enumerate() {
        out.push_str(&format!("{}", k as f64 * frame_time));
        for value in row {
            // `+ 0.0` writes a negative zero as `0`.
            out.push_str(&format!(",{}", value + 0.0));
        }
        out.push('\n');
    }
    out
}
