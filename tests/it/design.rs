//! `rwsim design`: the long-term preload against the end of a long integrated creep hold, the
//! implantation limit against `rwsim freq`, the window's edges against a dense grid, the
//! `same_ear` yardstick against the ear's own forward run, the report's contract, and bad
//! tables refused with the key named.

use crate::common;
use common::{fresh_dir, rwsim, rwsim_in, scenario_path};
use rwsim::scenario::load_str;
use serde_json::Value;
use std::time::Duration;

#[test]
fn the_long_term_preload_is_the_end_of_a_long_creep_hold() {
    // The relaxed equilibrium (static) against `rwsim creep`'s integration of the quick
    // preload and the held infeed, long enough for every branch to relax (Table 1's tau are
    // 0.4-0.85 s: 25 s is 30 of them; the long-term branch's 2 s: 12 of them, 6e-6 left).
    let mut worst: f64 = 0.0;
    for c_su in [10.0, 1000.0] {
        for fp in [1e-3, 5e-3, 20e-3] {
            for extra in [
                "",
                "rwm.long_term_branches = [{fraction = 0.2, tau_s = 2.0}]\n",
            ] {
                let text = format!(
                    "preload_n = {fp}\nsuspension.stiffness_n_per_m = {c_su}\n{extra}\
                     [excitation]\nkind = \"none\"\nduration_s = 25.0\n\
                     [transient]\npreload_setup = \"quick\"\nsample_rate_hz = 10\n"
                );
                let set = load_str("hold.toml", &text, &[]).unwrap();
                let case = &set.cases[0];
                let hold =
                    rwsim::analysis::creep::run_case(&set, case, None, Default::default()).unwrap();
                let model = &case.validated.model;
                let eq = rwsim::statics::equilibrium(model, fp).unwrap();
                let tm = rwsim::system::TimeModel::with_setup(
                    model,
                    &eq,
                    rwsim::system::PreloadSetup::Quick,
                )
                .unwrap();
                let relaxed = rwsim::design::relaxed::relaxed_equilibrium(&tm).unwrap();
                let rel = relaxed.contact_force_n / hold.contact_force_end_n - 1.0;
                assert!(
                    rel.abs() < 5e-3,
                    "c_su {c_su} N/m, {fp} N {extra}: static {} N, hold {} N",
                    relaxed.contact_force_n,
                    hold.contact_force_end_n
                );
                worst = worst.max(rel.abs());
                // The creep lost something (the quick preload carries the unrelaxed branch).
                assert!(hold.contact_force_end_n < fp);
            }
        }
    }
    eprintln!("largest relative difference: {worst:e}");
}

fn design(text: &str) -> rwsim::design::DesignReport {
    let set = load_str("design.toml", text, &[]).unwrap();
    rwsim::design::run(&set, Default::default()).unwrap()
}

#[test]
fn the_implantation_limit_is_freq_at_that_preload() {
    let base = "[frequencies]\npoints = 90\n";
    let r = design(&format!(
        "{base}[design]\npreload_n = [1e-3, 9e-3]\npoints = 3\nsuspension_stiffness_n_per_m = [10, 300]\n"
    ));
    for d in &r.designs {
        for p in &d.points {
            let f = common::freq_of_text(&format!(
                "preload_n = {}\nsuspension.stiffness_n_per_m = {}\n{base}",
                p.preload_n, d.suspension_stiffness_n_per_m
            ));
            let want = f.cases[0].l_eq_max_min_db.unwrap().value;
            assert!(
                (p.l_eq_max_min_db - want).abs() < 1e-9,
                "{} N/m, {} N: {} vs freq {want}",
                d.suspension_stiffness_n_per_m,
                p.preload_n,
                p.l_eq_max_min_db
            );
        }
    }
}

/// The admissible range of a dense design: (last inadmissible below, first admissible, last
/// admissible, first inadmissible above) \[N\].
fn dense_edges(d: &rwsim::design::Design) -> (f64, f64, f64, f64) {
    let p = &d.points;
    let first = p
        .iter()
        .position(|p| p.admissible)
        .expect("admissible points");
    let last = p.iter().rposition(|p| p.admissible).unwrap();
    assert!(
        first > 0 && last < p.len() - 1,
        "the window inside the range"
    );
    (
        p[first - 1].preload_n,
        p[first].preload_n,
        p[last].preload_n,
        p[last + 1].preload_n,
    )
}

