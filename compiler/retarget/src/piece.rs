//! The written piece (seed III-E): `dance.sot` with the posture trajectory at the lowest level in
//! double support and no CoM task there; for each single support, the CoM driven over the
//! support foot and back by minimum-jerk splines and the free foot's placement tracked; for each
//! stretch of steps, a `walk` of the captured footsteps (each relative to the support foot),
//! planned by the walking pattern generator; limits and levels as the seed's Fig. 3. Stretches
//! with a flight, or too close to the last support change for a lift's CoM move or a walk's
//! preview, are kept in double support and listed. Returns the text of every file; the CLI
//! writes them.

use std::fmt::Write as _;

use nalgebra::{DVector, Vector3};
use sot_model::model::{JointKind, Model};

use crate::contacts::Support;
use crate::mapping::Mapping;
use crate::quality::Quality;

/// The time from the start posture to the capture's first frame (s): slow enough for the
/// balance controller (a whole-body move of up to a radian in 2 s).
pub const LEAD_IN: f64 = 2.0;
/// The time the last frame is held before the piece ends (s).
pub const HOLD: f64 = 1.0;
/// The CoM's move over the support foot before a lift, at most (s), and back after it.
const COM_SHIFT: f64 = 1.5;
/// The CoM arrives over the support foot this long before the lift (s), so that its
/// dynamics have settled when the other foot lets go.
const COM_SETTLE: f64 = 0.3;
/// The shortest CoM move that a lift can follow (s); a shorter double support before a lift
/// keeps the foot down.
const SHORTEST_COM_SHIFT: f64 = 0.9;
/// The blend of a task inserted or removed and of a contact released (s).
const BLEND: f64 = 0.1;
/// The gap between two transitions of one task (s): the piece's times are printed to the
/// millisecond, and transitions that touch may overlap by a rounding error.
const GAP: f64 = 0.05;
/// A foot that comes down within this distance (m) and yaw (rad) of where it lifted off makes
/// a lift, not a step.
const SAME_FOOTPRINT: (f64, f64) = (0.05, 0.15);
/// Steps whose lift-off comes within this long (s) of the previous touch-down make one walk: a
/// walk of its own would need its preview's lead and settling (over 4 s) between them.
const WALK_PAUSE: f64 = 3.0;
/// The walking pattern generator's preview lead (s): the CoM starts moving this long before
/// the ZMP does (`docs/walking.md`), and its settling after the last step.
const WALK_PREVIEW: f64 = 1.6;
/// The shortest single and double supports a walk takes (s, E0533).
const WALK_MIN_SUPPORT: (f64, f64) = (0.3, 0.1);
/// The feet of a walk stay apart by this share of a sole's width, each on its side (E0532).
const WALK_FEET_APART: f64 = 0.75;

/// Where the piece finds the robot, relative to the output directory.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotPaths {
    /// The URDF.
    pub urdf: String,
    /// The SRDF, if the start posture is one of its states.
    pub srdf: Option<String>,
    /// The start posture's name in the SRDF.
    pub start: Option<String>,
}

/// A stretch that the piece does not perform as captured.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Kept {
    /// From (s, capture time).
    pub from: f64,
    /// To (s, capture time).
    pub to: f64,
    /// What the capture does there, and what the piece does instead.
    pub reason: String,
}

/// The files of a piece.
#[derive(Clone, Debug, PartialEq)]
pub struct Written {
    /// Each file's name (relative to the output directory) and text, the piece first.
    pub files: Vec<(String, String)>,
    /// The stretches kept in double support.
    pub kept: Vec<Kept>,
    /// The single supports the piece performs (side, from, to; capture time).
    pub lifts: Vec<(String, f64, f64)>,
    /// The walks the piece performs: each step's foot, lift-off and touch-down (capture time).
    pub walks: Vec<Vec<(String, f64, f64)>>,
}

struct Lift {
    side: usize,
    start: usize,
    end: usize,
}

/// A captured step: a foot that comes down elsewhere while the other supports.
#[derive(Clone, Copy)]
struct Step {
    side: usize,
    start: usize,
    end: usize,
    /// Where it lands, relative to the support foot's captured footprint: (dx, dy, yaw).
    relative: (f64, f64, f64),
}

