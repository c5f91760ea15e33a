//! Bad input gives one clear error naming the file, the key and what is allowed, exit code 2,
//! and never a panic. The corpus lives in `tests/bad_scenarios/`: each file's first line lists,
//! after `# expect:`, the fragments (separated by `|`) that its error message must contain.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn rwsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rwsim"))
        .args(args)
        .output()
        .expect("rwsim runs")
}

fn assert_input_error(out: &Output, fragments: &[&str], what: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{what}: exit code, stderr:\n{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{what}: panicked:\n{stderr}");
    assert!(
        out.stdout.is_empty(),
        "{what}: printed a result although the input is bad"
    );
    for f in fragments {
        assert!(stderr.contains(f), "{what}: stderr lacks `{f}`:\n{stderr}");
    }
}

fn corpus() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_scenarios");
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    v.sort();
    v
}

#[test]
fn every_bad_scenario_is_refused_with_a_clear_message() {
    let files = corpus();
    assert!(
        files.len() >= 20,
        "the corpus must hold at least 20 bad scenarios"
    );
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap();
        let first = text.lines().next().unwrap();
        let expect = first
            .strip_prefix("# expect:")
            .unwrap_or_else(|| panic!("{}: no # expect: line", path.display()));
        let mut fragments: Vec<&str> = expect
            .split('|')
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .collect();
        let name = path.file_name().unwrap().to_str().unwrap();
        fragments.push(name);
        let out = rwsim(&["freq", path.to_str().unwrap()]);
        assert_input_error(&out, &fragments, name);
    }
}

#[test]
fn bad_set_arguments_are_refused() {
    let s = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/preload.toml");
    let s = s.to_str().unwrap();
    let cases: [(&str, &[&str]); 5] = [
        ("preload_n", &["--set preload_n", "key=value"]),
        (
            "ear.m_mi_kg=-1",
            &[
                "from --set ear.m_mi_kg=-1",
                "ear.m_mi_kg",
                "in [1e-12, 0.001] (kg)",
            ],
        ),
        (
            "nosuch=1",
            &["nosuch", "unknown field", "from --set nosuch=1"],
        ),
        ("preload_n.x=1", &["preload_n", "not a table"]),
        ("cases=1", &["cannot be set"]),
    ];
    for (arg, fragments) in cases {
        let out = rwsim(&["freq", s, "--set", arg]);
        assert_input_error(&out, fragments, arg);
    }
}

#[test]
fn a_missing_file_is_an_input_error() {
    let out = rwsim(&["freq", "/nonexistent/scenario.toml"]);
    assert_input_error(
        &out,
        &["/nonexistent/scenario.toml", "cannot read"],
        "missing file",
    );
}
