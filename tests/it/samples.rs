//! The shipped sample inputs (`samples/`): small, labelled synthetic, made by their script
//! (which gives the same files again), and what the commands recover from them is the known
//! truth they were made from: Table 1 of the paper for `fit-kelvin`, the prescribed rigid-body
//! motion for `reconstruct`.

use crate::common;

use common::rwsim;
use rwsim::reference::table1;
use std::path::Path;

const SAMPLES: [&str; 4] = [
    "indentation.csv",
    "points.csv",
    "motion.csv",
    "g_act_measured.csv",
];

fn samples() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("samples")
}

#[test]
fn the_samples_are_small_synthetic_and_remade_by_their_script() {
    let mut total = 0;
    for name in SAMPLES {
        let text = std::fs::read_to_string(samples().join(name)).unwrap();
        total += text.len();
        assert!(
            text.starts_with("# SYNTHETIC sample data"),
            "{name}: its header says it is synthetic"
        );
    }
    assert!(total < 200_000, "{total} bytes");
    // The script remakes them byte for byte (it needs only Python's standard library).
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("samples");
    let python = common::python_with("the_samples_are_remade_by_their_script", &[])
        .expect("no packages needed");
    let status = std::process::Command::new(&python)
        .arg(samples().join("make_samples.py"))
        .args(["--out", out.to_str().unwrap()])
        .stdout(std::process::Stdio::null())
        .status()
        .unwrap_or_else(|e| panic!("{}: {e} (Python 3 is a prerequisite)", python.display()));
    assert!(status.success());
    // The calibration sample is made by rwsim itself.
    let status = std::process::Command::new(&python)
        .arg(samples().join("make_calibration_sample.py"))
        .args(["--rwsim", env!("CARGO_BIN_EXE_rwsim")])
        .args(["--out", out.join("g_act_measured.csv").to_str().unwrap()])
        .stdout(std::process::Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());
    for name in SAMPLES {
        assert_eq!(
            std::fs::read(out.join(name)).unwrap(),
            std::fs::read(samples().join(name)).unwrap(),
            "{name}: the committed file is what the script makes"
        );
    }
}

#[test]
fn fit_kelvin_gives_table_1_back_from_the_sample_record() {
    let (stdout, err, code) = rwsim(&["fit-kelvin", "samples/indentation.csv", "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let steps = v["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 6);
    for (k, s) in steps.iter().enumerate() {
        for (key, want) in [
            ("c1_n_per_m", table1::C1_N_PER_M[k]),
            ("c2_n_per_m", table1::C2_N_PER_M[k]),
            ("d2_ns_per_m", table1::D2_NS_PER_M[k]),
        ] {
            let got = s[key].as_f64().unwrap();
            assert!(
                (got / want - 1.0).abs() < 0.02,
                "step {}: {key} {got} vs Table 1 {want}",
                k + 1
            );
        }
        let y = s["y_m"].as_f64().unwrap();
        let want_y = (k + 1) as f64 * table1::STEP_DISPLACEMENT_M;
        assert!((y - want_y).abs() < 0.2e-6, "step {}: y {y}", k + 1);
    }
}

#[test]
fn reconstruct_gives_the_prescribed_motion_back_from_the_sample_points() {
    let (stdout, err, code) = rwsim(&[
        "reconstruct",
        "--geometry",
        "samples/points.csv",
        "samples/motion.csv",
        "--json",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let samples = v["samples"].as_array().unwrap();
    assert_eq!(samples.len(), 100);
    let w = 2.0 * std::f64::consts::PI * 1000.0;
    for s in samples {
        let t = s["t_s"].as_f64().unwrap();
        let u: Vec<f64> = s["u"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        // What make_samples.py prescribes.
        let (a, b) = ((w * t).sin(), (w * t + 0.3).sin());
        let want = [20e-9 * a, 500e-9 * a, 10e-9 * a, 50e-6 * b, 0.0, 200e-6 * b];
        // 0.5 nm of noise on markers about 1 mm apart: about 1 nm and 2 urad.
        for (i, (g, e)) in u.iter().zip(want).enumerate() {
            let tol = if i < 3 { 3e-9 } else { 5e-6 };
            assert!((g - e).abs() < tol, "t = {t}: u[{i}] = {g} vs {e}");
        }
        assert!(s["residual_m"].as_f64().unwrap() < 2e-9);
    }
}

#[test]
fn calibrate_gives_the_keys_of_the_sample_back_within_three_standard_errors() {
    let (stdout, err, code) = rwsim(&[
        "calibrate",
        "scenarios/calibrate.toml",
        "--data",
        "samples/g_act_measured.csv",
        "--json",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    // The values samples/make_calibration_sample.py made the data with.
    let truth = [
        ("annular_ligament.stiffness_n_per_m", 1600.0),
        ("actuator.c_i_n_per_m", 300.0),
        ("ear.c_tm_n_per_m", 450.0),
    ];
    for (p, (key, t)) in v["parameters"].as_array().unwrap().iter().zip(truth) {
        assert_eq!(p["key"], key);
        let (x, se) = (
            p["value"].as_f64().unwrap(),
            p["std_error"].as_f64().unwrap(),
        );
        assert!((x - t).abs() < 3.0 * se, "{key}: {x} +- {se} vs {t}");
    }
}
