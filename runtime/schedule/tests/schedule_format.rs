//! The schedule's text form: deterministic serialisation, byte-identical round trips, shortest
//! floats, and a loader that never panics on mutated text.

use crate::schedule_support;

use proptest::prelude::*;
use serde_json::{json, Value};
use sot_schedule::{Schedule, ScheduleError, SCHEMA_VERSION};

use schedule_support::{fixture_text, random_schedule};

/// Number of seeded random schedules in the round-trip test.
const RANDOM_SCHEDULES: u64 = 300;

fn yoga() -> Value {
    serde_json::from_str(&fixture_text("yoga.schedule.json")).expect("fixture is JSON")
}

fn load(value: &Value) -> Result<Schedule, ScheduleError> {
    Schedule::from_json_str(&serde_json::to_string_pretty(value).expect("serialisable"))
}

/// The hand-written fixtures write every phase's items inline; their canonical form writes each
/// distinct item once, in the tables, and reads back to the same schedule.
#[test]
fn inline_fixtures_load_and_their_tabled_form_is_canonical() {
    for name in [
        "yoga.schedule.json",
        "hop_flight.schedule.json",
        "move_between_levels.schedule.json",
    ] {
        let text = fixture_text(name);
        let schedule = Schedule::from_json_str(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(schedule.schema_version, SCHEMA_VERSION);
        let tabled = schedule.to_json_string();
        let again = Schedule::from_json_str(&tabled).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(again, schedule, "{name} reads back from its tabled form");
        assert_eq!(
            again.to_json_string(),
            tabled,
            "{name}: the tabled form is stable"
        );
        assert!(
            tabled.len() < text.len(),
            "{name}: the tables make it shorter"
        );
    }
}

#[test]
fn a_table_index_out_of_range_is_refused_with_its_place() {
    let schedule = Schedule::from_json_str(&fixture_text("yoga.schedule.json")).expect("valid");
    let mut value: serde_json::Value =
        serde_json::from_str(&schedule.to_json_string()).expect("JSON");
    value["phases"][2]["levels"][1]["tasks"][0] = serde_json::json!(99);
    let text = serde_json::to_string_pretty(&value).expect("JSON");
    let error = Schedule::from_json_str(&text).expect_err("an index out of range");
    let message = error.to_string();
    assert!(
        message.contains("phases[2].levels[1].tasks[0]") && message.contains("99"),
        "{message}"
    );
}

#[test]
fn random_schedules_validate_and_round_trip_byte_identically() {
    for seed in 0..RANDOM_SCHEDULES {
        let schedule = random_schedule(seed);
        schedule
            .validate()
            .unwrap_or_else(|error| panic!("seed {seed}: {error}"));
        let text = schedule.to_json_string();
        let back = Schedule::from_json_str(&text).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        assert_eq!(back, schedule, "seed {seed}: value changed");
        assert_eq!(back.to_json_string(), text, "seed {seed}: bytes changed");
        assert_eq!(
            schedule.to_json_string(),
            text,
            "seed {seed}: not deterministic"
        );
    }
}

#[test]
fn floats_are_written_in_shortest_round_trip_form() {
    let mut value = yoga();
    value["control_period"] = json!(0.001);
    value["phases"][0]["contacts"][0]["friction"] = json!(0.1 + 0.2);
    let text = load(&value).expect("valid").to_json_string();
    assert!(text.contains("\"control_period\": 0.001,"), "{text}");
    assert!(text.contains("\"friction\": 0.30000000000000004,"));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, rng_seed: proptest::test_runner::RngSeed::Fixed(5), ..ProptestConfig::default() })]

    /// Cutting, duplicating or replacing bytes of a valid schedule never makes the loader panic.
    #[test]
    fn the_loader_never_panics_on_mutated_text(
        cut in 0usize..4000,
        length in 0usize..40,
        replacement in "[\\[\\]{}\":,0-9a-z.\\-e ]{0,8}",
    ) {
        let text = fixture_text("hop_flight.schedule.json");
        let cut = cut.min(text.len());
        let end = (cut + length).min(text.len());
        let mutated = format!("{}{}{}", &text[..cut], replacement, &text[end..]);
        let _ = Schedule::from_json_str(&mutated);
    }

    /// Replacing any number in a valid schedule by another never makes the loader panic.
    #[test]
    fn the_loader_never_panics_on_changed_numbers(which in 0usize..400, number in any::<f64>()) {
        let text = fixture_text("hop_flight.schedule.json");
        let mut value: Value = serde_json::from_str(&text).expect("JSON");
        let mut count = 0;
        replace_nth_number(&mut value, which, number, &mut count);
        if let Ok(mutated) = serde_json::to_string(&value) {
            let _ = Schedule::from_json_str(&mutated);
        }
    }
}

fn replace_nth_number(value: &mut Value, which: usize, number: f64, count: &mut usize) {
    match value {
        Value::Number(_) => {
            if *count == which {
                *value = serde_json::Number::from_f64(number).map_or(Value::Null, Value::Number);
            }
            *count += 1;
        }
        Value::Array(items) => {
            for item in items {
                replace_nth_number(item, which, number, count);
            }
        }
        Value::Object(map) => {
            for (_, item) in map.iter_mut() {
                replace_nth_number(item, which, number, count);
            }
        }
        _ => {}
    }
}
