//! `rwsim check` through the real binary: the shipped scenarios pass; loose tolerances fail
//! with exit code 1 and a FAIL row; a scenario without applicable checks is an error.

mod common;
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
    let (_, err, code) = rwsim(&["check", "scenarios/forward.toml"]);
    assert_eq!(code, Some(1));
    assert!(err.contains("no check applies"), "{err}");
}
