//! The CSV outputs, all through one writer ([`CsvWriter`]): a frequency-domain run (one row
//! per frequency, one column per case and quantity, named `<label>:<quantity>` with the unit
//! in the quantity's name), the lift-off points, the sounds' lift-off levels, a population's
//! samples and a design's grid.

use crate::analysis::freq::FreqReport;
use std::io::Write;

/// The one CSV writer of rwsim's outputs: comma-separated records ending in `\n`, a field
/// quoted (its quotes doubled) only where it holds a comma, a quote or a line break (RFC 4180
/// quoting, the csv crate's `QuoteStyle::Necessary`), every number as [`number`] gives it and
/// an absent value as an empty field ([`optional`]).
pub struct CsvWriter<W: Write>(csv::Writer<W>);

impl<W: Write> CsvWriter<W> {
    /// A writer into `w`.
    pub fn new(w: W) -> Self {
        Self(
            csv::WriterBuilder::new()
                .quote_style(csv::QuoteStyle::Necessary)
                .terminator(csv::Terminator::Any(b'\n'))
                .from_writer(w),
        )
    }

    /// One record of `fields`.
    pub fn record<I, T>(&mut self, fields: I) -> std::io::Result<()>
    where
        I: IntoIterator<Item = T>,
        T: AsRef<[u8]>,
    {
        self.0.write_record(fields).map_err(std::io::Error::from)
    }

    /// Writes out what is buffered; a write error is returned, not dropped.
    pub fn finish(mut self) -> std::io::Result<()> {
        self.0.flush()
    }
}

/// A number in a CSV field: `{:e}`, which reads back to the same `f64`.
pub fn number(v: f64) -> String {
    format!("{v:e}")
}

/// An optional number: [`number`], or an empty field.
pub fn optional(v: Option<f64>) -> String {
    v.map_or(String::new(), number)
}

/// Writes the CSV.
pub fn write_freq_csv(r: &FreqReport, w: impl Write) -> std::io::Result<()> {
    let mut header = vec!["freq_hz".to_string()];
    let mut columns: Vec<&Vec<f64>> = Vec::new();
    for c in &r.cases {
        for (name, v) in [
            ("g_act_abs_m_per_n", &c.g_act_abs_m_per_n),
            ("g_f_abs", &c.g_f_abs),
            ("g_io_rev_abs", &c.g_io_rev_abs),
            ("y_s_abs_m", &c.y_s_abs_m),
            ("l_eq_db", &c.l_eq_db),
            (
                "stapes_velocity_per_pressure_m_per_s_per_pa",
                &c.stapes_velocity_per_pressure_m_per_s_per_pa,
            ),
            (
                "stapes_velocity_per_pressure_phase_deg",
                &c.stapes_velocity_per_pressure_phase_deg,
            ),
            ("fe_ad_n", &c.fe_ad_n),
            ("l_eq_max_db", &c.l_eq_max_db),
        ] {
            if let Some(v) = v {
                if v.len() == r.frequencies_hz.len() {
                    header.push(format!("{}:{name}", c.label));
                    columns.push(v);
                }
            }
        }
    }
    let mut w = CsvWriter::new(w);
    w.record(&header)?;
    for (i, &f) in r.frequencies_hz.iter().enumerate() {
        w.record(
            std::iter::once(f)
                .chain(columns.iter().map(|c| c[i]))
                .map(number),
        )?;
    }
    w.finish()
}

/// Writes the points of `rwsim liftoff`, one row each.
pub fn write_liftoff_csv(
    points: &[crate::analysis::liftoff::LiftoffPoint],
    w: impl Write,
) -> std::io::Result<()> {
    let mut w = CsvWriter::new(w);
    w.record([
        "label",
        "preload_n",
        "freq_hz",
        "fe_ad_n",
        "onset_n",
        "ratio",
        "l_eq_max_db",
        "l_eq_onset_db",
        "thd_below_percent",
        "thd_above_percent",
    ])?;
    for p in points {
        w.record([
            p.label.clone(),
            number(p.preload_n),
            number(p.freq_hz),
            number(p.fe_ad_n),
            number(p.onset_n),
            number(p.ratio),
            number(p.l_eq_max_db),
            number(p.l_eq_onset_db),
            optional(p.thd_below_percent),
            optional(p.thd_above_percent),
        ])?;
    }
    w.finish()
}

/// One row per sound (`rwsim liftoff --csv` with an audio scenario): the lift-off level, its
/// bracket, the linear prediction \[dB SPL\], the sine's smallest L_eq,max and where.
pub fn write_sound_liftoff_csv(
    sounds: &[crate::analysis::audio::level::SoundLiftoff],
    w: impl Write,
) -> std::io::Result<()> {
    let mut w = CsvWriter::new(w);
    w.record([
        "label",
        "preload_n",
        "file",
        "level_db_spl",
        "bracket_lo_db_spl",
        "bracket_hi_db_spl",
        "linear_level_db_spl",
        "l_eq_max_min_db",
        "l_eq_max_min_hz",
        "first_lift_off_s",
        "trials",
    ])?;
    for s in sounds {
        w.record([
            s.label.clone(),
            number(s.preload_n),
            s.file.clone(),
            number(s.level_db_spl),
            number(s.bracket_db_spl[0]),
            number(s.bracket_db_spl[1]),
            number(s.linear_level_db_spl),
            number(s.l_eq_max_min_db),
            number(s.l_eq_max_min_hz),
            number(s.first_lift_off_s),
            s.trials.to_string(),
        ])?;
    }
    w.finish()
}

/// The per-sample CSV of a population: index, the drawn values (`keys`), the results
/// (`results`; empty for a failed sample) and the error.
pub fn write_population_csv(
    keys: &[String],
    results: &[String],
    rows: &[crate::population::EarRow],
    w: impl Write,
) -> std::io::Result<()> {
    let mut w = CsvWriter::new(w);
    let head = ["index"]
        .into_iter()
        .chain(keys.iter().map(String::as_str))
        .chain(results.iter().map(String::as_str))
        .chain(["error"]);
    w.record(head)?;
    for s in rows {
        let mut row = vec![s.index.to_string()];
        row.extend(s.values.iter().copied().map(number));
        if s.results.is_empty() {
            row.extend(results.iter().map(|_| String::new()));
        } else {
            row.extend(s.results.iter().copied().map(number));
        }
        row.push(s.error.clone().unwrap_or_default());
        w.record(&row)?;
    }
    w.finish()
}

/// The CSV of a design: one row per suspension and preload; an absent value is an empty
/// field.
pub fn write_design_csv(r: &crate::design::DesignReport, w: impl Write) -> std::io::Result<()> {
    let mut w = CsvWriter::new(w);
    w.record([
        "suspension_stiffness_n_per_m",
        "preload_n",
        "long_term_preload_n",
        "l_eq_max_min_db",
        "l_eq_max_min_long_term_db",
        "output_loss_db",
        "risk",
        "admissible",
    ])?;
    for d in &r.designs {
        for p in &d.points {
            w.record([
                number(d.suspension_stiffness_n_per_m),
                number(p.preload_n),
                optional(p.long_term_preload_n),
                number(p.l_eq_max_min_db),
                optional(p.l_eq_max_min_long_term_db),
                number(p.output_loss_db),
                number(p.risk),
                p.admissible.to_string(),
            ])?;
        }
    }
    w.finish()
}
