//! Time-domain engine against independent values: the frequency-domain transfer functions and
//! the lift-off limit F_e,ad = F_p / |G_F| (Eq. 24).

use rwsim::analysis::prepare::{simulate_ear, transient_settings};
use rwsim::excitation::{Excitation, RampedSine};
use rwsim::linear::LinearModel;
use rwsim::scenario::types::{ExcitationSpec, TransientSpec};
use rwsim::scenario::{validate, Scenario};
use rwsim::statics;
use rwsim::system::{state, Mode, TimeModel, RWM};
use rwsim::transient::{Capture, EventKind, Settings};

struct Setup {
    tm: TimeModel,
    lin: LinearModel,
}

fn setup(fp: f64) -> Setup {
    let m = validate(&Scenario::default()).unwrap().model;
    let eq = statics::equilibrium(&m, fp).unwrap();
    Setup {
        tm: TimeModel::new(&m, &eq),
        lin: LinearModel::implanted(&m, &eq),
    }
}

/// The run's default solver settings (`[transient]` defaults) for `periods` periods at f, all
/// counted after t = 0 (no separate ramp), sampled 40 times per period.
fn settings(f: f64, periods: f64) -> Settings {
    let x = ExcitationSpec {
        frequency_hz: f,
        ramp_periods: 0.0,
        periods,
        ..Default::default()
    };
    let t = TransientSpec {
        samples_per_period: 40.0,
        ..Default::default()
    };
    transient_settings(&t, &x)
}

/// Amplitude of the f-component of a sampled signal over whole periods (DFT at f).
fn amplitude(t: &[f64], v: &[f64], f: f64) -> f64 {
    let w = 2.0 * std::f64::consts::PI * f;
    let (mut c, mut s) = (0.0, 0.0);
    for (ti, vi) in t.iter().zip(v) {
        c += vi * (w * ti).cos();
        s += vi * (w * ti).sin();
    }
    2.0 * (c * c + s * s).sqrt() / t.len() as f64
}

#[test]
fn small_signal_amplitudes_equal_the_frequency_response() {
    let s = setup(1e-3);
    for f in [300.0, 1000.0, 3000.0] {
        let r = s.lin.respond(f).unwrap();
        let fe_ad = 1e-3 / r.f_dyn.unwrap().norm();
        let a = 0.01 * fe_ad;
        let exc = Excitation::Sine(RampedSine {
            amplitude_n: a,
            frequency_hz: f,
            ramp_periods: 30.0,
        });
        let total = 90.0;
        let mut cap = Capture::default();
        simulate_ear(&s.tm, &exc, &settings(f, total), &mut cap).unwrap();
        assert!(
            cap.events.iter().all(|e| e.kind == EventKind::Contact),
            "no lift-off at 1 % of F_e,ad"
        );
        // The last 40 whole periods, uniformly sampled (40 per period).
        let keep: Vec<_> = cap
            .samples
            .iter()
            .filter(|x| x.t_s >= (total - 40.0) / f - 1e-12)
            .take(40 * 40)
            .collect();
        assert_eq!(keep.len(), 1600);
        let t: Vec<f64> = keep.iter().map(|x| x.t_s).collect();
        let yh: Vec<f64> = keep.iter().map(|x| x.x[state::H]).collect();
        let ys: Vec<f64> = keep
            .iter()
            .map(|x| x.x[state::CF] / s.tm.model.ear.chain.i_h)
            .collect();
        let (ah, as_) = (amplitude(&t, &yh, f), amplitude(&t, &ys, f));
        let (eh, es) = (r.y_h.unwrap().norm() * a, r.y_s.unwrap().norm() * a);
        assert!(
            (ah / eh - 1.0).abs() < 5e-3,
            "{f} Hz: |y_h| {ah:e} vs |G_act| A {eh:e}"
        );
        assert!(
            (as_ / es - 1.0).abs() < 5e-3,
            "{f} Hz: |y_s| {as_:e} vs {es:e}"
        );
    }
}

