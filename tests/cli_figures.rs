//! `rwsim figures`: every figure as SVG (with its axes' units and legends) and PNG.

mod common;
use common::rwsim;
use std::path::Path;

#[test]
fn figures_are_written_with_axes_and_legends() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("figures");
    let (stdout, err, code) = rwsim(&["figures", "--out", dir.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    let expected = [
        ("fig4", "indentation y [um]", "c1 Table 1"),
        ("fig5b", "frequency [Hz]", "otosclerosis"),
        ("fig9b", "|G_act| [m/N]", "l_c"),
        ("fig11", "L_eq,max [dB SPL]", "50 mN"),
        ("fig12a", "|G_act| [m/N]", "N/m"),
        ("fig13", "|y_s/F_e| [m/N]", "d_il"),
        ("liftoff_trajectory", "force [mN]", "contact force lambda"),
        ("creep", "contact force [mN]", "c_su = 10 N/m"),
    ];
    for (name, axis, legend) in expected {
        let svg = std::fs::read_to_string(dir.join(format!("{name}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") || svg.contains("<svg"), "{name}");
        let text = svg
            .replace("&lt;", "<")
            .replace("&gt;", ">")
            .replace("&amp;", "&");
        assert!(text.contains(axis), "{name}: no axis label {axis}");
        assert!(text.contains(legend), "{name}: no legend {legend}");
        let png = std::fs::read(dir.join(format!("{name}.png"))).unwrap();
        assert!(
            png.starts_with(b"\x89PNG\r\n\x1a\n") && png.len() > 10_000,
            "{name}.png"
        );
        assert!(stdout.contains(&format!("{name}.png")));
    }
}
