//! What a new user tripped on, each as it was reported: an amplitude on the built-in case, a
//! `--set` of an unknown table, a sine scenario's lift-off, a diff that says what changed in
//! the input, Ctrl-C during a run, numbers that read as numbers, and recordings whose channels
//! count their own messages and whose killed files hold no placeholder length.

use crate::common;
use common::rwsim;
use std::path::{Path, PathBuf};

fn dir(name: &str) -> PathBuf {
    common::fresh_dir("new_user", name)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn the_built_in_case_takes_an_amplitude_and_set_errors_name_the_key_and_file() {
    let d = dir("set");
    let out = d.join("amp.mcap");
    // The built-in case states its amplitude as 1.1 F_e,ad; a later amplitude key replaces it.
    let (stdout, err, code) = rwsim(&[
        "run",
        "--set",
        "excitation.amplitude_n=2e-3",
        "--set",
        "excitation.periods=5",
        "--out",
        s(&out),
        "--json",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["cases"][0]["amplitude_n"], 2e-3);
    // Two amplitude keys in one layer (one file's table) still contradict each other.
    let two = d.join("two.toml");
    std::fs::write(
        &two,
        "[excitation]\namplitude_n = 2e-3\namplitude_v = 0.1\nperiods = 5\n",
    )
    .unwrap();
    let (_, err, code) = rwsim(&["run", s(&two), "--out", s(&out)]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("amplitude"), "{err}");
    // An unknown table: the whole key, from its argument.
    let (_, err, code) = rwsim(&["freq", "scenarios/preload.toml", "--set", "no.such.key=1"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("no.such.key") && err.contains("--set no.such.key=1"),
        "{err}"
    );
    // A --set into a value that a case gives as a number: the case and the file are named.
    let sc = d.join("c.toml");
    std::fs::write(&sc, "[[cases]]\nlabel = \"a\"\nexcitation = 5\n").unwrap();
    let (_, err, code) = rwsim(&["run", s(&sc), "--set", "excitation.periods=3"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("case \"a\"") && err.contains("c.toml"),
        "{err}"
    );
}

#[test]
fn liftoff_of_a_sine_scenario_takes_its_frequency_unless_a_sweep_is_given() {
    let d = dir("liftoff");
    let sc = d.join("sine.toml");
    std::fs::write(
        &sc,
        "preload_n = 1e-3\n[excitation]\nfrequency_hz = 1500\nperiods = 10\n[analysis]\nliftoff_periods = 10\n",
    )
    .unwrap();
    let (stdout, err, code) = rwsim(&["liftoff", s(&sc), "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let f: Vec<f64> = v["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["freq_hz"].as_f64().unwrap())
        .collect();
    assert_eq!(f, vec![1500.0]);
    // The onset agrees with F_e,ad = F_p/|G_F| within the check's 3 %.
    let p = &v["points"][0];
    assert!((p["ratio"].as_f64().unwrap() - 1.0).abs() < 0.03, "{p}");
    // A scenario that states no frequency sweeps the 10 default ones.
    let n = rwsim::analysis::liftoff::frequencies_for(&common::load("preload.toml", &[])).len();
    assert_eq!(n, 10);
    // A plot marks the points whose onset lies beyond the model's validity (10-50 mN at
    // 200 Hz: the body would move more than 1 mm), instead of leaving them out unsaid.
    let plot = d.join("l.svg");
    let (_, err, code) = rwsim(&[
        "liftoff",
        "scenarios/preload.toml",
        "--freqs",
        "200",
        "--plot",
        s(&plot),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(
        svg.contains("beyond validity: no onset"),
        "no marker series"
    );
    // The text table explains its columns.
    let (stdout, _, code) = rwsim(&["liftoff", s(&sc)]);
    assert_eq!(code, Some(0));
    assert!(stdout.contains("THD-/THD+: distortion of y_s"), "{stdout}");
}

#[test]
fn diff_says_first_what_changed_in_the_input_then_the_results_with_units() {
    let d = dir("diff");
    let (a, b) = (d.join("a.mcap"), d.join("b.mcap"));
    for (out, preload) in [(&a, "3e-3"), (&b, "3.3e-3")] {
        let p = format!("preload_n={preload}");
        let (_, err, code) = rwsim(&[
            "run",
            "--set",
            &p,
            "--set",
            "excitation.periods=20",
            "--out",
            s(out),
        ]);
        assert_eq!(code, Some(0), "{err}");
    }
    let (out, _, code) = rwsim(&["diff", s(&a), s(&b)]);
    assert_eq!(code, Some(1), "{out}");
    let input = out.find("input: 1 key(s) differ").expect("the input first");
    let summary = out.find("summary:").expect("then the summary");
    let events = out.find("events:").expect("then the events");
    assert!(input < summary && summary < events, "{out}");
    assert!(out.contains("preload_n [N]: 0.003 -> 0.0033"), "{out}");
    // The start force follows the preload exactly: 3 mN -> 3.3 mN, +10 %.
    assert!(
        out.contains("contact_force_start_n") && out.contains("3.000 mN -> 3.300 mN (+10.00 %)"),
        "{out}"
    );
    // Events summarized, no list of raw velocities; --verbose lists them.
    assert!(
        out.contains("moved:") && out.contains("--verbose lists them"),
        "{out}"
    );
    assert!(out.lines().count() < 45, "{out}");
    let (long, _, _) = rwsim(&["diff", "--verbose", s(&a), s(&b)]);
    assert!(long.lines().count() > out.lines().count(), "{long}");
    // JSON: the same inputs and changes.
    let (json, _, _) = rwsim(&["diff", "--json", s(&a), s(&b)]);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["inputs"][0]["key"], "preload_n");
    assert_eq!(v["inputs"][0]["unit"], "N");
    let start = v["changes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["field"] == "contact_force_start_n")
        .unwrap();
    assert!((start["candidate"].as_f64().unwrap() - 3.3e-3).abs() < 1e-9);
}

#[test]
fn ctrl_c_during_run_prints_what_the_recording_holds() {
    let d = dir("ctrlc");
    let out = d.join("long.mcap");
    let mut child = common::long_run_until(&out, 400_000);
    // SAFETY: our own child's pid and a valid signal.
    unsafe {
        libc::kill(child.id() as i32, libc::SIGINT);
    }
    let _ = child.stdin.take();
    let output = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert_eq!(output.status.code(), Some(130));
    assert!(stdout.contains("INTERRUPTED at"), "{stdout}");
    // The 30-period ramp has passed: the default case lifts off in every period after it.
    assert!(
        stdout.contains("lift-off              yes so far"),
        "{stdout}"
    );
    assert!(
        stdout.contains("lift_off") && stdout.contains("interrupted"),
        "{stdout}"
    );
    // The time reached is said once, in the report; the closing line says why it ended.
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("stopped by the signal (the report above says where)"),
        "{stderr}"
    );
    assert!(!stderr.contains("at t = "), "{stderr}");
}

#[test]
fn an_empty_scenario_is_refused_and_a_misspelt_key_gets_the_nearest_one() {
    let d = dir("stumbles");
    for (name, text) in [("empty.toml", ""), ("comments.toml", "# my notes\n\n")] {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        for job in ["run", "freq"] {
            let (out, err, code) = rwsim(&[job, s(&p)]);
            assert_eq!(code, Some(2), "{job} {name}: {out}{err}");
            assert!(out.is_empty(), "{job} {name} ran: {out}");
            assert!(err.contains(name) && err.contains("holds no key"), "{err}");
        }
    }
    let typo = d.join("typo.toml");
    std::fs::write(&typo, "[excitation]\nfrequncy_hz = 1000\n").unwrap();
    let (_, err, code) = rwsim(&["run", s(&typo)]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("typo.toml:2:1") && err.contains("did you mean `frequency_hz`?"),
        "{err}"
    );
}

#[test]
fn each_channel_counts_its_own_messages_and_a_killed_file_holds_only_true_lengths() {
    let d = dir("records");
    let out = d.join("r.mcap");
    let (_, err, code) = rwsim(&["run", "--set", "excitation.periods=10", "--out", s(&out)]);
    assert_eq!(code, Some(0), "{err}");
    let bytes = std::fs::read(&out).unwrap();
    let mut next: std::collections::BTreeMap<u16, u32> = Default::default();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let n = next.entry(m.channel.id).or_insert(1);
        assert_eq!(m.sequence, *n, "{}", m.channel.topic);
        *n += 1;
    }
    assert!(next.len() >= 5);
    // The event schema names every kind that is recorded, `recovered` too.
    let (c, _) = rwsim::record::read::contents(&bytes, |_| true);
    let schema = c
        .schemas
        .values()
        .find(|s| s.name == "rwsim.Event")
        .unwrap();
    let schema: serde_json::Value = serde_json::from_slice(&schema.data).unwrap();
    let kinds = schema["properties"]["kind"]["enum"].as_array().unwrap();
    assert!(kinds.contains(&serde_json::json!("recovered")), "{kinds:?}");
    // A run killed while it writes: every length in the file is true (before, the chunk being
    // written reached the file with the writer's placeholder, u64::MAX); only a kill during
    // the write of a finished chunk can cut it, and then it is the last record.
    let killed = d.join("killed.mcap");
    let mut child = common::long_run_until(&killed, 300_000);
    child.kill().unwrap();
    child.wait().unwrap();
    let b = std::fs::read(&killed).unwrap();
    let mut pos = 8;
    while pos + 9 <= b.len() {
        let len = u64::from_le_bytes(b[pos + 1..pos + 9].try_into().unwrap());
        assert!(len < 1 << 20, "a record at {pos} claims {len} bytes");
        pos += 9 + len as usize;
    }
    // recover: the recovered event and its line in the Log panel.
    let fixed = d.join("fixed.mcap");
    let (_, err, code) = rwsim(&["recover", s(&killed), s(&fixed)]);
    assert_eq!(code, Some(0), "{err}");
    let i = rwsim::record::inspect::inspect("fixed", &std::fs::read(&fixed).unwrap()).unwrap();
    assert_eq!(i.events.last().unwrap()["kind"], "recovered");
    let (c, _) = rwsim::record::read::contents(&std::fs::read(&fixed).unwrap(), |t| t == "/log");
    let last: serde_json::Value =
        serde_json::from_slice(&c.messages.last().unwrap().1.data).unwrap();
    assert!(
        last["message"]
            .as_str()
            .unwrap()
            .contains("recovered by rwsim recover"),
        "{last}"
    );
}

#[test]
fn tables_print_numbers_with_units_and_a_legend() {
    let (out, err, code) = rwsim(&[
        "population",
        "scenarios/population.toml",
        "--set",
        "population.samples=8",
        "--set",
        "population.sensitivities=false",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let f1 = out
        .lines()
        .find(|l| l.trim_start().starts_with("f1_hz"))
        .unwrap();
    assert!(f1.contains(" Hz") && !f1.contains("e2"), "{f1}");
    let l = out
        .lines()
        .find(|l| l.trim_start().starts_with("l_eq_max_min_db "))
        .unwrap();
    assert!(l.contains("dB SPL"), "{l}");
    assert!(out.contains("p5..p95: percentiles"), "{out}");
    // The Sobol table has no negative zero (indices round to -0.000 where they are noise).
    let (out, err, code) = rwsim(&[
        "population",
        "scenarios/population.toml",
        "--set",
        "population.samples=64",
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains(" S1 ") && !out.contains("-0.000"), "{out}");
    let (out, _, code) = rwsim(&["check", "scenarios/liftoff.toml"]);
    assert_eq!(code, Some(0), "{out}");
    assert!(out.contains(" N ") || out.contains(" s "), "{out}");
    assert!(out.contains("expected: the independent value"), "{out}");
    let (out, _, _) = rwsim(&["creep", "scenarios/creep.toml"]);
    assert!(!out.contains("e1 ") && !out.contains("e0 "), "{out}");
    // No negative zero in JSON.
    let (json, _, _) = rwsim(&["freq", "scenarios/preload.toml", "--json"]);
    assert!(
        !json.contains("-0.0,") && !json.contains("-0.0]"),
        "a negative zero"
    );
}

#[test]
fn a_recording_names_the_solvers_that_ran() {
    let d = dir("solver");
    let out = d.join("default.mcap");
    let (_, err, code) = rwsim(&["run", "--out", s(&out)]);
    assert_eq!(code, Some(0), "{err}");
    let (json, err, code) = rwsim(&["inspect", s(&out), "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let solver = v["metadata"]["solver"].as_str().unwrap();
    // The default run's auto_bdf: rwsim's explicit core where it is not stiff (the summary
    // counts those segments), diffsol's BDF elsewhere.
    assert!(
        solver.starts_with("auto_bdf: rwsim's explicit core") && solver.contains("diffsol bdf"),
        "{solver}"
    );
    assert!(
        v["summary"]["explicit_segments"].as_u64().unwrap() > 0,
        "{}",
        v["summary"]
    );
}

#[test]
fn a_run_says_why_it_has_no_distortion_and_what_its_smallest_force_means() {
    let (out, err, code) = rwsim(&[
        "run",
        "scenarios/hammering.toml",
        "--out",
        s(&dir("hammering").join("h.mcap")),
    ]);
    assert_eq!(code, Some(0), "{err}");
    // 30 ramp + 30 periods: the window's 36 periods after the ramp and 10 of settling do not
    // fit (docs/ANALYSES.md).
    assert!(
        out.contains("distortion            not measured: the run has 60 whole periods")
            && out.contains("raise excitation.periods to at least 46"),
        "{out}"
    );
    assert!(
        out.contains("(the least while in contact; 0 in flight)"),
        "{out}"
    );
    let (out, _, _) = rwsim(&["run", "--out", s(&dir("default-run").join("d.mcap"))]);
    assert!(out.contains("distortion            THD"), "{out}");
    assert!(!out.contains("not measured"), "{out}");
    // calibrate's columns carry the unit of each key.
    let (out, err, code) = rwsim(&[
        "calibrate",
        "scenarios/calibrate.toml",
        "--data",
        "samples/g_act_measured.csv",
        "--set",
        "calibrate.starts=1",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let row = out
        .lines()
        .find(|l| {
            l.trim_start()
                .starts_with("annular_ligament.stiffness_n_per_m")
        })
        .unwrap_or_else(|| panic!("{out}"));
    assert!(out.contains(" unit ") && row.contains(" N/m "), "{out}");
    // liftoff --plot draws the PNG beside its SVG, as every other plot does.
    let svg = dir("liftoff-plot").join("l.svg");
    let (_, err, code) = rwsim(&[
        "liftoff",
        "scenarios/liftoff.toml",
        "--freqs",
        "1000",
        "--plot",
        s(&svg),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let png = std::fs::read(svg.with_extension("png")).unwrap();
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"));
}

#[test]
fn diff_gives_a_level_change_in_db_and_names_each_harmonic() {
    let d = dir("diff-db");
    let (a, b) = (d.join("a.mcap"), d.join("b.mcap"));
    for (out, preload) in [(&a, "1e-3"), (&b, "1.2e-3")] {
        let p = format!("preload_n={preload}");
        let (_, err, code) = rwsim(&["run", "--set", &p, "--out", s(out)]);
        assert_eq!(code, Some(0), "{err}");
    }
    let (out, _, code) = rwsim(&["diff", "--verbose", s(&a), s(&b)]);
    assert_eq!(code, Some(1), "{out}");
    let line = |field: &str| {
        out.lines()
            .find(|l| l.trim_start().starts_with(field))
            .unwrap_or_else(|| panic!("no {field}: {out}"))
            .to_string()
    };
    // A level's change is its difference in dB, a percentage's in points, never a ratio.
    let h2 = line("harmonics_db[0] (harmonic 2)");
    assert!(h2.ends_with(" dB)"), "{h2}");
    assert!(
        line("thd_percent").ends_with(" percentage points)"),
        "{out}"
    );
    for l in out.lines().filter(|l| l.contains("_db")) {
        assert!(!l.ends_with(" %)"), "{l}");
    }
}
