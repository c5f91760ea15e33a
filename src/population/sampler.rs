//! Points u in the unit cube (0, 1)^d from which a population's samples are drawn, seeded and
//! reproducible: point i depends only on (seed, i), never on how the points are split into
//! shards.
//! - `random`: independent uniforms (SplitMix64 of seed, point and dimension);
//! - `lhs`: Latin hypercube, each dimension a seeded permutation of the n strata with a
//!   uniform offset inside each;
//! - `sobol`: the Sobol sequence with Owen scrambling (Burley 2020, `sobol_burley`), up to 256
//!   dimensions.
//!
//! Rank correlations are induced by Iman & Conover (1982): the points' ranks are rearranged
//! per dimension to follow the ranks of correlated normal scores (Cholesky factor of the
//! target correlation), which keeps every marginal as it is.

/// How the points are made.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sampler {
    /// Independent uniforms.
    Random,
    /// Latin hypercube.
    Lhs,
    /// Scrambled Sobol sequence.
    Sobol,
}

/// SplitMix64 (Steele et al. 2014): a well-mixed 64-bit hash of `x`.
pub fn splitmix(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// A uniform in (0, 1) from (seed, a, b).
pub fn uniform(seed: u64, a: u64, b: u64) -> f64 {
    let h = splitmix(splitmix(splitmix(seed) ^ a) ^ b.wrapping_mul(0xD6E8_FEB8_6659_FD93));
    ((h >> 11) as f64 + 0.5) / (1u64 << 53) as f64
}

/// A seeded permutation of 0..n (Fisher-Yates with the hash above).
fn permutation(n: usize, seed: u64, dim: u64) -> Vec<usize> {
    let mut p: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        let j = (uniform(seed, dim ^ 0x5555, i as u64) * (i + 1) as f64) as usize;
        p.swap(i, j.min(i));
    }
    p
}

/// n points in d dimensions: `points[i][k]` in (0, 1).
pub fn points(sampler: Sampler, n: usize, d: usize, seed: u64) -> Vec<Vec<f64>> {
    let clamp = |u: f64| u.clamp(1e-12, 1.0 - 1e-12);
    match sampler {
        Sampler::Random => (0..n)
            .map(|i| (0..d).map(|k| uniform(seed, i as u64, k as u64)).collect())
            .collect(),
        Sampler::Lhs => {
            let perms: Vec<Vec<usize>> = (0..d).map(|k| permutation(n, seed, k as u64)).collect();
            (0..n)
                .map(|i| {
                    (0..d)
                        .map(|k| {
                            let jitter = uniform(seed ^ 0xA5A5, i as u64, k as u64);
                            clamp((perms[k][i] as f64 + jitter) / n as f64)
                        })
                        .collect()
                })
                .collect()
        }
        Sampler::Sobol => {
            let s = (splitmix(seed) >> 32) as u32;
            (0..n)
                .map(|i| {
                    (0..d)
                        .map(|k| clamp(f64::from(sobol_burley::sample(i as u32, k as u32, s))))
                        .collect()
                })
                .collect()
        }
    }
}

/// Ranks 0..n of `v` (ties by position).
fn ranks(v: &[f64]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..v.len()).collect();
    idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]).then(a.cmp(&b)));
    let mut r = vec![0; v.len()];
    for (rank, &i) in idx.iter().enumerate() {
        r[i] = rank;
    }
    r
}

/// Spearman's rank correlation of two columns.
pub fn rank_correlation(a: &[f64], b: &[f64]) -> f64 {
    let (ra, rb) = (ranks(a), ranks(b));
    let n = a.len() as f64;
    let m = (n - 1.0) / 2.0;
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in ra.iter().zip(&rb) {
        let (x, y) = (*x as f64 - m, *y as f64 - m);
        sab += x * y;
        saa += x * x;
        sbb += y * y;
    }
    sab / (saa * sbb).sqrt()
}

