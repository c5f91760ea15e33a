//! Property tests of invariants over random inputs.

use proptest::prelude::*;
use rwsim::model::LigamentLaw;
use rwsim::scenario::{load_str, Scenario};
use rwsim::statics;

fn reference_model() -> rwsim::model::Model {
    rwsim::scenario::validate(&Scenario::default())
        .unwrap()
        .model
}

/// Complementarity at every sample of a time-domain run (rigid or layer contact at the RWM,
/// with or without a niche wall, restitution e, driven at `fraction` F_e,ad with preload `fp`
/// \[N\]): a closed contact has g = 0 from the state and lambda >= 0; an open one has
/// lambda = 0 and g >= 0.
fn complementary_at_every_sample(
    layer: bool,
    wall: Option<f64>,
    e: f64,
    fraction: f64,
    fp: f64,
) -> Result<(), TestCaseError> {
    use rwsim::analysis::prepare::{excitation_of, simulate_ear, transient_settings};
    use rwsim::system::{Mode, TimeModel};
    let mut sets = vec![
        format!("preload_n={fp:e}"),
        format!("transient.restitution={e}"),
        "excitation.ramp_periods=10".to_string(),
        "excitation.periods=15".to_string(),
    ];
    if layer {
        sets.push("contact=\"layer\"".to_string());
    }
    if let Some(c) = wall {
        sets.push(format!("niche_wall.clearance_m={c:e}"));
    }
    let set = load_str("p", "", &sets).unwrap();
    let case = &set.cases[0];
    let m = &case.validated.model;
    let eq = statics::equilibrium(m, fp).unwrap();
    let tm = TimeModel::new(m, &eq);
    let lin = rwsim::linear::LinearModel::implanted(m, &eq)
        .respond(1000.0)
        .unwrap();
    let amplitude = fraction * fp / lin.f_dyn.unwrap().norm();
    let x = &case.scenario.excitation;
    let mut cap = rwsim::transient::Capture::default();
    simulate_ear(
        &tm,
        &excitation_of(x, amplitude),
        &transient_settings(&case.scenario.transient, x),
        &mut cap,
    )
    .unwrap();
    for smp in &cap.samples {
        for (i, c) in smp.contacts().iter().enumerate() {
            let g = tm.gap_m(i, &smp.x);
            match c.mode {
                Mode::Contact => {
                    prop_assert!(
                        c.lambda_n >= -1e-9,
                        "{} lambda {} at {}",
                        c.name,
                        c.lambda_n,
                        smp.t_s
                    );
                    prop_assert!(
                        g.abs() < 1e-12,
                        "{} closed with gap {} at {}",
                        c.name,
                        g,
                        smp.t_s
                    );
                    prop_assert_eq!(c.gap_m, 0.0);
                }
                Mode::Separated => {
                    prop_assert!(g >= -1e-12, "{} open with gap {} at {}", c.name, g, smp.t_s);
                    prop_assert_eq!(c.lambda_n, 0.0);
                }
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// [`complementary_at_every_sample`] over random runs.
    #[test]
    fn every_sample_is_complementary(
        layer in any::<bool>(), wall in prop::option::of(2e-8f64..2e-6), e in 0.0f64..1.0,
        fraction in 0.5f64..3.0, fp in 5e-4f64..5e-3,
    ) {
        complementary_at_every_sample(layer, wall, e, fraction, fp)?;
    }
}

/// Another: a chain of RWM impacts (e = 0.31) whose hops shrink below what the step's samples
/// see; the next impact was missed and the contact left open at g = -0.15 nm.
#[test]
fn the_next_impact_of_a_chain_is_not_missed_when_its_hop_is_too_short_to_sample() {
    complementary_at_every_sample(
        false,
        None,
        0.3099962382043893,
        2.5286163564072903,
        0.0042072096125575316,
    )
    .unwrap();
}

/// Grazes: a lift-off at a touch of lambda (rigid, e = 0, 2.06 F_e,ad) after which the free
/// motion closes the gap at once, and the compliant layer driven at 1.002 F_e,ad, where lambda
/// went on below 0 after a contact made at the lift-off's instant. In both, a segment that made
/// no progress was integrated for a whole step in the wrong mode (g = -0.045 nm, lambda = -0.12
/// uN); it now ends at the step's first clearly negative sample.
#[test]
fn a_graze_is_not_integrated_for_a_whole_step_in_the_wrong_mode() {
    complementary_at_every_sample(false, None, 0.0, 2.0552118835849997, 0.0008464518929850619)
        .unwrap();
    complementary_at_every_sample(true, None, 0.0, 1.0022383919201652, 0.0008693329395877067)
        .unwrap();
}

/// The case a proptest run shrank to: after a chain of RWM impacts (e = 0.87, a niche wall at
/// 280 nm), one bounce opened the gap by about half a nanometre and closed it again within a
/// single step, the first of its segment, where the gap's root function was not yet armed; the
/// re-contact was missed and the next sample had the contact open at g = -0.79 nm.
#[test]
fn a_hop_shorter_than_a_step_after_an_impact_is_not_missed() {
    complementary_at_every_sample(
        false,
        Some(2.795058411297368e-7),
        0.8717108925635796,
        1.3249510420846267,
        0.004906528790846299,
    )
    .unwrap();
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// The equilibrium balances the preload, and more preload pushes the membrane further with a
    /// smaller RWM share (the ligament stiffens faster than the membrane).
    #[test]
    fn equilibrium_balances_and_is_monotone(fp in 1e-5f64..0.2, factor in 1.01f64..3.0) {
        let m = reference_model();
        let a = statics::equilibrium(&m, fp).unwrap();
        let b = statics::equilibrium(&m, fp * factor).unwrap();
        let (f, _) = statics::contact_force_at(&m, a.y_cf_m);
        prop_assert!((f / fp - 1.0).abs() < 1e-9);
        prop_assert!(b.y_cf_m > a.y_cf_m);
        prop_assert!(b.c_ar_tangent_n_per_m > a.c_ar_tangent_n_per_m);
        prop_assert!(b.rwm_share < a.rwm_share);
        prop_assert!(a.rwm_share > 0.0 && a.rwm_share < 1.0);
    }

    /// Every ligament law: odd force, even positive tangent equal to the force's slope.
    #[test]
    fn ligament_tangent_is_the_slope_of_its_force(
        c in 10.0f64..1e5, y0 in 1e-7f64..1e-4, n in 0.5f64..4.0, y in -50e-6f64..50e-6, kind in 0usize..4
    ) {
        let law = match kind {
            0 => LigamentLaw::quadratic(c, y0),
            1 => LigamentLaw::Power { c_n_per_m: c, y0_m: y0, exponent: n },
            2 => LigamentLaw::Exponential { c_n_per_m: c, y0_m: y0.max(2e-6) },
            _ => LigamentLaw::Tabulated { y_m: vec![0.0, y0, 2.0 * y0 + 1e-6], k_n_per_m: vec![c, 2.0 * c, 5.0 * c] },
        };
        prop_assert_eq!(law.force_n(-y), -law.force_n(y));
        let k = law.tangent_n_per_m(y);
        prop_assert!(k > 0.0 && k == law.tangent_n_per_m(-y));
        // Steps well below the law's length scale: the central difference's error (h/y0)^2/6
        // stays below 1e-7.
        let scale = if kind == 2 { y0.max(2e-6) } else { y0 };
        let h = (1e-9 * (1.0 + y.abs() / 1e-6)).min(1e-3 * scale);
        let fd = (law.force_n(y + h) - law.force_n(y - h)) / (2.0 * h);
        // Tabulated kinks make the central difference straddle two slopes near a knot. The
        // tangents of the power law, c (1 + (|y|/y0)^n), and of the exponential law,
        // c exp(|y|/y0), are not smooth at 0: a central difference over [-h, h] there is off by
        // up to (h/y0)^n / (n + 1) and h / (2 y0).
        let near_zero = y.abs() < 10.0 * h;
        let cusp = match kind {
            1 if near_zero => (2.0 * h / y0).powf(n),
            2 if near_zero => 2.0 * h / y0.max(2e-6),
            _ => 0.0,
        };
        let tol = if kind == 3 { 5e-2 } else { 1e-4 + cusp };
        prop_assert!((fd / k - 1.0).abs() < tol, "fd {} vs k {}", fd, k);
    }

    /// Loading a scenario twice gives the same model (determinism), whatever the override.
    #[test]
    fn loading_is_deterministic(fp in 1e-4f64..0.05, csu in 0.1f64..1e5) {
        let sets = vec![format!("preload_n={fp:e}"), format!("suspension.stiffness_n_per_m={csu:e}")];
        let a = load_str("p", "", &sets).unwrap();
        let b = load_str("p", "", &sets).unwrap();
        prop_assert_eq!(&a.cases[0].validated, &b.cases[0].validated);
        prop_assert_eq!(a.cases[0].validated.model.preload_n, Some(fp));
    }
}
