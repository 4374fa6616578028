//! Known-truth captures for the tests and the benchmark: humanoid30 moved through known joint
//! trajectories, written as BVH in the styles of common exporters.

#![allow(dead_code, non_snake_case, clippy::too_many_arguments)]

pub mod markers;

use std::fmt::Write as _;

use nalgebra::{DVector, Matrix3, Vector3};
use sot_model::dynamics::{forward_kinematics_positions, Data};
use sot_model::model::{BaseKind, JointKind, Model};

/// The humanoid model's URDF.
pub const HUMANOID30: &str = include_str!("../../../../models/humanoid30/humanoid30.urdf");

/// Loads humanoid30 with a free-flyer base.
pub fn humanoid30() -> Model {
    Model::from_urdf_str(HUMANOID30, BaseKind::FreeFlyer)
        .expect("humanoid30 loads")
        .0
}

/// How an exporter writes a BVH file.
#[derive(Clone, Copy, Debug)]
pub struct Style {
    /// The rotation channels' order, e.g. `[2, 0, 1]` for `Zrotation Xrotation Yrotation`.
    pub order: [usize; 3],
    /// Metres per file unit.
    pub unit: f64,
    /// Y up (Z forward, X left) when true, else Z up (X forward, Y left).
    pub y_up: bool,
    /// Every joint with six channels (else the root only).
    pub six_channels: bool,
    /// A namespace before each name (`mixamorig:`).
    pub prefix: &'static str,
}

/// CMU-style: inches, Y up, root 6 channels then 3, `Zrotation Yrotation Xrotation`.
pub const CMU: Style = Style {
    order: [2, 1, 0],
    unit: 0.0254,
    y_up: true,
    six_channels: false,
    prefix: "",
};
/// Mixamo-style: centimetres, Y up, `mixamorig:` names, `Zrotation Xrotation Yrotation`.
pub const MIXAMO: Style = Style {
    order: [2, 0, 1],
    unit: 0.01,
    y_up: true,
    six_channels: false,
    prefix: "mixamorig:",
};
/// Every joint with 6 channels, metres, Z up, `Xrotation Yrotation Zrotation`.
pub const SIX: Style = Style {
    order: [0, 1, 2],
    unit: 1.0,
    y_up: false,
    six_channels: true,
    prefix: "",
};

/// The capture name of each robot joint: the roles the built-in mapping follows get the
/// common names, the other joints keep the robot's.
pub fn capture_name(joint: &str) -> String {
    match joint {
        "root_joint" => "Hips",
        "l_hip_roll" => "LeftUpLeg",
        "l_knee" => "LeftLeg",
        "l_ankle_roll" => "LeftFoot",
        "r_hip_roll" => "RightUpLeg",
        "r_knee" => "RightLeg",
        "r_ankle_roll" => "RightFoot",
        "chest_pitch" => "Spine2",
        "neck_pitch" => "Head",
        "l_shoulder_pitch" => "LeftArm",
        "l_elbow" => "LeftForeArm",
        "l_wrist_pitch" => "LeftHand",
        "r_shoulder_pitch" => "RightArm",
        "r_elbow" => "RightForeArm",
        "r_wrist_pitch" => "RightHand",
        other => other,
    }
    .to_string()
}

fn axis_rotation(axis: usize, angle: f64) -> Matrix3<f64> {
    let mut a = Vector3::zeros();
    a[axis] = 1.0;
    nalgebra::Rotation3::from_scaled_axis(a * angle).into_inner()
}

/// Angles `(α, β, γ)` with `R = R_a(α) R_b(β) R_c(γ)` for the Tait–Bryan order `(a, b, c)`.
pub fn euler(R: &Matrix3<f64>, [a, b, c]: [usize; 3]) -> [f64; 3] {
    let e = if (a + 1) % 3 == b { 1.0 } else { -1.0 };
    let beta = (e * R[(a, c)]).clamp(-1.0, 1.0).asin();
    let alpha = (-e * R[(b, c)]).atan2(R[(c, c)]);
    let gamma = (-e * R[(a, b)]).atan2(R[(a, a)]);
    let back = axis_rotation(a, alpha) * axis_rotation(b, beta) * axis_rotation(c, gamma);
    assert!(
        (back - R).amax() < 1e-9,
        "Euler angles of the order {a}{b}{c} do not reproduce R"
    );
    [alpha, beta, gamma]
}

