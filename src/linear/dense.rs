//! A small dense complex system A x = b of fixed size, solved in place on the stack by
//! Gaussian elimination with partial pivoting (LAPACK's zgesv without blocking: at column k the
//! pivot is the row i >= k of largest |Re a_ik| + |Im a_ik|, rows are swapped, the rows below are
//! eliminated, a_ij -= (a_ik / a_kk) a_kj, then back substitution x_i = (b_i - sum_j>i a_ij x_j)
//! / a_ii).
//!
//! This is the frequency response's inner loop (one 4 x 4 solve per frequency and case):
//! written on arrays, with no bounds checks or generic dispatch left in the loops, it costs a
//! fraction of nalgebra's generic LU and its two triangular solves, with the same pivots.

use nalgebra::Complex;

/// |Re z| + |Im z|: the pivot's size (LAPACK's dcabs1, nalgebra's `norm1`).
fn size(z: Complex<f64>) -> f64 {
    z.re.abs() + z.im.abs()
}

/// Solves `a x = b`, overwriting `b` with x (`a` is destroyed). `false` where a pivot is zero
/// (the matrix is singular) or not finite; `b` is then unspecified.
pub fn solve_in_place<const N: usize>(
    a: &mut [[Complex<f64>; N]; N],
    b: &mut [Complex<f64>; N],
) -> bool {
    for k in 0..N {
        let mut p = k;
        let mut best = size(a[k][k]);
        for (i, row) in a.iter().enumerate().skip(k + 1) {
            let s = size(row[k]);
            if s > best {
                best = s;
                p = i;
            }
        }
        if best == 0.0 || !best.is_finite() {
            return false;
        }
        if p != k {
            a.swap(p, k);
            b.swap(p, k);
        }
        let pivot = a[k];
        let inv = Complex::new(1.0, 0.0) / pivot[k];
        for i in k + 1..N {
            let l = a[i][k] * inv;
            if l == Complex::new(0.0, 0.0) {
                continue;
            }
            for j in k + 1..N {
                a[i][j] -= l * pivot[j];
            }
            b[i] -= l * b[k];
        }
    }
    for i in (0..N).rev() {
        let mut s = b[i];
        for j in i + 1..N {
            s -= a[i][j] * b[j];
        }
        b[i] = s / a[i][i];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// A deterministic pseudo-random complex number in (-1, 1)^2 (xorshift).
    fn next(state: &mut u64) -> Complex<f64> {
        let mut u = || {
            *state ^= *state << 13;
            *state ^= *state >> 7;
            *state ^= *state << 17;
            (*state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        Complex::new(u(), u())
    }

    #[test]
    fn random_systems_match_nalgebras_lu_and_their_residual_vanishes() {
        let mut s = 0x9e37_79b9_7f4a_7c15_u64;
        for _ in 0..200 {
            let mut a = [[Complex::new(0.0, 0.0); 4]; 4];
            let mut b = [Complex::new(0.0, 0.0); 4];
            for (row, bi) in a.iter_mut().zip(b.iter_mut()) {
                row.iter_mut().for_each(|e| *e = next(&mut s));
                *bi = next(&mut s);
            }
            let (a0, b0) = (a, b);
            assert!(solve_in_place(&mut a, &mut b));
            let m = DMatrix::from_fn(4, 4, |i, j| a0[i][j]);
            let want = m
                .clone()
                .lu()
                .solve(&DVector::from_column_slice(&b0))
                .unwrap();
            let x = DVector::from_column_slice(&b);
            let scale = want.norm();
            assert!((&x - &want).norm() <= 1e-12 * scale, "{x} vs {want}");
            let r = &m * &x - DVector::from_column_slice(&b0);
            assert!(r.norm() <= 1e-12 * (m.norm() * scale));
        }
    }

    #[test]
    fn a_zero_leading_entry_needs_the_row_swap() {
        // [[0, 1], [1, 0]] x = [2, 3]: x = [3, 2].
        let z = Complex::new(0.0, 0.0);
        let one = Complex::new(1.0, 0.0);
        let mut a = [[z, one], [one, z]];
        let mut b = [Complex::new(2.0, 0.0), Complex::new(3.0, 0.0)];
        assert!(solve_in_place(&mut a, &mut b));
        assert_eq!(b, [Complex::new(3.0, 0.0), Complex::new(2.0, 0.0)]);
    }

    #[test]
    fn a_singular_or_non_finite_matrix_is_refused() {
        let one = Complex::new(1.0, 0.0);
        let mut a = [[one, one], [one, one]];
        let mut b = [one, one];
        assert!(!solve_in_place(&mut a, &mut b));
        let mut a = [[Complex::new(f64::NAN, 0.0), one], [one, one]];
        assert!(!solve_in_place(&mut a, &mut [one, one]));
    }
}
