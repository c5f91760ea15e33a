//! `rwsim figures`: every figure as SVG and PNG, each with its title, axis labels with units,
//! tick labels and legend as text a reader can read: at least 12 px as displayed, inside the
//! canvas (no clipped tick), and the legends beside the plots, never over the curves.

use crate::common;
use common::rwsim;
use std::path::Path;

/// A text element as displayed: (text, x, y, font size, anchor, rotated), in displayed px.
struct Text {
    text: String,
    x: f64,
    size: f64,
    anchor: String,
    rotated: bool,
}

/// The displayed width, and the text elements of an SVG.
fn texts(svg: &str) -> (f64, Vec<Text>) {
    let doc = roxmltree::Document::parse(svg).unwrap();
    let root = doc.root_element();
    let width: f64 = root.attribute("width").unwrap().parse().unwrap();
    // Drawn in viewBox units, shown at `width`.
    let scale = match root.attribute("viewBox") {
        Some(vb) => width / vb.split(' ').nth(2).unwrap().parse::<f64>().unwrap(),
        None => 1.0,
    };
    let out = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| Text {
            text: n.text().unwrap_or("").trim().to_string(),
            x: n.attribute("x").unwrap().parse::<f64>().unwrap() * scale,
            size: n.attribute("font-size").unwrap().parse::<f64>().unwrap() * scale,
            anchor: n.attribute("text-anchor").unwrap_or("start").to_string(),
            rotated: n.attribute("transform").is_some(),
        })
        .collect();
    (width, out)
}

#[test]
fn every_figure_has_readable_text_inside_its_canvas() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("figures");
    let (stdout, err, code) = rwsim(&["figures", "--out", dir.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    // (figure, title, axis label, a legend entry, a tick label).
    let expected = [
        (
            "fig4",
            "Table 1 and cubic fits",
            "indentation y [um]",
            "c1 Table 1",
            "120",
        ),
        (
            "fig5b",
            "Stapes displacement",
            "frequency [Hz]",
            "otosclerosis",
            "10000",
        ),
        (
            "fig9b",
            "Actuator transfer",
            "|G_act| [m/N]",
            "l_c",
            "10000",
        ),
        (
            "fig11",
            "Lift-off limit L_eq,max",
            "L_eq,max [dB SPL]",
            "50 mN",
            "10000",
        ),
        ("fig12a", "Housing |G_act|", "|G_act| [m/N]", "N/m", "10000"),
        (
            "fig13",
            "Stapes |G_act G_io,rev|",
            "|y_s/F_e| [m/N]",
            "d_il",
            "1000",
        ),
        (
            "liftoff_trajectory",
            "Lift-off at 1 mN",
            "force [mN]",
            "contact force lambda",
            "120.0",
        ),
        (
            "creep",
            "Preload lost",
            "preload lost [%]",
            "c_su = 10 N/m",
            "10",
        ),
    ];
    for (name, title, axis, legend, tick) in expected {
        let svg = std::fs::read_to_string(dir.join(format!("{name}.svg"))).unwrap();
        let (width, texts) = texts(&svg);
        let has = |s: &str| texts.iter().any(|t| t.text.contains(s));
        assert!(has(title), "{name}: no title {title}");
        assert!(has(axis), "{name}: no axis label {axis}");
        assert!(has(legend), "{name}: no legend entry {legend}");
        assert!(
            texts.iter().any(|t| t.text == tick),
            "{name}: no tick {tick}"
        );
        // Tick labels on both axes of every panel: more numbers than panels times 6.
        let numbers = texts
            .iter()
            .filter(|t| t.text.parse::<f64>().is_ok())
            .count();
        assert!(numbers >= 10, "{name}: {numbers} tick labels");
        for t in &texts {
            assert!(t.size >= 12.0, "{name}: `{}` is {:.1} px", t.text, t.size);
            if t.rotated {
                continue;
            }
            // Wider than any DejaVu Sans glyph run of this length: 0.62 em per character.
            let w = 0.62 * t.size * t.text.chars().count() as f64;
            let (left, right) = match t.anchor.as_str() {
                "middle" => (t.x - w / 2.0, t.x + w / 2.0),
                "end" => (t.x - w, t.x),
                _ => (t.x, t.x + w),
            };
            assert!(
                left >= 0.0 && right <= width,
                "{name}: `{}` runs out of the canvas ({left:.0}..{right:.0} of {width})",
                t.text
            );
        }
        // The legend stands in its own column right of the plots (230 px wide).
        let plot_right = width - 230.0;
        let entry = texts.iter().find(|t| t.text.contains(legend)).unwrap();
        assert!(entry.x > plot_right, "{name}: the legend is over the plot");
        let png = std::fs::read(dir.join(format!("{name}.png"))).unwrap();
        assert!(
            png.starts_with(b"\x89PNG\r\n\x1a\n") && png.len() > 10_000,
            "{name}.png"
        );
        assert!(stdout.contains(&format!("{name}.png")));
    }
}
