//! Preload creep through the time-domain engine, against closed forms and the statics:
//! - a linear Kelvin membrane under a held displacement relaxes as Eq. 6,
//!   F(t) = (c1 + c2 exp(-t / tau)) y_st (issue 3, 8e);
//! - with the infeed held, the preload ends at the fully relaxed balance
//!   c_su (s0 - y_cf) = F_static(y_cf), a stiff suspension losing much of it and a compliant
//!   one almost none (Fig. 12b).

use rwsim::analysis::prepare::{excitation_of, simulate_ear, transient_settings};
use rwsim::math::root::newton_bracketed;
use rwsim::scenario::load_str;
use rwsim::statics::{contact_force_at, equilibrium};
use rwsim::system::{TimeModel, RWM};
use rwsim::transient::Capture;

fn run(text: &str, sets: &[&str]) -> Vec<(TimeModel, Capture<{ rwsim::system::state::N }>)> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let set = load_str("creep-test.toml", text, &sets).unwrap();
    set.cases
        .iter()
        .map(|case| {
            let m = &case.validated.model;
            let eq = equilibrium(m, m.preload_n.unwrap()).unwrap();
            let t = &case.scenario.transient;
            let tm = TimeModel::with_setup(m, &eq, t.preload_setup).unwrap();
            let x = &case.scenario.excitation;
            let mut cap = Capture::default();
            simulate_ear(
                &tm,
                &excitation_of(x, 0.0),
                &transient_settings(t, x),
                &mut cap,
            )
            .unwrap();
            (tm, cap)
        })
        .collect()
}

#[test]
fn a_linear_maxwell_branch_under_a_held_step_relaxes_as_eq_6() {
    // Constant Kelvin parameters (c1 = 21, c2 = 48 N/m, tau = 0.5 s), a linear ligament and a
    // suspension so stiff that the indentation is held: the contact force is the parallel
    // static stiffness K_par = s c1 + (c_ar + k_ser) / i_h^2 plus the relaxing s c2 exp(-t/tau).
    let text = r#"
        configuration = "implanted"
        preload_n = 1e-3
        [rwm]
        c1_n_per_m = [21, 21, 21, 21, 21, 21]
        c2_n_per_m = [48, 48, 48, 48, 48, 48]
        d2_ns_per_m = [24, 24, 24, 24, 24, 24]
        [annular_ligament]
        law = "linear"
        [suspension]
        stiffness_n_per_m = 1e9
        [excitation]
        kind = "none"
        duration_s = 2.0
        [transient]
        preload_setup = "quick"
        sample_rate_hz = 50
    "#;
    let (tm, cap) = run(text, &[]).remove(0);
    let ear = &tm.model.ear;
    let s = ear.rwm.load_factor;
    let kser = ear.series_stiffness_n_per_m();
    let k_par = s * 21.0 + (1000.0 + kser) / (ear.chain.i_h * ear.chain.i_h);
    let k_unrelaxed = k_par + s * 48.0;
    let tau = 24.0 / 48.0;
    assert!(cap.samples.len() > 90);
    for smp in &cap.samples {
        let expected = 1e-3 * (k_par + s * 48.0 * (-smp.t_s / tau).exp()) / k_unrelaxed;
        let got = smp.contacts[RWM].lambda_n;
        assert!(
            (got / expected - 1.0).abs() < 1e-5,
            "t = {} s: contact force {got} vs Eq. 6 {expected}",
            smp.t_s
        );
    }
}

