//! The verdict of `sotc run --check`: a list of named checks on a run's summary, each passed
//! or failed with a sentence, so that a piece with tolerances is a regression test.
//!
//! Each check is one entry of [`Verdict::checks`]; a new kind of check (a torque-rate limit,
//! say) is one more entry pushed in [`verdict`], with its own name.

use std::fmt;

use serde::Serialize;

use super::footprints;
use super::judge::{degrees, millimetres};
use super::summary::RunSummary;

/// How far a sole may land from its planned footprint, horizontally (m): 1 cm, what users of
/// walking pattern generators expect of a position-controlled step on flat ground.
pub const FOOTPRINT_POSITION_TOLERANCE: f64 = 0.01;
/// How far a sole's yaw may land from its planned footprint's (rad): 2°.
pub const FOOTPRINT_YAW_TOLERANCE: f64 = 2.0 * std::f64::consts::PI / 180.0;
/// How far a sole may slip horizontally while it supports the robot (m): 2 mm.
pub const SLIP_TOLERANCE: f64 = 2e-3;

/// What `--check` demands beyond the piece's own tolerances.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CheckOptions {
    /// The smallest ZMP margin to the support polygon allowed (m), if one is demanded.
    pub min_zmp_margin: Option<f64>,
}

/// One named check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// The check's name: `fall`, `tolerance:TASK`, `zmp_margin`, ….
    pub name: String,
    /// Whether the run passed it.
    pub passed: bool,
    /// What was measured, in a person's units.
    pub detail: String,
}

/// Every check of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Verdict {
    /// Whether every check passed.
    pub passed: bool,
    /// The checks, in a fixed order: the fall, each task's tolerance in the order of the
    /// summary's tasks, the footprints and the slip (with a walk), the torque rate, the ZMP
    /// margin.
    pub checks: Vec<Check>,
}

impl Verdict {
    /// The checks that failed.
    pub fn failed(&self) -> impl Iterator<Item = &Check> {
        self.checks.iter().filter(|c| !c.passed)
    }
}

/// Judges `summary`: the robot did not fall (nor did the backend stop the run), each task with a
/// tolerance stayed within it, every planned footprint was reached within
/// [`FOOTPRINT_POSITION_TOLERANCE`] and [`FOOTPRINT_YAW_TOLERANCE`] and no supporting sole
/// slipped by [`SLIP_TOLERANCE`] (when the piece walks), no torque moved faster than a torque-rate limit of the piece
/// (listed only when one did), and the ZMP margin stayed at or above `options.min_zmp_margin`.
pub fn verdict(summary: &RunSummary, options: &CheckOptions) -> Verdict {
    let mut checks = Vec::new();
    checks.push(match (&summary.fall, &summary.stopped_by_backend) {
        (Some(fall), _) => Check {
            name: "fall".to_string(),
            passed: false,
            detail: format!("fell at t = {:.3} s: {}", fall.t, fall.how),
        },
        (None, Some(reason)) => Check {
            name: "fall".to_string(),
            passed: false,
            detail: format!("the backend stopped the run: {reason}"),
        },
        (None, None) => Check {
            name: "fall".to_string(),
            passed: true,
            detail: format!("no fall in {:.3} s", summary.duration),
        },
    });
    for judged in &summary.judged {
        let Some(within) = judged.within_tolerance else {
            continue;
        };
        let detail = match judged.longest_beyond {
            None => format!("max {}", judged.max_text()),
            Some(longest) => format!(
                "beyond for {:.3} s in all, longest from t = {:.3} s to {:.3} s; max {}",
                judged.seconds_beyond,
                longest.start,
                longest.end,
                judged.max_text()
            ),
        };
        checks.push(Check {
            name: format!("tolerance:{}", judged.name),
            passed: within,
            detail,
        });
    }
    if !summary.footprints.is_empty() {
        let worst = footprints::worst(&summary.footprints);
        let missed = summary
            .footprints
            .iter()
            .find(|r| r.landed.is_none())
            .map(|r| format!("; `{}` at {:.3} s not reached", r.contact, r.t))
            .unwrap_or_default();
        let error = worst.error.map_or(0.0, |(_, e)| e);
        let yaw = worst.yaw_error.map_or(0.0, |(_, e)| e);
        checks.push(Check {
            name: "footprints".to_string(),
            passed: worst.landed == worst.planned
                && error <= FOOTPRINT_POSITION_TOLERANCE
                && yaw <= FOOTPRINT_YAW_TOLERANCE,
            detail: format!(
                "{} of {} landed, worst {} and {} from the plan (at most {} and {}){missed}",
                worst.landed,
                worst.planned,
                millimetres(error),
                degrees(yaw),
                millimetres(FOOTPRINT_POSITION_TOLERANCE),
                degrees(FOOTPRINT_YAW_TOLERANCE)
            ),
        });
        let slip = worst.slip.map_or(0.0, |(_, s)| s);
        checks.push(Check {
            name: "slip".to_string(),
            passed: slip <= SLIP_TOLERANCE,
            detail: match worst.slip {
                Some((at, slip)) => format!(
                    "largest slip in support {} (`{}` from {:.3} s; at most {})",
                    millimetres(slip),
                    at.contact,
                    at.t,
                    millimetres(SLIP_TOLERANCE)
                ),
                None => "no foot landed".to_string(),
            },
        });
    }
    if summary.torque_rate_violations > 0 {
        checks.push(Check {
            name: "torque_rate".to_string(),
            passed: false,
            detail: format!(
                "{} joint-cycles moved faster than a torque-rate limit allows",
                summary.torque_rate_violations
            ),
        });
    }
    if let Some(min) = options.min_zmp_margin {
        checks.push(match summary.min_zmp_margin {
            Some(margin) => Check {
                name: "zmp_margin".to_string(),
                passed: margin >= min,
                detail: format!(
                    "smallest ZMP margin {} (at least {} asked)",
                    millimetres(margin),
                    millimetres(min)
                ),
            },
            None => Check {
                name: "zmp_margin".to_string(),
                passed: false,
                detail: "no ZMP was measured (no normal force on the sensors)".to_string(),
            },
        });
    }
    Verdict {
        passed: checks.iter().all(|c| c.passed),
        checks,
    }
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let failed = self.failed().count();
        if failed == 0 {
            writeln!(f, "check passed: {} checks", self.checks.len())?;
        } else {
            writeln!(f, "check FAILED: {failed} of {} checks", self.checks.len())?;
        }
        for check in &self.checks {
            let mark = if check.passed { "ok    " } else { "FAILED" };
            writeln!(f, "  {mark} {}: {}", check.name, check.detail)?;
        }
        Ok(())
    }
}
