//! The rules of the study tables, `[population]`, `[calibrate]` and `[design]`, that tie their keys
//! together (each number's range is the key registry's): a varied or fitted key takes one real
//! number and appears once; a distribution has the parameters its kind needs, with
//! low <= mode <= high; a correlation joins two different varied keys; bounds are ordered and
//! hold the start; the Sobol sampler's limits (2^16 points, 256 dimensions).

use super::keys::require_real_scalar;
use super::rule::Checker;
use super::types::{
    CalibrateSpec, DesignSpec, DistributionKind, PopulationSpec, SamplerKind, VarySpec,
};

/// The points the Sobol sampler gives at the most (its direction numbers' length).
pub const MAX_SOBOL_POINTS: u64 = 1 << 16;
/// The dimensions the Sobol sampler gives at the most.
pub const MAX_SOBOL_DIMENSIONS: usize = 256;

/// The `[population]` table's rules.
pub(super) fn check_population(c: &mut Checker, p: &PopulationSpec) {
    for (i, v) in p.vary.iter().enumerate() {
        let at = format!("population.vary[{i}]");
        let twice = p.vary[..i].iter().any(|o| o.key == v.key);
        check_key(c, &at, &v.key, twice.then_some("varied"));
        check_distribution(c, &at, v);
    }
    for (i, k) in p.correlations.iter().enumerate() {
        let at = format!("population.correlations[{i}]");
        for (name, key) in [("a", &k.a), ("b", &k.b)] {
            if !p.vary.iter().any(|v| v.key == *key) {
                c.push(
                    &format!("{at}.{name}"),
                    format!("\"{key}\""),
                    format!("a varied key (`{key}` is not a varied key)"),
                );
            }
        }
        if k.a == k.b {
            c.push(
                &format!("{at}.b"),
                format!("\"{}\"", k.b),
                "another key than `a` (a key with itself)",
            );
        }
    }
    if p.sampler == SamplerKind::Sobol {
        if p.samples > MAX_SOBOL_POINTS {
            c.push(
                "population.samples",
                p.samples,
                format!("at most {MAX_SOBOL_POINTS} with the Sobol sampler (use sampler = \"lhs\" or \"random\")"),
            );
        }
        let d = p.vary.len();
        let dims = if p.sensitivities && p.correlations.is_empty() {
            2 * d
        } else {
            d
        };
        if dims > MAX_SOBOL_DIMENSIONS {
            c.push(
                "population.vary",
                format!("{d} keys"),
                format!("keys that need at most {MAX_SOBOL_DIMENSIONS} Sobol dimensions ({dims} here: 2 per key with sensitivities)"),
            );
        }
    }
}

/// A varied key's distribution: the parameters of its kind, in order.
fn check_distribution(c: &mut Checker, at: &str, v: &VarySpec) {
    let kind = v.distribution;
    let needs: &[(&str, Option<f64>)] = match kind {
        DistributionKind::Normal => &[("mean", v.mean), ("sd", v.sd)],
        DistributionKind::Lognormal => &[("median", v.median), ("gsd", v.gsd)],
        DistributionKind::Uniform => &[("low", v.low), ("high", v.high)],
        DistributionKind::Triangular => &[("low", v.low), ("mode", v.mode), ("high", v.high)],
    };
    for (name, x) in needs {
        if x.is_none() {
            c.push(
                &format!("{at}.{name}"),
                "(missing)",
                format!("given: distribution = \"{}\" needs `{name}`", kind.as_str()),
            );
        }
    }
    if let (DistributionKind::Triangular, Some(l), Some(m), Some(h)) = (kind, v.low, v.mode, v.high)
    {
        if l > m || m > h {
            c.push(
                &format!("{at}.mode"),
                m,
                format!("within low = {l} and high = {h} (low <= mode <= high)"),
            );
        }
    }
    if let (Some(l), Some(h)) = (v.low, v.high) {
        if l > h {
            c.push(&format!("{at}.high"), h, format!("at least low = {l}"));
        }
    }
}

/// The `key` of the table at `at`: one that takes one real number, and not `again` (varied,
/// fitted) a second time.
fn check_key(c: &mut Checker, at: &str, key: &str, again: Option<&str>) {
    if let Err(e) = require_real_scalar(key) {
        c.push(
            &format!("{at}.key"),
            format!("\"{key}\""),
            format!("a scenario key that takes one real number: {e}"),
        );
    }
    if let Some(verb) = again {
        c.push(
            &format!("{at}.key"),
            format!("\"{key}\""),
            format!("a key {verb} once (it is {verb} twice)"),
        );
    }
}

/// The `[calibrate]` table's rules.
pub(super) fn check_calibrate(c: &mut Checker, spec: &CalibrateSpec) {
    for (i, k) in spec.keys.iter().enumerate() {
        let at = format!("calibrate.keys[{i}]");
        let twice = spec.keys[..i].iter().any(|o| o.key == k.key);
        check_key(c, &at, &k.key, twice.then_some("fitted"));
        if k.low >= k.high {
            c.push(
                &format!("{at}.high"),
                k.high,
                format!("above low = {}", k.low),
            );
        }
        if let Some(s) = k.start.filter(|s| !(k.low..=k.high).contains(s)) {
            c.push(
                &format!("{at}.start"),
                s,
                format!("within [{}, {}]", k.low, k.high),
            );
        }
    }
}

/// The `[design]` table's rules: an ordered preload range and increasing suspensions.
pub(super) fn check_design(c: &mut Checker, d: &DesignSpec) {
    let [lo, hi] = d.preload_n;
    if hi <= lo {
        c.push(
            "design.preload_n",
            format!("[{lo}, {hi}]"),
            "[low, high] with 0 < low < high (N)",
        );
    }
    c.increasing(
        "design.suspension_stiffness_n_per_m",
        &d.suspension_stiffness_n_per_m,
        "N/m",
        false,
    );
}
