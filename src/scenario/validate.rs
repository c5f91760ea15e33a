//! From a deserialized [`Scenario`] to a validated [`Model`]. The range of every number is
//! the key registry's ([`super::keys`]); here are the rules that tie several keys together
//! (a list's length to another's, one of two keys, a value required by another), then the
//! model is built.

use super::rule::Checker;
pub use super::rule::RuleViolation;
use super::types::{AudioDrive, ContactKind, ExcitationKind, LigamentKind, Scenario, Spacing};
use crate::model::rwm_creep::{LongTermBranch, RestShift, MAX_LONG_TERM};
use crate::model::{
    suspension, Configuration, Contact, Ear, LigamentLaw, Model, NicheWall, RwmCreep, RwmLaw,
    Suspension,
};
use crate::reference::table3;

/// A case ready to analyse.
#[derive(Debug, Clone, PartialEq)]
pub struct Validated {
    /// The model.
    pub model: Model,
    /// Frequency grid \[Hz\], strictly increasing.
    pub frequencies_hz: Vec<f64>,
    /// Band for the minimum of L_eq,max \[Hz\].
    pub band_hz: [f64; 2],
    /// The sound of an audio excitation (read when the scenario is loaded).
    pub sound: Option<std::sync::Arc<crate::audio::Sound>>,
    /// The yardstick y_s,n of the equivalent levels (`analysis.l_eq_reference`).
    pub l_eq_reference: super::types::LEqReference,
}

/// The rules of an audio excitation that need no file: a file named, the amplitude its drive
/// needs, and a fade that fits a given span. (The file itself is read and checked when the
/// scenario is loaded, [`super::load`].)
fn check_audio(c: &mut Checker, s: &Scenario) {
    let x = &s.excitation;
    if x.file.is_none() {
        c.push(
            "excitation.file",
            "(missing)",
            "a WAV file (required for kind = \"audio\")",
        );
    }
    let (needs, given) = match x.drive {
        AudioDrive::Force => (Some("amplitude_n"), x.amplitude_n.is_some()),
        AudioDrive::Voltage => (Some("amplitude_v"), x.amplitude_v.is_some()),
        AudioDrive::Equivalent => (None, true),
    };
    if let (Some(key), false) = (needs, given) {
        c.push(
            &format!("excitation.{key}"),
            "(missing)",
            format!(
                "the peak of the waveform (required for drive = \"{}\")",
                if key == "amplitude_n" {
                    "force"
                } else {
                    "voltage"
                }
            ),
        );
    }
    let other = [
        (
            "amplitude_n",
            x.amplitude_n.is_some() && x.drive != AudioDrive::Force,
        ),
        (
            "amplitude_v",
            x.amplitude_v.is_some() && x.drive != AudioDrive::Voltage,
        ),
        ("amplitude_l_eq_db", x.amplitude_l_eq_db.is_some()),
        (
            "amplitude_fraction_of_fe_ad",
            x.amplitude_fraction_of_fe_ad.is_some(),
        ),
    ];
    for (key, set) in other {
        if set {
            c.push(
                &format!("excitation.{key}"),
                "(set)",
                "absent for kind = \"audio\": drive = \"equivalent\" takes level_db_spl, \"force\" amplitude_n, \"voltage\" amplitude_v",
            );
        }
    }
    if let Some(d) = x.duration_s {
        if 2.0 * x.ramp_s > d {
            c.push(
                "excitation.ramp_s",
                x.ramp_s,
                format!("at most half the span, duration_s / 2 = {} s", d / 2.0),
            );
        }
    }
}

/// Validates `s` and builds its model.
pub fn validate(s: &Scenario) -> Result<Validated, Vec<RuleViolation>> {
    let mut c = Checker(super::keys::check_ranges(s));
    check_rules(&mut c, s);
    if !c.0.is_empty() {
        return Err(c.0);
    }
    let rwm = fit_rwm(s).map_err(|e| {
        vec![RuleViolation::new(
            "rwm.c1_n_per_m",
            "(table)",
            format!("a table whose polynomial fit is usable: {e}"),
        )]
    })?;
    Ok(Validated {
        model: build_model(s, rwm),
        frequencies_hz: grid_hz(s),
        band_hz: s.analysis.band_hz,
        sound: None,
        l_eq_reference: s.analysis.l_eq_reference,
    })
}

