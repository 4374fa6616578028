//! `sotc hqp solve PROBLEM.json [--repeat N]`: solves a hierarchical QP given as JSON and prints
//! the solution as JSON, for users debugging a stack of tasks.
//!
//! Input: `{"n": N, "levels": [{"name": "...", "equalities": {"A": [[...]], "b": [...]},
//! "inequalities": {"C": [[...]], "lower": [...], "upper": [...]}, "damping": μ}]}`, where `null`
//! marks a missing bound and every block of a level may be absent. Output: `{"x": [...],
//! "levels": [{"name", "slack_norm", "active", "conflicts"}], "iterations", "status"}`, and with
//! `--repeat N` the median solve times in microseconds.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use serde::{Deserialize, Serialize};
use sot_hqp::{Bound, LevelCapacity, Problem, RowKind, Solution, Solver, Status};

/// Subcommands of `sotc hqp`.
#[derive(Debug, clap::Subcommand)]
pub enum Command {
    /// Solve the problem in a JSON file and print the solution as JSON.
    Solve {
        /// The problem, `{"n": N, "levels": [...]}`.
        problem: PathBuf,
        /// Solve this many times and report the median solve time in microseconds.
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
        repeat: Option<u32>,
    },
}

/// Runs `sotc hqp`.
pub fn run(command: Command) -> ExitCode {
    let Command::Solve { problem, repeat } = command;
    let text = match std::fs::read_to_string(&problem) {
        Ok(text) => text,
        Err(e) => {
            eprintln!("error: cannot read `{}`: {e}", problem.display());
            return ExitCode::from(2);
        }
    };
    let parsed = match parse(&text) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("{}", e.render(&problem));
            return ExitCode::from(1);
        }
    };
    let mut solver = Solver::for_problem(&parsed.problem);
    let solution = solver.solve(&parsed.problem).clone();
    let mut output = render(&parsed, &solution);
    if let Some(n) = repeat {
        let cold = median_micros(n, || {
            solver.forget_active_set();
            solver.solve(&parsed.problem);
        });
        let warm = median_micros(n, || {
            solver.solve(&parsed.problem);
        });
        output.timing = Some(TimingJson {
            repeat: n,
            median_cold_us: cold,
            median_warm_us: warm,
        });
    }
    match serde_json::to_string_pretty(&output) {
        Ok(s) => println!("{s}"),
        Err(e) => {
            eprintln!("error: cannot print the solution: {e}");
            return ExitCode::from(2);
        }
    }
    ExitCode::SUCCESS
}

