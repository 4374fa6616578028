//! A chain of Householder reflections applied at once in the compact WY form.
//!
//! The reflections `Hⱼ = I − τⱼ uⱼ uⱼᵀ`, `j = 0 … k−1`, with `uⱼ` zero before its entry `j`,
//! satisfy `H₀ H₁ ⋯ H_{k−1} = I − U T Uᵀ` with `T` upper triangular (Schreiber and Van Loan,
//! "A storage-efficient WY representation for products of Householder transformations", SIAM J.
//! Sci. Stat. Comput. 1989; Golub and Van Loan, Matrix Computations 2013, §5.1.7). Applying them
//! in order from the left is then `B ← B − U (Tᵀ (Uᵀ B))`: two matrix products that run on
//! register tiles instead of `2k` passes over `B`, the same flops at a higher rate.

// Tiles read as in the book with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::kernels::dot;

/// Rows of a register tile.
const TILE_ROWS: usize = 4;
/// Columns of a register tile: two 256-bit or one 512-bit register per row.
const TILE_COLS: usize = 8;

/// Storage for chains of at most `max_chain` reflections on rows of length `n`.
#[derive(Clone, Debug)]
pub struct WyScratch {
    /// `Uᵀ`, row-major `(max_chain × n)`, with row stride the number of rows reflected.
    ut: Vec<f64>,
    /// `U`, row-major `(n × max_chain)`, with row stride the length of the chain.
    u: Vec<f64>,
    /// `T`, row-major `(max_chain × max_chain)`.
    t: Vec<f64>,
    /// `Uᵀ B` and `Tᵀ Uᵀ B`, row-major `(max_chain × n)` each.
    w: Vec<f64>,
    /// `U[:, ..j]ᵀ uⱼ`, `(max_chain)`.
    g: Vec<f64>,
}

impl WyScratch {
    /// Allocates the storage.
    pub fn new(max_chain: usize, n: usize) -> Self {
        WyScratch {
            ut: vec![0.0; max_chain * n],
            u: vec![0.0; max_chain * n],
            t: vec![0.0; max_chain * max_chain],
            w: vec![0.0; 2 * max_chain * n],
            g: vec![0.0; max_chain],
        }
    }

    /// Largest chain the storage takes.
    pub fn capacity(&self) -> usize {
        self.g.len()
    }
}

/// The same as [`super::kernels::reflect_columns_chain`]: the chain `chain[j] = (b, r₀ + j, τⱼ)`
/// of Householder vectors `vectors[b, r₀ + j..stride]` (row-major with row length `stride`,
/// leading entry 1) reflects the rows `r₀..` of `data` in order, `data ← H_{k−1} ⋯ H₀ data`.
/// The chain must fit `scratch`. With `identity`, `data` is the identity (and `r₀ = 0`): then
/// `Uᵀ B = Uᵀ` needs no product, which saves a third of the flops.
pub fn reflect_columns_wy(
    data: &mut [f64],
    stride: usize,
    chain: &[(usize, usize, f64)],
    vectors: &[f64],
    scratch: &mut WyScratch,
    identity: bool,
) {
    let Some(&(_, r0, _)) = chain.first() else {
        return;
    };
    let k = chain.len();
    let m = data.len() / stride - r0;
    debug_assert!(k <= scratch.capacity() && k <= m);
    let WyScratch { ut, u, t, w, g } = scratch;
    let (ut, u) = (&mut ut[..k * m], &mut u[..m * k]);
    let (t, w) = (&mut t[..k * k], &mut w[..2 * k * stride]);
    // Uᵀ, dense, with the zeros before each vector's leading entry.
    for (j, &(b, r, _)) in chain.iter().enumerate() {
        debug_assert_eq!(r, r0 + j);
        let row = &mut ut[j * m..(j + 1) * m];
        row[..j].fill(0.0);
        row[j..].copy_from_slice(&vectors[b * stride + r..(b + 1) * stride]);
        for (i, &x) in row.iter().enumerate() {
            u[i * k + j] = x;
        }
    }
    // T column by column: T[..j, j] = −τⱼ T[..j, ..j] (U[:, ..j]ᵀ uⱼ), T[j, j] = τⱼ.
    for (j, &(_, _, tau)) in chain.iter().enumerate() {
        let uj = &ut[j * m + j..(j + 1) * m];
        for l in 0..j {
            g[l] = dot(&ut[l * m + j..(l + 1) * m], uj);
        }
        for l in 0..j {
            let mut s = 0.0;
            for p in l..j {
                s += t[l * k + p] * g[p];
            }
            t[l * k + j] = -tau * s;
        }
        t[j * k + j] = tau;
        for l in j + 1..k {
            t[l * k + j] = 0.0;
        }
    }
    let b = &mut data[r0 * stride..];
    debug_assert!(!identity || (r0 == 0 && m == stride));
    apply(b, stride, &Chain { k, m, ut, u, t }, w, identity);
}

