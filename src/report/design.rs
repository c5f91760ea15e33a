//! The design map of `rwsim design --plot`: initial preload (x, logarithmic) against suspension
//! stiffness (y, logarithmic), each cell coloured by the risk at that point (green 0, yellow
//! 0.5, red 1), greyed where the median ear's output loss exceeds its bound, the bound as a
//! black contour (the preload at which the loss reaches it, interpolated in ln F on each
//! design's grid), each window as a blue bar with its recommended preload as a white dot.

use super::plot::{
    font, log_tick, log_tick_125, once_each, px, shown_at, PlotError, LABEL_PX, TICK_PX, TITLE_PX,
};
use crate::design::{Design, DesignReport};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Displayed size \[px\] and the legend column's width.
const WIDTH: u32 = 1040;
const HEIGHT: u32 = 520;
const LEGEND: u32 = 230;
/// The veil over the cells whose output loss exceeds the bound.
const OVER_LOSS: RGBColor = RGBColor(110, 110, 110);

/// Risk 0 -> green, 0.5 -> yellow, 1 -> red (ColorBrewer RdYlGn's ends and middle).
pub fn risk_colour(risk: f64) -> RGBColor {
    let stops = [
        (26.0, 152.0, 80.0),
        (254.0, 224.0, 139.0),
        (215.0, 48.0, 39.0),
    ];
    let r = risk.clamp(0.0, 1.0) * 2.0;
    let k = (r.floor() as usize).min(1);
    let t = r - k as f64;
    let (a, b) = (stops[k], stops[k + 1]);
    let mix = |x: f64, y: f64| (x + t * (y - x)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// A cell's colour under the veil of [`OVER_LOSS`] (60 % of it over the colour).
fn veiled(c: RGBColor) -> RGBColor {
    let mix = |a: u8, b: u8| (0.4 * a as f64 + 0.6 * b as f64).round() as u8;
    RGBColor(
        mix(c.0, OVER_LOSS.0),
        mix(c.1, OVER_LOSS.1),
        mix(c.2, OVER_LOSS.2),
    )
}

/// The geometric cell edges around log-spaced (or any positive, increasing) `centres`.
fn edges(centres: &[f64]) -> Vec<f64> {
    let n = centres.len();
    if n == 1 {
        return vec![centres[0] / 3.0, centres[0] * 3.0];
    }
    let mut e = vec![centres[0] / (centres[1] / centres[0]).sqrt()];
    e.extend(centres.windows(2).map(|w| (w[0] * w[1]).sqrt()));
    e.push(centres[n - 1] * (centres[n - 1] / centres[n - 2]).sqrt());
    e
}

/// The preload \[N\] at which the median output loss of `d` reaches `bound` \[dB\], linear in
/// ln F between the grid points (None if it stays below on the grid).
pub fn loss_crossing_n(d: &Design, bound: f64) -> Option<f64> {
    d.points.windows(2).find_map(|w| {
        let (a, b) = (&w[0], &w[1]);
        (a.output_loss_db <= bound && b.output_loss_db > bound).then(|| {
            let t = (bound - a.output_loss_db) / (b.output_loss_db - a.output_loss_db);
            (a.preload_n.ln() + t * (b.preload_n / a.preload_n).ln()).exp()
        })
    })
}

/// Writes the map of `r` into an SVG file (atomically).
pub fn write_svg(r: &DesignReport, path: &std::path::Path) -> Result<(), PlotError> {
    let err = |e: &dyn std::fmt::Display| PlotError {
        file: path.display().to_string(),
        message: e.to_string(),
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (px(WIDTH), px(HEIGHT))).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (plot, legend) = root.split_horizontally(px(WIDTH - LEGEND));
        draw_map(r, &plot).map_err(|e| err(&e))?;
        draw_legend(r, &legend).map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    shown_at(path, &svg, WIDTH, HEIGHT)
}

type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

fn draw_map(r: &DesignReport, plot: &Area<'_>) -> Result<(), Box<dyn std::error::Error>> {
    let su: Vec<f64> = r
        .designs
        .iter()
        .map(|d| d.suspension_stiffness_n_per_m)
        .collect();
    let su_edges = edges(&su);
    let mn = |v: f64| v * 1e3;
    let all_f: Vec<f64> = r.designs[0].points.iter().map(|p| p.preload_n).collect();
    let f_edges = edges(&all_f);
    let (x0, x1) = (mn(f_edges[0]), mn(f_edges[f_edges.len() - 1]));
    let (y0, y1) = (su_edges[0], su_edges[su_edges.len() - 1]);
    let what = if r.long_term { "long-term " } else { "" };
    let title = format!(
        "Design map: {what}risk L_eq,max < {} dB SPL ({} ears)",
        r.target_db, r.ears
    );
    let mut chart = ChartBuilder::on(plot)
        .caption(title, font(TITLE_PX))
        .margin(px(10))
        .margin_right(px(34))
        .x_label_area_size(px(48))
        .y_label_area_size(px(86))
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("initial preload F_p [mN]")
        .y_desc("suspension stiffness c_su [N/m]")
        .label_style(font(TICK_PX))
        .axis_desc_style(font(LABEL_PX))
        .x_label_formatter(&once_each(log_tick_125))
        // Each row is labelled with its own stiffness below (the log axis ticks only decades).
        .y_label_formatter(&|_: &f64| String::new())
        .disable_mesh()
        .draw()?;
    let base = plot.get_base_pixel();
    for d in &r.designs {
        let y = d.suspension_stiffness_n_per_m;
        let (bx, by) = chart.backend_coord(&(x0, y));
        plot.draw(&Text::new(
            log_tick(y),
            (bx - base.0 - px(8) as i32, by - base.1),
            TextStyle::from(font(TICK_PX)).pos(Pos::new(HPos::Right, VPos::Center)),
        ))?;
    }
    for (j, d) in r.designs.iter().enumerate() {
        draw_row(&mut chart, r, d, [su_edges[j], su_edges[j + 1]])?;
    }
    draw_contour(&mut chart, r, &su_edges, [x0, x1])
}

/// The map's chart: initial preload \[mN\] against the suspension stiffness \[N/m\], both
/// logarithmic.
type MapChart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<LogCoord<f64>, LogCoord<f64>>>;

/// One suspension's row between `rows` \[N/m\]: a cell per preload coloured by its risk (veiled
/// over the output-loss bound), its window as a bar and its recommended preload as a dot.
fn draw_row(
    chart: &mut MapChart<'_, '_>,
    r: &DesignReport,
    d: &Design,
    rows: [f64; 2],
) -> Result<(), Box<dyn std::error::Error>> {
    let mn = |v: f64| v * 1e3;
    let fe = edges(&d.points.iter().map(|p| p.preload_n).collect::<Vec<_>>());
    // Each cell a little wider than its edges, so that no hairline gap shows between them.
    let cell = |k: usize| [(mn(fe[k]), rows[0]), (mn(fe[k + 1]) * 1.01, rows[1])];
    // Over the output-loss bound: greyed.
    chart.draw_series(d.points.iter().enumerate().map(|(k, p)| {
        let c = risk_colour(p.risk);
        let c = if p.output_loss_db > r.max_output_loss_db {
            veiled(c)
        } else {
            c
        };
        Rectangle::new(cell(k), c.filled())
    }))?;
    let y = d.suspension_stiffness_n_per_m;
    if let (Some([lo, hi]), Some(rec)) = (d.window_n, d.recommended_preload_n) {
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(mn(lo), y), (mn(hi), y)],
            RGBColor(31, 80, 180).stroke_width(px(6)),
        )))?;
        chart.draw_series(std::iter::once(Circle::new(
            (mn(rec), y),
            px(6),
            WHITE.filled(),
        )))?;
        chart.draw_series(std::iter::once(Circle::new(
            (mn(rec), y),
            px(6),
            BLACK.stroke_width(px(1)),
        )))?;
    }
    Ok(())
}

