//! Internal consistency of the linearization, each against a second, independent route.

use crate::common;
use common::*;
use rwsim::linear::LinearModel;
use rwsim::statics;

#[test]
fn lift_off_limit_does_not_depend_on_the_actuator() {
    // Eq. 26 rewritten: F_e,ad |G_act G_io,rev| = F_p |y_s / F_dyn|, a property of the ear alone.
    let base = freq_of("preload.toml", &[]);
    let changed = freq_of(
        "preload.toml",
        &[
            "actuator.m_h_kg=40e-6",
            "actuator.m_sm_kg=2e-6",
            "actuator.c_i_n_per_m=900",
            "actuator.d_i_ns_per_m=1e-4",
            "suspension.stiffness_n_per_m=500",
            "suspension.damping_ns_per_m=1e-3",
        ],
    );
    for (a, b) in base.cases.iter().zip(&changed.cases) {
        let (la, lb) = (
            a.l_eq_max_db.as_ref().unwrap(),
            b.l_eq_max_db.as_ref().unwrap(),
        );
        for (x, y) in la.iter().zip(lb) {
            assert!((x - y).abs() < 1e-6, "{}: {x} vs {y}", a.label);
        }
        // ... while the actuator's own transfer did change.
        let (ga, gb) = (
            a.g_act_abs_m_per_n.as_ref().unwrap(),
            b.g_act_abs_m_per_n.as_ref().unwrap(),
        );
        assert!(ga.iter().zip(gb).any(|(x, y)| rel(*x, *y) > 0.1));
    }
}

#[test]
fn contact_force_from_the_housing_equals_contact_force_from_the_ear() {
    // Rigid contact: G_F is computed from the housing's equation of motion. From the ear's side
    // the same force accelerates M_cf and drives the ear's springs and dampers:
    // F_dyn = (-w^2 M_cf + j w d_rw + c_rw,t) Y + ossicle forces on the fluid coordinate.
    let set = load("preload.toml", &[]);
    for case in &set.cases {
        let model = &case.validated.model;
        let eq = statics::equilibrium(model, model.preload_n.unwrap()).unwrap();
        let lin = LinearModel::implanted(model, &eq);
        let ear = &model.ear;
        let ih = ear.chain.i_h;
        for &f in &[150.0, 700.0, 1400.0, 3000.0, 8000.0] {
            let w = 2.0 * std::f64::consts::PI * f;
            let jw = nalgebra::Complex::new(0.0, w);
            let q = lin.system.response(w).unwrap();
            let (ymi, y) = (q[0], q[1]);
            let ys = y / ih;
            let f_is = (ear.chain.c_is_n_per_m + jw * ear.chain.d_is_ns_per_m) * (ymi - ys);
            let f_ar = (eq.c_ar_tangent_n_per_m + jw * ear.d_ar_ns_per_m) * ys;
            let f_rw = (eq.c_rw_tangent_n_per_m + jw * ear.rwm.damping_ns_per_m) * y;
            let from_ear = -w * w * ear.fluid_coordinate_mass_kg() * y - (f_is - f_ar) / ih + f_rw;
            let from_housing = lin.respond(f).unwrap().f_dyn.unwrap();
            assert!(
                (from_ear - from_housing).norm() < 1e-9 * from_housing.norm(),
                "{} at {f} Hz",
                case.label
            );
        }
    }
}

#[test]
fn a_very_stiff_layer_approaches_rigid_contact() {
    let rigid = freq_of("preload.toml", &[]);
    let layer = freq_of(
        "preload.toml",
        &[
            "contact=layer",
            "layer.stiffness_n_per_m=1e9",
            "layer.damping_ns_per_m=0",
        ],
    );
    for (a, b) in rigid.cases.iter().zip(&layer.cases) {
        for (x, y) in a
            .g_act_abs_m_per_n
            .as_ref()
            .unwrap()
            .iter()
            .zip(b.g_act_abs_m_per_n.as_ref().unwrap())
        {
            assert!(rel(*y, *x) < 1e-3, "{}", a.label);
        }
        for (x, y) in a
            .g_f_abs
            .as_ref()
            .unwrap()
            .iter()
            .zip(b.g_f_abs.as_ref().unwrap())
        {
            assert!(rel(*y, *x) < 1e-3, "{}", a.label);
        }
    }
}

#[test]
fn tangent_stiffnesses_match_finite_differences_of_the_nonlinear_forces() {
    let set = load("preload.toml", &[]);
    for case in &set.cases {
        let model = &case.validated.model;
        let ear = &model.ear;
        let eq = statics::equilibrium(model, model.preload_n.unwrap()).unwrap();
        let h = 1e-10;
        // Ligament.
        let fd =
            (ear.ligament.force_n(eq.y_s_m + h) - ear.ligament.force_n(eq.y_s_m - h)) / (2.0 * h);
        assert!(rel(eq.c_ar_tangent_n_per_m, fd) < 1e-6, "{}", case.label);
        // RWM, dynamic: a fast increment loads c1 and the Maxwell branches (q gains int c2).
        let total =
            |y: f64| ear.rwm.load_factor * (ear.rwm.f1_n(y) + ear.rwm.unrelaxed_branch_n(y));
        let fd = (total(eq.y_cf_m + h) - total(eq.y_cf_m - h)) / (2.0 * h);
        assert!(rel(eq.c_rw_tangent_n_per_m, fd) < 1e-6, "{}", case.label);
        // Static contact force: its derivative is the statics' Newton slope.
        let (_, df) = statics::contact_force_at(model, eq.y_cf_m);
        let fd = (statics::contact_force_at(model, eq.y_cf_m + h).0
            - statics::contact_force_at(model, eq.y_cf_m - h).0)
            / (2.0 * h);
        assert!(rel(df, fd) < 1e-6, "{}", case.label);
    }
}

#[test]
fn equilibrium_balances_the_preload_for_every_ligament_law() {
    let laws: [&[&str]; 4] = [
        &[],
        &[
            "annular_ligament.law=power",
            "annular_ligament.exponent=1.5",
        ],
        &[
            "annular_ligament.law=exponential",
            "annular_ligament.y0_m=5e-6",
        ],
        &[
            "annular_ligament.law=tabulated",
            "annular_ligament.table_y_m=[0, 5e-6, 20e-6]",
            "annular_ligament.table_k_n_per_m=[1000, 3000, 30000]",
        ],
    ];
    for sets in laws {
        let set = load("preload.toml", sets);
        for case in &set.cases {
            let model = &case.validated.model;
            let fp = model.preload_n.unwrap();
            let eq = statics::equilibrium(model, fp).unwrap();
            let ear = &model.ear;
            // Balance on the fluid coordinate, written out from the bodies' free-body diagrams.
            let ys = eq.y_cf_m / ear.chain.i_h;
            let f_is = ear.chain.c_is_n_per_m * (eq.y_mi_m - ys);
            assert!(
                (ear.chain.c_tm_n_per_m * eq.y_mi_m + f_is).abs() < 1e-12,
                "malleus-incus balance"
            );
            let lam = ear.rwm.static_force_n(eq.y_cf_m)
                + (ear.ligament.force_n(ys) - f_is) / ear.chain.i_h;
            assert!(
                rel(lam, fp) < 1e-10,
                "{sets:?} {}: {lam} vs {fp}",
                case.label
            );
            assert!((model.suspension.c_su_n_per_m * (eq.infeed_m - eq.y_h_m) - fp).abs() < 1e-12);
        }
    }
}
