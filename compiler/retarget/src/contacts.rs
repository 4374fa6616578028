//! Contact extraction (seed III-C, "clusters of static points in the feet trajectories"): the
//! support phases of each foot from its retargeted sole trajectory, each with its footprint
//! (position, yaw) and its start and end; the stretches of double and single support and of
//! flight.

use nalgebra::Vector3;

/// The thresholds of a support phase.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thresholds {
    /// A sole higher than this above the floor (m) is not in support.
    pub height: f64,
    /// A sole faster than this (m/s, horizontal) is not in support.
    pub speed: f64,
    /// A support shorter than this (s) is not kept.
    pub min_duration: f64,
}

impl Default for Thresholds {
    /// 2.5 cm (a capture's foot markers jitter by about 1 cm), 0.25 m/s (a slow shuffle is
    /// still a step) and 0.1 s (shorter ground touches are a dancer's brush, not a support).
    fn default() -> Self {
        Thresholds {
            height: 0.025,
            speed: 0.25,
            min_duration: 0.1,
        }
    }
}

/// A support phase of one foot.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Support {
    /// The first frame.
    pub start: usize,
    /// The last frame (inclusive).
    pub end: usize,
    /// The footprint: the mean sole position over the phase (m, world).
    pub position: [f64; 3],
    /// The footprint's yaw (rad), the mean over the phase.
    pub yaw: f64,
}

/// What the feet do over a stretch of frames.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stance {
    /// Both feet in support.
    Double,
    /// Only the left foot in support.
    LeftSingle,
    /// Only the right foot in support.
    RightSingle,
    /// No foot in support.
    Flight,
}

/// A stretch of frames with one stance.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Stretch {
    /// What the feet do.
    pub stance: Stance,
    /// The first frame.
    pub start: usize,
    /// The last frame (inclusive).
    pub end: usize,
}

/// The support phases of one foot from its sole positions and yaws per frame, frames `dt`
/// apart; the floor is the lowest sole height of both feet (`floor`).
pub fn supports(
    p_WS: &[Vector3<f64>],
    yaw: &[f64],
    dt: f64,
    floor: f64,
    thresholds: &Thresholds,
) -> Vec<Support> {
    let n = p_WS.len();
    let still = |f: usize| {
        let (a, b) = (f.saturating_sub(1), (f + 1).min(n - 1));
        let span = (b - a).max(1) as f64 * dt;
        let d = p_WS[b] - p_WS[a];
        let speed = (d.x * d.x + d.y * d.y).sqrt() / span;
        p_WS[f].z - floor <= thresholds.height && speed <= thresholds.speed
    };
    let mut phases = Vec::new();
    let mut f = 0;
    while f < n {
        if !still(f) {
            f += 1;
            continue;
        }
        let start = f;
        while f < n && still(f) {
            f += 1;
        }
        let end = f - 1;
        if (end - start) as f64 * dt + dt >= thresholds.min_duration {
            let count = (end - start + 1) as f64;
            let mean: Vector3<f64> = p_WS[start..=end].iter().sum::<Vector3<f64>>() / count;
            // The mean yaw through its unit vectors, so that ±π average right.
            let (s, c) = yaw[start..=end]
                .iter()
                .fold((0.0, 0.0), |(s, c), y| (s + y.sin(), c + y.cos()));
            phases.push(Support {
                start,
                end,
                position: [mean.x, mean.y, floor],
                yaw: s.atan2(c),
            });
        }
    }
    phases
}

/// The stretches of the capture by stance, from the two feet's supports, over `nframes`.
pub fn stretches(left: &[Support], right: &[Support], nframes: usize) -> Vec<Stretch> {
    let on = |phases: &[Support], f: usize| phases.iter().any(|p| p.start <= f && f <= p.end);
    let stance = |f: usize| match (on(left, f), on(right, f)) {
        (true, true) => Stance::Double,
        (true, false) => Stance::LeftSingle,
        (false, true) => Stance::RightSingle,
        (false, false) => Stance::Flight,
    };
    let mut out: Vec<Stretch> = Vec::new();
    for f in 0..nframes {
        let s = stance(f);
        match out.last_mut() {
            Some(last) if last.stance == s => last.end = f,
            _ => out.push(Stretch {
                stance: s,
                start: f,
                end: f,
            }),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 0.01;

    /// A foot that stands, lifts by 10 cm over 0.5 s and comes down `step` m further.
    fn foot(step: f64) -> (Vec<Vector3<f64>>, Vec<f64>) {
        let mut p = Vec::new();
        for f in 0..200 {
            let t = f as f64 * DT;
            let (x, z) = if t < 0.5 {
                (0.0, 0.0)
            } else if t < 1.0 {
                let s = (t - 0.5) / 0.5;
                (step * s, 0.1 * (std::f64::consts::PI * s).sin())
            } else {
                (step, 0.0)
            };
            p.push(Vector3::new(x, 0.1, z));
        }
        (p, vec![0.0; 200])
    }

    #[test]
    fn a_step_gives_two_footprints() {
        let (p, yaw) = foot(0.3);
        let phases = supports(&p, &yaw, DT, 0.0, &Thresholds::default());
        assert_eq!(phases.len(), 2, "{phases:?}");
        assert!(phases[0].position[0].abs() < 1e-3);
        assert!((phases[1].position[0] - 0.3).abs() < 1e-3);
        // Lift-off and touch-down within 0.1 s of the truth (0.5 s and 1.0 s).
        assert!((phases[0].end as f64 * DT - 0.5).abs() < 0.1);
        assert!((phases[1].start as f64 * DT - 1.0).abs() < 0.1);
    }

    #[test]
    fn a_hop_is_a_flight_and_a_lift_is_single_support() {
        let (p, yaw) = foot(0.0);
        let left = supports(&p, &yaw, DT, 0.0, &Thresholds::default());
        let standing = vec![Support {
            start: 0,
            end: 199,
            position: [0.0, -0.1, 0.0],
            yaw: 0.0,
        }];
        let lift = stretches(&left, &standing, 200);
        let kinds: Vec<Stance> = lift.iter().map(|s| s.stance).collect();
        assert_eq!(
            kinds,
            vec![Stance::Double, Stance::RightSingle, Stance::Double]
        );
        let hop = stretches(&left, &left, 200);
        let kinds: Vec<Stance> = hop.iter().map(|s| s.stance).collect();
        assert_eq!(kinds, vec![Stance::Double, Stance::Flight, Stance::Double]);
    }

    #[test]
    fn a_long_single_support_stays_one_phase() {
        let p = vec![Vector3::new(0.0, 0.1, 0.0); 1000];
        let phases = supports(&p, &vec![0.3; 1000], DT, 0.0, &Thresholds::default());
        assert_eq!(phases.len(), 1);
        assert_eq!((phases[0].start, phases[0].end), (0, 999));
        assert!((phases[0].yaw - 0.3).abs() < 1e-12);
    }
}
