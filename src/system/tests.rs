use super::*;
use crate::scenario::{validate, Scenario};

fn model_of(s: &Scenario, fp: f64) -> TimeModel {
    let m = validate(s).unwrap().model;
    let eq = crate::statics::equilibrium(&m, fp).unwrap();
    TimeModel::new(&m, &eq)
}

const CLOSED: Modes = [Mode::Contact, Mode::Separated];

fn layered(clearance_m: Option<f64>) -> Scenario {
    let mut s = Scenario {
        contact: crate::scenario::types::ContactKind::Layer,
        ..Default::default()
    };
    s.niche_wall.clearance_m = clearance_m;
    s
}

#[test]
fn the_equilibrium_is_at_rest_with_the_preload_as_contact_force() {
    for s in [Scenario::default(), layered(None)] {
        for fp in [1e-3, 20e-3] {
            let tm = model_of(&s, fp);
            let x = tm.initial;
            let mut dx = [1.0; N];
            tm.rhs(&CLOSED, 0.0, &x, 0.0, &mut dx);
            for (i, d) in dx.iter().enumerate() {
                assert!(d.abs() < 1e-9, "state {} derivative {d}", NAMES[i]);
            }
            let lam = tm.contact_force_n(RWM, &CLOSED, 0.0, &x, 0.0);
            assert!((lam / fp - 1.0).abs() < 1e-9, "{lam}");
        }
    }
}

#[test]
fn quick_preload_starts_with_the_preload_and_the_unrelaxed_branch() {
    let m = validate(&Scenario::default()).unwrap().model;
    let fp = 1e-3;
    let eq = crate::statics::equilibrium(&m, fp).unwrap();
    let tm = TimeModel::with_setup(&m, &eq, PreloadSetup::Quick).unwrap();
    let x = tm.initial;
    // At rest: only the branch relaxes (q' = -q / tau), every force balances.
    let mut dx = [0.0; N];
    tm.rhs(&CLOSED, 0.0, &x, 0.0, &mut dx);
    for i in [V_MI, V_CF, V_H, V_SM] {
        assert!(dx[i].abs() < 1e-6, "{} {}", NAMES[i], dx[i]);
    }
    let y_cf = eq.y_cf_m + x[CF];
    assert!((dx[Q] + x[Q] / m.ear.rwm.tau_s(y_cf)).abs() < 1e-12);
    assert!((tm.contact_force_n(RWM, &CLOSED, 0.0, &x, 0.0) / fp - 1.0).abs() < 1e-9);
    // Stiffer unrelaxed membrane: less indentation than the relaxed equilibrium.
    assert!(x[CF] < 0.0 && x[Q] > 0.0);
}

#[test]
fn analytic_jacobian_matches_finite_differences_in_every_mode() {
    // The layer and the wall, and the creep extensions: two long-term branches and a rest
    // shift in the middle of its ramp.
    let mut layer = layered(Some(1e-7));
    layer.rwm.long_term_branches = vec![
        crate::scenario::types::LongTermBranchSpec {
            fraction: 0.2,
            tau_s: 60.0,
        },
        crate::scenario::types::LongTermBranchSpec {
            fraction: 0.1,
            tau_s: 900.0,
        },
    ];
    layer.rwm.rest_shift_m = 3e-7;
    layer.rwm.rest_shift_start_s = 0.1;
    layer.rwm.rest_shift_duration_s = 0.5;
    let t = 0.3;
    let x = [
        3e-8, 1e-4, -2e-8, 3e-4, 5e-8, -2e-4, 1e-7, 4e-4, 2e-6, 1e-5, 2e-8, 3e-7, -1e-7,
    ];
    let scale = [
        1e-9, 1e-6, 1e-9, 1e-6, 1e-9, 1e-6, 1e-9, 1e-6, 1e-8, 1e-9, 1e-9, 1e-8, 1e-8,
    ];
    for s in [Scenario::default(), layer] {
        let tm = model_of(&s, 5e-3);
        for modes in [
            [Mode::Contact, Mode::Separated],
            [Mode::Separated, Mode::Separated],
            [Mode::Contact, Mode::Contact],
            [Mode::Separated, Mode::Contact],
        ] {
            let j = tm.jacobian(&modes, t, &x);
            for k in 0..N {
                let mut xp = x;
                let mut xm = x;
                xp[k] += scale[k];
                xm[k] -= scale[k];
                let (mut fp, mut fm) = ([0.0; N], [0.0; N]);
                tm.rhs(&modes, t, &xp, 1e-4, &mut fp);
                tm.rhs(&modes, t, &xm, 1e-4, &mut fm);
                for i in 0..N {
                    let fd = (fp[i] - fm[i]) / (2.0 * scale[k]);
                    // Relative 1e-6, with an absolute floor of 1e-7 for entries near zero.
                    let tol = (1e-6 * (fd.abs() + j[(i, k)].abs())).max(1e-7);
                    assert!(
                        (fd - j[(i, k)]).abs() < tol,
                        "{modes:?} d{}/d{}: fd {fd} vs {}",
                        NAMES[i],
                        NAMES[k],
                        j[(i, k)]
                    );
                }
            }
        }
    }
}

#[test]
fn compliant_gaps_close_where_compression_meets_penetration() {
    let s = layered(Some(2e-7));
    let tm = model_of(&s, 1e-3);
    let mut x = tm.initial;
    // At equilibrium the layer gap is 0, the wall is the clearance away.
    assert!(tm.gap_m(RWM, &x).abs() < 1e-18);
    assert!((tm.gap_m(WALL, &x) - 2e-7).abs() < 1e-18);
    // The housing 3e-7 back: the wall penetrated by 1e-7; closing sets delta_w to it.
    x[H] = -3e-7;
    let d = Driven::new(&tm, &Excitation::None, &[]);
    d.close(WALL, &mut x);
    assert!((x[D_W] - 1e-7).abs() < 1e-20 && tm.gap_m(WALL, &x).abs() < 1e-20);
    let f = tm.contact_force_n(WALL, &[Mode::Separated, Mode::Contact], 0.0, &x, 0.0);
    assert!((f - 1e-7 * s.niche_wall.stiffness_n_per_m).abs() < 1e-15);
}
