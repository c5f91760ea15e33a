//! From a deserialized [`Scenario`] to a validated [`Model`]: every physical rule, with the
//! key that breaks it and what is allowed.

use super::types::{ContactKind, ExcitationKind, LigamentKind, Scenario, Spacing};
use crate::model::{
    suspension, Actuator, Configuration, Contact, Ear, LigamentLaw, Model, NicheWall, RwmLaw,
    Suspension,
};
use crate::reference::table3;

/// A rule broken by a value: (key, value as text, what is allowed).
pub type RawViolation = (String, String, String);

/// A case ready to analyse.
#[derive(Debug, Clone, PartialEq)]
pub struct Validated {
    /// The model.
    pub model: Model,
    /// Frequency grid \[Hz\], strictly increasing.
    pub frequencies_hz: Vec<f64>,
    /// Band for the minimum of L_eq,max \[Hz\].
    pub band_hz: [f64; 2],
}

#[derive(Default)]
struct Checker(Vec<RawViolation>);

impl Checker {
    fn push(&mut self, key: &str, value: impl std::fmt::Display, allowed: impl Into<String>) {
        self.0
            .push((key.to_string(), value.to_string(), allowed.into()));
    }
    fn positive(&mut self, key: &str, x: f64, unit: &str) {
        if !(x.is_finite() && x > 0.0) {
            self.push(key, x, format!("a finite number > 0 ({unit})"));
        }
    }
    fn non_negative(&mut self, key: &str, x: f64, unit: &str) {
        if !(x.is_finite() && x >= 0.0) {
            self.push(key, x, format!("a finite number >= 0 ({unit})"));
        }
    }
    fn increasing_positive(&mut self, key: &str, xs: &[f64], unit: &str, from_zero: bool) {
        let ok_first = if from_zero {
            xs.first() == Some(&0.0)
        } else {
            xs.first().is_some_and(|&x| x > 0.0)
        };
        let ok = !xs.is_empty()
            && ok_first
            && xs.iter().all(|x| x.is_finite())
            && xs.windows(2).all(|w| w[1] > w[0]);
        if !ok {
            let start = if from_zero {
                "starting at 0"
            } else {
                "all > 0"
            };
            self.push(
                key,
                format!("{xs:?}"),
                format!("a non-empty, strictly increasing list {start} ({unit})"),
            );
        }
    }
}

