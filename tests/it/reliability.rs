//! Odd input a user can type (issue 10): every reproduction of the defects found by a hostile
//! try-out, as it must behave now. Bad input exits 2 naming the file and key, with nothing on
//! stdout; a run that leaves the model's validity stops with an error event (exit 1); outputs
//! never overwrite inputs or write through links; one recording has one writer.

use crate::common;
use common::rwsim;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("reliability")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn assert_refused(args: &[&str], fragments: &[&str]) {
    let (out, err, code) = rwsim(args);
    assert_eq!(code, Some(2), "{args:?}: {err}");
    assert!(out.is_empty(), "{args:?} printed a result: {out}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    for f in fragments {
        assert!(err.contains(f), "{args:?}: stderr lacks `{f}`: {err}");
    }
}

#[test]
fn values_that_panicked_or_printed_nan_are_refused_with_their_range() {
    let d = dir("values");
    let only_c_is = d.join("c_is.toml");
    std::fs::write(&only_c_is, "[ear]\nc_is_n_per_m = 1e308\n").unwrap();
    assert_refused(
        &["freq", only_c_is.to_str().unwrap()],
        &["c_is.toml:2:1", "ear.c_is_n_per_m", "in [1e-6, 1e10] (N/m)"],
    );
    let out = d.join("x.mcap");
    let out = out.to_str().unwrap();
    for (args, key) in [
        (
            vec!["run", "--set", "transient.atol_m=1e300", "--out", out],
            "transient.atol_m",
        ),
        (
            vec!["run", "--set", "transient.rtol=1e300", "--out", out],
            "transient.rtol",
        ),
        (
            vec!["run", "--set", "excitation.frequency_hz=1e-6", "--out", out],
            "excitation.frequency_hz",
        ),
        (
            vec![
                "freq",
                "scenarios/preload.toml",
                "--set",
                "ear.c_is_n_per_m=1e308",
            ],
            "ear.c_is_n_per_m",
        ),
        (
            vec![
                "freq",
                "scenarios/forward.toml",
                "--set",
                "forward.level_db=1e300",
            ],
            "forward.level_db",
        ),
        (
            vec![
                "freq",
                "scenarios/preload.toml",
                "--set",
                "frequencies.stop_hz=1e300",
            ],
            "frequencies.stop_hz",
        ),
        (
            vec![
                "freq",
                "scenarios/preload.toml",
                "--set",
                "ear.m_mi_kg=1e300",
            ],
            "ear.m_mi_kg",
        ),
        (
            vec![
                "freq",
                "scenarios/preload.toml",
                "--set",
                "frequencies.start_hz=5e-324",
            ],
            "frequencies.start_hz",
        ),
        (
            vec![
                "creep",
                "scenarios/creep.toml",
                "--set",
                "creep.probes=100000000",
            ],
            "creep.probes",
        ),
        (
            vec![
                "creep",
                "scenarios/creep.toml",
                "--set",
                "excitation.duration_s=1e6",
            ],
            "excitation.duration_s",
        ),
        (
            vec!["check", "--set", "transient.atol_m=1e300"],
            "transient.atol_m",
        ),
    ] {
        assert_refused(&args, &[key, "must be a"]);
        let (_, err, _) = rwsim(&args);
        assert!(
            err.contains(" in ") || err.contains(" from "),
            "the range is quoted: {err}"
        );
    }
}

