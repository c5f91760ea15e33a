"""rwsim from Python: the middle ear with a round-window Floating Mass Transducer.

The Rust crate is the single implementation; this package calls it (``rwsim._rwsim``) and
returns what the CLI's ``--json`` prints, as dicts with numpy arrays, plus trajectories and
recordings as pandas DataFrames when pandas is installed (dicts of numpy arrays otherwise).
SI units everywhere, in the field names (``_n``, ``_m``, ``_hz``, ``_s``, ``_db``).

    import rwsim
    s = rwsim.load_scenario("scenarios/preload.toml")
    f = rwsim.freq(s)                        # the paper's Section 6 per preload
    r = rwsim.run(set={"preload_n": 5e-3})   # the built-in lift-off case at 5 mN
    r.trajectory["rwm_lambda_n"]             # contact force over r.trajectory["t_s"]

Errors raise :class:`InputError` (bad scenario, key or argument: the message names the file,
the key and the allowed range, as the CLI's) or :class:`ComputationError`. Long jobs release
the GIL and stop on Ctrl-C (KeyboardInterrupt), recordings finished first.
"""

from __future__ import annotations

import contextlib
import functools
import json
import math
import os
import shutil
import tempfile
import threading
from dataclasses import dataclass, field
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _rwsim
from ._rwsim import ComputationError, InputError, RwsimError

__version__ = _rwsim.__version__

__all__ = [
    "Scenario",
    "RunResult",
    "load_scenario",
    "freq",
    "run",
    "liftoff",
    "creep",
    "population",
    "population_table",
    "calibrate",
    "design",
    "read_recording",
    "RwsimError",
    "InputError",
    "ComputationError",
]

try:  # pandas is optional
    import pandas as _pd
except ImportError:  # pragma: no cover - depends on the environment
    _pd = None


def _path(v: Any, what: str) -> str:
    """A path argument as text, or InputError naming the argument."""
    if not isinstance(v, (str, os.PathLike)):
        raise InputError(f"{what}: expected a path (str or os.PathLike), got {type(v).__name__}")
    p = os.fspath(v)
    if not isinstance(p, str):
        raise InputError(f"{what}: expected a text path, got {type(p).__name__}")
    return p


def _inputs(fn):
    """Wrong argument types and values raise :class:`InputError`, as the CLI's exit 2, instead
    of TypeError, ValueError or UnicodeEncodeError from the conversion to the Rust types."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except RwsimError:
            raise
        except (TypeError, ValueError, OverflowError, UnicodeError) as e:
            raise InputError(f"{fn.__name__}: bad argument: {e}") from None

    return wrapper


def _plain(key: str, v: Any, depth: int = 0) -> Any:
    """A ``set=`` value as plain JSON types (bool, int, float, str, list, dict), which rwsim
    then checks against the key's kind (``_rwsim.set_arguments``); anything else, a
    non-finite number or a value nested deeper than a list of tables, raises InputError."""
    if depth > 2:
        raise InputError(
            f"set: key `{key}`: the value nests too deeply (a key takes a number, text, true or "
            "false, a list of numbers or a list of tables)"
        )
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        if not math.isfinite(v):
            raise InputError(f"set: key `{key}` = {v}: must be a finite number")
        return float(v)
    if isinstance(v, str):
        return v
    if isinstance(v, np.ndarray):
        if v.ndim != 1:
            raise InputError(f"set: key `{key}`: a {v.ndim}-D array is not a scenario value (a 1-D list is)")
        v = v.tolist()
    if isinstance(v, (list, tuple)):
        return [_plain(key, x, depth + 1) for x in v]
    if isinstance(v, Mapping):
        if not all(isinstance(k, str) for k in v):
            raise InputError(f"set: key `{key}`: a table's field names must be text")
        return {k: _plain(key, x, depth + 1) for k, x in v.items()}
    raise InputError(f"set: key `{key}`: a {type(v).__name__} is not a scenario value")


def _set_arguments(set: Optional[Mapping[str, Any]]) -> List[str]:
    """``set=`` as ``--set key=value`` arguments: every key checked against rwsim's key
    registry and every value against its key's kind before any text is formed."""
    if set is None:
        return []
    if not isinstance(set, Mapping):
        raise InputError(f"set: expected a mapping of scenario keys to values, got {type(set).__name__}")
    if any(not isinstance(k, str) for k in set):
        raise InputError("set: every key must be a scenario key as text, e.g. \"preload_n\"")
    pairs = [(k, json.dumps(_plain(k, v), ensure_ascii=False, allow_nan=False)) for k, v in set.items()]
    return list(_rwsim.set_arguments(pairs))


