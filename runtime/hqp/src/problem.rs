//! The hierarchical problem: levels of equality and two-sided inequality rows on preallocated,
//! row-major storage that the controller fills in place each cycle.

/// A dense row-major matrix with a fixed row capacity and a variable number of used rows.
///
/// The storage is allocated once; [`RowMatrix::set_rows`] changes how many rows are used without
/// allocating, so a controller can switch contacts on and off between cycles.
#[derive(Clone, Debug, PartialEq)]
pub struct RowMatrix {
    /// Entries, row after row, `(capacity × cols)`.
    data: Vec<f64>,
    /// Rows in use, at most `capacity`.
    rows: usize,
    /// Rows allocated.
    capacity: usize,
    /// Columns, the number of variables `n`.
    cols: usize,
}

impl RowMatrix {
    /// Zero matrix with `capacity` rows allocated, all of them in use, and `cols` columns.
    pub fn zeros(capacity: usize, cols: usize) -> Self {
        RowMatrix {
            data: vec![0.0; capacity * cols],
            rows: capacity,
            capacity,
            cols,
        }
    }

    /// Rows in use.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Rows allocated.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Columns.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Uses the first `rows` rows. Panics when `rows` exceeds the capacity, which is a
    /// programming error of the caller, not a run-time condition.
    pub fn set_rows(&mut self, rows: usize) {
        assert!(
            rows <= self.capacity,
            "{rows} rows exceed the capacity {}",
            self.capacity
        );
        self.rows = rows;
    }

    /// Row `i < capacity`, `(cols)`; rows past the rows in use may be filled before use.
    #[inline]
    pub fn row(&self, i: usize) -> &[f64] {
        debug_assert!(i < self.capacity);
        &self.data[i * self.cols..(i + 1) * self.cols]
    }

    /// Mutable row `i < capacity`, `(cols)`.
    #[inline]
    pub fn row_mut(&mut self, i: usize) -> &mut [f64] {
        debug_assert!(i < self.capacity);
        &mut self.data[i * self.cols..(i + 1) * self.cols]
    }

    /// Entry `(i, j)`.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.row(i)[j]
    }

    /// Sets entry `(i, j)`.
    pub fn set(&mut self, i: usize, j: usize, value: f64) {
        self.row_mut(i)[j] = value;
    }

    /// The used rows as one slice, `(rows × cols)`.
    pub fn as_slice(&self) -> &[f64] {
        &self.data[..self.rows * self.cols]
    }
}

/// The equality rows `A x = b` of a level.
#[derive(Clone, Debug, PartialEq)]
pub struct Equalities {
    /// `A`, `(rows × n)`.
    pub a: RowMatrix,
    /// `b`, `(capacity)`; the first `a.rows()` entries are used.
    pub b: Vec<f64>,
}

impl Equalities {
    /// Zero rows with room for `capacity` rows on `n` variables, all in use.
    pub fn zeros(capacity: usize, n: usize) -> Self {
        Equalities {
            a: RowMatrix::zeros(capacity, n),
            b: vec![0.0; capacity],
        }
    }

    /// Rows in use.
    pub fn rows(&self) -> usize {
        self.a.rows()
    }

    /// Uses the first `rows` rows (see [`RowMatrix::set_rows`]).
    pub fn set_rows(&mut self, rows: usize) {
        self.a.set_rows(rows);
    }

    /// Sets row `i` to `coefficients · x = target`.
    pub fn set_row(&mut self, i: usize, coefficients: &[f64], target: f64) {
        self.a.row_mut(i).copy_from_slice(coefficients);
        self.b[i] = target;
    }
}

/// The two-sided inequality rows `lower ≤ C x ≤ upper` of a level. An absent side is stored as
/// an infinite bound (`-inf` below, `+inf` above).
#[derive(Clone, Debug, PartialEq)]
pub struct Inequalities {
    /// `C`, `(rows × n)`.
    pub c: RowMatrix,
    /// Lower bounds, `(capacity)`, `-inf` when absent.
    pub lower: Vec<f64>,
    /// Upper bounds, `(capacity)`, `+inf` when absent.
    pub upper: Vec<f64>,
}

