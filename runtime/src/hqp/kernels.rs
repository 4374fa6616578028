//! Dense kernels on contiguous slices: dot products, axpy and Householder reflections.
//!
//! The solver stores every matrix row-major in preallocated `Vec<f64>`, so each kernel works on
//! contiguous rows and the compiler can vectorise it.

/// Dot product of two slices of equal length.
#[inline]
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
#[inline]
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

/// A plane rotation `(c, s)` with `[c s; -s c] [a; b] = [r; 0]`, and `r`.
///
/// Golub and Van Loan 2013, Algorithm 5.1.3.
pub fn givens(a: f64, b: f64) -> (f64, f64, f64) {
    if b == 0.0 {
        return (1.0, 0.0, a);
    }
    let r = a.hypot(b);
    (a / r, b / r, r)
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
    fn dot_matches_naive_sum_for_odd_lengths() {
        let a: Vec<f64> = (0..11).map(|i| i as f64 * 0.5 - 2.0).collect();
        let b: Vec<f64> = (0..11).map(|i| 1.0 / (i as f64 + 1.0)).collect();
        let naive: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
        assert!((dot(&a, &b) - naive).abs() < 1e-13);
    }
}
