//! Known-truth marker captures: markers fixed on humanoid30's bodies (single markers at joint
//! centres, triads of three on the pelvis, chest, head, feet and hands), moved with the robot
//! through a known motion that starts in the calibration pose (the neutral configuration), and
//! written as marker CSV; a human skeleton made by scaling the robot's segments.

use std::fmt::Write as _;

use nalgebra::{DVector, Vector3};
use sot_model::dynamics::{forward_kinematics_positions, frame_placement, Data};
use sot_model::model::Model;

use super::known_motion;

/// A triad in a horizontal plane of its body, centred on the body's origin (m).
const FLAT: [[f64; 3]; 3] = [[0.06, 0.0, 0.0], [-0.03, 0.05, 0.0], [-0.03, -0.05, 0.0]];
/// A triad in a vertical plane of its body, centred on the body's origin (m).
const UPRIGHT: [[f64; 3]; 3] = [[0.0, 0.0, 0.06], [0.0, 0.05, -0.03], [0.0, -0.05, -0.03]];
/// The pelvis triad, off the base's origin: its centroid is at `PELVIS_CENTROID`.
const PELVIS: [[f64; 3]; 3] = [[0.08, 0.1, 0.05], [0.08, -0.1, 0.05], [-0.1, 0.0, 0.05]];
/// The centroid of `PELVIS` in the base's frame (the mapping's offset is its opposite).
pub const PELVIS_CENTROID: [f64; 3] = [0.02, 0.0, 0.05];

/// Every marker at every frame, (nframes) of (nmarkers), metres in the robot's axes.
pub type Frames = Vec<Vec<Vector3<f64>>>;

