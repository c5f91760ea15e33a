//! Readable text report of a frequency-domain run.

use crate::analysis::freq::{FreqCase, FreqReport};
use std::fmt::Write;

fn hz_list(v: &[f64]) -> String {
    if v.is_empty() {
        return "none".into();
    }
    v.iter()
        .map(|&f| format!("{} Hz", significant(f)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Four significant digits, without exponent for the frequencies of interest.
fn significant(f: f64) -> String {
    let decimals = if f >= 1000.0 {
        0
    } else {
        (3 - f.abs().log10().floor() as i32).clamp(0, 6) as usize
    };
    format!("{f:.decimals$}")
}

/// Formats the report: one block per case.
pub fn freq_table(r: &FreqReport) -> String {
    let mut s = String::new();
    let f = &r.frequencies_hz;
    let _ = writeln!(
        s,
        "rwsim freq: {} configuration, {} frequencies from {:.4} Hz to {:.4} Hz",
        r.configuration,
        f.len(),
        f.first().copied().unwrap_or(f64::NAN),
        f.last().copied().unwrap_or(f64::NAN)
    );
    for c in &r.cases {
        case_block(&mut s, c);
    }
    s
}

fn case_block(s: &mut String, c: &FreqCase) {
    let _ = writeln!(s, "\ncase \"{}\" ({})", c.label, c.configuration);
    if let Some(p) = c.preload_n {
        let _ = writeln!(s, "  preload F_p            {:.3} mN", p * 1e3);
    }
    if let Some(e) = &c.equilibrium {
        let um = |x: f64| crate::report::terminal::fixed(x * 1e6, 3);
        let _ = writeln!(
            s,
            "  equilibrium            y_cf = {} um, y_s = {} um, y_mi = {} um, infeed s0 = {} mm",
            um(e.y_cf_m),
            um(e.y_s_m),
            um(e.y_mi_m),
            crate::report::terminal::fixed(e.infeed_m * 1e3, 3)
        );
        let _ = writeln!(s, "  RWM share of preload   {:.1} %", e.rwm_share * 100.0);
        let _ = writeln!(
            s,
            "  tangent stiffnesses    c_rw,t = {:.1} N/m, c_ar,t = {:.1} N/m",
            e.c_rw_tangent_n_per_m, e.c_ar_tangent_n_per_m
        );
    }
    let what = if c.configuration == "forward" {
        "|y_s|"
    } else {
        "|G_act|"
    };
    let _ = writeln!(s, "  resonances of {what:<8} {}", hz_list(&c.resonances_hz));
    let _ = writeln!(s, "  shoulders of {what:<9} {}", hz_list(&c.shoulders_hz));
    let _ = writeln!(
        s,
        "  undamped modes         {}",
        hz_list(&c.undamped_frequencies_hz)
    );
    if let Some(m) = &c.l_eq_max_min_db {
        let _ = writeln!(
            s,
            "  L_eq,max minimum       {:.1} dB SPL at {:.0} Hz (band {:.0}-{:.0} Hz)",
            m.value, m.freq_hz, c.band_hz[0], c.band_hz[1]
        );
    }
}

/// The lift-off levels of an audio scenario's sounds (`rwsim liftoff`) as a table: a row per
/// case, its third octaves at the level found below it, and what the columns mean.
pub fn sound_liftoff_table(sounds: &[crate::analysis::audio::level::SoundLiftoff]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<20} {:>8} {:>14} {:>19} {:>14} {:>26} {:>10} {:>7}",
        "case",
        "F_p/mN",
        "level/dB SPL",
        "bracket/dB SPL",
        "linear/dB SPL",
        "L_eq,max min/dB SPL at Hz",
        "first/ms",
        "trials"
    );
    for s in sounds {
        let _ = writeln!(
            out,
            "{:<20} {:>8.3} {:>14.2} {:>9.2}-{:<9.2} {:>14.2} {:>14.2} at {:>6.0} Hz {:>10.3} {:>7}",
            s.label,
            s.preload_n * 1e3,
            s.level_db_spl,
            s.bracket_db_spl[0],
            s.bracket_db_spl[1],
            s.linear_level_db_spl,
            s.l_eq_max_min_db,
            s.l_eq_max_min_hz,
            s.first_lift_off_s * 1e3,
            s.trials
        );
        let bands: Vec<String> = s
            .bands
            .iter()
            .filter_map(|b| {
                b.level_db_spl
                    .map(|l| format!("{}: {l:.1}/{:.1}", b.centre_hz, b.l_eq_max_db))
            })
            .collect();
        let _ = writeln!(
            out,
            "  {}: third octaves at the lift-off level / L_eq,max [dB SPL]",
            s.file
        );
        let _ = writeln!(out, "  {}", bands.join(", "));
    }
    out.push_str("level: the sound's lift-off level found in the time domain (bracket: the last levels without and with lift-off); linear: where the linearized ear's contact force first reaches 0; L_eq,max min: the sine's lowest lift-off limit in the band, and where; first: the first lift-off at the level; trials: time-domain runs taken.\n");
    out
}

/// The points of `rwsim liftoff` that lie beyond the model's validity, as lines below the
/// table (empty without such points).
pub fn beyond_validity_lines(beyond: &[crate::analysis::liftoff::BeyondValidity]) -> String {
    let mut out = String::new();
    if !beyond.is_empty() {
        out.push_str("beyond the model's validity (no onset where the model holds):\n");
        for b in beyond {
            let _ = writeln!(
                out,
                "  case \"{}\" at {}: {}",
                b.label,
                super::terminal::si(b.freq_hz, "Hz"),
                b.message
            );
        }
    }
    out
}

/// The points of `rwsim liftoff` as a table.
pub fn liftoff_table(points: &[crate::analysis::liftoff::LiftoffPoint]) -> String {
    let mut s = format!(
        "{:<20} {:>8} {:>9} {:>11} {:>11} {:>7} {:>10} {:>10} {:>9} {:>9}\n",
        "case",
        "F_p/mN",
        "f/Hz",
        "F_e,ad/mN",
        "onset/mN",
        "ratio",
        "Leqmax/dB",
        "Leq_on/dB",
        "THD-/%",
        "THD+/%"
    );
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.3}"));
    for p in points {
        s += &format!(
            "{:<20} {:>8.3} {:>9.1} {:>11.5} {:>11.5} {:>7.4} {:>10.2} {:>10.2} {:>9} {:>9}\n",
            p.label,
            p.preload_n * 1e3,
            p.freq_hz,
            p.fe_ad_n * 1e3,
            p.onset_n * 1e3,
            p.ratio,
            p.l_eq_max_db,
            p.l_eq_onset_db,
            opt(p.thd_below_percent),
            opt(p.thd_above_percent)
        );
    }
    s += "F_e,ad: the linear lift-off limit F_p/|G_F|; onset: the smallest amplitude that lifts off in the time domain; ratio: onset/F_e,ad; Leqmax, Leq_on: the equivalent levels [dB SPL] of F_e,ad and of the onset; THD-/THD+: distortion of y_s just below and just above the onset.\n";
    s
}

