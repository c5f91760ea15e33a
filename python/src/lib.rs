//! `rwsim._rwsim`: the Python extension module behind the `rwsim` package (`python/rwsim/`).
//!
//! A thin shell over the rwsim crate, like the CLI: every job takes the scenario as its file
//! name, its TOML text and the `--set` arguments, and returns the same JSON document that the
//! CLI prints with `--json`, its long lists of numbers as bytes ([`py_doc`]; the Python
//! package turns it into dicts and numpy arrays). Errors raise `InputError` (what the CLI
//! refuses with exit 2: the message names the file, the key and the allowed range) or
//! `ComputationError` (exit 1), with the CLI's messages.
//!
//! Long computations, the loading of a scenario included, run on a worker thread with the GIL
//! released; the calling thread waits for it and checks for signals every 50 ms, so Ctrl-C
//! (KeyboardInterrupt) stops the job at its next step (a time step, a case, a start of a fit,
//! 4096 frequencies), as in the CLI.

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use rwsim::analysis::watch::RunOptions;
use rwsim::failure::{Classify, FailureKind};
use rwsim::interrupt::Interrupt;
use rwsim::scenario::{self, ScenarioSet};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

create_exception!(
    _rwsim,
    RwsimError,
    PyException,
    "An error of rwsim (the base of InputError and ComputationError)."
);
create_exception!(
    _rwsim,
    InputError,
    RwsimError,
    "Bad input: the scenario, a key, an argument or a file (the CLI's exit code 2)."
);
create_exception!(
    _rwsim,
    ComputationError,
    RwsimError,
    "A computation failed (the CLI's exit code 1): the model left its validity, the solver failed, or output could not be written."
);

fn input(e: impl std::fmt::Display) -> PyErr {
    InputError::new_err(e.to_string())
}

fn computation(e: impl std::fmt::Display) -> PyErr {
    ComputationError::new_err(e.to_string())
}

/// The exception of a job's error by its kind, as the CLI's exit code decides it
/// ([`Classify`]): `InputError` for bad input, else `ComputationError` (an interruption's
/// KeyboardInterrupt is raised by [`interruptible`] before this is reached).
fn job_error(e: impl Classify + std::fmt::Display) -> PyErr {
    match e.kind() {
        FailureKind::Input => input(e),
        FailureKind::Computation | FailureKind::Interrupted => computation(e),
    }
}

fn to_json<T: serde::Serialize>(v: &T) -> PyResult<String> {
    serde_json::to_string(v).map_err(computation)
}

/// Lists of at least this many numbers travel to Python as bytes ([`py_doc`]).
const BYTES_FROM: usize = 256;

