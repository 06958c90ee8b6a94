#!/usr/bin/env python3
"""Goldens for C3D reading: what ezc3d sees in tests/data/c3d/*.c3d (point labels, units,
rate and data; analog labels, rate and data; force-platform corners and origins; platform forces, moments, centres of pressure and free
moments every 20th analog sample from ezc3d's force-platform module).

Per file: labels, rates, frame counts, per-column NaN-aware sums, and the first, middle and
last frames of points (in the file's units) and analogs. Run from the repository root
(needs `pip install ezc3d numpy`):
    python3 tools/oracle/ezc3d_files.py
Writes tests/golden/ezc3d_files.json.
"""
import json
import os

import ezc3d
import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DATA = os.path.join(ROOT, "tests", "data", "c3d")


def rows(mat, idx):
    return {str(i): [None if np.isnan(v) else float(v) for v in mat[i]] for i in idx}


def finite(mat):
    """Rows as lists, with null where ezc3d divides by a zero vertical force."""
    return [[float(x) if np.isfinite(x) else None for x in row] for row in mat]


def main():
    out = {"source": f"ezc3d {ezc3d.__version__ if hasattr(ezc3d, '__version__') else ''}, tools/oracle/ezc3d_files.py", "files": []}
    for name in sorted(f for f in os.listdir(DATA) if f.endswith(".c3d")):
        c = ezc3d.c3d(os.path.join(DATA, name))
        p = c["parameters"]
        points = c["data"]["points"]  # 4 x n_points x n_frames
        n_frames = points.shape[2]
        pts = points[:3].transpose(2, 1, 0).reshape(n_frames, -1)  # frame x (point, xyz)
        analogs = c["data"]["analogs"]  # 1 x channels x samples
        an = analogs[0].T if analogs.size else np.zeros((0, 0))
        entry = {
            "file": name,
            "point_labels": list(p["POINT"]["LABELS"]["value"]),
            "point_units": p["POINT"]["UNITS"]["value"][0] if "UNITS" in p["POINT"] else "",
            "point_rate": float(p["POINT"]["RATE"]["value"][0]),
            "frames": int(n_frames),
            "point_sums": [float(x) for x in np.nansum(pts, axis=0)],
            "point_nans": [int(x) for x in np.isnan(pts).sum(axis=0)],
            "point_rows": rows(pts, sorted({0, n_frames // 2, n_frames - 1})),
        }
        if an.size:
            ns = an.shape[0]
            entry.update({
                "analog_labels": list(p["ANALOG"]["LABELS"]["value"]),
                "analog_rate": float(p["ANALOG"]["RATE"]["value"][0]),
                "samples": int(ns),
                "analog_sums": [float(x) for x in an.sum(axis=0)],
                "analog_rows": rows(an, sorted({0, ns // 2, ns - 1})),
            })
        if "FORCE_PLATFORM" in p and int(p["FORCE_PLATFORM"]["USED"]["value"][0]) > 0:
            fp = p["FORCE_PLATFORM"]
            entry["force_platforms"] = {
                "used": int(fp["USED"]["value"][0]),
                "corners": np.asarray(fp["CORNERS"]["value"]).T.reshape(-1, 4, 3).tolist(),
                "origin": np.asarray(fp["ORIGIN"]["value"]).T.tolist(),
                "channels": np.asarray(fp["CHANNEL"]["value"]).T.tolist(),
            }
            plates = ezc3d.c3d(os.path.join(DATA, name), extract_forceplat_data=True)["data"]["platform"]
            samples = list(range(0, plates[0]["force"].shape[1], 20))
            entry["platform_samples"] = samples
            entry["platform_data"] = [{
                "units": [pl["unit_force"], pl["unit_moment"], pl["unit_position"]],
                "force": finite(pl["force"][:, samples].T),
                "moment": finite(pl["moment"][:, samples].T),
                "center_of_pressure": finite(pl["center_of_pressure"][:, samples].T),
                "Tz": finite(pl["Tz"][:, samples].T),
            } for pl in plates]
        out["files"].append(entry)
    dest = os.path.join(ROOT, "tests", "golden", "ezc3d_files.json")
    with open(dest, "w") as f:
        json.dump(out, f, separators=(",", ":"))
    print(f"{dest}: {len(out['files'])} files")


if __name__ == "__main__":
    main()