/// The table of `rwsim creep`.
pub fn creep_table(cases: &[crate::analysis::creep::CreepCase]) -> String {
    let mut s = String::new();
    for c in cases {
        s += &format!(
            "case \"{}\": F_p {:.3} mN, c_su {} N/m, {} s held ({} steps, {}): contact force {:.4} -> {:.4} mN ({:.2} % lost)\n",
            c.label,
            c.preload_n * 1e3,
            c.c_su_n_per_m,
            c.t_end_s,
            c.steps,
            c.method,
            c.contact_force_start_n * 1e3,
            c.contact_force_end_n * 1e3,
            c.drop_percent
        );
        // The scenario's order, not the map's (which sorts "1000" before "500").
        let freqs: Vec<String> = c.frequencies_hz.iter().map(f64::to_string).collect();
        s += &format!(
            "  {:>12} {:>12} {:>12} {:>9}",
            "t/s", "lambda/mN", "y_cf/um", "f1/Hz"
        );
        for f in &freqs {
            s += &format!(
                " {:>14} {:>14}",
                format!("Fe,ad@{f}/mN"),
                format!("Leqmax@{f}/dB")
            );
        }
        s += "  lift-off\n";
        for p in &c.probes {
            s += &format!(
                "  {:>12} {:>12.5} {:>12.5} {:>9}",
                crate::report::terminal::si(p.t_s, "-"),
                p.contact_force_n * 1e3,
                p.y_cf_m * 1e6,
                p.f1_hz.map_or("-".to_string(), |f| format!("{f:.1}"))
            );
            for f in &freqs {
                s += &format!(
                    " {:>14} {:>14}",
                    p.fe_ad_n
                        .get(f)
                        .map_or("-".into(), |v| format!("{:.5}", v * 1e3)),
                    p.l_eq_max_db
                        .get(f)
                        .map_or("-".into(), |v| format!("{v:.2}"))
                );
            }
            s += &format!(
                "  {}\n",
                p.lift_off.map_or("-", |l| if l { "yes" } else { "no" })
            );
        }
    }
    s
}

