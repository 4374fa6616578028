//! The human timeline of a schedule, as `sotc schedule show` prints it: a text chart of contacts
//! and levels over time, then the phases and the transitions.

use std::fmt::Write;

use sot_schedule::blend::Activation;
use sot_schedule::timeline::Timeline;
use sot_schedule::{Phase, RobotBase, Schedule};

/// The default number of chart columns spanning the horizon.
pub const DEFAULT_CHART_WIDTH: usize = 60;

/// One chart row: a contact, or a task or limit in a level.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Row {
    Contact(String),
    Task(usize, String),
    Limit(usize, String),
}

impl Row {
    fn name(&self) -> &str {
        match self {
            Row::Contact(name) | Row::Task(_, name) | Row::Limit(_, name) => name,
        }
    }

    /// The row's activation in `phase`, or `None` when it is absent there.
    fn activation(&self, timeline: &Timeline, index: usize, phase: &Phase) -> Option<Activation> {
        match self {
            Row::Contact(name) => phase
                .contacts
                .iter()
                .position(|contact| &contact.name == name)
                .map(|position| timeline.contact_activation(index, position)),
            Row::Task(level, name) => {
                let before: usize = phase.levels[..(*level).min(phase.levels.len())]
                    .iter()
                    .map(|level| level.tasks.len())
                    .sum();
                let position = phase
                    .levels
                    .get(*level)?
                    .tasks
                    .iter()
                    .position(|task| &task.name == name)?;
                Some(timeline.task_activation(index, before + position))
            }
            Row::Limit(level, name) => phase
                .levels
                .get(*level)?
                .limits
                .iter()
                .any(|limit| &limit.name == name)
                .then_some(Activation::Steady),
        }
    }
}

/// Renders the timeline of a validated schedule with `width` chart columns.
pub fn render(schedule: &Schedule, width: usize) -> String {
    let width = width.max(10);
    let timeline = Timeline::new(schedule);
    let mut out = String::new();
    let base = match schedule.robot.base {
        RobotBase::Fixed => "fixed",
        RobotBase::FreeFlyer => "free_flyer",
    };
    let _ = writeln!(out, "schedule version {}", schedule.schema_version);
    let _ = writeln!(
        out,
        "robot    {} ({base} base, sha256 {})",
        schedule.robot.urdf,
        &schedule.robot.sha256[..12.min(schedule.robot.sha256.len())]
    );
    let _ = writeln!(
        out,
        "timing   period {} s, horizon {} s, {} phases, {} transitions",
        schedule.control_period,
        schedule.horizon,
        schedule.phases.len(),
        schedule.transitions.len()
    );
    let _ = writeln!(
        out,
        "names    frames {}, joints {} (with their model indices), derived frames {}",
        schedule.frames.len(),
        schedule.joints.len(),
        schedule.derived_frames.len()
    );
    match schedule.robot.start.len() {
        0 => out.push_str("start    the neutral posture\n"),
        count => {
            let _ = writeln!(out, "start    {count} joints set, the others neutral");
        }
    }
    out.push('\n');
    render_chart(schedule, &timeline, width, &mut out);
    out.push('\n');
    render_phases(schedule, &mut out);
    out.push('\n');
    render_transitions(schedule, &mut out);
    out
}

fn rows(schedule: &Schedule) -> (Vec<Row>, usize) {
    let mut rows: Vec<Row> = Vec::new();
    let mut levels = 0;
    let mut push = |row: Row| {
        if !rows.contains(&row) {
            rows.push(row);
        }
    };
    for phase in &schedule.phases {
        for contact in &phase.contacts {
            push(Row::Contact(contact.name.clone()));
        }
    }
    for phase in &schedule.phases {
        levels = levels.max(phase.levels.len());
        for (index, level) in phase.levels.iter().enumerate() {
            for limit in &level.limits {
                push(Row::Limit(index, limit.name.clone()));
            }
            for task in &level.tasks {
                push(Row::Task(index, task.name.clone()));
            }
        }
    }
    (rows, levels)
}