/// A job's document for Python: its JSON text, with every list of at least [`BYTES_FROM`]
/// numbers taken out as little-endian f64 bytes and replaced by `{"__f8__": k}` (k: the
/// index in the list of bytes), which the package turns into numpy arrays. Made without the
/// GIL. (Parsing the JSON of 10^7 numbers took Python 17 s, in one call that Ctrl-C cannot
/// stop.)
fn py_doc<T: serde::Serialize + Sync>(
    py: Python<'_>,
    v: &T,
) -> PyResult<(String, Vec<Py<pyo3::types::PyBytes>>)> {
    fn take(v: &mut serde_json::Value, blobs: &mut Vec<Vec<u8>>) {
        match v {
            serde_json::Value::Array(a)
                if a.len() >= BYTES_FROM && a.iter().all(serde_json::Value::is_number) =>
            {
                let b = a
                    .iter()
                    .flat_map(|x| x.as_f64().unwrap_or(f64::NAN).to_le_bytes())
                    .collect();
                blobs.push(b);
                *v = serde_json::json!({ "__f8__": blobs.len() - 1 });
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(|x| take(x, blobs)),
            serde_json::Value::Object(o) => o.values_mut().for_each(|x| take(x, blobs)),
            _ => {}
        }
    }
    let (json, blobs) = py
        .detach(|| {
            let mut value = serde_json::to_value(v)?;
            let mut blobs = Vec::new();
            take(&mut value, &mut blobs);
            serde_json::to_string(&value).map(|j| (j, blobs))
        })
        .map_err(computation)?;
    let blobs = blobs
        .iter()
        .map(|b| pyo3::types::PyBytes::new(py, b).unbind())
        .collect();
    Ok((json, blobs))
}

/// A job's result for Python ([`py_doc`]).
type PyDoc = (String, Vec<Py<pyo3::types::PyBytes>>);

/// Loads and validates a scenario (as the CLI does with a file and `--set`), with the GIL
/// released and Ctrl-C checked ([`interruptible`]): a file of 16 000 cases takes about a
/// second.
fn load_set(py: Python<'_>, file: &str, text: &str, sets: &[String]) -> PyResult<ScenarioSet> {
    load_set_from(py, file, text, sets, &scenario::load::files_beside(file))
}

/// [`load_set`] with the sound files taken from `sounds`.
fn load_set_from(
    py: Python<'_>,
    file: &str,
    text: &str,
    sets: &[String],
    sounds: &rwsim::audio::SoundFiles,
) -> PyResult<ScenarioSet> {
    interruptible(py, |flag| {
        scenario::load_str_interruptible(file, text, sets, sounds, flag)
    })?
    .map_err(input)
}

/// Runs `work` on a worker thread with the GIL released, handing it an interrupt; the calling
/// thread waits, checking for signals every 50 ms. On Ctrl-C the interrupt is raised, the
/// worker stops at its next step, and the KeyboardInterrupt is raised once it has (recordings
/// are finished first).
fn interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(Interrupt<'_>) -> T + Send,
) -> PyResult<T> {
    interruptible_on(py, None, work)
}

/// [`interruptible`] on a thread pool of its own of `threads` threads (the default,
/// `RWSIM_THREADS` or one per core, where None): the parallel parts of `work` run there.
fn interruptible_on<T: Send>(
    py: Python<'_>,
    threads: Option<usize>,
    work: impl FnOnce(Interrupt<'_>) -> T + Send,
) -> PyResult<T> {
    if threads == Some(0) {
        return Err(input("threads: must be at least 1"));
    }
    let flag = AtomicBool::new(false);
    let waiter = std::thread::current();
    std::thread::scope(|s| {
        let worker = s.spawn(|| {
            let r = rwsim::analysis::parallel::in_pool(threads, || work(Interrupt::on(&flag)));
            waiter.unpark();
            r
        });
        let mut pending: Option<PyErr> = None;
        while !worker.is_finished() {
            if pending.is_none() {
                if let Err(e) = py.check_signals() {
                    flag.store(true, Ordering::SeqCst);
                    pending = Some(e);
                }
            }
            py.detach(|| std::thread::park_timeout(Duration::from_millis(50)));
        }
        let r = worker
            .join()
            .map_err(|_| computation("the computation panicked"))?
            .map_err(|e| computation(format!("cannot start the thread pool: {e}")))?;
        match pending {
            Some(e) => Err(e),
            None => Ok(r),
        }
    })
}

/// The recording path of each case of a run recorded to `out`, as the CLI names them (`out`
/// itself for one case, else its stem plus the case's label).
#[pyfunction]
fn recording_paths(out: &str, labels: Vec<String>) -> Vec<String> {
    let single = labels.len() == 1;
    labels
        .iter()
        .map(|l| {
            rwsim::analysis::watch::case_file(
                std::path::Path::new(out),
                l,
                single,
                rwsim::analysis::watch::CaseFile::Recording,
            )
            .display()
            .to_string()
        })
        .collect()
}

/// The built-in default scenario of `rwsim run` (scenarios/liftoff.toml).
#[pyfunction]
fn default_run_scenario() -> &'static str {
    rwsim::DEFAULT_RUN_SCENARIO
}

/// Validates a scenario; returns JSON `{"file", "description", "cases": [labels]}`.
#[pyfunction]
#[pyo3(signature = (file, text, sets))]
fn load(py: Python<'_>, file: &str, text: &str, sets: Vec<String>) -> PyResult<String> {
    let set = load_set(py, file, text, &sets)?;
    let labels: Vec<&str> = set.cases.iter().map(|c| c.label.as_str()).collect();
    let description = set
        .cases
        .first()
        .map_or("", |c| c.scenario.description.as_str());
    to_json(&serde_json::json!({
        "file": set.file,
        "description": description,
        "cases": labels,
    }))
}

/// `rwsim freq --json`.
#[pyfunction]
#[pyo3(signature = (file, text, sets))]
fn freq(py: Python<'_>, file: &str, text: &str, sets: Vec<String>) -> PyResult<PyDoc> {
    let set = load_set(py, file, text, &sets)?;
    let report = interruptible(py, |flag| {
        rwsim::analysis::freq::run_interruptible(&set, flag)
    })?
    .map_err(input)?;
    py_doc(py, &report)
}

/// `rwsim run --json`, each case recorded to its path of `outs` (one per case, in order).
#[pyfunction]
#[pyo3(signature = (file, text, sets, outs))]
fn run(
    py: Python<'_>,
    file: &str,
    text: &str,
    sets: Vec<String>,
    outs: Vec<String>,
) -> PyResult<PyDoc> {
    use rwsim::analysis::run::run_cases;
    let set = load_set(py, file, text, &sets)?;
    require_implanted(&set, "run")?;
    if outs.len() != set.cases.len() {
        return Err(input(format!(
            "{} recording paths for {} cases",
            outs.len(),
            set.cases.len()
        )));
    }
    let paths: Vec<PathBuf> = outs.iter().map(PathBuf::from).collect();
    let results = interruptible(py, |flag| {
        let options = RunOptions {
            interrupt: flag,
            progress: None,
            ..Default::default()
        };
        run_cases(&set, &paths, options)
    })?;
    let mut cases = Vec::new();
    for r in results {
        match r {
            Ok(c) => cases.push(c),
            Err(e) => return Err(job_error(e)),
        }
    }
    py_doc(py, &serde_json::json!({ "cases": cases }))
}

/// `rwsim liftoff --json` at `freqs_hz` (the CLI's default frequencies when None).
#[pyfunction]
#[pyo3(signature = (file, text, sets, freqs_hz=None))]
fn liftoff(
    py: Python<'_>,
    file: &str,
    text: &str,
    sets: Vec<String>,
    freqs_hz: Option<Vec<f64>>,
) -> PyResult<String> {
    let set = load_set(py, file, text, &sets)?;
    let freqs = liftoff_points(&set, freqs_hz)?;
    let results = interruptible(py, |flag| {
        rwsim::analysis::liftoff::run(&set, &freqs, None, flag)
    })?;
    let (points, beyond) = liftoff_document(results)?;
    liftoff_json(&points, &beyond)
}

/// `rwsim creep --json`, recorded to `out` (with several cases, each label appended) if given.
#[pyfunction]
#[pyo3(signature = (file, text, sets, out=None))]
fn creep(
    py: Python<'_>,
    file: &str,
    text: &str,
    sets: Vec<String>,
    out: Option<String>,
) -> PyResult<PyDoc> {
    let set = load_set(py, file, text, &sets)?;
    require_implanted(&set, "creep")?;
    let several = set.cases.len() > 1;
    let out = out.map(PathBuf::from);
    let results = interruptible(py, |flag| {
        let options = RunOptions {
            interrupt: flag,
            progress: None,
            ..Default::default()
        };
        rwsim::analysis::creep::run(&set, out.as_deref(), several, options)
    })?;
    let mut cases = Vec::new();
    for r in results {
        match r {
            Ok(c) => cases.push(c),
            Err(e) => return Err(job_error(e)),
        }
    }
    py_doc(py, &serde_json::json!({ "cases": cases }))
}

/// `rwsim population --json`, as its JSON text (the Dask path compares it byte for byte; its
/// lists are short, one per sample).
#[pyfunction]
#[pyo3(signature = (file, text, sets))]
fn population(py: Python<'_>, file: &str, text: &str, sets: Vec<String>) -> PyResult<String> {
    let set = load_set(py, file, text, &sets)?;
    let r = interruptible(py, |flag| rwsim::population::run(&set, flag))?;
    match r {
        Ok(r) => to_json(&r),
        Err(e) => Err(job_error(e)),
    }
}

/// `rwsim population --csv` of a population's report (its `--json` text), written by the
/// CLI's own CSV writer: the Dask path's CSV is the CLI's, byte for byte.
#[pyfunction]
fn population_csv(report: &str) -> PyResult<String> {
    #[derive(serde::Deserialize)]
    struct Report {
        keys: Vec<String>,
        results: Vec<String>,
        sample_rows: Vec<rwsim::population::EarRow>,
    }
    let r: Report = serde_json::from_str(report)
        .map_err(|e| input(format!("not the JSON report of a population: {e}")))?;
    let mut out = Vec::new();
    rwsim::report::csv::write_population_csv(&r.keys, &r.results, &r.sample_rows, &mut out)
        .map_err(computation)?;
    String::from_utf8(out).map_err(computation)
}

/// `rwsim design --json`.
#[pyfunction]
#[pyo3(signature = (file, text, sets))]
fn design(py: Python<'_>, file: &str, text: &str, sets: Vec<String>) -> PyResult<PyDoc> {
    use rwsim::design::Progress;
    let set = load_set(py, file, text, &sets)?;
    let r = interruptible(py, |flag| {
        rwsim::design::run(
            &set,
            Progress {
                interrupt: flag,
                done: None,
            },
        )
    })?;
    match r {
        Ok(r) => py_doc(py, &r),
        Err(e) => Err(job_error(e)),
    }
}

/// `rwsim calibrate --json` with the data's CSV text.
#[pyfunction]
#[pyo3(signature = (file, text, sets, data_file, data_text))]
fn calibrate(
    py: Python<'_>,
    file: &str,
    text: &str,
    sets: Vec<String>,
    data_file: &str,
    data_text: &str,
) -> PyResult<PyDoc> {
    use rwsim::study::StudyError;
    let set = load_set(py, file, text, &sets)?;
    let err = |e: StudyError| job_error(e);
    let data = rwsim::calibrate::Data::parse(data_file, data_text).map_err(err)?;
    let c = interruptible(py, |flag| {
        rwsim::calibrate::run_interruptible(&set, &data, flag)
    })?
    .map_err(err)?;
    py_doc(py, &c)
}

/// The messages of any rwsim recording, also a truncated one, streamed: JSON `{"topics":
/// {topic: {"schema", "log_time_ns": [...], "messages": [...]}}, "metadata", "scenario",
/// "complete", "stopped", "crc_failures"}` (`stopped`: where and why the reading stopped
/// before the file's end, if it did). With `topics`, only those.
#[pyfunction]
#[pyo3(signature = (path, topics=None))]
fn read_recording(py: Python<'_>, path: &str, topics: Option<Vec<String>>) -> PyResult<String> {
    let mut walk = rwsim::record::walk::Walker::open(std::path::Path::new(path)).map_err(input)?;
    let out = interruptible(py, |flag| {
        let mut out = serde_json::Map::new();
        let mut decoder = rwsim::record::decode::Decoder::default();
        while let Some((m, head)) = walk.next() {
            if flag.raised() {
                return Err(computation("interrupted"));
            }
            let topic = head.topic(m.channel);
            if topics
                .as_ref()
                .is_some_and(|t| !t.iter().any(|w| w == topic))
            {
                continue;
            }
            if !out.contains_key(topic) {
                let schema = head.schema_name(m.channel);
                let t = serde_json::json!({"schema": schema, "log_time_ns": [], "messages": []});
                out.insert(topic.to_string(), t);
            }
            let data = decoder
                .json_streamed(head, m.channel, m.data)
                .map_err(|e| input(format!("{path}: a message on {topic} cannot be read: {e}")))?;
            let t = &mut out[topic];
            t["log_time_ns"]
                .as_array_mut()
                .expect("a list")
                .push(m.log_time.into());
            t["messages"].as_array_mut().expect("a list").push(data);
        }
        let (head, end) = walk.finish();
        to_json(&serde_json::json!({
            "topics": out,
            "metadata": head.metadata.get("rwsim").cloned().unwrap_or_default(),
            "scenario": scenario_text(&head),
            "complete": end.complete && head.crc_failures.is_empty(),
            "stopped": end.cut,
            "crc_failures": head.crc_failures,
        }))
    })?;
    out
}

/// The attached scenario of a recording, if any.
fn scenario_text(head: &rwsim::record::walk::Head) -> Option<String> {
    head.attachments
        .get("scenario.toml")
        .and_then(|(_, d)| String::from_utf8(d.clone()).ok())
}

/// One column for Python: its name, its kind (`f8`: doubles in native byte order; `json`: a
/// JSON list) and its bytes (a `bytearray`).
type PyColumn = (String, &'static str, Py<PyAny>);

/// The tables of a recording, streamed ([`rwsim::record::columns`]): the JSON text of
/// `{"metadata", "scenario", "complete", "stopped", "crc_failures"}`, and per topic its
/// schema, its log times (int64 in native byte order) and its columns, each a `bytearray`
/// that numpy wraps without a copy. `max_bytes`: the most the tables may hold (default: a
/// quarter of the memory available).
#[pyfunction]
#[pyo3(signature = (path, topics=None, time_range_s=None, max_bytes=None))]
#[allow(clippy::type_complexity)]
fn read_tables(
    py: Python<'_>,
    path: &str,
    topics: Option<Vec<String>>,
    time_range_s: Option<(f64, f64)>,
    max_bytes: Option<u64>,
) -> PyResult<(String, Vec<(String, String, Py<PyAny>, Vec<PyColumn>)>)> {
    use rwsim::record::columns::{Column, Selection};
    if let Some((a, b)) = time_range_s {
        if !(a.is_finite() && b.is_finite() && 0.0 <= a && a <= b) {
            return Err(input(format!(
                "time_range_s = ({a}, {b}): must be two finite times in seconds, 0 <= start <= end"
            )));
        }
    }
    let selection = Selection {
        topics,
        time_range_s,
        max_bytes: max_bytes
            .unwrap_or_else(|| rwsim::record::columns::available_memory_bytes() / 4),
    };
    let read = interruptible(py, |flag| {
        rwsim::record::columns::read(std::path::Path::new(path), &selection, flag)
    })?;
    let t = read.map_err(job_error)?;
    let info = to_json(&serde_json::json!({
        "metadata": t.head.metadata.get("rwsim").cloned().unwrap_or_default(),
        "scenario": scenario_text(&t.head),
        "complete": t.end.complete && t.head.crc_failures.is_empty(),
        "stopped": t.end.cut,
        "crc_failures": t.head.crc_failures,
    }))?;
    // Numbers as a bytearray in native byte order, which numpy wraps without a copy (a
    // writable array); each column's vector is freed once it is copied.
    let bytes = |b: &[u8]| pyo3::types::PyByteArray::new(py, b).into_any().unbind();
    let mut tables = Vec::new();
    for (topic, table) in t.tables {
        let times: Vec<u8> = table
            .log_time_ns
            .iter()
            .flat_map(|t| (*t as i64).to_ne_bytes())
            .collect();
        let mut columns = Vec::new();
        for (name, c) in table.columns {
            let column = match c {
                Column::Numbers(v) => (name, "f8", bytes(bytemuck::cast_slice(&v))),
                Column::Values(v) => (
                    name,
                    "json",
                    bytes(&serde_json::to_vec(&v).map_err(computation)?),
                ),
            };
            columns.push(column);
        }
        tables.push((topic, table.schema, bytes(&times), columns));
    }
    Ok((info, tables))
}

/// `set=` as `--set` arguments: each (key, value as JSON) checked by
/// [`rwsim::scenario::set_argument`] (the key against the registry, the value against the
/// key's kind) before any text is formed; `InputError` naming the key otherwise.
#[pyfunction]
fn set_arguments(pairs: Vec<(String, String)>) -> PyResult<Vec<String>> {
    pairs
        .iter()
        .map(|(key, json)| {
            let v: serde_json::Value = serde_json::from_str(json)
                .map_err(|e| input(format!("set `{}`: {e}", key.escape_debug())))?;
            let v =
                toml_value(&v).map_err(|m| input(format!("set `{}`: {m}", key.escape_debug())))?;
            scenario::set_argument(key, &v).map_err(input)
        })
        .collect()
}

/// A JSON value as TOML (JSON has no value TOML lacks but null).
fn toml_value(v: &serde_json::Value) -> Result<toml::Value, String> {
    use serde_json::Value as J;
    Ok(match v {
        J::Null => return Err("None is not a scenario value".into()),
        J::Bool(b) => toml::Value::Boolean(*b),
        J::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) => toml::Value::Integer(i),
            (None, Some(f)) if n.is_f64() => toml::Value::Float(f),
            _ => return Err(format!("the whole number {n} is beyond the range of a key")),
        },
        J::String(s) => toml::Value::String(s.clone()),
        J::Array(a) => toml::Value::Array(a.iter().map(toml_value).collect::<Result<_, _>>()?),
        J::Object(o) => toml::Value::Table(
            o.iter()
                .map(|(k, x)| Ok((k.clone(), toml_value(x)?)))
                .collect::<Result<_, String>>()?,
        ),
    })
}

