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

pub(crate) const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// A panel of a `freq` plot.
struct FreqPanel {
    /// Its title.
    title: &'static str,
    /// The y axis' label, with the unit.
    y_label: &'static str,
    /// The curve of a case.
    curve: Getter,
    /// Whether the y axis is logarithmic.
    log_y: bool,
}

/// A panel's spec, in the order of [`FreqPanel`]'s fields.
const fn panel(
    title: &'static str,
    y_label: &'static str,
    curve: Getter,
    log_y: bool,
) -> FreqPanel {
    FreqPanel {
        title,
        y_label,
        curve,
        log_y,
    }
}

/// The panels of a `freq` plot per configuration.
fn freq_panels(configuration: &str) -> Vec<FreqPanel> {
    match configuration {
        "forward" => vec![
            panel(
                "Stapes displacement |y_s|",
                "|y_s| [m]",
                |c| c.y_s_abs_m.as_ref(),
                true,
            ),
            panel(
                "Equivalent level L_eq",
                "L_eq [dB SPL]",
                |c| c.l_eq_db.as_ref(),
                false,
            ),
        ],
        "actuator" => vec![panel(
            "Actuator transfer |G_act|",
            "|G_act| [m/N]",
            |c| c.g_act_abs_m_per_n.as_ref(),
            true,
        )],
        _ => vec![
            panel(
                "Housing |G_act| = |y_h/F_e|",
                "|G_act| [m/N]",
                |c| c.g_act_abs_m_per_n.as_ref(),
                true,
            ),
            panel(
                "Stapes |G_act G_io,rev| = |y_s/F_e|",
                "|y_s/F_e| [m/N]",
                |c| c.y_s_abs_m.as_ref(),
                true,
            ),
            panel(
                "Lift-off limit L_eq,max",
                "L_eq,max [dB SPL]",
                |c| c.l_eq_max_db.as_ref(),
                false,
            ),
        ],
    }
}

/// Whether the cases' curves are one curve (every value within 1e-9 relative of the first
/// case's), so that a plot says so instead of showing one line where several are drawn.
fn curves_coincide(curves: &[&Vec<f64>]) -> bool {
    curves.len() > 1
        && curves[1..].iter().all(|c| {
            c.len() == curves[0].len()
                && c.iter()
                    .zip(curves[0].iter())
                    .all(|(a, b)| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()))
        })
}

/// Draws the panels that fit the configuration into an SVG file; a panel whose curves
/// coincide says so in its title.
pub fn write_freq_svg(r: &FreqReport, path: &std::path::Path) -> Result<(), PlotError> {
    let f = &r.frequencies_hz;
    let specs = freq_panels(r.configuration);
    let titles: Vec<String> = specs
        .iter()
        .map(|FreqPanel { title, curve, .. }| {
            let curves: Vec<&Vec<f64>> = r.cases.iter().filter_map(curve).collect();
            if curves_coincide(&curves) {
                format!("{title} (the {} cases' curves coincide)", curves.len())
            } else {
                title.to_string()
            }
        })
        .collect();
    let panels: Vec<Panel> = specs
        .into_iter()
        .zip(&titles)
        .map(|(spec, title)| Panel {
            title,
            x_label: "frequency [Hz]",
            y_label: spec.y_label,
            log_x: true,
            log_y: spec.log_y,
            lines: r
                .cases
                .iter()
                .filter_map(|c| {
                    (spec.curve)(c).map(|v| {
                        let pts = f.iter().zip(v).map(|(x, y)| (*x, *y)).collect();
                        (c.label.clone(), pts)
                    })
                })
                .collect(),
            markers: vec![],
        })
        .collect();
    write_panels_svg(path, &panels)
}