def _frequencies(v: Any) -> List[float]:
    """``freqs_hz``: a number or a 1-D sequence of finite numbers [Hz] (not text, whose
    characters would be read as numbers); InputError otherwise."""
    what = f"freqs_hz = {v!r}: must be a list of frequencies in Hz, e.g. [500, 1000]"
    if isinstance(v, (bool, np.bool_)) or isinstance(v, (str, bytes, Mapping)):
        raise InputError(what)
    if isinstance(v, (int, float, np.integer, np.floating)):
        v = [v]
    if isinstance(v, np.ndarray):
        if v.ndim != 1:
            raise InputError(what)
        v = v.tolist()
    if not isinstance(v, (list, tuple)) or not v:
        raise InputError(what)
    out = []
    for x in v:
        if isinstance(x, (bool, np.bool_)) or not isinstance(x, (int, float, np.integer, np.floating)):
            raise InputError(what)
        if not math.isfinite(x):
            raise InputError(f"freqs_hz: {x} is not a finite frequency in Hz")
        out.append(float(x))
    return out


def _check_client(client: Any) -> None:
    """A ``client=`` must be a ``distributed.Client`` (an address is not one)."""
    if isinstance(client, (str, bytes, os.PathLike)):
        raise InputError(
            f"client = {client!r}: pass a distributed.Client, e.g. "
            f"client=distributed.Client({client!r}), not an address"
        )
    if not all(callable(getattr(client, m, None)) for m in ("submit", "scheduler_info", "cancel")):
        raise InputError(f"client: expected a distributed.Client, got {type(client).__name__}")


@dataclass(frozen=True)
class Scenario:
    """A validated scenario: the file name it came from, its TOML text and the overrides
    (``--set key=value``) applied to every case."""

    file: str
    text: str
    set: List[str] = field(default_factory=list)
    description: str = ""
    cases: List[str] = field(default_factory=list)

    def _args(self):
        return self.file, self.text, list(self.set)


ScenarioLike = Union[Scenario, str, "os.PathLike[str]", None]


@_inputs
def load_scenario(
    path_or_toml: ScenarioLike = None, set: Optional[Mapping[str, Any]] = None
) -> Scenario:
    """Loads and validates a scenario.

    ``path_or_toml``: a path to a TOML file, TOML text (anything with a newline or ``=``), a
    :class:`Scenario` (to add overrides), or None for the built-in default of ``rwsim run``.
    ``set``: overrides, ``{"preload_n": 5e-3, "excitation.periods": 20}``, as ``--set``.
    Raises :class:`InputError` with the CLI's message on bad input.
    """
    extra = _set_arguments(set)
    if isinstance(path_or_toml, Scenario):
        file, text, sets = path_or_toml.file, path_or_toml.text, list(path_or_toml.set) + extra
    elif path_or_toml is None:
        file, text, sets = "<built-in scenarios/liftoff.toml>", _rwsim.default_run_scenario(), extra
    else:
        s = os.fspath(path_or_toml)
        if isinstance(path_or_toml, str) and ("\n" in s or "=" in s) and not os.path.exists(s):
            file, text = "<string>", s
        else:
            text = _rwsim.read_text_file(s)
            file = s
        sets = extra
    info = json.loads(_rwsim.load(file, text, sets))
    return Scenario(file, text, sets, info["description"], info["cases"])


