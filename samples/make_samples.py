#!/usr/bin/env python3
"""Makes the synthetic sample inputs of `rwsim fit-kelvin` and `rwsim reconstruct` from known
parameters, with measurement noise and realistic sample rates (standard library only, seeded:
the same files every time). Run from anywhere: `python3 samples/make_samples.py [--out DIR]`
(default: next to this script).

indentation.csv  A step-and-hold indentation of the RWM with a 1 mm ball (the paper's
                 protocol, Section 3): six 19.2 um steps at 50 um/s, each held 8 s, sampled at
                 50 Hz. Each step's Kelvin element (Eq. 4-7) with the parameters of Table 1
                 acts on its own increment: F = sum_k [c1_k dy_k + q_k], q_k' = c2_k dy_k' -
                 q_k / tau_k (tau_k = d2_k / c2_k), solved exactly. Noise: 0.2 uN on the force,
                 20 nm on the displacement (normal, standard deviations).
points.csv       Four markers on the FMT housing (body-fixed positions, metres).
motion.csv       Their measured 3-D displacements over 2 ms at 50 kHz (a 3-D laser Doppler
                 vibrometer): the housing translates by (20, 500, 10) nm sin(2 pi 1 kHz t) and
                 rotates by (50, 0, 200) urad sin(2 pi 1 kHz t + 0.3); 0.5 nm noise.

`rwsim fit-kelvin samples/indentation.csv` should give Table 1 back within a few per cent,
and `rwsim reconstruct --geometry samples/points.csv samples/motion.csv` the motion above.
"""
import math
import random
from pathlib import Path

HERE = Path(__file__).resolve().parent

# Table 1 of Heckeler & Eiber 2017 (src/reference.rs, table1).
C1 = [21.0, 28.0, 51.0, 63.0, 93.0, 118.0]  # N/m
C2 = [48.0, 77.0, 109.0, 166.0, 241.0, 348.0]  # N/m
D2 = [41.0, 55.0, 51.0, 82.0, 112.0, 134.0]  # N s/m
STEP_M = 19.2e-6  # displacement per step
SPEED = 50e-6  # m/s
HOLD_S = 8.0
RATE_HZ = 50.0
NOISE_N = 0.2e-6
NOISE_M = 20e-9


def maxwell(c2, tau, t):
    """q of a Maxwell branch whose increment ramps at SPEED from t = 0 for STEP_M / SPEED."""
    ramp = STEP_M / SPEED
    if t <= 0.0:
        return 0.0
    q_ramp = lambda s: c2 * SPEED * tau * (1.0 - math.exp(-s / tau))
    if t < ramp:
        return q_ramp(t)
    return q_ramp(ramp) * math.exp(-(t - ramp) / tau)


def indentation(rng):
    ramp = STEP_M / SPEED
    period = ramp + HOLD_S
    t_end = 1.0 + len(C1) * period
    lines = [
        "# SYNTHETIC sample data, not a measurement: made by samples/make_samples.py from the",
        "# Kelvin parameters of Table 1 (Heckeler & Eiber 2017), six 19.2 um steps at 50 um/s",
        "# held 8 s, 50 Hz, noise 0.2 uN and 20 nm. Columns: time [s], indentation [m], force [N].",
        "t_s,y_m,f_n",
    ]
    n = int(round(t_end * RATE_HZ))
    for i in range(n + 1):
        t = i / RATE_HZ
        y, f = 0.0, 0.0
        for k in range(len(C1)):
            s = t - (1.0 + k * period)
            d = 0.0 if s <= 0 else min(SPEED * s, STEP_M)
            y += d
            f += C1[k] * d + maxwell(C2[k], D2[k] / C2[k], s)
        lines.append(f"{t:.2f},{y + NOISE_M * rng.gauss(0, 1):.5e},{f + NOISE_N * rng.gauss(0, 1):.5e}")
    return "\n".join(lines) + "\n"


POINTS = {  # body-fixed marker positions on the housing [m]
    "p1": (0.0, 0.0, 0.0),
    "p2": (1.2e-3, 0.0, 0.2e-3),
    "p3": (0.3e-3, 0.8e-3, -0.1e-3),
    "p4": (0.6e-3, -0.5e-3, 0.7e-3),
}
TRANSLATION_M = (20e-9, 500e-9, 10e-9)
ROTATION_RAD = (50e-6, 0.0, 200e-6)
F_HZ = 1000.0
LDV_RATE_HZ = 50_000.0
DURATION_S = 2e-3
NOISE_LDV_M = 0.5e-9


def points():
    lines = [
        "# SYNTHETIC sample data: four marker positions on the FMT housing (samples/make_samples.py).",
        "# Columns: point name, body-fixed position x, y, z [m].",
        "point,x_m,y_m,z_m",
    ]
    lines += [f"{p},{x:.4e},{y:.4e},{z:.4e}" for p, (x, y, z) in POINTS.items()]
    return "\n".join(lines) + "\n"


def motion(rng):
    names = list(POINTS)
    head = ",".join(f"{p}_u{a}_m" for p in names for a in "xyz")
    lines = [
        "# SYNTHETIC sample data, not a measurement (samples/make_samples.py): the housing moves by",
        "# u = (20, 500, 10) nm sin(2 pi 1 kHz t) and turns by (50, 0, 200) urad sin(2 pi 1 kHz t + 0.3);",
        "# the markers' displacements are u + theta x r with 0.5 nm noise, 50 kHz over 2 ms. Units: s, m.",
        "t_s," + head,
    ]
    n = int(round(DURATION_S * LDV_RATE_HZ))
    for i in range(n):
        t = i / LDV_RATE_HZ
        s = math.sin(2 * math.pi * F_HZ * t)
        c = math.sin(2 * math.pi * F_HZ * t + 0.3)
        u = [a * s for a in TRANSLATION_M]
        th = [a * c for a in ROTATION_RAD]
        row = [f"{t:.6e}"]
        for p in names:
            r = POINTS[p]
            # Small rotation: displacement theta x r.
            rot = (
                th[1] * r[2] - th[2] * r[1],
                th[2] * r[0] - th[0] * r[2],
                th[0] * r[1] - th[1] * r[0],
            )
            row += [f"{u[j] + rot[j] + NOISE_LDV_M * rng.gauss(0, 1):.4e}" for j in range(3)]
        lines.append(",".join(row))
    return "\n".join(lines) + "\n"


def main():
    import sys

    out = Path(sys.argv[sys.argv.index("--out") + 1]) if "--out" in sys.argv else HERE
    out.mkdir(parents=True, exist_ok=True)
    rng = random.Random(20170101)
    files = {
        "indentation.csv": indentation(rng),
        "points.csv": points(),
        "motion.csv": motion(rng),
    }
    for name, text in files.items():
        (out / name).write_text(text)
        print(f"{out / name}: {len(text.encode())} bytes")


if __name__ == "__main__":
    main()
