//! The distributions of a population's keys, as inverse CDFs x = F^-1(u) of a uniform u in
//! (0, 1), optionally truncated to [low, high]: u is first mapped into [F(low), F(high)].
//! - normal(mean, sd): x = mean + sd Phi^-1(u);
//! - lognormal(median, gsd): x = median gsd^(Phi^-1(u)) (ln x normal with sd ln gsd);
//! - uniform(low, high): x = low + u (high - low);
//! - triangular(low, mode, high): the inverse of the piecewise quadratic CDF.

/// One key's distribution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Distribution {
    /// Normal, mean and standard deviation.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (>= 0).
        sd: f64,
    },
    /// Log-normal, median and geometric standard deviation (>= 1).
    LogNormal {
        /// Median (> 0).
        median: f64,
        /// Geometric standard deviation.
        gsd: f64,
    },
    /// Uniform on [low, high].
    Uniform {
        /// Lower end.
        low: f64,
        /// Upper end.
        high: f64,
    },
    /// Triangular on [low, high] with its mode.
    Triangular {
        /// Lower end.
        low: f64,
        /// Mode.
        mode: f64,
        /// Upper end.
        high: f64,
    },
}

/// Phi(z), the standard normal CDF (erfc keeps the far tails accurate).
pub fn normal_cdf(z: f64) -> f64 {
    0.5 * libm::erfc(-z / std::f64::consts::SQRT_2)
}

/// Phi^-1(p) for p in (0, 1): Acklam's rational approximation (relative error 1.15e-9)
/// refined by one Halley step on Phi, which makes it accurate to about 1e-15.
pub fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    let p = p.clamp(1e-300, 1.0 - 1e-16);
    let low = 0.02425;
    let x = if p < low {
        let q = (-2.0 * p.ln()).sqrt();
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    } else if p <= 1.0 - low {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    } else {
        let q = (-2.0 * (1.0 - p).ln()).sqrt();
        -(((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    // Halley's step on Phi(x) - p.
    let e = normal_cdf(x) - p;
    let u = e * (2.0 * std::f64::consts::PI).sqrt() * (x * x / 2.0).exp();
    x - u / (1.0 + x * u / 2.0)
}

impl Distribution {
    /// F(x), the CDF.
    pub fn cdf(&self, x: f64) -> f64 {
        match *self {
            Self::Normal { mean, sd } if sd > 0.0 => normal_cdf((x - mean) / sd),
            Self::Normal { mean, .. } => f64::from(x >= mean),
            Self::LogNormal { median, gsd } if gsd > 1.0 => {
                if x <= 0.0 {
                    0.0
                } else {
                    normal_cdf((x / median).ln() / gsd.ln())
                }
            }
            Self::LogNormal { median, .. } => f64::from(x >= median),
            Self::Uniform { low, high } if high > low => ((x - low) / (high - low)).clamp(0.0, 1.0),
            Self::Uniform { low, .. } => f64::from(x >= low),
            Self::Triangular { low, mode, high } if high > low => {
                if x <= low {
                    0.0
                } else if x >= high {
                    1.0
                } else if x <= mode {
                    (x - low).powi(2) / ((high - low) * (mode - low))
                } else {
                    1.0 - (high - x).powi(2) / ((high - low) * (high - mode))
                }
            }
            Self::Triangular { low, .. } => f64::from(x >= low),
        }
    }

    /// F^-1(u), the quantile.
    pub fn quantile(&self, u: f64) -> f64 {
        match *self {
            Self::Normal { mean, sd } => mean + sd * normal_quantile(u),
            Self::LogNormal { median, gsd } => median * gsd.powf(normal_quantile(u)),
            Self::Uniform { low, high } => low + u * (high - low),
            Self::Triangular { low, mode, high } => {
                let fc = if high > low {
                    (mode - low) / (high - low)
                } else {
                    0.5
                };
                if u < fc {
                    low + (u * (high - low) * (mode - low)).sqrt()
                } else {
                    high - ((1.0 - u) * (high - low) * (high - mode)).sqrt()
                }
            }
        }
    }

    /// The value at u, truncated to [low, high] where given: u is mapped into
    /// [F(low), F(high)] and inverted, so the truncated distribution keeps its shape.
    pub fn sample(&self, u: f64, low: Option<f64>, high: Option<f64>) -> f64 {
        let a = low.map_or(0.0, |l| self.cdf(l));
        let b = high.map_or(1.0, |h| self.cdf(h));
        let x = self.quantile(a + u * (b - a));
        match (low, high) {
            (Some(l), Some(h)) => x.clamp(l, h),
            (Some(l), None) => x.max(l),
            (None, Some(h)) => x.min(h),
            (None, None) => x,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_normal_quantile_inverts_the_cdf_and_hits_known_values() {
        // Phi^-1(0.975) = 1.959963984540054 (tables), Phi(1) = 0.8413447460685429.
        assert!((normal_quantile(0.975) - 1.959_963_984_540_054).abs() < 1e-12);
        assert!((normal_cdf(1.0) - 0.841_344_746_068_542_9).abs() < 1e-14);
        for p in [1e-10, 1e-4, 0.02, 0.3, 0.5, 0.9, 0.999_99] {
            assert!(
                (normal_cdf(normal_quantile(p)) / p - 1.0).abs() < 1e-12,
                "{p}"
            );
        }
    }

    #[test]
    fn quantiles_give_the_distributions_moments() {
        let n = 20_000;
        let mean = |d: Distribution| {
            (0..n)
                .map(|i| d.quantile((i as f64 + 0.5) / n as f64))
                .sum::<f64>()
                / n as f64
        };
        assert!((mean(Distribution::Normal { mean: 3.0, sd: 2.0 }) - 3.0).abs() < 1e-6);
        // Log-normal: mean = median exp(ln(gsd)^2 / 2).
        let ln = Distribution::LogNormal {
            median: 2.0,
            gsd: 1.5,
        };
        let want = 2.0 * (1.5f64.ln().powi(2) / 2.0).exp();
        assert!((mean(ln) / want - 1.0).abs() < 1e-3);
        // Triangular: mean = (low + mode + high) / 3.
        let tri = Distribution::Triangular {
            low: 1.0,
            mode: 2.0,
            high: 6.0,
        };
        assert!((mean(tri) - 3.0).abs() < 1e-4);
        assert!((tri.cdf(tri.quantile(0.3)) - 0.3).abs() < 1e-12);
    }

    #[test]
    fn truncation_keeps_values_within_the_bounds() {
        let d = Distribution::Normal { mean: 0.0, sd: 1.0 };
        for i in 0..100 {
            let x = d.sample(i as f64 / 99.0, Some(-0.5), Some(2.0));
            assert!((-0.5..=2.0).contains(&x));
        }
        // The median of N(0,1) truncated to [0, inf) is Phi^-1(0.75).
        assert!((d.sample(0.5, Some(0.0), None) - normal_quantile(0.75)).abs() < 1e-12);
    }
}