/// The lift-off limits L_eq,max over frequency (one curve per case, from `freq`) with the
/// time-domain onsets as markers in the case's colour, and the points whose onset lies beyond
/// the model's validity as markers of their own, on the case's L_eq,max (they have no onset).
pub fn write_liftoff_svg(
    r: &FreqReport,
    points: &[crate::analysis::liftoff::LiftoffPoint],
    beyond: &[crate::analysis::liftoff::BeyondValidity],
    path: &std::path::Path,
) -> Result<(), PlotError> {
    let f = &r.frequencies_hz;
    let mut lines = Vec::new();
    let mut markers = Vec::new();
    let mut outside = Vec::new();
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
        outside.extend(
            beyond
                .iter()
                .filter(|b| b.label == c.label)
                .filter_map(|b| nearest_on_grid(f, v, b.freq_hz).map(|y| (b.freq_hz, y))),
        );
    }
    // One set for them all, in the palette's grey (its last colour): the sets before it keep
    // the cases' colours, empty ones hold the slots between.
    if !outside.is_empty() {
        while markers.len() < PALETTE.len() - 1 {
            markers.push((String::new(), Vec::new()));
        }
        markers.push(("beyond validity: no onset".into(), outside));
    }
    level_panel_svg(
        path,
        "Lift-off limit L_eq,max (lines) and time-domain onsets (markers)",
        "L_eq [dB SPL]",
        lines,
        markers,
    )
}

/// The finite value of the curve `v` over `f` at the grid point nearest `x` in log frequency.
fn nearest_on_grid(f: &[f64], v: &[f64], x: f64) -> Option<f64> {
    f.iter()
        .zip(v)
        .filter(|(_, y)| y.is_finite())
        .min_by(|a, b| (a.0 / x).ln().abs().total_cmp(&(b.0 / x).ln().abs()))
        .map(|(_, y)| *y)
}

/// One panel of levels over log frequency, refused when there is nothing to draw.
fn level_panel_svg(
    path: &std::path::Path,
    title: &'static str,
    y_label: &'static str,
    lines: Vec<(String, Vec<(f64, f64)>)>,
    markers: Vec<(String, Vec<(f64, f64)>)>,
) -> Result<(), PlotError> {
    if lines.is_empty() {
        return Err(PlotError {
            file: path.display().to_string(),
            message: "nothing to draw (no implanted case)".into(),
        });
    }
    write_panels_svg(
        path,
        &[Panel {
            title,
            x_label: "frequency [Hz]",
            y_label,
            log_x: true,
            log_y: false,
            lines,
            markers,
        }],
    )
}

