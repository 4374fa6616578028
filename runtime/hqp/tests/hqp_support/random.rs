//! Seeded generators of hierarchical problems: random, rank-deficient, infeasible, degenerate,
//! and the humanoid-size stack of the benchmark.

use sot_hqp::{LevelCapacity, Problem};

/// SplitMix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number generators", 2014).
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform integer in `[lo, hi]`.
    pub fn int(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.next_u64() % (hi - lo + 1) as u64) as usize
    }

    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

/// Fills `row` with a random vector: uniform, or small integers (which makes ties likely).
fn random_row(rng: &mut Rng, row: &mut [f64], integer: bool) {
    for v in row.iter_mut() {
        *v = if integer {
            rng.int(0, 2) as f64 - 1.0
        } else {
            rng.uniform(-1.0, 1.0)
        };
    }
}

/// A random problem mixing every hard case: up to `max_n` variables and 1 to 8 levels, rows
/// that are rank-deficient within a level, copied from a level above with another target,
/// duplicated with the same bounds, equal bounds, one-sided and absent bounds, and targets that
/// make levels infeasible.
pub fn random_problem(rng: &mut Rng, max_n: usize) -> Problem {
    let n = rng.int(1, max_n);
    let levels = rng.int(1, 8);
    let caps: Vec<LevelCapacity> = (0..levels)
        .map(|_| LevelCapacity {
            equalities: if rng.chance(0.6) {
                rng.int(0, n + 1)
            } else {
                0
            },
            inequalities: if rng.chance(0.7) {
                rng.int(1, 2 * n + 1)
            } else {
                0
            },
        })
        .collect();
    let mut problem = Problem::new(n, &caps);
    let integer = rng.chance(0.25);
    let mut history: Vec<Vec<f64>> = Vec::new();
    let mut row = vec![0.0; n];
    for (k, cap) in caps.iter().enumerate() {
        let rank_deficient = rng.chance(0.3);
        let basis_rows = rng.int(1, n.max(1));
        let mut basis = vec![vec![0.0; n]; basis_rows];
        for b in basis.iter_mut() {
            random_row(rng, b, integer);
        }
        let level = &mut problem.levels[k];
        for i in 0..cap.equalities {
            make_row(rng, &mut row, &history, &basis, rank_deficient, integer);
            let target = if rng.chance(0.2) {
                0.0
            } else {
                rng.uniform(-2.0, 2.0)
            };
            level.equalities.set_row(i, &row, target);
            history.push(row.clone());
        }
        for i in 0..cap.inequalities {
            make_row(rng, &mut row, &history, &basis, rank_deficient, integer);
            let (lo, mut up) = if rng.chance(0.2) {
                (0.0, rng.uniform(0.0, 1.0))
            } else {
                let a = rng.uniform(-1.5, 1.5);
                let b = rng.uniform(-1.5, 1.5);
                (a.min(b), a.max(b))
            };
            if rng.chance(0.1) {
                up = lo;
            }
            let lower = (!rng.chance(0.3)).then_some(lo);
            let upper = (!rng.chance(0.3)).then_some(up);
            level.inequalities.set_row(i, &row, lower, upper);
            if i > 0 && rng.chance(0.1) {
                // An exact duplicate of the previous row: a tie.
                let prev: Vec<f64> = level.inequalities.c.row(i - 1).to_vec();
                let (pl, pu) = (
                    level.inequalities.lower[i - 1],
                    level.inequalities.upper[i - 1],
                );
                level.inequalities.set_row(
                    i,
                    &prev,
                    pl.is_finite().then_some(pl),
                    pu.is_finite().then_some(pu),
                );
            }
            history.push(level.inequalities.c.row(i).to_vec());
        }
    }
    problem
}

