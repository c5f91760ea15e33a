//! `rwsim check` through the real binary: the shipped scenarios pass; loose tolerances fail
//! with exit code 1 and a FAIL row; a scenario without applicable checks says so (a forward one
//! gets its ears against the measured bones); every
//! shipped scenario passes its own check, with the nonlinear onsets as documented departures.

use crate::common;
use common::rwsim;

#[test]
fn the_shipped_scenarios_pass_every_check() {
    let (stdout, err, code) = rwsim(&["check", "--json"]);
    assert_eq!(code, Some(0), "{err}\n{stdout}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let rows = v["checks"].as_array().unwrap();
    // liftoff and hammering: 3 small-signal, onset, convergence each; creep: 2 cases.
    assert_eq!(rows.len(), 12);
    assert!(rows.iter().all(|r| r["pass"] == true));
    let kinds = ["small-signal", "lift-off onset", "event times", "creep"];
    for k in kinds {
        assert!(
            rows.iter()
                .any(|r| r["check"].as_str().unwrap().contains(k)),
            "{k}"
        );
    }
}

#[test]
fn a_loose_tolerance_fails_the_convergence_check() {
    let (stdout, err, code) = rwsim(&[
        "check",
        "scenarios/liftoff.toml",
        "--set",
        "transient.rtol=1e-4",
        "--set",
        "transient.atol_m=1e-11",
    ]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        stdout.contains("FAIL") && err.contains("checks failed"),
        "{stdout}\n{err}"
    );
    let (out, err, code) = rwsim(&["check", "scenarios/forward.toml"]);
    assert_eq!(code, Some(0), "nothing to check is no failure: {err}");
    assert!(err.contains("no time-domain check applies"), "{err}");
    // Its ears are compared with the measured bones instead, as a report.
    assert!(
        out.contains("Against measured ears") && out.contains("forward.toml otosclerosis"),
        "{out}"
    );
    let (out, err, code) = rwsim(&["check", "scenarios/actuator.toml"]);
    assert_eq!(code, Some(0));
    assert!(
        out.is_empty() && err.contains("no check applies"),
        "{out}\n{err}"
    );
}

#[test]
fn every_shipped_scenario_passes_its_own_check() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    names.sort();
    assert!(names.len() >= 8);
    let mut departures = 0;
    for name in names {
        let path = format!("scenarios/{name}");
        let (stdout, err, code) = rwsim(&["check", &path, "--json"]);
        assert_eq!(code, Some(0), "{name}: {err}");
        if stdout.is_empty() {
            continue; // nothing applies (forward, actuator)
        }
        let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        for r in v["checks"].as_array().unwrap() {
            assert_eq!(r["pass"], true, "{name}: {r}");
            if let Some(d) = r["departure"].as_str() {
                departures += 1;
                // A departure is an onset (or the run that would show it) and says why.
                assert!(
                    d.contains("nonlinear") || d.contains("validity"),
                    "{name}: {d}"
                );
            } else if r["check"].as_str().unwrap().contains("onset") {
                // In the linear regime the onset holds to 3 % of F_e,ad.
                let ratio = r["found"].as_f64().unwrap() / r["expected"].as_f64().unwrap();
                assert!((ratio - 1.0).abs() <= 0.03, "{name}: {r}");
            }
        }
    }
    // preload.toml at 10-50 mN, layer.toml and suspension.toml near the resonance.
    assert!(departures >= 10, "{departures}");
}
