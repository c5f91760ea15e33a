"""rwsim studies on a Dask cluster: a population's ears and a lift-off sweep's points cut into
tasks of about a second, mapped over the cluster's workers, and their lines joined by the Rust
merge into the report a single-process run gives, byte for byte in its JSON.

Each task is one shard of the job (``--shard K/N`` of the CLI, through the same code) and
returns its JSON line. The scenario (its file name, text, ``set`` arguments and the sounds it
reads) travels with the tasks, so workers need no shared file system. Ear i of a population
depends only on the seed and i, a point only on its own values: a task that Dask reruns after
a worker died gives the same line.

From Python, ``rwsim.population(scenario, client=client)`` and ``rwsim.liftoff(scenario,
client=client)``. From the shell::

    python -m rwsim.dask population SCENARIO [--scheduler tcp://HOST:8786] [--json] [--csv FILE]
    python -m rwsim.dask liftoff SCENARIO [--freqs 500,1000] [--scheduler ...] [--json]

Without ``--scheduler`` a LocalCluster with one single-threaded worker per core is started.
Dask is optional (``pip install ./python[dask]``) and imported only here.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
import uuid
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

from . import _rwsim

__all__ = ["population_json", "liftoff_json", "plan_tasks", "main", "TASK_SECONDS", "WORKER_CONFIG"]

#: Dask settings for workers that run rwsim: the statistical profiler, which samples each
#: worker's threads every 10 ms, off (it cost the 2-worker run of docs/PERFORMANCE.md 8 % of
#: its time on 2 cores). The LocalCluster of ``python -m rwsim.dask`` uses them; pass them to
#: your own cluster with ``dask.config.set(WORKER_CONFIG)`` before creating it.
WORKER_CONFIG = {"distributed.worker.profile.enabled": False}

#: The wall time a task aims at [s]: long against Dask's dispatch (milliseconds), short
#: enough that a lost worker costs little and the load stays balanced.
TASK_SECONDS = 1.0


def _payload(file: str, text: str, sets: Sequence[str]) -> Dict[str, Any]:
    """What a task needs: the scenario and the bytes of every sound it reads (the client reads
    them once; workers read nothing from their file systems). Raises InputError for a bad
    scenario before any task is sent."""
    return {
        "file": file,
        "text": text,
        "sets": list(sets),
        "sounds": dict(_rwsim.scenario_sounds(file, text, list(sets))),
    }


def _task_threads() -> Optional[int]:
    """The threads of a task's Rust job: on a worker one (one Dask thread, one core; the job
    would otherwise use every core of the node in each task), unless the user set
    RWSIM_THREADS; elsewhere the default (None). Each call gets a thread pool of its own: the
    process's environment is left alone."""
    from distributed import get_worker

    try:
        get_worker()
    except ValueError:
        return None
    return None if "RWSIM_THREADS" in os.environ else 1


def _population_task(payload: Dict[str, Any], k: int, n: int, threads: Optional[int] = None) -> str:
    p = payload
    threads = threads or _task_threads()
    return _rwsim.population_shard(p["file"], p["text"], p["sets"], k, n, p["sounds"], threads)


def _liftoff_task(
    payload: Dict[str, Any], freqs: Optional[List[float]], k: int, n: int, threads: Optional[int] = None
) -> str:
    p = payload
    threads = threads or _task_threads()
    return _rwsim.liftoff_shard(p["file"], p["text"], p["sets"], k, n, freqs, p["sounds"], threads)


def plan_tasks(items: int, seconds_per_item: float, workers: int) -> int:
    """How many tasks for ``items`` of a measured cost: about :data:`TASK_SECONDS` each, a
    multiple of the workers (so that none waits a task's length for the last one to finish),
    at most one per item."""
    if items <= 0:
        return 0
    workers = max(workers, 1)
    by_cost = math.ceil(items * max(seconds_per_item, 0.0) / TASK_SECONDS)
    return max(1, min(items, workers * math.ceil(max(by_cost, 1) / workers)))


def _workers(client: Any) -> int:
    info = client.scheduler_info()
    threads = sum(w.get("nthreads", 1) for w in info.get("workers", {}).values())
    return max(1, threads)