/// Median wall time of `n` calls of `f`, in microseconds.
fn median_micros(n: u32, mut f: impl FnMut()) -> f64 {
    let mut times: Vec<f64> = (0..n)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64() * 1e6
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// The JSON form of a problem, as read.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ProblemJson {
    n: usize,
    levels: Vec<LevelJson>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LevelJson {
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    equalities: Option<EqualitiesJson>,
    #[serde(default)]
    inequalities: Option<InequalitiesJson>,
    #[serde(default)]
    damping: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct EqualitiesJson {
    #[serde(rename = "A")]
    a: Vec<Vec<f64>>,
    b: Vec<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct InequalitiesJson {
    #[serde(rename = "C")]
    c: Vec<Vec<f64>>,
    lower: Vec<Option<f64>>,
    upper: Vec<Option<f64>>,
}

/// A problem read from JSON, with the level names.
#[derive(Debug)]
struct Parsed {
    problem: Problem,
}

/// Why a problem file is malformed.
#[derive(Debug, PartialEq)]
struct InputError {
    /// What is wrong, lowercase, identifiers in backticks.
    message: String,
    /// `line:column` for syntax errors, or the JSON path of the offending value.
    place: Place,
    /// What to change.
    help: &'static str,
}

#[derive(Debug, PartialEq)]
enum Place {
    /// A position in the text.
    Text { line: usize, column: usize },
    /// A JSON path such as `levels[1].inequalities.C[3]`.
    Path(String),
}

impl InputError {
    fn at(path: String, message: String, help: &'static str) -> Self {
        InputError {
            message,
            place: Place::Path(path),
            help,
        }
    }

    fn render(&self, file: &Path) -> String {
        let location = match &self.place {
            Place::Text { line, column } => format!("{}:{line}:{column}", file.display()),
            Place::Path(path) => format!("{} at `{path}`", file.display()),
        };
        format!(
            "error: {}\n  --> {location}\nhelp: {}",
            self.message, self.help
        )
    }
}

const SHAPE_HELP: &str =
    "the problem is `{\"n\": N, \"levels\": [{\"name\": \"...\", \"equalities\": \
     {\"A\": [[...]], \"b\": [...]}, \"inequalities\": {\"C\": [[...]], \"lower\": [...], \
     \"upper\": [...]}}]}`, with `null` for a missing bound";

/// Reads and checks a problem.
fn parse(text: &str) -> Result<Parsed, InputError> {
    let raw: ProblemJson = serde_json::from_str(text).map_err(|e| InputError {
        message: format!("invalid problem: {}", strip_position(&e.to_string())),
        place: Place::Text {
            line: e.line(),
            column: e.column(),
        },
        help: SHAPE_HELP,
    })?;
    let n = raw.n;
    if n == 0 {
        return Err(InputError::at(
            "n".into(),
            "`n` is 0".into(),
            "give at least one variable",
        ));
    }
    let capacities: Vec<LevelCapacity> = raw
        .levels
        .iter()
        .map(|l| LevelCapacity {
            equalities: l.equalities.as_ref().map_or(0, |e| e.a.len()),
            inequalities: l.inequalities.as_ref().map_or(0, |c| c.c.len()),
        })
        .collect();
    let mut problem = Problem::new(n, &capacities);
    for (k, (level, out)) in raw.levels.iter().zip(&mut problem.levels).enumerate() {
        if let Some(name) = &level.name {
            out.name.clone_from(name);
        }
        if let Some(d) = level.damping {
            if d < 0.0 {
                return Err(InputError::at(
                    format!("levels[{k}].damping"),
                    format!("`damping` is {d}, negative"),
                    "give a damping of zero or more",
                ));
            }
            out.damping = d;
        }
        if let Some(eq) = &level.equalities {
            let base = format!("levels[{k}].equalities");
            same_length(&base, "b", eq.b.len(), "A", eq.a.len())?;
            for (i, row) in eq.a.iter().enumerate() {
                row_length(&format!("{base}.A[{i}]"), row.len(), n)?;
                out.equalities.set_row(i, row, eq.b[i]);
            }
        }
        if let Some(ineq) = &level.inequalities {
            let base = format!("levels[{k}].inequalities");
            same_length(&base, "lower", ineq.lower.len(), "C", ineq.c.len())?;
            same_length(&base, "upper", ineq.upper.len(), "C", ineq.c.len())?;
            for (i, row) in ineq.c.iter().enumerate() {
                row_length(&format!("{base}.C[{i}]"), row.len(), n)?;
                let (lo, up) = (ineq.lower[i], ineq.upper[i]);
                if let (Some(l), Some(u)) = (lo, up) {
                    if l > u {
                        return Err(InputError::at(
                            format!("{base}.lower[{i}]"),
                            format!("row {i} has `lower` {l} above `upper` {u}"),
                            "give `lower ≤ upper`, or equal bounds for an equality",
                        ));
                    }
                }
                out.inequalities.set_row(i, row, lo, up);
            }
        }
    }
    Ok(Parsed { problem })
}

/// serde_json appends " at line L column C"; the place is printed separately.
fn strip_position(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(i) => message[..i].to_string(),
        None => message.to_string(),
    }
}

fn same_length(
    base: &str,
    name: &str,
    len: usize,
    matrix: &str,
    rows: usize,
) -> Result<(), InputError> {
    if len == rows {
        return Ok(());
    }
    Err(InputError::at(
        format!("{base}.{name}"),
        format!("`{name}` has {len} entries but `{matrix}` has {rows} rows"),
        "give one entry per row of the matrix",
    ))
}

fn row_length(path: &str, len: usize, n: usize) -> Result<(), InputError> {
    if len == n {
        return Ok(());
    }
    Err(InputError::at(
        path.to_string(),
        format!("row has {len} coefficients but `n` is {n}"),
        "give every row exactly `n` coefficients",
    ))
}

fn bound_name(bound: Bound) -> &'static str {
    match bound {
        Bound::Lower => "lower",
        Bound::Upper => "upper",
    }
}

fn status_name(status: Status) -> String {
    match status {
        Status::Optimal => "optimal".into(),
        Status::IterationLimit { level } => format!("iteration_limit at level {level}"),
        Status::InvalidInput(defect) => format!("invalid_input: {defect:?}"),
    }
}

/// The solution as printed, fields in the order of the issue's contract.
#[derive(Debug, Serialize)]
struct SolutionJson {
    x: Vec<f64>,
    levels: Vec<LevelJsonOut>,
    iterations: usize,
    status: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    timing: Option<TimingJson>,
}

#[derive(Debug, Serialize)]
struct LevelJsonOut {
    name: String,
    slack_norm: f64,
    active: Vec<usize>,
    active_bounds: Vec<&'static str>,
    conflicts: Vec<ConflictJson>,
}

#[derive(Debug, Serialize)]
struct ConflictJson {
    level: String,
    kind: &'static str,
    row: usize,
    weight: f64,
}

#[derive(Debug, Serialize)]
struct TimingJson {
    repeat: u32,
    median_cold_us: f64,
    median_warm_us: f64,
}

/// The solution as JSON.
fn render(parsed: &Parsed, solution: &Solution) -> SolutionJson {
    let problem = &parsed.problem;
    let levels = problem
        .levels
        .iter()
        .zip(&solution.levels)
        .map(|(level, report)| LevelJsonOut {
            name: level.name.clone(),
            slack_norm: report.slack_norm,
            active: report.active.iter().map(|a| a.row).collect(),
            active_bounds: report.active.iter().map(|a| bound_name(a.bound)).collect(),
            conflicts: report
                .conflicts
                .iter()
                .map(|c| ConflictJson {
                    level: problem.levels[c.row.level].name.clone(),
                    kind: match c.row.kind {
                        RowKind::Equality => "equality",
                        RowKind::Inequality => "inequality",
                    },
                    row: c.row.row,
                    weight: c.weight,
                })
                .collect(),
        })
        .collect();
    SolutionJson {
        x: solution.x.clone(),
        levels,
        iterations: solution.iterations,
        status: status_name(solution.status),
        timing: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_two_level_problem_is_solved_and_rendered() {
        let text = r#"{"n": 2, "levels": [
            {"name": "reach", "equalities": {"A": [[1, 1]], "b": [2]}},
            {"name": "limit", "inequalities": {"C": [[1, 0]], "lower": [null], "upper": [0.5]}}
        ]}"#;
        let parsed = parse(text).unwrap();
        let mut solver = Solver::for_problem(&parsed.problem);
        let out = render(&parsed, solver.solve(&parsed.problem));
        assert_eq!(out.status, "optimal");
        assert!((out.x[0] - 0.5).abs() < 1e-12 && (out.x[1] - 1.5).abs() < 1e-12);
        assert_eq!(out.levels[1].name, "limit");
        assert_eq!(out.levels[1].active, [0]);
        let text = serde_json::to_string(&out).unwrap();
        // The keys keep the contract's order: x, levels (name first), iterations, status.
        let at = |key: &str| text.find(key).unwrap();
        assert!(text.starts_with("{\"x\":["), "{text}");
        assert!(at("\"levels\":[{\"name\":\"reach\"") < at("\"iterations\""));
        assert!(at("\"iterations\"") < at("\"status\""));
    }

    #[test]
    fn a_row_of_the_wrong_length_is_named_by_its_path() {
        let text = r#"{"n": 2, "levels": [{"inequalities":
            {"C": [[1, 0], [1]], "lower": [0, 0], "upper": [1, 1]}}]}"#;
        let err = parse(text).unwrap_err();
        assert_eq!(err.place, Place::Path("levels[0].inequalities.C[1]".into()));
        assert_eq!(err.message, "row has 1 coefficients but `n` is 2");
    }

    #[test]
    fn a_syntax_error_gives_line_and_column() {
        let err = parse("{\"n\": 2,\n \"levels\": [}").unwrap_err();
        assert!(matches!(err.place, Place::Text { line: 2, .. }), "{err:?}");
        assert!(err
            .render(Path::new("p.json"))
            .starts_with("error: invalid problem: "));
    }

    #[test]
    fn unknown_fields_and_crossed_bounds_are_rejected() {
        let err = parse(r#"{"n": 1, "levels": [{"equalitie": {}}]}"#).unwrap_err();
        assert!(
            err.message.contains("unknown field `equalitie`"),
            "{}",
            err.message
        );
        let err = parse(
            r#"{"n": 1, "levels": [{"inequalities": {"C": [[1]], "lower": [2], "upper": [1]}}]}"#,
        )
        .unwrap_err();
        assert_eq!(
            err.place,
            Place::Path("levels[0].inequalities.lower[0]".into())
        );
    }
}