/// The text of a file the user names (a scenario, a data CSV): a regular file (a FIFO is
/// refused, not waited on), UTF-8, as the CLI reads it; `InputError` naming the file
/// otherwise.
#[pyfunction]
fn read_text_file(path: &str) -> PyResult<String> {
    rwsim::files::read_input_text(std::path::Path::new(path), rwsim::files::MAX_TEXT_BYTES)
        .map_err(input)
}

/// A scenario loaded with its sounds from `sounds` (name as the scenario gives it -> the
/// file's bytes: a cluster's task, which reads nothing from the file system), or from the
/// scenario's folder where None.
fn load_set_with(
    py: Python<'_>,
    file: &str,
    text: &str,
    sets: &[String],
    sounds: Option<std::collections::BTreeMap<String, Vec<u8>>>,
) -> PyResult<ScenarioSet> {
    match sounds {
        None => load_set(py, file, text, sets),
        Some(m) => {
            let files = rwsim::audio::SoundFiles::Attached(
                m.into_iter()
                    .map(|(k, v)| (k, std::sync::Arc::new(v)))
                    .collect(),
            );
            load_set_from(py, file, text, sets, &files)
        }
    }
}

/// The sound files a scenario reads (by the name it gives them -> their bytes), so that they
/// can travel with a cluster's tasks.
#[pyfunction]
#[pyo3(signature = (file, text, sets))]
fn scenario_sounds(
    py: Python<'_>,
    file: &str,
    text: &str,
    sets: Vec<String>,
) -> PyResult<std::collections::BTreeMap<String, Vec<u8>>> {
    let set = load_set(py, file, text, &sets)?;
    Ok(set
        .cases
        .iter()
        .filter_map(|c| c.validated.sound.as_ref())
        .map(|s| (s.file.clone(), s.file_bytes.as_ref().clone()))
        .collect())
}