/// Validates `s` and builds its model.
pub fn validate(s: &Scenario) -> Result<Validated, Vec<RawViolation>> {
    let mut c = Checker::default();

    let e = &s.ear;
    c.positive("ear.m_mi_kg", e.m_mi_kg, "kg");
    c.positive("ear.m_s_kg", e.m_s_kg, "kg");
    c.positive("ear.m_cf_kg", e.m_cf_kg, "kg");
    c.positive("ear.c_tm_n_per_m", e.c_tm_n_per_m, "N/m");
    c.non_negative("ear.d_tm_ns_per_m", e.d_tm_ns_per_m, "N s/m");
    c.positive("ear.c_is_n_per_m", e.c_is_n_per_m, "N/m");
    c.non_negative("ear.d_is_ns_per_m", e.d_is_ns_per_m, "N s/m");
    if !(e.i_h.is_finite() && e.i_h > 1.0) {
        c.push(
            "ear.i_h",
            e.i_h,
            "a finite number > 1 (the oval window is larger than the round window, Eq. 12)",
        );
    }

    let ligament = check_ligament(&mut c, s);
    let rwm = check_rwm(&mut c, s);

    let a = &s.actuator;
    c.positive("actuator.m_h_kg", a.m_h_kg, "kg");
    c.positive("actuator.m_sm_kg", a.m_sm_kg, "kg");
    c.positive("actuator.c_i_n_per_m", a.c_i_n_per_m, "N/m");
    c.non_negative("actuator.d_i_ns_per_m", a.d_i_ns_per_m, "N s/m");
    c.positive("actuator.k_uf_n_per_v", a.k_uf_n_per_v, "N/V");

    let su = &s.suspension;
    c.non_negative("suspension.damping_ns_per_m", su.damping_ns_per_m, "N s/m");
    let c_su = match (su.stiffness_n_per_m, su.cable_length_m) {
        (Some(k), None) => {
            c.positive("suspension.stiffness_n_per_m", k, "N/m");
            k
        }
        (None, Some(l)) => {
            c.positive("suspension.cable_length_m", l, "m");
            suspension::stiffness_from_cable_length_n_per_m(l)
        }
        (Some(k), Some(_)) => {
            c.push(
                "suspension.cable_length_m",
                "(set)",
                "absent when suspension.stiffness_n_per_m is given (give one of the two)",
            );
            k
        }
        (None, None) => match s.configuration {
            Configuration::Actuator => table3::C_SU_N_PER_M,
            _ => table3::C_SU_IMPLANTED_N_PER_M,
        },
    };

    let contact = match s.contact {
        ContactKind::Rigid => Contact::Rigid,
        ContactKind::Layer => {
            c.positive("layer.stiffness_n_per_m", s.layer.stiffness_n_per_m, "N/m");
            c.non_negative("layer.damping_ns_per_m", s.layer.damping_ns_per_m, "N s/m");
            Contact::Layer {
                c_il_n_per_m: s.layer.stiffness_n_per_m,
                d_il_ns_per_m: s.layer.damping_ns_per_m,
            }
        }
    };

    let preload_n = if s.configuration == Configuration::Implanted {
        c.positive(
            "preload_n",
            s.preload_n,
            "N; the implanted configuration needs a preload",
        );
        Some(s.preload_n)
    } else {
        None
    };

    if !s.forward.level_db.is_finite() {
        c.push(
            "forward.level_db",
            s.forward.level_db,
            "a finite number (dB SPL)",
        );
    }
    c.positive("forward.tm_area_m2", s.forward.tm_area_m2, "m^2");

    let x = &s.excitation;
    c.positive("excitation.frequency_hz", x.frequency_hz, "Hz");
    c.non_negative("excitation.ramp_periods", x.ramp_periods, "periods");
    c.positive("excitation.periods", x.periods, "periods");
    let given = [
        x.amplitude_n,
        x.amplitude_v,
        x.amplitude_l_eq_db,
        x.amplitude_fraction_of_fe_ad,
    ];
    if given.iter().filter(|v| v.is_some()).count() > 1 {
        c.push("excitation.amplitude_n", "(several amplitudes)", "given once: one of amplitude_n, amplitude_v, amplitude_l_eq_db, amplitude_fraction_of_fe_ad");
    }
    for (key, v) in [
        ("excitation.amplitude_n", x.amplitude_n),
        ("excitation.amplitude_v", x.amplitude_v),
        (
            "excitation.amplitude_fraction_of_fe_ad",
            x.amplitude_fraction_of_fe_ad,
        ),
    ] {
        if let Some(v) = v {
            c.non_negative(key, v, "amplitude");
        }
    }
    if let Some(l) = x.amplitude_l_eq_db {
        if !l.is_finite() {
            c.push(
                "excitation.amplitude_l_eq_db",
                l,
                "a finite number (dB SPL)",
            );
        }
    }
    let t = &s.transient;
    c.positive("transient.rtol", t.rtol, "-");
    c.positive("transient.atol_m", t.atol_m, "m");
    if !(0.0..=1.0).contains(&t.restitution) {
        c.push("transient.restitution", t.restitution, "a number in [0, 1]");
    }
    c.non_negative(
        "transient.zeno_velocity_m_per_s",
        t.zeno_velocity_m_per_s,
        "m/s",
    );
    c.non_negative("transient.zeno_flight_s", t.zeno_flight_s, "s");
    c.positive(
        "transient.samples_per_period",
        t.samples_per_period,
        "samples per period",
    );

    c.positive(
        "transient.sample_rate_hz",
        t.sample_rate_hz.unwrap_or(1.0),
        "Hz",
    );
    match x.kind {
        ExcitationKind::Sine => {
            if let Some(d) = x.duration_s {
                c.positive("excitation.duration_s", d, "s");
            }
        }
        ExcitationKind::Chirp | ExcitationKind::Step | ExcitationKind::None => match x.duration_s {
            Some(d) => c.positive("excitation.duration_s", d, "s"),
            None => c.push(
                "excitation.duration_s",
                "(missing)",
                "a duration in s (required for kind = \"chirp\", \"step\" and \"none\")",
            ),
        },
    }
    if x.kind == ExcitationKind::Chirp {
        c.positive("excitation.chirp_end_hz", x.chirp_end_hz, "Hz");
    }
    if x.kind == ExcitationKind::Step {
        c.non_negative("excitation.step_time_s", x.step_time_s, "s");
    }
    let r = &s.rwm;
    if r.long_term_branches.len() > crate::model::rwm_creep::MAX_LONG_TERM {
        c.push(
            "rwm.long_term_branches",
            format!("{} branches", r.long_term_branches.len()),
            format!("at most {}", crate::model::rwm_creep::MAX_LONG_TERM),
        );
    }
    for (i, b) in r.long_term_branches.iter().enumerate() {
        if !(b.fraction > 0.0 && b.fraction < 1.0) {
            c.push(
                &format!("rwm.long_term_branches[{i}].fraction"),
                b.fraction,
                "a fraction of c1 in (0, 1)",
            );
        }
        c.positive(&format!("rwm.long_term_branches[{i}].tau_s"), b.tau_s, "s");
    }
    let total: f64 = r.long_term_branches.iter().map(|b| b.fraction).sum();
    if total >= 1.0 {
        c.push(
            "rwm.long_term_branches",
            format!("fractions summing to {total}"),
            "fractions summing to less than 1 (the membrane keeps some stiffness)",
        );
    }
    if !r.rest_shift_m.is_finite() {
        c.push("rwm.rest_shift_m", r.rest_shift_m, "a finite number (m)");
    }
    c.non_negative("rwm.rest_shift_start_s", r.rest_shift_start_s, "s");
    c.positive("rwm.rest_shift_duration_s", r.rest_shift_duration_s, "s");
    let rwm_creep = crate::model::RwmCreep {
        branches: r
            .long_term_branches
            .iter()
            .map(|b| crate::model::rwm_creep::LongTermBranch {
                fraction: b.fraction,
                tau_s: b.tau_s,
            })
            .collect(),
        shift: (r.rest_shift_m != 0.0).then_some(crate::model::rwm_creep::RestShift {
            shift_m: r.rest_shift_m,
            start_s: r.rest_shift_start_s,
            duration_s: r.rest_shift_duration_s,
        }),
    };
    let w = &s.niche_wall;
    let niche_wall = w.clearance_m.map(|clearance_m| {
        c.positive("niche_wall.clearance_m", clearance_m, "m");
        c.positive("niche_wall.stiffness_n_per_m", w.stiffness_n_per_m, "N/m");
        c.non_negative("niche_wall.damping_ns_per_m", w.damping_ns_per_m, "N s/m");
        NicheWall {
            clearance_m,
            c_w_n_per_m: w.stiffness_n_per_m,
            d_w_ns_per_m: w.damping_ns_per_m,
        }
    });

    c.positive(
        "analysis.liftoff_periods",
        s.analysis.liftoff_periods,
        "periods",
    );
    if !(s.analysis.liftoff_tolerance > 0.0 && s.analysis.liftoff_tolerance < 0.5) {
        c.push(
            "analysis.liftoff_tolerance",
            s.analysis.liftoff_tolerance,
            "a relative width in (0, 0.5)",
        );
    }
    let frequencies_hz = check_grid(&mut c, s);
    let [lo, hi] = s.analysis.band_hz;
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
        c.push(
            "analysis.band_hz",
            format!("[{lo}, {hi}]"),
            "[low, high] with 0 < low < high (Hz)",
        );
    }

    if !c.0.is_empty() {
        return Err(c.0);
    }
    let (Some(ligament), Some(rwm)) = (ligament, rwm) else {
        unreachable!("a missing law always records a violation");
    };
    Ok(Validated {
        model: Model {
            configuration: s.configuration,
            ear: Ear {
                m_mi_kg: e.m_mi_kg,
                m_s_kg: e.m_s_kg,
                m_cf_kg: e.m_cf_kg,
                c_tm_n_per_m: e.c_tm_n_per_m,
                d_tm_ns_per_m: e.d_tm_ns_per_m,
                c_is_n_per_m: e.c_is_n_per_m,
                d_is_ns_per_m: e.d_is_ns_per_m,
                ligament,
                d_ar_ns_per_m: s.annular_ligament.damping_ns_per_m,
                i_h: e.i_h,
                c_rw_forward_n_per_m: s.rwm.forward_stiffness_n_per_m,
                rwm,
            },
            actuator: Actuator {
                m_h_kg: a.m_h_kg,
                m_sm_kg: a.m_sm_kg,
                c_i_n_per_m: a.c_i_n_per_m,
                d_i_ns_per_m: a.d_i_ns_per_m,
                k_uf_n_per_v: a.k_uf_n_per_v,
            },
            suspension: Suspension {
                c_su_n_per_m: c_su,
                d_su_ns_per_m: su.damping_ns_per_m,
            },
            contact,
            niche_wall,
            rwm_creep,
            preload_n,
            forward_level_db: s.forward.level_db,
            tm_area_m2: s.forward.tm_area_m2,
        },
        frequencies_hz,
        band_hz: s.analysis.band_hz,
    })
}