#[test]
fn lift_off_onset_at_1_mn_and_1_khz_brackets_the_admissible_force() {
    let s = setup(1e-3);
    let f = 1000.0;
    let fe_ad = 1e-3 / s.lin.respond(f).unwrap().f_dyn.unwrap().norm();
    let run = |k: f64| {
        let exc = Excitation::Sine(RampedSine {
            amplitude_n: k * fe_ad,
            frequency_hz: f,
            ramp_periods: 30.0,
        });
        let mut cap = Capture::default();
        simulate_ear(&s.tm, &exc, &settings(f, 60.0), &mut cap).unwrap();
        cap
    };
    let below = run(0.97);
    assert!(
        !below.events.iter().any(|e| e.kind == EventKind::LiftOff),
        "lift-off at 0.97 F_e,ad"
    );
    let min_lambda = below
        .samples
        .iter()
        .map(|x| x.contacts[RWM].lambda_n)
        .fold(f64::INFINITY, f64::min);
    assert!(
        min_lambda > 0.0 && min_lambda < 0.1e-3,
        "minimum contact force {min_lambda}"
    );
    let above = run(1.03);
    let lift: Vec<f64> = above
        .events
        .iter()
        .filter(|e| e.kind == EventKind::LiftOff)
        .map(|e| e.t_s)
        .collect();
    assert!(!lift.is_empty(), "no lift-off at 1.03 F_e,ad");
    // Events alternate: lift-off, impact, contact (plastic impacts, e = 0), lift-off, ...
    let kinds: Vec<EventKind> = above.events.iter().map(|e| e.kind).collect();
    assert_eq!(kinds[0], EventKind::Contact);
    for w in kinds[1..].windows(2) {
        let ok = matches!(
            (w[0], w[1]),
            (EventKind::LiftOff, EventKind::Impact)
                | (EventKind::Impact, EventKind::Contact)
                | (EventKind::Contact, EventKind::LiftOff)
        );
        assert!(
            ok,
            "event order {:?} -> {:?} in {:?}",
            w[0],
            w[1],
            above
                .events
                .iter()
                .filter(|e| e.t_s > 0.0)
                .take(8)
                .collect::<Vec<_>>()
        );
    }
    // At each located lift-off the contact force has just vanished: the sample taken there,
    // still in contact, is the crossing itself (lambda ~ 0 against a preload of 1 mN).
    for e in above.events.iter().filter(|e| e.kind == EventKind::LiftOff) {
        let at = above
            .samples
            .iter()
            .find(|x| x.t_s == e.t_s)
            .expect("a sample at every event");
        let closed = [Mode::Contact, Mode::Separated];
        let lam =
            s.tm.contact_force_n(RWM, &closed, at.t_s, &at.x, at.input_n);
        assert!(lam.abs() < 1e-9, "lambda at lift-off {lam}");
        // Plastic impacts leave equal velocities.
    }
    for e in above.events.iter().filter(|e| e.kind == EventKind::Impact) {
        let [a, b] = e.velocities_after_m_per_s;
        assert!((a - b).abs() <= 1e-12 * a.abs().max(b.abs()), "{e:?}");
        let [c, d] = e.velocities_before_m_per_s;
        assert!(c - d < 0.0, "an impact needs approaching bodies: {e:?}");
    }
    // Complementarity at every sample: lambda >= 0, g >= 0, g lambda = 0.
    for x in &above.samples {
        let c = &x.contacts[RWM];
        assert!(c.lambda_n >= -1e-9 && c.gap_m >= -1e-15, "{x:?}");
        assert!(c.lambda_n * c.gap_m == 0.0);
    }
}

