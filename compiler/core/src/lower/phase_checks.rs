//! The checks of the phases a piece lowers to: a free-flyer robot with no contact and no
//! declared flight (W0501), a contact during a declared flight (E0520), and a level that the
//! contacts and the levels above leave no freedom (W0502).

use sot_lang::ast::ItemKind;
use sot_lang::Span;
use sot_schedule::{Change, Feature, Task, Transition};

use crate::plan::PhaseView;

use super::error::LowerError;
use super::timeline::Flight;
use super::Lowerer;

fn seconds(value: f64) -> String {
    format!("{value} s")
}

impl Lowerer<'_, '_> {
    /// Reports contacts during declared flights, and warns about stretches without any
    /// contact on a free-flyer robot that no declared flight covers.
    pub(super) fn support(
        &mut self,
        phases: &[PhaseView<'_>],
        releases: &[(f64, Span)],
        flights: &[Flight],
        horizon: f64,
    ) {
        for flight in flights {
            let touching = phases.iter().find(|phase| {
                phase.start < flight.end && phase.end > flight.start && !phase.contacts.is_empty()
            });
            if let Some(phase) = touching {
                let contact = &phase.contacts[0].name;
                let time = phase.start.max(flight.start);
                // When the contacts active at the flight's start have all ended, if they do.
                let free_from = phases
                    .iter()
                    .find(|p| p.end > time && p.start < flight.end && p.contacts.is_empty())
                    .map(|p| p.start.max(time));
                let help = match free_from {
                    Some(free) if phase.start <= flight.start => format!(
                        "start the flight at {}, when the last release ends, or release `{contact}` earlier",
                        seconds(free)
                    ),
                    _ => format!(
                        "release `{contact}` before the flight, or make it after the flight ends"
                    ),
                };
                self.report(LowerError::FlightWithContact {
                    contact: contact.clone(),
                    time: seconds(time),
                    span: flight.span,
                    help,
                });
            }
        }
        let timeline_span = self
            .piece
            .items
            .iter()
            .find(|item| matches!(item.kind, ItemKind::Timeline(_)))
            .map_or(Span::new(0, 0), |item| item.span);
        let mut index = 0;
        while index < phases.len() {
            if !phases[index].contacts.is_empty() {
                index += 1;
                continue;
            }
            let from = phases[index].start;
            while index < phases.len() && phases[index].contacts.is_empty() {
                index += 1;
            }
            let until = phases.get(index).map_or(horizon, |phase| phase.start);
            for (from, until) in uncovered(from, until, flights) {
                // The release that left the robot without contact, or the flight that ended.
                let span = releases
                    .iter()
                    .find(|(time, _)| *time == from)
                    .map(|(_, span)| *span)
                    .or_else(|| {
                        flights
                            .iter()
                            .find(|flight| flight.end == from)
                            .map(|flight| flight.span)
                    })
                    .unwrap_or(timeline_span);
                self.report(LowerError::NoContact {
                    from: seconds(from),
                    until: seconds(until),
                    span,
                });
            }
        }
    }

    /// Warns about a level that the contacts and the levels above leave no freedom.
    /// Contacts being released, and tasks being removed or moved out of a level, do not count
    /// in a phase: they ramp out while what replaces them takes over.
    pub(super) fn budget(
        &mut self,
        phases: &[PhaseView<'_>],
        spans: &[Span],
        transitions: &[Transition],
    ) {
        let nv = self.robot.input.model.nv();
        let mut warned = vec![false; spans.len()];
        for phase in phases {
            // The transitions whose window covers the phase: few, so the lookups below are cheap.
            let covering: Vec<&Transition> = transitions
                .iter()
                .filter(|t| t.start <= phase.start && phase.end <= t.end)
                .collect();
            let releasing = |name: &str| {
                covering.iter().any(
                    |t| matches!(&t.change, Change::ReleaseContact { contact } if contact == name),
                )
            };
            let contact_rows: usize = phase
                .contacts
                .iter()
                .filter(|c| !releasing(&c.name))
                .map(|c| c.shape.wrench_dim())
                .sum();
            let dofs = nv.saturating_sub(contact_rows);
            let mut rows = 0;
            for (level_index, level) in phase.levels.iter().enumerate() {
                let removing = |name: &str| {
                    covering.iter().any(|t| match &t.change {
                        Change::RemoveTask { task, .. } => task == name,
                        Change::MoveTask { task, from, .. } => task == name && *from == level_index,
                        _ => false,
                    })
                };
                let motion: Vec<&Task> = level
                    .tasks
                    .iter()
                    .copied()
                    .filter(|task| !matches!(task.feature, Feature::ContactForce { .. }))
                    .filter(|task| !removing(&task.name))
                    .collect();
                if motion.is_empty() {
                    continue;
                }
                if rows >= dofs && !warned[level_index] {
                    warned[level_index] = true;
                    self.report(LowerError::OverConstrained {
                        level: level_index + 1,
                        time: seconds(phase.start),
                        dofs,
                        span: spans[level_index],
                        rows,
                    });
                }
                rows += motion
                    .iter()
                    .map(|task| task.feature.dim(&phase.contacts).unwrap_or(0))
                    .sum::<usize>();
            }
        }
    }
}

/// The parts of `[from, until)` that no declared flight covers, in time order.
fn uncovered(from: f64, until: f64, flights: &[Flight]) -> Vec<(f64, f64)> {
    let mut windows: Vec<(f64, f64)> = flights
        .iter()
        .filter(|flight| flight.start < until && flight.end > from)
        .map(|flight| (flight.start, flight.end))
        .collect();
    windows.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut parts = Vec::new();
    let mut cursor = from;
    for (start, end) in windows {
        if start > cursor {
            parts.push((cursor, start.min(until)));
        }
        cursor = cursor.max(end);
    }
    if cursor < until {
        parts.push((cursor, until));
    }
    parts
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flight(start: f64, end: f64) -> Flight {
        Flight {
            start,
            end,
            span: Span::new(0, 0),
        }
    }

    #[test]
    fn declared_flights_cover_parts_of_a_contact_free_stretch() {
        assert_eq!(uncovered(1.0, 2.0, &[]), vec![(1.0, 2.0)]);
        assert_eq!(uncovered(1.0, 2.0, &[flight(1.0, 2.0)]), vec![]);
        assert_eq!(uncovered(1.0, 2.0, &[flight(0.5, 2.5)]), vec![]);
        assert_eq!(
            uncovered(1.0, 2.0, &[flight(1.5, 1.7), flight(1.2, 1.4)]),
            vec![(1.0, 1.2), (1.4, 1.5), (1.7, 2.0)]
        );
        assert_eq!(
            uncovered(1.0, 2.0, &[flight(1.0, 1.5), flight(1.4, 1.8)]),
            vec![(1.8, 2.0)]
        );
        assert_eq!(uncovered(1.0, 2.0, &[flight(3.0, 4.0)]), vec![(1.0, 2.0)]);
    }
}
