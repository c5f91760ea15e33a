//! `rwsim run` through the real binary: the JSON summary, the recording read back with the mcap
//! crate, and determinism.

use crate::common;
use common::rwsim;
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli_run");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn default_run_lifts_off_and_its_recording_matches_the_summary() {
    let out = tmp("default.mcap");
    let (stdout, err, code) = rwsim(&["run", "--json", "--out", out.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let c = &v["cases"][0];
    assert_eq!(c["lift_off"], true);
    let first = c["first_lift_off_s"].as_f64().unwrap();
    // The ramp ends at 30 ms; at 1.1 F_e,ad the envelope reaches F_e,ad (sin^2 = 1/1.1) before that.
    let onset = 0.030 / std::f64::consts::FRAC_PI_2 * (1.0f64 / 1.1).sqrt().asin();
    assert!(
        first > onset - 1e-3 && first < 0.031,
        "first lift-off at {first} s, envelope onset {onset} s"
    );
    assert!(c["min_contact_force_n"].as_f64().unwrap() >= 0.0);
    assert!(c["max_gap_m"].as_f64().unwrap() > 0.0);
    assert!((c["contact_force_start_n"].as_f64().unwrap() - 1e-3).abs() < 1e-9);
    for k in ["t_end_s", "steps", "recording", "events"] {
        assert!(!c[k].is_null(), "{k}");
    }
    // Read the recording back.
    let bytes = std::fs::read(&out).unwrap();
    let mut counts = std::collections::BTreeMap::<String, usize>::new();
    let mut event_times = Vec::new();
    let mut last_state_ns = 0;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        *counts.entry(m.channel.topic.clone()).or_default() += 1;
        if m.channel.topic == "/state" {
            last_state_ns = last_state_ns.max(m.log_time);
        }
        if m.channel.topic == "/events" {
            let e: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            event_times.push(e["t_s"].as_f64().unwrap());
            assert_eq!(
                m.log_time,
                (e["t_s"].as_f64().unwrap() * 1e9).round() as u64
            );
        }
    }
    // The recording reaches the end of the run: its last sample is at t_end (120 ms).
    let t_end_ns = (c["t_end_s"].as_f64().unwrap() * 1e9).round() as u64;
    assert_eq!(t_end_ns, 120_000_000);
    assert_eq!(last_state_ns, t_end_ns);
    let events = c["events"].as_array().unwrap();
    assert_eq!(counts["/events"], events.len());
    for (a, b) in event_times.iter().zip(events) {
        assert_eq!(*a, b["t_s"].as_f64().unwrap());
    }
    assert_eq!(counts["/summary"], 1);
    assert_eq!(counts["/state"], counts["/contact"]);
    // 20 samples per period over 120 periods (2400 or 2401 with the end point), plus one at
    // every mode switch (each lift-off and each impact).
    let switches = events
        .iter()
        .filter(|e| e["kind"] == "lift_off" || e["kind"] == "impact")
        .count();
    let fixed = counts["/state"] - switches;
    assert!(
        fixed == 2400 || fixed == 2401,
        "{} samples, {switches} switches",
        counts["/state"]
    );
}

#[test]
fn two_runs_give_byte_identical_recordings() {
    // The same path twice: the summary names its recording, so the path is part of the bytes.
    let p = tmp("twice.mcap");
    let mut files = Vec::new();
    for _ in 0..2 {
        let (_, err, code) = rwsim(&[
            "run",
            "scenarios/liftoff.toml",
            "--set",
            "excitation.periods=10",
            "--out",
            p.to_str().unwrap(),
        ]);
        assert_eq!(code, Some(0), "{err}");
        files.push(std::fs::read(&p).unwrap());
    }
    assert!(files[0] == files[1], "the two recordings differ");
}

/// The time-domain jobs on a frequency-domain-only configuration: bad input (exit 2), said
/// once, naming the file, the case and the key.
#[test]
fn unsupported_configurations_are_refused_clearly() {
    let out = tmp("x.mcap");
    for job in [
        vec![
            "run",
            "scenarios/actuator.toml",
            "--out",
            out.to_str().unwrap(),
        ],
        vec!["liftoff", "scenarios/forward.toml"],
        vec!["creep", "scenarios/actuator.toml"],
    ] {
        let (stdout, err, code) = rwsim(&job);
        assert_eq!(code, Some(2), "{job:?}: {err}");
        assert!(stdout.is_empty());
        assert_eq!(err.lines().count(), 1, "said once: {err}");
        for part in ["scenarios/", "key `configuration`", "needs \"implanted\""] {
            assert!(err.contains(part), "{job:?}: {err}");
        }
    }
}
