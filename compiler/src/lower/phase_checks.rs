//! The checks of the phases a piece lowers to: a free-flyer robot with no contact (W0501),
//! and a level that the contacts and the levels above leave no freedom (W0502).

use sot_lang::ast::ItemKind;
use sot_lang::Span;
use sot_runtime::schedule::{Change, Feature, Phase, Task, Transition};

use super::error::LowerError;
use super::Lowerer;

fn seconds(value: f64) -> String {
    format!("{value} s")
}

impl Lowerer<'_, '_> {
    /// Warns about stretches without any contact on a free-flyer robot.
    pub(super) fn support(&mut self, phases: &[Phase], releases: &[(f64, Span)], horizon: f64) {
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
            let span = releases
                .iter()
                .find(|(time, _)| *time == from)
                .map_or(timeline_span, |(_, span)| *span);
            self.report(LowerError::NoContact {
                from: seconds(from),
                until: seconds(until),
                span,
            });
        }
    }

    /// Warns about a level that the contacts and the levels above leave no freedom.
    /// Contacts being released, and tasks being removed or moved out of a level, do not count
    /// in a phase: they ramp out while what replaces them takes over.
    pub(super) fn budget(&mut self, phases: &[Phase], spans: &[Span], transitions: &[Transition]) {
        let nv = self.robot.input.model.nv;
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
