//! `rwsim inspect` through the real binary: a complete recording, Ctrl-C (SIGINT, exit 130)
//! and a run killed with SIGKILL (issue 3, 8h), whose file must give back everything but the
//! chunk being written.

use crate::common;
use common::rwsim;
use std::path::{Path, PathBuf};
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli_inspect");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn inspect_json(path: &Path) -> serde_json::Value {
    let (stdout, err, code) = rwsim(&["inspect", "--json", path.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    serde_json::from_str(&stdout).unwrap()
}

/// Raw messages (topic, log time, data) of the whole records of a possibly truncated file.
fn messages(bytes: &[u8], upto: usize) -> Vec<(String, u64, Vec<u8>)> {
    let opts = mcap::read::Options::IgnoreEndMagic.into();
    let mut v = Vec::new();
    for m in mcap::MessageStream::new_with_options(&bytes[..upto], opts).unwrap() {
        match m {
            Ok(m) => v.push((m.channel.topic.clone(), m.log_time, m.data.to_vec())),
            Err(_) => break,
        }
    }
    v
}

#[test]
fn inspect_reports_what_the_run_summary_says() {
    let out = tmp("complete.mcap");
    let (stdout, err, code) = rwsim(&["run", "--json", "--out", out.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    let run: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let case = &run["cases"][0];
    let i = inspect_json(&out);
    assert_eq!(i["complete"], true);
    assert!(
        i.get("truncation").is_none(),
        "absent, not null, for a complete file"
    );
    let events = i["events"].as_array().unwrap();
    let expected = case["events"].as_array().unwrap();
    assert_eq!(events.len(), expected.len());
    for (a, b) in events.iter().zip(expected) {
        assert_eq!(a["t_s"], b["t_s"]);
        assert_eq!(a["kind"], b["kind"]);
    }
    assert_eq!(i["summary"]["steps"], case["steps"]);
    let range = i["t_range_s"].as_array().unwrap();
    assert_eq!(
        range[1].as_f64().unwrap(),
        case["t_end_s"].as_f64().unwrap()
    );
    let (text, _, code) = rwsim(&["inspect", out.to_str().unwrap()]);
    assert_eq!(code, Some(0));
    assert!(
        text.contains("complete") && text.contains("/state"),
        "{text}"
    );
}

#[test]
fn a_killed_run_leaves_all_but_the_last_chunk() {
    let killed = tmp("killed.mcap");
    let mut child = common::long_run_until(&killed, 1_500_000);
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let bytes = std::fs::read(&killed).unwrap();
    let i = inspect_json(&killed);
    assert_eq!(i["complete"], false, "{i}");
    assert!(i["summary"].is_null());
    let recovered = i["recovered_bytes"].as_u64().unwrap() as usize;
    // At most the chunk being written is lost: the unreadable tail is shorter than a chunk.
    assert!(
        bytes.len() - recovered < rwsim::record::mcap_writer::CHUNK_BYTES,
        "{} bytes unreadable",
        bytes.len() - recovered
    );
    let got = messages(&bytes, recovered);
    assert_eq!(got.len() as u64, i["message_count"].as_u64().unwrap());
    let t_last = got.iter().map(|m| m.1).max().unwrap() as f64 * 1e-9;
    assert!(t_last > 0.1, "recovered up to {t_last} s only");
    // What was recovered is exactly what a complete run records over the same time: a run of
    // 0.1 s (the solver's steps do not depend on the end time) gives the same messages before
    // its end.
    let short = tmp("short.mcap");
    let (_, err, code) = rwsim(&[
        "run",
        "--set",
        "excitation.periods=70",
        "--out",
        short.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let reference = std::fs::read(&short).unwrap();
    let before = |v: Vec<(String, u64, Vec<u8>)>| -> Vec<(String, u64, Vec<u8>)> {
        v.into_iter()
            .filter(|m| m.1 < 99_000_000 && m.0 != "/summary")
            .collect()
    };
    let want = before(messages(&reference, reference.len()));
    let have = before(got);
    assert!(want.len() > 4000);
    assert_eq!(have.len(), want.len());
    assert!(
        have == want,
        "recovered messages differ from the complete run"
    );
}

#[test]
fn ctrl_c_finishes_the_recording_and_exits_130() {
    let out = tmp("interrupted.mcap");
    let child = common::long_run_until(&out, 200_000);
    let pid = child.id().to_string();
    let status = Command::new("kill").args(["-INT", &pid]).status().unwrap();
    assert!(status.success());
    let output = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    let i = inspect_json(&out);
    assert_eq!(i["complete"], true, "{i}");
    let last = i["events"].as_array().unwrap().last().unwrap().clone();
    assert_eq!(last["kind"], "interrupted");
    assert_eq!(i["summary"]["interrupted"], true);
}

/// `rwsim recover` makes a killed run's recording readable by indexed readers: complete,
/// with every recovered message and an event saying where the original was cut; the PyPI
/// reader's `make_reader` reads it.
#[test]
fn recover_writes_a_complete_recording_of_a_killed_run() {
    let killed = tmp("killed_for_recover.mcap");
    let mut child = common::long_run_until(&killed, 1_000_000);
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let damaged = inspect_json(&killed);
    assert_eq!(damaged["complete"], false);
    let out = tmp("recovered.mcap");
    let (stdout, err, code) = rwsim(&[
        "recover",
        killed.to_str().unwrap(),
        out.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let r: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(r["messages"], damaged["message_count"]);
    let i = inspect_json(&out);
    assert_eq!(i["complete"], true, "{i}");
    let n = damaged["message_count"].as_u64().unwrap();
    // The `recovered` event and its /log line.
    assert_eq!(i["message_count"].as_u64().unwrap(), n + 2);
    let last = i["events"].as_array().unwrap().last().unwrap().clone();
    assert_eq!(last["kind"], "recovered");
    // A kill lands between two chunks (the file ends after a whole record) or, less often,
    // during a chunk's write (it stops inside one): the event says which.
    let why = last["message"].as_str().unwrap();
    assert!(
        why.contains("without its summary section") || why.contains("stops inside a record"),
        "{why}"
    );
    assert!(i["metadata"]["recovered_from"].as_str().is_some());
    // Input errors: the input as output, a file that is no recording.
    let (_, err, code) = rwsim(&["recover", out.to_str().unwrap(), out.to_str().unwrap()]);
    assert_eq!(code, Some(2), "{err}");
    let text = tmp("not_a_recording.txt");
    std::fs::write(&text, "hello").unwrap();
    let (_, err, code) = rwsim(&[
        "recover",
        text.to_str().unwrap(),
        tmp("x.mcap").to_str().unwrap(),
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("not an MCAP file"), "{err}");
    // The independent reader opens it with its indexed reader.
    let Some(python) = common::python_with(
        "recover_writes_a_complete_recording_of_a_killed_run",
        &[("mcap", "mcap")],
    ) else {
        return;
    };
    let v = common::python_json(&python, "read_mcap.py", &out);
    let total: u64 = v["counts"]
        .as_object()
        .unwrap()
        .values()
        .map(|c| c.as_u64().unwrap())
        .sum();
    assert_eq!(total, n + 2);
}