def _scenario(s: ScenarioLike, set: Optional[Mapping[str, Any]]) -> Scenario:
    if isinstance(s, Scenario) and not set:
        return s
    return load_scenario(s, set)


def _doc(result: Any) -> Any:
    """A job's document from rwsim: JSON text, with its long lists of numbers as bytes
    (``{"__f8__": k}`` for the k-th), as dicts with numpy arrays (:func:`_arrays`)."""
    if isinstance(result, str):
        return _arrays(json.loads(result))
    text, blobs = result

    def hook(d: Dict[str, Any]) -> Any:
        if len(d) == 1 and "__f8__" in d:
            return np.frombuffer(blobs[d["__f8__"]], dtype="<f8").copy()
        return d

    return _arrays(json.loads(text, object_hook=hook))


def _arrays(v: Any) -> Any:
    """JSON with every list of numbers as a numpy array (lists of lists of numbers become 2-D
    arrays); dicts, strings and lists of tables stay as they are."""
    if isinstance(v, dict):
        return {k: _arrays(x) for k, x in v.items()}
    if isinstance(v, list):
        if v and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
            return np.asarray(v, dtype=float)
        if v and all(isinstance(x, (list, np.ndarray)) for x in v):
            inner = [_arrays(x) for x in v]
            if all(isinstance(x, np.ndarray) and x.shape == inner[0].shape for x in inner):
                return np.stack(inner)
            return inner
        return [_arrays(x) for x in v]
    return v


@_inputs
def freq(scenario: ScenarioLike = None, *, set: Optional[Mapping[str, Any]] = None) -> Dict[str, Any]:
    """``rwsim freq --json``: per case the equilibrium, G_act, G_F, G_io,rev, the resonances and
    L_eq,max over ``frequencies_hz``. Lists of numbers are numpy arrays."""
    s = _scenario(scenario, set)
    return _doc(_rwsim.freq(*s._args()))


@_inputs
def liftoff(
    scenario: ScenarioLike = None,
    *,
    freqs_hz: Optional[Sequence[float]] = None,
    set: Optional[Mapping[str, Any]] = None,
    client: Any = None,
) -> Dict[str, Any]:
    """``rwsim liftoff --json``: the onset of lift-off per case and frequency (bisection on the
    time-domain engine) beside F_e,ad. ``freqs_hz``: the CLI's default 10 frequencies from
    200 Hz to 4 kHz when None. ``client``: a ``dask.distributed.Client`` to run the points on
    its cluster (:mod:`rwsim.dask`; the same document)."""
    s = _scenario(scenario, set)
    f = None if freqs_hz is None else _frequencies(freqs_hz)
    if client is not None:
        _check_client(client)
        from . import dask as _dask

        return _arrays(json.loads(_dask.liftoff_json(client, *s._args(), f)))
    return _doc(_rwsim.liftoff(*s._args(), f))


@_inputs
def creep(
    scenario: ScenarioLike,
    *,
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
    set: Optional[Mapping[str, Any]] = None,
) -> Dict[str, Any]:
    """``rwsim creep --json``: a held infeed with probes of the contact force, the first
    resonance, F_e,ad and L_eq,max. ``out``: record the hold (several cases: the label is
    appended to the file name, as in the CLI)."""
    s = _scenario(scenario, set)
    o = None if out is None else _out(out)
    return _doc(_rwsim.creep(*s._args(), o))


@_inputs
def population(
    scenario: ScenarioLike,
    *,
    set: Optional[Mapping[str, Any]] = None,
    client: Any = None,
) -> Dict[str, Any]:
    """``rwsim population --json``: the ear across a population (``[population]``):
    percentiles, the risk below the threshold, Sobol indices, the L_eq,max band and every
    sample (``sample_rows``; :func:`population_table` makes it a table). ``client``: a
    ``dask.distributed.Client`` to evaluate the ears on its cluster (:mod:`rwsim.dask`; the
    same report, byte for byte in its JSON)."""
    s = _scenario(scenario, set)
    if client is not None:
        _check_client(client)
        from . import dask as _dask

        return _arrays(json.loads(_dask.population_json(client, *s._args())))
    return _doc(_rwsim.population(*s._args()))


