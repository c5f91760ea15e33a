//! The per-segment method (`transient.method = "auto"`, `rwsim::transient::stiffness`): the
//! explicit tsit45 where a segment is not stiff, the implicit method where it is, with the
//! events of a fixed implicit method (a second method) within the 1 ns of `rwsim verify`.

use crate::common;
use common::rwsim;
use serde_json::Value;

/// `rwsim run` with `args` and a temporary recording: case 0 of its `--json`.
fn run(name: &str, args: &[&str]) -> Value {
    let out = std::env::temp_dir().join(format!("rwsim-method-choice-{name}.mcap"));
    let out = out.to_str().unwrap();
    let mut all = vec!["run", "--json", "--out", out];
    all.extend_from_slice(args);
    let (stdout, err, code) = rwsim(&all);
    assert_eq!(code, Some(0), "{args:?}: {err}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    v["cases"][0].clone()
}

fn count(c: &Value, key: &str) -> u64 {
    c[key].as_u64().unwrap_or_else(|| panic!("no {key} in {c}"))
}

/// The largest difference of the event times of two runs with the same events.
fn largest_shift(a: &Value, b: &Value) -> f64 {
    let (ea, eb) = (
        a["events"].as_array().unwrap(),
        b["events"].as_array().unwrap(),
    );
    assert_eq!(count(a, "event_count"), count(b, "event_count"));
    assert_eq!(ea.len(), eb.len());
    ea.iter().zip(eb).fold(0.0f64, |m, (x, y)| {
        assert_eq!(x["kind"], y["kind"]);
        m.max((x["t_s"].as_f64().unwrap() - y["t_s"].as_f64().unwrap()).abs())
    })
}

#[test]
fn the_default_run_goes_explicit_with_the_events_of_bdf() {
    // The ear's spectral radius is 1.6e4 1/s; at 1 kHz the implicit step is 10 us, so
    // rho h = 0.16 <= 3.3 in every mode: every segment is tsit45's.
    let auto = run("default-auto", &[]);
    assert_eq!(auto["method"], "auto_bdf");
    assert_eq!(count(&auto, "explicit_segments"), count(&auto, "segments"));
    let bdf = run("default-bdf", &["--set", "transient.method=bdf"]);
    assert_eq!(bdf["method"], "bdf");
    assert_eq!(count(&bdf, "explicit_segments"), 0);
    let shift = largest_shift(&auto, &bdf);
    assert!(shift < 1e-9, "events {shift} s apart");
    // Fewer steps: tsit45 is accuracy-limited at about a third of BDF's steps.
    assert!(
        count(&auto, "steps") * 2 < count(&bdf, "steps"),
        "{} vs {} steps",
        auto["steps"],
        bdf["steps"]
    );
}

#[test]
fn a_stiff_wall_takes_the_implicit_method_where_it_is_stiff() {
    // The niche wall's compression recovers at c_w / d_w while the wall is open: 2e7 1/s at
    // c_w = 1e6 N/m, d_w = 0.05 N s/m, so rho h_imp = 2e7 x 1e-5 = 200 > 3.3 and those
    // segments are BDF's. Closed, the compression follows the housing (no recovery term),
    // the wall adds sqrt(c_w / m_h) of order 1e5 1/s, rho h_imp of order 1: tsit45's.
    let wall = [
        "scenarios/hammering.toml",
        "--set",
        "niche_wall.stiffness_n_per_m=1e6",
    ];
    let auto = run("wall-auto", &wall);
    let (segments, explicit) = (count(&auto, "segments"), count(&auto, "explicit_segments"));
    assert!(count(&auto, "wall_contacts") > 10, "{auto}");
    assert!(
        explicit > 0 && explicit < segments,
        "{explicit} of {segments} explicit"
    );
    let mut fixed = wall.to_vec();
    fixed.extend(["--set", "transient.method=bdf"]);
    let bdf = run("wall-bdf", &fixed);
    let shift = largest_shift(&auto, &bdf);
    assert!(shift < 1e-9, "events {shift} s apart");
    // A hundred times stiffer, the wall is stiff closed too: no segment is explicit.
    let stiff = run(
        "wall-stiff",
        &[
            "scenarios/hammering.toml",
            "--set",
            "niche_wall.stiffness_n_per_m=1e8",
        ],
    );
    assert_eq!(count(&stiff, "explicit_segments"), 0, "{stiff}");
}

#[test]
fn a_long_hold_stays_implicit() {
    // creep.toml holds the infeed for 10 s without excitation: h_imp = 10 s / 100, far past
    // tsit45's 3.3 / 1.6e4 s.
    let hold = run("hold", &["scenarios/creep.toml"]);
    assert_eq!(hold["method"], "auto_esdirk34");
    assert_eq!(count(&hold, "explicit_segments"), 0, "{hold}");
}
