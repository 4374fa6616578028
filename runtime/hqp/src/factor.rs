//! The orthogonal factorisation of the rows that hold the iterate: `T Q = [L 0]`.
//!
//! `T` stacks the rows kept fixed by the levels above (equalities and violated inequalities) and
//! the working set of inequality rows at a bound. `Q` is orthogonal, `(n × n)`; its first `rank`
//! columns `Y` span the rows and the others `Z` their null space, in which every later step moves.
//! `L` is lower triangular, `(rank × rank)`. Rows are appended by one Householder reflection and
//! removed by a sweep of plane rotations (Golub and Van Loan, Matrix Computations 2013, §6.5), so
//! the working set changes in `O(n²)` without refactorising.

// Triangular solves and sweeps read as in the book with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::kernels::{
    axpy, combine_rows, dot, dot_rows, dot_rows2, dot_rows_sparse, givens, householder, is_sparse,
    norm, reflect_columns, reflect_columns_chain, reflect_rows, rotate_rows,
};
use super::wy::{reflect_columns_wy, WyScratch};
use super::{Bound, RowRef};

/// Length of a block's chain of reflections from which [`Factor::add_block`] applies them to
/// `Q` in the compact WY form rather than one pair at a time.
const WY_MIN_CHAIN: usize = 6;

/// Relative norm below which a row, projected on the null space of the rows already held, is
/// taken as dependent on them and not added.
pub const RANK_TOL: f64 = 1e-10;

/// [`RANK_TOL`] for a row to fix (an equality, or an inequality violated at its level's
/// optimum). A row to fix that is this close to the rows held has its value set by them to
/// this relative accuracy, while fixing it would lock a direction of the null space for the
/// levels below: a decision that rounding flips at [`RANK_TOL`] (a posture row of the
/// controller's stack, at 2e-11 to 1e-10 of its norm, entered or not depending on the order of
/// the operations, and with it the least-norm solution moved by 5.8).
pub const FIXED_RANK_TOL: f64 = 1e-8;

/// The rank tolerance of a row of kind `tag`.
fn rank_tol(tag: Tag) -> f64 {
    match tag {
        Tag::Fixed(_) => FIXED_RANK_TOL,
        Tag::Held { .. } => RANK_TOL,
    }
}

/// Relative weight of a held row in a dependent row's expansion above which the dependent row
/// replaces it (see [`Factor::add_or_swap`]).
pub const SWAP_TOL: f64 = 1e-8;

/// Outcome of [`Factor::add_or_swap`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Added {
    /// The row was independent and is added.
    Yes,
    /// The row replaced this held row, on which it depended.
    Swapped(Tag),
    /// The row replaced this held row, but then failed to enter: the caller adds the held row
    /// back.
    Lost(Tag),
    /// The row depends on fixed rows only and is not added.
    Dependent,
}

/// What a row of the factorisation stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tag {
    /// A row of a level above kept at its optimal value: an equality row, or an inequality row
    /// violated at the optimum of its level.
    Fixed(RowRef),
    /// An inequality row of a level above held at one of its bounds (the working set).
    Held {
        /// Global index of the inequality row.
        index: usize,
        /// The bound it is held at.
        bound: Bound,
    },
}

