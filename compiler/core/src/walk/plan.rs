//! The walking plan of a sequence of footsteps: the footprints in the world, the timing of each
//! step, the ZMP reference through the footprints' centres, and the CoM that the preview
//! controller plans from it.

use super::preview::{PreviewError, PreviewGains, PreviewParams};

/// One of the two feet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Foot {
    /// The left foot.
    Left,
    /// The right foot.
    Right,
}

impl Foot {
    /// The other foot.
    pub fn other(self) -> Foot {
        match self {
            Foot::Left => Foot::Right,
            Foot::Right => Foot::Left,
        }
    }

    /// `+1` for the left foot, `−1` for the right one: the side of the robot's `y` axis.
    pub fn side(self) -> f64 {
        match self {
            Foot::Left => 1.0,
            Foot::Right => -1.0,
        }
    }
}

/// A footprint: the sole frame's origin on the ground and its yaw, in the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footprint {
    /// `x` of the sole centre in W (m).
    pub x: f64,
    /// `y` of the sole centre in W (m).
    pub y: f64,
    /// The yaw of the sole about W's `z` (rad).
    pub yaw: f64,
}

impl Footprint {
    /// The point `(dx, dy)` of this footprint's frame, in W.
    pub fn point(&self, dx: f64, dy: f64) -> (f64, f64) {
        let (sin, cos) = self.yaw.sin_cos();
        (self.x + cos * dx - sin * dy, self.y + sin * dx + cos * dy)
    }
}

/// Where one step lands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Landing {
    /// Relative to the other foot's footprint: `(dx, dy)` in its frame, and a yaw added to its.
    Relative {
        /// Forward offset (m).
        dx: f64,
        /// Leftward offset (m).
        dy: f64,
        /// Yaw relative to the other foot (rad).
        yaw: f64,
    },
    /// A footprint in the world.
    Absolute(Footprint),
}

/// One footstep as written: the flying foot and where it lands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footstep {
    /// The foot that flies.
    pub foot: Foot,
    /// Where it lands.
    pub landing: Landing,
}

/// The durations of a walk (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    /// Single support: from lift-off to touch-down.
    pub single_support: f64,
    /// Double support between two steps: the ZMP moves to the next support foot.
    pub double_support: f64,
    /// The ZMP held where the CoM starts before the first transfer: the preview controller
    /// starts moving the CoM this long before the ZMP moves, from rest.
    pub lead: f64,
    /// The first transfer, from the feet's midpoint to the first support foot.
    pub first_transfer: f64,
    /// After the last touch-down: the transfer of the ZMP to the feet's midpoint. The plan
    /// then holds the ZMP there for the preview horizon, in which the CoM comes to rest.
    pub final_transfer: f64,
}

/// A step of the plan: the flying foot, its lift-off and landing footprints and times.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannedStep {
    /// The foot that flies.
    pub foot: Foot,
    /// Where it lifts off.
    pub from: Footprint,
    /// Where it lands.
    pub to: Footprint,
    /// Lift-off, local time of the walk (s).
    pub lift: f64,
    /// Touch-down, local time of the walk (s).
    pub land: f64,
}

/// The plan of a walk, in local time from its start.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkPlan {
    /// The steps, in order.
    pub steps: Vec<PlannedStep>,
    /// The duration of the walk (s): after it, the CoM rests over the final feet.
    pub duration: f64,
    /// The sampling period of `zmp` and `com` (s).
    pub dt: f64,
    /// The ZMP reference at every sample, `(x, y)` in W (m).
    pub zmp: Vec<[f64; 2]>,
    /// The planned CoM `[c, ċ, c̈]` of each horizontal axis at every sample, in W.
    pub com: Vec<[[f64; 3]; 2]>,
    /// The final footprints, left and right.
    pub final_feet: [Footprint; 2],
}

/// A time rounded to the nanosecond, so that sums of durations print as written (`5.7 s`, not
/// `5.700000000000001 s`) in the schedule.
pub fn round_time(t: f64) -> f64 {
    (t * 1e9).round() / 1e9
}