fn check_ligament(c: &mut Checker, s: &Scenario) -> Option<LigamentLaw> {
    let l = &s.annular_ligament;
    c.non_negative(
        "annular_ligament.damping_ns_per_m",
        l.damping_ns_per_m,
        "N s/m",
    );
    let before = c.0.len();
    if l.law != LigamentKind::Tabulated {
        c.positive(
            "annular_ligament.stiffness_n_per_m",
            l.stiffness_n_per_m,
            "N/m",
        );
    }
    if matches!(
        l.law,
        LigamentKind::Quadratic | LigamentKind::Power | LigamentKind::Exponential
    ) {
        c.positive("annular_ligament.y0_m", l.y0_m, "m");
    }
    if l.law == LigamentKind::Power {
        c.positive("annular_ligament.exponent", l.exponent, "-");
    }
    if l.law == LigamentKind::Tabulated {
        if l.table_y_m.len() < 2 || l.table_y_m.len() != l.table_k_n_per_m.len() {
            c.push(
                "annular_ligament.table_k_n_per_m",
                format!(
                    "{} values for {} displacements",
                    l.table_k_n_per_m.len(),
                    l.table_y_m.len()
                ),
                "as many stiffnesses as displacements, at least 2",
            );
        }
        c.increasing_positive("annular_ligament.table_y_m", &l.table_y_m, "m", true);
        if l.table_k_n_per_m
            .iter()
            .any(|k| !(k.is_finite() && *k > 0.0))
        {
            c.push(
                "annular_ligament.table_k_n_per_m",
                format!("{:?}", l.table_k_n_per_m),
                "all finite and > 0 (N/m)",
            );
        }
    }
    if c.0.len() > before {
        return None;
    }
    Some(match l.law {
        LigamentKind::Quadratic => LigamentLaw::quadratic(l.stiffness_n_per_m, l.y0_m),
        LigamentKind::Power => LigamentLaw::Power {
            c_n_per_m: l.stiffness_n_per_m,
            y0_m: l.y0_m,
            exponent: l.exponent,
        },
        LigamentKind::Exponential => LigamentLaw::Exponential {
            c_n_per_m: l.stiffness_n_per_m,
            y0_m: l.y0_m,
        },
        LigamentKind::Linear => LigamentLaw::Linear {
            c_n_per_m: l.stiffness_n_per_m,
        },
        LigamentKind::Tabulated => LigamentLaw::Tabulated {
            y_m: l.table_y_m.clone(),
            k_n_per_m: l.table_k_n_per_m.clone(),
        },
    })
}

