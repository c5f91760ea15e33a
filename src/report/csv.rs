//! CSV of a frequency-domain run: one row per frequency, one column per case and quantity,
//! named `<label>:<quantity>` with the unit in the quantity's name.

use crate::analysis::freq::FreqReport;
use std::io::Write;

/// A CSV field: quoted (quotes doubled) when it holds a comma, a quote or a newline.
pub fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Writes the CSV.
pub fn write_freq_csv(r: &FreqReport, mut w: impl Write) -> std::io::Result<()> {
    let mut header = vec!["freq_hz".to_string()];
    let mut columns: Vec<&Vec<f64>> = Vec::new();
    for c in &r.cases {
        for (name, v) in [
            ("g_act_abs_m_per_n", &c.g_act_abs_m_per_n),
            ("g_f_abs", &c.g_f_abs),
            ("g_io_rev_abs", &c.g_io_rev_abs),
            ("y_s_abs_m", &c.y_s_abs_m),
            ("l_eq_db", &c.l_eq_db),
            ("fe_ad_n", &c.fe_ad_n),
            ("l_eq_max_db", &c.l_eq_max_db),
        ] {
            if let Some(v) = v {
                if v.len() == r.frequencies_hz.len() {
                    header.push(quote(&format!("{}:{name}", c.label)));
                    columns.push(v);
                }
            }
        }
    }
    writeln!(w, "{}", header.join(","))?;
    for (i, f) in r.frequencies_hz.iter().enumerate() {
        write!(w, "{f:e}")?;
        for c in &columns {
            write!(w, ",{:e}", c[i])?;
        }
        writeln!(w)?;
    }
    Ok(())
}

/// Writes the points of `rwsim liftoff`, one row each.
pub fn write_liftoff_csv(
    points: &[crate::analysis::liftoff::LiftoffPoint],
    mut w: impl Write,
) -> std::io::Result<()> {
    writeln!(
        w,
        "label,preload_n,freq_hz,fe_ad_n,onset_n,ratio,l_eq_max_db,l_eq_onset_db,thd_below_percent,thd_above_percent"
    )?;
    let opt = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:e}"));
    for p in points {
        writeln!(
            w,
            "{},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{},{}",
            quote(&p.label),
            p.preload_n,
            p.freq_hz,
            p.fe_ad_n,
            p.onset_n,
            p.ratio,
            p.l_eq_max_db,
            p.l_eq_onset_db,
            opt(p.thd_below_percent),
            opt(p.thd_above_percent)
        )?;
    }
    Ok(())
}

/// One row per sound (`rwsim liftoff --csv` with an audio scenario): the lift-off level, its
/// bracket, the linear prediction \[dB SPL\], the sine's smallest L_eq,max and where.
pub fn write_sound_liftoff_csv(
    sounds: &[crate::analysis::audio::level::SoundLiftoff],
    mut w: impl Write,
) -> std::io::Result<()> {
    writeln!(w, "label,preload_n,file,level_db_spl,bracket_lo_db_spl,bracket_hi_db_spl,linear_level_db_spl,l_eq_max_min_db,l_eq_max_min_hz,first_lift_off_s,trials")?;
    for s in sounds {
        writeln!(
            w,
            "{},{},{},{},{},{},{},{},{},{},{}",
            quote(&s.label),
            s.preload_n,
            quote(&s.file),
            s.level_db_spl,
            s.bracket_db_spl[0],
            s.bracket_db_spl[1],
            s.linear_level_db_spl,
            s.l_eq_max_min_db,
            s.l_eq_max_min_hz,
            s.first_lift_off_s,
            s.trials
        )?;
    }
    Ok(())
}
