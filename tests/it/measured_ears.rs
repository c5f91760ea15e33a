//! The model against measured ears (issue 36): the shipped calibration data are the bones'
//! geometric mean and mean phase (made in Python, read back in Rust); `rwsim check` reports
//! the measured ear inside the bones' widened range at no fewer bands than docs/MODEL.md
//! states, with the model values that `rwsim freq` gives at the same frequencies; and the
//! shipped measured ear is what `rwsim calibrate` fits to the shipped data.

use crate::common;
use common::rwsim;
use rwsim::measure::temporal_bones;
use serde_json::Value;

fn repo(path: &str) -> String {
    std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path)).unwrap()
}

#[test]
fn the_fit_data_are_the_bones_geometric_mean_and_mean_unwrapped_phase() {
    // samples/measured-ears/stapes_velocity_geomean.csv is made by make_fit_data.py from the
    // published rows: a second reading of the same file, in another language.
    let text = repo("samples/measured-ears/stapes_velocity_geomean.csv");
    let rows: Vec<Vec<f64>> = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 48);
    let bones = temporal_bones::shipped();
    for r in &rows {
        let c = temporal_bones::corridor(&bones, r[0]).unwrap();
        assert!(
            (c.geometric_mean / r[1] - 1.0).abs() < 2e-6,
            "{} Hz: {} against {}",
            r[0],
            c.geometric_mean,
            r[1]
        );
        assert!((c.mean_phase_deg - r[2]).abs() < 1e-3, "{} Hz", r[0]);
    }
    // Where the bones are stiffness-controlled the velocity leads by about a quarter cycle.
    let at_200 = rows.iter().find(|r| r[0] > 200.0).unwrap();
    assert!((60.0..120.0).contains(&at_200[2]), "{at_200:?}");
}

/// "inside in N of 20 bands" in docs/MODEL.md's paragraph on `ear` ("The reference ear" or
/// "The measured ear").
fn stated_inside(ear: &str) -> usize {
    let doc = repo("docs/MODEL.md")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    let para = &doc[doc.find(&format!("**{ear}**")).unwrap()..];
    let at = para.find("inside in ").unwrap() + "inside in ".len();
    let rest = &para[at..];
    assert!(rest[..20].contains("of 20 bands"), "{}", &rest[..30]);
    rest.split(' ').next().unwrap().parse().unwrap()
}

#[test]
fn the_measured_ear_lies_inside_the_bones_range_at_no_fewer_bands_than_the_docs_state() {
    let (out, err, code) = rwsim(&["check", "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let m = &v["measured_ears"];
    assert_eq!(m["widening"], 2.0);
    let ears = m["ears"].as_array().unwrap();
    let ear = |label: &str| ears.iter().find(|e| e["case"] == label).unwrap();
    let (reference, measured) = (ear("reference ear"), ear("measured ear"));
    for e in [reference, measured] {
        let bands = e["bands"].as_array().unwrap();
        assert_eq!(bands.len(), 20, "third octaves 100 Hz to 8 kHz");
        let inside = bands.iter().filter(|b| b["inside"] == true).count();
        assert_eq!(e["inside"].as_u64().unwrap() as usize, inside);
        // Each band's verdict agrees with its numbers.
        for b in bands {
            let (x, lo, hi) = (
                b["model_m_per_s_per_pa"].as_f64().unwrap(),
                b["low_m_per_s_per_pa"].as_f64().unwrap(),
                b["high_m_per_s_per_pa"].as_f64().unwrap(),
            );
            assert_eq!(b["inside"] == true, lo <= x && x <= hi, "{b}");
        }
    }
    let count = |e: &Value| e["inside"].as_u64().unwrap() as usize;
    assert!(
        count(measured) >= stated_inside("The measured ear"),
        "{}",
        measured["inside"]
    );
    // The reference ear is the default: a change of its count is a change of the model.
    assert_eq!(count(reference), stated_inside("The reference ear"));
    // The reference ear falls away above 3.5 kHz, below the bones' range.
    let top = reference["bands"].as_array().unwrap().last().unwrap();
    assert!(top["deviation_db"].as_f64().unwrap() < -10.0, "{top}");
    assert!(count(measured) > count(reference));
}

#[test]
fn the_check_compares_the_same_quantity_that_freq_reports() {
    let (out, _, code) = rwsim(&["check", "scenarios/measured-ear.toml", "--json"]);
    assert_eq!(code, Some(0));
    let v: Value = serde_json::from_str(&out).unwrap();
    let bands = v["measured_ears"]["ears"][0]["bands"]
        .as_array()
        .unwrap()
        .clone();
    let list: Vec<String> = bands
        .iter()
        .map(|b| format!("{:e}", b["band_hz"].as_f64().unwrap()))
        .collect();
    let set = format!("frequencies.list_hz=[{}]", list.join(", "));
    let (out, err, code) = rwsim(&[
        "freq",
        "scenarios/measured-ear.toml",
        "--json",
        "--set",
        &set,
    ]);
    assert_eq!(code, Some(0), "{err}");
    let f: Value = serde_json::from_str(&out).unwrap();
    let case = &f["cases"][0];
    for (k, b) in bands.iter().enumerate() {
        let mag = case["stapes_velocity_per_pressure_m_per_s_per_pa"][k]
            .as_f64()
            .unwrap();
        let ph = case["stapes_velocity_per_pressure_phase_deg"][k]
            .as_f64()
            .unwrap();
        assert!(
            (b["model_m_per_s_per_pa"].as_f64().unwrap() / mag - 1.0).abs() < 1e-12,
            "{b}"
        );
        assert!((b["model_phase_deg"].as_f64().unwrap() - ph).abs() < 1e-9);
    }
}

#[test]
fn the_shipped_measured_ear_is_what_calibrate_fits_to_the_shipped_data() {
    let (out, err, code) = rwsim(&[
        "calibrate",
        "scenarios/measured-ear.toml",
        "--data",
        "samples/measured-ears/stapes_velocity_geomean.csv",
        "--json",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let text = repo("scenarios/measured-ear.toml");
    let doc: toml::Table = toml::from_str(&text).unwrap();
    let ear = doc["ear"].as_table().unwrap();
    let params = v["parameters"].as_array().unwrap();
    assert_eq!(params.len(), ear.len(), "every fitted key is in [ear]");
    for p in params {
        let key = p["key"].as_str().unwrap();
        let shipped = ear[key.strip_prefix("ear.").unwrap()]
            .as_float()
            .unwrap_or_else(|| ear[key.strip_prefix("ear.").unwrap()].as_integer().unwrap() as f64);
        let fitted = p["value"].as_f64().unwrap();
        assert!(
            (fitted / shipped - 1.0).abs() < 1e-3,
            "{key}: {fitted} against {shipped}"
        );
        assert_eq!(p["at_bound"], false, "{key}");
    }
    // The comment states the residuals the fit gives.
    let stated = text
        .split("RMS residual ")
        .nth(1)
        .and_then(|r| r.split(" dB").next())
        .unwrap()
        .parse::<f64>()
        .unwrap();
    assert!(
        (v["residual_rms_db"].as_f64().unwrap() - stated).abs() < 0.006,
        "{stated}"
    );
}