impl Inequalities {
    /// Rows with no bounds, room for `capacity` rows on `n` variables, all in use.
    pub fn zeros(capacity: usize, n: usize) -> Self {
        Inequalities {
            c: RowMatrix::zeros(capacity, n),
            lower: vec![f64::NEG_INFINITY; capacity],
            upper: vec![f64::INFINITY; capacity],
        }
    }

    /// Rows in use.
    pub fn rows(&self) -> usize {
        self.c.rows()
    }

    /// Uses the first `rows` rows (see [`RowMatrix::set_rows`]).
    pub fn set_rows(&mut self, rows: usize) {
        self.c.set_rows(rows);
    }

    /// Sets row `i` to `lower ≤ coefficients · x ≤ upper`, `None` marking an absent side.
    pub fn set_row(
        &mut self,
        i: usize,
        coefficients: &[f64],
        lower: Option<f64>,
        upper: Option<f64>,
    ) {
        self.c.row_mut(i).copy_from_slice(coefficients);
        self.lower[i] = lower.unwrap_or(f64::NEG_INFINITY);
        self.upper[i] = upper.unwrap_or(f64::INFINITY);
    }
}

/// Row capacities of one level, fixed when the solver is built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LevelCapacity {
    /// Largest number of equality rows.
    pub equalities: usize,
    /// Largest number of inequality rows.
    pub inequalities: usize,
}

/// One priority level.
#[derive(Clone, Debug, PartialEq)]
pub struct Level {
    /// Name used in diagnostics (for example the task's name).
    pub name: String,
    /// Equality rows.
    pub equalities: Equalities,
    /// Inequality rows.
    pub inequalities: Inequalities,
    /// Damping `μ ≥ 0`: the level minimises `½‖w‖² + ½μ²‖x − x₀‖²`, with `x₀` the optimum of the
    /// levels above. Zero gives the strict, undamped least-squares slack.
    pub damping: f64,
    /// Damping that switches on only near a singularity of the level, when `damping` is zero;
    /// `None` keeps the strict optimum everywhere.
    pub adaptive_damping: Option<AdaptiveDamping>,
}

/// The law of a level's adaptive damping (Chiaverini 1997, after Nakamura and Hanafusa 1986,
/// and Deo and Walker 1995): with `σ` and `s` the smallest and the largest pivot of the
/// row-pivoted LQ factorisation of the level's rows projected onto the null space of the rows
/// held above (estimates of their smallest and largest singular values, so `σ / s` is the
/// inverse of their condition number), the level is damped by
/// `μ² = (1 − (σ / (ε s))²) (μ_max s)²` when `σ < ε s`, and not at all otherwise. Away from a
/// singularity the level's optimum is then the strict one, bit for bit. The ratio, not `σ`
/// alone, decides: the projection shrinks rows that the levels above nearly determine (the
/// CoM through the dynamics) without making the level ill-conditioned.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveDamping {
    /// `ε`: the relative size of the smallest pivot under which the damping switches on, in
    /// `(0, 1]`.
    pub threshold: f64,
    /// `μ_max`: the relative damping at an exact singularity, `> 0`.
    pub max: f64,
}

impl AdaptiveDamping {
    /// The damping `μ` for the smallest pivot `sigma` and the largest pivot `scale`.
    pub fn damping(&self, sigma: f64, scale: f64) -> f64 {
        let edge = self.threshold * scale;
        if sigma >= edge || scale <= 0.0 {
            return 0.0;
        }
        let ratio = sigma / edge;
        (1.0 - ratio * ratio).sqrt() * self.max * scale
    }

    fn is_valid(&self) -> bool {
        self.threshold > 0.0 && self.threshold <= 1.0 && self.max > 0.0 && self.max.is_finite()
    }
}

impl Level {
    /// A level with all `capacity` rows in use, zero coefficients, zero targets, absent bounds
    /// and no damping.
    pub fn new(name: impl Into<String>, n: usize, capacity: LevelCapacity) -> Self {
        Level {
            name: name.into(),
            equalities: Equalities::zeros(capacity.equalities, n),
            inequalities: Inequalities::zeros(capacity.inequalities, n),
            damping: 0.0,
            adaptive_damping: None,
        }
    }

    /// The row capacities of this level.
    pub fn capacity(&self) -> LevelCapacity {
        LevelCapacity {
            equalities: self.equalities.a.capacity(),
            inequalities: self.inequalities.c.capacity(),
        }
    }
}

