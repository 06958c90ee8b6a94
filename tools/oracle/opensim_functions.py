#!/usr/bin/env python3
"""Goldens for coordinate functions: OpenSim 4.6 SimmSpline values and first and second
derivatives inside and beyond the knots, and SciPy natural cubic splines inside the knots
(OpenSim's NaturalCubicSpline has no Python binding).

Knot sets: every SimmSpline of the shared Gait2354 and Rajagopal models (knee translations,
patella paths), plus small hand-made sets (2, 3 and 4 knots, uneven spacing).

Run from the repository root (needs `pip install opensim` and ../shared):
    python3 tools/oracle/opensim_functions.py
Writes tests/golden/opensim_functions.json.
"""
import json
import os
import xml.etree.ElementTree as ET

import numpy as np
import opensim as osim
from scipy.interpolate import CubicSpline

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SHARED = os.path.abspath(os.path.join(ROOT, "..", "shared", "data", "opensim-models", "Models"))
MODELS = ["Gait2354_Simbody/gait2354_simbody.osim", "Rajagopal/Rajagopal2016.osim"]


def knot_sets():
    sets = []
    seen = set()
    for rel in MODELS:
        for spline in ET.parse(os.path.join(SHARED, rel)).getroot().iter("SimmSpline"):
            x = [float(v) for v in spline.find("x").text.split()]
            y = [float(v) for v in spline.find("y").text.split()]
            key = (tuple(x), tuple(y))
            if key not in seen:
                seen.add(key)
                sets.append({"source": f"{rel}: {spline.get('name') or 'SimmSpline'}", "x": x, "y": y})
    sets.append({"source": "two knots", "x": [-1.0, 2.0], "y": [0.5, -0.25]})
    sets.append({"source": "three knots", "x": [0.0, 0.3, 1.1], "y": [0.0, 0.2, -0.1]})
    sets.append({"source": "four uneven knots", "x": [-2.0, -1.9, 0.4, 3.0], "y": [1.0, 0.7, 0.9, -2.0]})
    return sets


def evaluate(function, xs):
    out = []
    d1 = osim.StdVectorInt()
    d1.append(0)
    d2 = osim.StdVectorInt()
    d2.append(0)
    d2.append(0)
    for x in xs:
        v = osim.Vector(1, float(x))
        out.append([function.calcValue(v), function.calcDerivative(d1, v), function.calcDerivative(d2, v)])
    return out


def main():
    osim.Logger.removeFileSink()
    rng = np.random.default_rng(5)
    cases = []
    for s in knot_sets():
        lo, hi = s["x"][0], s["x"][-1]
        span = hi - lo
        xs = sorted(set(rng.uniform(lo - 0.2 * span, hi + 0.2 * span, 40).tolist() + s["x"][1:-1]))
        f = osim.SimmSpline()
        for x, y in zip(s["x"], s["y"]):
            f.addPoint(x, y)
        cases.append({"kind": "simm_spline", "source": s["source"], "x": s["x"], "y": s["y"], "at": xs, "value_d1_d2": evaluate(f, xs)})
        inside = [x for x in xs if lo <= x <= hi]
        cs = CubicSpline(s["x"], s["y"], bc_type="natural")
        cases.append({"kind": "natural_cubic_spline", "source": s["source"] + " (SciPy natural)", "x": s["x"], "y": s["y"], "at": inside,
                      "value_d1_d2": [[float(cs(x)), float(cs(x, 1)), float(cs(x, 2))] for x in inside]})
    path = os.path.join(ROOT, "tests", "golden", "opensim_functions.json")
    with open(path, "w") as fh:
        json.dump({"generator": "tools/oracle/opensim_functions.py", "opensim": osim.__version__, "cases": cases}, fh)
        fh.write("\n")
    print(f"wrote {os.path.relpath(path, ROOT)}: {len(cases)} functions")


if __name__ == "__main__":
    main()
