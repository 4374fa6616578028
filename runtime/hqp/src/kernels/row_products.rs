//! Products of the rows of a matrix with a vector, in one summation order on every CPU.
//!
//! The order (the *lane rule*): the product of a row `r` with `x` sums column `c` into lane
//! `c mod 8`, in increasing `c`, each lane starting from `+0.0`; the eight lanes then add as
//! `((l₀ + l₄) + (l₂ + l₆)) + ((l₁ + l₅) + (l₃ + l₇))`. The portable build is that rule written
//! in plain Rust; the AVX2 build keeps the eight lanes in two 256-bit registers, the AVX-512
//! build in one 512-bit register (with a masked load for the last `width mod 8` columns, whose
//! masked-out lanes add `+0.0`, which leaves a lane unchanged since a lane that starts at `+0.0`
//! is never `-0.0`). No build uses a fused multiply-add. So every build gives the same bits,
//! and a solve takes the same iterations on every x86-64 CPU; `kernels/simd_bits.rs` checks it.

/// The sum of eight lanes in the order of the lane rule.
#[inline(always)]
pub(super) fn reduce(a: &[f64; 8]) -> f64 {
    ((a[0] + a[4]) + (a[2] + a[6])) + ((a[1] + a[5]) + (a[3] + a[7]))
}

/// `out[i] = data[i, col..col + x.len()] · x` for the rows of a row-major matrix with row length
/// `stride`: a block of columns times a vector, each product summed by the lane rule.
pub fn dot_rows(out: &mut [f64], data: &[f64], stride: usize, col: usize, x: &[f64]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU supports AVX-512F, checked at run time just above.
            return unsafe { dot_rows_avx512(out, data, stride, col, x) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked at run time just above.
            return unsafe { dot_rows_avx2(out, data, stride, col, x) };
        }
    }
    dot_rows_portable(out, data, stride, col, x)
}

/// [`dot_rows`] in plain Rust: the definition of the lane rule.
pub(super) fn dot_rows_portable(
    out: &mut [f64],
    data: &[f64],
    stride: usize,
    col: usize,
    x: &[f64],
) {
    let width = x.len();
    let full = width - width % 8;
    let row = |i: usize| &data[i * stride + col..i * stride + col + width];
    // Four rows per pass: each chunk of `x` is loaded once for four products.
    let mut i = 0;
    while i + 4 <= out.len() {
        let rows = [row(i), row(i + 1), row(i + 2), row(i + 3)];
        let mut acc = [[0.0f64; 8]; 4];
        for c in (0..full).step_by(8) {
            let xc: &[f64; 8] = x[c..c + 8].try_into().expect("a chunk");
            for (a, r) in acc.iter_mut().zip(&rows) {
                let rc: &[f64; 8] = r[c..c + 8].try_into().expect("a chunk");
                for l in 0..8 {
                    a[l] += rc[l] * xc[l];
                }
            }
        }
        for (a, r) in acc.iter_mut().zip(&rows) {
            for (l, c) in (full..width).enumerate() {
                a[l] += r[c] * x[c];
            }
            out[i] = reduce(a);
            i += 1;
        }
    }
    for (k, o) in out.iter_mut().enumerate().skip(i) {
        let r = row(k);
        let mut a = [0.0f64; 8];
        for c in (0..full).step_by(8) {
            for l in 0..8 {
                a[l] += r[c + l] * x[c + l];
            }
        }
        for (l, c) in (full..width).enumerate() {
            a[l] += r[c] * x[c];
        }
        *o = reduce(&a);
    }
}

/// [`dot_rows_portable`] with AVX2 intrinsics: lanes 0–3 and 4–7 of each row in two 256-bit
/// accumulators, the last `width mod 8` columns and the reduction in scalar code.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn dot_rows_avx2(
    out: &mut [f64],
    data: &[f64],
    stride: usize,
    col: usize,
    x: &[f64],
) {
    use std::arch::x86_64::{
        __m256d, _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_setzero_pd, _mm256_storeu_pd,
    };
    let width = x.len();
    let full = width - width % 8;
    let row = |i: usize| &data[i * stride + col..i * stride + col + width];
    let xp = x.as_ptr();
    // The eight lanes of a (low, high) pair, then the tail columns into lanes 0.., reduced.
    let finish = |lo: __m256d, hi: __m256d, r: &[f64]| {
        let mut a = [0.0f64; 8];
        // SAFETY: `a` has eight entries, four at `a[0]` and four at `a[4]`.
        unsafe {
            _mm256_storeu_pd(a.as_mut_ptr(), lo);
            _mm256_storeu_pd(a.as_mut_ptr().add(4), hi);
        }
        for (l, c) in (full..width).enumerate() {
            a[l] += r[c] * x[c];
        }
        reduce(&a)
    };
    let mut i = 0;
    while i + 4 <= out.len() {
        let rows = [row(i), row(i + 1), row(i + 2), row(i + 3)];
        let mut lo = [_mm256_setzero_pd(); 4];
        let mut hi = [_mm256_setzero_pd(); 4];
        let mut c = 0;
        while c < full {
            // SAFETY: c + 8 ≤ full ≤ width, the length of x and of every row slice.
            let (x0, x1) = (_mm256_loadu_pd(xp.add(c)), _mm256_loadu_pd(xp.add(c + 4)));
            for k in 0..4 {
                let rp = rows[k].as_ptr();
                lo[k] = _mm256_add_pd(lo[k], _mm256_mul_pd(_mm256_loadu_pd(rp.add(c)), x0));
                hi[k] = _mm256_add_pd(hi[k], _mm256_mul_pd(_mm256_loadu_pd(rp.add(c + 4)), x1));
            }
            c += 8;
        }
        for k in 0..4 {
            out[i] = finish(lo[k], hi[k], rows[k]);
            i += 1;
        }
    }
    while i < out.len() {
        let r = row(i);
        let (mut lo, mut hi) = (_mm256_setzero_pd(), _mm256_setzero_pd());
        let mut c = 0;
        while c < full {
            // SAFETY: c + 8 ≤ full ≤ width, the length of x and of the row slice.
            let rp = r.as_ptr();
            lo = _mm256_add_pd(
                lo,
                _mm256_mul_pd(_mm256_loadu_pd(rp.add(c)), _mm256_loadu_pd(xp.add(c))),
            );
            hi = _mm256_add_pd(
                hi,
                _mm256_mul_pd(
                    _mm256_loadu_pd(rp.add(c + 4)),
                    _mm256_loadu_pd(xp.add(c + 4)),
                ),
            );
            c += 8;
        }
        out[i] = finish(lo, hi, r);
        i += 1;
    }
}

