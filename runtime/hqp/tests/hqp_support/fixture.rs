//! Problems stored as JSON in the form of `sotc hqp solve`: the controller's stack at the state
//! of its benchmark (`controller_stack.json`, written by `SOT_HQP_PROBLEM=FILE cargo bench -p
//! sot-control --bench controller`: humanoid in double support, 60 variables, 8 contact points,
//! joint position, velocity and torque limits, CoM and posture tasks).

use serde_json::Value;
use sot_hqp::{LevelCapacity, Problem};

/// The controller's stack, as the controller fills it in its benchmark cycle.
pub fn controller_stack() -> Problem {
    parse(include_str!("controller_stack.json"))
}

fn numbers(value: &Value) -> Vec<f64> {
    value
        .as_array()
        .expect("an array of numbers")
        .iter()
        .map(|v| v.as_f64().expect("a number"))
        .collect()
}

fn rows(value: &Value) -> Vec<Vec<f64>> {
    value
        .as_array()
        .expect("an array of rows")
        .iter()
        .map(numbers)
        .collect()
}

/// A problem from its JSON text; the fixtures are trusted, so a malformed one panics.
pub fn parse(text: &str) -> Problem {
    let json: Value = serde_json::from_str(text).expect("the fixture is JSON");
    let n = json["n"].as_u64().expect("`n`") as usize;
    let levels = json["levels"].as_array().expect("`levels`");
    let blocks: Vec<_> = levels
        .iter()
        .map(|level| {
            let eq = &level["equalities"];
            let ineq = &level["inequalities"];
            let bound = |v: &Value| -> Vec<Option<f64>> {
                v.as_array()
                    .expect("bounds")
                    .iter()
                    .map(Value::as_f64)
                    .collect()
            };
            (
                rows(&eq["A"]),
                numbers(&eq["b"]),
                rows(&ineq["C"]),
                bound(&ineq["lower"]),
                bound(&ineq["upper"]),
            )
        })
        .collect();
    let caps: Vec<LevelCapacity> = blocks
        .iter()
        .map(|(a, _, c, _, _)| LevelCapacity {
            equalities: a.len(),
            inequalities: c.len(),
        })
        .collect();
    let mut problem = Problem::new(n, &caps);
    for ((level, json), (a, b, c, lower, upper)) in
        problem.levels.iter_mut().zip(levels).zip(&blocks)
    {
        level.name = json["name"].as_str().unwrap_or_default().to_string();
        level.damping = json["damping"].as_f64().unwrap_or(0.0);
        for (i, row) in a.iter().enumerate() {
            level.equalities.set_row(i, row, b[i]);
        }
        for (i, row) in c.iter().enumerate() {
            level.inequalities.set_row(i, row, lower[i], upper[i]);
        }
    }
    problem
}
