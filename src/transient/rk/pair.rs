//! What an embedded explicit Runge-Kutta pair with a continuous extension is to the core
//! ([`super::Erk`]): its S stages of a step, its error weights, and the E further stages its
//! dense output takes when it is asked for (Verner's pair here 1, for its extension of order 5;
//! Verner's own of order 6 would take 3; Tsitouras' none).
//!
//! A step of h from (t, y): k_i = f(t + c_i h, y + h sum_{j<i} a_ij k_j), i = 1..S, the last
//! stage first same as last: its row a_Sj is b, so y_new is its argument and k_S = f(t + h,
//! y_new). The error estimate is h sum_i d_i k_i, d = b - b_hat. The dense output at
//! t + theta h is y + h (sum_i b_i(theta) k_i + sum_e b_e(theta) k_e) with the extra stages
//! k_e = f(t + c_e h, y + h (sum_i a_ei k_i + sum_{e'<e} a_ee' k_e')).

/// An embedded pair of S stages a step (the last one first same as last) and E extra stages
/// of its dense output.
pub trait Pair<const S: usize, const E: usize> {
    /// The order of the embedded (error-estimating) formula, q: the step-size controller's
    /// exponent is 1/(q + 1).
    const ERROR_ORDER: i32;
    /// c_i of the step's stages.
    const C: [f64; S];
    /// a_ij of the step's stages (row i, the columns j < i; row S - 1 is b).
    const A: [[f64; S]; S];
    /// d_i = b_i - b_hat_i.
    const D: [f64; S];
    /// c_e of the extra stages.
    const CE: [f64; E];
    /// a_ei of each extra stage on the step's stages, and on the extra stages before it.
    const AE: [([f64; S], [f64; E]); E];
    /// The dense output's weights at theta in \[0, 1\]: b_i(theta) of the step's stages and
    /// b_e(theta) of the extra ones.
    fn dense(theta: f64) -> ([f64; S], [f64; E]);
}

#[cfg(test)]
pub(super) mod checks {
    //! The conditions every pair must meet, for the pairs' own tests.
    use super::Pair;

    /// The row sums of a are the nodes c, for the step's and the extra stages.
    pub fn row_sums_are_the_nodes<P: Pair<S, E>, const S: usize, const E: usize>(tol: f64) {
        for i in 0..S {
            let sum: f64 = P::A[i].iter().take(i).sum();
            assert!(
                (sum - P::C[i]).abs() < tol,
                "row {i}: {sum} vs c {}",
                P::C[i]
            );
        }
        for e in 0..E {
            let sum: f64 = P::AE[e].0.iter().sum::<f64>() + P::AE[e].1.iter().take(e).sum::<f64>();
            assert!(
                (sum - P::CE[e]).abs() < tol,
                "extra {e}: {sum} vs c {}",
                P::CE[e]
            );
        }
    }

    /// b (the last row of a) integrates c^(k-1) exactly for k = 1..=order, b_hat = b - d for
    /// k = 1..=error order, and the dense output's weights at theta = 0 and 1 are 0 and b.
    pub fn weights_meet_the_quadrature_conditions<P: Pair<S, E>, const S: usize, const E: usize>(
        order: i32,
        tol: f64,
    ) {
        let b = P::A[S - 1];
        for k in 1..=order {
            let q: f64 = (0..S).map(|i| b[i] * P::C[i].powi(k - 1)).sum();
            assert!((q - 1.0 / k as f64).abs() < tol, "b, c^{}: {q}", k - 1);
        }
        for k in 1..=P::ERROR_ORDER {
            let q: f64 = (0..S).map(|i| (b[i] - P::D[i]) * P::C[i].powi(k - 1)).sum();
            assert!((q - 1.0 / k as f64).abs() < tol, "b_hat, c^{}: {q}", k - 1);
        }
        // b_hat must differ from b, or the estimate is zero.
        assert!(P::D.iter().any(|d| d.abs() > 1e-3));
        let (b0, e0) = P::dense(0.0);
        assert!(b0.iter().chain(&e0).all(|w| w.abs() < tol), "{b0:?} {e0:?}");
        let (b1, e1) = P::dense(1.0);
        for i in 0..S {
            assert!(
                (b1[i] - b[i]).abs() < tol,
                "b_{i}(1) = {} vs {}",
                b1[i],
                b[i]
            );
        }
        assert!(e1.iter().all(|w| w.abs() < tol), "{e1:?}");
    }

    /// The dense output's weights integrate c^(k-1) over (0, theta) exactly for
    /// k = 1..=order at every theta: sum_i b_i(theta) c_i^(k-1) = theta^k / k over the step's
    /// and the extra stages (the bushy trees of its order conditions).
    pub fn dense_output_meets_the_quadrature_conditions<
        P: Pair<S, E>,
        const S: usize,
        const E: usize,
    >(
        order: i32,
        tol: f64,
    ) {
        for j in 1..10 {
            let th = j as f64 / 10.0;
            let (b, be) = P::dense(th);
            for k in 1..=order {
                let q: f64 = (0..S).map(|i| b[i] * P::C[i].powi(k - 1)).sum::<f64>()
                    + (0..E).map(|e| be[e] * P::CE[e].powi(k - 1)).sum::<f64>();
                let want = th.powi(k) / k as f64;
                assert!(
                    (q - want).abs() < tol,
                    "theta {th}, c^{}: {q} vs {want}",
                    k - 1
                );
            }
        }
    }
}
