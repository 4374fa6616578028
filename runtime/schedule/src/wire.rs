//! The schedule's text form: every distinct contact, task and limit is written once, in the
//! top-level `contacts`, `tasks` and `limits` tables, and the phases name them by index. A phase
//! entry may also be written inline (the whole object), as hand-written schedules do. In memory
//! ([`Schedule`]) every phase holds its items in full; the conversion happens in serde.

use std::collections::HashMap;
use std::fmt;
use std::marker::PhantomData;

use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::{Deserialize, Serialize, Serializer};

use super::contact::Contact;
use super::footprint::Footprint;
use super::limit::Limit;
use super::robot::{DerivedFrame, FrameRef, JointRef, Robot};
use super::task::Task;
use super::transition::Transition;
use super::{Level, Phase, Schedule};

/// A phase's item: an index into a top-level table, or the item itself.
#[derive(Debug, Clone, PartialEq)]
pub enum Entry<T> {
    /// The index of the item in its table.
    Index(u32),
    /// The item, written in place.
    Inline(T),
}

impl<T> Serialize for Entry<T>
where
    T: Serialize,
{
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            Entry::Index(index) => serializer.serialize_u32(*index),
            Entry::Inline(item) => item.serialize(serializer),
        }
    }
}

impl<'de, T> Deserialize<'de> for Entry<T>
where
    T: Deserialize<'de>,
{
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct EntryVisitor<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for EntryVisitor<T> {
            type Value = Entry<T>;

            fn expecting(&self, formatter: &mut fmt::Formatter) -> fmt::Result {
                formatter.write_str("an index into the top-level table, or the object itself")
            }

            fn visit_u64<E: de::Error>(self, value: u64) -> Result<Entry<T>, E> {
                u32::try_from(value)
                    .map(Entry::Index)
                    .map_err(|_| E::custom(format!("the index {value} is too large")))
            }

            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Entry<T>, A::Error> {
                T::deserialize(de::value::MapAccessDeserializer::new(map)).map(Entry::Inline)
            }
        }
        deserializer.deserialize_any(EntryVisitor(PhantomData))
    }
}

/// A level as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LevelWire {
    /// The tasks.
    pub tasks: Vec<Entry<Task>>,
    /// The limits.
    pub limits: Vec<Entry<Limit>>,
    /// The damping, `null` for the runtime's default; the field is required.
    #[serde(deserialize_with = "Option::deserialize")]
    pub damping: Option<f64>,
}

/// A phase as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhaseWire {
    /// Start time, s.
    pub start: f64,
    /// End time, s.
    pub end: f64,
    /// A declared flight phase.
    pub flight: bool,
    /// The active contacts.
    pub contacts: Vec<Entry<Contact>>,
    /// The stack.
    pub levels: Vec<LevelWire>,
}

/// A schedule as written: [`Schedule`] with the item tables.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScheduleWire {
    schema_version: u32,
    robot: Robot,
    control_period: f64,
    horizon: f64,
    frames: Vec<FrameRef>,
    #[serde(default)]
    derived_frames: Vec<DerivedFrame>,
    joints: Vec<JointRef>,
    /// Every distinct contact of the phases, in order of first use.
    #[serde(default)]
    contacts: Vec<Contact>,
    /// Every distinct task of the phases, in order of first use.
    #[serde(default)]
    tasks: Vec<Task>,
    /// Every distinct limit of the phases, in order of first use.
    #[serde(default)]
    limits: Vec<Limit>,
    phases: Vec<PhaseWire>,
    transitions: Vec<Transition>,
    footprints: Vec<Footprint>,
}

/// A table of distinct items, keyed by their canonical JSON text.
struct Table<T> {
    items: Vec<T>,
    index: HashMap<String, u32>,
}

impl<T: Serialize + Clone> Table<T> {
    fn new() -> Self {
        Table {
            items: Vec::new(),
            index: HashMap::new(),
        }
    }

    fn entry(&mut self, item: &T) -> Entry<T> {
        let key = serde_json::to_string(item).unwrap_or_default();
        let next = self.items.len() as u32;
        let index = *self.index.entry(key).or_insert(next);
        if index == next {
            self.items.push(item.clone());
        }
        Entry::Index(index)
    }
}

impl From<Schedule> for ScheduleWire {
    fn from(schedule: Schedule) -> ScheduleWire {
        let (mut contacts, mut tasks, mut limits) = (Table::new(), Table::new(), Table::new());
        let phases = schedule
            .phases
            .iter()
            .map(|phase| PhaseWire {
                start: phase.start,
                end: phase.end,
                flight: phase.flight,
                contacts: phase.contacts.iter().map(|c| contacts.entry(c)).collect(),
                levels: phase
                    .levels
                    .iter()
                    .map(|level| LevelWire {
                        tasks: level.tasks.iter().map(|t| tasks.entry(t)).collect(),
                        limits: level.limits.iter().map(|l| limits.entry(l)).collect(),
                        damping: level.damping,
                    })
                    .collect(),
            })
            .collect();
        ScheduleWire {
            schema_version: schedule.schema_version,
            robot: schedule.robot,
            control_period: schedule.control_period,
            horizon: schedule.horizon,
            frames: schedule.frames,
            derived_frames: schedule.derived_frames,
            joints: schedule.joints,
            contacts: contacts.items,
            tasks: tasks.items,
            limits: limits.items,
            phases,
            transitions: schedule.transitions,
            footprints: schedule.footprints,
        }
    }
}

/// Resolves the entries of one list of a phase against its table.
fn resolve<T: Clone>(
    entries: Vec<Entry<T>>,
    table: &[T],
    name: &str,
    at: &str,
) -> Result<Vec<T>, String> {
    entries
        .into_iter()
        .enumerate()
        .map(|(position, entry)| match entry {
            Entry::Inline(item) => Ok(item),
            Entry::Index(index) => table.get(index as usize).cloned().ok_or_else(|| {
                format!(
                    "`{at}.{name}[{position}]` is {index}, but the `{name}` table has {} entries; recompile the piece",
                    table.len()
                )
            }),
        })
        .collect()
}

impl TryFrom<ScheduleWire> for Schedule {
    type Error = String;

    fn try_from(wire: ScheduleWire) -> Result<Schedule, String> {
        let mut phases = Vec::with_capacity(wire.phases.len());
        for (index, phase) in wire.phases.into_iter().enumerate() {
            let at = format!("phases[{index}]");
            let contacts = resolve(phase.contacts, &wire.contacts, "contacts", &at)?;
            let mut levels = Vec::with_capacity(phase.levels.len());
            for (level_index, level) in phase.levels.into_iter().enumerate() {
                let at = format!("{at}.levels[{level_index}]");
                levels.push(Level {
                    tasks: resolve(level.tasks, &wire.tasks, "tasks", &at)?,
                    limits: resolve(level.limits, &wire.limits, "limits", &at)?,
                    damping: level.damping,
                });
            }
            phases.push(Phase {
                start: phase.start,
                end: phase.end,
                flight: phase.flight,
                contacts,
                levels,
            });
        }
        Ok(Schedule {
            schema_version: wire.schema_version,
            robot: wire.robot,
            control_period: wire.control_period,
            horizon: wire.horizon,
            frames: wire.frames,
            derived_frames: wire.derived_frames,
            joints: wire.joints,
            phases,
            transitions: wire.transitions,
            footprints: wire.footprints,
        })
    }
}
