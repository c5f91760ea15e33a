//! `rwsim creep` through the real binary: the JSON contract, Fig. 12b (the stiff suspension
//! loses much of the preload, the compliant one almost none), and a burst that lifts off only
//! once the preload has crept away.

use crate::common;
use common::rwsim;

#[test]
fn creep_json_reports_the_probes_and_the_burst_finds_the_lost_preload() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli_creep");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("creep.mcap");
    let (stdout, err, code) = rwsim(&[
        "creep",
        "scenarios/creep.toml",
        "--set",
        "creep.burst_fraction_of_initial_fe_ad=0.95",
        "--set",
        "creep.frequencies_hz=[1000]",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let cases = v["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 2);
    for c in cases {
        for k in [
            "label",
            "preload_n",
            "c_su_n_per_m",
            "probes",
            "contact_force_start_n",
            "contact_force_end_n",
            "drop_percent",
        ] {
            assert!(!c[k].is_null(), "{k}");
        }
        let probes = c["probes"].as_array().unwrap();
        for p in probes {
            for k in ["t_s", "contact_force_n", "y_cf_m", "f1_hz", "lift_off"] {
                assert!(!p[k].is_null(), "{k} in {p}");
            }
            assert!(p["fe_ad_n"]["1000"].as_f64().unwrap() > 0.0);
            assert!(p["l_eq_max_db"]["1000"].as_f64().unwrap() > 100.0);
        }
        // The burst at 0.95 of the initial F_e,ad never lifts off at t = 0.
        assert_eq!(probes[0]["lift_off"], false);
        let recording = c["recording"].as_str().unwrap();
        assert!(std::path::Path::new(recording).exists());
    }
    let (stiff, soft) = (&cases[0], &cases[1]);
    assert_eq!(stiff["c_su_n_per_m"], 1000.0);
    assert!(stiff["drop_percent"].as_f64().unwrap() > 10.0);
    assert!(soft["drop_percent"].as_f64().unwrap() < 1.0);
    // Stiff: the preload creeps below what the burst needs; compliant: it never does.
    let last = |c: &serde_json::Value| c["probes"].as_array().unwrap().last().unwrap().clone();
    assert_eq!(last(stiff)["lift_off"], true);
    assert_eq!(last(soft)["lift_off"], false);
}
