//! Products `C v` of a level's inequality rows: bounds and friction faces have one or two
//! nonzeros, so each row's nonzero columns are found once per solve and a sparse row costs its
//! few products, while runs of dense rows keep the batched kernel.

use crate::hqp::kernels::dot_rows;
use crate::hqp::RowMatrix;

/// Largest number of nonzeros of a row taken as sparse.
pub(super) const SPARSE_NONZEROS: usize = 4;
/// Count that marks a dense row.
pub(super) const DENSE: u8 = u8::MAX;

/// The nonzero columns of `row` and their count, or [`DENSE`] past [`SPARSE_NONZEROS`].
pub(super) fn pattern(row: &[f64]) -> ([u32; SPARSE_NONZEROS], u8) {
    let mut columns = [0u32; SPARSE_NONZEROS];
    let mut count = 0;
    for (j, &v) in row.iter().enumerate() {
        if v != 0.0 {
            if count == SPARSE_NONZEROS {
                return (columns, DENSE);
            }
            columns[count] = j as u32;
            count += 1;
        }
    }
    (columns, count as u8)
}

/// `out[i] = C_i · v` for the rows of `c` in use, given each row's pattern.
pub(super) fn products(
    c: &RowMatrix,
    columns: &[[u32; SPARSE_NONZEROS]],
    counts: &[u8],
    v: &[f64],
    out: &mut [f64],
) {
    let (n, rows) = (c.cols(), out.len());
    let data = c.as_slice();
    let mut i = 0;
    while i < rows {
        if counts[i] == DENSE {
            let start = i;
            while i < rows && counts[i] == DENSE {
                i += 1;
            }
            dot_rows(&mut out[start..i], &data[start * n..i * n], n, 0, v);
        } else {
            let row = c.row(i);
            let mut s = 0.0;
            for &j in &columns[i][..counts[i] as usize] {
                s += row[j as usize] * v[j as usize];
            }
            out[i] = s;
            i += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sparse_and_dense_rows_give_the_row_products() {
        let n = 11;
        let mut c = RowMatrix::zeros(6, n);
        let rows: [&[(usize, f64)]; 6] = [
            &[(3, 1.0)],
            &[(0, -2.0), (10, 0.5)],
            &[],
            &[(1, 1.0), (2, 2.0), (3, 3.0), (4, 4.0), (5, 5.0)],
            &[(7, 1.5), (8, -1.0), (9, 0.25), (10, 2.0)],
            &[(0, 1.0), (2, 1.0), (4, 1.0), (6, 1.0), (8, 1.0), (10, 1.0)],
        ];
        for (i, entries) in rows.iter().enumerate() {
            for &(j, v) in entries.iter() {
                c.set(i, j, v);
            }
        }
        let (mut columns, mut counts) = ([[0; SPARSE_NONZEROS]; 6], [0; 6]);
        for i in 0..6 {
            (columns[i], counts[i]) = pattern(c.row(i));
        }
        assert_eq!(counts, [1, 2, 0, DENSE, 4, DENSE]);
        let v: Vec<f64> = (0..n).map(|j| 0.3 * j as f64 - 1.0).collect();
        let mut out = [f64::NAN; 6];
        products(&c, &columns, &counts, &v, &mut out);
        for (i, o) in out.iter().enumerate() {
            let expected: f64 = c.row(i).iter().zip(&v).map(|(a, b)| a * b).sum();
            assert!((o - expected).abs() < 1e-14, "row {i}: {o} vs {expected}");
        }
    }
}