/// A footprint on the floor: position and yaw.
#[derive(Clone, Copy)]
struct Footprint {
    x: f64,
    y: f64,
    yaw: f64,
}

impl Footprint {
    /// The footprint at `(dx, dy)` in this one's frame, turned by `yaw`.
    fn then(self, (dx, dy, yaw): (f64, f64, f64)) -> Footprint {
        let (sin, cos) = self.yaw.sin_cos();
        Footprint {
            x: self.x + cos * dx - sin * dy,
            y: self.y + sin * dx + cos * dy,
            yaw: self.yaw + yaw,
        }
    }
}

/// A planned walk of the written piece.
struct Walk {
    steps: Vec<Step>,
    /// When the `walk` action starts, and when the walk ends (piece time).
    start: f64,
    end: f64,
    single_support: f64,
    double_support: f64,
}

/// One event of the timeline, in the capture's order.
enum Event {
    Lift(Lift),
    Walk(Vec<Step>),
}

/// `min_jerk(s) = 10 s³ - 15 s⁴ + 6 s⁵` on `[0, 1]`.
fn min_jerk(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
}

/// `t` to the millisecond.
fn millis(t: f64) -> f64 {
    (t * 1000.0).round() / 1000.0
}

fn seconds(t: f64) -> String {
    let text = format!("{t:.3}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    format!("{text} s")
}

/// Writes the piece for the retargeted trajectory `q` (frames `dt` apart, each nq), starting at
/// `q_start` (nq, the start posture) with the soles at `nominal_soles` (left, right; where the
/// robot stands at the start). `source` names the capture in the piece's comments.
#[allow(clippy::too_many_arguments)]
pub fn write(
    model: &Model,
    mapping: &Mapping,
    q: &[DVector<f64>],
    dt: f64,
    quality: &Quality,
    q_start: &DVector<f64>,
    nominal_soles: [Vector3<f64>; 2],
    robot: &RobotPaths,
    source: &str,
) -> Written {
    let nframes = q.len();
    let time = |f: usize| f as f64 * dt;
    let sides = ["left", "right"];
    let mut kept = Vec::new();
    let mut lifts = Vec::new();
    let mut steps: Vec<Step> = Vec::new();
    for side in 0..2 {
        let phases: &[Support] = &quality.supports[side];
        let other = &quality.supports[1 - side];
        let first = phases.first().map_or(nframes, |p| p.start);
        if first > 0 {
            kept.push(Kept {
                from: 0.0,
                to: time(first.min(nframes.saturating_sub(1))),
                reason: format!(
                    "the {} foot is not in support at the start; it stays down",
                    sides[side]
                ),
            });
        }
        if let Some(last) = phases.last() {
            if last.end + 1 < nframes {
                kept.push(Kept {
                    from: time(last.end + 1),
                    to: time(nframes - 1),
                    reason: format!(
                        "the {} foot is not in support at the end; it stays down",
                        sides[side]
                    ),
                });
            }
        }
        for pair in phases.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let (start, end) = (a.end + 1, b.start);
            let moved = ((a.position[0] - b.position[0]).powi(2)
                + (a.position[1] - b.position[1]).powi(2))
            .sqrt();
            let turned = (a.yaw - b.yaw).sin().abs();
            let other_down = other.iter().any(|p| p.start <= start && end <= p.end);
            if !other_down {
                kept.push(Kept {
                    from: time(start),
                    to: time(end),
                    reason: "no foot is in support (a flight); both feet stay down".to_string(),
                });
            } else if moved > SAME_FOOTPRINT.0 || turned > SAME_FOOTPRINT.1 {
                // The landing in the frame of the support foot's captured footprint.
                let support = other
                    .iter()
                    .find(|p| p.start <= start && end <= p.end)
                    .expect("the other foot is down");
                let (sin, cos) = support.yaw.sin_cos();
                let (ex, ey) = (
                    b.position[0] - support.position[0],
                    b.position[1] - support.position[1],
                );
                let relative = (
                    cos * ex + sin * ey,
                    -sin * ex + cos * ey,
                    (b.yaw - support.yaw + std::f64::consts::PI)
                        .rem_euclid(2.0 * std::f64::consts::PI)
                        - std::f64::consts::PI,
                );
                let side_sign = if side == 0 { 1.0 } else { -1.0 };
                if relative.1 * side_sign < WALK_FEET_APART * mapping.foot_size[1] {
                    kept.push(Kept {
                        from: time(start),
                        to: time(end),
                        reason: format!(
                            "the {} foot steps to {:.0} mm beside the other, closer than a walk's feet may be; it stays down",
                            sides[side],
                            relative.1.abs() * 1000.0
                        ),
                    });
                } else {
                    steps.push(Step {
                        side,
                        start,
                        end,
                        relative,
                    });
                }
            } else {
                lifts.push(Lift { side, start, end });
            }
        }
    }
    // Steps close in time make one walk.
    steps.sort_by_key(|step| step.start);
    let mut events: Vec<Event> = lifts.into_iter().map(Event::Lift).collect();
    let mut group: Vec<Step> = Vec::new();
    for step in steps {
        if let Some(last) = group.last() {
            if time(step.start) - time(last.end) > WALK_PAUSE || step.start <= last.end {
                events.push(Event::Walk(std::mem::take(&mut group)));
            }
        }
        group.push(step);
    }
    if !group.is_empty() {
        events.push(Event::Walk(group));
    }
    events.sort_by_key(|event| match event {
        Event::Lift(lift) => lift.start,
        Event::Walk(steps) => steps[0].start,
    });
    // Each lift needs its CoM move before it, and each walk its preview, after the previous
    // lift's return or walk's settling.
    let mut accepted: Vec<(Lift, f64)> = Vec::new();
    let mut walks: Vec<Walk> = Vec::new();
    let mut free_from = 0.0;
    for event in events {
        match event {
            Event::Lift(lift) => {
                let t1 = millis(LEAD_IN + time(lift.start));
                let t2 = millis(LEAD_IN + time(lift.end));
                let shift_start = millis((t1 - COM_SHIFT).max(free_from));
                if t1 - shift_start < SHORTEST_COM_SHIFT || t2 - t1 < 3.0 * BLEND + GAP {
                    kept.push(Kept {
                        from: time(lift.start),
                        to: time(lift.end),
                        reason: format!(
                            "the {} foot lifts too soon after the last support change for the CoM to move over the other foot; it stays down",
                            sides[lift.side]
                        ),
                    });
                    continue;
                }
                free_from = t2 + COM_SHIFT + 2.0 * BLEND + 2.0 * GAP;
                accepted.push((lift, shift_start));
            }
            Event::Walk(steps) => {
                let n = steps.len();
                let single_support = millis(
                    (steps
                        .iter()
                        .map(|s| time(s.end) - time(s.start))
                        .sum::<f64>()
                        / n as f64)
                        .max(WALK_MIN_SUPPORT.0),
                );
                let double_support = if n > 1 {
                    millis(
                        (steps
                            .windows(2)
                            .map(|w| time(w[1].start) - time(w[0].end))
                            .sum::<f64>()
                            / (n - 1) as f64)
                            .max(WALK_MIN_SUPPORT.1),
                    )
                } else {
                    0.2
                };
                let transfer = (2.0 * double_support).max(0.5);
                let start = millis(LEAD_IN + time(steps[0].start) - WALK_PREVIEW - transfer);
                let end = start
                    + WALK_PREVIEW
                    + transfer
                    + n as f64 * single_support
                    + (n - 1) as f64 * double_support
                    + transfer
                    + WALK_PREVIEW;
                // The walk's tasks come in before it starts.
                if start - 2.0 * BLEND - GAP < free_from.max(BLEND) {
                    kept.push(Kept {
                        from: time(steps[0].start),
                        to: time(steps[n - 1].end),
                        reason: format!(
                            "{n} step{} too soon after the start or the last support change for a walk's {} preview; the feet stay down",
                            if n == 1 { " comes" } else { "s come" },
                            seconds(WALK_PREVIEW)
                        ),
                    });
                    continue;
                }
                free_from = end + 2.0 * BLEND + 2.0 * GAP;
                walks.push(Walk {
                    steps,
                    start,
                    end,
                    single_support,
                    double_support,
                });
            }
        }
    }
    kept.sort_by(|a, b| a.from.total_cmp(&b.from));

    let joints: Vec<&sot_model::model::Joint> = model
        .joints()
        .iter()
        .skip(1)
        .filter(|j| j.nq == 1 && !matches!(j.kind, JointKind::FreeFlyer))
        .collect();
    let mut files = Vec::new();
    // The posture trajectory: lead-in from the start posture, the capture, the hold.
    let mut csv = String::from("t");
    for j in &joints {
        csv.push(',');
        csv.push_str(&j.name);
    }
    csv.push('\n');
    let lead_samples = (LEAD_IN / dt).round() as usize;
    let hold_samples = (HOLD / dt).round() as usize;
    let empty = DVector::zeros(model.nq());
    let q0 = q.first().unwrap_or(&empty);
    let q_last = q.last().unwrap_or(&empty);
    let row = |csv: &mut String, t: f64, value: &dyn Fn(usize) -> f64| {
        let _ = write!(csv, "{t:.6}");
        for j in &joints {
            let _ = write!(csv, ",{:.6}", value(j.idx_q));
        }
        csv.push('\n');
    };
    for k in 0..lead_samples {
        let s = min_jerk(k as f64 / lead_samples as f64);
        row(&mut csv, k as f64 * dt, &|i| {
            q_start[i] + s * (q0[i] - q_start[i])
        });
    }
    for (f, qf) in q.iter().enumerate() {
        row(&mut csv, LEAD_IN + time(f), &|i| qf[i]);
    }
    let captured_end = LEAD_IN + time(nframes.saturating_sub(1));
    // The piece ends after the hold, and after the last walk has settled.
    let end = millis(
        (captured_end + HOLD).max(
            walks
                .last()
                .map_or(0.0, |w| w.end + 2.0 * BLEND + 3.0 * GAP),
        ),
    );
    let hold_samples = hold_samples.max(((end - captured_end) / dt).ceil() as usize);
    for k in 1..=hold_samples {
        // The last row past the end, so that the file covers the whole piece.
        let t = if k == hold_samples {
            end + GAP
        } else {
            LEAD_IN + time(nframes.saturating_sub(1)) + k as f64 * dt
        };
        row(&mut csv, t, &|i| q_last[i]);
    }
    files.push(("posture.csv".to_string(), csv));

    let contact_names = ["left_foot", "right_foot"];
    let sole_frames = ["lsole", "rsole"];
    let foot_tasks = ["lfoot", "rfoot"];
    let flat_tasks = ["lfoot_flat", "rfoot_flat"];
    let mut timeline = String::new();
    let _ = writeln!(
        timeline,
        "    at 0 s: contact left_foot, right_foot; stack dance"
    );
    let mut used = [false; 2];
    // Where each sole stands in the piece: the nominal stance, then where each walk leaves it.
    let mut feet = [0, 1].map(|side| Footprint {
        x: nominal_soles[side].x,
        y: nominal_soles[side].y,
        yaw: 0.0,
    });
    // The timeline's entries of each lift and walk, with their time, merged in order below.
    let mut chunks: Vec<(f64, String)> = Vec::new();
    let mut next_walk = 0;
    for (n, (lift, shift_start)) in accepted.iter().enumerate() {
        while next_walk < walks.len() && walks[next_walk].start < *shift_start {
            chunks.push(write_walk(&walks[next_walk], &mut feet, time, sides));
            next_walk += 1;
        }
        let mut timeline = String::new();
        let (s, o) = (lift.side, 1 - lift.side);
        used[s] = true;
        let t1 = millis(LEAD_IN + time(lift.start));
        let t2 = millis(LEAD_IN + time(lift.end));
        // The free sole's path: where it stands in the piece plus the capture's displacement
        // since the track starts, with the displacement between then and touch-down blended
        // out, so that it starts where it stands and lands where it lifted off.
        let track = t1 + BLEND + GAP;
        let (a, b) = (lift.start, lift.end);
        let soles = &quality.soles[s];
        let mut path = String::from("t,x,y,z\n");
        let span = t2 - track;
        // The capture's frame when the track starts: the path is its displacement from there.
        let first = (((track - LEAD_IN) / dt).round().max(0.0) as usize).clamp(a, b);
        let samples = (span / dt).ceil().max(1.0) as usize;
        for k in 0..=samples {
            // The last sample past the span and its removal blend, holding the landing, so that the file
            // covers the span whatever the rounding of the piece's printed times.
            let local = if k == samples {
                span + BLEND + GAP
            } else {
                k as f64 * dt
            };
            let f = (first + k).min(b);
            let blend = min_jerk(local / span);
            let d = soles[f] - soles[first] - blend * (soles[b] - soles[first]);
            let p = Vector3::new(feet[s].x, feet[s].y, nominal_soles[s].z) + d;
            let _ = writeln!(
                path,
                "{local:.6},{:.6},{:.6},{:.6}",
                p.x,
                p.y,
                p.z.max(nominal_soles[s].z)
            );
        }
        let file = format!("{}_sole_{}.csv", sides[s], n + 1);
        let _ = writeln!(
            timeline,
            "    # single support on the {} foot, capture {} to {}",
            sides[o],
            seconds(time(a)),
            seconds(time(b))
        );
        let _ = writeln!(
            timeline,
            "    at {}: insert com before posture over {}",
            seconds(*shift_start),
            seconds(2.0 * BLEND)
        );
        let _ = writeln!(
            timeline,
            "    from {} to {}: com follows spline min_jerk {{ 0 s: initial, {}: above({}) }}",
            seconds(shift_start + 2.0 * BLEND + GAP),
            seconds(t1 - COM_SETTLE),
            seconds(t1 - COM_SETTLE - shift_start - 2.0 * BLEND - GAP),
            contact_names[o]
        );
        let _ = writeln!(
            timeline,
            "    at {}: release {} over {}; insert {} before posture over {}; insert {} with {} over {}",
            seconds(t1),
            contact_names[s],
            seconds(BLEND),
            foot_tasks[s],
            seconds(BLEND),
            flat_tasks[s],
            foot_tasks[s],
            seconds(BLEND)
        );
        let _ = writeln!(
            timeline,
            "    from {} to {}: {} follows track(\"{file}\", columns: [\"x\", \"y\", \"z\"], time: \"t\")",
            seconds(track),
            seconds(t2),
            foot_tasks[s]
        );
        let _ = writeln!(
            timeline,
            "    at {}: contact {}; remove {} over {}; remove {} over {}",
            seconds(t2),
            contact_names[s],
            foot_tasks[s],
            seconds(BLEND),
            flat_tasks[s],
            seconds(BLEND)
        );
        let _ = writeln!(
            timeline,
            "    from {} to {}: com follows spline min_jerk {{ 0 s: initial, {}: above(left_foot, right_foot) }}",
            seconds(t2 + BLEND + GAP),
            seconds(t2 + COM_SHIFT),
            seconds(COM_SHIFT - BLEND - GAP)
        );
        let _ = writeln!(
            timeline,
            "    at {}: remove com over {}",
            seconds(t2 + COM_SHIFT + GAP),
            seconds(2.0 * BLEND)
        );
        files.push((file, path));
        chunks.push((*shift_start, timeline));
    }
    for walk in &walks[next_walk..] {
        chunks.push(write_walk(walk, &mut feet, time, sides));
    }
    chunks.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (_, chunk) in &chunks {
        timeline.push_str(chunk);
    }
    let _ = writeln!(timeline, "    at {}: end", seconds(end));

    let mut piece = String::new();
    let _ = writeln!(
        piece,
        "## Retargeted from the capture `{source}` by `sotc retarget` (seed III-B to III-E)."
    );
    let _ = writeln!(
        piece,
        "## Double support: the posture task at the lowest level tracks the retargeted joints"
    );
    let _ = writeln!(
        piece,
        "## (`posture.csv`), with no CoM task. Single support: the CoM moves over the support foot"
    );
    let _ = writeln!(piece, "## and back (minimum-jerk splines) and the free sole follows the capture (`*_sole_*.csv`).");
    if !walks.is_empty() {
        let _ = writeln!(
            piece,
            "## Stepping: a walk of the captured footsteps, planned by ZMP preview control; it starts its"
        );
        let _ = writeln!(
            piece,
            "## preview ({} and the transfer to the support foot) before the first lift-off.",
            seconds(WALK_PREVIEW)
        );
    }
    let _ = writeln!(
        piece,
        "## The first {} move from the start posture to the capture's first frame.",
        seconds(LEAD_IN)
    );
    for k in &kept {
        let _ = writeln!(
            piece,
            "## Not as captured, {} to {}: {}.",
            seconds(k.from),
            seconds(k.to),
            k.reason
        );
    }
    piece.push('\n');
    let _ = writeln!(piece, "robot rb = urdf \"{}\" {{", robot.urdf);
    let _ = writeln!(piece, "    base: free_flyer,");
    if let (Some(srdf), Some(start)) = (&robot.srdf, &robot.start) {
        let _ = writeln!(piece, "    srdf: \"{srdf}\",");
        let _ = writeln!(piece, "    start: \"{start}\",");
    }
    let _ = writeln!(piece, "}}\n");
    for side in 0..2 {
        let name = &model.frames()[mapping.feet[side].0].name;
        let _ = writeln!(piece, "frame {} = rb.frame(\"{name}\")", sole_frames[side]);
    }
    piece.push('\n');
    let [length, width] = mapping.foot_size;
    for side in 0..2 {
        let _ = writeln!(
            piece,
            "contact {} = plane({}) {{ size: {} cm x {} cm, friction: 0.7, normal_force: 10 N .. 900 N }}",
            contact_names[side],
            sole_frames[side],
            fmt_number(length * 100.0),
            fmt_number(width * 100.0)
        );
    }
    piece.push('\n');
    let names: Vec<String> = joints.iter().map(|j| format!("\"{}\"", j.name)).collect();
    let _ = writeln!(
        piece,
        "## The retargeted joints, the capture's first frame at {}.",
        seconds(LEAD_IN)
    );
    let _ = writeln!(
        piece,
        "task posture = posture(rb.joints) {{ kp: 60, ref: track(\"posture.csv\", columns: [{}], time: \"t\") }}",
        names.join(", ")
    );
    let _ = writeln!(piece, "## Damps the angular momentum that the posture's conflicts with the contacts would create.");
    let _ = writeln!(piece, "task momentum = angular_momentum() {{ kp: 5 }}");
    if !accepted.is_empty() || !walks.is_empty() {
        let _ = writeln!(piece, "task com = com(axes: xy) {{ kp: 30, ref: initial }}");
    }
    if !walks.is_empty() {
        let _ = writeln!(
            piece,
            "## The soles' placements a walk flies and holds (inserted by the timeline)."
        );
        for side in 0..2 {
            let _ = writeln!(
                piece,
                "task {} = placement({}) {{ kp: 100, ref: initial }}",
                STEP_TASKS[side], sole_frames[side]
            );
        }
    }
    for side in 0..2 {
        if used[side] {
            let _ = writeln!(
                piece,
                "task {} = position({}) {{ kp: 100, ref: initial }}",
                foot_tasks[side], sole_frames[side]
            );
            let _ = writeln!(
                piece,
                "task {} = orientation({}) {{ kp: 100, ref: initial }}",
                flat_tasks[side], sole_frames[side]
            );
        }
    }
    piece.push('\n');
    let _ = writeln!(piece, "limit joints = joint_position within urdf");
    let _ = writeln!(piece, "limit speed = joint_velocity within urdf");
    let _ = writeln!(piece, "limit torque = torque within urdf\n");
    let _ = writeln!(
        piece,
        "## The levels of the seed's Fig. 3: the contacts (implicit), the limits, the CoM and the"
    );
    let _ = writeln!(
        piece,
        "## free foot when a foot is lifted (inserted by the timeline), the posture."
    );
    let _ = writeln!(piece, "stack dance {{");
    let _ = writeln!(piece, "    level joints, speed, torque");
    let _ = writeln!(piece, "    level posture, momentum weight 0.1");
    let _ = writeln!(piece, "}}\n");
    let _ = writeln!(piece, "timeline {{");
    piece.push_str(&timeline);
    let _ = writeln!(piece, "}}");
    let piece = sot_lang::format::format_source(&piece).unwrap_or(piece);
    files.insert(0, ("dance.sot".to_string(), piece));
    let lifts = accepted
        .iter()
        .map(|(l, _)| (sides[l.side].to_string(), time(l.start), time(l.end)))
        .collect();
    let walks = walks
        .iter()
        .map(|w| {
            w.steps
                .iter()
                .map(|s| (sides[s.side].to_string(), time(s.start), time(s.end)))
                .collect()
        })
        .collect();
    Written {
        files,
        kept,
        lifts,
        walks,
    }
}