/// A known joint trajectory of humanoid30: half sitting, arms bent, every joint swinging by a
/// few tenths of a radian at its own frequency, the base swaying; (nframes) configurations
/// `dt` apart.
pub fn known_motion(model: &Model, nframes: usize, dt: f64) -> Vec<DVector<f64>> {
    let rest: &[(&str, f64)] = &[
        ("l_hip_pitch", -0.5),
        ("r_hip_pitch", -0.5),
        ("l_knee", 0.9),
        ("r_knee", 0.9),
        ("l_ankle_pitch", -0.4),
        ("r_ankle_pitch", -0.4),
        ("l_elbow", -0.9),
        ("r_elbow", -0.9),
        ("l_shoulder_roll", 0.2),
        ("r_shoulder_roll", -0.2),
    ];
    let mut out = Vec::with_capacity(nframes);
    for f in 0..nframes {
        let t = f as f64 * dt;
        let mut q = model.neutral();
        q[2] = 0.75 + 0.02 * (1.3 * t).sin();
        q[0] = 0.03 * (0.7 * t).sin();
        // A yaw and roll of the base.
        let yaw = 0.2 * (0.5 * t).sin();
        let roll = 0.05 * (0.9 * t).sin();
        let r = nalgebra::UnitQuaternion::from_euler_angles(roll, 0.0, yaw);
        q[3] = r.i;
        q[4] = r.j;
        q[5] = r.k;
        q[6] = r.w;
        for (k, joint) in model.joints().iter().enumerate().skip(2) {
            if joint.nq != 1 || joint.name.contains("gripper") || joint.name.contains("wrist") {
                continue;
            }
            let base = rest
                .iter()
                .find(|(n, _)| *n == joint.name)
                .map_or(0.0, |(_, v)| *v);
            let w = 0.6 + 0.17 * k as f64;
            let amplitude = if joint.name.contains("elbow") || joint.name.contains("knee") {
                0.3
            } else {
                0.25
            };
            let value = base + amplitude * (w * t + k as f64).sin();
            let (lo, hi) = (
                model.lower_position_limit()[joint.idx_q],
                model.upper_position_limit()[joint.idx_q],
            );
            q[joint.idx_q] = value.clamp(lo + 0.05, hi - 0.05);
        }
        out.push(q);
    }
    out
}

/// Writes the motion `qs` of `model` as a BVH file in `style`: one capture joint per moving
/// joint of the robot (its frame after its motion), named by [`capture_name`].
pub fn write_bvh(model: &Model, qs: &[DVector<f64>], dt: f64, style: Style) -> String {
    let mut data = Data::new(model);
    let mut rest = model.neutral();
    rest[2] = 0.0;
    forward_kinematics_positions(model, &mut data, &rest);
    let X_rest = data.oMi.clone();
    // p_file = B p_W.
    let B = if style.y_up {
        Matrix3::new(0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0)
    } else {
        Matrix3::identity()
    };
    let joints: Vec<usize> = (1..model.njoints())
        .filter(|&j| !matches!(model.joints()[j].kind, JointKind::Universe))
        .collect();
    let names = ["X", "Y", "Z"];
    let rotations = style
        .order
        .iter()
        .map(|&a| format!("{}rotation", names[a]))
        .collect::<Vec<_>>()
        .join(" ");
    let mut text = String::from("HIERARCHY\n");
    let children = |j: usize| -> Vec<usize> {
        joints
            .iter()
            .copied()
            .filter(|&c| model.joints()[c].parent.0 == j)
            .collect()
    };
    fn emit(
        text: &mut String,
        j: usize,
        depth: usize,
        model: &Model,
        X_rest: &[sot_model::spatial::Se3],
        B: &Matrix3<f64>,
        style: &Style,
        rotations: &str,
        children: &dyn Fn(usize) -> Vec<usize>,
    ) {
        let pad = "  ".repeat(depth);
        let keyword = if depth == 0 { "ROOT" } else { "JOINT" };
        let parent = model.joints()[j].parent.0;
        let offset = if depth == 0 {
            Vector3::zeros()
        } else {
            B * (X_rest[j].translation - X_rest[parent].translation) / style.unit
        };
        let _ = writeln!(
            text,
            "{pad}{keyword} {}{}",
            style.prefix,
            capture_name(&model.joints()[j].name)
        );
        let _ = writeln!(text, "{pad}{{");
        let _ = writeln!(text, "{pad}  OFFSET {} {} {}", offset.x, offset.y, offset.z);
        if depth == 0 || style.six_channels {
            let _ = writeln!(
                text,
                "{pad}  CHANNELS 6 Xposition Yposition Zposition {rotations}"
            );
        } else {
            let _ = writeln!(text, "{pad}  CHANNELS 3 {rotations}");
        }
        let kids = children(j);
        if kids.is_empty() {
            let _ = writeln!(
                text,
                "{pad}  End Site\n{pad}  {{\n{pad}    OFFSET 0 0 -1\n{pad}  }}"
            );
        }
        for c in kids {
            emit(
                text,
                c,
                depth + 1,
                model,
                X_rest,
                B,
                style,
                rotations,
                children,
            );
        }
        let _ = writeln!(text, "{pad}}}");
    }
    emit(
        &mut text, 1, 0, model, &X_rest, &B, &style, &rotations, &children,
    );
    let _ = writeln!(text, "MOTION\nFrames: {}\nFrame Time: {dt}", qs.len());
    // The file's joint order is the depth-first order of the emitted hierarchy.
    let mut order = Vec::new();
    fn walk(j: usize, children: &dyn Fn(usize) -> Vec<usize>, order: &mut Vec<usize>) {
        order.push(j);
        for c in children(j) {
            walk(c, children, order);
        }
    }
    walk(1, &children, &mut order);
    for q in qs {
        forward_kinematics_positions(model, &mut data, q);
        let rel = |j: usize| data.oMi[j].rotation * X_rest[j].rotation.transpose();
        let mut values = Vec::new();
        for &j in &order {
            let R_local = if j == 1 {
                rel(j)
            } else {
                rel(model.joints()[j].parent.0).transpose() * rel(j)
            };
            let R_file = B * R_local * B.transpose();
            if j == 1 || style.six_channels {
                let p = if j == 1 {
                    B * data.oMi[j].translation / style.unit
                } else {
                    B * (X_rest[j].translation - X_rest[model.joints()[j].parent.0].translation)
                        / style.unit
                };
                values.extend([p.x, p.y, p.z]);
            }
            for angle in euler(&R_file, style.order) {
                values.push(angle.to_degrees());
            }
        }
        let line: Vec<String> = values.iter().map(|v| format!("{v:.9}")).collect();
        let _ = writeln!(text, "{}", line.join(" "));
    }
    text
}