/// `T Q = [L 0]` on preallocated storage, with `T` of at most `n` independent rows.
#[derive(Clone, Debug)]
pub struct Factor {
    /// Number of variables.
    n: usize,
    /// Number of rows held.
    rank: usize,
    /// `Qᵀ`, row-major `(n × n)`: row `j` is column `j` of `Q`, so that every update and product
    /// runs along contiguous rows of length `n` without horizontal sums.
    qt: Vec<f64>,
    /// `L`, row-major `(n × n)`, lower triangular in its leading `(rank × rank)` block.
    l: Vec<f64>,
    /// What each held row stands for, `(rank)` used.
    tags: Vec<Tag>,
    /// Scratch vector, `(n)`.
    scratch: Vec<f64>,
    /// Plane rotations `(c, s)` of a removal sweep, `(2n)`.
    rotations: Vec<f64>,
    /// `vᵀ Qᵀ[r..]` of a reflection, `(n)`.
    column_sum: Vec<f64>,
    /// The reflections of a block: row of the block holding `v`, first column, `τ`,
    /// `(max_block)` capacity.
    chain: Vec<(usize, usize, f64)>,
    /// Sums of two consecutive reflections of a chain, `(2n)`.
    chain_sum: Vec<f64>,
    /// Incremented by every change of the rows held, so that callers can tell whether rows they
    /// projected on `Z` are still current.
    version: u64,
    /// Whether `Q = I` (no row added since the last reset).
    identity: bool,
    /// Coordinates `row Q` of a block of rows being added, row-major `(max_block × n)`.
    block: Vec<f64>,
    /// Norms of the rows of the block, `(max_block)`.
    block_norm: Vec<f64>,
    /// Storage of the WY form of a block's chain.
    wy: WyScratch,
    /// The reflection of the last row added alone: the version after it, its position `r` and
    /// `τ`; its vector is `last_v[..n − r]`.
    last_reflection: Option<(u64, usize, f64)>,
    /// The vector of that reflection, `(n)`.
    last_v: Vec<f64>,
}

impl Factor {
    /// Allocates the factorisation of zero rows on `n` variables, taking blocks of at most
    /// `max_block` rows at once.
    pub fn new(n: usize, max_block: usize) -> Self {
        // A warm start adds up to `n` held rows as one block.
        let max_block = max_block.max(n);
        let mut f = Factor {
            n,
            rank: 0,
            qt: vec![0.0; n * n],
            l: vec![0.0; n * n],
            tags: Vec::with_capacity(n + max_block),
            scratch: vec![0.0; n],
            rotations: vec![0.0; 2 * n],
            column_sum: vec![0.0; n],
            chain: Vec::with_capacity(max_block),
            chain_sum: vec![0.0; 2 * n],
            version: 0,
            identity: true,
            block: vec![0.0; max_block * n],
            block_norm: vec![0.0; max_block],
            wy: WyScratch::new(max_block.min(n), n),
            last_reflection: None,
            last_v: vec![0.0; n],
        };
        f.reset();
        f
    }

    /// Drops every row: `Q = I`.
    pub fn reset(&mut self) {
        self.version += 1;
        self.identity = true;
        self.rank = 0;
        self.tags.clear();
        self.qt.fill(0.0);
        for i in 0..self.n {
            self.qt[i * self.n + i] = 1.0;
        }
    }

    /// Changes with every change of the rows held.
    pub fn version(&self) -> u64 {
        self.version
    }

    /// Number of rows held, the dimension of the range `Y`.
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// Dimension of the null space `Z`.
    pub fn nullity(&self) -> usize {
        self.n - self.rank
    }

    /// What the held rows stand for, `(rank)`.
    pub fn tags(&self) -> &[Tag] {
        &self.tags
    }

    /// Appends `row` unless it depends on the rows held; returns whether it was added.
    ///
    /// `v = row Q`; one reflection of `v[rank..]` onto the first axis, applied to the columns
    /// `rank..n` of `Q`, makes the new row of `L` equal to `[v[..rank], β]`.
    pub fn add(&mut self, row: &[f64], tag: Tag) -> bool {
        let n = self.n;
        if self.rank == n {
            return false;
        }
        let v = &mut self.scratch;
        if self.identity {
            v.copy_from_slice(row);
        } else {
            dot_rows_sparse(v, &self.qt, n, row);
        }
        let r = self.rank;
        let row_norm = norm(row);
        if norm(&v[r..]) <= rank_tol(tag) * row_norm || row_norm == 0.0 {
            return false;
        }
        let (tau, beta) = householder(&mut v[r..]);
        reflect_columns(&mut self.qt, n, r, &v[r..], tau, &mut self.column_sum);
        self.last_v[..n - r].copy_from_slice(&v[r..]);
        let l_row = &mut self.l[r * n..(r + 1) * n];
        l_row[..r].copy_from_slice(&v[..r]);
        l_row[r] = beta;
        self.tags.push(tag);
        self.rank += 1;
        self.version += 1;
        self.identity = false;
        self.last_reflection = Some((self.version, r, tau));
        true
    }

