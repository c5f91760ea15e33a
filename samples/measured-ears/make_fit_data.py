#!/usr/bin/env python3
"""Makes samples/measured-ears/stapes_velocity_geomean.csv, the data `rwsim calibrate` fits the
measured ear to (scenarios/measured-ear.toml), from the three human temporal bones of
oconnellrodwell2024_human_stapes.csv (O'Connell-Rodwell et al. 2024, PLOS ONE 19(4):e0298535,
S2 Data, CC BY 4.0; see README.md here).

Per frequency of the data:
- magnitude: the geometric mean of the three bones' |V_s/P_ec|, converted from mm/s/Pa to
  (m/s)/Pa;
- phase_deg: the mean of the three bones' phases, each unwrapped along frequency, from cycles
  to degrees (the data's convention is rwsim's: e^(+i omega t), the velocity leads the pressure
  by about +90 degrees where the chain is stiffness-controlled);
- weight: sqrt(log2(f_k+1 / f_k-1) / 2) / its mean over the file, so that every octave counts
  alike (the data are spaced 11.7 Hz apart below 500 Hz and about 1/5 octave above).

Usage: python3 samples/measured-ears/make_fit_data.py [--out FILE]
"""
import csv
import math
import sys
from collections import OrderedDict
from pathlib import Path

HERE = Path(__file__).resolve().parent
SOURCE = HERE / "oconnellrodwell2024_human_stapes.csv"


def bones(path):
    """{specimen: [(f_hz, magnitude (m/s)/Pa, phase cycles)]} in the file's order."""
    out = OrderedDict()
    with open(path, newline="") as fh:
        lines = [l for l in fh if not l.startswith("#")]
    for row in csv.DictReader(lines):
        out.setdefault(row["Specimen"], []).append(
            (float(row["Freq_x"]), float(row["Mag_y"]) * 1e-3, float(row["Phase_y"]))
        )
    return out


def unwrap(cycles):
    out, shift = [cycles[0]], 0.0
    for a, b in zip(cycles, cycles[1:]):
        d = b - a
        shift -= round(d)
        out.append(b + shift)
    return out


def main():
    out = Path(sys.argv[sys.argv.index("--out") + 1]) if "--out" in sys.argv else HERE / "stapes_velocity_geomean.csv"
    data = bones(SOURCE)
    freqs = [f for f, _, _ in next(iter(data.values()))]
    for name, rows in data.items():
        if [f for f, _, _ in rows] != freqs:
            sys.exit(f"{SOURCE}: {name} has other frequencies than the first specimen")
    phases = {k: unwrap([p for _, _, p in v]) for k, v in data.items()}
    n = len(freqs)
    mag = [math.exp(sum(math.log(v[i][1]) for v in data.values()) / len(data)) for i in range(n)]
    ph = [360.0 * sum(p[i] for p in phases.values()) / len(data) for i in range(n)]
    lf = [math.log2(f) for f in freqs]
    span = [(lf[min(i + 1, n - 1)] - lf[max(i - 1, 0)]) / (2 if 0 < i < n - 1 else 1) for i in range(n)]
    w = [math.sqrt(s) for s in span]
    mean = sum(w) / n
    with open(out, "w", newline="") as fh:
        fh.write(
            "# Geometric mean of the three human temporal bones of O'Connell-Rodwell et al. 2024,\n"
            "# PLOS ONE 19(4):e0298535, S2 Data (CC BY 4.0), made by make_fit_data.py from\n"
            "# oconnellrodwell2024_human_stapes.csv. magnitude: |V_s/P_ec| in (m/s)/Pa; phase_deg:\n"
            "# mean unwrapped phase, e^(+i omega t); weight: equal weight per octave.\n"
        )
        fh.write("f_hz,magnitude,phase_deg,weight\n")
        for i in range(n):
            fh.write(f"{freqs[i]:.10g},{mag[i]:.6e},{ph[i]:.4f},{w[i] / mean:.4f}\n")
    print(f"wrote {out} ({n} frequencies)")


if __name__ == "__main__":
    main()
