//! `rwsim calibrate` on data made by the model itself (`rwsim freq`) at known values of the
//! keys, with 2 % log-normal noise: the fit gives the values back within 3 standard errors,
//! the standard errors match the scatter of the fits over 20 noise draws within a factor 2,
//! keys that enter only as a product are flagged, and bad data is refused with the file, line
//! and column.

use crate::common;
use common::rwsim;
use serde_json::Value;
use std::path::Path;

fn dir() -> std::path::PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("calibrate");
    std::fs::create_dir_all(&d).unwrap();
    d
}

const SCENARIO: &str = "configuration = \"implanted\"\npreload_n = 5e-3\n\
[calibrate]\nquantity = \"g_act_abs_m_per_n\"\nband_hz = [200, 8000]\nstarts = 3\n\
[[calibrate.keys]]\nkey = \"annular_ligament.stiffness_n_per_m\"\nlow = 100\nhigh = 10000\n\
[[calibrate.keys]]\nkey = \"actuator.c_i_n_per_m\"\nlow = 40\nhigh = 4000\n";

const TRUE: [(&str, f64); 2] = [
    ("annular_ligament.stiffness_n_per_m", 2500.0),
    ("actuator.c_i_n_per_m", 550.0),
];

fn freqs() -> Vec<f64> {
    (0..60)
        .map(|i| 200.0 * 40f64.powf(i as f64 / 59.0))
        .collect()
}