/// The rules between keys.
fn check_rules(c: &mut Checker, s: &Scenario) {
    let su = &s.suspension;
    if su.stiffness_n_per_m.is_some() && su.cable_length_m.is_some() {
        c.push(
            "suspension.cable_length_m",
            "(set)",
            "absent when suspension.stiffness_n_per_m is given (give one of the two)",
        );
    }
    let x = &s.excitation;
    let given = [
        x.amplitude_n,
        x.amplitude_v,
        x.amplitude_l_eq_db,
        x.amplitude_fraction_of_fe_ad,
    ];
    if given.iter().filter(|v| v.is_some()).count() > 1 {
        c.push("excitation.amplitude_n", "(several amplitudes)", "given once: one of amplitude_n, amplitude_v, amplitude_l_eq_db, amplitude_fraction_of_fe_ad");
    }
    if !matches!(x.kind, ExcitationKind::Sine | ExcitationKind::Audio) && x.duration_s.is_none() {
        c.push(
            "excitation.duration_s",
            "(missing)",
            "a duration in s (required for kind = \"chirp\", \"step\" and \"none\")",
        );
    }
    if let (ExcitationKind::Sine | ExcitationKind::Chirp, Some(d)) = (x.kind, x.duration_s) {
        // A shorter run would end inside the ramp: the force never reaches its amplitude.
        let ramp_s = x.ramp_periods / x.frequency_hz;
        if d < ramp_s {
            c.push(
                "excitation.duration_s",
                d,
                format!(
                    "at least the ramp, ramp_periods / frequency_hz = {ramp_s:.6e} s (shorten excitation.ramp_periods for a shorter run)"
                ),
            );
        }
    }
    if x.kind == ExcitationKind::Audio {
        check_audio(c, s);
    }
    let branches = &s.rwm.long_term_branches;
    if branches.len() > MAX_LONG_TERM {
        c.push(
            "rwm.long_term_branches",
            format!("{} branches", branches.len()),
            format!("at most {MAX_LONG_TERM}"),
        );
    }
    let total: f64 = branches.iter().map(|b| b.fraction).sum();
    if total >= 1.0 {
        c.push(
            "rwm.long_term_branches",
            format!("fractions summing to {total}"),
            "fractions summing to less than 1 (the membrane keeps some stiffness)",
        );
    }
    if s.creep.burst_fraction_of_initial_fe_ad.is_some() && s.creep.frequencies_hz.is_empty() {
        c.push(
            "creep.frequencies_hz",
            "[]",
            "at least one frequency (Hz) when creep.burst_fraction_of_initial_fe_ad is given: the burst runs at the first",
        );
    }
    check_ligament_table(c, s);
    check_rwm_table(c, s);
    check_grid(c, s);
    super::study_rules::check_population(c, &s.population);
    super::study_rules::check_calibrate(c, &s.calibrate);
    super::study_rules::check_design(c, &s.design);
}

/// The tabulated ligament law: as many stiffnesses as displacements, from 0, increasing.
fn check_ligament_table(c: &mut Checker, s: &Scenario) {
    let l = &s.annular_ligament;
    if l.law != LigamentKind::Tabulated {
        return;
    }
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
    c.increasing("annular_ligament.table_y_m", &l.table_y_m, "m", true);
}

/// Table 1's lists: one value per load step, a polynomial degree the steps can carry.
fn check_rwm_table(c: &mut Checker, s: &Scenario) {
    let r = &s.rwm;
    let n = r.c1_n_per_m.len();
    for (key, v) in [
        ("rwm.c1_n_per_m", &r.c1_n_per_m),
        ("rwm.c2_n_per_m", &r.c2_n_per_m),
        ("rwm.d2_ns_per_m", &r.d2_ns_per_m),
    ] {
        if v.len() != n || v.is_empty() {
            c.push(
                key,
                format!("{} values", v.len()),
                format!("one value per load step, as many as rwm.c1_n_per_m ({n})"),
            );
        }
    }
    if (1..=5).contains(&r.fit_degree) && n < r.fit_degree + 1 {
        c.push(
            "rwm.fit_degree",
            r.fit_degree,
            format!("less than the number of load steps ({n})"),
        );
    }
    if let Some(y) = &r.step_y_m {
        c.increasing("rwm.step_y_m", y, "m", false);
        if y.len() != n {
            c.push(
                "rwm.step_y_m",
                format!("{} values", y.len()),
                format!("one displacement per load step ({n})"),
            );
        }
    }
}

