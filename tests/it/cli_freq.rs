//! `rwsim freq` and `rwsim defaults` driven through the real binary.

use crate::common;
use common::rwsim;
use std::path::Path;

fn tmp(name: &str) -> std::path::PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli_freq");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn preload_table_shows_530_hz_at_1_mn_and_1140_hz_at_50_mn() {
    let (out, err, code) = rwsim(&["freq", "scenarios/preload.toml"]);
    assert_eq!(code, Some(0), "{err}");
    let block = |label: &str| {
        let start = out.find(&format!("case \"{label}\"")).unwrap();
        let rest = &out[start..];
        rest[..rest[1..]
            .find("\ncase ")
            .map(|i| i + 1)
            .unwrap_or(rest.len())]
            .to_string()
    };
    // The first number after a line's title, e.g. "resonances of |G_act|  530.3 Hz, ...".
    let first_number = |b: &str, title: &str| -> f64 {
        let line = b
            .lines()
            .find(|l| l.trim_start().starts_with(title))
            .unwrap();
        let rest = &line[line.find(title).unwrap() + title.len()..];
        let rest = rest.trim_start_matches(|c: char| !c.is_ascii_digit());
        rest.split(|c: char| !(c.is_ascii_digit() || c == '.'))
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    let f1 = first_number(&block("1 mN"), "resonances of |G_act|");
    let f50 = first_number(&block("50 mN"), "resonances of |G_act|");
    assert!((f1 / 530.0 - 1.0).abs() < 0.02, "{f1}");
    assert!((f50 / 1140.0 - 1.0).abs() < 0.02, "{f50}");
    let l = first_number(&block("1 mN"), "L_eq,max minimum");
    assert!((l - 110.0).abs() < 1.0, "{l}");
}

