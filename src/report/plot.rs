//! SVG plots of a frequency-domain run, in the manner of the paper's figures: magnitudes over
//! logarithmic frequency, one curve per case.

use crate::analysis::freq::{FreqCase, FreqReport};
use plotters::prelude::*;

/// Why a plot could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw {file}: {message}")]
pub struct PlotError {
    /// Output file.
    pub file: String,
    /// Reason.
    pub message: String,
}

type Getter = fn(&FreqCase) -> Option<&Vec<f64>>;

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// Draws the panels that fit the configuration into an SVG file.
pub fn write_freq_svg(r: &FreqReport, path: &std::path::Path) -> Result<(), PlotError> {
    let file = path.display().to_string();
    let err = |e: &dyn std::fmt::Display| PlotError {
        file: file.clone(),
        message: e.to_string(),
    };
    let panels: Vec<(&str, &str, Getter, bool)> = match r.configuration {
        "forward" => vec![
            (
                "Stapes displacement |y_s|",
                "|y_s| [m]",
                |c| c.y_s_abs_m.as_ref(),
                true,
            ),
            (
                "Equivalent level L_eq",
                "L_eq [dB SPL]",
                |c| c.l_eq_db.as_ref(),
                false,
            ),
        ],
        "actuator" => vec![(
            "Actuator transfer |G_act|",
            "|G_act| [m/N]",
            |c| c.g_act_abs_m_per_n.as_ref(),
            true,
        )],
        _ => vec![
            (
                "Housing |G_act| = |y_h/F_e|",
                "|G_act| [m/N]",
                |c| c.g_act_abs_m_per_n.as_ref(),
                true,
            ),
            (
                "Stapes |G_act G_io,rev| = |y_s/F_e|",
                "|y_s/F_e| [m/N]",
                |c| c.y_s_abs_m.as_ref(),
                true,
            ),
            (
                "Lift-off limit L_eq,max",
                "L_eq,max [dB SPL]",
                |c| c.l_eq_max_db.as_ref(),
                false,
            ),
        ],
    };
    let height = 330 * panels.len() as u32;
    let root = SVGBackend::new(path, (900, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let areas = root.split_evenly((panels.len(), 1));
    let f = &r.frequencies_hz;
    let (f0, f1) = (f[0], f[f.len() - 1].max(f[0] * 1.0001));
    for ((title, ylabel, get, log_y), area) in panels.into_iter().zip(areas.iter()) {
        let vals: Vec<f64> = r
            .cases
            .iter()
            .filter_map(get)
            .flatten()
            .copied()
            .filter(|v| v.is_finite())
            .collect();
        if vals.is_empty() {
            continue;
        }
        let lo = vals.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = vals.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let mut chart = ChartBuilder::on(area);
        chart
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(80);
        let y_format = move |v: &f64| {
            if log_y {
                format!("{v:.0e}")
            } else {
                format!("{v:.0}")
            }
        };
        macro_rules! draw {
            ($chart:expr) => {{
                let mut ch = $chart;
                ch.configure_mesh()
                    .x_desc("frequency [Hz]")
                    .y_desc(ylabel)
                    .y_label_formatter(&y_format)
                    .draw()
                    .map_err(|e| err(&e))?;
                for (k, c) in r.cases.iter().enumerate() {
                    if let Some(v) = get(c) {
                        let color = PALETTE[k % PALETTE.len()];
                        ch.draw_series(LineSeries::new(
                            f.iter()
                                .zip(v)
                                .filter(|(_, y)| y.is_finite())
                                .map(|(x, y)| (*x, *y)),
                            color.stroke_width(2),
                        ))
                        .map_err(|e| err(&e))?
                        .label(c.label.clone())
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                        });
                    }
                }
                ch.configure_series_labels()
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .draw()
                    .map_err(|e| err(&e))?;
            }};
        }
        if log_y {
            let (a, b) = (lo.max(hi * 1e-9) / 1.5, hi * 1.5);
            draw!(chart
                .build_cartesian_2d((f0..f1).log_scale(), (a..b).log_scale())
                .map_err(|e| err(&e))?);
        } else {
            let pad = ((hi - lo) * 0.05).max(1.0);
            draw!(chart
                .build_cartesian_2d((f0..f1).log_scale(), (lo - pad)..(hi + pad))
                .map_err(|e| err(&e))?);
        }
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// The lift-off limits L_eq,max over frequency (one curve per case, from `freq`) with the
/// time-domain onsets as markers in the case's colour.
pub fn write_liftoff_svg(
    r: &FreqReport,
    points: &[crate::analysis::liftoff::LiftoffPoint],
    path: &std::path::Path,
) -> Result<(), PlotError> {
    let file = path.display().to_string();
    let err = |e: &dyn std::fmt::Display| PlotError {
        file: file.clone(),
        message: e.to_string(),
    };
    let f = &r.frequencies_hz;
    let (f0, f1) = (f[0], f[f.len() - 1].max(f[0] * 1.0001));
    let vals: Vec<f64> = r
        .cases
        .iter()
        .filter_map(|c| c.l_eq_max_db.as_ref())
        .flatten()
        .copied()
        .chain(points.iter().map(|p| p.l_eq_onset_db))
        .filter(|v| v.is_finite())
        .collect();
    if vals.is_empty() {
        return Err(err(&"nothing to draw (no implanted case)"));
    }
    let lo = vals.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = vals.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let pad = ((hi - lo) * 0.05).max(1.0);
    let root = SVGBackend::new(path, (900, 520)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut ch = ChartBuilder::on(&root)
        .caption(
            "Lift-off limit L_eq,max (lines) and time-domain onsets (markers)",
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(80)
        .build_cartesian_2d((f0..f1).log_scale(), (lo - pad)..(hi + pad))
        .map_err(|e| err(&e))?;
    ch.configure_mesh()
        .x_desc("frequency [Hz]")
        .y_desc("L_eq [dB SPL]")
        .draw()
        .map_err(|e| err(&e))?;
    for (k, c) in r.cases.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        if let Some(v) = &c.l_eq_max_db {
            ch.draw_series(LineSeries::new(
                f.iter()
                    .zip(v)
                    .filter(|(_, y)| y.is_finite())
                    .map(|(x, y)| (*x, *y)),
                color.stroke_width(2),
            ))
            .map_err(|e| err(&e))?
            .label(c.label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        }
        ch.draw_series(
            points
                .iter()
                .filter(|p| p.label == c.label)
                .map(|p| Circle::new((p.freq_hz, p.l_eq_onset_db), 5, color.filled())),
        )
        .map_err(|e| err(&e))?;
    }
    ch.configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// The indentation record's force and the fitted Kelvin steps over time (`fit-kelvin --plot`).
pub fn write_kelvin_fit_svg(
    r: &crate::measure::kelvin_fit::Record,
    fitted: &[(f64, f64)],
    path: &std::path::Path,
) -> Result<(), PlotError> {
    let file = path.display().to_string();
    let err = |e: &dyn std::fmt::Display| PlotError {
        file: file.clone(),
        message: e.to_string(),
    };
    let (t0, t1) = (r.t_s[0], r.t_s[r.t_s.len() - 1]);
    let lo = r.f_n.iter().cloned().fold(f64::INFINITY, f64::min) * 1e3;
    let hi = r.f_n.iter().cloned().fold(f64::NEG_INFINITY, f64::max) * 1e3;
    let pad = ((hi - lo) * 0.05).max(1e-9);
    let root = SVGBackend::new(path, (900, 450)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut ch = ChartBuilder::on(&root)
        .caption(
            "Indentation record and fitted Kelvin steps (Eq. 4-7)",
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(80)
        .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))
        .map_err(|e| err(&e))?;
    ch.configure_mesh()
        .x_desc("time [s]")
        .y_desc("force [mN]")
        .draw()
        .map_err(|e| err(&e))?;
    let (data, model) = (PALETTE[7], PALETTE[3]);
    ch.draw_series(LineSeries::new(
        r.t_s.iter().zip(&r.f_n).map(|(t, f)| (*t, f * 1e3)),
        data.stroke_width(1),
    ))
    .map_err(|e| err(&e))?
    .label("measured")
    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], data.stroke_width(1)));
    ch.draw_series(LineSeries::new(
        fitted.iter().map(|(t, f)| (*t, f * 1e3)),
        model.stroke_width(2),
    ))
    .map_err(|e| err(&e))?
    .label("fitted")
    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], model.stroke_width(2)));
    ch.configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}
