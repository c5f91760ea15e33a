//! Every long command stops on SIGINT (Ctrl-C) and SIGTERM like `run` does: recordings are
//! finished with an `interrupted` event, what is done is printed, and the exit code says which
//! signal it was (130, 143). (`run` itself: tests/it/cli_inspect.rs.)

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("signals");
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn start(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_rwsim"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn signal(child: &Child, sig: &str) {
    let ok = Command::new("kill")
        .args([sig, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
}

#[test]
fn sigterm_stops_creep_with_a_finished_recording_and_exit_143() {
    let scenario = tmp("long_creep.toml");
    std::fs::write(
        &scenario,
        "[excitation]\nkind = \"sine\"\nfrequency_hz = 1000\namplitude_fraction_of_fe_ad = 0.5\n\
         periods = 200000\n[transient]\npreload_setup = \"quick\"\nsample_rate_hz = 2000\n",
    )
    .unwrap();
    let out = tmp("creep.mcap");
    let _ = std::fs::remove_file(&out);
    let child = start(&[
        "creep",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let t0 = Instant::now();
    while std::fs::metadata(&out).map_or(0, |m| m.len()) < 100_000 {
        assert!(t0.elapsed() < Duration::from_secs(60), "no progress");
        std::thread::sleep(Duration::from_millis(20));
    }
    signal(&child, "-TERM");
    let output = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(143), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    let i = rwsim::record::inspect::inspect("creep", &std::fs::read(&out).unwrap()).unwrap();
    assert!(i.complete, "{:?}", i.truncation);
    assert_eq!(i.events.last().unwrap()["kind"], "interrupted");
    assert_eq!(i.summary.unwrap()["interrupted"], true);
}

#[test]
fn sigint_stops_liftoff_with_exit_130_and_says_how_much_was_done() {
    let child = start(&[
        "liftoff",
        "scenarios/liftoff.toml",
        "--freqs",
        "500,1000",
        "--set",
        "analysis.liftoff_periods=10000",
    ]);
    std::thread::sleep(Duration::from_millis(500));
    signal(&child, "-INT");
    let t0 = Instant::now();
    let output = child.wait_with_output().unwrap();
    assert!(
        t0.elapsed() < Duration::from_secs(30),
        "it stopped promptly"
    );
    let err = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{err}");
    // At least the point still running when the signal came is not finished (a point may
    // finish within the first half second on a fast machine).
    assert!(
        err.contains("interrupted: 2 of 2 points not finished")
            || err
                .contains("interrupted: 1 of 2 points not finished; the finished ones are printed"),
        "{err}"
    );
}
