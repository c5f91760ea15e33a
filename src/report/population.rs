//! The plot of `rwsim population --plot`: the L_eq,max percentile band over frequency (5, 25,
//! 50, 75, 95 %), and a tornado chart of the Sobol indices of the varied keys on the minimum
//! of L_eq,max (total index as the bar, first-order as the inner bar).

use super::plot::{
    draw_panel, font, px, shown_at, Panel, PlotError, LABEL_PX, LEGEND_WIDTH, PALETTE,
    PANEL_HEIGHT, TICK_PX, TITLE_PX, WIDTH,
};
use crate::population::{PopulationReport, PERCENTILES};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// The result the tornado chart shows.
pub const TORNADO_RESULT: &str = "l_eq_max_min_db";

/// Writes the band and, where there are indices, the tornado chart into an SVG file.
pub fn write_svg(r: &PopulationReport, path: &std::path::Path) -> Result<(), PlotError> {
    let err = |e: &dyn std::fmt::Display| PlotError {
        file: path.display().to_string(),
        message: e.to_string(),
    };
    let bars: Vec<(&str, f64, f64)> = {
        let mut v: Vec<(&str, f64, f64)> = r
            .sensitivities
            .iter()
            .filter(|s| s.result == TORNADO_RESULT)
            .map(|s| {
                (
                    s.key.as_str(),
                    s.indices.total.value,
                    s.indices.first_order.value,
                )
            })
            .collect();
        v.sort_by(|a, b| b.1.total_cmp(&a.1));
        v
    };
    let panels = if bars.is_empty() { 1 } else { 2 };
    let height = PANEL_HEIGHT * panels;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (px(WIDTH), px(height))).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let areas = root.split_evenly((panels as usize, 1));
        let f = &r.band.frequencies_hz;
        let band = Panel {
            title: "Lift-off limit L_eq,max across the population (percentiles)",
            x_label: "frequency [Hz]",
            y_label: "L_eq,max [dB SPL]",
            log_x: true,
            log_y: false,
            lines: PERCENTILES
                .iter()
                .zip(&r.band.l_eq_max_db)
                .map(|(p, v)| {
                    (
                        format!("{p} %"),
                        f.iter().copied().zip(v.iter().copied()).collect(),
                    )
                })
                .collect(),
            markers: vec![],
        };
        let (plot, legend) = areas[0].split_horizontally(px(WIDTH - LEGEND_WIDTH));
        draw_panel(&band, &plot, &legend).map_err(|e| err(&e))?;
        if !bars.is_empty() {
            let (plot, legend) = areas[1].split_horizontally(px(WIDTH - LEGEND_WIDTH));
            tornado(&bars, &plot, &legend).map_err(|e| err(&e))?;
        }
        root.present().map_err(|e| err(&e))?;
    }
    shown_at(path, &svg, WIDTH, height)
}

type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

fn tornado(
    bars: &[(&str, f64, f64)],
    plot: &Area<'_>,
    legend: &Area<'_>,
) -> Result<(), Box<dyn std::error::Error>> {
    let n = bars.len();
    let top = bars
        .iter()
        .map(|b| b.1.max(b.2))
        .fold(0.0f64, f64::max)
        .clamp(0.05, 1.2);
    let mut chart = ChartBuilder::on(plot)
        .caption(
            "Sensitivity of the L_eq,max minimum (Sobol indices)",
            font(TITLE_PX),
        )
        .margin(px(10))
        .margin_right(px(34))
        .x_label_area_size(px(48))
        // Room for the longest key name (about 7.6 px per character).
        .y_label_area_size(px(
            (bars.iter().map(|b| b.0.chars().count()).max().unwrap_or(8) as u32 * 8 + 24).max(80),
        ))
        .build_cartesian_2d(0.0..top * 1.05, -0.5..(n as f64 - 0.5))?;
    chart
        .configure_mesh()
        .x_desc("index [-]")
        .label_style(font(TICK_PX))
        .axis_desc_style(font(LABEL_PX))
        .y_labels(0)
        .disable_y_mesh()
        .bold_line_style(BLACK.mix(0.25))
        .light_line_style(BLACK.mix(0.07))
        .draw()?;
    let right = TextStyle::from(font(TICK_PX)).pos(Pos::new(HPos::Right, VPos::Center));
    for (i, (key, st, s1)) in bars.iter().enumerate() {
        // The largest at the top.
        let y = (n - 1 - i) as f64;
        chart.draw_series(std::iter::once(Rectangle::new(
            [(0.0, y - 0.35), (st.max(0.0), y + 0.35)],
            PALETTE[0].mix(0.45).filled(),
        )))?;
        chart.draw_series(std::iter::once(Rectangle::new(
            [(0.0, y - 0.18), (s1.max(0.0), y + 0.18)],
            PALETTE[1].filled(),
        )))?;
        chart.draw_series(std::iter::once(
            EmptyElement::at((0.0, y))
                + Text::new(key.to_string(), (-(px(8) as i32), 0), right.clone()),
        ))?;
    }
    let left = TextStyle::from(font(TICK_PX)).pos(Pos::new(HPos::Left, VPos::Center));
    let (x, mut y) = (px(4) as i32, px(46) as i32);
    for (label, c, h) in [
        ("total ST", PALETTE[0].mix(0.45), 8),
        ("first order S1", PALETTE[1].mix(1.0), 4),
    ] {
        legend.draw(&Rectangle::new(
            [(x, y - px(h) as i32), (x + px(24) as i32, y + px(h) as i32)],
            c.filled(),
        ))?;
        legend.draw(&Text::new(label, (x + px(32) as i32, y), left.clone()))?;
        y += px(24) as i32;
    }
    Ok(())
}