#[test]
fn with_the_infeed_held_the_preload_creeps_to_the_relaxed_balance() {
    let text = std::fs::read_to_string("scenarios/creep.toml").unwrap();
    let runs = run(&text, &[]);
    let mut drops = Vec::new();
    for (tm, cap) in &runs {
        let m = &tm.model;
        let c_su = m.suspension.c_su_n_per_m;
        // Fully relaxed (q = 0) balance with the held infeed s0 (rigid contact: y_h = y_cf).
        let y = newton_bracketed(
            |y| {
                let (f, df) = contact_force_at(m, y);
                (f - c_su * (tm.infeed_m - y), df + c_su)
            },
            0.0,
            tm.eq.y_cf_m,
            1e-16,
        )
        .unwrap();
        let relaxed = c_su * (tm.infeed_m - y);
        let end = cap.samples.last().unwrap();
        let got = end.contacts[RWM].lambda_n;
        // After 10 s the slowest branch (tau <= 0.85 s) keeps exp(-10/0.85) ~ 1e-5 of its force.
        assert!(
            (got / relaxed - 1.0).abs() < 1e-4,
            "c_su = {c_su}: end force {got} vs relaxed balance {relaxed}"
        );
        assert!((cap.samples[0].contacts[RWM].lambda_n / 1e-3 - 1.0).abs() < 1e-9);
        drops.push((c_su, 1.0 - got / 1e-3));
    }
    // Fig. 12b: the stiff suspension loses a large part, the compliant one almost nothing.
    assert_eq!(drops[0].0, 1000.0);
    assert!(drops[0].1 > 0.1, "{drops:?}");
    assert!(drops[1].1 < 0.01, "{drops:?}");
}

#[test]
fn probes_linearized_about_the_held_state_match_the_frequency_domain_at_its_preload() {
    // After a 1 h hold the RWM is fully relaxed: the state is the static equilibrium under the
    // remaining contact force. The probe's linearization about it must then give what the
    // frequency-domain model (statics + Eq. 23-26) gives for that preload.
    use rwsim::analysis::creep;
    use rwsim::analysis::watch::RunOptions;
    use rwsim::linear::{level, LinearModel};
    let text = std::fs::read_to_string("scenarios/creep.toml").unwrap();
    let set = load_str(
        "scenarios/creep.toml",
        &text,
        &["excitation.duration_s=3600".to_string()],
    )
    .unwrap();
    for case in &set.cases {
        let r = creep::run_case(&set, case, None, RunOptions::default()).unwrap();
        let end = r.probes.last().unwrap();
        assert_eq!(end.t_s, 3600.0);
        let m = &case.validated.model;
        let eq = equilibrium(m, end.contact_force_n).unwrap();
        assert!(
            (end.y_cf_m / eq.y_cf_m - 1.0).abs() < 1e-6,
            "{}: y_cf {} vs statics {}",
            case.label,
            end.y_cf_m,
            eq.y_cf_m
        );
        let lin = LinearModel::implanted(m, &eq);
        for (f, fe_ad) in &end.fe_ad_n {
            let f: f64 = f.parse().unwrap();
            let g_f = lin.respond(f).unwrap().f_dyn.unwrap().norm();
            let expected = level::admissible_force_n(end.contact_force_n, g_f);
            assert!(
                (fe_ad / expected - 1.0).abs() < 3e-3,
                "{} at {f} Hz: F_e,ad {fe_ad} vs {expected}",
                case.label
            );
        }
        // The first resonance: 530 Hz at 1 mN (the paper) for the compliant suspension.
        if m.suspension.c_su_n_per_m == 10.0 {
            let f1 = end.f1_hz.unwrap();
            assert!((f1 / 530.0 - 1.0).abs() < 0.02, "f1 = {f1} Hz");
        }
        assert_eq!(r.probes.len(), 13);
        assert!(r.probes.iter().all(|p| p.lift_off.is_none()));
    }
}

