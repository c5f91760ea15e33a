"""rwsim studies on Dask (rwsim.population / rwsim.liftoff with client=, python -m rwsim.dask)
with a LocalCluster of 2 worker processes: the reports equal the single-process runs byte for
byte in their JSON, a worker killed mid-study changes nothing, a bad scenario raises InputError
before any task and leaves the cluster usable, and Ctrl-C cancels every outstanding task."""
import json
import os
import queue
import signal
import subprocess
import sys
import textwrap
import threading
import time

import pytest

import rwsim
from rwsim import _rwsim
from conftest import REPO, cli

distributed = pytest.importorskip("distributed")
import rwsim.dask  # noqa: E402

POPULATION = REPO / "scenarios" / "population.toml"
PRELOAD = REPO / "scenarios" / "preload.toml"


@pytest.fixture(scope="module")
def client():
    import dask

    with dask.config.set(rwsim.dask.WORKER_CONFIG):
        cluster = distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        )
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def args(path, sets):
    text = path.read_text()
    return str(path), text, [f"{k}={v}" for k, v in sets.items()]


def test_population_on_the_cluster_is_the_single_process_report_byte_for_byte(client):
    sets = {"population.samples": 64}
    whole = _rwsim.population(*args(POPULATION, sets))
    lines = []
    got = rwsim.dask.population_json(client, *args(POPULATION, sets), progress=lines.append)
    assert got == whole
    assert lines and all("population: task" in l for l in lines)
    # The package's call: the same dict as without a client.
    assert json.dumps(rwsim.population(POPULATION, set=sets, client=client), default=list) == json.dumps(
        rwsim.population(POPULATION, set=sets), default=list
    )


def test_liftoff_on_the_cluster_is_the_single_process_document_byte_for_byte(client):
    sets = {"excitation.periods": 20}
    freqs = [500.0, 2000.0]
    whole = _rwsim.liftoff(*args(PRELOAD, sets), freqs)
    assert rwsim.dask.liftoff_json(client, *args(PRELOAD, sets), freqs) == whole


def test_tasks_last_about_a_second_from_the_measured_cost(client):
    plan = rwsim.dask.plan_tasks
    assert plan(4096, 1e-3, 2) == 6      # 4.1 s of work: six tasks of 0.7 s, three per worker
    assert plan(4096, 1e-3, 1) == 5      # one worker: five tasks of 0.8 s
    assert plan(10, 1e-3, 2) == 2        # little work: still one task per worker
    assert plan(3, 10.0, 8) == 3         # never more tasks than items
    assert plan(0, 1.0, 2) == 0
    # The cost measured on a worker: within a factor 2 of a single-core run of the whole
    # population (its report's evaluation, timed here with one thread). This machine's speed
    # moves by 2x between minutes: each side is the faster of two measurements, taken in
    # turn (one pair measured 0.48 once, in a run where pairs are 0.77-1.11).
    path, text, sets = args(POPULATION, {"population.samples": 256})
    payload = rwsim.dask._payload(path, text, sets)
    total = _rwsim.population_size(path, text, sets)
    per_items, wholes = [], []
    for _ in range(2):
        per_items.append(rwsim.dask._one_task(client, rwsim.dask._population_cost, payload, total))
        os.environ["RWSIM_THREADS"] = "1"
        try:
            t0 = time.perf_counter()
            _rwsim.population(path, text, sets)
            wholes.append(time.perf_counter() - t0)
        finally:
            del os.environ["RWSIM_THREADS"]
    per_item, whole = min(per_items), min(wholes)
    assert 0.5 < per_item * total / whole < 2.0, (per_items, total, wholes)


def test_a_worker_killed_mid_study_leaves_the_report_unchanged(client, monkeypatch):
    sets = {"population.samples": 2048, "population.sensitivities": "false"}
    # Tasks of about 0.1 s: tasks are still queued and running when the worker dies.
    monkeypatch.setattr(rwsim.dask, "TASK_SECONDS", 0.1)
    whole = _rwsim.population(*args(POPULATION, sets))
    pids = list(client.run(os.getpid).values())
    killed = []

    def kill_one(message):
        # After the first finished task, a worker dies the hard way; Dask reschedules its
        # tasks on the other (and on the worker the nanny restarts).
        if not killed:
            os.kill(pids[0], signal.SIGKILL)
            killed.append(pids[0])

    got = rwsim.dask.population_json(client, *args(POPULATION, sets), progress=kill_one)
    assert killed and got == whole
    client.wait_for_workers(2, timeout=60)