/// `min_jerk(s)` on `[0, 1]`, 0 before and 1 after.
fn smooth(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
}

/// A bump from 0 up to 1 between `t0` and `t0 + rise`, held, and back down to 0 by `t1`.
fn bump(t: f64, t0: f64, t1: f64, rise: f64) -> f64 {
    smooth((t - t0) / rise) * (1.0 - smooth((t - (t1 - rise)) / rise))
}

/// A synthetic dance of humanoid30, 33 s at `dt`: the base and the support legs still in half
/// sitting (so the feet stand where the robot stands), fast arm swings (1 Hz), a torso and head
/// turn, the right foot lifted from 15 s to 18 s and the left one from 26 s to 29 s, each
/// coming down where it lifted off.
pub fn dance_motion(model: &Model, dt: f64) -> Vec<DVector<f64>> {
    let joint =
        |name: &str| model.joints()[model.joint_id(name).expect("a humanoid30 joint").0].idx_q;
    let mut stance = model.neutral();
    for (name, value) in [
        ("l_hip_pitch", -0.5),
        ("r_hip_pitch", -0.5),
        ("l_knee", 0.9),
        ("r_knee", 0.9),
        ("l_ankle_pitch", -0.4),
        ("r_ankle_pitch", -0.4),
        ("l_elbow", -0.9),
        ("r_elbow", -0.9),
        ("l_shoulder_roll", 0.1),
        ("r_shoulder_roll", -0.1),
    ] {
        stance[joint(name)] = value;
    }
    // The base at the height that puts the half-sitting soles on the floor.
    let mut data = Data::new(model);
    forward_kinematics_positions(model, &mut data, &stance);
    let sole = model.frame_id("l_sole").expect("l_sole");
    stance[2] = -sot_model::dynamics::frame_placement(model, &data, sole)
        .translation
        .z;
    let nframes = (33.0 / dt).round() as usize + 1;
    let tau = std::f64::consts::TAU;
    (0..nframes)
        .map(|f| {
            let t = f as f64 * dt;
            let mut q = stance.clone();
            let arms = bump(t, 1.0, 9.0, 1.0) + bump(t, 19.0, 25.0, 1.0);
            let swing = (tau * 1.0 * t).sin();
            q[joint("l_shoulder_pitch")] += 0.6 * arms * swing;
            q[joint("r_shoulder_pitch")] -= 0.6 * arms * swing;
            q[joint("l_elbow")] -= 0.4 * arms * (0.5 + 0.5 * swing);
            q[joint("r_elbow")] -= 0.4 * arms * (0.5 - 0.5 * swing);
            let torso = bump(t, 8.0, 14.0, 1.0);
            q[joint("chest_yaw")] += 0.3 * torso * (tau * 0.5 * t).sin();
            q[joint("neck_yaw")] += 0.4 * torso * (tau * 0.25 * t).sin();
            q[joint("l_shoulder_roll")] += 0.3 * torso;
            q[joint("r_shoulder_roll")] -= 0.3 * torso;
            for (side, t0, t1) in [("r", 15.0, 18.0), ("l", 26.0, 29.0)] {
                let lift = bump(t, t0, t1, 1.0);
                let hip = -0.5 - 0.35 * lift;
                let knee = 0.9 + 0.7 * lift;
                q[joint(&format!("{side}_hip_pitch"))] = hip;
                q[joint(&format!("{side}_knee"))] = knee;
                // The sole stays level: hip + knee + ankle pitch = 0.
                q[joint(&format!("{side}_ankle_pitch"))] = -(hip + knee);
            }
            q
        })
        .collect()
}

