#!/usr/bin/env python3
"""Goldens for the natural quintic interpolating spline: SciPy's `make_interp_spline` of degree
5 with f''' = f'''' = 0 at both ends, values and first and second derivatives, on seeded
non-uniform samples and on the knee angle of OpenSim 4.6's Gait2354 IK solution (times
rounded to 1 ms, as in the .trc).

Run from the repository root (needs `pip install scipy numpy`):
    python3 tools/oracle/quintic_splines.py
Writes tests/golden/quintic_splines.json.
"""
import json
import os

import numpy as np
from scipy.interpolate import make_interp_spline

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
NATURAL = ([(3, 0.0), (4, 0.0)], [(3, 0.0), (4, 0.0)])


def read_mot(path, column):
    lines = open(path).read().splitlines()
    start = next(i for i, l in enumerate(lines) if l.strip() == "endheader") + 1
    header = lines[start].split("\t")
    rows = np.array([[float(v) for v in l.split()] for l in lines[start + 1:] if l.strip()])
    return rows[:, 0], rows[:, header.index(column)]


def main():
    rng = np.random.default_rng(17)
    sets = []
    x = np.cumsum(rng.uniform(0.5, 1.5, 25))
    sets.append(("random", x, np.sin(x) + 0.1 * rng.normal(size=x.size)))
    t, y = read_mot(os.path.join(ROOT, "tests", "golden", "opensim_ik_gait2354.mot"), "knee_angle_r")
    sets.append(("gait2354 knee_angle_r", t, y))
    out = {"source": "SciPy make_interp_spline(k=5), natural ends; tools/oracle/quintic_splines.py", "sets": []}
    for name, x, y in sets:
        sp = make_interp_spline(x, y, k=5, bc_type=NATURAL)
        at = np.linspace(x[0], x[-1], 157)
        out["sets"].append({"name": name, "x": list(map(float, x)), "y": list(map(float, y)), "at": list(map(float, at)),
                            "f": [[float(sp(v)), float(sp(v, 1)), float(sp(v, 2))] for v in at]})
    dest = os.path.join(ROOT, "tests", "golden", "quintic_splines.json")
    with open(dest, "w") as f:
        json.dump(out, f, separators=(",", ":"))
    print(f"{dest}: {len(out['sets'])} sets")


if __name__ == "__main__":
    main()
