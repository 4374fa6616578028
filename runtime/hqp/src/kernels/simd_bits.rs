//! Every SIMD build of the kernels gives the bits of the portable build, on seeded random data
//! whose sums depend on their order, at lengths that are and are not multiples of the lane
//! widths (4 and 8). The builds compared are those the CPU running the test has.

use super::row_products::{dot_rows_portable, reduce};
use super::*;

/// A xorshift64* generator: deterministic, seeded, dependency-free.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    /// A number whose magnitude spans 10⁻⁶ to 10⁶, so that sums round differently in another
    /// order; one in eight is an exact `+0.0` or `-0.0`.
    fn value(&mut self) -> f64 {
        let bits = self.next();
        match bits % 16 {
            0 => 0.0,
            1 => -0.0,
            _ => {
                let unit = (bits >> 11) as f64 / (1u64 << 53) as f64;
                let exponent = ((bits >> 4) % 13) as i32 - 6;
                (2.0 * unit - 1.0) * 10f64.powi(exponent)
            }
        }
    }

    fn vector(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| self.value()).collect()
    }
}

/// The shapes tested: `(rows, width)`, with every width from 0 to 41 and rows from 0 to 9.
fn shapes() -> impl Iterator<Item = (usize, usize)> {
    (0..=41).flat_map(|width| [0, 1, 3, 4, 5, 8, 9].map(move |rows| (rows, width)))
}

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

#[cfg(target_arch = "x86_64")]
fn has(feature: &str) -> bool {
    match feature {
        "avx2" => std::arch::is_x86_feature_detected!("avx2"),
        "avx512f" => std::arch::is_x86_feature_detected!("avx512f"),
        _ => false,
    }
}

#[test]
fn the_data_are_such_that_another_summation_order_changes_the_bits() {
    let mut rng = Rng(0x5eed_0001);
    let mut differs = 0;
    for _ in 0..200 {
        let (a, b) = (rng.vector(29), rng.vector(29));
        let mut lane_rule = [0.0];
        dot_rows_portable(&mut lane_rule, &a, 29, 0, &b);
        let in_order: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
        differs += usize::from(lane_rule[0].to_bits() != in_order.to_bits());
    }
    assert!(
        differs > 50,
        "only {differs} of 200 sums depend on the order"
    );
    // The reduction tree is the lane rule's, not a left-to-right sum: `1e16 + 1` rounds back to
    // `1e16` (its spacing is 2), so the tree ((l0 + l4) + (l2 + l6)) + ((l1 + l5) + (l3 + l7))
    // loses lanes 4 and 6 to the big numbers and keeps four ones, where the sum in order loses
    // lane 1 only and keeps five.
    let lanes = [1e16, 1.0, -1e16, 1.0, 1.0, 1.0, 1.0, 1.0];
    assert_eq!(reduce(&lanes), 4.0);
    assert_eq!(lanes.iter().sum::<f64>(), 5.0);
}

#[test]
fn every_build_of_the_row_products_gives_the_portable_bits() {
    let mut rng = Rng(0x5eed_0002);
    let mut compared = Vec::new();
    for (rows, width) in shapes() {
        let (stride, col) = (width + 3, 2);
        let data = rng.vector(rows * stride + col + width);
        let x = rng.vector(width);
        let mut portable = vec![f64::NAN; rows];
        dot_rows_portable(&mut portable, &data, stride, col, &x);
        let mut dispatched = vec![f64::NAN; rows];
        dot_rows(&mut dispatched, &data, stride, col, &x);
        assert!(
            same_bits(&portable, &dispatched),
            "dispatched, {rows} × {width}"
        );
        #[cfg(target_arch = "x86_64")]
        {
            if has("avx2") {
                let mut simd = vec![f64::NAN; rows];
                // SAFETY: the CPU supports AVX2, checked just above.
                unsafe { row_products::dot_rows_avx2(&mut simd, &data, stride, col, &x) };
                assert!(same_bits(&portable, &simd), "AVX2, {rows} × {width}");
                compared.push("avx2");
            }
            if has("avx512f") {
                let mut simd = vec![f64::NAN; rows];
                // SAFETY: the CPU supports AVX-512F, checked just above.
                unsafe { row_products::dot_rows_avx512(&mut simd, &data, stride, col, &x) };
                assert!(same_bits(&portable, &simd), "AVX-512, {rows} × {width}");
                compared.push("avx512f");
                let b = rng.vector(width);
                let (mut pa, mut pb) = (vec![f64::NAN; rows], vec![f64::NAN; rows]);
                let (mut sa, mut sb) = (vec![f64::NAN; rows], vec![f64::NAN; rows]);
                dot_rows_portable(&mut pa, &data[col..], stride, 0, &x);
                dot_rows_portable(&mut pb, &data[col..], stride, 0, &b);
                // SAFETY: the CPU supports AVX-512F, checked just above.
                unsafe {
                    row_products::dot_rows2_avx512(&mut sa, &mut sb, &data[col..], stride, &x, &b)
                };
                assert!(
                    same_bits(&pa, &sa) && same_bits(&pb, &sb),
                    "AVX-512 pair, {rows} × {width}"
                );
            }
        }
    }
    compared.dedup();
    eprintln!("row products compared bit for bit with the builds {compared:?}");
}