/// Places the footsteps from the starting footprints (left, right): the world footprints.
pub fn place(start: [Footprint; 2], steps: &[Footstep]) -> Vec<(Foot, Footprint, Footprint)> {
    let mut feet = start;
    let index = |foot: Foot| match foot {
        Foot::Left => 0,
        Foot::Right => 1,
    };
    let mut out = Vec::with_capacity(steps.len());
    for step in steps {
        let other = feet[index(step.foot.other())];
        let to = match step.landing {
            Landing::Relative { dx, dy, yaw } => {
                let (x, y) = other.point(dx, dy);
                Footprint {
                    x,
                    y,
                    yaw: other.yaw + yaw,
                }
            }
            Landing::Absolute(footprint) => footprint,
        };
        let from = feet[index(step.foot)];
        feet[index(step.foot)] = to;
        out.push((step.foot, from, to));
    }
    out
}

/// The quintic `10s³ − 15s⁴ + 6s⁵` on `s` clamped to `[0, 1]`, with zero slope and curvature at
/// both ends: the transfer of the ZMP in double support.
fn smooth(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * s * (10.0 + s * (-15.0 + 6.0 * s))
}

/// Plans the walk: footprints, timing, the ZMP reference and the CoM from preview control.
/// `start` are the footprints (left, right) and `com` the CoM's `(x, y)` when the walk starts.
pub fn plan(
    start: [Footprint; 2],
    com: [f64; 2],
    steps: &[Footstep],
    timing: Timing,
    gains: &PreviewGains,
) -> WalkPlan {
    let placed = place(start, steps);
    let dt = gains.params.dt;
    // Support centres and the times the ZMP moves between them: (time the move starts,
    // duration, target).
    let mut moves: Vec<(f64, f64, [f64; 2])> = Vec::new();
    let mut planned = Vec::with_capacity(placed.len());
    let mut feet = start;
    let mut t = timing.lead;
    for (i, (foot, from, to)) in placed.iter().enumerate() {
        let transfer = if i == 0 {
            timing.first_transfer
        } else {
            timing.double_support
        };
        let support = feet[match foot.other() {
            Foot::Left => 0,
            Foot::Right => 1,
        }];
        moves.push((t, transfer, [support.x, support.y]));
        t += transfer;
        t = round_time(t);
        planned.push(PlannedStep {
            foot: *foot,
            from: *from,
            to: *to,
            lift: t,
            land: round_time(t + timing.single_support),
        });
        t += timing.single_support;
        feet[match foot {
            Foot::Left => 0,
            Foot::Right => 1,
        }] = *to;
    }
    let middle = [(feet[0].x + feet[1].x) / 2.0, (feet[0].y + feet[1].y) / 2.0];
    moves.push((t, timing.final_transfer, middle));
    let duration = t + timing.final_transfer + gains.params.horizon as f64 * dt;
    // The ZMP reference at every sample, then the preview horizon's worth of its last value.
    let samples = (duration / dt).round() as usize + 1;
    let mut zmp = Vec::with_capacity(samples);
    let mut current = com;
    let mut next_move = 0;
    let mut from = com;
    for k in 0..samples {
        let time = k as f64 * dt;
        while next_move + 1 < moves.len() && time >= moves[next_move + 1].0 {
            from = moves[next_move].2;
            next_move += 1;
        }
        let (begin, length, target) = moves[next_move];
        let s = if length > 0.0 {
            smooth((time - begin) / length)
        } else {
            1.0
        };
        for axis in 0..2 {
            current[axis] = from[axis] + s * (target[axis] - from[axis]);
        }
        zmp.push(current);
    }
    // Planned relative to the starting CoM: the preview sum is truncated at its horizon, so its
    // gains cancel the state feedback of a CoM at rest over its ZMP only approximately, and the
    // residual acceleration of the first sample grows with the distance from the origin (a walk
    // starting 0.64 m out asked 2 m/s² at once; at the origin, none).
    let axes: Vec<Vec<_>> = (0..2)
        .map(|axis| {
            let reference: Vec<f64> = zmp.iter().map(|p| p[axis] - com[axis]).collect();
            let mut planned = gains.plan_axis(0.0, &reference);
            for state in &mut planned {
                state[0] += com[axis];
            }
            planned
        })
        .collect();
    let com = (0..samples)
        .map(|k| {
            [
                [axes[0][k][0], axes[0][k][1], axes[0][k][2]],
                [axes[1][k][0], axes[1][k][1], axes[1][k][2]],
            ]
        })
        .collect();
    WalkPlan {
        steps: planned,
        duration,
        dt,
        zmp,
        com,
        final_feet: feet,
    }
}

/// The gains for a CoM height with Kajita's parameters.
pub fn kajita_gains(com_height: f64) -> Result<PreviewGains, PreviewError> {
    PreviewGains::new(PreviewParams::kajita(com_height))
}
