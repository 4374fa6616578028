//! In-place Cholesky factorisation and solves of the simulator's mass matrix, without allocation.

use nalgebra::DMatrix;

/// Factorises the symmetric positive definite matrix `a` in place as `L Lᵀ`, writing `L` in the
/// lower triangle (the strict upper triangle is left as is). Returns `false`, leaving `a`
/// partially overwritten, when a pivot is not positive and finite.
pub fn factor_in_place(a: &mut DMatrix<f64>) -> bool {
    let n = a.nrows();
    debug_assert_eq!(n, a.ncols());
    // Cholesky–Banachiewicz by columns (Golub and Van Loan 2013, Algorithm 4.2.1).
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let d = d.sqrt();
        a[(j, j)] = d;
        for i in j + 1..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / d;
        }
    }
    true
}

/// Solves `L Lᵀ x = b` in place (`x` holds `b` on entry), with `L` from [`factor_in_place`].
pub fn solve_in_place(l: &DMatrix<f64>, x: &mut [f64]) {
    let n = l.nrows();
    debug_assert_eq!(x.len(), n);
    // Forward substitution L y = b.
    for i in 0..n {
        let mut s = x[i];
        for k in 0..i {
            s -= l[(i, k)] * x[k];
        }
        x[i] = s / l[(i, i)];
    }
    // Back substitution Lᵀ x = y.
    for i in (0..n).rev() {
        let mut s = x[i];
        for k in i + 1..n {
            s -= l[(k, i)] * x[k];
        }
        x[i] = s / l[(i, i)];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::noise::Rng;

    const TOLERANCE: f64 = 1e-10;

    fn random_spd(n: usize, rng: &mut Rng) -> DMatrix<f64> {
        let b = DMatrix::from_fn(n, n, |_, _| rng.normal());
        &b * b.transpose() + DMatrix::identity(n, n) * 0.1
    }

    #[test]
    fn solves_match_nalgebra() {
        let mut rng = Rng::new(11);
        for n in [1, 2, 5, 36] {
            let a = random_spd(n, &mut rng);
            let b: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
            let mut l = a.clone();
            assert!(factor_in_place(&mut l));
            let mut x = b.clone();
            solve_in_place(&l, &mut x);
            let reference = a
                .clone()
                .cholesky()
                .expect("spd")
                .solve(&nalgebra::DVector::from_column_slice(&b));
            for i in 0..n {
                assert!((x[i] - reference[i]).abs() < TOLERANCE * (1.0 + reference[i].abs()));
            }
        }
    }

    #[test]
    fn rejects_indefinite_and_nan() {
        let mut a = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert!(!factor_in_place(&mut a));
        let mut b = DMatrix::from_row_slice(2, 2, &[f64::NAN, 0.0, 0.0, 1.0]);
        assert!(!factor_in_place(&mut b));
    }
}