/// The placement tasks a walk's feet fly, left and right.
const STEP_TASKS: [&str; 2] = ["lstep", "rstep"];

/// A length in metres to the millimetre.
fn metres(x: f64) -> String {
    let text = format!("{x:.3}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    let text = if text == "-0" { "0" } else { text };
    format!("{text} m")
}

/// The timeline's entries of `walk`: its tasks inserted, the `walk` with each captured step
/// relative to the support foot, the tasks removed after it settles. Moves `feet` to where the
/// walk leaves them.
fn write_walk(
    walk: &Walk,
    feet: &mut [Footprint; 2],
    time: impl Fn(usize) -> f64,
    sides: [&str; 2],
) -> (f64, String) {
    let mut out = String::new();
    let (first, last) = (walk.steps[0], walk.steps[walk.steps.len() - 1]);
    let _ = writeln!(
        out,
        "    # walking, {} step{}, capture {} to {}",
        walk.steps.len(),
        if walk.steps.len() == 1 { "" } else { "s" },
        seconds(time(first.start)),
        seconds(time(last.end))
    );
    let insert = millis(walk.start - 2.0 * BLEND - GAP);
    let _ = writeln!(
        out,
        "    at {}: insert com before posture over {}; insert {} before posture over {}; insert {} with {} over {}",
        seconds(insert),
        seconds(2.0 * BLEND),
        STEP_TASKS[0],
        seconds(BLEND),
        STEP_TASKS[1],
        STEP_TASKS[0],
        seconds(BLEND)
    );
    let mut steps = Vec::new();
    for step in &walk.steps {
        let (dx, dy, yaw) = step.relative;
        steps.push(format!(
            "{}({}, {}, {} deg)",
            sides[step.side],
            metres(dx),
            metres(dy),
            fmt_number(yaw.to_degrees())
        ));
        feet[step.side] = feet[1 - step.side].then(step.relative);
    }
    let _ = writeln!(out, "    at {}: walk {{", seconds(walk.start));
    let _ = writeln!(out, "        feet: (left_foot, right_foot),");
    let _ = writeln!(
        out,
        "        swing: ({}, {}),",
        STEP_TASKS[0], STEP_TASKS[1]
    );
    let _ = writeln!(out, "        com: com,");
    let _ = writeln!(out, "        steps: [{}],", steps.join(", "));
    let _ = writeln!(
        out,
        "        single_support: {},",
        seconds(walk.single_support)
    );
    let _ = writeln!(
        out,
        "        double_support: {},",
        seconds(walk.double_support)
    );
    let _ = writeln!(out, "    }}");
    let _ = writeln!(
        out,
        "    at {}: remove {} over {}; remove {} over {}; remove com over {}",
        seconds(millis(walk.end + GAP)),
        STEP_TASKS[0],
        seconds(BLEND),
        STEP_TASKS[1],
        seconds(BLEND),
        seconds(2.0 * BLEND)
    );
    (insert, out)
}

fn fmt_number(x: f64) -> String {
    let text = format!("{x:.2}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" { "0" } else { text }.to_string()
}