def _seconds(work: Callable[[], Any]) -> float:
    """Wall seconds of ``work`` (a task on one thread)."""
    t0 = time.perf_counter()
    work()
    return time.perf_counter() - t0


def _cost(shard: Callable[[int, int], str], items: int) -> float:
    """Seconds per item of a job, measured where it runs (a task of its own on a worker: the
    cluster's speed, not the client's). A shard of one item warms the worker up (its first
    job pays the process's one-time start, hundreds of ms) and is the answer for costly items
    (1 s and more); otherwise shards of growing size until one lasts 0.2 s, so that what
    every task pays once (loading the scenario, the population's plan) and the machine's
    noise weigh little. It costs about 0.3 s of a worker, or two items of a costly sweep."""
    first = _seconds(lambda: shard(1, items))
    if first >= 1.0 or items < 2:
        return first
    m = 2
    while True:
        step = math.ceil(items / m)
        got = len(range(0, items, step))
        t = _seconds(lambda: shard(1, step))
        if t >= 0.2 or got >= items:
            return t / got
        m = min(items, m * (4 if t < 0.05 else 2))


def _population_cost(payload: Dict[str, Any], items: int) -> float:
    return _cost(lambda k, n: _population_task(payload, k, n, 1), items)


def _liftoff_cost(payload: Dict[str, Any], freqs: Optional[List[float]], items: int) -> float:
    return _cost(lambda k, n: _liftoff_task(payload, freqs, k, n, 1), items)


def _one_task(client: Any, fn: Callable[..., Any], *args: Any) -> Any:
    """``fn(*args)`` on the cluster; cancelled on Ctrl-C or an error."""
    keys = _keys(fn, 1)
    try:
        return client.submit(fn, *args, key=keys[0]).result()
    except BaseException:
        _cancel(client, keys)
        raise


def _keys(fn: Callable[..., Any], n: int) -> List[str]:
    """A key for each of ``n`` tasks of ``fn``, made before any is sent: a Ctrl-C that lands
    inside ``client.submit`` (the task registered with the client, its future not yet
    returned; seen in the Ctrl-C test) still leaves the cancellation every key it must
    cancel."""
    token = uuid.uuid4().hex
    return [f"{fn.__name__}-{token}-{i}" for i in range(n)]


def _cancel(client: Any, keys: Sequence[str]) -> None:
    """Cancels the tasks of ``keys`` that the client holds (``force=True``: running ones too,
    finished ones' results released), then checks that it holds none of them, again for up to
    5 s in all. A second Ctrl-C during it does not cut it short."""
    from distributed import Future

    wanted = set(keys)
    deadline = time.monotonic() + 5.0
    while time.monotonic() < deadline:
        try:
            held = [k for k in wanted if k in client.futures]
            if not held:
                return
            client.cancel([Future(k, client) for k in held], force=True)
            time.sleep(0.05)
        except KeyboardInterrupt:
            continue


def _gather(
    client: Any,
    fn: Callable[..., str],
    args: List[Tuple[Any, ...]],
    what: str,
    progress: Optional[Callable[[str], None]],
) -> List[str]:
    """Maps ``fn`` over ``args`` on the cluster and returns the lines in task order. A line per
    finished task goes to ``progress``. On Ctrl-C (or any error), the sending of the tasks
    included, every task sent is cancelled before the exception propagates (``_cancel``)."""
    from distributed import as_completed

    keys = _keys(fn, len(args))
    futures: List[Any] = []
    lines: Dict[Any, str] = {}
    try:
        for a, key in zip(args, keys):
            futures.append(client.submit(fn, *a, key=key))
        for done, (future, line) in enumerate(as_completed(futures, with_results=True), 1):
            lines[future.key] = line
            if progress is not None:
                progress(f"{what}: task {done}/{len(futures)} done ({_summary(line)})")
    except BaseException:
        _cancel(client, keys)
        raise
    return [lines[f.key] for f in futures]


def _summary(line: str) -> str:
    v = json.loads(line)
    if "ears" in v:
        failed = sum(1 for e in v["ears"] if "error" in e)
        return f"{len(v['ears'])} ears, {failed} failed"
    beyond = len(v.get("beyond_validity") or [])
    return f"{len(v['points'])} points, {beyond} beyond validity"


