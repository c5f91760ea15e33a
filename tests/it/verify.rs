//! `rwsim verify` and `rwsim diff`: recordings as their own regression tests (issue 15).
//! The references of these tests are made here, then edited into valid files that say
//! something else than their run produced; verify must notice and say what.

use crate::common;
use common::{rewrite_recording, rwsim};
use std::path::{Path, PathBuf};

/// A short lift-off run: 1 mN, 1 kHz, a fixed amplitude of 1.3 mN (about 1.2 F_e,ad = 1.2 F_p/|G_F|).
const SCENARIO: &str = "description = \"verify test\"\npreload_n = 1e-3\n\
[excitation]\nfrequency_hz = 1000.0\namplitude_n = 0.0013\nramp_periods = 10\nperiods = 10\n\
[transient]\nsamples_per_period = 10\n";

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("verify")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Records [`SCENARIO`] (written beside `out`) with the `--set` arguments `extra` to `out`.
fn record(out: &Path, extra: &[&str]) {
    let scenario = out.with_file_name("scenario.toml");
    std::fs::write(&scenario, SCENARIO).unwrap();
    let mut args = vec!["run", scenario.to_str().unwrap()];
    args.extend(extra);
    args.extend(["--out", out.to_str().unwrap()]);
    let (_, err, code) = rwsim(&args);
    assert_eq!(code, Some(0), "{err}");
}