fn check_rwm(c: &mut Checker, s: &Scenario) -> Option<RwmLaw> {
    let r = &s.rwm;
    let before = c.0.len();
    c.positive("rwm.load_factor", r.load_factor, "-");
    c.non_negative("rwm.damping_ns_per_m", r.damping_ns_per_m, "N s/m");
    c.positive(
        "rwm.forward_stiffness_n_per_m",
        r.forward_stiffness_n_per_m,
        "N/m",
    );
    let n = r.c1_n_per_m.len();
    for (key, v, unit) in [
        ("rwm.c1_n_per_m", &r.c1_n_per_m, "N/m"),
        ("rwm.c2_n_per_m", &r.c2_n_per_m, "N/m"),
        ("rwm.d2_ns_per_m", &r.d2_ns_per_m, "N s/m"),
    ] {
        if v.len() != n || v.is_empty() {
            c.push(
                key,
                format!("{} values", v.len()),
                format!("one value per load step, as many as rwm.c1_n_per_m ({n})"),
            );
        } else if v.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
            c.push(
                key,
                format!("{v:?}"),
                format!("all finite and > 0 ({unit})"),
            );
        }
    }
    if !(1..=5).contains(&r.fit_degree) {
        c.push("rwm.fit_degree", r.fit_degree, "an integer from 1 to 5");
    } else if n < r.fit_degree + 1 {
        c.push(
            "rwm.fit_degree",
            r.fit_degree,
            format!("less than the number of load steps ({n})"),
        );
    }
    let y: Vec<f64> = match &r.step_y_m {
        Some(y) => {
            c.increasing_positive("rwm.step_y_m", y, "m", false);
            if y.len() != n {
                c.push(
                    "rwm.step_y_m",
                    format!("{} values", y.len()),
                    format!("one displacement per load step ({n})"),
                );
            }
            y.clone()
        }
        None => {
            c.positive("rwm.step_displacement_m", r.step_displacement_m, "m");
            (1..=n).map(|k| k as f64 * r.step_displacement_m).collect()
        }
    };
    if c.0.len() > before {
        return None;
    }
    match RwmLaw::fit(
        &y,
        &r.c1_n_per_m,
        &r.c2_n_per_m,
        &r.d2_ns_per_m,
        r.fit_degree,
        r.load_factor,
        r.damping_ns_per_m,
    ) {
        Ok(law) => Some(law),
        Err(e) => {
            c.push(
                "rwm.c1_n_per_m",
                "(table)",
                format!("a table whose polynomial fit is usable: {e}"),
            );
            None
        }
    }
}