/// The sum of the eight lanes of `a` by the lane rule, written out rather than left to
/// `_mm512_reduce_add_pd`, whose order the intrinsic does not promise.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn reduce_avx512(a: std::arch::x86_64::__m512d) -> f64 {
    use std::arch::x86_64::{
        _mm256_add_pd, _mm256_castpd256_pd128, _mm256_extractf128_pd, _mm512_castpd512_pd256,
        _mm512_extractf64x4_pd, _mm_add_pd, _mm_cvtsd_f64, _mm_unpackhi_pd,
    };
    // b_l = a_l + a_{l+4}, c_l = b_l + b_{l+2}, then c₀ + c₁.
    let b = _mm256_add_pd(_mm512_castpd512_pd256(a), _mm512_extractf64x4_pd::<1>(a));
    let c = _mm_add_pd(_mm256_castpd256_pd128(b), _mm256_extractf128_pd::<1>(b));
    _mm_cvtsd_f64(c) + _mm_cvtsd_f64(_mm_unpackhi_pd(c, c))
}

/// [`dot_rows_portable`] with AVX-512 intrinsics: the eight lanes in one register and a masked
/// load for the last `width mod 8` columns.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
pub(super) unsafe fn dot_rows_avx512(
    out: &mut [f64],
    data: &[f64],
    stride: usize,
    col: usize,
    x: &[f64],
) {
    use std::arch::x86_64::{
        __m512d, __mmask8, _mm512_add_pd, _mm512_loadu_pd, _mm512_maskz_loadu_pd, _mm512_mul_pd,
        _mm512_setzero_pd,
    };
    let width = x.len();
    let full = width - width % 8;
    let tail = ((1u32 << (width % 8)) - 1) as __mmask8;
    let row = |i: usize| data[i * stride + col..i * stride + col + width].as_ptr();
    let xp = x.as_ptr();
    // Σ over the columns of one row pointer against x, into `acc`.
    let accumulate = |acc: &mut __m512d, r: *const f64, xv: __m512d, c: usize| {
        // SAFETY: c + 8 ≤ full ≤ width, the length of x and of every row slice.
        *acc = _mm512_add_pd(
            *acc,
            _mm512_mul_pd(unsafe { _mm512_loadu_pd(r.add(c)) }, xv),
        );
    };
    let accumulate_tail = |acc: &mut __m512d, r: *const f64, xv: __m512d| {
        // SAFETY: the mask reads only the width % 8 columns past `full`; masked-out lanes are
        // neither read nor faulted.
        *acc = _mm512_add_pd(
            *acc,
            _mm512_mul_pd(unsafe { _mm512_maskz_loadu_pd(tail, r.add(full)) }, xv),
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
            out[i] = reduce_avx512(a);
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
        out[i] = reduce_avx512(acc);
        i += 1;
    }
}

/// [`dot_rows`] with `col = 0` of one matrix against two vectors at once: `out_a[i] = data[i] ·
/// a`, `out_b[i] = data[i] · b`, with the same results as two calls (each sum by the lane rule),
/// but each row of `data` loaded once for both.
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
    if std::arch::is_x86_feature_detected!("avx512f") {
        // SAFETY: the CPU supports AVX-512F, checked at run time just above.
        return unsafe { dot_rows2_avx512(out_a, out_b, data, stride, a, b) };
    }
    dot_rows(out_a, data, stride, 0, a);
    dot_rows(out_b, data, stride, 0, b);
}

/// [`dot_rows2`] in the order of operations of [`dot_rows_avx512`] for each vector.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
pub(super) unsafe fn dot_rows2_avx512(
    out_a: &mut [f64],
    out_b: &mut [f64],
    data: &[f64],
    stride: usize,
    a: &[f64],
    b: &[f64],
) {
    use std::arch::x86_64::{
        __mmask8, _mm512_add_pd, _mm512_loadu_pd, _mm512_maskz_loadu_pd, _mm512_mul_pd,
        _mm512_setzero_pd,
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
            out_a[i + j] = reduce_avx512(acc_a[j]);
            out_b[i + j] = reduce_avx512(acc_b[j]);
        }
        i += 4;
    }
    if i < rows {
        let rest = &data[i * stride..];
        dot_rows_avx512(&mut out_a[i..rows], rest, stride, 0, a);
        dot_rows_avx512(&mut out_b[i..rows], rest, stride, 0, b);
    }
}