def population_json(
    client: Any,
    file: str,
    text: str,
    sets: Sequence[str],
    *,
    progress: Optional[Callable[[str], None]] = None,
) -> str:
    """``rwsim population --json`` on the cluster of ``client``: the report's JSON text, the
    same as a single-process run's."""
    payload = _payload(file, text, sets)
    total = _rwsim.population_size(file, text, list(sets), payload["sounds"])
    per_item = _one_task(client, _population_cost, payload, total)
    n = plan_tasks(total, per_item, _workers(client))
    args = [(payload, k, n) for k in range(1, n + 1)]
    lines = _gather(client, _population_task, args, "population", progress)
    return _rwsim.population_merge(lines)


def liftoff_json(
    client: Any,
    file: str,
    text: str,
    sets: Sequence[str],
    freqs_hz: Optional[Sequence[float]] = None,
    *,
    progress: Optional[Callable[[str], None]] = None,
) -> str:
    """``rwsim liftoff --json`` on the cluster of ``client``: the document's JSON text, the same
    as a single-process run's."""
    payload = _payload(file, text, sets)
    freqs = None if freqs_hz is None else [float(f) for f in freqs_hz]
    total = _rwsim.liftoff_size(file, text, list(sets), freqs, payload["sounds"])
    per_item = _one_task(client, _liftoff_cost, payload, freqs, total)
    n = plan_tasks(total, per_item, _workers(client))
    args = [(payload, freqs, k, n) for k in range(1, n + 1)]
    lines = _gather(client, _liftoff_task, args, "liftoff", progress)
    return _rwsim.liftoff_merge(lines)


def _client(scheduler: Optional[str]) -> Tuple[Any, Any]:
    import dask
    from distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler), None
    with dask.config.set(WORKER_CONFIG):
        cluster = LocalCluster(n_workers=os.cpu_count() or 1, threads_per_worker=1, processes=True)
    return Client(cluster), cluster


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python -m rwsim.dask``: exit 0, 2 for bad input, 1 for a failed computation, 130 on
    Ctrl-C."""
    ap = argparse.ArgumentParser(prog="python -m rwsim.dask", description=__doc__.split("\n\n")[0])
    ap.add_argument("job", choices=["population", "liftoff"])
    ap.add_argument("scenario", help="scenario file (TOML)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--scheduler", help="address of a Dask scheduler (tcp://HOST:8786); default: a LocalCluster")
    ap.add_argument("--freqs", help="liftoff: frequencies [Hz], comma-separated")
    ap.add_argument("--json", action="store_true", help="print the report as JSON (the default)")
    ap.add_argument("--csv", metavar="FILE", help="population: one row per sample to this CSV file")
    a = ap.parse_args(argv)
    from . import RwsimError, InputError, _path

    try:
        file = _path(a.scenario, "scenario")
        text = _rwsim.read_text_file(file)
        freqs = None
        if a.freqs:
            try:
                freqs = [float(f) for f in a.freqs.split(",")]
            except ValueError:
                raise InputError(f"--freqs {a.freqs!r}: a comma-separated list of frequencies in Hz")
        if a.csv and a.job != "population":
            raise InputError("--csv: only for population")
        _payload(file, text, a.set)  # bad input is refused before any cluster starts
        client, cluster = _client(a.scheduler)
        try:
            say = lambda m: print(m, file=sys.stderr, flush=True)  # noqa: E731
            if a.job == "population":
                out = population_json(client, file, text, a.set, progress=say)
                if a.csv:
                    _write_csv(a.csv, out)
            else:
                out = liftoff_json(client, file, text, a.set, freqs, progress=say)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
        print(out)
        return 0
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except RwsimError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("interrupted: the outstanding tasks were cancelled", file=sys.stderr)
        return 130


def _write_csv(path: str, report: str) -> None:
    """The population's CSV, as ``rwsim population --csv`` writes it (the same Rust writer),
    written beside and renamed (never half a file)."""
    text = _rwsim.population_csv(report)
    tmp = f"{path}.tmp-{os.getpid()}"
    with open(tmp, "w", encoding="utf-8", newline="") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


if __name__ == "__main__":
    sys.exit(main())