fn check_grid(c: &mut Checker, s: &Scenario) -> Vec<f64> {
    let g = &s.frequencies;
    if let Some(list) = &g.list_hz {
        c.increasing_positive("frequencies.list_hz", list, "Hz", false);
        return list.clone();
    }
    if g.points == 0 {
        c.push(
            "frequencies.points",
            0,
            "at least 1 (an empty frequency grid has nothing to analyse)",
        );
        return Vec::new();
    }
    c.positive("frequencies.start_hz", g.start_hz, "Hz");
    if g.points > 1 && !(g.stop_hz.is_finite() && g.stop_hz > g.start_hz) {
        c.push(
            "frequencies.stop_hz",
            g.stop_hz,
            format!("a finite number > frequencies.start_hz ({} Hz)", g.start_hz),
        );
    }
    if g.points > 1_000_000 {
        c.push("frequencies.points", g.points, "at most 1000000");
    }
    if g.points == 1 {
        return vec![g.start_hz];
    }
    let n = g.points.min(1_000_000);
    (0..n)
        .map(|i| {
            let t = i as f64 / (n - 1) as f64;
            match g.spacing {
                Spacing::Log => g.start_hz * (g.stop_hz / g.start_hz).powf(t),
                Spacing::Linear => g.start_hz + t * (g.stop_hz - g.start_hz),
            }
        })
        .collect()
}