/// The ears a population evaluates (N, or N (d + 2) with sensitivities); `InputError` where
/// the scenario allows no population.
#[pyfunction]
#[pyo3(signature = (file, text, sets, sounds=None))]
fn population_size(
    py: Python<'_>,
    file: &str,
    text: &str,
    sets: Vec<String>,
    sounds: Option<std::collections::BTreeMap<String, Vec<u8>>>,
) -> PyResult<usize> {
    let set = load_set_with(py, file, text, &sets, sounds)?;
    Ok(rwsim::population::plan(&set).map_err(input)?.len())
}

/// `rwsim population --shard K/N`: the JSON line of shard `k` of `n` (1-based), on `threads`
/// threads (`RWSIM_THREADS` or one per core where None).
#[pyfunction]
#[pyo3(signature = (file, text, sets, k, n, sounds=None, threads=None))]
#[allow(clippy::too_many_arguments)]
fn population_shard(
    py: Python<'_>,
    file: &str,
    text: &str,
    sets: Vec<String>,
    k: usize,
    n: usize,
    sounds: Option<std::collections::BTreeMap<String, Vec<u8>>>,
    threads: Option<usize>,
) -> PyResult<String> {
    let set = load_set_with(py, file, text, &sets, sounds)?;
    let shard = shard_of(k, n)?;
    let plan = rwsim::population::plan(&set).map_err(input)?;
    let ears = interruptible_on(py, threads, |flag| {
        rwsim::population::evaluate(&set, &plan, Some(shard), flag)
    })?;
    match ears {
        Ok(ears) => to_json(&rwsim::population::ShardLine::new(&set, &plan, ears)),
        Err(e) => Err(job_error(e)),
    }
}

