#!/usr/bin/env python3
"""Goldens for motus-signal from SciPy: Butterworth designs (`signal.butter`), their
`lfilter_zi`, zero-phase filtering (`signal.filtfilt`, default odd padding) of seeded test
signals, and Pearson's r with its two-sided p-value (`stats.pearsonr`).

Run from the repository root (needs `pip install scipy numpy`):
    python3 tools/oracle/scipy_signal.py
Writes tests/golden/scipy_signal.json.
"""
import json
import os

import numpy as np
import scipy
from scipy import signal, stats

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))

DESIGNS = [
    {"order": 2, "band": "low", "cutoff": [6.0], "fs": 100.0},
    {"order": 4, "band": "low", "cutoff": [6.0], "fs": 100.0},
    {"order": 3, "band": "low", "cutoff": [12.5], "fs": 50.0},
    {"order": 4, "band": "high", "cutoff": [20.0], "fs": 1000.0},
    {"order": 2, "band": "band", "cutoff": [20.0, 450.0], "fs": 2000.0},
    {"order": 4, "band": "band", "cutoff": [10.0, 400.0], "fs": 1000.0},
    {"order": 8, "band": "low", "cutoff": [30.0], "fs": 1000.0},
]


def main():
    rng = np.random.default_rng(2026)
    out = {"source": f"SciPy {scipy.__version__}, tools/oracle/scipy_signal.py", "designs": [], "correlations": []}
    for d in DESIGNS:
        wn = d["cutoff"] if d["band"] == "band" else d["cutoff"][0]
        btype = {"low": "lowpass", "high": "highpass", "band": "bandpass"}[d["band"]]
        b, a = signal.butter(d["order"], wn, btype=btype, fs=d["fs"])
        n = 400
        t = np.arange(n) / d["fs"]
        x = (np.sin(2 * np.pi * 3 * t) + 0.5 * np.sin(2 * np.pi * 0.17 * d["fs"] * t) + 0.3 * rng.normal(size=n)
             + 2.0 + 0.5 * t)
        y = signal.filtfilt(b, a, x)
        out["designs"].append({**d, "b": list(b), "a": list(a), "zi": list(signal.lfilter_zi(b, a)),
                               "x": list(x), "filtfilt": list(y)})
    for n, rho in [(10, 0.3), (50, 0.8), (101, -0.2), (30, 0.0)]:
        x = rng.normal(size=n)
        y = rho * x + np.sqrt(1 - rho * rho) * rng.normal(size=n)
        r, p = stats.pearsonr(x, y)
        out["correlations"].append({"x": list(x), "y": list(y), "r": float(r), "p": float(p)})
    dest = os.path.join(ROOT, "tests", "golden", "scipy_signal.json")
    with open(dest, "w") as f:
        json.dump(out, f, separators=(",", ":"))
    print(f"{dest}: {len(out['designs'])} designs, {len(out['correlations'])} correlations")


if __name__ == "__main__":
    main()