@_inputs
def population_table(report: Dict[str, Any]) -> Any:
    """The samples of a :func:`population` report as one row per sample: ``index``, the
    drawn values, the results (NaN for a failed sample) and ``error`` (a DataFrame with
    pandas, else a dict of numpy arrays)."""
    if not isinstance(report, Mapping) or not all(k in report for k in ("keys", "results", "sample_rows")):
        raise InputError(
            "population_table: expected the report of rwsim.population(...) (a dict with keys, "
            f"results and sample_rows), got {type(report).__name__}"
        )
    keys, names = list(report["keys"]), list(report["results"])
    rows = report["sample_rows"]
    cols: Dict[str, Any] = {"index": np.asarray([r["index"] for r in rows], dtype=np.int64)}
    for i, k in enumerate(keys):
        cols[k] = np.asarray([r["values"][i] for r in rows], dtype=float)
    for i, n in enumerate(names):
        cols[n] = np.asarray(
            [r["results"][i] if "results" in r else np.nan for r in rows], dtype=float
        )
    err = np.empty(len(rows), dtype=object)
    err[:] = [r.get("error", "") for r in rows]
    cols["error"] = err
    return _frame(cols)


@_inputs
def calibrate(
    scenario: ScenarioLike,
    data: Union[str, "os.PathLike[str]"],
    *,
    set: Optional[Mapping[str, Any]] = None,
) -> Dict[str, Any]:
    """``rwsim calibrate --data DATA --json``: the ``[calibrate]`` keys fitted to the measured
    frequency response in the CSV file ``data`` (columns f_hz, magnitude, optionally
    phase_deg, weight)."""
    s = _scenario(scenario, set)
    path = _path(data, "data")
    text = _rwsim.read_text_file(path)
    return _doc(_rwsim.calibrate(*s._args(), path, text))


@_inputs
def design(scenario: ScenarioLike, *, set: Optional[Mapping[str, Any]] = None) -> Dict[str, Any]:
    """``rwsim design --json``: per suspension stiffness of ``[design]``, the window of initial
    preloads (``window_n``) in which the lift-off limit L_eq,max stays above ``target_db`` for
    ``coverage`` of the ears (with ``[population]``) after the membrane's creep, and the output
    loss at ``low_freq_hz`` within its bound; the ``recommended_preload_n`` (the window's
    geometric middle) with its ``margin_db``; every grid point (``points``: medians over the
    ears, ``risk`` the share below the target); and ``warnings`` (where no window exists and
    why)."""
    s = _scenario(scenario, set)
    return _doc(_rwsim.design(*s._args()))


@dataclass
class RunResult:
    """One case of :func:`run`.

    ``summary``: the case as ``rwsim run --json`` gives it (lift-off, events, contact forces,
    distortion, ...). ``events``: every event (from the recording's ``/events``).
    ``trajectory``: one row per recorded sample, columns ``t_s``, the states, the absolute
    positions, the contact fields and ``fe_n`` (a DataFrame with pandas, else a dict of numpy
    arrays). ``recording``: the MCAP file if one was asked for, else None.
    """

    label: str
    summary: Dict[str, Any]
    events: List[Dict[str, Any]]
    trajectory: Any
    recording: Optional[str]