/// Rearranges each dimension of `points` (n x d) so that the rank correlations approach
/// `target` (d x d, symmetric, unit diagonal, positive definite): Iman-Conover with van der
/// Waerden scores. Errors when `target` is not positive definite.
pub(crate) fn induce_rank_correlation(
    points: &mut [Vec<f64>],
    target: &nalgebra::DMatrix<f64>,
) -> Result<(), String> {
    let n = points.len();
    let d = target.nrows();
    if n < 3 || d < 2 {
        return Ok(());
    }
    let chol = target
        .clone()
        .cholesky()
        .ok_or("the rank correlations do not form a positive-definite matrix")?;
    // Scores: Phi^-1(r / (n + 1)), each column a seeded permutation of them.
    let scores: Vec<f64> = (1..=n)
        .map(|r| super::distribution::normal_quantile(r as f64 / (n as f64 + 1.0)))
        .collect();
    let mut s = nalgebra::DMatrix::<f64>::zeros(n, d);
    for k in 0..d {
        let p = permutation(n, 0x1C0_u64 ^ k as u64, k as u64);
        for i in 0..n {
            s[(i, k)] = scores[p[i]];
        }
    }
    // Remove the sample correlation of the scores, then impose the target.
    let cov = (s.transpose() * &s) / n as f64;
    let e = cov
        .cholesky()
        .ok_or("the population has too few samples to correlate")?;
    let e_inv_t = e
        .l()
        .try_inverse()
        .ok_or("singular score correlation")?
        .transpose();
    let t = &s * e_inv_t * chol.l().transpose();
    for k in 0..d {
        let col: Vec<f64> = (0..n).map(|i| t[(i, k)]).collect();
        let r = ranks(&col);
        let mut sorted: Vec<f64> = points.iter().map(|p| p[k]).collect();
        sorted.sort_by(f64::total_cmp);
        for i in 0..n {
            points[i][k] = sorted[r[i]];
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_sampler_fills_the_cube_evenly_and_reproducibly() {
        for s in [Sampler::Random, Sampler::Lhs, Sampler::Sobol] {
            let p = points(s, 512, 3, 7);
            assert_eq!(p, points(s, 512, 3, 7), "{s:?} is reproducible");
            for k in 0..3 {
                let mean = p.iter().map(|x| x[k]).sum::<f64>() / 512.0;
                assert!((mean - 0.5).abs() < 0.04, "{s:?} dim {k}: mean {mean}");
                assert!(p.iter().all(|x| x[k] > 0.0 && x[k] < 1.0));
            }
        }
        // A Latin hypercube has one point in each of the n strata of every dimension.
        let p = points(Sampler::Lhs, 100, 2, 3);
        let mut strata: Vec<usize> = p.iter().map(|x| (x[0] * 100.0) as usize).collect();
        strata.sort();
        assert_eq!(strata, (0..100).collect::<Vec<_>>());
        // A point does not depend on how many are drawn (shards agree with one run).
        assert_eq!(
            points(Sampler::Sobol, 10, 2, 1)[3],
            points(Sampler::Sobol, 50, 2, 1)[3]
        );
        assert_eq!(
            points(Sampler::Random, 10, 2, 1)[3],
            points(Sampler::Random, 50, 2, 1)[3]
        );
    }

    #[test]
    fn iman_conover_gives_the_rank_correlation_and_keeps_the_marginals() {
        let mut p = points(Sampler::Lhs, 2000, 2, 11);
        let before: Vec<f64> = {
            let mut v: Vec<f64> = p.iter().map(|x| x[1]).collect();
            v.sort_by(f64::total_cmp);
            v
        };
        let target = nalgebra::DMatrix::from_row_slice(2, 2, &[1.0, 0.7, 0.7, 1.0]);
        induce_rank_correlation(&mut p, &target).unwrap();
        let (a, b): (Vec<f64>, Vec<f64>) = p.iter().map(|x| (x[0], x[1])).unzip();
        let r = rank_correlation(&a, &b);
        assert!((r - 0.7).abs() < 0.03, "{r}");
        let mut after = b.clone();
        after.sort_by(f64::total_cmp);
        assert_eq!(before, after, "the marginal is kept");
        let bad = nalgebra::DMatrix::from_row_slice(2, 2, &[1.0, 1.5, 1.5, 1.0]);
        assert!(induce_rank_correlation(&mut p, &bad).is_err());
    }
}