/// The quasi-static balance with the infeed held, a membrane law scaled by `kept` and shifted
/// by `shift_m`: c_su (s0 - y) = s kept F1(y - shift) + [F_ar(y/i_h) + k_ser y/i_h] / i_h.
fn held_balance_n(tm: &TimeModel, kept: f64, shift_m: f64) -> f64 {
    let m = &tm.model;
    let ear = &m.ear;
    let (ih, kser, s) = (
        ear.chain.i_h,
        ear.series_stiffness_n_per_m(),
        ear.rwm.load_factor,
    );
    let c_su = m.suspension.c_su_n_per_m;
    let y = newton_bracketed(
        |y| {
            let ys = y / ih;
            let f =
                s * kept * ear.rwm.f1_n(y - shift_m) + (ear.ligament.force_n(ys) + kser * ys) / ih;
            let df = s * kept * ear.rwm.c1_n_per_m(y - shift_m)
                + (ear.ligament.tangent_n_per_m(ys) + kser) / (ih * ih);
            (f - c_su * (tm.infeed_m - y), df + c_su)
        },
        -1e-3,
        tm.eq.y_cf_m + shift_m.abs() + 1e-6,
        1e-16,
    )
    .unwrap();
    c_su * (tm.infeed_m - y)
}

#[test]
fn long_term_branches_creep_on_to_the_balance_with_the_remaining_stiffness() {
    // A branch carrying 30 % of c1 with T = 200 s: after 4000 s (20 T) the membrane's static
    // stiffness is 0.7 c1, and the preload settles where that law meets the held suspension.
    let text = std::fs::read_to_string("scenarios/creep.toml").unwrap();
    let runs = run(
        &text,
        &[
            "excitation.duration_s=4000",
            "rwm.long_term_branches=[{fraction = 0.3, tau_s = 200}]",
        ],
    );
    let mut ends = Vec::new();
    for (tm, cap) in &runs {
        let end = cap.samples.last().unwrap().contacts[RWM].lambda_n;
        let expected = held_balance_n(tm, 0.7, 0.0);
        assert!(
            (end / expected - 1.0).abs() < 1e-4,
            "c_su = {}: {end} vs {expected}",
            tm.model.suspension.c_su_n_per_m
        );
        // Half-way through the first time constant it has not got there yet.
        let mid = cap
            .samples
            .iter()
            .find(|s| s.t_s >= 100.0)
            .unwrap()
            .contacts[RWM]
            .lambda_n;
        assert!(mid > expected * 1.001 || tm.model.suspension.c_su_n_per_m < 100.0);
        ends.push(end);
    }
    // More creep than Table 1's branch alone gives (scenarios/creep.toml: 21 % at 1000 N/m).
    assert!(ends[0] < 0.75e-3, "{ends:?}");
}

#[test]
fn a_compliant_suspension_keeps_the_preload_when_the_membrane_moves_away() {
    // Fig. 12b: the RWM's rest position moves 1 um into the cochlea over 5 s (a pressure
    // change) with the infeed held. The stiff suspension follows with a large loss of preload,
    // the compliant one keeps it; both end at the quasi-static balance with the shifted law.
    let text = std::fs::read_to_string("scenarios/creep.toml").unwrap();
    let runs = run(
        &text,
        &[
            "transient.preload_setup=\"relaxed\"",
            "excitation.duration_s=20",
            "rwm.rest_shift_m=1e-6",
            "rwm.rest_shift_start_s=1",
            "rwm.rest_shift_duration_s=5",
        ],
    );
    let mut losses = Vec::new();
    for (tm, cap) in &runs {
        let end = cap.samples.last().unwrap().contacts[RWM].lambda_n;
        let expected = held_balance_n(tm, 1.0, 1e-6);
        assert!(
            (end / expected - 1.0).abs() < 1e-4,
            "c_su = {}: {end} vs {expected}",
            tm.model.suspension.c_su_n_per_m
        );
        assert!(cap
            .samples
            .iter()
            .all(|s| s.contacts[RWM].mode == rwsim::system::Mode::Contact));
        losses.push(1.0 - end / 1e-3);
    }
    assert!(losses[0] > 0.1, "stiff: {losses:?}");
    assert!(losses[1] < 0.02, "compliant: {losses:?}");
}
