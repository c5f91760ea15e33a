//! Helpers shared by the integration tests.
#![allow(dead_code)]

use rwsim::analysis::freq::{self, FreqCase, FreqReport};
use rwsim::scenario::{self, ScenarioSet};
use std::path::PathBuf;

/// Path of a shipped scenario.
pub fn scenario_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name)
}

/// Loads a shipped scenario with overrides.
pub fn load(name: &str, sets: &[&str]) -> ScenarioSet {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    scenario::load_file(&scenario_path(name), &sets).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Runs `freq` on a shipped scenario.
pub fn freq_of(name: &str, sets: &[&str]) -> FreqReport {
    freq::run(&load(name, sets)).expect("freq runs")
}

/// The case with this label.
pub fn case<'a>(r: &'a FreqReport, label: &str) -> &'a FreqCase {
    r.cases
        .iter()
        .find(|c| c.label == label)
        .unwrap_or_else(|| panic!("no case {label}"))
}

/// Relative deviation |a/b - 1|.
pub fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

/// Value of a curve at the grid point nearest to `f_hz`.
pub fn at(freqs: &[f64], v: &[f64], f_hz: f64) -> f64 {
    let i = freqs
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - f_hz).abs().total_cmp(&(b.1 - f_hz).abs()))
        .unwrap()
        .0;
    v[i]
}

/// Runs the real binary in the crate root: (stdout, stderr, exit code).
pub fn rwsim(args: &[&str]) -> (String, String, Option<i32>) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_rwsim"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .expect("rwsim runs");
    (
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
        out.status.code(),
    )
}
