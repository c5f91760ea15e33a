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

/// Runs `freq` on a scenario's text.
pub fn freq_of_text(text: &str) -> FreqReport {
    freq::run(&scenario::load_str("text.toml", text, &[]).unwrap()).expect("freq runs")
}

/// The case with this label.
pub fn case<'a>(r: &'a FreqReport, label: &str) -> &'a FreqCase {
    r.cases
        .iter()
        .find(|c| c.label == label)
        .unwrap_or_else(|| panic!("no case {label}"))
}

/// A message the mcap crate read, as the JSON object it stands for in either encoding (the
/// protobuf ones decoded through their channel's descriptor set, parsed once per schema).
pub fn decoded(m: &mcap::Message) -> serde_json::Value {
    use std::cell::RefCell;
    use std::collections::HashMap;
    thread_local! {
        static SCHEMAS: RefCell<HashMap<(String, Vec<u8>), rwsim::record::decode::Decoder>> =
            RefCell::new(HashMap::new());
    }
    let s = m
        .channel
        .schema
        .as_ref()
        .expect("every channel has a schema");
    let key = (m.channel.message_encoding.clone(), s.data.to_vec());
    SCHEMAS.with(|c| {
        let mut c = c.borrow_mut();
        let d = c.entry(key).or_insert_with(|| {
            rwsim::record::decode::Decoder::of_schema(
                &s.name,
                &s.encoding,
                &s.data,
                &m.channel.message_encoding,
            )
        });
        d.json(0, &m.data)
            .unwrap_or_else(|e| panic!("{}: {e}", m.channel.topic))
    })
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

/// Records `scenarios/hammering.toml` (both contacts) with `/scene` into `out`, with the
/// further `sets` (`key=value` each): the recording that the encodings and the compressions are
/// compared on.
pub fn record_hammering(out: &std::path::Path, sets: &[&str]) {
    let mut args = vec![
        "run",
        "scenarios/hammering.toml",
        "--set",
        "recording.scene=true",
    ];
    for s in sets {
        args.extend(["--set", s]);
    }
    args.extend(["--out", out.to_str().unwrap()]);
    let (_, err, code) = rwsim(&args);
    assert_eq!(code, Some(0), "{err}");
}

/// An interpreter for the checks that use Python packages (independent readers such as the
/// PyPI `mcap`): `$RWSIM_PYTHON` (set by `./test` to its virtual environment) or `python3`.
/// `packages` are (PyPI name, module name) pairs.
///
/// Where a package is missing the check is skipped, never silently passed: a line naming the
/// check, the missing packages and the command that runs it goes to the terminal (past the
/// test harness's capture) and to `$RWSIM_SKIP_LOG`, which `./test` lists at the end. With
/// `RWSIM_REQUIRE_PYTHON` set (`./test --strict`, CI) a missing package fails the test.
pub fn python_with(check: &str, packages: &[(&str, &str)]) -> Option<PathBuf> {
    let python = std::env::var_os("RWSIM_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("python3"));
    let missing: Vec<&str> = packages
        .iter()
        .filter(|(_, module)| {
            !std::process::Command::new(&python)
                .args(["-c", &format!("import {module}")])
                .output()
                .is_ok_and(|o| o.status.success())
        })
        .map(|(name, _)| *name)
        .collect();
    if missing.is_empty() {
        return Some(python);
    }
    skipped(
        &format!(
            "SKIPPED {check}: needs the PyPI package(s) {} in {}; `./test` installs them and runs it",
            missing.join(", "),
            python.display()
        ),
        "RWSIM_REQUIRE_PYTHON",
    );
    None
}

/// Says that a check is skipped, never silently passed: `line` goes to the terminal (past the
/// test harness's capture) and to `$RWSIM_SKIP_LOG`, which `./test` lists at the end. With the
/// environment variable `require` set (`./test --strict`, CI) the skip is a failure instead.
pub fn skipped(line: &str, require: &str) {
    use std::io::Write;
    if std::env::var_os(require).is_some() {
        panic!("{line} ({require} is set, so a skip is a failure)");
    }
    // Written to the stream itself: the harness captures only the print macros.
    let _ = writeln!(std::io::stderr(), "{line}");
    if let Some(log) = std::env::var_os("RWSIM_SKIP_LOG") {
        if let Ok(mut f) = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(log)
        {
            let _ = writeln!(f, "{line}");
        }
    }
}

/// Copies the recording `src` to `dst` through the mcap crate, keeping the messages for which
/// `keep(topic, json)` holds and editing the `rwsim` metadata with `edit`: a valid, complete
/// recording that says something else than what its run produced (for tests of `verify`).
pub fn rewrite_recording(
    src: &std::path::Path,
    dst: &std::path::Path,
    mut keep: impl FnMut(&str, &serde_json::Value) -> bool,
    edit: impl FnOnce(&mut std::collections::BTreeMap<String, String>),
) {
    use std::collections::BTreeMap;
    let bytes = std::fs::read(src).unwrap();
    let mut w = mcap::WriteOptions::new()
        .create(std::io::BufWriter::new(std::fs::File::create(dst).unwrap()))
        .unwrap();
    let mut channels: BTreeMap<u16, u16> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let id = *channels.entry(m.channel.id).or_insert_with(|| {
            let s = m.channel.schema.as_ref().unwrap();
            let sid = w.add_schema(&s.name, &s.encoding, &s.data).unwrap();
            w.add_channel(
                sid,
                &m.channel.topic,
                &m.channel.message_encoding,
                &BTreeMap::new(),
            )
            .unwrap()
        });
        let v = decoded(&m);
        if keep(&m.channel.topic, &v) {
            let header = mcap::records::MessageHeader {
                channel_id: id,
                sequence: m.sequence,
                log_time: m.log_time,
                publish_time: m.publish_time,
            };
            w.write_to_known_channel(&header, &m.data).unwrap();
        }
    }
    let mut edit = Some(edit);
    for r in mcap::read::LinearReader::new(&bytes).unwrap() {
        match r.unwrap() {
            mcap::records::Record::Attachment { header, data, .. } => {
                w.attach(&mcap::Attachment {
                    log_time: header.log_time,
                    create_time: header.create_time,
                    name: header.name,
                    media_type: header.media_type,
                    data,
                })
                .unwrap();
            }
            mcap::records::Record::Metadata(mut m) => {
                if let Some(f) = edit.take() {
                    f(&mut m.metadata);
                }
                w.write_metadata(&m).unwrap();
            }
            _ => {}
        }
    }
    w.finish().unwrap();
}

/// xorshift64*: a seeded, dependency-free generator for the mutation tests.
pub struct Rng(pub u64);

impl Rng {
    /// The next 64 random bits.
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    /// Uniform in 0..n.
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    /// Uniform in (0, 1).
    pub fn uniform(&mut self) -> f64 {
        ((self.next() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    /// Standard normal (Box-Muller).
    pub fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

/// Runs the Python script `tests/<script>` on `recording` with `python` and parses the JSON it
/// prints (the independent readers' view of a recording).
pub fn python_json(
    python: &std::path::Path,
    script: &str,
    recording: &std::path::Path,
) -> serde_json::Value {
    python_json_of(python, script, &[recording])
}

/// [`python_json`] with several recordings as the script's arguments.
pub fn python_json_of(
    python: &std::path::Path,
    script: &str,
    recordings: &[&std::path::Path],
) -> serde_json::Value {
    let py = std::process::Command::new(python)
        .arg(
            PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("tests")
                .join(script),
        )
        .args(recordings)
        .output()
        .expect("the Python interpreter runs");
    assert!(
        py.status.success(),
        "{script} failed:\n{}",
        String::from_utf8_lossy(&py.stderr)
    );
    serde_json::from_slice(&py.stdout).expect("the script prints JSON")
}

/// Runs rwsim in `cwd` with the environment `env`, killed after `limit` (a hang is a failure
/// that names the command): (stdout, stderr, exit code). A watchdog kills the child past the
/// limit while the pipes are read, so a large output cannot block it.
pub fn rwsim_in(
    cwd: &std::path::Path,
    env: &[(&str, &str)],
    args: &[&str],
    limit: std::time::Duration,
) -> (String, String, Option<i32>) {
    use std::process::{Command, Stdio};
    let child = Command::new(env!("CARGO_BIN_EXE_rwsim"))
        .current_dir(cwd)
        .envs(env.iter().copied())
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let pid = child.id().to_string();
    let (done_tx, done_rx) = std::sync::mpsc::channel::<()>();
    let watchdog = std::thread::spawn(move || {
        if done_rx.recv_timeout(limit).is_err() {
            let _ = Command::new("kill").args(["-KILL", &pid]).status();
            return true;
        }
        false
    });
    let t0 = std::time::Instant::now();
    let out = child.wait_with_output().unwrap();
    let _ = done_tx.send(());
    let killed = watchdog.join().unwrap();
    assert!(
        !killed,
        "{args:?} ran longer than {limit:?} ({:?})",
        t0.elapsed()
    );
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        out.status.code(),
    )
}

/// A fresh, empty folder `suite/name` in the tests' temporary folder.
pub fn fresh_dir(suite: &str, name: &str) -> PathBuf {
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(suite)
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// What [`rewrite_bytes`] changes: each channel's schema data by `schema(topic, data)`, each
/// message's by `message(topic, data)`, the attachments (name -> bytes) and the `rwsim`
/// metadata.
pub struct Edits<S, M, A, D> {
    /// The schema data of a channel.
    pub schema: S,
    /// A message's data.
    pub message: M,
    /// The attachments.
    pub attachments: A,
    /// The metadata.
    pub metadata: D,
}

/// Copies the recording `src` to `dst` through the mcap crate (valid CRCs and indices) with
/// `edits`: a complete recording that says something else than its run wrote, as someone
/// could send it.
pub fn rewrite_bytes<S, M, A, D>(
    src: &std::path::Path,
    dst: &std::path::Path,
    edits: Edits<S, M, A, D>,
) where
    S: FnMut(&str, &[u8]) -> Vec<u8>,
    M: FnMut(&str, &[u8]) -> Vec<u8>,
    A: FnOnce(&mut std::collections::BTreeMap<String, Vec<u8>>),
    D: FnOnce(&mut std::collections::BTreeMap<String, String>),
{
    let Edits {
        mut schema,
        mut message,
        attachments,
        metadata,
    } = edits;
    use std::collections::BTreeMap;
    let bytes = std::fs::read(src).unwrap();
    let (c, stopped) = rwsim::record::read::contents(&bytes, |_| true);
    assert!(stopped.is_none());
    let mut w = mcap::WriteOptions::new()
        .create(std::io::BufWriter::new(std::fs::File::create(dst).unwrap()))
        .unwrap();
    let mut ids = BTreeMap::new();
    for (id, ch) in &c.channels {
        let sc = &c.schemas[&ch.schema_id];
        let data = schema(&ch.topic, &sc.data);
        let sid = w.add_schema(&sc.name, &sc.encoding, &data).unwrap();
        let cid = w
            .add_channel(sid, &ch.topic, &ch.message_encoding, &BTreeMap::new())
            .unwrap();
        ids.insert(*id, (cid, ch.topic.clone()));
    }
    for (n, (id, m)) in c.messages.iter().enumerate() {
        let (cid, topic) = &ids[id];
        let header = mcap::records::MessageHeader {
            channel_id: *cid,
            sequence: n as u32,
            log_time: m.log_time,
            publish_time: m.log_time,
        };
        w.write_to_known_channel(&header, &message(topic, &m.data))
            .unwrap();
    }
    let mut att: BTreeMap<String, Vec<u8>> = c
        .attachments
        .iter()
        .map(|(k, (_, d))| (k.clone(), d.clone()))
        .collect();
    attachments(&mut att);
    for (name, data) in &att {
        w.attach(&mcap::Attachment {
            log_time: 0,
            create_time: 0,
            name: name.clone(),
            media_type: "application/octet-stream".into(),
            data: std::borrow::Cow::Borrowed(data),
        })
        .unwrap();
    }
    let mut m = c.metadata["rwsim"].clone();
    metadata(&mut m);
    w.write_metadata(&mcap::records::Metadata {
        name: "rwsim".into(),
        metadata: m,
    })
    .unwrap();
    w.finish().unwrap();
}

/// [`rewrite_bytes`] of the schemas' and messages' data only.
pub fn rewrite_data(
    src: &std::path::Path,
    dst: &std::path::Path,
    schema: impl FnMut(&str, &[u8]) -> Vec<u8>,
    message: impl FnMut(&str, &[u8]) -> Vec<u8>,
) {
    let edits = Edits {
        schema,
        message,
        attachments: |_: &mut std::collections::BTreeMap<String, Vec<u8>>| {},
        metadata: |_: &mut std::collections::BTreeMap<String, String>| {},
    };
    rewrite_bytes(src, dst, edits);
}

/// Data kept as it was, for [`Edits`].
pub fn same(_: &str, data: &[u8]) -> Vec<u8> {
    data.to_vec()
}

/// Starts a long default run (200 000 periods: 200 s simulated) recording to `out`, its stdout
/// and stderr piped, and waits until the file holds `bytes` bytes (for tests that interrupt or
/// kill a run that is writing).
pub fn long_run_until(out: &std::path::Path, bytes: u64) -> std::process::Child {
    use std::time::{Duration, Instant};
    let _ = std::fs::remove_file(out);
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_rwsim"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["run", "--set", "excitation.periods=200000", "--out"])
        .arg(out)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("rwsim starts");
    let t0 = Instant::now();
    while std::fs::metadata(out).map_or(0, |m| m.len()) < bytes {
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "the run does not record"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    child
}