/// |quantity| of `scenario` by `rwsim freq` with `sets`, at `freqs`.
fn model(scenario: &Path, field: &str, sets: &[String]) -> Vec<f64> {
    let list = freqs()
        .iter()
        .map(|f| format!("{f:e}"))
        .collect::<Vec<_>>()
        .join(", ");
    let mut args = vec![
        "freq".to_string(),
        scenario.to_str().unwrap().to_string(),
        "--json".into(),
        "--set".into(),
        format!("frequencies.list_hz=[{list}]"),
    ];
    for s in sets {
        args.push("--set".into());
        args.push(s.clone());
    }
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    let (out, err, code) = rwsim(&a);
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    v["cases"][0][field]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn data_file(name: &str, clean: &[f64], seed: u64) -> std::path::PathBuf {
    let mut n = common::Rng(seed);
    let mut text = String::from("# synthetic\nf_hz,magnitude\n");
    for (f, v) in freqs().iter().zip(clean) {
        text += &format!("{f:e},{:e}\n", v * (0.02 * n.normal()).exp());
    }
    let p = dir().join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn calibrate(scenario: &Path, data: &Path) -> Value {
    let (out, err, code) = rwsim(&[
        "calibrate",
        scenario.to_str().unwrap(),
        "--data",
        data.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, Some(0), "{err}");
    serde_json::from_str(&out).unwrap()
}

#[test]
fn data_made_by_the_model_is_fitted_back_within_its_standard_errors() {
    let scenario = dir().join("two.toml");
    std::fs::write(&scenario, SCENARIO).unwrap();
    let sets: Vec<String> = TRUE.iter().map(|(k, v)| format!("{k}={v}")).collect();
    let clean = model(&scenario, "g_act_abs_m_per_n", &sets);
    let mut fits: Vec<Vec<f64>> = Vec::new();
    let mut ses: Vec<Vec<f64>> = Vec::new();
    for draw in 0..20u64 {
        let data = data_file(&format!("d{draw}.csv"), &clean, 0x5EED + draw);
        let c = calibrate(&scenario, &data);
        let ps = c["parameters"].as_array().unwrap();
        let v: Vec<f64> = ps.iter().map(|p| p["value"].as_f64().unwrap()).collect();
        let se: Vec<f64> = ps
            .iter()
            .map(|p| p["std_error"].as_f64().unwrap())
            .collect();
        for (i, (key, truth)) in TRUE.iter().enumerate() {
            assert_eq!(ps[i]["key"], *key);
            assert!(
                (v[i] - truth).abs() < 3.0 * se[i],
                "draw {draw}: {key} = {} +- {} vs {truth}",
                v[i],
                se[i]
            );
        }
        // 2 % noise is 0.17 dB RMS.
        let rms = c["residual_rms_db"].as_f64().unwrap();
        assert!((rms / 0.1737 - 1.0).abs() < 0.3, "{rms}");
        fits.push(v);
        ses.push(se);
    }
    for i in 0..TRUE.len() {
        let m = fits.iter().map(|v| v[i]).sum::<f64>() / 20.0;
        let scatter = (fits.iter().map(|v| (v[i] - m).powi(2)).sum::<f64>() / 19.0).sqrt();
        let se = ses.iter().map(|s| s[i]).sum::<f64>() / 20.0;
        assert!(
            (0.5..2.0).contains(&(se / scatter)),
            "{}: standard error {se} against a scatter of {scatter}",
            TRUE[i].0
        );
    }
}

#[test]
fn keys_that_enter_only_as_a_product_are_flagged() {
    // The forward stapes motion is proportional to the force p A_tm: the level (p = p_ref
    // 10^(L/20)) and the area enter only as their product.
    let scenario = dir().join("product.toml");
    std::fs::write(
        &scenario,
        "configuration = \"forward\"\n[calibrate]\nquantity = \"y_s_abs_m\"\nband_hz = [200, 8000]\nstarts = 2\n\
         [[calibrate.keys]]\nkey = \"forward.level_db\"\nlow = 40\nhigh = 80\n\
         [[calibrate.keys]]\nkey = \"forward.tm_area_m2\"\nlow = 2e-5\nhigh = 5e-4\n",
    )
    .unwrap();
    let clean = model(&scenario, "y_s_abs_m", &[]);
    let data = data_file("product.csv", &clean, 3);
    let (_, err, code) = rwsim(&[
        "calibrate",
        scenario.to_str().unwrap(),
        "--data",
        data.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("cannot be told apart"), "{err}");
}

#[test]
fn a_key_on_its_bound_is_held_there_for_the_standard_errors() {
    // The true c_i (550 N/m) lies above the bound of 300 N/m: the fit stops there. The free
    // key's standard error must then be the one of a fit of that key alone with c_i set to
    // 300 N/m (the second method: the same Jacobian column, the same cost, m - 1 degrees of
    // freedom), and the held key has none.
    let scenario = dir().join("two.toml");
    std::fs::write(&scenario, SCENARIO).unwrap();
    let sets: Vec<String> = TRUE.iter().map(|(k, v)| format!("{k}={v}")).collect();
    let clean = model(&scenario, "g_act_abs_m_per_n", &sets);
    let data = data_file("bound.csv", &clean, 0xB0);
    let bounded = dir().join("bounded.toml");
    std::fs::write(&bounded, SCENARIO.replace("high = 4000", "high = 300")).unwrap();
    let c = calibrate(&bounded, &data);
    let ps = c["parameters"].as_array().unwrap();
    assert_eq!(ps[1]["key"], "actuator.c_i_n_per_m");
    assert_eq!(ps[1]["at_bound"], true, "{c}");
    assert!(ps[1].get("std_error").is_none(), "{c}");
    let corr = c["correlation"].as_array().unwrap();
    assert_eq!(corr[0][1].as_f64().unwrap(), 0.0);
    assert_eq!(corr[1][1].as_f64().unwrap(), 1.0);
    let one = dir().join("one.toml");
    let text = SCENARIO.replace(
        "[[calibrate.keys]]\nkey = \"actuator.c_i_n_per_m\"\nlow = 40\nhigh = 4000\n",
        "",
    );
    assert_ne!(text, SCENARIO);
    std::fs::write(&one, format!("{text}[actuator]\nc_i_n_per_m = 300\n")).unwrap();
    let d = calibrate(&one, &data);
    let q = &d["parameters"][0];
    assert_eq!(q["key"], ps[0]["key"]);
    let (v0, v1) = (
        ps[0]["value"].as_f64().unwrap(),
        q["value"].as_f64().unwrap(),
    );
    assert!((v0 / v1 - 1.0).abs() < 1e-4, "{v0} against {v1}");
    let (s0, s1) = (
        ps[0]["std_error"].as_f64().unwrap(),
        q["std_error"].as_f64().unwrap(),
    );
    assert!((s0 / s1 - 1.0).abs() < 1e-3, "{s0} against {s1}");
}

#[test]
fn bad_data_is_refused_with_the_file_line_and_column() {
    let scenario = dir().join("bad.toml");
    std::fs::write(&scenario, SCENARIO).unwrap();
    for (text, fragment) in [
        (
            "f_hz,magnitude\n100,1e-3\n200,nan\n",
            "line 3, column `magnitude`",
        ),
        (
            "f_hz,magnitude\n300,1e-3\n400,0\n",
            "line 3, column `magnitude`: 0 (a magnitude must be within 1e-100 to 1e100",
        ),
        (
            "f_hz,magnitude\n300,1e-3\n250,1e-3\n",
            "line 3, column `f_hz`: 250 after 300",
        ),
        (
            "# c\nf_hz,magnitude\n300,1e-3\n2e6,1e-3\n",
            "line 4, column `f_hz`: 2000000 is outside",
        ),
        (
            "f_hz,magnitude\n300,1e-3\n400,1e-3\n",
            "2 points in the band",
        ),
        ("f_hz,mag\n300,1e-3\n", "no column `magnitude`"),
    ] {
        let p = dir().join("bad.csv");
        std::fs::write(&p, text).unwrap();
        let (out, err, code) = rwsim(&[
            "calibrate",
            scenario.to_str().unwrap(),
            "--data",
            p.to_str().unwrap(),
        ]);
        assert_eq!(code, Some(2), "{text}: {err}");
        assert!(out.is_empty());
        assert!(
            err.contains("bad.csv") && err.contains(fragment),
            "{text}: {err}"
        );
    }
}

#[test]
fn phase_data_is_fitted_too_and_its_residual_reported() {
    // Data with phase: the model's complex |G_act| at known values (from the library), 2 %
    // magnitude noise and 1 degree of phase noise.
    let scenario = dir().join("phase.toml");
    std::fs::write(&scenario, SCENARIO).unwrap();
    let sets: Vec<String> = TRUE.iter().map(|(k, v)| format!("{k}={v}")).collect();
    let set = rwsim::scenario::load_str("phase.toml", SCENARIO, &sets).unwrap();
    let h = rwsim::calibrate::response(
        &set.cases[0],
        rwsim::scenario::types::Quantity::GActAbsMPerN,
        &freqs(),
    )
    .unwrap();
    let mut n = common::Rng(11);
    let mut text = String::from("f_hz,magnitude,phase_deg\n");
    for (f, c) in freqs().iter().zip(&h) {
        let m = c.norm() * (0.02 * n.normal()).exp();
        let p = c.arg().to_degrees() + n.normal();
        text += &format!("{f:e},{m:e},{p:e}\n");
    }
    let data = dir().join("phase.csv");
    std::fs::write(&data, text).unwrap();
    let c = calibrate(&scenario, &data);
    for (p, (key, t)) in c["parameters"].as_array().unwrap().iter().zip(TRUE) {
        let (x, se) = (
            p["value"].as_f64().unwrap(),
            p["std_error"].as_f64().unwrap(),
        );
        assert!((x - t).abs() < 3.0 * se, "{key}: {x} +- {se} vs {t}");
    }
    let ph = c["phase_residual_rms_deg"].as_f64().unwrap();
    assert!((0.6..1.5).contains(&ph), "1 degree of noise: {ph}");
    assert!(c["residuals"][0]["phase_residual_deg"].is_number());
}

#[test]
fn bad_calibrate_tables_are_refused_at_their_line_and_column() {
    // SCENARIO's first [[calibrate.keys]] table starts on line 7, its `high` on line 10; the
    // second's `key` is on line 12.
    let data = dir().join("tables.csv");
    std::fs::write(&data, "f_hz,magnitude\n300,1e-3\n400,1e-3\n500,1e-3\n").unwrap();
    for (edit, fragment) in [
        (
            ("high = 10000", "high = 50"),
            "bad-table.toml:10:1: key `calibrate.keys[0].high` = 50: must be above low = 100",
        ),
        (
            ("key = \"actuator.c_i_n_per_m\"", "key = \"annular_ligament.stiffness_n_per_m\""),
            "bad-table.toml:12:1: key `calibrate.keys[1].key` = \"annular_ligament.stiffness_n_per_m\": must be a key fitted once",
        ),
        (
            ("high = 10000", "high = 10000\nstart = 1"),
            "bad-table.toml:11:1: key `calibrate.keys[0].start` = 1: must be within [100, 10000]",
        ),
    ] {
        let scenario = dir().join("bad-table.toml");
        std::fs::write(&scenario, SCENARIO.replacen(edit.0, edit.1, 1)).unwrap();
        let (out, err, code) = rwsim(&[
            "calibrate",
            scenario.to_str().unwrap(),
            "--data",
            data.to_str().unwrap(),
        ]);
        assert_eq!(code, Some(2), "{err}");
        assert!(out.is_empty());
        assert!(err.contains(fragment), "{fragment}\n{err}");
    }
}

#[test]
fn a_temporal_bone_measurement_fits_the_forward_ear_back_by_magnitude_and_phase() {
    // Data as a lab measures it, |V_s/P_ec| in (m/s)/Pa with its phase, made by `rwsim freq`
    // of the forward ear at c_tm = 450 N/m and d_tm = 0.06 N s/m (Table 2: 300 and 0.1),
    // clean: the fit from the bounds' middle gets both back to 1e-4.
    let scenario = dir().join("bone.toml");
    std::fs::write(
        &scenario,
        "configuration = \"forward\"\n[calibrate]\n\
         quantity = \"stapes_velocity_per_pressure_m_per_s_per_pa\"\nband_hz = [200, 8000]\nstarts = 3\n\
         [[calibrate.keys]]\nkey = \"ear.c_tm_n_per_m\"\nlow = 50\nhigh = 5000\n\
         [[calibrate.keys]]\nkey = \"ear.d_tm_ns_per_m\"\nlow = 0.005\nhigh = 1\n",
    )
    .unwrap();
    let truth = [("ear.c_tm_n_per_m", 450.0), ("ear.d_tm_ns_per_m", 0.06)];
    let sets: Vec<String> = truth.iter().map(|(k, v)| format!("{k}={v}")).collect();
    let magnitude = model(
        &scenario,
        "stapes_velocity_per_pressure_m_per_s_per_pa",
        &sets,
    );
    let phase = model(&scenario, "stapes_velocity_per_pressure_phase_deg", &sets);
    let mut text = String::from("f_hz,magnitude,phase_deg\n");
    for ((f, m), p) in freqs().iter().zip(&magnitude).zip(&phase) {
        text += &format!("{f:e},{m:e},{p:e}\n");
    }
    let data = dir().join("bone.csv");
    std::fs::write(&data, text).unwrap();
    let c = calibrate(&scenario, &data);
    for (p, (key, want)) in c["parameters"].as_array().unwrap().iter().zip(truth) {
        assert_eq!(p["key"], key);
        let got = p["value"].as_f64().unwrap();
        assert!(
            (got / want - 1.0).abs() < 1e-4,
            "{key} = {got}, made with {want}"
        );
    }
    // The implanted ear has no such quantity: bad input, named.
    let (_, err, code) = rwsim(&[
        "calibrate",
        scenario.to_str().unwrap(),
        "--data",
        data.to_str().unwrap(),
        "--set",
        "configuration=\"implanted\"",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("stapes_velocity_per_pressure_m_per_s_per_pa"),
        "{err}"
    );
}