#[test]
fn a_run_beyond_the_niche_stops_with_an_error_event_and_finite_output() {
    let d = dir("niche");
    let out = d.join("big.mcap");
    let (stdout, err, code) = rwsim(&[
        "run",
        "--set",
        "excitation.amplitude_fraction_of_fe_ad=900",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("moved") && err.contains("niche"), "{err}");
    assert!(!stdout.contains("null") && !stdout.contains("NaN") && !stdout.contains("inf"));
    let i = rwsim::record::inspect::inspect("big", &std::fs::read(&out).unwrap()).unwrap();
    assert!(i.complete);
    let last = i.events.last().unwrap();
    assert_eq!(last["kind"], "error", "{last}");
}

#[test]
fn outputs_never_overwrite_inputs_or_follow_links() {
    let d = dir("outputs");
    let scenario = d.join("s.toml");
    std::fs::copy("scenarios/liftoff.toml", &scenario).unwrap();
    let s = scenario.to_str().unwrap();
    let before = std::fs::read(&scenario).unwrap();
    assert_refused(
        &["run", s, "--out", s],
        &["s.toml", "is an input of this command"],
    );
    assert_refused(
        &["freq", s, "--csv", s],
        &["s.toml", "is an input of this command"],
    );
    assert_refused(&["freq", s, "--plot", s], &["is an input of this command"]);
    let link = d.join("link.mcap");
    std::os::unix::fs::symlink(d.join("elsewhere.mcap"), &link).unwrap();
    assert_refused(
        &["run", s, "--out", link.to_str().unwrap()],
        &["symbolic link"],
    );
    assert!(!d.join("elsewhere.mcap").exists());
    assert_eq!(
        std::fs::read(&scenario).unwrap(),
        before,
        "the scenario is intact"
    );
    // An earlier recording is overwritten, as expected.
    let rec = d.join("r.mcap");
    for _ in 0..2 {
        let (_, err, code) = rwsim(&[
            "run",
            s,
            "--set",
            "excitation.periods=5",
            "--out",
            rec.to_str().unwrap(),
        ]);
        assert_eq!(code, Some(0), "{err}");
    }
}

#[test]
fn a_second_writer_of_one_recording_is_refused_while_the_first_runs() {
    let d = dir("race");
    let out = d.join("race.mcap");
    let mut first = Command::new(env!("CARGO_BIN_EXE_rwsim"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "run",
            "--set",
            "excitation.periods=100000",
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while std::fs::metadata(&out).map_or(0, |m| m.len()) < 100_000 {
        assert!(t0.elapsed() < Duration::from_secs(60), "no progress");
        std::thread::sleep(Duration::from_millis(10));
    }
    assert_refused(
        &["run", "--out", out.to_str().unwrap()],
        &["race.mcap", "another process is writing"],
    );
    first.kill().unwrap();
    first.wait().unwrap();
    // The first run's recording is still its own, recoverable up to the kill.
    let i = rwsim::record::inspect::inspect("race", &std::fs::read(&out).unwrap()).unwrap();
    assert!(i.message_count > 1000, "{}", i.message_count);
    assert_eq!(i.metadata["case"], "default");
}

#[test]
fn unbounded_work_is_refused_before_it_starts_with_the_estimate() {
    let d = dir("work");
    let out = d.join("w.mcap");
    let out = out.to_str().unwrap();
    assert_refused(
        &["run", "--set", "excitation.duration_s=1e4", "--out", out],
        &[
            "limits.max_samples",
            "2.000e8 samples",
            "raise limits.max_samples",
        ],
    );
    assert_refused(
        &[
            "run",
            "--set",
            "excitation.periods=1e6",
            "--set",
            "transient.samples_per_period=1",
            "--out",
            out,
        ],
        &["limits.max_steps", "1.000e6 excitation periods"],
    );
    assert!(!Path::new(out).exists(), "nothing was recorded");
    // Raised deliberately, the same run is accepted (and stopped here at once).
    let (_, err, code) = rwsim(&[
        "run",
        "--set",
        "excitation.ramp_periods=1",
        "--set",
        "excitation.duration_s=1e-3",
        "--set",
        "limits.max_samples=100",
        "--out",
        out,
    ]);
    assert_eq!(code, Some(0), "{err}");
}

#[test]
fn a_long_run_lists_a_bounded_number_of_events_and_says_how_many_it_left_out() {
    let d = dir("events");
    let out = d.join("long.mcap");
    let (stdout, err, code) = rwsim(&[
        "run",
        "--set",
        "excitation.periods=3500",
        "--set",
        "transient.samples_per_period=4",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let c = &v["cases"][0];
    let (n, listed) = (
        c["event_count"].as_u64().unwrap(),
        c["events"].as_array().unwrap().len(),
    );
    assert_eq!(listed, rwsim::analysis::run::EVENTS_LISTED);
    assert!(n > listed as u64, "{n}");
    assert_eq!(c["events_omitted"].as_u64().unwrap(), n - listed as u64);
    // Every event is in the recording, and the counts come from all of them.
    let i = rwsim::record::inspect::inspect("long", &std::fs::read(&out).unwrap()).unwrap();
    assert_eq!(i.events.len() as u64, n);
    let lifts = i.events.iter().filter(|e| e["kind"] == "lift_off").count();
    assert_eq!(c["lift_off_count"].as_u64().unwrap(), lifts as u64);
}
