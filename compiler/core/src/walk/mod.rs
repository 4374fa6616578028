//! Walking: footsteps written in a piece's `walk { ... }` action, planned by ZMP preview control
//! on the cart-table model ([`preview`]), and turned into the references of the schedule: the
//! CoM's spline and each flying foot's trajectory ([`swing`]). No IO; `docs/walking.md` tells
//! the method and its parameters.

pub mod plan;
pub mod preview;
pub mod swing;

use plan::{Foot, Footprint, Footstep, Landing};

/// A group of footsteps as written in `steps: [...]`, before the start footprints are known.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepGroup {
    /// `forward(n, length)`: `n` footsteps, each landing `length` ahead of the other foot at
    /// the feet's starting width; the feet alternate.
    Forward {
        /// Footsteps.
        count: usize,
        /// Advance of each footprint on the other foot's (m).
        length: f64,
    },
    /// `turn(angle, n)`: `n` footsteps turning in place about the feet's midpoint, by pairs:
    /// the foot on the side of the turn first, then the other beside it.
    Turn {
        /// The whole turn, positive to the left (rad).
        angle: f64,
        /// Footsteps.
        count: usize,
    },
    /// `side(n, distance)`: `n` side steps of the robot, each the foot on that side out by
    /// `distance`, then the other foot after it; positive to the left.
    Side {
        /// Side steps (two footsteps each).
        count: usize,
        /// The displacement of each side step, positive to the left (m).
        distance: f64,
    },
    /// `left(dx, dy, yaw)` or `right(dx, dy, yaw)`: one footstep relative to the other foot.
    One(Footstep),
}

/// Appends `step` to `out` and moves its foot in `feet`.
fn push(feet: &mut [Footprint; 2], out: &mut Vec<Footstep>, step: Footstep) {
    let placed = plan::place(*feet, std::slice::from_ref(&step));
    let (foot, _, to) = placed[0];
    feet[usize::from(foot == Foot::Right)] = to;
    out.push(step);
}

/// Expands the groups into footsteps, from the starting footprints (left, right).
pub fn expand(groups: &[StepGroup], start: [Footprint; 2]) -> Vec<Footstep> {
    let mut out: Vec<Footstep> = Vec::new();
    let mut feet = start;
    for group in groups {
        // The width between the feet, measured in the right foot's frame.
        let (sin, cos) = feet[1].yaw.sin_cos();
        let (ex, ey) = (feet[0].x - feet[1].x, feet[0].y - feet[1].y);
        let width = (-sin * ex + cos * ey).abs();
        let mut next = out.last().map_or(Foot::Right, |step| step.foot.other());
        match *group {
            StepGroup::Forward { count, length } => {
                for _ in 0..count {
                    let step = Footstep {
                        foot: next,
                        landing: Landing::Relative {
                            dx: length,
                            dy: next.side() * width,
                            yaw: 0.0,
                        },
                    };
                    push(&mut feet, &mut out, step);
                    next = next.other();
                }
            }
            StepGroup::Turn { angle, count } => {
                let centre = ((feet[0].x + feet[1].x) / 2.0, (feet[0].y + feet[1].y) / 2.0);
                let heading = (feet[0].yaw + feet[1].yaw) / 2.0;
                let pairs = count.div_ceil(2).max(1);
                let lead = if angle >= 0.0 {
                    Foot::Left
                } else {
                    Foot::Right
                };
                for k in 0..count {
                    let foot = if k % 2 == 0 { lead } else { lead.other() };
                    let yaw = heading + angle * (k / 2 + 1) as f64 / pairs as f64;
                    let (sin, cos) = yaw.sin_cos();
                    let half = foot.side() * width / 2.0;
                    let step = Footstep {
                        foot,
                        landing: Landing::Absolute(Footprint {
                            x: centre.0 - sin * half,
                            y: centre.1 + cos * half,
                            yaw,
                        }),
                    };
                    push(&mut feet, &mut out, step);
                }
            }
            StepGroup::Side { count, distance } => {
                let lead = if distance >= 0.0 {
                    Foot::Left
                } else {
                    Foot::Right
                };
                for _ in 0..count {
                    for foot in [lead, lead.other()] {
                        // The lead foot lands `width + |d|` from the other, the trail `width`.
                        let dy = if foot == lead {
                            foot.side() * (width + distance.abs())
                        } else {
                            foot.side() * width
                        };
                        let step = Footstep {
                            foot,
                            landing: Landing::Relative {
                                dx: 0.0,
                                dy,
                                yaw: 0.0,
                            },
                        };
                        push(&mut feet, &mut out, step);
                    }
                }
            }
            StepGroup::One(step) => push(&mut feet, &mut out, step),
        }
    }
    out
}
