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

/// The panels of a `freq` plot per configuration: (title, y label, curve, log y axis).
fn freq_panels(configuration: &str) -> Vec<(&'static str, &'static str, Getter, bool)> {
    match configuration {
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
    }
}

/// Draws the panels that fit the configuration into an SVG file.
pub fn write_freq_svg(r: &FreqReport, path: &std::path::Path) -> Result<(), PlotError> {
    let file = path.display().to_string();
    let err = |e: &dyn std::fmt::Display| PlotError {
        file: file.clone(),
        message: e.to_string(),
    };
    let panels = freq_panels(r.configuration);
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
    let f = &r.frequencies_hz;
    let mut lines = Vec::new();
    let mut markers = Vec::new();
    for c in r.cases.iter().filter(|c| c.l_eq_max_db.is_some()) {
        let v = c.l_eq_max_db.as_ref().expect("filtered");
        lines.push((
            c.label.clone(),
            f.iter()
                .zip(v)
                .filter(|(_, y)| y.is_finite())
                .map(|(x, y)| (*x, *y))
                .collect(),
        ));
        markers.push((
            format!("{} onset", c.label),
            points
                .iter()
                .filter(|p| p.label == c.label)
                .map(|p| (p.freq_hz, p.l_eq_onset_db))
                .collect(),
        ));
    }
    if lines.is_empty() {
        return Err(PlotError {
            file: path.display().to_string(),
            message: "nothing to draw (no implanted case)".into(),
        });
    }
    write_panels_svg(
        path,
        &[Panel {
            title: "Lift-off limit L_eq,max (lines) and time-domain onsets (markers)",
            x_label: "frequency [Hz]",
            y_label: "L_eq [dB SPL]",
            log_x: true,
            lines,
            markers,
        }],
    )
}

/// The indentation record's force and the fitted Kelvin steps over time (`fit-kelvin --plot`).
pub fn write_kelvin_fit_svg(
    r: &crate::measure::kelvin_fit::Record,
    fitted: &[(f64, f64)],
    path: &std::path::Path,
) -> Result<(), PlotError> {
    let mn = |v: &mut dyn Iterator<Item = (f64, f64)>| v.map(|(t, f)| (t, f * 1e3)).collect();
    write_panels_svg(
        path,
        &[Panel {
            title: "Indentation record and fitted Kelvin steps (Eq. 4-7)",
            x_label: "time [s]",
            y_label: "force [mN]",
            log_x: false,
            lines: vec![
                (
                    "measured".into(),
                    mn(&mut r.t_s.iter().copied().zip(r.f_n.iter().copied())),
                ),
                ("fitted".into(), mn(&mut fitted.iter().copied())),
            ],
            markers: vec![],
        }],
    )
}

/// One panel of lines (and optional markers) over x.
pub struct Panel<'a> {
    /// Title.
    pub title: &'a str,
    /// x-axis label with its unit.
    pub x_label: &'a str,
    /// y-axis label with its unit.
    pub y_label: &'a str,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Labelled curves; the k-th takes the k-th colour.
    pub lines: Vec<(String, Vec<(f64, f64)>)>,
    /// Labelled point sets; the k-th takes the k-th colour too (a curve's markers).
    pub markers: Vec<(String, Vec<(f64, f64)>)>,
}

/// Draws the panels, one above the other, into an SVG file.
pub fn write_panels_svg(path: &std::path::Path, panels: &[Panel]) -> Result<(), PlotError> {
    let file = path.display().to_string();
    let err = |e: &dyn std::fmt::Display| PlotError {
        file: file.clone(),
        message: e.to_string(),
    };
    let root = SVGBackend::new(path, (900, 330 * panels.len() as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    for (p, area) in panels
        .iter()
        .zip(root.split_evenly((panels.len(), 1)).iter())
    {
        let all = p.lines.iter().chain(&p.markers).flat_map(|(_, v)| v.iter());
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(x, y) in all {
            if x.is_finite() && y.is_finite() {
                (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
            }
        }
        if !x0.is_finite() {
            continue;
        }
        let pad = ((y1 - y0) * 0.05).max(1e-12 * y1.abs().max(1.0));
        let mut chart = ChartBuilder::on(area);
        chart
            .caption(p.title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(80);
        macro_rules! body {
            ($ch:expr) => {{
                let mut ch = $ch;
                ch.configure_mesh()
                    .x_desc(p.x_label)
                    .y_desc(p.y_label)
                    .draw()
                    .map_err(|e| err(&e))?;
                for (k, (label, v)) in p.lines.iter().enumerate() {
                    let c = PALETTE[k % PALETTE.len()];
                    ch.draw_series(LineSeries::new(v.iter().copied(), c.stroke_width(2)))
                        .map_err(|e| err(&e))?
                        .label(label.clone())
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                        });
                }
                for (k, (label, v)) in p.markers.iter().enumerate() {
                    let c = PALETTE[k % PALETTE.len()];
                    ch.draw_series(v.iter().map(|&(x, y)| Circle::new((x, y), 4, c.filled())))
                        .map_err(|e| err(&e))?
                        .label(label.clone())
                        .legend(move |(x, y)| Circle::new((x + 10, y), 4, c.filled()));
                }
                ch.configure_series_labels()
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .draw()
                    .map_err(|e| err(&e))?;
            }};
        }
        if p.log_x {
            body!(chart
                .build_cartesian_2d((x0..x1).log_scale(), (y0 - pad)..(y1 + pad))
                .map_err(|e| err(&e))?);
        } else {
            body!(chart
                .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
                .map_err(|e| err(&e))?);
        }
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}