    /// Brings `J = M Z` of `m` rows, projected when the factorisation was at version `since`,
    /// to the current null space when the only change since is one row added by
    /// [`Factor::add`]: that row's reflection `H` of the columns of `Z`, then `J H` without its
    /// first column (which went to `Y`), in `O(m nullity)` instead of the `O(m nullity n)` of
    /// [`Factor::project_rows`]. Returns `false`, leaving `jz` alone, otherwise.
    pub fn update_projection(&self, since: u64, m: usize, jz: &mut [f64]) -> bool {
        let Some((version, r, tau)) = self.last_reflection else {
            return false;
        };
        if version != self.version || since.checked_add(1) != Some(version) {
            return false;
        }
        let old = self.n - r;
        let v = &self.last_v[..old];
        for row in jz[..m * old].chunks_exact_mut(old) {
            if tau != 0.0 {
                let s = tau * dot(row, v);
                axpy(-s, v, row);
            }
        }
        for a in 0..m {
            jz.copy_within(a * old + 1..(a + 1) * old, a * (old - 1));
        }
        true
    }

    /// Appends rows in order, each given with its coordinates `row Z (nullity)` in the current
    /// null space, skipping the rows that depend on the rows held and on the rows before them.
    /// Sets `added[i]` for each row; returns the number added.
    ///
    /// The same reflections as [`Factor::add`], but the coordinates `row Q` of every row are
    /// formed once from `row Y` and the given `row Z`, then updated by each reflection, which
    /// saves the `row Q` products of the rows that a level's step already projected.
    pub fn add_block<'a>(
        &mut self,
        rows: impl Iterator<Item = (&'a [f64], &'a [f64], Tag)>,
        added: &mut [bool],
    ) -> usize {
        let (n, r0) = (self.n, self.rank);
        let mut m = 0;
        let mut pending = None;
        for (row, z_part, tag) in rows {
            self.block[m * n + r0..(m + 1) * n].copy_from_slice(&z_part[..n - r0]);
            self.block_coordinates(m, row, r0, &mut pending);
            self.block_norm[m] = norm(row);
            // The tag waits in the tags list, past the rows held, until its row is added.
            self.tags.push(tag);
            m += 1;
        }
        self.finish_coordinates(pending, r0);
        self.reflect_block(m, added)
    }

    /// Appends rows in order, as [`Factor::add`] one by one would (the same reflections, up to
    /// rounding), skipping the rows that depend on the rows held and on the rows before them.
    /// Sets `added[i]` for each row; returns the number added. At most the block capacity of
    /// rows.
    pub fn add_rows<'a>(
        &mut self,
        rows: impl Iterator<Item = (&'a [f64], Tag)>,
        added: &mut [bool],
    ) -> usize {
        let n = self.n;
        let mut m = 0;
        let mut pending = None;
        for (row, tag) in rows {
            self.block_coordinates(m, row, n, &mut pending);
            self.block_norm[m] = norm(row);
            self.tags.push(tag);
            m += 1;
        }
        self.finish_coordinates(pending, n);
        self.reflect_block(m, added)
    }

    /// Writes the first `cols` coordinates `row Q` of `row` into row `m` of the block. A dense
    /// row waits in `pending` for a second one, so that the pair takes one pass over `Q`;
    /// [`Factor::finish_coordinates`] writes the one left waiting.
    fn block_coordinates<'a>(
        &mut self,
        m: usize,
        row: &'a [f64],
        cols: usize,
        pending: &mut Option<(usize, &'a [f64])>,
    ) {
        let n = self.n;
        if self.identity {
            self.block[m * n..m * n + cols].copy_from_slice(&row[..cols]);
        } else if is_sparse(row) {
            dot_rows_sparse(&mut self.block[m * n..m * n + cols], &self.qt, n, row);
        } else if let Some((first, first_row)) = pending.take() {
            let (head, tail) = self.block.split_at_mut(m * n);
            let out_first = &mut head[first * n..first * n + cols];
            dot_rows2(
                out_first,
                &mut tail[..cols],
                &self.qt[..cols * n],
                n,
                first_row,
                row,
            );
        } else {
            *pending = Some((m, row));
        }
    }

    /// The coordinates of the row [`Factor::block_coordinates`] left waiting, if any.
    fn finish_coordinates(&mut self, pending: Option<(usize, &[f64])>, cols: usize) {
        if let Some((first, row)) = pending {
            let n = self.n;
            dot_rows(
                &mut self.block[first * n..first * n + cols],
                &self.qt,
                n,
                0,
                row,
            );
        }
    }

    /// Capacity of [`Factor::add_block`] and [`Factor::add_rows`], in rows.
    pub fn block_capacity(&self) -> usize {
        self.block_norm.len()
    }

    /// The reflections of the `m` rows in `block` (coordinates `row Q`, tags pushed past the
    /// rows held), applied to `Q` together.
    fn reflect_block(&mut self, m: usize, added: &mut [bool]) -> usize {
        let (n, r0) = (self.n, self.rank);
        let mut count = 0;
        self.chain.clear();
        for i in 0..m {
            let r = self.rank;
            added[i] = false;
            if r == n {
                continue;
            }
            let (head, tail) = self.block.split_at_mut((i + 1) * n);
            let w = &mut head[i * n..];
            let row_norm = self.block_norm[i];
            // The tag of row i waits at `r0 + i` (the swaps below touch earlier places only).
            let tol = rank_tol(self.tags[r0 + i]);
            if row_norm == 0.0 || norm(&w[r..]) <= tol * row_norm {
                continue;
            }
            let (tau, beta) = householder(&mut w[r..]);
            // Q takes the block's reflections in one chain, below; vᵢ stays in row i.
            self.chain.push((i, r, tau));
            reflect_rows(tail, n, 0..m - i - 1, r, &w[r..], tau);
            let l_row = &mut self.l[r * n..(r + 1) * n];
            l_row[..r].copy_from_slice(&w[..r]);
            l_row[r] = beta;
            self.tags.swap(r, r0 + i);
            self.rank += 1;
            added[i] = true;
            count += 1;
        }
        if self.chain.len() >= WY_MIN_CHAIN {
            reflect_columns_wy(
                &mut self.qt,
                n,
                &self.chain,
                &self.block,
                &mut self.wy,
                self.identity,
            );
        } else {
            reflect_columns_chain(
                &mut self.qt,
                n,
                &self.chain,
                &self.block,
                &mut self.chain_sum,
            );
        }
        // Tags of the rows added are in place; drop those of the rows skipped.
        self.tags.truncate(self.rank);
        if count > 0 {
            self.version += 1;
            self.identity = false;
        }
        count
    }

    /// Adds a row to fix. When it depends on the rows held, and a held inequality row has a
    /// weight in its expansion `row = Σ cⱼ Tⱼ`, that held row gives way to it: it stays at its
    /// bound anyway, implied by the fixed rows, and a later release cannot unfix the new row.
    pub fn add_or_swap(&mut self, row: &[f64], tag: Tag) -> Added {
        if self.add(row, tag) {
            return Added::Yes;
        }
        let (n, r) = (self.n, self.rank);
        let v = &mut self.scratch;
        dot_rows_sparse(v, &self.qt, n, row);
        // row Q = [cᵀ L, 0]: back substitution of Lᵀ c = v[..r], in place.
        solve_lower_transposed(&self.l, n, &mut v[..r]);
        let mut best: Option<(usize, f64)> = None;
        for (j, tag) in self.tags.iter().enumerate() {
            if let Tag::Held { .. } = tag {
                let weight = v[j].abs() * norm(&self.l[j * n..j * n + j + 1]);
                if best.is_none_or(|(_, w)| weight > w) {
                    best = Some((j, weight));
                }
            }
        }
        match best {
            Some((j, weight)) if weight > SWAP_TOL * norm(row) => {
                let old = self.tags[j];
                self.remove(j);
                if self.add(row, tag) {
                    Added::Swapped(old)
                } else {
                    Added::Lost(old)
                }
            }
            _ => Added::Dependent,
        }
    }

    /// Removes the held row at position `k`; rotations of columns `(j, j + 1)`, `j ≥ k`, restore
    /// the triangle of `L` and keep `T Q = [L 0]`.
    pub fn remove(&mut self, k: usize) {
        self.version += 1;
        let n = self.n;
        debug_assert!(k < self.rank);
        for i in k..self.rank - 1 {
            self.l.copy_within((i + 1) * n..(i + 1) * n + i + 2, i * n);
        }
        self.tags.remove(k);
        self.rank -= 1;
        let rank = self.rank;
        // The rotations of the sweep, `(c, s)` of columns `(j, j + 1)` in `rotations[2j..]`.
        let rotations = &mut self.rotations;
        for j in k..rank {
            let (c, s, r) = givens(self.l[j * n + j], self.l[j * n + j + 1]);
            rotations[2 * j] = c;
            rotations[2 * j + 1] = s;
            self.l[j * n + j] = r;
            self.l[j * n + j + 1] = 0.0;
            for i in j + 1..rank {
                let (a, b) = (self.l[i * n + j], self.l[i * n + j + 1]);
                self.l[i * n + j] = c * a + s * b;
                self.l[i * n + j + 1] = -s * a + c * b;
            }
        }
        // The same rotations of the columns (j, j + 1) of Q, rows of Qᵀ.
        for j in k..rank {
            let (c, s) = (rotations[2 * j], rotations[2 * j + 1]);
            let (head, tail) = self.qt.split_at_mut((j + 1) * n);
            rotate_rows(&mut head[j * n..], &mut tail[..n], c, s);
        }
    }

    /// Drops the rows added last, keeping the first `rank` rows. `Q` stays valid unchanged.
    pub fn truncate(&mut self, rank: usize) {
        debug_assert!(rank <= self.rank);
        self.version += 1;
        self.rank = rank;
        self.tags.truncate(rank);
    }

    /// `J = M Z` for the rows `M` given by `rows`, written row-major into `out`, `(m × nullity)`.
    pub fn project_rows<'a>(&self, rows: impl Iterator<Item = &'a [f64]>, out: &mut [f64]) {
        let (n, r, z) = (self.n, self.rank, self.nullity());
        let basis = &self.qt[r * n..];
        // A dense row waits for a second one: the pair takes one pass over `Z`.
        let mut pending: Option<(usize, &[f64])> = None;
        for (a, m_row) in rows.enumerate() {
            if self.identity {
                out[a * z..(a + 1) * z].copy_from_slice(m_row);
            } else if is_sparse(m_row) {
                dot_rows_sparse(&mut out[a * z..(a + 1) * z], basis, n, m_row);
            } else if let Some((first, first_row)) = pending.take() {
                let (head, tail) = out.split_at_mut(a * z);
                let out_first = &mut head[first * z..(first + 1) * z];
                dot_rows2(out_first, &mut tail[..z], basis, n, first_row, m_row);
            } else {
                pending = Some((a, m_row));
            }
        }
        if let Some((first, first_row)) = pending {
            dot_rows(&mut out[first * z..(first + 1) * z], basis, n, 0, first_row);
        }
    }

    /// `p = Z dz`, `dz (nullity)`, `p (n)`.
    pub fn null_to_full(&self, dz: &[f64], p: &mut [f64]) {
        let (n, r) = (self.n, self.rank);
        let p = &mut p[..n];
        p.fill(0.0);
        combine_rows(p, 1.0, &dz[..n - r], &self.qt[r * n..], n, 0);
    }

    /// `dz = Zᵀ v`, `v (n)`, `dz (nullity)` used.
    pub fn full_to_null(&self, v: &[f64], dz: &mut [f64]) {
        let (n, r) = (self.n, self.rank);
        dot_rows(&mut dz[..n - r], &self.qt[r * n..], n, 0, v);
    }

    /// Multipliers `ν (rank)` of the held rows for the gradient `g (n)`: `Tᵀ ν = −g` in the
    /// least-squares sense, that is `Lᵀ ν = −Yᵀ g` by back substitution.
    pub fn multipliers(&self, g: &[f64], nu: &mut [f64]) {
        let (n, r) = (self.n, self.rank);
        let nu = &mut nu[..r];
        dot_rows(nu, &self.qt, n, 0, g);
        for v in nu.iter_mut() {
            *v = -*v;
        }
        solve_lower_transposed(&self.l, n, nu);
    }

    /// The least-norm correction `d (n)` with `T d = rhs`: `L y = rhs` forward, then `d = Y y`.
    /// `rhs (rank)` is overwritten with `y`.
    pub fn range_step(&self, rhs: &mut [f64], d: &mut [f64]) {
        let (n, r) = (self.n, self.rank);
        for j in 0..r {
            let s = rhs[j] - dot(&self.l[j * n..j * n + j], &rhs[..j]);
            rhs[j] = s / self.l[j * n + j];
        }
        let d = &mut d[..n];
        d.fill(0.0);
        combine_rows(d, 1.0, &rhs[..r], &self.qt, n, 0);
    }
}