/// The frequency grid: an increasing list, or a stop above the start.
fn check_grid(c: &mut Checker, s: &Scenario) {
    let g = &s.frequencies;
    if let Some(list) = &g.list_hz {
        c.increasing("frequencies.list_hz", list, "Hz", false);
    } else if g.points > 1 && g.stop_hz <= g.start_hz {
        c.push(
            "frequencies.stop_hz",
            g.stop_hz,
            format!("a finite number > frequencies.start_hz ({} Hz)", g.start_hz),
        );
    }
    let [lo, hi] = s.analysis.band_hz;
    if hi <= lo {
        c.push(
            "analysis.band_hz",
            format!("[{lo}, {hi}]"),
            "[low, high] with 0 < low < high (Hz)",
        );
    }
}

/// The model of a scenario whose keys and rules hold.
fn build_model(s: &Scenario, rwm: RwmLaw) -> Model {
    let su = &s.suspension;
    let c_su = match (su.stiffness_n_per_m, su.cable_length_m) {
        (Some(k), _) => k,
        (None, Some(l)) => suspension::stiffness_from_cable_length_n_per_m(l),
        (None, None) => match s.configuration {
            Configuration::Actuator => table3::C_SU_N_PER_M,
            _ => table3::C_SU_IMPLANTED_N_PER_M,
        },
    };
    let contact = match s.contact {
        ContactKind::Rigid => Contact::Rigid,
        ContactKind::Layer => Contact::Layer {
            c_il_n_per_m: s.layer.stiffness_n_per_m,
            d_il_ns_per_m: s.layer.damping_ns_per_m,
        },
    };
    let w = &s.niche_wall;
    let r = &s.rwm;
    Model {
        configuration: s.configuration,
        ear: Ear {
            chain: s.ear.clone(),
            ligament: ligament_law(s),
            d_ar_ns_per_m: s.annular_ligament.damping_ns_per_m,
            c_rw_forward_n_per_m: r.forward_stiffness_n_per_m,
            rwm,
        },
        actuator: s.actuator.clone(),
        suspension: Suspension {
            c_su_n_per_m: c_su,
            d_su_ns_per_m: su.damping_ns_per_m,
        },
        contact,
        niche_wall: w.clearance_m.map(|clearance_m| NicheWall {
            clearance_m,
            c_w_n_per_m: w.stiffness_n_per_m,
            d_w_ns_per_m: w.damping_ns_per_m,
        }),
        rwm_creep: RwmCreep {
            branches: r
                .long_term_branches
                .iter()
                .map(|b| LongTermBranch {
                    fraction: b.fraction,
                    tau_s: b.tau_s,
                })
                .collect(),
            shift: (r.rest_shift_m != 0.0).then_some(RestShift {
                shift_m: r.rest_shift_m,
                start_s: r.rest_shift_start_s,
                duration_s: r.rest_shift_duration_s,
            }),
        },
        preload_n: (s.configuration == Configuration::Implanted).then_some(s.preload_n),
        forward_level_db: s.forward.level_db,
        tm_area_m2: s.forward.tm_area_m2,
    }
}

fn ligament_law(s: &Scenario) -> LigamentLaw {
    let l = &s.annular_ligament;
    match l.law {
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
    }
}

/// The RWM law: Table 1's polynomials over the step displacements (Fig. 4).
fn fit_rwm(s: &Scenario) -> Result<RwmLaw, crate::model::rwm::RwmFitError> {
    let r = &s.rwm;
    let n = r.c1_n_per_m.len();
    let y: Vec<f64> = match &r.step_y_m {
        Some(y) => y.clone(),
        None => (1..=n).map(|k| k as f64 * r.step_displacement_m).collect(),
    };
    RwmLaw::fit(
        &y,
        &r.c1_n_per_m,
        &r.c2_n_per_m,
        &r.d2_ns_per_m,
        r.fit_degree,
        r.load_factor,
        r.damping_ns_per_m,
    )
}

/// The frequency grid \[Hz\]: the list, or `points` values from start to stop.
fn grid_hz(s: &Scenario) -> Vec<f64> {
    let g = &s.frequencies;
    if let Some(list) = &g.list_hz {
        return list.clone();
    }
    if g.points == 1 {
        return vec![g.start_hz];
    }
    let n = g.points;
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
