//! Building phases from item lifetimes (`sot_compiler::plan::Plan`), checked by rebuilding the
//! phases of every hand-written fixture.

use sot_compiler::plan::{Lifetime, Plan};
use sot_schedule::{Phase, Schedule};

/// Recovers the lifetimes of a schedule's items (each run of consecutive phases holding an
/// equal item), the way the lowering would state them.
fn plan_of(schedule: &Schedule) -> Plan {
    fn extend<T: PartialEq + Clone>(lifetimes: &mut Vec<Lifetime<T>>, item: &T, phase: &Phase) {
        let open = lifetimes
            .iter_mut()
            .find(|lifetime| lifetime.item == *item && lifetime.until == phase.start);
        match open {
            Some(lifetime) => lifetime.until = phase.end,
            None => lifetimes.push(Lifetime {
                item: item.clone(),
                from: phase.start,
                until: phase.end,
            }),
        }
    }
    let mut plan = Plan {
        levels: schedule
            .phases
            .iter()
            .map(|p| p.levels.len())
            .max()
            .unwrap_or(0),
        boundaries: schedule
            .transitions
            .iter()
            .flat_map(|t| [t.start, t.end])
            .collect(),
        ..Plan::default()
    };
    for phase in &schedule.phases {
        for contact in &phase.contacts {
            extend(&mut plan.contacts, contact, phase);
        }
        for (index, level) in phase.levels.iter().enumerate() {
            for task in &level.tasks {
                extend(&mut plan.tasks, &(index, task.clone()), phase);
            }
            for limit in &level.limits {
                extend(&mut plan.limits, &(index, limit.clone()), phase);
            }
        }
    }
    plan
}

#[test]
fn phases_built_from_lifetimes_are_the_hand_written_phases() {
    for name in [
        "yoga.schedule.json",
        "hop_flight.schedule.json",
        "move_between_levels.schedule.json",
    ] {
        let schedule = Schedule::from_json_str(&fixture_text(name)).expect("valid");
        let plan = plan_of(&schedule);
        let phases = plan.phases(schedule.horizon, schedule.robot.base);
        assert_eq!(phases, schedule.phases, "{name}");
    }
}

/// The text of the schedule fixture `tests/schedule/NAME`.
fn fixture_text(name: &str) -> String {
    #[allow(clippy::disallowed_methods)]
    let text = std::fs::read_to_string(sot_testkit::repo_path("tests/schedule").join(name));
    text.unwrap_or_else(|e| panic!("fixture `{name}`: {e}"))
}
