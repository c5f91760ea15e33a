//! `rwsim liftoff` through the real binary: the onset found by bisection in the time domain
//! against the frequency-domain limit F_e,ad = F_p / |G_F| (Eq. 24), and shards that merge into
//! the unsharded result.

use crate::common;
use common::rwsim;
use std::path::Path;

fn points(stdout: &str) -> Vec<serde_json::Value> {
    let v: serde_json::Value = serde_json::from_str(stdout).unwrap();
    v["points"].as_array().unwrap().clone()
}

#[test]
fn onsets_at_1_mn_agree_with_the_admissible_force() {
    let (stdout, err, code) = rwsim(&[
        "liftoff",
        "scenarios/liftoff.toml",
        "--freqs",
        "300,1000,3000",
        "--json",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let pts = points(&stdout);
    assert_eq!(pts.len(), 3);
    for p in &pts {
        let ratio = p["ratio"].as_f64().unwrap();
        // SPEC section 6: within a few per cent (the ligament's nonlinearity lowers it a little).
        assert!(
            (ratio - 1.0).abs() < 0.03,
            "{} Hz: onset / F_e,ad = {ratio}",
            p["freq_hz"]
        );
        let onset = p["onset_n"].as_f64().unwrap();
        let fe_ad = p["fe_ad_n"].as_f64().unwrap();
        assert!((onset / fe_ad - ratio).abs() < 1e-12);
        // The onset level equals L_eq,max shifted by the ratio in dB.
        let shift = p["l_eq_onset_db"].as_f64().unwrap() - p["l_eq_max_db"].as_f64().unwrap();
        assert!((shift - 20.0 * ratio.log10()).abs() < 1e-9);
        for k in [
            "thd_below_percent",
            "thd_above_percent",
            "preload_n",
            "label",
        ] {
            assert!(!p[k].is_null(), "{k}");
        }
    }
    // At 1 kHz the onset brackets F_e,ad tightly (the run tests: no lift-off at 0.97, lift-off at 1.03).
    let p = &pts[1];
    assert!((p["ratio"].as_f64().unwrap() - 1.0).abs() < 0.01, "{p}");
}

#[test]
fn shards_merge_into_the_whole() {
    let args = [
        "liftoff",
        "scenarios/preload.toml",
        "--freqs",
        "700,2000",
        "--set",
        "analysis.liftoff_tolerance=0.01",
    ];
    let (whole, err, code) = rwsim(&[&args[..], &["--json"]].concat());
    assert_eq!(code, Some(0), "{err}");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli_liftoff");
    std::fs::create_dir_all(&dir).unwrap();
    let mut files = Vec::new();
    for k in 1..=3 {
        let shard = format!("{k}/3");
        let (lines, err, code) = rwsim(&[&args[..], &["--shard", &shard]].concat());
        assert_eq!(code, Some(0), "{err}");
        let f = dir.join(format!("shard-{k}.jsonl"));
        std::fs::write(&f, lines).unwrap();
        files.push(f.display().to_string());
    }
    // Shards in any order.
    files.reverse();
    let file_args: Vec<&str> = files.iter().map(String::as_str).collect();
    let (merged, err, code) = rwsim(&[&["merge"][..], &file_args].concat());
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(points(&merged), points(&whole));
    assert_eq!(points(&whole).len(), 12);
}

#[test]
fn bad_shards_and_frequencies_are_refused() {
    let (_, err, code) = rwsim(&["liftoff", "scenarios/liftoff.toml", "--shard", "4/3"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("K/N"), "{err}");
    let (_, err, code) = rwsim(&["liftoff", "scenarios/liftoff.toml", "--freqs=100,0"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--freqs") && err.contains("> 0 Hz"), "{err}");
}

#[test]
fn run_and_creep_shards_merge_into_the_whole() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli_shards");
    std::fs::create_dir_all(&dir).unwrap();
    for (cmd, extra) in [
        ("run", vec!["--set", "excitation.periods=20"]),
        ("creep", vec!["--set", "excitation.duration_s=2"]),
    ] {
        let base = [&[cmd, "scenarios/creep.toml"][..], &extra].concat();
        let out = dir.join(format!("{cmd}.mcap"));
        let mut whole_args = base.clone();
        whole_args.extend(["--json", "--out", out.to_str().unwrap()]);
        let (whole, err, code) = rwsim(&whole_args);
        assert_eq!(code, Some(0), "{cmd}: {err}");
        let mut files = Vec::new();
        for k in ["2/2", "1/2"] {
            let mut a = base.clone();
            a.extend(["--shard", k, "--out", out.to_str().unwrap()]);
            let (lines, err, code) = rwsim(&a);
            assert_eq!(code, Some(0), "{cmd} {k}: {err}");
            assert_eq!(lines.lines().count(), 1, "{cmd} {k}: one case per shard");
            let f = dir.join(format!("{cmd}-{}.jsonl", &k[..1]));
            std::fs::write(&f, lines).unwrap();
            files.push(f.display().to_string());
        }
        let file_args: Vec<&str> = files.iter().map(String::as_str).collect();
        let (merged, err, code) = rwsim(&[&["merge"][..], &file_args].concat());
        assert_eq!(code, Some(0), "{cmd}: {err}");
        let (a, b): (serde_json::Value, serde_json::Value) = (
            serde_json::from_str(&merged).unwrap(),
            serde_json::from_str(&whole).unwrap(),
        );
        assert_eq!(a, b, "{cmd}: merged shards differ from the whole");
    }
}

#[test]
fn onsets_beyond_the_models_validity_are_findings_and_shards_keep_them() {
    // At 200 Hz the bisection for 50 mN drives the seismic mass beyond 1 mm before lift-off.
    let args = [
        "liftoff",
        "scenarios/preload.toml",
        "--freqs",
        "200,2000",
        "--set",
        "analysis.liftoff_periods=10",
    ];
    let (out, err, code) = rwsim(&[&args[..], &["--json"]].concat());
    assert_eq!(code, Some(0), "{err}");
    let whole: serde_json::Value = serde_json::from_str(&out).unwrap();
    let beyond = whole["beyond_validity"].as_array().unwrap();
    assert!(
        beyond
            .iter()
            .any(|b| b["label"] == "50 mN" && b["freq_hz"] == 200.0),
        "{whole}"
    );
    assert!(beyond.iter().all(|b| b["message"]
        .as_str()
        .unwrap()
        .starts_with("the model does not hold at t = ")));
    let n = whole["points"].as_array().unwrap().len() + beyond.len();
    assert_eq!(n, 12, "every point is an onset or beyond validity");
    let (text, _, code) = rwsim(&args);
    assert_eq!(code, Some(0));
    assert!(text.contains("beyond the model's validity"), "{text}");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli_liftoff_beyond");
    std::fs::create_dir_all(&dir).unwrap();
    let mut files = Vec::new();
    for k in 1..=2 {
        let shard = format!("{k}/2");
        let (out, err, code) = rwsim(&[&args[..], &["--shard", &shard]].concat());
        assert_eq!(code, Some(0), "{err}");
        let f = dir.join(format!("{k}.jsonl"));
        std::fs::write(&f, out).unwrap();
        files.push(f.to_str().unwrap().to_string());
    }
    let (merged, err, code) = rwsim(&["merge", &files[0], &files[1]]);
    assert_eq!(code, Some(0), "{err}");
    let merged: serde_json::Value = serde_json::from_str(&merged).unwrap();
    assert_eq!(merged, whole);
}