/// `rwsim merge` of population shard lines: the report a single run gives.
#[pyfunction]
fn population_merge(lines: Vec<String>) -> PyResult<String> {
    let report = rwsim::population::merge_shard_lines(
        lines
            .iter()
            .enumerate()
            .map(|(i, l)| (format!("task {}", i + 1), l.as_str())),
    )
    .map_err(input)?;
    to_json(&report)
}

/// Shard `k` of `n`, 1-based (`InputError` otherwise).
fn shard_of(k: usize, n: usize) -> PyResult<rwsim::analysis::shard::Shard> {
    format!("{k}/{n}")
        .parse::<rwsim::analysis::shard::Shard>()
        .map_err(input)
}

/// The lift-off points of a scenario at `freqs_hz` (the CLI's default where None): their
/// count, checked as the single-process job checks them.
fn liftoff_points(set: &ScenarioSet, freqs_hz: Option<Vec<f64>>) -> PyResult<Vec<f64>> {
    require_implanted(set, "liftoff")?;
    let freqs = freqs_hz.unwrap_or_else(|| rwsim::analysis::liftoff::frequencies_for(set));
    if let Some(f) = freqs.iter().find(|f| !(f.is_finite() && **f > 0.0)) {
        return Err(input(format!("freqs_hz: {f} is not a frequency > 0 Hz")));
    }
    Ok(freqs)
}