#[test]
fn the_window_edges_agree_with_a_dense_grid() {
    // One ear, and a population whose coverage is judged on an order statistic.
    let population = "[population]\nsamples = 16\nsensitivities = false\n\
        [[population.vary]]\nkey = \"rwm.load_factor\"\ndistribution = \"lognormal\"\nmedian = 12\ngsd = 1.3\n";
    for extra in ["", population] {
        let text = |points: usize| {
            format!(
                "[frequencies]\npoints = 60\n[design]\npreload_n = [1e-3, 30e-3]\npoints = {points}\n\
                 suspension_stiffness_n_per_m = [10, 300]\ncoverage = 0.9\n{extra}"
            )
        };
        let coarse = design(&text(7));
        let dense = design(&text(301));
        for (c, d) in coarse.designs.iter().zip(&dense.designs) {
            let (below, first, last, above) = dense_edges(d);
            let [lo, hi] = c.window_n.expect("a window");
            let c_su = c.suspension_stiffness_n_per_m;
            assert!(
                (below..=first).contains(&lo),
                "{c_su} N/m {extra}: low edge {lo} outside the dense [{below}, {first}]"
            );
            assert!(
                (last..=above).contains(&hi),
                "{c_su} N/m {extra}: high edge {hi} outside the dense [{last}, {above}]"
            );
            let rec = c.recommended_preload_n.unwrap();
            assert!((rec / (lo * hi).sqrt() - 1.0).abs() < 1e-12);
            let m = c.margin_db.unwrap();
            assert!(m.l_eq_db >= 0.0 && m.output_loss_db >= 0.0, "{m:?}");
        }
    }
}

#[test]
fn the_same_ear_yardstick_is_the_ears_own_forward_response() {
    // A stiffer tympanic membrane: its own forward run at 60 dB SPL (`rwsim freq`, the
    // forward configuration) is the yardstick, so L_eq,max moves by 20 log10(y_ref / y_own).
    let ear = "ear.c_tm_n_per_m = 900\n[frequencies]\npoints = 50\n";
    let forward = common::freq_of_text(&format!(
        "configuration = \"forward\"\nforward.level_db = 60\n{ear}"
    ));
    let y_own = forward.cases[0].y_s_abs_m.clone().unwrap();
    let reference = common::freq_of_text(&format!("preload_n = 3e-3\n{ear}"));
    let same = common::freq_of_text(&format!(
        "preload_n = 3e-3\nanalysis.l_eq_reference = \"same_ear\"\n{ear}"
    ));
    let y_ref = rwsim::analysis::freq::normal_stapes_amplitude_m(&reference.frequencies_hz);
    let (a, b) = (
        reference.cases[0].l_eq_max_db.as_ref().unwrap(),
        same.cases[0].l_eq_max_db.as_ref().unwrap(),
    );
    for i in 0..a.len() {
        let want = 20.0 * (y_ref[i] / y_own[i]).log10();
        assert!(
            (b[i] - a[i] - want).abs() < 1e-9,
            "{} Hz: {} vs {want} dB",
            reference.frequencies_hz[i],
            b[i] - a[i]
        );
    }
    // The reference ear is its own yardstick.
    let plain = common::freq_of_text("preload_n = 3e-3\n[frequencies]\npoints = 50\n");
    let plain_same = common::freq_of_text(
        "preload_n = 3e-3\nanalysis.l_eq_reference = \"same_ear\"\n[frequencies]\npoints = 50\n",
    );
    assert_eq!(plain.cases[0].l_eq_max_db, plain_same.cases[0].l_eq_max_db);
}