/// Solves `Lᵀ y = b` in place for the leading `(b.len() × b.len())` block of the row-major
/// lower triangle `l` with row length `stride`, by columns of `Lᵀ`: once `yⱼ` is known, row `j`
/// of `L` (contiguous) leaves `b[..j]` (Golub and Van Loan 2013, Algorithm 3.1.4, column form).
fn solve_lower_transposed(l: &[f64], stride: usize, b: &mut [f64]) {
    for j in (0..b.len()).rev() {
        let y = b[j] / l[j * stride + j];
        b[j] = y;
        axpy(-y, &l[j * stride..j * stride + j], &mut b[..j]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::RowKind;

    fn tag(row: usize) -> Tag {
        Tag::Fixed(RowRef {
            level: 0,
            kind: RowKind::Equality,
            row,
        })
    }

    #[test]
    fn a_projection_updated_by_each_added_row_equals_a_fresh_one() {
        let n = 9;
        let row = |i: usize| -> Vec<f64> {
            (0..n)
                .map(|j| {
                    (((i * 7 + j * 3) % 11) as f64 - 5.0) * 0.3 + if i == j { 1.0 } else { 0.0 }
                })
                .collect()
        };
        let objective: Vec<Vec<f64>> = (20..24).map(row).collect();
        let m = objective.len();
        let mut f = Factor::new(n, 4);
        let mut jz = vec![0.0; m * n];
        f.project_rows(objective.iter().map(|r| r.as_slice()), &mut jz);
        for i in 0..6 {
            let since = f.version();
            assert!(f.add(&row(i), tag(i)));
            assert!(f.update_projection(since, m, &mut jz));
            let z = f.nullity();
            let mut fresh = vec![0.0; m * n];
            f.project_rows(objective.iter().map(|r| r.as_slice()), &mut fresh);
            for (a, b) in jz[..m * z].iter().zip(&fresh[..m * z]) {
                assert!((a - b).abs() < 1e-12, "after {} rows: {a} vs {b}", i + 1);
            }
        }
        // Two changes since the projection: no update.
        let since = f.version();
        f.add(&row(7), tag(7));
        f.remove(0);
        assert!(!f.update_projection(since, m, &mut jz));
    }

    /// Checks `T Q = [L 0]` and `QᵀQ = I` for the rows in `rows`.
    fn check(f: &Factor, rows: &[Vec<f64>]) {
        let n = f.n;
        assert_eq!(rows.len(), f.rank);
        for a in 0..n {
            for b in 0..n {
                let s: f64 = (0..n).map(|i| f.qt[a * n + i] * f.qt[b * n + i]).sum();
                assert!((s - f64::from(a == b)).abs() < 1e-12, "Q not orthogonal");
            }
        }
        for (k, row) in rows.iter().enumerate() {
            for c in 0..n {
                let tq: f64 = (0..n).map(|i| row[i] * f.qt[c * n + i]).sum();
                let l = if c <= k { f.l[k * n + c] } else { 0.0 };
                assert!((tq - l).abs() < 1e-12, "T Q != [L 0] at ({k}, {c})");
            }
        }
    }

    #[test]
    fn adding_and_removing_rows_keeps_the_factorisation_exact() {
        let n = 5;
        let mut f = Factor::new(n, 4);
        let mut rows: Vec<Vec<f64>> = Vec::new();
        for k in 0..4 {
            let row: Vec<f64> = (0..n).map(|i| ((k * 7 + i * 3) % 5) as f64 - 1.5).collect();
            assert!(f.add(&row, tag(k)));
            rows.push(row);
            check(&f, &rows);
        }
        f.remove(1);
        rows.remove(1);
        check(&f, &rows);
        f.remove(0);
        rows.remove(0);
        check(&f, &rows);
    }

    #[test]
    fn a_row_to_fix_replaces_the_held_row_it_depends_on() {
        let mut f = Factor::new(2, 4);
        let held = Tag::Held {
            index: 0,
            bound: Bound::Upper,
        };
        assert!(f.add(&[1.0, 0.0], held));
        assert!(f.add(&[0.0, 1.0], tag(0)));
        assert_eq!(f.add_or_swap(&[1.0, 1.0], tag(1)), Added::Swapped(held));
        check(&f, &[vec![0.0, 1.0], vec![1.0, 1.0]]);
        assert_eq!(f.add_or_swap(&[0.0, 2.0], tag(2)), Added::Dependent);
    }

    #[test]
    fn a_block_gives_the_factorisation_of_rows_added_one_by_one() {
        let n = 5;
        let mut f = Factor::new(n, 4);
        let first: Vec<f64> = vec![1.0, -2.0, 0.5, 0.0, 3.0];
        assert!(f.add(&first, tag(0)));
        let rows: Vec<Vec<f64>> = vec![
            vec![0.0, 1.0, 1.0, -1.0, 0.5],
            vec![0.0, 2.0, 2.0, -2.0, 1.0],
            vec![2.0, 0.0, 1.0, 1.0, -1.0],
        ];
        let z = f.nullity();
        let mut projected = vec![0.0; rows.len() * z];
        f.project_rows(rows.iter().map(|r| r.as_slice()), &mut projected);
        let mut added = [false; 3];
        let items = rows
            .iter()
            .enumerate()
            .map(|(i, r)| (r.as_slice(), &projected[i * z..(i + 1) * z], tag(i + 1)));
        assert_eq!(f.add_block(items, &mut added), 2);
        assert_eq!(added, [true, false, true]);
        assert_eq!(f.tags(), &[tag(0), tag(1), tag(3)]);
        check(&f, &[first, rows[0].clone(), rows[2].clone()]);
    }

    #[test]
    fn a_dependent_row_is_not_added() {
        let mut f = Factor::new(3, 4);
        assert!(f.add(&[1.0, 2.0, 0.0], tag(0)));
        assert!(f.add(&[0.0, 1.0, 1.0], tag(1)));
        assert!(!f.add(&[2.0, 5.0, 1.0], tag(2)));
        assert_eq!(f.rank(), 2);
    }
}