/// A sound's third-octave levels at its lift-off level (markers joined by lines) over the
/// sine's L_eq,max (lines), per case (`rwsim liftoff --plot` with an audio scenario).
pub fn write_sound_liftoff_svg(
    r: &FreqReport,
    sounds: &[crate::analysis::audio::level::SoundLiftoff],
    path: &std::path::Path,
) -> Result<(), PlotError> {
    let f = &r.frequencies_hz;
    let mut lines = Vec::new();
    let mut preloads: Vec<f64> = Vec::new();
    for s in sounds {
        let Some(v) = r
            .cases
            .iter()
            .find(|c| c.label == s.label)
            .and_then(|c| c.l_eq_max_db.as_ref())
        else {
            continue;
        };
        // One L_eq,max line per preload (cases that differ in their sound share it).
        if !preloads.contains(&s.preload_n) {
            preloads.push(s.preload_n);
            lines.push((
                format!("L_eq,max, {} mN", s.preload_n * 1e3),
                f.iter()
                    .zip(v)
                    .filter(|(_, y)| y.is_finite())
                    .map(|(x, y)| (*x, *y))
                    .collect(),
            ));
        }
        let who = if sounds.len() > 1 {
            s.label.clone()
        } else {
            "sound".to_string()
        };
        lines.push((
            format!("{who}, {:.1} dB", s.level_db_spl),
            s.bands
                .iter()
                .filter_map(|b| b.level_db_spl.map(|l| (b.centre_hz, l)))
                .collect(),
        ));
    }
    level_panel_svg(
        path,
        "A sound at its lift-off level (third octaves) over the sine's L_eq,max",
        "level [dB SPL]",
        lines,
        Vec::new(),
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
            log_y: false,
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
    /// Logarithmic y axis (values that are not positive are left out).
    pub log_y: bool,
    /// Labelled curves; the k-th takes the k-th colour.
    pub lines: Vec<(String, Vec<(f64, f64)>)>,
    /// Labelled point sets; the k-th takes the k-th colour too (a curve's markers). An empty
    /// set keeps its colour's slot and has no legend entry.
    pub markers: Vec<(String, Vec<(f64, f64)>)>,
}

/// Drawing scale: the SVG is drawn at twice its displayed size and shown through a viewBox,
/// so that curves are placed to half a pixel (plotters rounds coordinates to whole units:
/// at 1x, a slowly varying curve is drawn as steps).
pub(crate) const SCALE: u32 = 2;
/// Displayed width \[px\], the legend column on the right of it, the height of a panel.
pub(crate) const WIDTH: u32 = 1040;
pub(crate) const LEGEND_WIDTH: u32 = 230;
pub(crate) const PANEL_HEIGHT: u32 = 340;
/// Font sizes as plotters takes them (it draws 1/1.24 of that in px): panel titles, axis
/// labels, tick labels and legends; displayed about 17, 14.5 and 13.7 px.
pub(crate) const TITLE_PX: u32 = 21;
pub(crate) const LABEL_PX: u32 = 18;
pub(crate) const TICK_PX: u32 = 17;

pub(crate) fn px(v: u32) -> u32 {
    v * SCALE
}

pub(crate) fn font(size: u32) -> (&'static str, u32) {
    ("sans-serif", px(size))
}

/// A tick label of a logarithmic axis: plain numbers from 0.1 to 1e5, powers beyond.
pub(crate) fn log_tick(v: f64) -> String {
    let a = v.abs();
    if (0.1..1e5).contains(&a) {
        let s = format!("{v:.2}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.0e}")
    }
}

/// A tick label of a logarithmic frequency axis: only at 1, 2 and 5 times a power of ten (a
/// short range gets a tick at every multiple, whose labels would run into each other).
/// The decade is taken with a margin: log10 of 1000 is 2.9999999999999996.
pub(crate) fn log_tick_125(v: f64) -> String {
    let m = v / 10f64.powf((v.abs().log10() + 1e-9).floor());
    if [1.0, 2.0, 5.0].iter().any(|k| (m - k).abs() < 1e-6 * k) {
        log_tick(v)
    } else {
        String::new()
    }
}

/// A tick formatter that labels each value once: plotters' logarithmic axis hands some key
/// points twice (10 on a 1-30 axis), and a label drawn twice over itself reads as bold. The
/// ticks come in order, so a label equal to the one before is left out.
pub(crate) fn once_each(label: impl Fn(f64) -> String) -> impl Fn(&f64) -> String {
    let last = std::cell::RefCell::new(None::<f64>);
    move |v: &f64| {
        let mut last = last.borrow_mut();
        if *last == Some(*v) {
            return String::new();
        }
        *last = Some(*v);
        label(*v)
    }
}

/// A tick label of a linear axis: as few digits as the spacing needs.
fn lin_tick(v: f64, step: f64) -> String {
    let digits = if step > 0.0 && step.is_finite() {
        (-step.log10().floor()).clamp(0.0, 6.0) as usize
    } else {
        2
    };
    let s = format!("{v:.digits$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// Draws the panels, one above the other, into an SVG file: each with its title, axis labels
/// with units, and its legend in a column beside the plot (never over the curves).
pub fn write_panels_svg(path: &std::path::Path, panels: &[Panel]) -> Result<(), PlotError> {
    let file = path.display().to_string();
    let err = |e: &dyn std::fmt::Display| PlotError {
        file: file.clone(),
        message: e.to_string(),
    };
    let height = PANEL_HEIGHT * panels.len().max(1) as u32;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (px(WIDTH), px(height))).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        for (p, area) in panels
            .iter()
            .zip(root.split_evenly((panels.len().max(1), 1)).iter())
        {
            let (plot, legend) = area.split_horizontally(px(WIDTH - LEGEND_WIDTH));
            draw_panel(p, &plot, &legend).map_err(|e| err(&e))?;
        }
        root.present().map_err(|e| err(&e))?;
    }
    shown_at(path, &svg, WIDTH, height)
}

/// Writes the SVG text `svg`, drawn at [`SCALE`] times `width` x `height`, to `path` so that
/// it shows at that size; atomically ([`crate::files::write_atomic`]: a kill leaves the old
/// file or the new one).
pub(crate) fn shown_at(
    path: &std::path::Path,
    svg: &str,
    width: u32,
    height: u32,
) -> Result<(), PlotError> {
    let err = |e: &dyn std::fmt::Display| PlotError {
        file: path.display().to_string(),
        message: e.to_string(),
    };
    let (w, h) = (px(width), px(height));
    let head = format!(r#"<svg width="{w}" height="{h}" viewBox="0 0 {w} {h}""#);
    let shown = format!(r#"<svg width="{width}" height="{height}" viewBox="0 0 {w} {h}""#);
    if !svg.contains(&head) {
        return Err(err(&"the SVG backend wrote an unexpected header"));
    }
    crate::files::write_atomic_bytes(path, svg.replacen(&head, &shown, 1).as_bytes())
        .map_err(|e| err(&e.message))
}

pub(crate) type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

pub(crate) fn draw_panel<'a>(
    p: &'a Panel,
    plot: &Area<'_>,
    legend: &Area<'_>,
) -> Result<(), Box<dyn std::error::Error>> {
    let keep = |&(x, y): &(f64, f64)| {
        x.is_finite() && y.is_finite() && (!p.log_x || x > 0.0) && (!p.log_y || y > 0.0)
    };
    let kept = |sets: &'a [(String, Vec<(f64, f64)>)]| -> Vec<Points<'a>> {
        sets.iter()
            .map(|(l, v)| (l, v.iter().copied().filter(keep).collect()))
            .collect()
    };
    let (lines, markers) = (kept(&p.lines), kept(&p.markers));
    let Some(bounds) = Bounds::of(lines.iter().chain(&markers).flat_map(|(_, v)| v.iter())) else {
        return Ok(());
    };
    draw_chart(p, plot, &lines, &markers, bounds)?;
    draw_legend(legend, &lines, &markers)
}

/// A curve's or marker set's label and its drawable points.
type Points<'a> = (&'a String, Vec<(f64, f64)>);

/// The extent of a panel's points (a zero-width x range widened a little).
#[derive(Debug, Clone, Copy)]
struct Bounds {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

impl Bounds {
    /// None without a point.
    fn of<'a>(points: impl Iterator<Item = &'a (f64, f64)>) -> Option<Self> {
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(x, y) in points {
            (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
        }
        if !x0.is_finite() {
            return None;
        }
        if x1 <= x0 {
            x1 = x0 + x0.abs().max(1.0) * 1e-6;
        }
        Some(Self { x0, x1, y0, y1 })
    }
}

/// The axes, grid and series of a panel.
fn draw_chart(
    p: &Panel,
    plot: &Area<'_>,
    lines: &[Points<'_>],
    markers: &[Points<'_>],
    Bounds { x0, x1, y0, y1 }: Bounds,
) -> Result<(), Box<dyn std::error::Error>> {
    let mut chart = ChartBuilder::on(plot);
    chart
        .caption(p.title, font(TITLE_PX))
        .margin(px(10))
        // Room for the last tick label beyond the axis' end.
        .margin_right(px(34))
        .x_label_area_size(px(48))
        .y_label_area_size(px(86));
    let x_step = (x1 - x0) / 10.0;
    macro_rules! body {
        ($ch:expr, $y_step:expr) => {{
            let mut ch = $ch;
            let y_step: f64 = $y_step;
            ch.configure_mesh()
                .x_desc(p.x_label)
                .y_desc(p.y_label)
                .label_style(font(TICK_PX))
                .axis_desc_style(font(LABEL_PX))
                .x_label_formatter(&once_each(|v| {
                    if p.log_x {
                        log_tick_125(v)
                    } else {
                        lin_tick(v, x_step)
                    }
                }))
                .y_label_formatter(&once_each(|v| {
                    if p.log_y {
                        log_tick(v)
                    } else {
                        lin_tick(v, y_step)
                    }
                }))
                .bold_line_style(BLACK.mix(0.25))
                .light_line_style(BLACK.mix(0.07))
                .draw()?;
            for (k, (_, v)) in lines.iter().enumerate() {
                let c = PALETTE[k % PALETTE.len()];
                ch.draw_series(LineSeries::new(v.iter().copied(), c.stroke_width(px(2))))?;
            }
            for (k, (_, v)) in markers.iter().enumerate() {
                let c = PALETTE[k % PALETTE.len()];
                ch.draw_series(
                    v.iter()
                        .map(|&(x, y)| Circle::new((x, y), px(4), c.filled())),
                )?;
            }
        }};
    }
    let (a, b, y_step) = y_axis(p.log_y, y0, y1);
    match (p.log_x, p.log_y) {
        (true, true) => body!(
            chart.build_cartesian_2d((x0..x1).log_scale(), (a..b).log_scale())?,
            y_step
        ),
        (false, true) => body!(
            chart.build_cartesian_2d(x0..x1, (a..b).log_scale())?,
            y_step
        ),
        (true, false) => body!(
            chart.build_cartesian_2d((x0..x1).log_scale(), a..b)?,
            y_step
        ),
        (false, false) => body!(chart.build_cartesian_2d(x0..x1, a..b)?, y_step),
    }
    Ok(())
}

/// The y axis' range and tick step: a log axis a factor 1.5 beyond the data (at most 12
/// decades below its top), with log ticks (step 0); a linear one padded by 5 % of the span, in
/// ten steps.
fn y_axis(log: bool, y0: f64, y1: f64) -> (f64, f64, f64) {
    if log {
        (y0.max(y1 * 1e-12) / 1.5, y1 * 1.5, 0.0)
    } else {
        let pad = ((y1 - y0) * 0.05).max(1e-12 * y1.abs().max(1.0));
        let (a, b) = (y0 - pad, y1 + pad);
        (a, b, (b - a) / 10.0)
    }
}

/// The legend, in its own column: a swatch and the label per curve and marker set.
fn draw_legend(
    legend: &Area<'_>,
    lines: &[Points<'_>],
    markers: &[Points<'_>],
) -> Result<(), Box<dyn std::error::Error>> {
    let entries = lines
        .iter()
        .map(|(l, _)| (*l, false))
        .enumerate()
        .chain(markers.iter().map(|(l, _)| (*l, true)).enumerate())
        .filter(|(k, (_, marker))| !marker || !markers[*k].1.is_empty())
        .collect::<Vec<_>>();
    // Entries 24 px apart, closer where that many would run past the panel.
    let room = legend.dim_in_pixel().1 as i32 - px(46) as i32;
    let line_h = (px(24) as i32).min(room / entries.len().max(1) as i32);
    let mut y = px(46) as i32;
    for (k, (label, marker)) in entries {
        let c = PALETTE[k % PALETTE.len()];
        let x = px(4) as i32;
        if marker {
            legend.draw(&Circle::new((x + px(12) as i32, y), px(4), c.filled()))?;
        } else {
            legend.draw(&PathElement::new(
                vec![(x, y), (x + px(24) as i32, y)],
                c.stroke_width(px(2)),
            ))?;
        }
        let style = TextStyle::from(font(TICK_PX)).pos(plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Left,
            plotters::style::text_anchor::VPos::Center,
        ));
        legend.draw(&Text::new(label.clone(), (x + px(32) as i32, y), style))?;
        y += line_h;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decades_and_their_halves_and_fifths_are_labelled_once() {
        assert_eq!(log_tick_125(1000.0), "1000");
        assert_eq!(log_tick_125(10.0), "10");
        assert_eq!(log_tick_125(20.0), "20");
        assert_eq!(log_tick_125(0.5), "0.5");
        assert_eq!(log_tick_125(30.0), "");
        let f = once_each(log_tick_125);
        let labels: Vec<String> = [5.0, 10.0, 10.0, 20.0].iter().map(&f).collect();
        assert_eq!(labels, ["5", "10", "", "20"]);
    }
}