#[test]
fn the_shipped_design_gives_windows_a_map_and_the_json_contract() {
    let dir = fresh_dir("design", "shipped");
    let scenario = scenario_path("design.toml");
    let s = scenario.to_str().unwrap();
    let (out, err, code) = rwsim_in(
        &dir,
        &[],
        &["design", s, "--json", "--csv", "d.csv", "--plot", "map.svg"],
        Duration::from_secs(300),
    );
    assert_eq!(code, Some(0), "{err}");
    assert!(!out.contains("null") && !out.contains("NaN"));
    let r: Value = serde_json::from_str(&out).unwrap();
    for key in ["scenario", "target_db", "coverage", "designs", "warnings"] {
        assert!(r.get(key).is_some(), "{key}");
    }
    let designs = r["designs"].as_array().unwrap();
    assert_eq!(designs.len(), 5);
    let mut windows = 0;
    for d in designs {
        let points = d["points"].as_array().unwrap();
        assert_eq!(points.len(), 40);
        for p in points {
            for key in [
                "preload_n",
                "long_term_preload_n",
                "l_eq_max_min_db",
                "l_eq_max_min_long_term_db",
                "output_loss_db",
                "risk",
            ] {
                assert!(p[key].is_number(), "{key}: {p}");
            }
            let risk = p["risk"].as_f64().unwrap();
            assert!((0.0..=1.0).contains(&risk));
            // The held infeed never gains preload.
            assert!(p["long_term_preload_n"].as_f64() <= p["preload_n"].as_f64());
        }
        if let Some(w) = d.get("window_n") {
            windows += 1;
            let (lo, hi) = (w[0].as_f64().unwrap(), w[1].as_f64().unwrap());
            let rec = d["recommended_preload_n"].as_f64().unwrap();
            assert!(lo < rec && rec < hi);
            assert!(d["margin_db"]["l_eq_db"].is_number());
        } else {
            assert!(d.get("recommended_preload_n").is_none());
            let c = d["suspension_stiffness_n_per_m"].as_f64().unwrap();
            let why = format!("c_su = {c} N/m: no window");
            assert!(
                r["warnings"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|w| w.as_str().unwrap().starts_with(&why)),
                "{why}"
            );
        }
    }
    assert!(windows >= 1, "the compliant suspension has a window");
    let csv = std::fs::read_to_string(dir.join("d.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 5 * 40);
    let svg = std::fs::read_to_string(dir.join("map.svg")).unwrap();
    assert!(svg.starts_with("<svg"));
    // The map as a reader sees it: each suspension row labelled with its stiffness (from the
    // scenario's list), no label drawn twice at one place, and the grey key says what it is.
    let mut texts: Vec<(String, String)> = Vec::new();
    for part in svg.split("<text ").skip(1) {
        let (attrs, rest) = part.split_once('>').unwrap();
        let text = rest.split("</text>").next().unwrap().trim().to_string();
        let at = |k: &str| {
            attrs
                .split(&format!("{k}=\""))
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap()
                .to_string()
        };
        if !text.is_empty() {
            texts.push((format!("{},{}", at("x"), at("y")), text));
        }
    }
    for c_su in designs {
        let label = format!("{}", c_su["suspension_stiffness_n_per_m"].as_f64().unwrap());
        assert!(
            texts.iter().any(|(_, t)| *t == label),
            "row {label} unlabelled: {texts:?}"
        );
    }
    let mut seen = std::collections::BTreeSet::new();
    for t in &texts {
        assert!(seen.insert(t.clone()), "{t:?} drawn twice");
    }
    assert!(texts.iter().any(|(_, t)| t == "over the loss bound"));
    assert!(std::fs::metadata(dir.join("map.png")).unwrap().len() > 1000);
    // The text report names each design.
    let (text, _, code) = rwsim(&["design", s]);
    assert_eq!(code, Some(0));
    assert!(text.contains("c_su = 10.00 N/m: window"), "{text}");
}

#[test]
fn bad_design_tables_are_refused_with_the_key_named() {
    let dir = fresh_dir("design", "bad");
    let cases = [
        ("[design]\npreload_n = [5e-3, 1e-3]\n", "design.preload_n"),
        (
            "[design]\nsuspension_stiffness_n_per_m = [100, 10]\n",
            "design.suspension_stiffness_n_per_m",
        ),
        ("[design]\ncoverage = 0\n", "design.coverage"),
        ("[design]\nimplantation = \"slow\"\n", "design.implantation"),
        (
            "[population]\n[[population.vary]]\nkey = \"preload_n\"\ndistribution = \"uniform\"\nlow = 1e-3\nhigh = 2e-3\n",
            "population.vary[0].key = \"preload_n\"",
        ),
        ("configuration = \"forward\"\n", "implanted"),
        ("niche_wall.clearance_m = 1e-5\n", "niche_wall"),
        ("[[cases]]\nlabel = \"a\"\n[[cases]]\nlabel = \"b\"\n", "[[cases]]"),
        ("analysis.l_eq_reference = \"mine\"\n", "analysis.l_eq_reference"),
    ];
    for (i, (text, key)) in cases.iter().enumerate() {
        let path = dir.join(format!("bad{i}.toml"));
        std::fs::write(&path, text).unwrap();
        let (_, err, code) = rwsim(&["design", path.to_str().unwrap()]);
        assert_eq!(code, Some(2), "{text}: {err}");
        assert!(err.contains(key), "{text}: {err}");
    }
}