/// The WY form of a chain of `k` reflections of `m` rows, row-major.
#[derive(Clone, Copy)]
struct Chain<'a> {
    k: usize,
    m: usize,
    /// `Uᵀ (k × m)`.
    ut: &'a [f64],
    /// `U (m × k)`.
    u: &'a [f64],
    /// `T (k × k)`.
    t: &'a [f64],
}

/// `B ← B − U Tᵀ Uᵀ B`; with `identity`, `B = I` and `Uᵀ B = Uᵀ`.
#[inline(always)]
fn apply(b: &mut [f64], n: usize, chain: &Chain<'_>, w: &mut [f64], identity: bool) {
    #[cfg(target_arch = "x86_64")]
    {
        let fma = std::arch::is_x86_feature_detected!("fma");
        if fma && std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU supports AVX-512F and FMA, checked at run time just above.
            return unsafe { apply_avx512(b, n, chain, w, identity) };
        }
        if fma && std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 and FMA, checked at run time just above.
            return unsafe { apply_avx2(b, n, chain, w, identity) };
        }
    }
    apply_body(b, n, chain, w, identity)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,fma")]
unsafe fn apply_avx512(b: &mut [f64], n: usize, chain: &Chain<'_>, w: &mut [f64], identity: bool) {
    apply_body(b, n, chain, w, identity)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn apply_avx2(b: &mut [f64], n: usize, chain: &Chain<'_>, w: &mut [f64], identity: bool) {
    apply_body(b, n, chain, w, identity)
}

/// `B ← B − U Tᵀ Uᵀ B` with `B (m × n)` row-major.
#[inline(always)]
fn apply_body(b: &mut [f64], n: usize, chain: &Chain<'_>, w: &mut [f64], identity: bool) {
    let Chain { k, m, ut, u, t } = *chain;
    let (w, v) = w.split_at_mut(k * n);
    if identity {
        w.copy_from_slice(&ut[..k * n]);
    } else {
        // W = Uᵀ B: W[j] sums the rows i ≥ j of B, where uⱼ may be nonzero.
        tiled_product::<true>(w, k, b, n, m, Terms::From, u, k);
    }
    // V = Tᵀ W (T is upper triangular), then B −= U V (U lower trapezoidal).
    tiled_product::<true>(v, k, w, n, k, Terms::UpTo, t, k);
    tiled_product::<false>(b, m, v, n, k, Terms::UpTo, ut, m);
}

/// Which rows of `W` a row `i` of a [`tiled_product`] sums, the others meeting zeros of `A`.
#[derive(Clone, Copy)]
enum Terms {
    /// Rows `j ≥ i`.
    From,
    /// Rows `j ≤ i`.
    UpTo,
}

/// `out[i] = Σⱼ A[j, i] W[j]` (`ASSIGN`) or `out[i] −= …`, for the `rows` rows of `out` and
/// the `terms` rows `j` of `W` that `Terms` names, on register tiles. `A` is row-major with row
/// stride `stride`; `out` and `W` have rows of length `n`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn tiled_product<const ASSIGN: bool>(
    out: &mut [f64],
    rows: usize,
    w: &[f64],
    n: usize,
    terms: usize,
    which: Terms,
    a: &[f64],
    stride: usize,
) {
    let mut i = 0;
    while i < rows {
        let r = if i + TILE_ROWS <= rows { TILE_ROWS } else { 1 };
        let range = match which {
            Terms::From => i..terms,
            Terms::UpTo => 0..terms.min(i + r),
        };
        let mut c = 0;
        while c < n {
            let cols = tile_cols(n - c);
            let tile = Tile {
                i,
                c,
                range: range.clone(),
                stride,
            };
            match (r, cols) {
                (TILE_ROWS, TILE_COLS) => tile.run::<TILE_ROWS, TILE_COLS, ASSIGN>(out, w, n, a),
                (TILE_ROWS, 4) => tile.run::<TILE_ROWS, 4, ASSIGN>(out, w, n, a),
                (TILE_ROWS, _) => tile.run::<TILE_ROWS, 1, ASSIGN>(out, w, n, a),
                (_, TILE_COLS) => tile.run::<1, TILE_COLS, ASSIGN>(out, w, n, a),
                (_, 4) => tile.run::<1, 4, ASSIGN>(out, w, n, a),
                _ => tile.run::<1, 1, ASSIGN>(out, w, n, a),
            }
            c += cols;
        }
        i += r;
    }
}