fn render_chart(schedule: &Schedule, timeline: &Timeline, width: usize, out: &mut String) {
    let (rows, levels) = rows(schedule);
    let label = rows
        .iter()
        .map(|row| row.name().chars().count() + 2)
        .chain(["contacts".len(), "flight".len() + 2, "level 00".len()])
        .max()
        .unwrap_or(8)
        + 2;
    let horizon = schedule.horizon;
    let column_span = |column: usize| {
        let start = horizon * column as f64 / width as f64;
        let end = horizon * (column + 1) as f64 / width as f64;
        (start, end)
    };
    let cells = |symbol: &dyn Fn(usize, &Phase) -> Option<char>| -> String {
        (0..width)
            .map(|column| {
                let (start, end) = column_span(column);
                let mut found: Option<char> = None;
                for (index, phase) in schedule.phases.iter().enumerate() {
                    if phase.start >= end || phase.end <= start {
                        continue;
                    }
                    match (found, symbol(index, phase)) {
                        (_, None) => {}
                        (None, Some(symbol)) => found = Some(symbol),
                        (Some('#' | '='), Some(symbol)) if symbol != ' ' => found = Some(symbol),
                        _ => {}
                    }
                }
                found.unwrap_or(' ')
            })
            .collect()
    };
    let end_label = format!("{horizon} s");
    let _ = writeln!(
        out,
        "{:label$}0 s{:>pad$}",
        "",
        end_label,
        pad = width.saturating_sub(3).max(end_label.len())
    );
    let axis: String = (0..width)
        .map(|column| if column % 10 == 0 { '+' } else { '-' })
        .collect();
    let _ = writeln!(out, "{:label$}{axis}|", "");
    let mut line = |name: String, body: String| {
        let text = format!("{name:label$}{body}");
        let _ = writeln!(out, "{}", text.trim_end());
    };
    let symbol_of = |row: &Row, index: usize, phase: &Phase| {
        row.activation(timeline, index, phase)
            .map(|activation| match activation {
                Activation::Steady if matches!(row, Row::Limit(..)) => '=',
                Activation::Steady => '#',
                Activation::RampIn { .. } => '/',
                Activation::RampOut { .. } => '\\',
            })
    };
    line("contacts".into(), String::new());
    for row in rows.iter().filter(|row| matches!(row, Row::Contact(_))) {
        line(
            format!("  {}", row.name()),
            cells(&|i, p| symbol_of(row, i, p)),
        );
    }
    if schedule.phases.iter().any(|phase| phase.flight) {
        line("  flight".into(), cells(&|_, p| p.flight.then_some('~')));
    }
    for level in 0..levels {
        line(format!("level {level}"), String::new());
        for row in &rows {
            let in_level = match row {
                Row::Task(l, _) | Row::Limit(l, _) => *l == level,
                Row::Contact(_) => false,
            };
            if in_level {
                line(
                    format!("  {}", row.name()),
                    cells(&|i, p| symbol_of(row, i, p)),
                );
            }
        }
    }
    let _ = writeln!(
        out,
        "legend: # task  = limit  / ramping in  \\ ramping out  ~ flight; one column ≈ {} s",
        (horizon / width as f64 * 1e4).round() / 1e4
    );
}

fn render_phases(schedule: &Schedule, out: &mut String) {
    let _ = writeln!(out, "phases");
    for (index, phase) in schedule.phases.iter().enumerate() {
        let contacts = if phase.flight {
            "flight".to_owned()
        } else if phase.contacts.is_empty() {
            "no contacts".to_owned()
        } else {
            let names: Vec<&str> = phase.contacts.iter().map(|c| c.name.as_str()).collect();
            format!("contacts {}", names.join(", "))
        };
        let stack: Vec<String> = phase
            .levels
            .iter()
            .map(|level| {
                let names: Vec<&str> = level
                    .limits
                    .iter()
                    .map(|limit| limit.name.as_str())
                    .chain(level.tasks.iter().map(|task| task.name.as_str()))
                    .collect();
                match level.damping {
                    Some(damping) => format!("[{} damping {damping}]", names.join(" ")),
                    None => format!("[{}]", names.join(" ")),
                }
            })
            .collect();
        let span = format!("{} s .. {} s", phase.start, phase.end);
        let _ = writeln!(
            out,
            "  {index:>2}  {span:<16}  {contacts}; stack {}",
            stack.join(" ")
        );
    }
}

fn render_transitions(schedule: &Schedule, out: &mut String) {
    let _ = writeln!(out, "transitions");
    if schedule.transitions.is_empty() {
        let _ = writeln!(out, "  none");
    }
    for transition in &schedule.transitions {
        let span = if transition.duration() > 0.0 {
            format!("{} s .. {} s", transition.start, transition.end)
        } else {
            format!("{} s", transition.start)
        };
        let blend = if transition.duration() > 0.0 {
            ", min-jerk blend"
        } else {
            ", instantly"
        };
        let _ = writeln!(out, "  {span:<16}  {}{blend}", transition.change.describe());
    }
}
