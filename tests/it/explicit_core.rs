//! The explicit core on the stack with both its pairs (`transient.method = "tsit45"` and
//! `"vern65"`, `src/transient/rk/`) against a second method, diffsol's implicit ESDIRK 3(4) converged (rtol 1e-12), in rigid
//! contact with lift-offs, with the niche wall (impacts) and through the layer:
//! - converged (rtol 1e-10), every event within 1e-10 s and every sample within 1e-9 of its
//!   field's range, or within twice ESDIRK's own distance between rtol 1e-11 and 1e-12 where
//!   that is larger;
//! - at the default tolerances, within ten times the relative tolerance of every field's
//!   range, the events within 1e-10 s, and at least as accurate as ESDIRK 3(4) at the same
//!   tolerances.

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

/// The second method's converged run (ESDIRK 3(4) at rtol 1e-12) and its own distance from
/// it at 1e-11, per state.
fn truth(file: &str, sets: &[&str]) -> (Run, Vec<f64>) {
    let truth = run(file, sets, Method::Esdirk34, Some(1e-12));
    let own = sample_errors(&run(file, sets, Method::Esdirk34, Some(1e-11)), &truth);
    (truth, own)
}

#[test]
fn converged_the_core_on_the_stack_agrees_with_esdirk34() {
    // The core at rtol 1e-10 against ESDIRK 3(4) at 1e-12: every event within 1e-10 s, every
    // sample within 1e-9 of its range, or within twice ESDIRK's own distance between 1e-11 and
    // 1e-12 where that is more (the second method's error is then what is measured).
    for (file, sets) in CASES {
        let (truth, own) = truth(file, sets);
        for method in [Method::Tsit45, Method::Vern65] {
            let what = format!("{file} {sets:?} {}", method.as_str());
            let a = run(file, sets, method, Some(1e-10));
            events_agree(&a, &truth, 1e-10, &what);
            for (i, (e, o)) in sample_errors(&a, &truth).iter().zip(&own).enumerate() {
                let bound = f64::max(1e-9, 2.0 * o);
                assert!(
                    *e <= bound,
                    "{what}: state {i} differs by {e:e} of its range (bound {bound:e})"
                );
            }
        }
    }
}

#[test]
fn at_the_default_tolerances_the_core_is_within_ten_times_its_tolerance() {
    // rtol 1e-8: every sample within 10 rtol of its field's range of the converged second
    // method, the events within 1e-10 s, and at least as accurate as ESDIRK 3(4) at the same
    // tolerances.
    for (file, sets) in CASES {
        let (truth, _) = truth(file, sets);
        let b = run(file, sets, Method::Esdirk34, None);
        let rtol = rwsim::scenario::types::TransientSpec::default().rtol;
        let worst = |r: &Run| sample_errors(r, &truth).into_iter().fold(0.0, f64::max);
        let wb = worst(&b);
        for method in [Method::Tsit45, Method::Vern65] {
            let what = format!("{file} {sets:?} {}", method.as_str());
            let a = run(file, sets, method, None);
            events_agree(&a, &truth, 1e-10, &what);
            let wa = worst(&a);
            assert!(
                wa <= 10.0 * rtol,
                "{what}: the core's error {wa:e} over 10 rtol"
            );
            assert!(
                wa <= wb,
                "{what}: the core's error {wa:e}, ESDIRK 3(4)'s {wb:e}"
            );
        }
    }
}