/// Markers on one robot frame: each name with its place in the frame (m).
pub type FrameMarkers = Vec<(&'static str, [f64; 3])>;

/// The marker set: (robot frame, its markers).
pub fn marker_set() -> Vec<(&'static str, FrameMarkers)> {
    let triad = |names: [&'static str; 3], shape: [[f64; 3]; 3]| {
        names.into_iter().zip(shape).collect::<Vec<_>>()
    };
    let single = |name: &'static str| vec![(name, [0.0; 3])];
    vec![
        ("base_link", triad(["LASI", "RASI", "SACR"], PELVIS)),
        ("chest_pitch", triad(["CLAV", "LBAK", "RBAK"], UPRIGHT)),
        ("neck_pitch", triad(["FHD", "LBHD", "RBHD"], FLAT)),
        ("l_hip_roll", single("LHIP")),
        ("l_knee", single("LKNE")),
        ("l_ankle_roll", triad(["LTOE", "LANK", "LHEE"], FLAT)),
        ("r_hip_roll", single("RHIP")),
        ("r_knee", single("RKNE")),
        ("r_ankle_roll", triad(["RTOE", "RANK", "RHEE"], FLAT)),
        ("l_shoulder_pitch", single("LSHO")),
        ("l_elbow", single("LELB")),
        ("l_wrist_pitch", triad(["LFIN", "LWRA", "LWRB"], UPRIGHT)),
        ("r_shoulder_pitch", single("RSHO")),
        ("r_elbow", single("RELB")),
        ("r_wrist_pitch", triad(["RFIN", "RWRA", "RWRB"], UPRIGHT)),
    ]
}

/// The Plug-in Gait markers as the built-in mapping of humanoid30
/// (`compiler/retarget/src/mappings/humanoid30_plug_in_gait.toml`) places them: (robot frame,
/// its markers in the frame, m). Its offsets are the opposites of these centroids.
pub fn plug_in_gait_set() -> Vec<(&'static str, FrameMarkers)> {
    vec![
        (
            "base_link",
            vec![
                ("LASI", [0.08, 0.1, 0.05]),
                ("RASI", [0.08, -0.1, 0.05]),
                ("LPSI", [-0.07, 0.05, 0.07]),
                ("RPSI", [-0.07, -0.05, 0.07]),
            ],
        ),
        (
            "chest_pitch",
            vec![
                ("C7", [-0.06, 0.0, 0.26]),
                ("CLAV", [0.07, 0.0, 0.22]),
                ("STRN", [0.09, 0.0, 0.08]),
                ("T10", [-0.09, 0.0, 0.05]),
            ],
        ),
        (
            "neck_pitch",
            vec![
                ("LFHD", [0.09, 0.06, 0.12]),
                ("RFHD", [0.09, -0.06, 0.12]),
                ("LBHD", [-0.07, 0.06, 0.14]),
                ("RBHD", [-0.07, -0.06, 0.14]),
            ],
        ),
        ("l_knee", vec![("LKNE", [0.0, 0.05, 0.0])]),
        (
            "l_ankle_roll",
            vec![
                ("LANK", [0.0, 0.045, 0.0]),
                ("LHEE", [-0.07, 0.0, -0.09]),
                ("LTOE", [0.13, 0.0, -0.09]),
            ],
        ),
        ("l_shoulder_pitch", vec![("LSHO", [0.0, 0.0, 0.05])]),
        ("l_elbow", vec![("LELB", [0.0, 0.04, 0.0])]),
        (
            "l_wrist_pitch",
            vec![
                ("LWRA", [0.025, 0.0, 0.0]),
                ("LWRB", [-0.025, 0.0, 0.0]),
                ("LFIN", [0.0, 0.01, -0.07]),
            ],
        ),
        ("r_knee", vec![("RKNE", [0.0, -0.05, 0.0])]),
        (
            "r_ankle_roll",
            vec![
                ("RANK", [0.0, -0.045, 0.0]),
                ("RHEE", [-0.07, 0.0, -0.09]),
                ("RTOE", [0.13, 0.0, -0.09]),
            ],
        ),
        ("r_shoulder_pitch", vec![("RSHO", [0.0, 0.0, 0.05])]),
        ("r_elbow", vec![("RELB", [0.0, -0.04, 0.0])]),
        (
            "r_wrist_pitch",
            vec![
                ("RWRA", [0.025, 0.0, 0.0]),
                ("RWRB", [-0.025, 0.0, 0.0]),
                ("RFIN", [0.0, -0.01, -0.07]),
            ],
        ),
    ]
}

/// The mapping of the marker set onto humanoid30, as a user writes it.
pub fn marker_mapping() -> String {
    let mut text = String::from(
        "# humanoid30 from the marker set of the tests\nrobot = \"humanoid30\"\n\n[feet]\nleft = \"l_sole\"\nright = \"r_sole\"\nsize = [0.23, 0.13]\n",
    );
    for (frame, markers) in marker_set() {
        let names: Vec<String> = markers.iter().map(|(n, _)| format!("\"{n}\"")).collect();
        let _ = write!(text, "\n[[target]]\nframe = \"{frame}\"\n");
        if names.len() == 1 {
            let _ = writeln!(text, "marker = {}", names[0]);
        } else {
            let _ = writeln!(text, "markers = [{}]", names.join(", "));
        }
        let (position, orientation) = match frame {
            "base_link" => (1.0, 1.0),
            "chest_pitch" | "neck_pitch" => (0.0, 0.5),
            f if f.contains("ankle") => (2.0, 0.5),
            f if f.contains("wrist") => (1.0, 1.0),
            f if f.contains("shoulder") => (0.5, 0.0),
            _ => (1.0, 0.0),
        };
        if position > 0.0 {
            let _ = writeln!(text, "position = {position:.1}");
        }
        if orientation > 0.0 {
            let _ = writeln!(text, "orientation = {orientation:.1}");
        }
        if frame == "base_link" {
            let c = PELVIS_CENTROID;
            let _ = writeln!(text, "offset = [{}, {}, {}]", -c[0], -c[1], -c[2]);
        }
    }
    text
}

/// `min_jerk(s)` on `[0, 1]`.
fn smooth(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
}

/// The known motion of a marker capture, (nframes) configurations `dt` apart: the calibration
/// pose (neutral, soles on the floor) held for 0.2 s, blended over 1 s into [`known_motion`],
/// with the wrists turning too (the hand triads see them).
pub fn marker_motion(model: &Model, nframes: usize, dt: f64) -> Vec<DVector<f64>> {
    let mut neutral = model.neutral();
    let mut data = Data::new(model);
    forward_kinematics_positions(model, &mut data, &neutral);
    let sole = model.frame_id("l_sole").expect("l_sole");
    neutral[2] = -frame_placement(model, &data, sole).translation.z;
    let moving = known_motion(model, nframes, dt);
    let wrists: Vec<usize> = model
        .joints()
        .iter()
        .filter(|j| j.nq == 1 && j.name.contains("wrist"))
        .map(|j| j.idx_q)
        .collect();
    moving
        .into_iter()
        .enumerate()
        .map(|(f, mut target)| {
            let t = f as f64 * dt;
            for (k, &i) in wrists.iter().enumerate() {
                target[i] = 0.3 * (1.1 * t + k as f64).sin();
            }
            let s = smooth((t - 0.2) / 1.0);
            let mut q = &neutral + (&target - &neutral) * s;
            let norm = q.fixed_rows::<4>(3).norm();
            for k in 3..7 {
                q[k] /= norm;
            }
            q
        })
        .collect()
}

/// The markers of `qs` on `model` (nframes × nmarkers), in metres and the robot's axes.
pub fn markers_of(model: &Model, qs: &[DVector<f64>]) -> (Vec<String>, Frames) {
    markers_of_set(model, qs, &marker_set())
}

/// The markers of `set` on the model moved through `qs`: their names, and every marker at every
/// frame.
pub fn markers_of_set(
    model: &Model,
    qs: &[DVector<f64>],
    set: &[(&'static str, FrameMarkers)],
) -> (Vec<String>, Frames) {
    let names = set
        .iter()
        .flat_map(|(_, m)| m.iter().map(|(n, _)| n.to_string()))
        .collect();
    let mut data = Data::new(model);
    let frames = qs
        .iter()
        .map(|q| {
            forward_kinematics_positions(model, &mut data, q);
            set.iter()
                .flat_map(|(frame, markers)| {
                    let X = frame_placement(model, &data, model.frame_id(frame).expect("frame"));
                    markers
                        .iter()
                        .map(move |(_, p)| X.translation + X.rotation * Vector3::from(*p))
                })
                .collect()
        })
        .collect();
    (names, frames)
}

/// How a marker CSV is written: the unit's metres and name, and Y up (Z forward, X left)
/// instead of Z up.
#[derive(Clone, Copy, Debug)]
pub struct CsvStyle {
    /// Metres per unit.
    pub unit: f64,
    /// The unit's name in the header, or none.
    pub unit_name: Option<&'static str>,
    /// Y up.
    pub y_up: bool,
}

/// Writes markers as a marker CSV (`frames` are nframes × nmarkers in the robot's axes).
pub fn write_csv(
    names: &[String],
    frames: &[Vec<Vector3<f64>>],
    dt: f64,
    style: CsvStyle,
) -> String {
    let unit = style.unit_name.map_or(String::new(), |u| format!(" [{u}]"));
    let mut text = String::from("# known-truth markers of humanoid30\ntime");
    for n in names {
        for a in ["x", "y", "z"] {
            let _ = write!(text, ",{n}_{a}{unit}");
        }
    }
    text.push('\n');
    for (f, frame) in frames.iter().enumerate() {
        let _ = write!(text, "{:.6}", f as f64 * dt);
        for p in frame {
            let v = if style.y_up {
                Vector3::new(p.y, p.z, p.x)
            } else {
                *p
            } / style.unit;
            let _ = write!(text, ",{:.7},{:.7},{:.7}", v.x, v.y, v.z);
        }
        text.push('\n');
    }
    text
}

/// The factor by which the human's segment containing a robot joint's origin is longer than
/// the robot's: hips, thighs, shins, torso (with neck and shoulders), upper arms, forearms.
pub fn human_factor(joint: &str) -> f64 {
    let j = joint.trim_start_matches("l_").trim_start_matches("r_");
    match j {
        "hip_yaw" | "hip_roll" => 1.2,
        "hip_pitch" | "knee" => 1.15,
        "ankle_pitch" | "ankle_roll" => 1.1,
        "chest_yaw" | "chest_pitch" | "neck_yaw" | "neck_pitch" | "shoulder_pitch" => 0.9,
        "shoulder_roll" | "shoulder_yaw" | "elbow" => 1.25,
        "wrist_yaw" | "wrist_pitch" => 1.05,
        _ => 1.0,
    }
}

/// humanoid30's URDF with every joint's origin scaled by [`human_factor`]: a skeleton of other
/// proportions with the same joints.
pub fn human_urdf(urdf: &str) -> String {
    let mut out = String::new();
    let mut rest = urdf;
    while let Some(start) = rest.find("<joint name=\"") {
        let (before, after) = rest.split_at(start);
        out.push_str(before);
        let end = after
            .find("</joint>")
            .map_or(after.len(), |e| e + "</joint>".len());
        let (element, tail) = after.split_at(end);
        let name = &element["<joint name=\"".len()..];
        let name = &name[..name.find('"').unwrap_or(0)];
        let k = human_factor(name);
        let scaled = match element.find("<origin xyz=\"") {
            Some(o) => {
                let from = o + "<origin xyz=\"".len();
                let to = from + element[from..].find('"').unwrap_or(0);
                let values: Vec<String> = element[from..to]
                    .split_whitespace()
                    .map(|v| format!("{}", v.parse::<f64>().expect("a number") * k))
                    .collect();
                format!("{}{}{}", &element[..from], values.join(" "), &element[to..])
            }
            None => element.to_string(),
        };
        out.push_str(&scaled);
        rest = tail;
    }
    out.push_str(rest);
    out
}

/// A marker take of the synthetic dance, (nframes) configurations `dt` apart: the calibration
/// pose held 0.2 s, a 1 s blend into the dance's pose at 13 s with the soles kept where the
/// dance has them, then the dance from 13 s to 19.5 s (arms swinging, the right foot lifted
/// from 15 s to 18 s).
pub fn marker_dance(model: &Model, dt: f64) -> Vec<DVector<f64>> {
    let dance = super::dance_motion(model, dt);
    let start = (13.0 / dt).round() as usize;
    let end = (19.5 / dt).round() as usize;
    let soles = [
        model.frame_id("l_sole").expect("l_sole"),
        model.frame_id("r_sole").expect("r_sole"),
    ];
    let mut data = Data::new(model);
    let middle = |data: &mut Data, q: &DVector<f64>| {
        forward_kinematics_positions(model, data, q);
        let [l, r] = soles.map(|s| frame_placement(model, data, s).translation);
        Vector3::new((l.x + r.x) / 2.0, (l.y + r.y) / 2.0, l.z.min(r.z))
    };
    let target = dance[start].clone();
    let planted = middle(&mut data, &target);
    let neutral = model.neutral();
    let blend = (1.2 / dt).round() as usize;
    let mut out: Vec<DVector<f64>> = (0..blend)
        .map(|f| {
            let s = smooth((f as f64 * dt - 0.2) / 1.0);
            let mut q = &neutral + (&target - &neutral) * s;
            for k in 0..3 {
                q[k] = 0.0;
            }
            for k in 3..7 {
                q[k] = neutral[k];
            }
            let at = middle(&mut data, &q);
            for k in 0..3 {
                q[k] = planted[k] - at[k];
            }
            q
        })
        .collect();
    out.extend(dance[start..=end].iter().cloned());
    out
}
