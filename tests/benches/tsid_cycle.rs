//! Our control cycle on the problem of TSID's Talos demo (`tests/benches/tsid/talos_tsid.sot`:
//! Talos full, nv = 50, two sole contacts, a CoM sway, the right hand held, the posture, torque
//! and velocity bounds), for the side-by-side comparison with TSID's C++ library that
//! `tests/benches/tsid/compare.py` runs: the piece is run in the simulator from its start state
//! for its whole 10 s (2,000 cycles), and every `Controller::step` is timed, with its shares
//! (dynamics, tasks, rows, solve). Prints one JSON line.
//!
//! Run with `cargo bench -p sot-tests --bench tsid_cycle` (or through `compare.py`).

#[path = "../tests/scenario_support/mod.rs"]
mod scenario_support;

use std::time::Duration;

use scenario_support::{compile, ClosedLoop};

/// The piece.
const PIECE: &str = "tests/benches/tsid/talos_tsid.sot";
/// The cycles left out at the start: the first cycles solve cold.
const WARM_UP: usize = 10;

fn quantile(sorted: &[Duration], q: f64) -> f64 {
    let k = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[k].as_secs_f64() * 1e6
}

fn main() {
    let piece = compile(PIECE);
    let nv = piece.model.nv();
    let horizon = piece.schedule.horizon;
    let mut closed = ClosedLoop::new(&piece);
    let mut cycles: Vec<Duration> = Vec::new();
    let mut shares = [Duration::ZERO; 4];
    loop {
        let state = closed.read();
        if state.t >= horizon - 1e-9 {
            break;
        }
        let warm = state.tick as usize >= WARM_UP;
        let elapsed = closed.step();
        if warm {
            let timing = closed.controller().timing();
            cycles.push(elapsed);
            for (share, part) in
                shares
                    .iter_mut()
                    .zip([timing.dynamics, timing.tasks, timing.problem, timing.solve])
            {
                *share += part;
            }
        }
    }
    let total: Duration = shares.iter().sum();
    let share = |k: usize| shares[k].as_secs_f64() / total.as_secs_f64();
    let n = cycles.len();
    cycles.sort();
    println!(
        "{{\"side\": \"sot\", \"nv\": {nv}, \"cycles\": {n}, \"median_us\": {:.1}, \"p99_us\": {:.1}, \
         \"shares\": {{\"dynamics\": {:.3}, \"tasks\": {:.3}, \"rows\": {:.3}, \"solve\": {:.3}}}}}",
        quantile(&cycles, 0.5),
        quantile(&cycles, 0.99),
        share(0),
        share(1),
        share(2),
        share(3)
    );
}
