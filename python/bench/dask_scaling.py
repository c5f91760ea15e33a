"""Benchmark of rwsim on Dask (docs/PERFORMANCE.md): the parallel efficiency from 1 to 2 workers
of a 4 096-sample population (scenarios/population.toml, with its Sobol indices: N (d + 2) =
28 672 ears), and Dask's dispatch overhead per task against the task's length.

    python python/bench/dask_scaling.py [--samples 4096] [--repeat 5]

Pairs in the same minutes: a LocalCluster of 1 single-threaded worker process, then one of 2
(rwsim.dask's WORKER_CONFIG: the profiler off), each started for its run (after a warm-up
run) and closed after it, so that no idle cluster competes for the cores; `--repeat` pairs.
The efficiency is the median over the pairs of t(1 worker) / (2 t(2 workers)). The machine
is shared: only medians and ratios mean much.
"""
import argparse
import statistics
import time
from pathlib import Path

import dask
import distributed

import rwsim.dask

REPO = Path(__file__).resolve().parents[2]


def cluster(workers: int):
    with dask.config.set(rwsim.dask.WORKER_CONFIG):
        c = distributed.LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        )
    client = distributed.Client(c)
    client.wait_for_workers(workers)
    return c, client


def population(client, samples: int):
    """Wall seconds and tasks of one population on `client`."""
    path = REPO / "scenarios" / "population.toml"
    lines = []
    t0 = time.perf_counter()
    rwsim.dask.population_json(
        client, str(path), path.read_text(), [f"population.samples={samples}"], progress=lines.append
    )
    return time.perf_counter() - t0, len(lines)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=4096)
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    pairs, trips = [], []
    for _ in range(a.repeat):
        pair = []
        for workers in (1, 2):
            c, client = cluster(workers)
            try:
                population(client, 512)  # warm up
                pair.append(population(client, a.samples))
                if workers == 2 and not trips:
                    for _ in range(50):
                        t0 = time.perf_counter()
                        client.submit(int, 0, pure=False).result()
                        trips.append(time.perf_counter() - t0)
            finally:
                client.close()
                c.close()
        pairs.append((pair[0][0], pair[1][0], pair[1][1]))
    eff = statistics.median(t1 / (2 * t2) for t1, t2, _ in pairs)
    t1 = statistics.median(p[0] for p in pairs)
    t2 = statistics.median(p[1] for p in pairs)
    n2 = pairs[-1][2]
    trip = statistics.median(trips)
    task_s = 2 * t2 / max(n2, 1)
    print(f"population of {a.samples} samples, {a.repeat} pairs: 1 worker {t1:.2f} s, "
          f"2 workers {t2:.2f} s ({n2} tasks); efficiency {100 * eff:.0f} % (median of the pairs)")
    print(f"dispatch: {1e3 * trip:.1f} ms per task round trip against tasks of about "
          f"{task_s:.2f} s: {100 * trip / task_s:.1f} % of a task")


if __name__ == "__main__":
    main()