def test_a_bad_scenario_raises_input_error_before_any_task_and_the_cluster_stays_usable(client, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('configuration = "implanted"\n[population]\nsamples = 8\n[[population.vary]]\nkey = "preload_n"\ndistribution = "normal"\nmean = 1e-3\n')
    before = client.run_on_scheduler(lambda dask_scheduler: len(dask_scheduler.tasks))
    with pytest.raises(rwsim.InputError, match=r"population.vary\[0\].sd"):
        rwsim.population(bad, client=client)
    after = client.run_on_scheduler(lambda dask_scheduler: len(dask_scheduler.tasks))
    assert after == before
    assert client.submit(lambda x: x + 1, 1).result() == 2


def test_a_ctrl_c_inside_submit_leaves_no_task_on_the_cluster(client, monkeypatch):
    # Where the Ctrl-C test's interrupt once landed (traceback: _gather's submission, inside
    # client.submit's message to the scheduler): the task is sent, its future never returned.
    # The tasks sent so far must be cancelled all the same, while the exception (and the
    # frames its traceback holds) is still alive.
    monkeypatch.setattr(rwsim.dask, "TASK_SECONDS", 0.1)
    real, sent = client.submit, []

    def submit(*a, **k):
        future = real(*a, **k)
        sent.append(future.key)
        if len(sent) == 3:  # the cost's task, then the second task of the study
            raise KeyboardInterrupt
        return future

    monkeypatch.setattr(client, "submit", submit)
    with pytest.raises(KeyboardInterrupt) as interrupted:
        rwsim.dask.population_json(client, *args(POPULATION, {"population.samples": 2048}))
    monkeypatch.undo()
    assert len(sent) == 3 and interrupted.traceback
    # A task sent after them, done: the scheduler has seen every message sent before it.
    assert client.submit(lambda x: x + 1, 1).result() == 2
    deadline, left = time.monotonic() + 10, None
    while time.monotonic() < deadline:
        left = client.run_on_scheduler(lambda dask_scheduler, keys=sent: [k for k in keys if k in dask_scheduler.tasks])
        if not left:
            break
        time.sleep(0.2)
    assert left == [], left


def test_ctrl_c_cancels_the_outstanding_tasks(tmp_path):
    # A client in its own process, interrupted while its tasks run; it reports what was left
    # on the cluster after the cancellation.
    script = textwrap.dedent(f"""
        import signal, sys, time, json, distributed, rwsim
        signal.signal(signal.SIGINT, signal.default_int_handler)
        cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
        client = distributed.Client(cluster)
        try:
            print("started", flush=True)
            rwsim.population({str(POPULATION)!r}, set={{"population.samples": 200000, "population.sensitivities": False, "population.sampler": "random"}}, client=client)
            print("finished", flush=True)
        except KeyboardInterrupt:
            signal.signal(signal.SIGINT, signal.SIG_IGN)
            print("interrupted", flush=True)
            deadline = time.monotonic() + 30
            while time.monotonic() < deadline:
                queued = client.run_on_scheduler(lambda dask_scheduler: len(dask_scheduler.tasks))
                running = sum(client.run(lambda dask_worker: len(dask_worker.state.executing)).values())
                left = queued + running
                if left == 0:
                    break
                time.sleep(0.2)
            print(json.dumps({{"left": left}}), flush=True)
            client.close(); cluster.close()
            sys.exit(130)
    """)
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lines, errors = queue.Queue(), []
    reader = threading.Thread(target=lambda: [lines.put(l.strip()) for l in p.stdout], daemon=True)
    reader.start()
    threading.Thread(target=lambda: errors.extend(p.stderr), daemon=True).start()
    assert lines.get(timeout=120) == "started"
    time.sleep(6)  # the cost measured, the tasks sent and running
    # A SIGINT that lands in one of distributed's callbacks (its GC diagnosis) is swallowed
    # there ("Exception ignored in ... KeyboardInterrupt"): sent again until the client says it
    # was interrupted (it then ignores further ones).
    said = None
    for _ in range(30):
        p.send_signal(signal.SIGINT)
        try:
            said = lines.get(timeout=2)
            break
        except queue.Empty:
            continue
    assert said == "interrupted", said
    p.wait(timeout=120)
    reader.join(timeout=30)
    err = "".join(errors)
    assert p.returncode == 130, err
    out = []
    while not lines.empty():
        out.append(lines.get())
    assert out and json.loads(out[-1]) == {"left": 0}, err


def test_python_m_rwsim_dask_prints_the_report(tmp_path):
    p = subprocess.run(
        [sys.executable, "-m", "rwsim.dask", "population", str(POPULATION), "--set", "population.samples=16",
         "--json", "--csv", str(tmp_path / "ears.csv")],
        capture_output=True, text=True, timeout=300,
    )
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == _rwsim.population(*args(POPULATION, {"population.samples": 16}))
    assert "population: task" in p.stderr
    rows = (tmp_path / "ears.csv").read_text().splitlines()
    assert len(rows) == 17 and rows[0].startswith("index,preload_n")
    # The CLI's own CSV of the same population, byte for byte (one writer for both).
    cli("population", POPULATION, "--set", "population.samples=16", "--csv", tmp_path / "cli.csv")
    assert (tmp_path / "ears.csv").read_bytes() == (tmp_path / "cli.csv").read_bytes()
    bad = subprocess.run([sys.executable, "-m", "rwsim.dask", "population", str(tmp_path / "missing.toml")],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "missing.toml" in bad.stderr
