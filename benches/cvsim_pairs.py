#!/usr/bin/env python3
"""Whole-process ratios of rwsim jobs against cvsim, the default case in C with SUNDIALS CVODE
(../shared/bench/cvode: `make` there builds it).

Each pair runs cvsim, then each rwsim binary given, in the same minutes; the figure is the
median over the pairs of (rwsim job time / cvsim time), since this machine is shared and noisy
and only ratios measured side by side mean anything.

    python3 benches/cvsim_pairs.py [--cvsim PATH] [--pairs 11] [--jobs run,liftoff,audio] [BINARY ...]

BINARY defaults to target/release/rwsim; several binaries (before/after a change) are timed in
the same pairs, their order reversed every other pair. Recordings go to a temporary folder.
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
S = os.path.join(REPO, "scenarios")


def jobs(out):
    return {
        "run": ["run", "--out", os.path.join(out, "d.mcap")],
        # 10 times the default duration: the 30 ramp periods, then 1170 instead of 90.
        "run_x10": ["run", "--out", os.path.join(out, "d10.mcap"), "--set", "excitation.periods=1170"],
        # The same two runs with their chunks stored uncompressed.
        "run_none": ["run", "--out", os.path.join(out, "n.mcap"), "--set", "recording.compression=none"],
        "run_x10_none": ["run", "--out", os.path.join(out, "n10.mcap"), "--set", "excitation.periods=1170",
                         "--set", "recording.compression=none"],
        "liftoff": ["liftoff", os.path.join(S, "preload.toml")],
        "creep": ["creep", os.path.join(S, "creep.toml")],
        "freq": ["freq", os.path.join(S, "preload.toml")],
        # 4 s of sound through the equivalent drive, with its recording.
        "audio": ["run", os.path.join(S, "audio-speech.toml"), "--out", os.path.join(out, "a.mcap")],
        "version": ["--version"],
    }


def timed(cmd):
    t0 = time.perf_counter()
    r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    dt = time.perf_counter() - t0
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)}: exit {r.returncode}")
    return dt


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--cvsim", default=os.environ.get("CVSIM", os.path.join(REPO, "..", "shared", "bench", "cvode", "cvsim")))
    p.add_argument("--pairs", type=int, default=11)
    p.add_argument("--jobs", default="run,run_x10,liftoff,creep,freq,audio")
    p.add_argument("binaries", nargs="*", default=[os.path.join(REPO, "target", "release", "rwsim")])
    a = p.parse_args()
    if not os.access(a.cvsim, os.X_OK):
        sys.exit(f"{a.cvsim}: no cvsim there (build it with `make` in ../shared/bench/cvode, or give --cvsim)")
    with tempfile.TemporaryDirectory() as out:
        table = jobs(out)
        for j in a.jobs.split(","):
            if j not in table:
                sys.exit(f"--jobs: unknown job {j!r} (one of {', '.join(table)})")
            ratios = {b: [] for b in a.binaries}
            cv = []
            for i in range(a.pairs):
                c = timed([a.cvsim])
                cv.append(c)
                # The binaries' order turns every pair, so that neither always runs right after
                # cvsim or after the other (freq, unchanged between two binaries, measured 0.20
                # against 0.15 in two sets of a fixed order, 0.145 against 0.142 swapped).
                order = a.binaries if i % 2 == 0 else a.binaries[::-1]
                for b in order:
                    ratios[b].append(timed([b] + table[j]) / c)
            cells = "  ".join(f"{b}: {statistics.median(r):.3f} x" for b, r in ratios.items())
            print(f"{j:8} cvsim {1e3 * statistics.median(cv):.1f} ms  {cells}", flush=True)


if __name__ == "__main__":
    main()