/// What the freedom left by all levels is used for.
#[derive(Clone, Debug, PartialEq)]
pub enum Regularization {
    /// The least-norm `x`.
    LeastNorm,
    /// The `x` closest to this target, `(n)`.
    Target(Vec<f64>),
    /// Nothing: `x` is the first optimum the active-set search reaches.
    Off,
}

/// A hierarchical least-squares problem on `n` variables, levels in decreasing priority.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// Number of variables.
    n: usize,
    /// Levels, the first one has the highest priority.
    pub levels: Vec<Level>,
    /// Use of the remaining freedom.
    pub regularization: Regularization,
}

impl Problem {
    /// A problem on `n` variables with one level per capacity, named `level 1`, `level 2`…
    pub fn new(n: usize, capacities: &[LevelCapacity]) -> Self {
        let levels = capacities
            .iter()
            .enumerate()
            .map(|(k, c)| Level::new(format!("level {}", k + 1), n, *c))
            .collect();
        Problem {
            n,
            levels,
            regularization: Regularization::LeastNorm,
        }
    }

    /// Number of variables.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Row capacities of each level.
    pub fn capacities(&self) -> Vec<LevelCapacity> {
        self.levels.iter().map(Level::capacity).collect()
    }

    /// The first defect of the data that makes the problem ill-posed: a non-finite coefficient
    /// or target, a NaN bound, `lower > upper`, a negative damping or a badly sized target.
    pub fn defect(&self) -> Option<Defect> {
        for (k, level) in self.levels.iter().enumerate() {
            if !(level.damping >= 0.0 && level.damping.is_finite())
                || level.adaptive_damping.is_some_and(|law| !law.is_valid())
            {
                return Some(Defect::Damping { level: k });
            }
            let eq = &level.equalities;
            for i in 0..eq.rows() {
                if !all_finite(eq.a.row(i)) || !eq.b[i].is_finite() {
                    return Some(Defect::NonFinite {
                        level: k,
                        kind: super::RowKind::Equality,
                        row: i,
                    });
                }
            }
            let ineq = &level.inequalities;
            for i in 0..ineq.rows() {
                let (l, u) = (ineq.lower[i], ineq.upper[i]);
                if !all_finite(ineq.c.row(i)) || l.is_nan() || u.is_nan() {
                    return Some(Defect::NonFinite {
                        level: k,
                        kind: super::RowKind::Inequality,
                        row: i,
                    });
                }
                if l > u || l == f64::INFINITY || u == f64::NEG_INFINITY {
                    return Some(Defect::EmptyInterval { level: k, row: i });
                }
            }
        }
        if let Regularization::Target(target) = &self.regularization {
            if target.len() != self.n || !target.iter().all(|v| v.is_finite()) {
                return Some(Defect::Target);
            }
        }
        None
    }
}

/// Whether every entry is finite: `v · 0` is zero for a finite `v` and NaN otherwise, and a NaN
/// survives the sum. Eight lanes and no early exit let the loop run as vector code.
fn all_finite(a: &[f64]) -> bool {
    let mut acc = [0.0f64; 8];
    let mut chunks = a.chunks_exact(8);
    for c in &mut chunks {
        for l in 0..8 {
            acc[l] += c[l] * 0.0;
        }
    }
    let tail: f64 = chunks.remainder().iter().map(|v| v * 0.0).sum();
    acc.iter().sum::<f64>() + tail == 0.0
}

/// Why a problem is ill-posed; the solver returns [`super::Status::InvalidInput`] with it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Defect {
    /// A coefficient, target or bound of this row is NaN or infinite (bounds may be infinite).
    NonFinite {
        /// Level index, from 0.
        level: usize,
        /// Block of the row.
        kind: super::RowKind,
        /// Row index in its block.
        row: usize,
    },
    /// The inequality row has `lower > upper`, or a bound on the wrong infinite side.
    EmptyInterval {
        /// Level index, from 0.
        level: usize,
        /// Inequality row index.
        row: usize,
    },
    /// The damping of this level is negative or not finite, or its adaptive law is out of range.
    Damping {
        /// Level index, from 0.
        level: usize,
    },
    /// The regularisation target does not have `n` finite entries.
    Target,
    /// The problem does not fit the sizes the solver was built for: another `n`, another number
    /// of levels, or more rows in use than a level's capacity in the solver.
    Shape,
}
