#!/usr/bin/env python3
"""Synthetic C3D files with a Kistler (type 3: eight channels fx12, fx34, fy14, fy23, fz1-fz4)
and a type 1 platform (Fx, Fy, Fz, the centre of pressure, the free moment Tz), written with
ezc3d, and what ezc3d's force-platform module computes from them: force, centre of pressure
and free moment at every analog sample.

The platforms sit off the lab origin (centre at 1000, 500 mm); channels are smooth sinusoids
with the vertical forces loaded. Run from the repository root (needs `pip install ezc3d numpy`):
    python3 tools/oracle/ezc3d_plate_types.py
Writes tests/data/c3d/synthetic_kistler.c3d, tests/data/c3d/synthetic_type1.c3d and
tests/golden/ezc3d_plate_types.json.
"""
import json
import os

import ezc3d
import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DATA = os.path.join(ROOT, "tests", "data", "c3d")
GOLDEN = os.path.join(ROOT, "tests", "golden")
CASES = [
    ("synthetic_kistler.c3d", 3, ["N"] * 8, [120.0, 200.0, -45.0]),
    ("synthetic_type1.c3d", 1, ["N", "N", "N", "mm", "mm", "Nmm"], [0.0, 0.0, -40.0]),
]


def write(path, plate_type, units, origin):
    nch = len(units)
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [100]
    c["parameters"]["POINT"]["LABELS"]["value"] = ["M1"]
    c["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
    points = np.zeros((4, 1, 10))
    points[3] = 1
    points[0:3, 0, :] = np.random.default_rng(1).uniform(0, 500, (3, 10))
    c["data"]["points"] = points
    c["parameters"]["ANALOG"]["RATE"]["value"] = [1000]
    c["parameters"]["ANALOG"]["LABELS"]["value"] = [f"ch{i + 1}" for i in range(nch)]
    t = np.arange(100) / 1000
    rng = np.random.default_rng(plate_type)
    analogs = np.zeros((1, nch, 100))
    for i in range(nch):
        analogs[0, i, :] = rng.uniform(-50, 50) + rng.uniform(5, 30) * np.sin(2 * np.pi * (3 + i) * t)
    if plate_type == 3:
        analogs[0, 4:8, :] = np.abs(analogs[0, 4:8, :]) + 150
    else:
        analogs[0, 2, :] = np.abs(analogs[0, 2, :]) + 600
    c["data"]["analogs"] = analogs
    c.add_parameter("ANALOG", "UNITS", units)

    def integers(name, values, dims):
        c.add_parameter("FORCE_PLATFORM", name, np.array(list(values), float).reshape(dims))
        c["parameters"]["FORCE_PLATFORM"][name]["type"] = ezc3d.ezc3d.INT

    integers("USED", [1], [1])
    integers("TYPE", [plate_type], [1])
    integers("ZERO", [1, 0], [2])
    integers("CHANNEL", range(1, nch + 1), [nch, 1])
    corners = np.array([[300, 200, 0], [-300, 200, 0], [-300, -200, 0], [300, -200, 0]], float).T + np.array([[1000], [500], [0]])
    c.add_parameter("FORCE_PLATFORM", "CORNERS", corners.reshape(3, 4, 1))
    c.add_parameter("FORCE_PLATFORM", "ORIGIN", np.array(origin).reshape(3, 1))
    c.write(path)


def main():
    out = {"source": f"ezc3d {ezc3d.__version__ if hasattr(ezc3d, '__version__') else ''}, tools/oracle/ezc3d_plate_types.py", "files": {}}
    for name, plate_type, units, origin in CASES:
        path = os.path.join(DATA, name)
        write(path, plate_type, units, origin)
        p = ezc3d.c3d(path, extract_forceplat_data=True)["data"]["platform"][0]
        out["files"][name] = {
            "type": plate_type,
            "units": [p["unit_force"], p["unit_moment"], p["unit_position"]],
            "force": p["force"].T.tolist(),
            "center_of_pressure": p["center_of_pressure"].T.tolist(),
            "Tz": p["Tz"].T.tolist(),
        }
        print(name)
    with open(os.path.join(GOLDEN, "ezc3d_plate_types.json"), "w") as f:
        json.dump(out, f, separators=(",", ":"))


if __name__ == "__main__":
    main()