#[test]
fn json_follows_the_contract() {
    let (out, err, code) = rwsim(&["freq", "scenarios/preload.toml", "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("stdout is JSON");
    assert_eq!(v["configuration"], "implanted");
    let n = v["frequencies_hz"].as_array().unwrap().len();
    assert_eq!(n, 1000);
    let cases = v["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 6);
    for c in cases {
        assert!(c["label"].is_string());
        assert!(c["preload_n"].as_f64().unwrap() > 0.0);
        let eq = &c["equilibrium"];
        for k in [
            "y_cf_m",
            "y_s_m",
            "y_mi_m",
            "rwm_share",
            "c_rw_tangent_n_per_m",
            "c_ar_tangent_n_per_m",
        ] {
            assert!(eq[k].as_f64().is_some(), "equilibrium.{k}");
        }
        assert!(!c["resonances_hz"].as_array().unwrap().is_empty());
        assert!(c["shoulders_hz"].is_array());
        for k in [
            "g_act_abs_m_per_n",
            "g_f_abs",
            "g_io_rev_abs",
            "y_s_abs_m",
            "l_eq_max_db",
        ] {
            assert_eq!(
                c[k].as_array().unwrap_or_else(|| panic!("{k}")).len(),
                n,
                "{k}"
            );
        }
    }
    let (out, _, _) = rwsim(&["freq", "scenarios/forward.toml", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["configuration"], "forward");
    for c in v["cases"].as_array().unwrap() {
        assert!(c["preload_n"].is_null() && c["equilibrium"].is_null());
        assert!(c["g_act_abs_m_per_n"].is_null() && c["l_eq_max_db"].is_null());
        assert!(c["y_s_abs_m"].is_array());
    }
}

#[test]
fn csv_has_a_row_per_frequency_and_a_column_per_case_and_quantity() {
    let path = tmp("preload.csv");
    let (_, err, code) = rwsim(&[
        "freq",
        "scenarios/preload.toml",
        "--csv",
        path.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let text = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1001);
    let header: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(header[0], "freq_hz");
    assert!(header.contains(&"50 mN:l_eq_max_db"));
    assert_eq!(header.len(), 1 + 6 * 6);
    for l in &lines[1..] {
        assert_eq!(l.split(',').count(), header.len());
        assert!(l.split(',').all(|x| x.parse::<f64>().is_ok()));
    }
}

#[test]
fn plot_writes_an_svg_with_a_legend_entry_per_case() {
    let path = tmp("layer.svg");
    let (_, err, code) = rwsim(&[
        "freq",
        "scenarios/layer.toml",
        "--plot",
        path.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(svg.starts_with("<svg") || svg.contains("<svg"));
    for label in [
        "d_il = 0.001 Ns/m",
        "d_il = 0.1 Ns/m",
        "L_eq,max",
        "frequency [Hz]",
    ] {
        assert!(svg.contains(label), "{label}");
    }
}

#[test]
fn set_overrides_every_case() {
    let (out, err, code) = rwsim(&[
        "freq",
        "scenarios/suspension.toml",
        "--json",
        "--set",
        "preload_n=0.002",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for c in v["cases"].as_array().unwrap() {
        assert_eq!(c["preload_n"].as_f64(), Some(0.002));
    }
}

#[test]
fn defaults_print_a_scenario_that_loads_back_to_the_reference() {
    let (out, err, code) = rwsim(&["defaults"]);
    assert_eq!(code, Some(0), "{err}");
    let loaded = rwsim::scenario::load_str("defaults", &out, &[]).expect("defaults load back");
    assert_eq!(
        loaded.cases[0].scenario,
        rwsim::scenario::Scenario::default()
    );
    assert!(out.contains("m_mi_kg") && out.contains("c1_n_per_m"));
}

#[test]
fn the_forward_stapes_velocity_per_pressure_is_2_pi_f_y_s_over_p_at_any_level() {
    // At 80 dB SPL the peak pressure is sqrt(2) 20 uPa 10^(80/20) = 0.2828 Pa: |V_s/P_ec| must
    // be 2 pi f |y_s| / p of the same run, and the same as at the default level (a ratio).
    let json = |level: &str| -> serde_json::Value {
        let (out, err, code) = rwsim(&["freq", "scenarios/forward.toml", "--set", level, "--json"]);
        assert_eq!(code, Some(0), "{err}");
        serde_json::from_str(&out).unwrap()
    };
    let (loud, quiet) = (json("forward.level_db=80"), json("forward.level_db=40"));
    let p = 2f64.sqrt() * 20e-6 * 1e4;
    let freqs: Vec<f64> = serde_json::from_value(loud["frequencies_hz"].clone()).unwrap();
    let floats = |c: &serde_json::Value, k: &str| -> Vec<f64> {
        serde_json::from_value(c[k].clone()).unwrap_or_else(|_| panic!("{k}: {c}"))
    };
    for (c, q) in loud["cases"]
        .as_array()
        .unwrap()
        .iter()
        .zip(quiet["cases"].as_array().unwrap())
    {
        let v = floats(c, "stapes_velocity_per_pressure_m_per_s_per_pa");
        let ys = floats(c, "y_s_abs_m");
        let phase = floats(c, "stapes_velocity_per_pressure_phase_deg");
        assert_eq!(v, floats(q, "stapes_velocity_per_pressure_m_per_s_per_pa"));
        for ((f, v), y) in freqs.iter().zip(&v).zip(&ys) {
            let want = 2.0 * std::f64::consts::PI * f * y / p;
            assert!((v / want - 1.0).abs() < 1e-12, "{f} Hz: {v} against {want}");
        }
        // Stiffness-controlled at 100 Hz: the velocity leads by nearly 90 degrees.
        assert!(phase[0] > 75.0 && phase[0] <= 90.0, "{}", phase[0]);
        if c["label"] != "normal" {
            continue;
        }
        // The normal ear has one dominant mode: its phase passes 0 within a factor 1.3 of
        // the frequency where |V_s/P_ec| peaks (velocity in phase with the force there).
        let peak = (0..v.len()).max_by(|&a, &b| v[a].total_cmp(&v[b])).unwrap();
        let zero = (1..phase.len())
            .find(|&i| phase[i - 1] > 0.0 && phase[i] <= 0.0)
            .expect("a zero crossing");
        let ratio = freqs[zero] / freqs[peak];
        assert!(
            (1.0 / 1.3..1.3).contains(&ratio),
            "{} against {} Hz",
            freqs[zero],
            freqs[peak]
        );
    }
}
