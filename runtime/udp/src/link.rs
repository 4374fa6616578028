//! What the link did during a run: messages lost, late, rejected; round trips; fallbacks.

use serde::Serialize;
use sot_bridge::{RejectCounts, Rung};

/// A change of the robot's rung seen in its states.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct FallbackEvent {
    /// The robot's tick.
    pub tick: u64,
    /// The rung entered (`repeat`, `hold`, `damp`, `disabled`, or `active` again).
    pub rung: &'static str,
}

/// Counts kept by the UDP backend during a run.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct LinkReport {
    /// States received and used.
    pub states: u64,
    /// States never received: gaps in the robot's ticks.
    pub states_lost: u64,
    /// States that arrived more than 1.5 periods after the previous one (with `--realtime` this is
    /// a late message; without it the robot waits for the controller and none are late).
    pub states_late: u64,
    /// Commands sent.
    pub commands: u64,
    /// Periods without a fresh command, as the robot counted them (lost or late commands).
    pub commands_missed: u64,
    /// Commands that arrived after their period, as the robot counted them.
    pub commands_late: u64,
    /// Datagrams dropped by the controller, by kind (`truncated`, `malformed`,
    /// `unauthenticated`, `forged`, `foreign`, `replayed`, `out_of_order`).
    pub rejected: Vec<(&'static str, u64)>,
    /// Round trips measured (a command out, the state that echoes it back).
    pub round_trips: u64,
    /// Round-trip time, median (µs), without the robot's wait for its period.
    pub round_trip_median_us: f64,
    /// Round-trip time, 99th percentile (µs).
    pub round_trip_p99_us: f64,
    /// Round-trip time, maximum (µs).
    pub round_trip_max_us: f64,
    /// The robot's rung changes, in order (the first 64).
    pub fallbacks: Vec<FallbackEvent>,
    /// How the session ended, when the robot ended it or went silent.
    pub ended: Option<String>,
}

impl LinkReport {
    /// Fills the rejection counts.
    pub(crate) fn set_rejects(&mut self, rejects: &RejectCounts) {
        self.rejected = rejects.nonzero().map(|(r, n)| (r.name(), n)).collect();
    }

    /// Fills the round-trip statistics from `samples` (ns), sorted here.
    pub(crate) fn set_round_trips(&mut self, samples: &mut [u64]) {
        samples.sort_unstable();
        self.round_trips = samples.len() as u64;
        if samples.is_empty() {
            return;
        }
        let at = |p: f64| samples[((samples.len() - 1) as f64 * p).round() as usize] as f64 / 1e3;
        self.round_trip_median_us = at(0.5);
        self.round_trip_p99_us = at(0.99);
        self.round_trip_max_us = at(1.0);
    }

    /// Lines for the human summary.
    pub fn lines(&self) -> Vec<String> {
        let mut lines = vec![
            format!(
                "link: {} states ({} lost, {} late), {} commands ({} missed and {} late at the robot)",
                self.states,
                self.states_lost,
                self.states_late,
                self.commands,
                self.commands_missed,
                self.commands_late
            ),
            format!(
                "round trip: median {:.0} µs, p99 {:.0} µs, max {:.0} µs over {} commands",
                self.round_trip_median_us,
                self.round_trip_p99_us,
                self.round_trip_max_us,
                self.round_trips
            ),
        ];
        if !self.rejected.is_empty() {
            let kinds: Vec<String> = self
                .rejected
                .iter()
                .map(|(k, n)| format!("{n} {k}"))
                .collect();
            lines.push(format!("rejected datagrams: {}", kinds.join(", ")));
        }
        for event in &self.fallbacks {
            lines.push(format!(
                "robot fallback: `{}` at tick {}",
                event.rung, event.tick
            ));
        }
        if let Some(ended) = &self.ended {
            lines.push(format!("session ended: {ended}"));
        }
        lines
    }
}

/// The name of a rung byte.
pub(crate) fn rung_name(byte: u8) -> &'static str {
    Rung::from_byte(byte).map(Rung::name).unwrap_or("unknown")
}