fn make_row(
    rng: &mut Rng,
    row: &mut [f64],
    history: &[Vec<f64>],
    basis: &[Vec<f64>],
    rank_deficient: bool,
    integer: bool,
) {
    if !history.is_empty() && rng.chance(0.15) {
        let src = &history[rng.int(0, history.len() - 1)];
        let scale = if rng.chance(0.5) {
            1.0
        } else {
            rng.uniform(-2.0, 2.0)
        };
        for (r, s) in row.iter_mut().zip(src) {
            *r = scale * s;
        }
    } else if rank_deficient {
        row.fill(0.0);
        for b in basis {
            let w = if integer {
                rng.int(0, 2) as f64 - 1.0
            } else {
                rng.uniform(-1.0, 1.0)
            };
            for (r, v) in row.iter_mut().zip(b) {
                *r += w * v;
            }
        }
    } else {
        random_row(rng, row, integer);
    }
}

/// Sizes of the humanoid-size stack: n = 70 (46 accelerations and 24 contact-force components);
/// 18 equality rows at the top, 130 two-sided inequality rows, then tasks of 3, 6, 6 and 30 rows.
pub fn humanoid_capacities() -> (usize, Vec<LevelCapacity>) {
    let eq = |m| LevelCapacity {
        equalities: m,
        inequalities: 0,
    };
    (
        70,
        vec![
            eq(18),
            LevelCapacity {
                equalities: 0,
                inequalities: 130,
            },
            eq(3),
            eq(6),
            eq(6),
            eq(30),
        ],
    )
}

/// A humanoid-size problem: dense dynamics-like rows on top, limits as box-like and coupled
/// rows (torque rows mix accelerations and forces), friction-like rows on the forces, and tasks
/// whose targets push a handful of limits active. Cycle `cycle` adds to every coefficient, target
/// and bound a change of at most `perturbation`, so that cycles mimic consecutive control cycles.
pub fn humanoid_problem(seed: u64, cycle: u64, perturbation: f64) -> Problem {
    let (n, caps) = humanoid_capacities();
    let mut problem = Problem::new(n, &caps);
    let mut rng = Rng::new(seed);
    let mut noise = Rng::new(seed.wrapping_mul(31).wrapping_add(cycle));
    let mut jitter = |v: f64| v + perturbation * noise.uniform(-1.0, 1.0);
    let mut row = vec![0.0; n];
    // Top: 6 floating-base dynamics rows (accelerations and forces) and 12 contact rows.
    for i in 0..18 {
        for (j, r) in row.iter_mut().enumerate() {
            let structural = if i < 6 {
                true
            } else {
                j < 46 && (j + i) % 3 != 0
            };
            *r = if structural {
                jitter(rng.uniform(-1.0, 1.0))
            } else {
                0.0
            };
        }
        problem.levels[0]
            .equalities
            .set_row(i, &row, jitter(rng.uniform(-0.5, 0.5)));
    }
    // Limits: 40 torque rows (mixed), 46 acceleration boxes, 24 friction rows, 20 coupled rows.
    for i in 0..130 {
        row.fill(0.0);
        if i < 40 {
            for r in row.iter_mut() {
                *r = jitter(rng.uniform(-0.3, 0.3));
            }
        } else if i < 86 {
            row[i - 40] = 1.0;
        } else if i < 110 {
            let f = 46 + (i - 86);
            row[f] = 1.0;
            row[46 + (i - 86 + 2) % 24] = jitter(-0.5);
        } else {
            for r in row[..46].iter_mut() {
                *r = jitter(rng.uniform(-0.2, 0.2));
            }
        }
        let width = rng.uniform(0.6, 1.4);
        let center = rng.uniform(-0.2, 0.2);
        problem.levels[1].inequalities.set_row(
            i,
            &row,
            Some(jitter(center - width)),
            Some(jitter(center + width)),
        );
    }
    // Tasks: CoM (3), two placements (6, 6) and a posture-like task (30).
    for (k, m, gain) in [(2, 3, 2.0), (3, 6, 1.5), (4, 6, 1.5), (5, 30, 1.2)] {
        for i in 0..m {
            for r in row.iter_mut() {
                *r = jitter(rng.uniform(-1.0, 1.0));
            }
            problem.levels[k]
                .equalities
                .set_row(i, &row, jitter(gain * rng.uniform(-1.0, 1.0)));
        }
    }
    problem
}