/// The lift-off points a sweep evaluates (cases x frequencies).
#[pyfunction]
#[pyo3(signature = (file, text, sets, freqs_hz=None, sounds=None))]
fn liftoff_size(
    py: Python<'_>,
    file: &str,
    text: &str,
    sets: Vec<String>,
    freqs_hz: Option<Vec<f64>>,
    sounds: Option<std::collections::BTreeMap<String, Vec<u8>>>,
) -> PyResult<usize> {
    let set = load_set_with(py, file, text, &sets, sounds)?;
    let freqs = liftoff_points(&set, freqs_hz)?;
    Ok(rwsim::analysis::liftoff::point_count(&set, &freqs))
}

/// `rwsim liftoff --shard K/N` as one JSON line: `{"points": [...], "total": T, "job": J}`,
/// with the points beyond the model's validity as `"beyond_validity"`; a point that failed
/// otherwise raises `ComputationError`, as the single-process job does. On `threads` threads
/// (`RWSIM_THREADS` or one per core where None).
#[pyfunction]
#[pyo3(signature = (file, text, sets, k, n, freqs_hz=None, sounds=None, threads=None))]
#[allow(clippy::too_many_arguments)]
fn liftoff_shard(
    py: Python<'_>,
    file: &str,
    text: &str,
    sets: Vec<String>,
    k: usize,
    n: usize,
    freqs_hz: Option<Vec<f64>>,
    sounds: Option<std::collections::BTreeMap<String, Vec<u8>>>,
    threads: Option<usize>,
) -> PyResult<String> {
    let set = load_set_with(py, file, text, &sets, sounds)?;
    let freqs = liftoff_points(&set, freqs_hz)?;
    let shard = shard_of(k, n)?;
    let total = rwsim::analysis::liftoff::point_count(&set, &freqs);
    let job =
        rwsim::analysis::shard::JobId::of(rwsim::analysis::shard::JobKind::Liftoff, &set, &freqs);
    let results = interruptible_on(py, threads, |flag| {
        rwsim::analysis::liftoff::run(&set, &freqs, Some(shard), flag)
    })?;
    let (points, beyond) = liftoff_document(results)?;
    to_json(&serde_json::json!({
        "points": points, "beyond_validity": beyond, "total": total, "job": job
    }))
}