/// The right leg's hip and knee pitch that put its ankle joint at `target` (world x, z), the
/// sole kept level by the ankle pitch (hip + knee + ankle = 0): Newton's method on the model's
/// kinematics, from `q`.
fn place_right_ankle(model: &Model, q: &mut DVector<f64>, target: [f64; 2]) {
    let joint = |name: &str| model.joints()[model.joint_id(name).expect("a joint").0].idx_q;
    let (hip, knee, ankle) = (
        joint("r_hip_pitch"),
        joint("r_knee"),
        joint("r_ankle_pitch"),
    );
    let ankle_joint = model.joint_id("r_ankle_pitch").expect("r_ankle_pitch");
    let mut data = Data::new(model);
    let at = |q: &DVector<f64>, data: &mut Data| {
        forward_kinematics_positions(model, data, q);
        let p = data.oMi[ankle_joint.0].translation;
        [p.x, p.z]
    };
    for _ in 0..20 {
        q[ankle] = -(q[hip] + q[knee]);
        let p = at(q, &mut data);
        let error = [target[0] - p[0], target[1] - p[1]];
        if error[0].hypot(error[1]) < 1e-10 {
            break;
        }
        let mut jacobian = [[0.0; 2]; 2];
        for (c, &index) in [hip, knee].iter().enumerate() {
            let mut moved = q.clone();
            moved[index] += 1e-7;
            moved[ankle] = -(moved[hip] + moved[knee]);
            let p1 = at(&moved, &mut data);
            jacobian[0][c] = (p1[0] - p[0]) / 1e-7;
            jacobian[1][c] = (p1[1] - p[1]) / 1e-7;
        }
        let det = jacobian[0][0] * jacobian[1][1] - jacobian[0][1] * jacobian[1][0];
        q[hip] += (jacobian[1][1] * error[0] - jacobian[0][1] * error[1]) / det;
        q[knee] += (-jacobian[1][0] * error[0] + jacobian[0][0] * error[1]) / det;
    }
    q[ankle] = -(q[hip] + q[knee]);
}

/// How far the stepping dance's right foot steps forward, and back (m).
pub const STEP_LENGTH: f64 = 0.12;

/// A synthetic dance with steps, 26 s at `dt`: the stance of [`dance_motion`], arm swings, and
/// the right foot stepping [`STEP_LENGTH`] forward (lift-off at 14 s, touch-down at 15 s, 4 cm
/// up on the way), held there, and stepping back (17 s to 18 s), the base and the left foot
/// still: two footsteps of one walk.
pub fn stepping_motion(model: &Model, dt: f64) -> Vec<DVector<f64>> {
    let mut stance = dance_motion(model, dt)[0].clone();
    let ankle_joint = model.joint_id("r_ankle_pitch").expect("r_ankle_pitch");
    let mut data = Data::new(model);
    forward_kinematics_positions(model, &mut data, &stance);
    let home = data.oMi[ankle_joint.0].translation;
    place_right_ankle(model, &mut stance, [home.x, home.z]);
    let joint =
        |name: &str| model.joints()[model.joint_id(name).expect("a humanoid30 joint").0].idx_q;
    let nframes = (26.0 / dt).round() as usize + 1;
    let tau = std::f64::consts::TAU;
    let mut q = stance.clone();
    (0..nframes)
        .map(|f| {
            let t = f as f64 * dt;
            let arms = bump(t, 1.0, 8.0, 1.0) + bump(t, 20.0, 25.0, 1.0);
            let swing = (tau * 0.8 * t).sin();
            let mut out = stance.clone();
            out[joint("l_shoulder_pitch")] += 0.5 * arms * swing;
            out[joint("r_shoulder_pitch")] -= 0.5 * arms * swing;
            // Forward from 14 s to 15 s, back from 17 s to 18 s.
            let forward = smooth(t - 14.0) - smooth(t - 17.0);
            let up = 0.04
                * ((tau * 0.5 * (t - 14.0)).sin().max(0.0)
                    * f64::from(u8::from((14.0..15.0).contains(&t)))
                    + (tau * 0.5 * (t - 17.0)).sin().max(0.0)
                        * f64::from(u8::from((17.0..18.0).contains(&t))));
            place_right_ankle(model, &mut q, [home.x + STEP_LENGTH * forward, home.z + up]);
            for name in ["r_hip_pitch", "r_knee", "r_ankle_pitch"] {
                out[joint(name)] = q[joint(name)];
            }
            out
        })
        .collect()
}