#[test]
fn the_avx2_builds_of_the_batched_kernels_give_the_portable_bits() {
    #[cfg(target_arch = "x86_64")]
    {
        if !has("avx2") {
            eprintln!("this CPU has no AVX2: only the portable build runs here");
            return;
        }
        let mut rng = Rng(0x5eed_0003);
        for (rows, width) in shapes() {
            let stride = width + 5;
            let col = 3;
            let data = rng.vector((rows + 1) * stride);
            let mut v = rng.vector(width.max(1));
            let (tau, _) = householder(&mut v);
            let v = &v[..width.min(v.len())];
            let (mut portable, mut simd) = (data.clone(), data.clone());
            if width > 0 && col + width <= stride {
                reflect_rows_body(&mut portable, stride, 0..rows, col, v, tau);
                // SAFETY: the CPU supports AVX2, checked above.
                unsafe { reflect_rows_avx2(&mut simd, stride, 0..rows, col, v, tau) };
                assert!(
                    same_bits(&portable, &simd),
                    "reflect_rows, {rows} × {width}"
                );
            }

            let coefficients = rng.vector(rows);
            let (mut portable, mut simd) = (rng.vector(width), vec![0.0; width]);
            simd.copy_from_slice(&portable);
            combine_rows_body(&mut portable, 0.7, &coefficients, &data, stride, col);
            // SAFETY: the CPU supports AVX2, checked above.
            unsafe { combine_rows_avx2(&mut simd, 0.7, &coefficients, &data, stride, col) };
            assert!(
                same_bits(&portable, &simd),
                "combine_rows, {rows} × {width}"
            );

            let (a, b) = (rng.vector(width), rng.vector(width));
            let (mut pa, mut pb, mut sa, mut sb) = (a.clone(), b.clone(), a, b);
            rotate_rows_body(&mut pa, &mut pb, 0.6, 0.8);
            // SAFETY: the CPU supports AVX2, checked above.
            unsafe { rotate_rows_avx2(&mut sa, &mut sb, 0.6, 0.8) };
            assert!(
                same_bits(&pa, &sa) && same_bits(&pb, &sb),
                "rotate_rows, {width}"
            );

            let s = rng.vector(stride);
            let vj = rng.vector(rows);
            let block = &data[..rows * stride];
            let (mut portable, mut simd) = (block.to_vec(), block.to_vec());
            subtract_outer_body(&mut portable, stride, &vj, &s);
            // SAFETY: the CPU supports AVX2, checked above.
            unsafe { subtract_outer_avx2(&mut simd, stride, &vj, &s) };
            assert!(
                same_bits(&portable, &simd),
                "subtract_outer, {rows} × {stride}"
            );
        }
        for n in [1, 4, 7, 8, 11, 16, 23] {
            let data = rng.vector(n * n);
            let mut vectors = vec![0.0; n * n];
            let mut chain = Vec::new();
            for j in 0..n.min(5) {
                let v = &mut vectors[j * n + j..(j + 1) * n];
                for x in v.iter_mut() {
                    *x = rng.value();
                }
                let (tau, _) = householder(v);
                chain.push((j, j, tau));
            }
            let (mut portable, mut simd) = (data.clone(), data);
            let (mut sum_p, mut sum_s) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
            reflect_columns_chain_body(&mut portable, n, &chain, &vectors, &mut sum_p);
            // SAFETY: the CPU supports AVX2, checked above.
            unsafe { reflect_columns_chain_avx2(&mut simd, n, &chain, &vectors, &mut sum_s) };
            assert!(same_bits(&portable, &simd), "reflect_columns_chain, {n}");
        }
    }
}
