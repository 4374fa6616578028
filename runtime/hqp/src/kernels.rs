//! Dense kernels on contiguous slices: dot products, axpy and Householder reflections.
//!
//! The solver stores every matrix row-major in preallocated `Vec<f64>`, so each kernel works on
//! contiguous rows and the compiler can vectorise it.

/// Dot product of two slices of equal length.
#[inline(always)]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    debug_assert_eq!(a.len(), b.len());
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    // Eight independent lanes over exact chunks let the compiler emit packed multiply-adds.
    let mut acc = [0.0f64; 8];
    let mut ca = a.chunks_exact(8);
    let mut cb = b.chunks_exact(8);
    for (x, y) in (&mut ca).zip(&mut cb) {
        for l in 0..8 {
            acc[l] += x[l] * y[l];
        }
    }
    let mut s = ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
    for (x, y) in ca.remainder().iter().zip(cb.remainder()) {
        s += x * y;
    }
    s
}

/// `y += alpha * x` on slices of equal length.
#[inline(always)]
pub fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    debug_assert_eq!(x.len(), y.len());
    let n = x.len().min(y.len());
    let (x, y) = (&x[..n], &mut y[..n]);
    let mut cx = x.chunks_exact(4);
    let mut cy = y.chunks_exact_mut(4);
    for (xs, ys) in (&mut cx).zip(&mut cy) {
        for l in 0..4 {
            ys[l] += alpha * xs[l];
        }
    }
    for (xi, yi) in cx.remainder().iter().zip(cy.into_remainder()) {
        *yi += alpha * xi;
    }
}

