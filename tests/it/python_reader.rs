//! The recording read back by an independent reader, the PyPI `mcap` package (issue 3, 8f):
//! message counts and event times must be those of `rwsim run --json`. `./test` installs the
//! package into its virtual environment; without it the check is skipped and says so
//! ([`common::python_with`]), and under `./test --strict` (CI) that is a failure.

use crate::common;
use common::{python_with, rwsim};
use std::path::Path;

#[test]
fn the_python_mcap_reader_sees_what_the_summary_says() {
    let Some(python) = python_with(
        "the_python_mcap_reader_sees_what_the_summary_says",
        &[("mcap", "mcap")],
    ) else {
        return;
    };
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("python_reader");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("hammering.mcap");
    let (stdout, err, code) = rwsim(&[
        "run",
        "scenarios/hammering.toml",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let run: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let case = &run["cases"][0];
    let v = common::python_json(&python, "read_mcap.py", &out);
    let events = case["events"].as_array().unwrap();
    let seen = v["events"].as_array().unwrap();
    assert_eq!(seen.len(), events.len());
    for (a, b) in seen.iter().zip(events) {
        assert_eq!(a["t_s"], b["t_s"]);
        assert_eq!(a["kind"], b["kind"]);
        let ns = (b["t_s"].as_f64().unwrap() * 1e9).round() as u64;
        assert_eq!(a["log_time"].as_u64().unwrap(), ns);
    }
    // Hammering reaches both contacts.
    assert!(events.iter().any(|e| e["contact"] == "niche_wall"));
    let counts = &v["counts"];
    assert_eq!(counts["/events"].as_u64().unwrap() as usize, events.len());
    assert_eq!(counts["/summary"], 1);
    assert_eq!(counts["/state"], counts["/contact"]);
    assert_eq!(counts["/state"], counts["/excitation"]);
    assert_eq!(v["summary"]["steps"], case["steps"]);
    assert_eq!(v["attachments"][0], "scenario.toml");
    assert!(v["metadata"]["rwsim"]["solver"]
        .as_str()
        .unwrap()
        .contains("bdf"));
}

/// Every message of a recording validates against its channel's schema (the PyPI
/// `jsonschema`), and `/log` carries Foxglove's official `foxglove.Log` schema, byte for byte
/// as `@foxglove/schemas` exports it, with one message per event.
#[test]
fn every_message_validates_against_its_schema_and_log_is_foxglove_log() {
    let Some(python) = python_with(
        "every_message_validates_against_its_schema_and_log_is_foxglove_log",
        &[
            ("mcap", "mcap"),
            ("jsonschema", "jsonschema"),
            ("mcap-protobuf-support", "mcap_protobuf"),
        ],
    ) else {
        return;
    };
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("python_reader");
    std::fs::create_dir_all(&dir).unwrap();
    for (name, args, summary) in [
        (
            "hammering",
            vec!["run", "scenarios/hammering.toml"],
            "rwsim.RunSummary",
        ),
        (
            "niche",
            vec!["run", "--set", "excitation.amplitude_fraction_of_fe_ad=900"],
            "rwsim.FailedSummary",
        ),
        (
            "scene",
            vec![
                "run",
                "--set",
                "recording.scene=true",
                "--set",
                "recording.start_time_unix_s=1765800000",
                "--set",
                "excitation.periods=10",
            ],
            "rwsim.RunSummary",
        ),
        (
            // An audio run with lift-offs: its summary carries the audio report.
            "audio",
            vec![
                "run",
                "scenarios/audio-speech.toml",
                "--set",
                "excitation.duration_s=0.5",
                "--set",
                "excitation.level_db_spl=112",
            ],
            "rwsim.RunSummary",
        ),
        (
            "creep",
            vec![
                "creep",
                "scenarios/creep.toml",
                "--set",
                "excitation.duration_s=1",
                "--set",
                "creep.burst_fraction_of_initial_fe_ad=1.2",
            ],
            "rwsim.CreepSummary",
        ),
    ] {
        let out = dir.join(format!("{name}-validate.mcap"));
        let mut a = args.clone();
        a.extend(["--out", out.to_str().unwrap()]);
        let _ = rwsim(&a);
        // Several cases: the first case's label is appended to the file name.
        let out = match name {
            "creep" => dir.join("creep-validate-c_su___1000_n_m.mcap"),
            _ => out,
        };
        let v = common::python_json(&python, "validate_mcap.py", &out);
        assert!(v["errors"].as_array().unwrap().is_empty(), "{name}: {v}");
        let topics = &v["topics"];
        assert_eq!(topics["/summary"]["schema"], summary, "{name}");
        assert_eq!(topics["/summary"]["messages"], 1, "{name}");
        if name == "creep" {
            // A hold has no events, so neither /events nor /log has messages.
            assert!(topics["/state"]["messages"].as_u64().unwrap() > 10, "{v}");
            continue;
        }
        assert_eq!(topics["/log"]["schema"], "foxglove.Log");
        for t in ["/state", "/contact", "/excitation"] {
            assert_eq!(topics[t]["encoding"], "protobuf", "{name} {t}");
        }
        if name == "scene" {
            assert_eq!(topics["/scene"]["schema"], "foxglove.SceneUpdate");
            assert_eq!(topics["/scene"]["encoding"], "protobuf");
            assert!(topics["/scene"]["messages"].as_u64().unwrap() > 100, "{v}");
        }
        assert_eq!(
            topics["/log"]["messages"], topics["/events"]["messages"],
            "{name}"
        );
        let levels = v["log_levels"].as_array().unwrap();
        assert!(levels.contains(&2.into()), "{name}: {levels:?}");
        if name == "niche" {
            assert!(
                levels.contains(&4.into()),
                "the error is an ERROR: {levels:?}"
            );
        }
    }
    // The schema in the recording is the vendored official file.
    let bytes = std::fs::read(dir.join("hammering-validate.mcap")).unwrap();
    let official =
        std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/record/foxglove/Log.json"))
            .unwrap();
    let stream = mcap::MessageStream::new(&bytes).unwrap();
    let log_schema = stream
        .map(|m| m.unwrap())
        .find(|m| m.channel.topic == "/log")
        .and_then(|m| m.channel.schema.clone())
        .unwrap();
    assert_eq!(log_schema.data.as_ref(), official.as_slice());
}

/// The protobuf recording of a run, decoded by the PyPI `mcap-protobuf-support` and Google's
/// `protobuf`, holds every number of the same run's JSON recording exactly, on every dense
/// channel: both contacts and the scene (issue 23, part 3).
#[test]
fn python_decodes_the_protobuf_recording_as_the_json_one() {
    let Some(python) = python_with(
        "python_decodes_the_protobuf_recording_as_the_json_one",
        &[("mcap", "mcap"), ("mcap-protobuf-support", "mcap_protobuf")],
    ) else {
        return;
    };
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("python_reader");
    std::fs::create_dir_all(&dir).unwrap();
    let files = ["protobuf", "json"].map(|e| {
        let out = dir.join(format!("hammering-{e}.mcap"));
        common::record_hammering(&out, &[&format!("recording.encoding={e}")]);
        out
    });
    let v = common::python_json_of(&python, "compare_encodings.py", &[&files[0], &files[1]]);
    assert!(v["mismatches"].as_array().unwrap().is_empty(), "{v}");
    for t in ["/state", "/contact", "/excitation", "/scene"] {
        assert!(v["compared"][t].as_u64().unwrap() > 100, "{t}: {v}");
        assert_eq!(
            v["encodings"][t],
            serde_json::json!([["protobuf"], ["jsonschema"]])
        );
    }
}

/// The PyPI reader reads an uncompressed recording (`recording.compression = "none"`) as the
/// zstd recording of the same run, every message of every dense channel and of /events and /log
/// decoded and compared number by number.
#[test]
fn python_reads_the_uncompressed_recording_as_the_zstd_one() {
    let Some(python) = python_with(
        "python_reads_the_uncompressed_recording_as_the_zstd_one",
        &[("mcap", "mcap"), ("mcap-protobuf-support", "mcap_protobuf")],
    ) else {
        return;
    };
    let zstd = crate::recording_compression::record("zstd", "python.mcap");
    let none = crate::recording_compression::record("none", "python.mcap");
    let v = common::python_json_of(&python, "compare_encodings.py", &[&zstd, &none]);
    assert!(v["mismatches"].as_array().unwrap().is_empty(), "{v}");
    for t in [
        "/state",
        "/contact",
        "/excitation",
        "/scene",
        "/events",
        "/log",
    ] {
        assert!(v["compared"][t].as_u64().unwrap() > 10, "{t}: {v}");
    }
}