/// The points and the points beyond validity of a sweep's results; the other failures raise
/// `ComputationError` (all of them, joined).
fn liftoff_document(
    results: Vec<
        Result<rwsim::analysis::liftoff::LiftoffPoint, rwsim::analysis::liftoff::LiftoffError>,
    >,
) -> PyResult<(
    Vec<rwsim::analysis::liftoff::LiftoffPoint>,
    Vec<rwsim::analysis::liftoff::BeyondValidity>,
)> {
    let mut points = Vec::new();
    let mut beyond = Vec::new();
    let mut errors = Vec::new();
    for r in results {
        match r {
            Ok(p) => points.push(p),
            Err(e) => match e.beyond() {
                Some(b) => beyond.push(b),
                None => errors.push(e.to_string()),
            },
        }
    }
    if !errors.is_empty() {
        return Err(computation(errors.join("; ")));
    }
    Ok((points, beyond))
}

/// The `liftoff` document: the points, and the points beyond validity where there are any.
fn liftoff_json(
    points: &[rwsim::analysis::liftoff::LiftoffPoint],
    beyond: &[rwsim::analysis::liftoff::BeyondValidity],
) -> PyResult<String> {
    let mut doc = serde_json::json!({ "points": points });
    if !beyond.is_empty() {
        doc["beyond_validity"] = serde_json::to_value(beyond).map_err(computation)?;
    }
    to_json(&doc)
}

