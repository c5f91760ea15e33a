//! The explicit core on the stack (`transient.method = "tsit45"`, `src/transient/rk.rs`)
//! against diffsol's own Tsitouras 5(4) (`"tsit45_diffsol"`), the same pair on diffsol's
//! dynamic-size machinery with its own step control, in rigid contact with lift-offs, with the
//! niche wall (impacts) and through the layer:
//! - converged (rtol 1e-10), every event within 1e-10 s and every sample within 1e-9 of its
//!   field's range of a run at 1e-11, or within twice diffsol's own distance from it where
//!   impacts make that larger (at the default rtol 1e-8 the two differ by 1e-9 to 1.3e-8 of
//!   the ranges, the tolerance's own size);
//! - at the default tolerances, the core's error against a converged run is at most twice
//!   diffsol's, and the events agree within 1e-10 s.

use rwsim::analysis::prepare::{prepare, simulate_ear, transient_settings};
use rwsim::scenario::types::Method;
use rwsim::transient::{Capture, Settings};

type Run = Capture<{ rwsim::system::state::N }>;

fn run(file: &str, sets: &[&str], method: Method, rtol: Option<f64>) -> Run {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let set = if file.is_empty() {
        rwsim::scenario::load_str("<built-in>", "", &sets).unwrap()
    } else {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios")
            .join(file);
        rwsim::scenario::load_file(&path, &sets).unwrap()
    };
    let case = &set.cases[0];
    let p = prepare(case).unwrap();
    let base = transient_settings(&case.scenario.transient, &case.scenario.excitation);
    let settings = Settings {
        method,
        rtol: rtol.unwrap_or(base.rtol),
        atol_m: rtol.map_or(base.atol_m, |r| base.atol_m * r / base.rtol),
        ..base
    };
    let mut cap = Capture::default();
    simulate_ear(&p.tm, &p.excitation, &settings, &mut cap).unwrap();
    cap
}

const CASES: [(&str, &[&str]); 3] = [
    ("", &[]),
    ("hammering.toml", &[]),
    (
        "",
        &[
            "contact=\"layer\"",
            "excitation.amplitude_fraction_of_fe_ad=1.3",
        ],
    ),
];

/// Every event of `a` within `dt` \[s\] of `b`'s, of the same kind and contact.
fn events_agree(a: &Run, b: &Run, dt: f64, what: &str) {
    assert_eq!(a.events.len(), b.events.len(), "{what}: event counts");
    assert!(a.events.len() > 10, "{what}: events to compare");
    for (x, y) in a.events.iter().zip(&b.events) {
        assert_eq!((x.kind, x.contact), (y.kind, y.contact), "{what}");
        assert!(
            (x.t_s - y.t_s).abs() < dt,
            "{what}: {:?} at {} vs {} s",
            x.kind,
            x.t_s,
            y.t_s
        );
    }
}

/// The fixed-time samples (events add their own, at slightly different times).
fn grid(c: &Run) -> Vec<rwsim::transient::Sample<{ rwsim::system::state::N }>> {
    c.samples
        .iter()
        .filter(|s| s.grid_index.is_some())
        .copied()
        .collect()
}

/// Per state, the largest difference of `a`'s samples from `truth`'s over the field's range
/// in `truth` (0 for a state that does not move).
fn sample_errors(a: &Run, truth: &Run) -> Vec<f64> {
    let (sa, st) = (grid(a), grid(truth));
    assert_eq!(sa.len(), st.len());
    (0..rwsim::system::state::N)
        .map(|i| {
            let (lo, hi) = st
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), s| {
                    (l.min(s.x[i]), h.max(s.x[i]))
                });
            let worst = sa
                .iter()
                .zip(&st)
                .map(|(p, q)| (p.x[i] - q.x[i]).abs())
                .fold(0.0, f64::max);
            if hi > lo {
                worst / (hi - lo)
            } else {
                worst
            }
        })
        .collect()
}

#[test]
fn converged_the_core_on_the_stack_agrees_with_diffsols_tsit45() {
    // At rtol 1e-10 both, against diffsol at 1e-11: every sample within 1e-9 of its range, or
    // within twice what diffsol's own 1e-10 run differs from its 1e-11 run where that is more
    // (with the niche wall's impacts, the event location's 1e-12 s put it at 1.4e-9).
    for (file, sets) in CASES {
        let what = format!("{file} {sets:?}");
        let a = run(file, sets, Method::Tsit45, Some(1e-10));
        let b = run(file, sets, Method::DiffsolTsit45, Some(1e-10));
        let truth = run(file, sets, Method::DiffsolTsit45, Some(1e-11));
        events_agree(&a, &b, 1e-10, &what);
        let own = sample_errors(&b, &truth);
        for (i, (e, o)) in sample_errors(&a, &truth).iter().zip(&own).enumerate() {
            let bound = f64::max(1e-9, 2.0 * o);
            assert!(
                *e <= bound,
                "{what}: state {i} differs by {e:e} of its range (bound {bound:e})"
            );
        }
    }
}

#[test]
fn at_the_default_tolerances_the_core_is_as_accurate_as_diffsols_tsit45() {
    for (file, sets) in CASES {
        let what = format!("{file} {sets:?}");
        let truth = run(file, sets, Method::DiffsolTsit45, Some(1e-10));
        let a = run(file, sets, Method::Tsit45, None);
        let b = run(file, sets, Method::DiffsolTsit45, None);
        events_agree(&a, &b, 1e-10, &what);
        let (ea, eb) = (sample_errors(&a, &truth), sample_errors(&b, &truth));
        let (wa, wb) = (
            ea.iter().copied().fold(0.0, f64::max),
            eb.iter().copied().fold(0.0, f64::max),
        );
        assert!(
            wa <= 2.0 * wb,
            "{what}: the core's error {wa:e}, diffsol's {wb:e}"
        );
    }
}