@_inputs
def run(
    scenario: ScenarioLike = None,
    *,
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
    set: Optional[Mapping[str, Any]] = None,
) -> Union[RunResult, List[RunResult]]:
    """``rwsim run``: the nonlinear ear in the time domain with unilateral contact.

    ``scenario``: as :func:`load_scenario` (None: the built-in lift-off case). ``out``: keep
    the recording there (several cases: the label is appended; after a failure or Ctrl-C it
    holds what was simulated). Without it the recording goes to a temporary folder that is
    removed on every way out, Ctrl-C included, but a failed computation: its message names
    the recording of what was simulated, kept there. Threads of one process that record to one
    path take turns, each reading back its own recording. Returns a :class:`RunResult`, or a
    list of them when the scenario has several cases.
    """
    s = _scenario(scenario, set)
    if out is None:
        # The recordings go to a temporary folder, read back and removed on every way out
        # (bad input, Ctrl-C, any exception), except a failed computation whose message names
        # the recording of what was simulated: that one is kept where it says.
        tmp = tempfile.mkdtemp(prefix="rwsim-")
        keep = False
        try:
            paths = [os.path.join(tmp, f"case{i}.mcap") for i in range(len(s.cases))]
            try:
                return _run_into(s, paths, keep=False)
            except ComputationError as e:
                keep = tmp in str(e)
                raise
        finally:
            if not keep:
                shutil.rmtree(tmp, ignore_errors=True)
    paths = _rwsim.recording_paths(_out(out), list(s.cases))
    # Another thread recording to the same path would replace the file between this call's
    # write and its read-back: the recording and its read-back hold the path's lock.
    with _path_locks(paths):
        return _run_into(s, paths, keep=True)


def _run_into(s: Scenario, paths: List[str], keep: bool) -> Union[RunResult, List[RunResult]]:
    """Runs `s` recorded to `paths` and reads each recording back (`keep`: name it in the
    result)."""
    doc = _doc(_rwsim.run(*s._args(), paths))
    results = []
    for case, path in zip(doc["cases"], paths):
        events = json.loads(_rwsim.read_recording(path, ["/events"]))["topics"]
        if not keep:
            case["recording"] = None  # read back and removed: no file to name
        results.append(
            RunResult(
                label=case["label"],
                summary=_arrays(case),
                events=events.get("/events", {}).get("messages", []),
                trajectory=_trajectory(path),
                recording=path if keep else None,
            )
        )
    return results[0] if len(results) == 1 else results


_locks_guard = threading.Lock()
_locks: Dict[str, threading.Lock] = {}


@contextlib.contextmanager
def _path_locks(paths: Sequence[str]):
    """Holds one lock per output path (by its resolved name; taken in sorted order, so that
    two calls cannot wait for each other), for the threads of this process."""
    names = sorted({os.path.realpath(p) for p in paths})
    with _locks_guard:
        locks = [_locks.setdefault(n, threading.Lock()) for n in names]
    for lock in locks:
        lock.acquire()
    try:
        yield
    finally:
        for lock in reversed(locks):
            lock.release()


def _out(v: Any) -> str:
    """An ``out=`` argument: a path to a recording file (its folder need not be this one), not
    empty, not an existing folder or device; InputError otherwise."""
    p = _path(v, "out")
    if p == "" or p.endswith(os.sep):
        raise InputError(f"out = {p!r}: must name a recording file, e.g. 'run.mcap'")
    if os.path.exists(p) and not os.path.isfile(p):
        raise InputError(
            f"out = {p!r}: exists and is not a regular file (a folder or a device); "
            "choose a path for the recording, e.g. 'run.mcap'"
        )
    return p


def _frame(cols: Dict[str, Any]) -> Any:
    """A DataFrame of the columns, which it takes as they are (not copied), with pandas; else
    the dict."""
    return _pd.DataFrame(cols, copy=False) if _pd is not None else cols


def _objects(vals: List[Any]) -> Any:
    """An object array of `vals` (strings as they are; lists and nested messages as elements)."""
    if all(isinstance(v, str) for v in vals):
        return np.asarray(vals, dtype=object)
    arr = np.empty(len(vals), dtype=object)
    arr[:] = vals
    return arr


