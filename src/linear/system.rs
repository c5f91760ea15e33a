//! Linear second-order systems M q'' + D q' + K q = b u and their harmonic response.
//!
//! Elements are assembled on relative displacements: an element of stiffness c and damping d on
//! the relative displacement r = sum_k a_k q_k adds c a a^T to K and d a a^T to D, so a lever
//! (the hydraulic ratio i_h) is an element coefficient, not a hand-derived matrix entry.

use super::dense;
use nalgebra::{Complex, DMatrix, DVector};

/// Systems with up to this many coordinates are solved on the stack
/// ([`SecondOrderSystem::response`]).
pub const FIXED_DOF: usize = 4;

/// A linear mechanical system with one scalar input.
#[derive(Debug, Clone, PartialEq)]
pub struct SecondOrderSystem {
    /// Mass matrix M \[kg\] (on the generalized coordinates).
    pub mass: DMatrix<f64>,
    /// Damping matrix D \[N s/m\].
    pub damping: DMatrix<f64>,
    /// Stiffness matrix K \[N/m\].
    pub stiffness: DMatrix<f64>,
    /// Input distribution b \[-\]: generalized force per unit input force.
    pub input: DVector<f64>,
}

impl SecondOrderSystem {
    /// An empty system of `n` coordinates with the given diagonal masses.
    pub fn with_masses(masses_kg: &[f64]) -> Self {
        let n = masses_kg.len();
        Self {
            mass: DMatrix::from_diagonal(&DVector::from_column_slice(masses_kg)),
            damping: DMatrix::zeros(n, n),
            stiffness: DMatrix::zeros(n, n),
            input: DVector::zeros(n),
        }
    }

    /// Adds a spring-damper (c \[N/m\], d \[N s/m\]) on r = sum a_k q_k, given as (k, a_k) pairs.
    pub fn add_element(&mut self, terms: &[(usize, f64)], c: f64, d: f64) {
        for &(i, ai) in terms {
            for &(j, aj) in terms {
                self.stiffness[(i, j)] += c * ai * aj;
                self.damping[(i, j)] += d * ai * aj;
            }
        }
    }

    /// Complex amplitudes Q of the coordinates for a unit input at angular frequency omega:
    /// (K + j omega D - omega^2 M) Q = b. `None` if the dynamic stiffness is singular.
    ///
    /// Up to [`FIXED_DOF`] coordinates (every configuration of the paper's model) the system is
    /// solved on the stack ([`dense::solve_in_place`]), padded to [[A, 0], [0, I]] (the same
    /// solution for the used block, and the same pivots); larger ones by nalgebra's LU on the
    /// heap.
    pub fn response(&self, omega_rad_s: f64) -> Option<DVector<Complex<f64>>> {
        let n = self.mass.nrows();
        let entry = |i: usize, j: usize| {
            Complex::new(
                self.stiffness[(i, j)] - omega_rad_s * omega_rad_s * self.mass[(i, j)],
                omega_rad_s * self.damping[(i, j)],
            )
        };
        if n <= FIXED_DOF {
            let zero = Complex::new(0.0, 0.0);
            let mut a = [[zero; FIXED_DOF]; FIXED_DOF];
            let mut b = [zero; FIXED_DOF];
            for (i, row) in a.iter_mut().enumerate() {
                for (j, e) in row.iter_mut().enumerate() {
                    *e = match (i < n && j < n, i == j) {
                        (true, _) => entry(i, j),
                        (false, true) => Complex::new(1.0, 0.0),
                        (false, false) => zero,
                    };
                }
                if i < n {
                    b[i] = Complex::new(self.input[i], 0.0);
                }
            }
            if !dense::solve_in_place(&mut a, &mut b) {
                return None;
            }
            return Some(DVector::from_fn(n, |i, _| b[i]));
        }
        let a = DMatrix::from_fn(n, n, entry);
        let b = self.input.map(|v| Complex::new(v, 0.0));
        a.lu().solve(&b)
    }

