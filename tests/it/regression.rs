//! Regression of lift-off detection against the reference recordings in `recordings/`, through
//! the same mechanism users have (`rwsim verify`): each reference is rerun from the scenario
//! and `--set` arguments it carries, and its events (kind, contact, time within 1 ns,
//! velocities), summary fields and samples are compared with the stored ones.
//! `recordings/regenerate.sh` (or `rwsim verify --bless recordings/`) remakes them after a
//! deliberate change of the engine's results.

use crate::common;
use common::rwsim;
use std::path::Path;

/// The references listed in `recordings/references.txt`.
fn listed() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings");
    let list = std::fs::read_to_string(root.join("references.txt")).unwrap();
    let mut names: Vec<String> = list
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .collect();
    names.sort();
    names
}

#[test]
fn the_reference_recordings_verify() {
    let files: Vec<String> = listed().iter().map(|n| format!("recordings/{n}")).collect();
    let mut args = vec!["verify", "--samples", "--json"];
    args.extend(files.iter().map(String::as_str));
    let (out, err, code) = rwsim(&args);
    assert_eq!(code, Some(0), "{out}{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let verdicts = v["verdicts"].as_array().unwrap();
    assert_eq!(verdicts.len(), 3, "{out}");
    for verdict in verdicts {
        let c = &verdict["comparison"];
        assert_eq!(c["matches"], true, "{verdict}");
        let [n_ref, n_new] = [0, 1].map(|k| c["event_counts"][k].as_u64().unwrap());
        assert!(n_ref > 30, "a reference with few events: {verdict}");
        assert_eq!(c["matched"].as_u64().unwrap(), n_ref.max(n_new));
        assert!(!c["samples"].as_array().unwrap().is_empty());
    }
}

/// Every shipped reference (`ref_*.mcap`; a user's own runs also land in `recordings/`) is
/// listed, so that regenerate.sh remakes it.
#[test]
fn every_reference_is_listed_for_regeneration() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings");
    let mut present: Vec<String> = std::fs::read_dir(&root)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("ref_") && n.ends_with(".mcap"))
        .collect();
    present.sort();
    assert_eq!(listed(), present);
}