/// The table of `rwsim check`.
pub fn check_table(rows: &[crate::analysis::check::CheckRow]) -> String {
    let mut s = format!(
        "{:<26} {:<16} {:<62} {:>15} {:>15} {:>9} {}\n",
        "scenario", "case", "check", "expected", "found", "tol", "result"
    );
    for r in rows {
        let with_unit = |v: f64| format!("{:.6e} {}", v, r.unit).trim_end().to_string();
        s += &format!(
            "{:<26} {:<16} {:<62} {:>15} {:>15} {:>9} {}\n",
            r.scenario,
            r.case,
            r.check,
            with_unit(r.expected),
            r.found.map_or("-".to_string(), with_unit),
            r.tolerance,
            match (&r.departure, r.pass) {
                (Some(_), _) => "departure (see below)",
                (None, true) => "pass",
                (None, false) => "FAIL",
            }
        );
    }
    for r in rows {
        if let Some(d) = &r.departure {
            s += &format!("departure: {} {}: {d}\n", r.case, r.check);
        }
    }
    s += "expected: the independent value (the linear model, an analytic solution or a second method); found: the time-domain engine's; tol: the relative or absolute tolerance of the check.\n";
    s
}

/// The text of `rwsim check`'s section against measured ears: per ear a summary line, then per
/// third-octave band the model, the bones' corridor and mean (in mm/s/Pa, as temporal-bone
/// papers plot them; the JSON gives (m/s)/Pa), whether the model is inside, its deviation in
/// dB and its phase against the bones' mean.
pub fn measured_ears_table(m: &crate::analysis::measured_ears::MeasuredEars) -> String {
    let mut s = format!(
        "Against measured ears: |V_s/P_ec| per third-octave band against {} ({}, bones {}), corridor = their range widened by {} on each side\n",
        m.data,
        m.file,
        m.specimens.join(", "),
        m.widening
    );
    for e in &m.ears {
        s += &format!(
            "{} {}: {} of {} bands inside",
            e.scenario,
            e.case,
            e.inside,
            e.bands.len()
        );
        if let Some([a, b]) = e.holds_hz {
            s += &format!("; inside without a gap from {a:.0} to {b:.0} Hz");
        }
        match e.worst_band_hz {
            Some(f) => s += &format!("; worst {:+.1} dB at {f:.0} Hz\n", e.worst_deviation_db),
            None => s += "\n",
        }
        s += &format!(
            "  {:>8} {:>10} {:>10} {:>10} {:>10} {:>8} {:>8} {:>12}\n",
            "band Hz", "model", "low", "high", "bones", "result", "dev dB", "phase-bones"
        );
        for b in &e.bands {
            s += &format!(
                "  {:>8.0} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>8} {:>8.1} {:>8.1} deg\n",
                b.band_hz,
                b.model_m_per_s_per_pa * 1e3,
                b.low_m_per_s_per_pa * 1e3,
                b.high_m_per_s_per_pa * 1e3,
                b.bones_geometric_mean_m_per_s_per_pa * 1e3,
                if b.inside { "inside" } else { "OUTSIDE" },
                b.deviation_db,
                b.phase_minus_bones_deg
            );
        }
    }
    s += "model, low, high, bones: |V_s/P_ec| in mm/s/Pa (low, high: the bones' lowest / 2 and highest x 2; bones: their geometric mean); dev: 0 inside, else dB beyond the nearer edge; phase-bones: the model's phase minus the bones' mean (e^(+i omega t)). A report: nothing here fails the check.\n";
    s
}