    /// Undamped natural frequencies \[Hz\], ascending: eigenvalues of M^-1 K (M diagonal).
    pub fn undamped_frequencies_hz(&self) -> Vec<f64> {
        let n = self.mass.nrows();
        // Symmetric form M^-1/2 K M^-1/2.
        let s = DMatrix::from_fn(n, n, |i, j| {
            self.stiffness[(i, j)] / (self.mass[(i, i)] * self.mass[(j, j)]).sqrt()
        });
        let mut f: Vec<f64> = s
            .symmetric_eigenvalues()
            .iter()
            .map(|&l| l.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
            .collect();
        f.sort_by(f64::total_cmp);
        f
    }
}

impl SecondOrderSystem {
    /// The slowest decay rate of its free motion \[1/s\]: the smallest -Re(lambda) over the
    /// eigenvalues lambda of the first-order form x' = [[0, I], [-M^-1 K, -M^-1 D]] x (how
    /// long a transient takes to die out: e^(-rate t)). `None` if M is singular.
    pub fn slowest_decay_rate_per_s(&self) -> Option<f64> {
        let n = self.mass.nrows();
        let m_inv = self.mass.clone().try_inverse()?;
        let (mk, md) = (&m_inv * &self.stiffness, &m_inv * &self.damping);
        let a = DMatrix::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
            (true, true) => 0.0,
            (true, false) => f64::from(u8::from(j - n == i)),
            (false, true) => -mk[(i - n, j)],
            (false, false) => -md[(i - n, j - n)],
        });
        a.complex_eigenvalues()
            .iter()
            .map(|l| -l.re)
            .filter(|r| r.is_finite())
            .reduce(f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn single_oscillator_matches_the_closed_form() {
        let (m, c, d) = (2.0, 50.0, 0.3);
        let mut s = SecondOrderSystem::with_masses(&[m]);
        s.add_element(&[(0, 1.0)], c, d);
        s.input[0] = 1.0;
        for &w in &[0.5, 5.0, 50.0] {
            let x = s.response(w).unwrap()[0];
            let expected = Complex::new(1.0, 0.0) / Complex::new(c - m * w * w, w * d);
            assert!((x - expected).norm() < 1e-14);
        }
        let f = s.undamped_frequencies_hz()[0];
        assert!((f - (c / m).sqrt() / (2.0 * std::f64::consts::PI)).abs() < 1e-12);
    }

    #[test]
    fn the_stack_solve_equals_the_heap_lu() {
        // A 3-mass chain with a lever, against nalgebra's heap LU of the same matrix.
        let mut s = SecondOrderSystem::with_masses(&[1e-5, 3e-6, 2e-4]);
        s.add_element(&[(0, 1.0)], 400.0, 0.02);
        s.add_element(&[(0, 1.0), (1, -1.3)], 900.0, 0.005);
        s.add_element(&[(1, 1.0), (2, -1.0)], 150.0, 0.001);
        s.input[1] = 1.0;
        s.input[2] = -1.0;
        for f in [10.0, 950.0, 4000.0, 20000.0] {
            let w = 2.0 * std::f64::consts::PI * f;
            let a = DMatrix::from_fn(3, 3, |i, j| {
                Complex::new(
                    s.stiffness[(i, j)] - w * w * s.mass[(i, j)],
                    w * s.damping[(i, j)],
                )
            });
            let want = a
                .lu()
                .solve(&s.input.map(|v| Complex::new(v, 0.0)))
                .unwrap();
            let got = s.response(w).unwrap();
            assert_eq!(got.len(), 3);
            for (g, e) in got.iter().zip(want.iter()) {
                assert!((g - e).norm() <= 1e-12 * e.norm(), "{f} Hz: {g} vs {e}");
            }
        }
    }

    #[test]
    fn lever_element_scales_with_the_square_of_the_ratio() {
        let mut s = SecondOrderSystem::with_masses(&[1.0, 1.0]);
        s.add_element(&[(0, 1.0), (1, -2.0)], 3.0, 0.0);
        assert_eq!(s.stiffness[(0, 0)], 3.0);
        assert_eq!(s.stiffness[(0, 1)], -6.0);
        assert_eq!(s.stiffness[(1, 1)], 12.0);
    }

    #[test]
    fn the_slowest_decay_of_a_damped_oscillator_is_d_over_2m() {
        // m x'' + d x' + c x = 0: lambda = -d/(2m) +- j sqrt(c/m - (d/2m)^2).
        let mut s = SecondOrderSystem::with_masses(&[2e-3]);
        s.add_element(&[(0, 1.0)], 50.0, 0.01);
        let rate = s.slowest_decay_rate_per_s().unwrap();
        assert!((rate / (0.01 / (2.0 * 2e-3)) - 1.0).abs() < 1e-9, "{rate}");
    }
}
