//! The answer of a design: which initial preloads meet both requirements, over the ears.
//!
//! At a preload F the n ears give their judged L_eq,max minima L_i(F) (long-term or at
//! implantation) and output losses. With m = floor((1 - coverage) n), the share of ears below
//! the target stays within 1 - coverage exactly when at most m ears are below it, i.e. when
//! the (m+1)-th smallest L_(m)(F) >= target. Both requirements are then continuous margins,
//!
//! g_level(F) = L_(m)(F) - target_db,   g_loss(F) = max_output_loss_db - median_i loss_i(F),
//!
//! and a preload is admissible where h(F) = min(g_level, g_loss) >= 0. The window is the widest
//! run of admissible grid points; its edges are the roots of h between the grid points, found
//! by the Illinois method in ln F.

use super::ears::EarPoint;
use crate::math::root::illinois_crossing;
use crate::population::stats::percentile_sorted;

/// Below this, a margin is taken as this for the root finder (an ear lifted off for good has
/// an L_eq,max of -inf) \[dB\].
const FLOOR_DB: f64 = -1e3;
/// Width at which an edge's bracket stops, in ln F (0.01 % of the preload).
pub const EDGE_TOLERANCE: f64 = 1e-4;

/// The ears' values at one preload, taken together.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aggregate {
    /// Medians of the ears' values.
    pub median: EarPoint,
    /// Share of ears whose judged minimum is below the target \[-\].
    pub risk: f64,
    /// g_level \[dB\].
    pub level_margin_db: f64,
    /// g_loss \[dB\].
    pub loss_margin_db: f64,
}

impl Aggregate {
    /// The ears' `points` (one per ear, at least one) against the requirements.
    pub fn of(points: &[EarPoint], d: &crate::scenario::types::DesignSpec) -> Self {
        let n = points.len();
        let sorted = |get: &dyn Fn(&EarPoint) -> f64| -> Vec<f64> {
            let mut v: Vec<f64> = points.iter().map(get).collect();
            v.sort_by(f64::total_cmp);
            v
        };
        let judged = sorted(&|p| p.judged_db(d.long_term));
        let m = ((1.0 - d.coverage) * n as f64 + 1e-9).floor() as usize;
        let below = judged.iter().filter(|&&l| l < d.target_db).count();
        let median = EarPoint {
            long_term_preload_n: median(&sorted(&|p| p.long_term_preload_n)),
            l_eq_min_db: median(&sorted(&|p| p.l_eq_min_db)),
            l_eq_min_long_term_db: median(&sorted(&|p| p.l_eq_min_long_term_db)),
            output_loss_db: median(&sorted(&|p| p.output_loss_db)),
        };
        Self {
            median,
            risk: below as f64 / n as f64,
            level_margin_db: judged[m.min(n - 1)] - d.target_db,
            loss_margin_db: d.max_output_loss_db - median.output_loss_db,
        }
    }

    /// h = min(g_level, g_loss) \[dB\] (floored for the root finder).
    pub fn margin_db(&self) -> f64 {
        self.level_margin_db.min(self.loss_margin_db).max(FLOOR_DB)
    }

    /// Whether both requirements hold.
    pub fn admissible(&self) -> bool {
        self.level_margin_db >= 0.0 && self.loss_margin_db >= 0.0
    }
}

/// The median of sorted values (the mean of the middle two for an even count; -inf stays
/// -inf).
fn median(sorted: &[f64]) -> f64 {
    if sorted.iter().all(|v| v.is_finite()) {
        percentile_sorted(sorted, 50.0)
    } else {
        sorted[sorted.len() / 2]
    }
}

/// The widest run of admissible points, as (first, last) indices; and how many runs there are.
pub fn widest_run(admissible: &[bool]) -> (Option<(usize, usize)>, usize) {
    let mut runs = Vec::new();
    let mut start = None;
    for (i, &a) in admissible.iter().enumerate() {
        match (a, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                runs.push((s, i - 1));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        runs.push((s, admissible.len() - 1));
    }
    let count = runs.len();
    (runs.into_iter().max_by_key(|(a, b)| b - a), count)
}

/// The edge between the admissible preload `inside` and the inadmissible `outside` \[N\]: the
/// root of the margin `h` (of ln F) between them, to [`EDGE_TOLERANCE`].
pub fn edge(mut h: impl FnMut(f64) -> f64, inside: f64, outside: f64) -> f64 {
    let (ui, uo) = (inside.ln(), outside.ln());
    if ui < uo {
        // An upper edge: h >= 0 at the lower end.
        let b = illinois_crossing(&mut h, ui, uo, EDGE_TOLERANCE);
        (b - 0.5 * EDGE_TOLERANCE).exp()
    } else {
        // A lower edge: the same in -ln F.
        let b = illinois_crossing(|w| h(-w), -ui, -uo, EDGE_TOLERANCE);
        (-(b - 0.5 * EDGE_TOLERANCE)).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_widest_run_is_found_with_the_count() {
        let a = [false, true, true, false, true, true, true, false];
        assert_eq!(widest_run(&a), (Some((4, 6)), 2));
        assert_eq!(widest_run(&[true, true]), (Some((0, 1)), 1));
        assert_eq!(widest_run(&[false, false]), (None, 0));
    }

    #[test]
    fn an_edge_is_the_root_of_the_margin_on_either_side() {
        // h = ln(F / 3 mN): admissible above 3 mN (a lower edge), and 2 - ln(F / 1 mN)
        // admissible below e^2 mN (an upper edge).
        let lower = edge(|u| u - (3e-3f64).ln(), 10e-3, 1e-3);
        assert!((lower / 3e-3 - 1.0).abs() < EDGE_TOLERANCE, "{lower}");
        let upper = edge(|u| 2.0 - (u - (1e-3f64).ln()), 1e-3, 20e-3);
        assert!(
            (upper / (1e-3 * 2f64.exp()) - 1.0).abs() < EDGE_TOLERANCE,
            "{upper}"
        );
    }

    #[test]
    fn the_level_margin_is_the_order_statistic_the_coverage_allows() {
        // 20 ears with minima 100, 101, ..., 119 dB SPL, target 105: 5 below (risk 0.25).
        // coverage 0.75 allows 5 below: L_(5) = 105 is the margin's ear (margin 0).
        let points: Vec<EarPoint> = (0..20)
            .map(|i| EarPoint {
                long_term_preload_n: 1e-3,
                l_eq_min_db: 100.0 + i as f64,
                l_eq_min_long_term_db: 100.0 + i as f64,
                output_loss_db: i as f64,
            })
            .collect();
        let d = crate::scenario::types::DesignSpec {
            target_db: 105.0,
            coverage: 0.75,
            max_output_loss_db: 10.0,
            ..Default::default()
        };
        let a = Aggregate::of(&points, &d);
        assert_eq!(a.risk, 0.25);
        assert_eq!(a.level_margin_db, 0.0);
        assert!(a.admissible());
        // The median loss of 0..19 dB is 9.5 dB.
        assert_eq!(a.loss_margin_db, 0.5);
        let stricter = crate::scenario::types::DesignSpec { coverage: 0.8, ..d };
        let b = Aggregate::of(&points, &stricter);
        assert_eq!(b.level_margin_db, -1.0);
        assert!(!b.admissible());
    }
}
