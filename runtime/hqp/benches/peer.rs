//! The solver's half of the side-by-side benchmark with DAQP's hierarchical mode
//! (`runtime/hqp/benches/peer/daqp_peer.py` is the whole benchmark and runs this one): every
//! problem file (the JSON of `sotc hqp solve`) of the directory given as argument is solved cold
//! and warm-started, and one JSON line per problem goes to standard output: the median times,
//! the iterations, the per-level slack norms and `x`, for the driver to compare with DAQP's.
//!
//! Cold: the solver forgets its active set before each solve. Warm: the problem alternates with
//! a copy whose equality targets and finite bounds are moved by [`PERTURBATION`] (relative), each
//! solve starting from the active sets of the other one: two consecutive control cycles.
//!
//! `cargo bench -p sot-hqp --bench peer -- DIR [REPEAT]`.

#[path = "../tests/hqp_support/mod.rs"]
mod hqp_support;

use std::path::{Path, PathBuf};
use std::time::Instant;

use hqp_support::fixture::parse;
use sot_hqp::{Problem, Solver, Status};

/// Relative change of every target and finite bound between the two warm-started cycles.
const PERTURBATION: f64 = 1e-3;
/// Timed solves per problem and mode, unless the command line gives another number.
const REPEAT: usize = 201;

fn main() {
    // `cargo bench` adds `--bench`; the first other argument is the directory.
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let Some(dir) = args.first() else {
        eprintln!(
            "usage: cargo bench -p sot-hqp --bench peer -- DIR [REPEAT]\n\
             DIR holds problems in the JSON of `sotc hqp solve`; the whole benchmark is \
             `python3 runtime/hqp/benches/peer/daqp_peer.py`"
        );
        std::process::exit(2);
    };
    let repeat = match args.get(1).map(|r| r.parse::<usize>()) {
        None => REPEAT,
        Some(Ok(r)) if r > 0 => r,
        Some(_) => {
            eprintln!("error: REPEAT must be a positive integer");
            std::process::exit(2);
        }
    };
    let files = match problem_files(Path::new(dir)) {
        Ok(files) => files,
        Err(e) => {
            eprintln!("error: cannot list `{dir}`: {e}");
            std::process::exit(2);
        }
    };
    for file in files {
        let text = match std::fs::read_to_string(&file) {
            Ok(text) => text,
            Err(e) => {
                eprintln!("error: cannot read `{}`: {e}", file.display());
                std::process::exit(2);
            }
        };
        println!("{}", measure(&file, &parse(&text), repeat));
    }
}

/// The `.json` files of `dir`, sorted by name.
fn problem_files(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    Ok(files)
}

/// `problem` with every equality target and finite bound moved by `PERTURBATION` (relative).
fn perturbed(problem: &Problem) -> Problem {
    let mut next = problem.clone();
    let scale = |v: f64| v + PERTURBATION * v.abs().max(1e-3);
    for level in &mut next.levels {
        for b in level.equalities.b.iter_mut() {
            *b = scale(*b);
        }
        for v in level
            .inequalities
            .lower
            .iter_mut()
            .chain(level.inequalities.upper.iter_mut())
        {
            if v.is_finite() {
                *v = scale(*v);
            }
        }
    }
    next
}

/// Median of `samples` (sorted in place).
fn median(samples: &mut [f64]) -> f64 {
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

/// One JSON line: times, iterations, slacks and `x` of the cold solve.
fn measure(file: &Path, problem: &Problem, repeat: usize) -> String {
    let mut solver = Solver::for_problem(problem);
    let mut cold = Vec::with_capacity(repeat);
    for _ in 0..repeat {
        solver.forget_active_set();
        let start = Instant::now();
        solver.solve(problem);
        cold.push(start.elapsed().as_secs_f64() * 1e6);
    }
    let solution = solver.solution().clone();

    let next = perturbed(problem);
    let cycles = [problem, &next];
    solver.solve(&next);
    let mut warm = Vec::with_capacity(repeat);
    let mut warm_iterations = Vec::with_capacity(repeat);
    for i in 0..repeat {
        let start = Instant::now();
        let iterations = solver.solve(cycles[i % 2]).iterations;
        warm.push(start.elapsed().as_secs_f64() * 1e6);
        warm_iterations.push(iterations as f64);
    }
    let status = match solution.status {
        Status::Optimal => "optimal".to_string(),
        Status::IterationLimit { level } => format!("iteration_limit at level {level}"),
        Status::InvalidInput(defect) => format!("invalid input: {defect:?}"),
    };
    let active: usize = solution.levels.iter().map(|l| l.active.len()).sum();
    let slacks: Vec<String> = solution
        .levels
        .iter()
        .map(|l| format!("{:e}", l.slack_norm))
        .collect();
    let x: Vec<String> = solution.x.iter().map(|v| format!("{v:e}")).collect();
    format!(
        "{{\"file\":{:?},\"status\":{status:?},\"iterations\":{},\"warm_iterations\":{},\
         \"active\":{active},\"cold_us\":{},\"warm_us\":{},\"slack\":[{}],\"x\":[{}]}}",
        file.file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default(),
        solution.iterations,
        median(&mut warm_iterations),
        median(&mut cold),
        median(&mut warm),
        slacks.join(","),
        x.join(","),
    )
}