def _tables(
    path: str,
    topics: Optional[List[str]] = None,
    time_range_s: Optional[Tuple[float, float]] = None,
    max_bytes: Optional[int] = None,
) -> Tuple[Dict[str, Any], Dict[str, Dict[str, Any]]]:
    """The recording's tables, streamed by rwsim (``_rwsim.read_tables``): its information,
    and per topic its schema and columns (``log_time_ns`` first), numbers as float arrays over
    rwsim's bytes, the rest as object arrays."""
    info, tables = _rwsim.read_tables(path, topics, time_range_s, max_bytes)
    out: Dict[str, Dict[str, Any]] = {}
    # Each column's bytes are let go once its array is made, so that the bytes and the arrays
    # are not all held at once.
    tables.reverse()
    while tables:
        topic, schema, times, columns = tables.pop()
        # rwsim hands numbers over as bytearrays in native byte order: the arrays wrap them
        # (writable, no copy).
        cols: Dict[str, Any] = {"log_time_ns": np.frombuffer(times, dtype=np.int64)}
        del times
        columns.reverse()
        while columns:
            name, kind, data = columns.pop()
            if kind == "f8":
                cols[name] = np.frombuffer(data, dtype=np.float64)
            else:
                cols[name] = _objects(json.loads(data))
            del data
        out[topic] = {"schema": schema, "columns": cols}
    return json.loads(info), out


def _trajectory(path: str) -> Any:
    """/state, /contact and /excitation side by side (each sample writes all three)."""
    _, t = _tables(path, ["/state", "/contact", "/excitation"])
    cols: Dict[str, Any] = {}
    for k in ("/state", "/contact", "/excitation"):
        if k not in t:
            continue
        for name, v in t[k]["columns"].items():
            if name == "log_time_ns":
                continue
            if name == "t_s" and "t_s" in cols:
                if not np.array_equal(cols["t_s"], v):
                    raise ComputationError("the recording's channels are not sampled together")
                continue
            cols[name] = v
    return _frame(cols)


@_inputs
def read_recording(
    path: Union[str, "os.PathLike[str]"],
    *,
    frames: bool = True,
    topics: Optional[List[str]] = None,
    time_range_s: Optional[Tuple[float, float]] = None,
    max_bytes: Optional[int] = None,
) -> Dict[str, Any]:
    """Reads any rwsim recording (MCAP), also a truncated one, in either encoding (protobuf,
    the default, or JSON) and with its chunks in zstd or uncompressed
    (``recording.compression``): the same fields under the same names.

    Returns ``{"topics": {topic: table}, "metadata": {...}, "scenario": text, "complete":
    bool, "stopped": reason or None, "crc_failures": [...]}``; each table has a column per
    field plus ``log_time_ns`` (a DataFrame with pandas, else a dict of numpy arrays). The
    file is streamed, a chunk at a time: what is held is about the size of the arrays
    returned, and reading more than ``max_bytes`` of them (default: a quarter of the memory
    available) raises InputError with the estimate. ``topics`` reads only those channels,
    ``time_range_s=(start, end)`` only the messages in that range of simulated time [s], for a
    file larger than memory. With ``frames=False`` the topics hold the raw ``{"schema",
    "log_time_ns", "messages"}`` (``topics`` applies; no time range).
    """
    p = _path(path, "path")
    if topics is not None:
        if isinstance(topics, str) or not all(isinstance(t, str) for t in topics):
            raise InputError(f"topics = {topics!r}: must be a list of topic names, such as ['/state']")
        topics = list(topics)
    if time_range_s is not None:
        try:
            a, b = (float(x) for x in time_range_s)
        except (TypeError, ValueError):
            raise InputError(f"time_range_s = {time_range_s!r}: must be (start, end) in seconds") from None
        time_range_s = (a, b)
    if max_bytes is not None and (isinstance(max_bytes, bool) or not isinstance(max_bytes, int) or max_bytes < 1):
        raise InputError(f"max_bytes = {max_bytes!r}: must be a positive whole number of bytes")
    if not frames:
        if time_range_s is not None:
            raise InputError("time_range_s: applies to frames=True only")
        return json.loads(_rwsim.read_recording(p, topics))
    info, tables = _tables(p, topics, time_range_s, max_bytes)
    info["topics"] = {k: _frame(v["columns"]) for k, v in tables.items()}
    return info
