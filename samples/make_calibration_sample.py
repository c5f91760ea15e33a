#!/usr/bin/env python3
"""Makes samples/g_act_measured.csv, the synthetic "measurement" of `rwsim calibrate`: the
actuator transfer |G_act| of scenarios/calibrate.toml computed by rwsim itself (`rwsim freq
--json`) with known values of the three fitted keys, at 120 log-spaced frequencies from 200 Hz
to 8 kHz, with 2 % log-normal noise on the magnitude (seeded: the same file every time).

Usage: python3 samples/make_calibration_sample.py [--rwsim PATH] [--out FILE]
(default: target/release/rwsim, samples/g_act_measured.csv; build rwsim first).
"""
import json
import math
import random
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
TRUE = {
    "annular_ligament.stiffness_n_per_m": 1600.0,
    "actuator.c_i_n_per_m": 300.0,
    "ear.c_tm_n_per_m": 450.0,
}
NOISE = 0.02  # standard deviation of ln(magnitude)


def arg(name, default):
    return sys.argv[sys.argv.index(name) + 1] if name in sys.argv else default


def main():
    rwsim = arg("--rwsim", str(REPO / "target" / "release" / "rwsim"))
    out = Path(arg("--out", str(REPO / "samples" / "g_act_measured.csv")))
    freqs = [200.0 * 40.0 ** (i / 119) for i in range(120)]
    sets = [f"{k}={v}" for k, v in TRUE.items()]
    sets.append("frequencies.list_hz=[" + ", ".join(f"{f:.6g}" for f in freqs) + "]")
    cmd = [rwsim, "freq", str(REPO / "scenarios" / "calibrate.toml"), "--json"]
    for s in sets:
        cmd += ["--set", s]
    doc = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
    g = doc["cases"][0]["g_act_abs_m_per_n"]
    f_grid = doc["frequencies_hz"]
    rng = random.Random(20171)
    lines = [
        "# SYNTHETIC sample data, not a measurement: |G_act| [m/N] of scenarios/calibrate.toml made",
        "# by rwsim freq with " + ", ".join(f"{k} = {v:g}" for k, v in TRUE.items()) + ",",
        "# 2 % log-normal noise (samples/make_calibration_sample.py). Columns: Hz, m/N.",
        "f_hz,magnitude",
    ]
    for f, v in zip(f_grid, g):
        lines.append(f"{f:.6g},{v * math.exp(NOISE * rng.gauss(0, 1)):.6e}")
    out.write_text("\n".join(lines) + "\n")
    print(f"{out}: {len(lines) - 4} points")


if __name__ == "__main__":
    main()
