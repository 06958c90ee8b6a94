#!/usr/bin/env python3
"""Goldens for the discrete LQR: SciPy's solve_discrete_are on seeded random stabilizable
systems (4 states / 2 inputs and 6 states / 3 inputs), with K = (R + BᵀPB)⁻¹BᵀPA.

Run from the repository root (needs `pip install scipy numpy`):
    python3 tools/oracle/scipy_dare.py
Writes tests/golden/scipy_dare.json.
"""
import json
import os

import numpy as np
from scipy.linalg import solve_discrete_are

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def main():
    rng = np.random.default_rng(11)
    cases = []
    for nx, nu in [(4, 2), (6, 3)]:
        a = rng.normal(size=(nx, nx)) * 0.6
        b = rng.normal(size=(nx, nu))
        m = rng.normal(size=(nx, nx))
        q = m @ m.T + np.eye(nx)
        r = np.diag(rng.uniform(0.5, 2.0, nu))
        p = solve_discrete_are(a, b, q, r)
        k = np.linalg.solve(r + b.T @ p @ b, b.T @ p @ a)
        cases.append({"A": a.tolist(), "B": b.tolist(), "Q": q.tolist(), "R": r.tolist(), "P": p.tolist(), "K": k.tolist()})
    dest = os.path.join(ROOT, "tests", "golden", "scipy_dare.json")
    with open(dest, "w") as f:
        json.dump({"source": "SciPy solve_discrete_are, tools/oracle/scipy_dare.py", "cases": cases}, f, separators=(",", ":"))
    print(dest)


if __name__ == "__main__":
    main()