/// Euclidean norm, computed without overflow for the magnitudes met in control.
#[inline]
pub fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// Largest absolute entry.
#[inline]
pub fn norm_inf(a: &[f64]) -> f64 {
    a.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// Turns `v` into a Householder vector in place and returns `(tau, beta)` such that
/// `(I - tau v vᵀ) v_original = beta e₁`, with `v[0] = 1` afterwards.
///
/// Golub and Van Loan, Matrix Computations 4th ed. 2013, Algorithm 5.1.1. When the tail is
/// already zero, `tau = 0` and the reflection is the identity.
pub fn householder(v: &mut [f64]) -> (f64, f64) {
    let alpha = v[0];
    let tail = dot(&v[1..], &v[1..]);
    if tail == 0.0 {
        v[0] = 1.0;
        return (0.0, alpha);
    }
    let norm = (alpha * alpha + tail).sqrt();
    // beta = -sign(alpha) ‖v‖ avoids cancellation in v[0] - beta.
    let beta = if alpha >= 0.0 { -norm } else { norm };
    let v0 = alpha - beta;
    let inv = 1.0 / v0;
    for vi in v[1..].iter_mut() {
        *vi *= inv;
    }
    v[0] = 1.0;
    let tau = (beta - alpha) / beta;
    (tau, beta)
}

/// Applies the reflection `I - tau v vᵀ` from the right to `row[offset..offset + v.len()]`.
#[inline]
pub fn reflect_row(row: &mut [f64], v: &[f64], tau: f64) {
    if tau == 0.0 {
        return;
    }
    let s = tau * dot(row, v);
    axpy(-s, v, row);
}

/// Whether the CPU runs AVX2, so that the batched kernels below take their 256-bit build.
/// The standard library caches the answer.
#[inline(always)]
fn avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Whether the CPU runs AVX-512F, so that [`dot_rows`] takes its 512-bit build (the
/// compiler's own 512-bit builds of the other kernels measured no faster).
#[inline(always)]
fn avx512() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512f")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Runs a batched kernel body in a build for AVX2 when the CPU has it, else in the baseline
/// build. The body is the same code; only the vector width changes.
macro_rules! dispatch {
    ($avx2:ident, $body:ident ( $($arg:expr),* )) => {{
        #[cfg(target_arch = "x86_64")]
        if avx2() {
            // SAFETY: the CPU supports AVX2, checked at run time just above.
            return unsafe { $avx2($($arg),*) };
        }
        $body($($arg),*)
    }};
}

/// Applies `I − τ v vᵀ` from the right to the columns `col..col + v.len()` of the rows `rows`
/// of a row-major matrix with row length `stride`.
pub fn reflect_rows(
    data: &mut [f64],
    stride: usize,
    rows: std::ops::Range<usize>,
    col: usize,
    v: &[f64],
    tau: f64,
) {
    if tau == 0.0 {
        return;
    }
    dispatch!(
        reflect_rows_avx2,
        reflect_rows_body(data, stride, rows, col, v, tau)
    )
}

#[inline(always)]
fn reflect_rows_body(
    data: &mut [f64],
    stride: usize,
    rows: std::ops::Range<usize>,
    col: usize,
    v: &[f64],
    tau: f64,
) {
    let width = v.len();
    let mut i = rows.start;
    // Four rows per pass: each chunk of `v` is loaded once for four products and four updates,
    // and the four sums are independent. Each product sums as `dot` does, so the results are
    // those of one row at a time.
    while i + 4 <= rows.end {
        let block = &mut data[i * stride..(i + 3) * stride + col + width];
        let (r0, rest) = block.split_at_mut(stride);
        let (r1, rest) = rest.split_at_mut(stride);
        let (r2, r3) = rest.split_at_mut(stride);
        let mut quad = [
            &mut r0[col..col + width],
            &mut r1[col..col + width],
            &mut r2[col..col + width],
            &mut r3[col..col + width],
        ];
        let sums = dot4(&quad, v);
        for (row, s) in quad.iter_mut().zip(sums) {
            axpy(-tau * s, v, row);
        }
        i += 4;
    }
    for i in i..rows.end {
        reflect_row(
            &mut data[i * stride + col..i * stride + col + width],
            v,
            tau,
        );
    }
}

/// `[dot(rows[0], v), …, dot(rows[3], v)]`, each summed in the order of [`dot`].
#[inline(always)]
fn dot4(rows: &[&mut [f64]; 4], v: &[f64]) -> [f64; 4] {
    let n = v.len();
    let full = n - n % 8;
    let mut acc = [[0.0f64; 8]; 4];
    let mut c = 0;
    while c < full {
        let x: &[f64; 8] = v[c..c + 8].try_into().expect("a chunk");
        for (a, row) in acc.iter_mut().zip(rows.iter()) {
            let y: &[f64; 8] = row[c..c + 8].try_into().expect("a chunk");
            for l in 0..8 {
                a[l] += y[l] * x[l];
            }
        }
        c += 8;
    }
    let mut out = [0.0; 4];
    for ((o, a), row) in out.iter_mut().zip(&acc).zip(rows.iter()) {
        let mut s = ((a[0] + a[4]) + (a[1] + a[5])) + ((a[2] + a[6]) + (a[3] + a[7]));
        for (y, x) in row[full..n].iter().zip(&v[full..]) {
            s += y * x;
        }
        *o = s;
    }
    out
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn reflect_rows_avx2(
    data: &mut [f64],
    stride: usize,
    rows: std::ops::Range<usize>,
    col: usize,
    v: &[f64],
    tau: f64,
) {
    reflect_rows_body(data, stride, rows, col, v, tau)
}

/// Applies `I − τ v vᵀ` from the left to the rows `first..first + v.len()` of a row-major
/// matrix with row length `stride`: `s = vᵀ rows`, then `rowⱼ −= τ vⱼ s`. `sum` is scratch,
/// `(stride)`. On `Qᵀ` this is the reflection of the columns of `Q` from the right.
pub fn reflect_columns(
    data: &mut [f64],
    stride: usize,
    first: usize,
    v: &[f64],
    tau: f64,
    sum: &mut [f64],
) {
    if tau == 0.0 {
        return;
    }
    let rows = &mut data[first * stride..(first + v.len()) * stride];
    let sum = &mut sum[..stride];
    sum.fill(0.0);
    combine_rows(sum, tau, v, rows, stride, 0);
    dispatch!(
        subtract_outer_avx2,
        subtract_outer_body(rows, stride, v, sum)
    )
}

/// [`reflect_columns`] for a chain of reflections `j = 0, 1, …` that start at consecutive rows
/// `r_j = r₀ + j`, with the same results, in one pass over the rows per reflection instead of
/// two: as each row takes reflection `j`, it enters the sum `s_{j+1}` of the next one while it
/// is in cache. `chain[j] = (b, r_j, τ_j)` names the Householder vector
/// `vectors[b, r_j..stride]` (row-major with row length `stride`); `sum` is scratch,
/// `(2 stride)`.
pub fn reflect_columns_chain(
    data: &mut [f64],
    stride: usize,
    chain: &[(usize, usize, f64)],
    vectors: &[f64],
    sum: &mut [f64],
) {
    dispatch!(
        reflect_columns_chain_avx2,
        reflect_columns_chain_body(data, stride, chain, vectors, sum)
    )
}

#[inline(always)]
fn reflect_columns_chain_body(
    data: &mut [f64],
    stride: usize,
    chain: &[(usize, usize, f64)],
    vectors: &[f64],
    sum: &mut [f64],
) {
    let Some(&(_, first, tau0)) = chain.first() else {
        return;
    };
    let vector = |j: usize| {
        let (b, r, _) = chain[j];
        &vectors[b * stride + r..(b + 1) * stride]
    };
    let (mut cur, mut next) = sum[..2 * stride].split_at_mut(stride);
    // s₀ = τ₀ v₀ᵀ rows[r₀..], as in reflect_columns.
    cur.fill(0.0);
    if tau0 != 0.0 {
        combine_rows_body(cur, tau0, vector(0), &data[first * stride..], stride, 0);
    }
    for j in 0..chain.len() {
        let (_, r, tau) = chain[j];
        let v = vector(j);
        // rowᵢ −= vᵢ sⱼ, as in subtract_outer (nothing when τⱼ = 0).
        let subtract = |data: &mut [f64], i: usize, cur: &[f64]| {
            let a = v[i - r];
            if tau != 0.0 && a != 0.0 {
                axpy(-a, cur, &mut data[i * stride..(i + 1) * stride]);
            }
        };
        subtract(data, r, cur);
        let Some(&(_, r1, tau1)) = chain.get(j + 1) else {
            for i in r + 1..data.len() / stride {
                subtract(data, i, cur);
            }
            break;
        };
        debug_assert_eq!(r1, r + 1);
        let v1 = vector(j + 1);
        next.fill(0.0);
        // s_{j+1} = τ_{j+1} v_{j+1}ᵀ rows[r₁..] after reflection j, grouped as combine_rows does.
        let m = v1.len();
        let mut i = 0;
        while i + 4 <= m {
            for a in 0..4 {
                subtract(data, r1 + i + a, cur);
            }
            let c = [
                tau1 * v1[i],
                tau1 * v1[i + 1],
                tau1 * v1[i + 2],
                tau1 * v1[i + 3],
            ];
            if tau1 != 0.0 && c != [0.0; 4] {
                let row = |k: usize| &data[(r1 + k) * stride..(r1 + k + 1) * stride];
                let (q0, q1, q2, q3) = (row(i), row(i + 1), row(i + 2), row(i + 3));
                for (x, o) in next.iter_mut().enumerate() {
                    *o += (c[0] * q0[x] + c[1] * q1[x]) + (c[2] * q2[x] + c[3] * q3[x]);
                }
            }
            i += 4;
        }
        for (k, &v1k) in v1.iter().enumerate().skip(i) {
            subtract(data, r1 + k, cur);
            let c = tau1 * v1k;
            if tau1 != 0.0 && c != 0.0 {
                let at = (r1 + k) * stride;
                axpy(c, &data[at..at + stride], next);
            }
        }
        std::mem::swap(&mut cur, &mut next);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn reflect_columns_chain_avx2(
    data: &mut [f64],
    stride: usize,
    chain: &[(usize, usize, f64)],
    vectors: &[f64],
    sum: &mut [f64],
) {
    reflect_columns_chain_body(data, stride, chain, vectors, sum)
}

/// `rowⱼ −= vⱼ s` for the rows of a row-major matrix with row length `stride`.
#[inline(always)]
fn subtract_outer_body(rows: &mut [f64], stride: usize, v: &[f64], s: &[f64]) {
    for (row, &vj) in rows.chunks_exact_mut(stride).zip(v) {
        if vj != 0.0 {
            axpy(-vj, s, row);
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn subtract_outer_avx2(rows: &mut [f64], stride: usize, v: &[f64], s: &[f64]) {
    subtract_outer_body(rows, stride, v, s)
}

/// The plane rotation `(a, b) ← (c a + s b, −s a + c b)` of two rows of equal length.
pub fn rotate_rows(a: &mut [f64], b: &mut [f64], c: f64, s: f64) {
    dispatch!(rotate_rows_avx2, rotate_rows_body(a, b, c, s))
}

#[inline(always)]
fn rotate_rows_body(a: &mut [f64], b: &mut [f64], c: f64, s: f64) {
    for (x, y) in a.iter_mut().zip(b.iter_mut()) {
        let (u, w) = (*x, *y);
        *x = c * u + s * w;
        *y = -s * u + c * w;
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn rotate_rows_avx2(a: &mut [f64], b: &mut [f64], c: f64, s: f64) {
    rotate_rows_body(a, b, c, s)
}

/// `out += scale Σᵢ cᵢ data[i, col..col + out.len()]` over the rows of a row-major matrix with
/// row length `stride`, skipping zero coefficients: a row vector times a block of columns.
pub fn combine_rows(
    out: &mut [f64],
    scale: f64,
    coefficients: &[f64],
    data: &[f64],
    stride: usize,
    col: usize,
) {
    dispatch!(
        combine_rows_avx2,
        combine_rows_body(out, scale, coefficients, data, stride, col)
    )
}

#[inline(always)]
fn combine_rows_body(
    out: &mut [f64],
    scale: f64,
    coefficients: &[f64],
    data: &[f64],
    stride: usize,
    col: usize,
) {
    let width = out.len();
    let row = |i: usize| &data[i * stride + col..i * stride + col + width];
    // Four rows per pass: `out` is loaded and stored once for four multiply-adds.
    let mut i = 0;
    let m = coefficients.len();
    while i + 4 <= m {
        let c = [
            scale * coefficients[i],
            scale * coefficients[i + 1],
            scale * coefficients[i + 2],
            scale * coefficients[i + 3],
        ];
        if c != [0.0; 4] {
            let (r0, r1, r2, r3) = (row(i), row(i + 1), row(i + 2), row(i + 3));
            for (j, o) in out.iter_mut().enumerate() {
                *o += (c[0] * r0[j] + c[1] * r1[j]) + (c[2] * r2[j] + c[3] * r3[j]);
            }
        }
        i += 4;
    }
    for (k, &coefficient) in coefficients.iter().enumerate().skip(i) {
        let c = scale * coefficient;
        if c != 0.0 {
            axpy(c, row(k), out);
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn combine_rows_avx2(
    out: &mut [f64],
    scale: f64,
    coefficients: &[f64],
    data: &[f64],
    stride: usize,
    col: usize,
) {
    combine_rows_body(out, scale, coefficients, data, stride, col)
}

/// Largest number of nonzeros for which [`dot_rows_sparse`] gathers columns instead of taking
/// dense products: bounds, friction faces and posture rows have one to four.
const SPARSE_NONZEROS: usize = 6;

/// [`dot_rows`] with `col = 0` for a vector `x` that is often sparse: when it has at most
/// [`SPARSE_NONZEROS`] nonzeros, `out[i]` sums the products of those columns only, in index
/// order (the same result as the dense product up to the order of the additions).
pub fn dot_rows_sparse(out: &mut [f64], data: &[f64], stride: usize, x: &[f64]) {
    let mut nonzeros = [0usize; SPARSE_NONZEROS];
    let mut count = 0;
    for (i, &v) in x.iter().enumerate() {
        if v != 0.0 {
            if count == SPARSE_NONZEROS {
                return dot_rows(out, data, stride, 0, x);
            }
            nonzeros[count] = i;
            count += 1;
        }
    }
    let nonzeros = &nonzeros[..count];
    for (j, o) in out.iter_mut().enumerate() {
        let row = &data[j * stride..j * stride + x.len()];
        let mut s = 0.0;
        for &i in nonzeros {
            s += row[i] * x[i];
        }
        *o = s;
    }
}

/// `out[i] = data[i, col..col + x.len()] · x` for the rows of a row-major matrix with row length
/// `stride`: a block of columns times a vector.
pub fn dot_rows(out: &mut [f64], data: &[f64], stride: usize, col: usize, x: &[f64]) {
    #[cfg(target_arch = "x86_64")]
    if avx512() {
        // SAFETY: the CPU supports AVX-512F, checked at run time just above.
        return unsafe { dot_rows_avx512(out, data, stride, col, x) };
    }
    dispatch!(dot_rows_avx2, dot_rows_body(out, data, stride, col, x))
}

#[inline(always)]
fn dot_rows_body(out: &mut [f64], data: &[f64], stride: usize, col: usize, x: &[f64]) {
    let width = x.len();
    let row = |i: usize| &data[i * stride + col..i * stride + col + width];
    let full = width - width % 4;
    // Four rows per pass: each chunk of `x` is loaded once for four products, and the four
    // sums stay in four-lane accumulators until the end.
    let mut i = 0;
    while i + 4 <= out.len() {
        let (r0, r1, r2, r3) = (row(i), row(i + 1), row(i + 2), row(i + 3));
        let mut acc = [[0.0f64; 4]; 4];
        let chunks = r0
            .chunks_exact(4)
            .zip(r1.chunks_exact(4))
            .zip(r2.chunks_exact(4).zip(r3.chunks_exact(4)))
            .zip(x.chunks_exact(4));
        for (((c0, c1), (c2, c3)), xc) in chunks {
            for l in 0..4 {
                acc[0][l] += c0[l] * xc[l];
            }
            for l in 0..4 {
                acc[1][l] += c1[l] * xc[l];
            }
            for l in 0..4 {
                acc[2][l] += c2[l] * xc[l];
            }
            for l in 0..4 {
                acc[3][l] += c3[l] * xc[l];
            }
        }
        for (a, r) in acc.iter().zip([r0, r1, r2, r3]) {
            let mut s = (a[0] + a[2]) + (a[1] + a[3]);
            for c in full..width {
                s += r[c] * x[c];
            }
            out[i] = s;
            i += 1;
        }
    }
    for (k, o) in out.iter_mut().enumerate().skip(i) {
        *o = dot(row(k), x);
    }
}

/// [`dot_rows_body`] written with AVX2 intrinsics, in the same order of operations (so with the
/// same result): the compiler otherwise vectorises the four rows across lanes, with shuffles.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn dot_rows_avx2(out: &mut [f64], data: &[f64], stride: usize, col: usize, x: &[f64]) {
    use std::arch::x86_64::{
        __m256d, _mm256_add_pd, _mm256_castpd256_pd128, _mm256_extractf128_pd, _mm256_loadu_pd,
        _mm256_mul_pd, _mm256_setzero_pd, _mm_add_pd, _mm_cvtsd_f64, _mm_unpackhi_pd,
    };
    let width = x.len();
    let row = |i: usize| &data[i * stride + col..i * stride + col + width];
    let full = width - width % 4;
    // (l₀ + l₂) + (l₁ + l₃), as in the portable body.
    let reduce = |a: __m256d| {
        let pair = _mm_add_pd(_mm256_castpd256_pd128(a), _mm256_extractf128_pd::<1>(a));
        _mm_cvtsd_f64(pair) + _mm_cvtsd_f64(_mm_unpackhi_pd(pair, pair))
    };
    let mut i = 0;
    while i + 4 <= out.len() {
        let rows = [row(i), row(i + 1), row(i + 2), row(i + 3)];
        let mut acc = [_mm256_setzero_pd(); 4];
        let mut c = 0;
        while c < full {
            // SAFETY: c + 4 ≤ full ≤ width, the length of x and of every row slice.
            let xv = _mm256_loadu_pd(x.as_ptr().add(c));
            for (a, r) in acc.iter_mut().zip(&rows) {
                *a = _mm256_add_pd(*a, _mm256_mul_pd(_mm256_loadu_pd(r.as_ptr().add(c)), xv));
            }
            c += 4;
        }
        for (a, r) in acc.iter().zip(&rows) {
            let mut s = reduce(*a);
            for c in full..width {
                s += r[c] * x[c];
            }
            out[i] = s;
            i += 1;
        }
    }
    for (k, o) in out.iter_mut().enumerate().skip(i) {
        *o = dot(row(k), x);
    }
}

/// [`dot_rows_body`] with AVX-512 intrinsics: eight lanes per load and a masked load for the
/// last `width % 8` columns. The sums are grouped by lanes of eight, so the last bits can differ
/// from the AVX2 build.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn dot_rows_avx512(out: &mut [f64], data: &[f64], stride: usize, col: usize, x: &[f64]) {
    use std::arch::x86_64::{
        __m512d, __mmask8, _mm512_add_pd, _mm512_loadu_pd, _mm512_maskz_loadu_pd, _mm512_mul_pd,
        _mm512_reduce_add_pd, _mm512_setzero_pd,
    };
    let width = x.len();
    let full = width - width % 8;
    let tail = ((1u32 << (width % 8)) - 1) as __mmask8;
    let row = |i: usize| data[i * stride + col..i * stride + col + width].as_ptr();
    let xp = x.as_ptr();
    // Σ over the columns of one row pointer against x, into `acc`.
    let accumulate = |acc: &mut __m512d, r: *const f64, xv: __m512d, c: usize| {
        // SAFETY: c + 8 ≤ full ≤ width, the length of x and of every row slice.
        *acc = _mm512_add_pd(*acc, _mm512_mul_pd(_mm512_loadu_pd(r.add(c)), xv));
    };
    let accumulate_tail = |acc: &mut __m512d, r: *const f64, xv: __m512d| {
        // SAFETY: the mask reads only the width % 8 columns past `full`; masked-out lanes are
        // neither read nor faulted.
        *acc = _mm512_add_pd(
            *acc,
            _mm512_mul_pd(_mm512_maskz_loadu_pd(tail, r.add(full)), xv),
        );
    };
    let mut i = 0;
    while i + 4 <= out.len() {
        let rows = [row(i), row(i + 1), row(i + 2), row(i + 3)];
        let mut acc = [_mm512_setzero_pd(); 4];
        let mut c = 0;
        while c < full {
            let xv = _mm512_loadu_pd(xp.add(c));
            for (a, &r) in acc.iter_mut().zip(&rows) {
                accumulate(a, r, xv, c);
            }
            c += 8;
        }
        if tail != 0 {
            let xv = _mm512_maskz_loadu_pd(tail, xp.add(full));
            for (a, &r) in acc.iter_mut().zip(&rows) {
                accumulate_tail(a, r, xv);
            }
        }
        for a in acc {
            out[i] = _mm512_reduce_add_pd(a);
            i += 1;
        }
    }
    while i < out.len() {
        let r = row(i);
        let mut acc = _mm512_setzero_pd();
        let mut c = 0;
        while c < full {
            accumulate(&mut acc, r, _mm512_loadu_pd(xp.add(c)), c);
            c += 8;
        }
        if tail != 0 {
            accumulate_tail(&mut acc, r, _mm512_maskz_loadu_pd(tail, xp.add(full)));
        }
        out[i] = _mm512_reduce_add_pd(acc);
        i += 1;
    }
}

/// Whether `x` has at most [`SPARSE_NONZEROS`] nonzeros, so that [`dot_rows_sparse`] gathers.
pub fn is_sparse(x: &[f64]) -> bool {
    let mut count = 0;
    for &v in x {
        if v != 0.0 {
            count += 1;
            if count > SPARSE_NONZEROS {
                return false;
            }
        }
    }
    true
}

/// [`dot_rows`] with `col = 0` of one matrix against two vectors at once: `out_a[i] = data[i] ·
/// a`, `out_b[i] = data[i] · b`, with the same results as two calls (each sum in the same
/// order), but each row of `data` loaded once for both.
pub fn dot_rows2(
    out_a: &mut [f64],
    out_b: &mut [f64],
    data: &[f64],
    stride: usize,
    a: &[f64],
    b: &[f64],
) {
    debug_assert_eq!(out_a.len(), out_b.len());
    debug_assert_eq!(a.len(), b.len());
    #[cfg(target_arch = "x86_64")]
    if avx512() {
        // SAFETY: the CPU supports AVX-512F, checked at run time just above.
        return unsafe { dot_rows2_avx512(out_a, out_b, data, stride, a, b) };
    }
    dot_rows(out_a, data, stride, 0, a);
    dot_rows(out_b, data, stride, 0, b);
}

/// [`dot_rows2`] in the order of operations of [`dot_rows_avx512`] for each vector.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn dot_rows2_avx512(
    out_a: &mut [f64],
    out_b: &mut [f64],
    data: &[f64],
    stride: usize,
    a: &[f64],
    b: &[f64],
) {
    use std::arch::x86_64::{
        __mmask8, _mm512_add_pd, _mm512_loadu_pd, _mm512_maskz_loadu_pd, _mm512_mul_pd,
        _mm512_reduce_add_pd, _mm512_setzero_pd,
    };
    let width = a.len().min(b.len());
    let rows = out_a.len().min(out_b.len());
    assert!(rows == 0 || (rows - 1) * stride + width <= data.len());
    let full = width - width % 8;
    let tail = ((1u32 << (width % 8)) - 1) as __mmask8;
    let (ap, bp) = (a.as_ptr(), b.as_ptr());
    let mut i = 0;
    while i + 4 <= rows {
        let r = [
            data[i * stride..i * stride + width].as_ptr(),
            data[(i + 1) * stride..(i + 1) * stride + width].as_ptr(),
            data[(i + 2) * stride..(i + 2) * stride + width].as_ptr(),
            data[(i + 3) * stride..(i + 3) * stride + width].as_ptr(),
        ];
        let mut acc_a = [_mm512_setzero_pd(); 4];
        let mut acc_b = [_mm512_setzero_pd(); 4];
        let mut c = 0;
        while c < full {
            // SAFETY: c + 8 ≤ full ≤ width, the length of a, b and of every row slice.
            let (xa, xb) = (_mm512_loadu_pd(ap.add(c)), _mm512_loadu_pd(bp.add(c)));
            for j in 0..4 {
                let v = _mm512_loadu_pd(r[j].add(c));
                acc_a[j] = _mm512_add_pd(acc_a[j], _mm512_mul_pd(v, xa));
                acc_b[j] = _mm512_add_pd(acc_b[j], _mm512_mul_pd(v, xb));
            }
            c += 8;
        }
        if tail != 0 {
            // SAFETY: the mask reads only the width % 8 columns past `full`.
            let xa = _mm512_maskz_loadu_pd(tail, ap.add(full));
            let xb = _mm512_maskz_loadu_pd(tail, bp.add(full));
            for j in 0..4 {
                let v = _mm512_maskz_loadu_pd(tail, r[j].add(full));
                acc_a[j] = _mm512_add_pd(acc_a[j], _mm512_mul_pd(v, xa));
                acc_b[j] = _mm512_add_pd(acc_b[j], _mm512_mul_pd(v, xb));
            }
        }
        for j in 0..4 {
            out_a[i + j] = _mm512_reduce_add_pd(acc_a[j]);
            out_b[i + j] = _mm512_reduce_add_pd(acc_b[j]);
        }
        i += 4;
    }
    if i < rows {
        let rest = &data[i * stride..];
        dot_rows_avx512(&mut out_a[i..rows], rest, stride, 0, a);
        dot_rows_avx512(&mut out_b[i..rows], rest, stride, 0, b);
    }
}

/// A plane rotation `(c, s)` with `[c s; -s c] [a; b] = [r; 0]`, and `r`.
///
/// Golub and Van Loan 2013, Algorithm 5.1.3.
pub fn givens(a: f64, b: f64) -> (f64, f64, f64) {
    if b == 0.0 {
        return (1.0, 0.0, a);
    }
    // √(a² + b²) directly when neither square can overflow or underflow; `hypot` (several
    // times slower) otherwise.
    let m = a.abs().max(b.abs());
    let r = if m > 1e-150 && m < 1e150 {
        (a * a + b * b).sqrt()
    } else {
        a.hypot(b)
    };
    let inv = 1.0 / r;
    (a * inv, b * inv, r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn householder_maps_vector_to_multiple_of_first_axis() {
        let original = [3.0, 1.0, -2.0, 0.5];
        let mut v = original;
        let (tau, beta) = householder(&mut v);
        let mut row = original;
        reflect_row(&mut row, &v, tau);
        assert!((row[0] - beta).abs() < 1e-14);
        assert!(row[1..].iter().all(|x| x.abs() < 1e-14));
        assert!((beta.abs() - norm(&original)).abs() < 1e-14);
    }

    #[test]
    fn sparse_row_products_match_the_dense_ones() {
        let (rows, n) = (5, 23);
        let data: Vec<f64> = (0..rows * n)
            .map(|k| ((k * 29) % 13) as f64 - 6.1)
            .collect();
        for nonzeros in [0, 1, 2, SPARSE_NONZEROS, SPARSE_NONZEROS + 1, n] {
            let x: Vec<f64> = (0..n)
                .map(|j| {
                    if j * nonzeros / n != (j + 1) * nonzeros / n {
                        0.7 - j as f64
                    } else {
                        0.0
                    }
                })
                .collect();
            assert_eq!(x.iter().filter(|v| **v != 0.0).count(), nonzeros);
            let (mut sparse, mut dense) = (vec![1.0; rows], vec![2.0; rows]);
            dot_rows_sparse(&mut sparse, &data, n, &x);
            dot_rows(&mut dense, &data, n, 0, &x);
            for (a, b) in sparse.iter().zip(&dense) {
                assert!(
                    (a - b).abs() <= 1e-13 * (1.0 + b.abs()),
                    "{nonzeros}: {a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn batched_kernels_match_the_row_by_row_definitions() {
        let (rows, stride, col, width) = (7, 9, 2, 6);
        let data: Vec<f64> = (0..rows * stride)
            .map(|k| ((k * 37) % 11) as f64 - 5.0)
            .collect();
        let c: Vec<f64> = (0..rows)
            .map(|i| if i == 3 { 0.0 } else { i as f64 - 2.5 })
            .collect();
        let mut out = vec![1.0; width];
        combine_rows(&mut out, 0.5, &c, &data, stride, col);
        for (j, o) in out.iter().enumerate() {
            let naive: f64 = 1.0
                + (0..rows)
                    .map(|i| 0.5 * c[i] * data[i * stride + col + j])
                    .sum::<f64>();
            assert!((o - naive).abs() < 1e-12);
        }
        let x: Vec<f64> = (0..width).map(|j| 0.25 * j as f64 - 0.5).collect();
        let mut d = vec![0.0; rows];
        dot_rows(&mut d, &data, stride, col, &x);
        for (i, di) in d.iter().enumerate() {
            let naive: f64 = (0..width).map(|j| data[i * stride + col + j] * x[j]).sum();
            assert!((di - naive).abs() < 1e-12);
        }
        let mut v = x.clone();
        let (tau, _) = householder(&mut v);
        let mut batched = data.clone();
        reflect_rows(&mut batched, stride, 1..rows, col, &v, tau);
        let mut single = data.clone();
        for i in 1..rows {
            reflect_row(
                &mut single[i * stride + col..i * stride + col + width],
                &v,
                tau,
            );
        }
        assert!(batched
            .iter()
            .zip(&single)
            .all(|(a, b)| (a - b).abs() < 1e-12));
    }

    #[test]
    fn a_chain_of_reflections_equals_the_reflections_one_by_one() {
        let n = 11;
        let data: Vec<f64> = (0..n * n).map(|k| ((k * 29) % 13) as f64 - 6.0).collect();
        // Three Householder vectors in rows 0, 2 and 3 of a block, from columns 2, 3 and 4.
        let mut vectors = vec![0.0; 4 * n];
        let mut chain = Vec::new();
        for (j, b) in [0usize, 2, 3].into_iter().enumerate() {
            let r = 2 + j;
            let v = &mut vectors[b * n + r..(b + 1) * n];
            for (i, x) in v.iter_mut().enumerate() {
                *x = ((i * 7 + j * 5) % 9) as f64 - 4.0;
            }
            let (tau, _) = householder(v);
            chain.push((b, r, tau));
        }
        let mut single = data.clone();
        let mut sum = vec![0.0; n];
        for &(b, r, tau) in &chain {
            reflect_columns(
                &mut single,
                n,
                r,
                &vectors[b * n + r..(b + 1) * n],
                tau,
                &mut sum,
            );
        }
        let mut chained = data;
        let mut sums = vec![0.0; 2 * n];
        reflect_columns_chain(&mut chained, n, &chain, &vectors, &mut sums);
        assert_eq!(chained, single);
    }

    #[test]
    fn two_vectors_at_once_give_the_products_one_by_one() {
        for (rows, width, stride) in [(0, 5, 5), (3, 7, 9), (9, 70, 70), (13, 17, 20)] {
            let data: Vec<f64> = (0..rows * stride + width)
                .map(|k| ((k * 31) % 17) as f64 * 0.37 - 2.9)
                .collect();
            let a: Vec<f64> = (0..width).map(|j| 0.3 * j as f64 - 1.1).collect();
            let b: Vec<f64> = (0..width).map(|j| 1.0 / (j as f64 + 0.7)).collect();
            let (mut pa, mut pb) = (vec![0.0; rows], vec![0.0; rows]);
            dot_rows2(&mut pa, &mut pb, &data, stride, &a, &b);
            let (mut sa, mut sb) = (vec![1.0; rows], vec![1.0; rows]);
            dot_rows(&mut sa, &data, stride, 0, &a);
            dot_rows(&mut sb, &data, stride, 0, &b);
            assert_eq!(pa, sa, "{rows} × {width}");
            assert_eq!(pb, sb, "{rows} × {width}");
        }
    }

    #[test]
    fn dot_matches_naive_sum_for_odd_lengths() {
        let a: Vec<f64> = (0..11).map(|i| i as f64 * 0.5 - 2.0).collect();
        let b: Vec<f64> = (0..11).map(|i| 1.0 / (i as f64 + 1.0)).collect();
        let naive: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
        assert!((dot(&a, &b) - naive).abs() < 1e-13);
    }
}