#[test]
fn a_fresh_recording_verifies_and_diffs_clean_against_itself() {
    let d = dir("clean");
    let a = d.join("a.mcap");
    record(&a, &[]);
    let (out, err, code) = rwsim(&["verify", a.to_str().unwrap(), "--samples"]);
    assert_eq!(code, Some(0), "{out}{err}");
    assert!(out.contains("MATCHES"), "{out}");
    let (out, err, code) = rwsim(&["diff", a.to_str().unwrap(), a.to_str().unwrap(), "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let c = &v["comparison"];
    assert_eq!(c["matches"], true);
    assert_eq!(c["max_time_shift_s"], 0.0);
    assert!(
        c["missing"].as_array().unwrap().is_empty() && c["added"].as_array().unwrap().is_empty()
    );
    assert!(c["matched"].as_u64().unwrap() > 10, "{c}");
}

#[test]
fn a_preload_changed_by_a_tenth_of_a_percent_fails_and_names_the_moved_lift_off() {
    let d = dir("preload");
    let (a, b) = (d.join("a.mcap"), d.join("b.mcap"));
    record(&a, &[]);
    record(&b, &["--set", "preload_n=0.001001"]);
    // diff: the first lift-off moved, and by how much.
    let (out, _, code) = rwsim(&["diff", a.to_str().unwrap(), b.to_str().unwrap(), "--json"]);
    assert_eq!(code, Some(1), "{out}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let c = &v["comparison"];
    let first = c["first_difference"].as_str().unwrap();
    assert!(first.starts_with("lift_off at rwm"), "{first}");
    let moved = &c["moved"][0];
    assert_eq!(moved["reference"]["kind"], "lift_off");
    let shift = moved["shift_s"].as_f64().unwrap();
    // A higher preload holds the housing longer: the lift-off comes later, by more than the
    // 1 ns tolerance.
    assert!(shift > 1e-9, "{shift}");
    // verify: b's events under a's arguments (the metadata edited) are not what a rerun gives.
    let a_args = rwsim::analysis::verify::provenance(
        &rwsim::record::inspect::inspect("a", &std::fs::read(&a).unwrap()).unwrap(),
    )
    .unwrap()
    .set_args;
    let edited = d.join("b_as_a.mcap");
    rewrite_recording(
        &b,
        &edited,
        |_, _| true,
        |m| {
            m.insert("set_args".into(), serde_json::to_string(&a_args).unwrap());
        },
    );
    let (out, _, code) = rwsim(&["verify", edited.to_str().unwrap()]);
    assert_eq!(code, Some(1), "{out}");
    assert!(
        out.contains("DIFFERS") && out.contains("first difference: lift_off at rwm"),
        "{out}"
    );
    assert!(out.contains("moved to"), "{out}");
}

#[test]
fn a_reference_with_a_lift_off_removed_fails_naming_the_missing_event_and_junit_says_so() {
    let d = dir("edited");
    let a = d.join("a.mcap");
    record(&a, &[]);
    let mut removed = None;
    let edited = d.join("edited.mcap");
    rewrite_recording(
        &a,
        &edited,
        |topic, v| {
            let drop = topic == "/events" && v["kind"] == "lift_off" && removed.is_none();
            if drop {
                removed = v["t_s"].as_f64();
            }
            !drop
        },
        |_| {},
    );
    let t = removed.expect("the run lifts off");
    let junit = d.join("report.xml");
    let (out, _, code) = rwsim(&[
        "verify",
        a.to_str().unwrap(),
        edited.to_str().unwrap(),
        "--junit",
        junit.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(1), "{out}");
    assert!(
        out.contains(&format!(
            "first difference: lift_off at rwm at t = {t:.9} s was added"
        )),
        "{out}"
    );
    // JUnit: two test cases, one failure naming the event.
    let xml = std::fs::read_to_string(&junit).unwrap();
    let doc = roxmltree::Document::parse(&xml).expect("JUnit XML parses");
    let cases: Vec<_> = doc
        .descendants()
        .filter(|n| n.has_tag_name("testcase"))
        .collect();
    assert_eq!(cases.len(), 2);
    assert!(cases
        .iter()
        .all(|c| c.attribute("classname") == Some("rwsim.verify")));
    let failures: Vec<_> = doc
        .descendants()
        .filter(|n| n.has_tag_name("failure"))
        .collect();
    assert_eq!(failures.len(), 1);
    assert!(failures[0]
        .attribute("message")
        .unwrap()
        .contains("lift_off"));
    let suite = doc
        .descendants()
        .find(|n| n.has_tag_name("testsuite"))
        .unwrap();
    assert_eq!(suite.attribute("tests"), Some("2"));
    assert_eq!(suite.attribute("failures"), Some("1"));
}

#[test]
fn bless_rewrites_a_differing_reference_and_it_then_verifies() {
    let d = dir("bless");
    let a = d.join("a.mcap");
    record(&a, &[]);
    let edited = d.join("edited.mcap");
    rewrite_recording(
        &a,
        &edited,
        |topic, v| !(topic == "/events" && v["kind"] == "impact"),
        |_| {},
    );
    let (out, _, code) = rwsim(&["verify", "--bless", d.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{out}");
    assert!(
        out.contains("blessed:") && out.contains("edited.mcap"),
        "{out}"
    );
    let (out, _, code) = rwsim(&["verify", d.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{out}");
}

#[test]
fn truncated_foreign_and_damaged_references_are_unusable_with_the_reason() {
    let d = dir("unusable");
    let a = d.join("a.mcap");
    record(&a, &[]);
    let bytes = std::fs::read(&a).unwrap();
    let truncated = d.join("truncated.mcap");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    let foreign = d.join("foreign.mcap");
    std::fs::write(&foreign, "not a recording\n").unwrap();
    let bare = d.join("bare.mcap");
    rewrite_recording(&a, &bare, |_, _| true, |m| m.clear());
    // A chunk whose uncompressed size field is damaged (readers would allocate what it says).
    let mut b = bytes.clone();
    let mut pos = 8;
    while b[pos] != 0x06 {
        pos += 9 + u64::from_le_bytes(b[pos + 1..pos + 9].try_into().unwrap()) as usize;
    }
    b[pos + 9 + 16..pos + 9 + 24].copy_from_slice(&u64::MAX.to_le_bytes());
    let damaged = d.join("damaged.mcap");
    std::fs::write(&damaged, &b).unwrap();
    let old = d.join("old.mcap");
    rewrite_recording(
        &a,
        &old,
        |_, _| true,
        |m| {
            m.remove("job");
        },
    );
    for (file, reason) in [
        (&truncated, "truncated"),
        (&foreign, "not an MCAP file"),
        (&bare, "not an rwsim recording"),
        (&damaged, "damaged at byte"),
        (&old, "regenerate it"),
    ] {
        let (out, err, code) = rwsim(&["verify", file.to_str().unwrap()]);
        assert_eq!(code, Some(2), "{}: {out}{err}", file.display());
        assert!(
            err.contains(reason) && err.contains(file.to_str().unwrap()),
            "{err}"
        );
        assert!(!err.contains("panicked"));
    }
    let (_, err, code) = rwsim(&["diff", a.to_str().unwrap(), truncated.to_str().unwrap()]);
    assert_eq!(code, Some(2), "{err}");
}