/// Width of the next tile when `left` columns remain.
#[inline(always)]
fn tile_cols(left: usize) -> usize {
    if left >= TILE_COLS {
        TILE_COLS
    } else if left >= 4 {
        4
    } else {
        1
    }
}

/// One tile of [`tiled_product`]: rows `i..i + R` and columns `c..c + C` of `out`, summing the
/// rows `range` of `W`.
struct Tile {
    i: usize,
    c: usize,
    range: std::ops::Range<usize>,
    stride: usize,
}

impl Tile {
    #[inline(always)]
    fn run<const R: usize, const C: usize, const ASSIGN: bool>(
        &self,
        out: &mut [f64],
        w: &[f64],
        n: usize,
        a: &[f64],
    ) {
        let Tile { i, c, stride, .. } = *self;
        let mut acc = [[0.0f64; C]; R];
        for j in self.range.clone() {
            let wj: &[f64; C] = w[j * n + c..j * n + c + C].try_into().expect("a tile row");
            let aj: &[f64; R] = a[j * stride + i..j * stride + i + R]
                .try_into()
                .expect("a tile column");
            for x in 0..R {
                for l in 0..C {
                    acc[x][l] = aj[x].mul_add(wj[l], acc[x][l]);
                }
            }
        }
        for x in 0..R {
            let row = &mut out[(i + x) * n + c..(i + x) * n + c + C];
            for l in 0..C {
                if ASSIGN {
                    row[l] = acc[x][l];
                } else {
                    row[l] -= acc[x][l];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::{householder, reflect_columns};

    #[test]
    fn the_wy_form_equals_the_reflections_one_by_one() {
        for (n, r0, k) in [
            (11, 2, 3),
            (23, 0, 9),
            (60, 5, 30),
            (70, 40, 30),
            (17, 1, 16),
        ] {
            let data: Vec<f64> = (0..n * n).map(|x| ((x * 29) % 13) as f64 - 6.0).collect();
            // Householder vectors in every other row of a block, the last with τ = 0.
            let mut vectors = vec![0.0; 2 * k * n];
            let mut chain = Vec::new();
            for j in 0..k {
                let (b, r) = (2 * j, r0 + j);
                let v = &mut vectors[b * n + r..(b + 1) * n];
                for (i, x) in v.iter_mut().enumerate() {
                    *x = if j + 1 == k && i > 0 {
                        0.0
                    } else {
                        ((i * 7 + j * 5) % 9) as f64 - 4.0 + 0.1
                    };
                }
                let (tau, _) = householder(v);
                chain.push((b, r, tau));
            }
            let mut single = data.clone();
            let mut sum = vec![0.0; n];
            for &(b, r, tau) in &chain {
                let v = &vectors[b * n + r..(b + 1) * n];
                reflect_columns(&mut single, n, r, v, tau, &mut sum);
            }
            let mut blocked = data;
            let mut scratch = WyScratch::new(k, n);
            reflect_columns_wy(&mut blocked, n, &chain, &vectors, &mut scratch, false);
            let scale = single.iter().fold(0.0f64, |s, x| s.max(x.abs()));
            for (a, b) in blocked.iter().zip(&single) {
                assert!((a - b).abs() <= 1e-12 * scale, "{n} {r0} {k}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn the_wy_form_of_the_identity_equals_the_reflections_one_by_one() {
        for (n, k) in [(7, 6), (23, 9), (70, 18)] {
            let mut identity = vec![0.0; n * n];
            for i in 0..n {
                identity[i * n + i] = 1.0;
            }
            let mut vectors = vec![0.0; k * n];
            let mut chain = Vec::new();
            for j in 0..k {
                let v = &mut vectors[j * n + j..(j + 1) * n];
                for (i, x) in v.iter_mut().enumerate() {
                    *x = ((i * 5 + j * 3) % 7) as f64 - 3.0 + 0.2;
                }
                let (tau, _) = householder(v);
                chain.push((j, j, tau));
            }
            let mut single = identity.clone();
            let mut sum = vec![0.0; n];
            for &(b, r, tau) in &chain {
                let v = &vectors[b * n + r..(b + 1) * n];
                reflect_columns(&mut single, n, r, v, tau, &mut sum);
            }
            let mut scratch = WyScratch::new(k, n);
            let mut general = identity.clone();
            reflect_columns_wy(&mut general, n, &chain, &vectors, &mut scratch, false);
            let mut special = identity;
            reflect_columns_wy(&mut special, n, &chain, &vectors, &mut scratch, true);
            for ((a, b), c) in special.iter().zip(&single).zip(&general) {
                assert!((a - b).abs() <= 1e-13, "{n} {k}: {a} vs {b}");
                assert!((a - c).abs() <= 1e-13, "{n} {k}: {a} vs {c}");
            }
        }
    }
}