#[test]
fn event_times_converge_to_better_than_a_nanosecond() {
    // The default run at the default tolerances against a run 100 times tighter: every
    // transition of the first 20 periods after onset agrees to 1e-9 s (issue 3, item 2).
    let set = rwsim::scenario::load_str("liftoff.toml", rwsim::DEFAULT_RUN_SCENARIO, &[]).unwrap();
    let case = &set.cases[0];
    let m = &case.validated.model;
    let eq = statics::equilibrium(m, 1e-3).unwrap();
    let tm = TimeModel::new(m, &eq);
    let x = ExcitationSpec {
        periods: 20.0,
        ..case.scenario.excitation.clone()
    };
    let g_f = LinearModel::implanted(m, &eq)
        .respond(x.frequency_hz)
        .unwrap()
        .f_dyn
        .unwrap()
        .norm();
    let exc = rwsim::analysis::prepare::excitation_of(&x, 1.1 * 1e-3 / g_f);
    let events = |rtol: f64, atol_m: f64| {
        let t = TransientSpec {
            rtol,
            atol_m,
            ..case.scenario.transient.clone()
        };
        let mut cap = Capture::default();
        simulate_ear(&tm, &exc, &transient_settings(&t, &x), &mut cap).unwrap();
        cap.events
    };
    let coarse = events(1e-8, 1e-15);
    let fine = events(1e-10, 1e-17);
    assert!(coarse.len() > 40, "{} events", coarse.len());
    assert_eq!(coarse.len(), fine.len());
    for (a, b) in coarse.iter().zip(&fine) {
        assert_eq!(a.kind, b.kind);
        assert!(
            (a.t_s - b.t_s).abs() < 1e-9,
            "{:?} at {} vs {} s",
            a.kind,
            a.t_s,
            b.t_s
        );
    }
}

/// A run continued from one of its own grid samples (`simulate_from`: that sample's time,
/// state and modes) goes on as the run did: the same grid indices from that sample on, the
/// same later events at the same times to well within the event location's 1 ns, and the
/// states within a hundred times the relative tolerance of the run's scale (the
/// integrator restarts there, so the two differ by its error per step, not by rounding).
#[test]
fn a_run_continued_from_its_own_sample_goes_on_as_the_run_did() {
    let set = rwsim::scenario::load_str("built-in", rwsim::DEFAULT_RUN_SCENARIO, &[]).unwrap();
    let case = &set.cases[0];
    let p = rwsim::analysis::prepare::prepare(case).unwrap();
    let s = transient_settings(&case.scenario.transient, &case.scenario.excitation);
    let mut whole = Capture::<{ state::N }>::default();
    simulate_ear(&p.tm, &p.excitation, &s, &mut whole).unwrap();
    let grid: Vec<_> = whole
        .samples
        .iter()
        .filter(|s| s.grid_index.is_some())
        .collect();
    let lift_offs = |c: &Capture<{ state::N }>, after: f64| -> Vec<f64> {
        c.events
            .iter()
            .filter(|e| e.kind == EventKind::LiftOff && e.t_s > after)
            .map(|e| e.t_s)
            .collect()
    };
    // Two starts: before the first lift-off (in contact) and past the middle of the run.
    let first = lift_offs(&whole, 0.0)[0];
    let before = grid.iter().rposition(|s| s.t_s < 0.9 * first).unwrap();
    for start in [grid[before], grid[grid.len() * 3 / 5]] {
        let modes = [start.contacts[0].mode, start.contacts[1].mode];
        let sys = rwsim::system::Driven::new(&p.tm, &p.excitation, &[]);
        let mut rest = Capture::<{ state::N }>::default();
        rwsim::transient::simulate_from(&sys, start.t_s, start.x, modes, &s, &mut rest).unwrap();
        let rest_grid: Vec<_> = rest
            .samples
            .iter()
            .filter(|s| s.grid_index.is_some())
            .collect();
        assert_eq!(rest_grid[0].grid_index, start.grid_index);
        let k0 = start.grid_index.unwrap();
        let scale = grid
            .iter()
            .map(|s| s.x[state::CF].abs())
            .fold(0.0, f64::max);
        let by_k: std::collections::BTreeMap<u64, _> =
            grid.iter().map(|s| (s.grid_index.unwrap(), *s)).collect();
        assert_eq!(rest_grid.len(), by_k.range(k0..).count());
        for r in &rest_grid {
            let w = by_k[&r.grid_index.unwrap()];
            let d = (w.x[state::CF] - r.x[state::CF]).abs();
            assert!(
                d <= 1e2 * s.rtol * scale,
                "k {} (from {k0}): y_cf differs by {d:e} m",
                w.grid_index.unwrap()
            );
        }
        let (a, b) = (lift_offs(&whole, start.t_s), lift_offs(&rest, start.t_s));
        assert_eq!(a.len(), b.len(), "lift-offs after {} s", start.t_s);
        for (ta, tb) in a.iter().zip(&b) {
            assert!((ta - tb).abs() < 1e-10, "lift-off at {ta} s against {tb} s");
        }
    }
}