/// `rwsim merge` of lift-off shard lines ([`liftoff_shard`]): the document a single run gives,
/// every point there once.
#[pyfunction]
fn liftoff_merge(lines: Vec<String>) -> PyResult<String> {
    // Each task's line as the CLI's shard lines: one for the points, one for those beyond.
    let mut split = Vec::new();
    for l in &lines {
        let v: serde_json::Value = serde_json::from_str(l).map_err(input)?;
        let (total, job) = (v["total"].clone(), v["job"].clone());
        split.push(
            serde_json::json!({"points": v["points"], "total": total, "job": job}).to_string(),
        );
        split.push(
            serde_json::json!({"beyond_validity": v["beyond_validity"], "total": total, "job": job})
                .to_string(),
        );
    }
    let merged = rwsim::analysis::merge::merge_lines(
        split
            .iter()
            .enumerate()
            .map(|(i, l)| (format!("task {}", i / 2 + 1), l.as_str())),
    )
    .map_err(input)?;
    let points: Vec<rwsim::analysis::liftoff::LiftoffPoint> =
        serde_json::from_value(merged["points"].clone()).map_err(input)?;
    let beyond: Vec<rwsim::analysis::liftoff::BeyondValidity> = match merged.get("beyond_validity")
    {
        Some(b) => serde_json::from_value(b.clone()).map_err(input)?,
        None => Vec::new(),
    };
    liftoff_json(&points, &beyond)
}

/// The time-domain jobs need the implanted ear (the CLI's message).
fn require_implanted(set: &ScenarioSet, job: &str) -> PyResult<()> {
    rwsim::analysis::require_implanted(set, job).map_err(input)
}

/// The extension module.
#[pymodule]
fn _rwsim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("RwsimError", m.py().get_type::<RwsimError>())?;
    m.add("InputError", m.py().get_type::<InputError>())?;
    m.add("ComputationError", m.py().get_type::<ComputationError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(default_run_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(recording_paths, m)?)?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(population_csv, m)?)?;
    m.add_function(wrap_pyfunction!(freq, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(liftoff, m)?)?;
    m.add_function(wrap_pyfunction!(creep, m)?)?;
    m.add_function(wrap_pyfunction!(population, m)?)?;
    m.add_function(wrap_pyfunction!(calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(design, m)?)?;
    m.add_function(wrap_pyfunction!(read_recording, m)?)?;
    m.add_function(wrap_pyfunction!(read_tables, m)?)?;
    m.add_function(wrap_pyfunction!(read_text_file, m)?)?;
    m.add_function(wrap_pyfunction!(set_arguments, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_sounds, m)?)?;
    m.add_function(wrap_pyfunction!(population_size, m)?)?;
    m.add_function(wrap_pyfunction!(population_shard, m)?)?;
    m.add_function(wrap_pyfunction!(population_merge, m)?)?;
    m.add_function(wrap_pyfunction!(liftoff_size, m)?)?;
    m.add_function(wrap_pyfunction!(liftoff_shard, m)?)?;
    m.add_function(wrap_pyfunction!(liftoff_merge, m)?)?;
    Ok(())
}