/// The output-loss bound's contour across the rows, and white lines between the rows
/// (`su_edges` \[N/m\]) over the preload range `x` \[mN\].
fn draw_contour(
    chart: &mut MapChart<'_, '_>,
    r: &DesignReport,
    su_edges: &[f64],
    [x0, x1]: [f64; 2],
) -> Result<(), Box<dyn std::error::Error>> {
    let contour: Vec<(f64, f64)> = r
        .designs
        .iter()
        .filter_map(|d| {
            loss_crossing_n(d, r.max_output_loss_db)
                .map(|f| (f * 1e3, d.suspension_stiffness_n_per_m))
        })
        .collect();
    chart.draw_series(LineSeries::new(contour.clone(), BLACK.stroke_width(px(2))))?;
    chart.draw_series(
        contour
            .iter()
            .map(|&p| Circle::new(p, px(4), BLACK.filled())),
    )?;
    // Row separators.
    chart.draw_series(
        su_edges[1..su_edges.len() - 1]
            .iter()
            .map(|&e| PathElement::new(vec![(x0, e), (x1, e)], WHITE.stroke_width(px(2)))),
    )?;
    Ok(())
}

/// The colour bar of the risk and the keys of the contour, the windows and the recommended
/// preload.
fn draw_legend(r: &DesignReport, legend: &Area<'_>) -> Result<(), Box<dyn std::error::Error>> {
    let left = |x: i32, y: i32, s: String| {
        Text::new(
            s,
            (x, y),
            TextStyle::from(font(TICK_PX)).pos(Pos::new(HPos::Left, VPos::Center)),
        )
    };
    let (x, top, h) = (px(8) as i32, px(60) as i32, px(200) as i32);
    legend.draw(&left(x, px(40) as i32, "risk".into()))?;
    let steps = 50;
    for i in 0..steps {
        let risk = 1.0 - i as f64 / (steps - 1) as f64;
        let y = top + i * h / steps;
        legend.draw(&Rectangle::new(
            [(x, y), (x + px(24) as i32, y + h / steps + 1)],
            risk_colour(risk).filled(),
        ))?;
    }
    for (v, y) in [(1.0, top), (0.5, top + h / 2), (0.0, top + h)] {
        legend.draw(&left(x + px(32) as i32, y, format!("{v}")))?;
    }
    let mut y = top + h + px(40) as i32;
    legend.draw(&PathElement::new(
        vec![(x, y), (x + px(24) as i32, y)],
        BLACK.stroke_width(px(2)),
    ))?;
    legend.draw(&left(
        x + px(32) as i32,
        y,
        format!("loss {} dB at {} Hz", r.max_output_loss_db, r.low_freq_hz),
    ))?;
    y += px(28) as i32;
    legend.draw(&Rectangle::new(
        [(x, y - px(8) as i32), (x + px(24) as i32, y + px(8) as i32)],
        veiled(WHITE).filled(),
    ))?;
    legend.draw(&left(x + px(32) as i32, y, "over the loss bound".into()))?;
    y += px(28) as i32;
    legend.draw(&PathElement::new(
        vec![(x, y), (x + px(24) as i32, y)],
        RGBColor(31, 80, 180).stroke_width(px(6)),
    ))?;
    legend.draw(&left(x + px(32) as i32, y, "window".into()))?;
    y += px(28) as i32;
    legend.draw(&Circle::new((x + px(12) as i32, y), px(6), WHITE.filled()))?;
    legend.draw(&Circle::new(
        (x + px(12) as i32, y),
        px(6),
        BLACK.stroke_width(px(1)),
    ))?;
    legend.draw(&left(x + px(32) as i32, y, "recommended".into()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_colour_map_runs_green_yellow_red() {
        assert_eq!(risk_colour(0.0), RGBColor(26, 152, 80));
        assert_eq!(risk_colour(0.5), RGBColor(254, 224, 139));
        assert_eq!(risk_colour(1.0), RGBColor(215, 48, 39));
        assert_eq!(risk_colour(2.0), risk_colour(1.0));
    }

    #[test]
    fn cell_edges_are_geometric_midpoints() {
        let e = edges(&[1.0, 4.0, 16.0]);
        for (a, b) in e.iter().zip([0.5, 2.0, 8.0, 32.0]) {
            assert!((a - b).abs() < 1e-12, "{e:?}");
        }
    }
}
