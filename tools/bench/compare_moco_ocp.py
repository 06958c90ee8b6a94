#!/usr/bin/env python3
"""Optimal control, whole process, Motus against OpenSim Moco 4.6 in one run: each problem
of examples/ocp that tools/oracle/moco_ocp.py also builds for Moco (MocoCasADiSolver,
Hermite-Simpson, IPOPT with MUMPS, tolerances 1e-8: Moco's recommended setup) at matched
resolution (Moco's N mesh intervals have 2N + 1 collocated time points; Motus runs 2N
intervals), alternating Moco and Motus, three rounds, medians.

Moco's time is its Python process: import, model, study, solve (as its users run it).
Motus's time is the `motus ocp` process: load, transcribe, solve, write the result files.
Both report their own solve time too. Needs `pip install opensim` and a release build
(`cargo build --release`).

    python3 tools/bench/compare_moco_ocp.py
"""
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MOTUS = os.path.join(ROOT, "target", "release", "motus")
PROBLEMS = ["sliding_mass", "sliding_mass_min_time", "bryson_denham", "pendulum_swing_up", "double_pendulum_reach"]
MOCO_N = 50

MOCO_RUN = """
import sys, time, json
sys.path.insert(0, {oracle!r})
import moco_ocp
runs = dict(moco_ocp.problems())
r = runs[{name!r}]({n})
print(json.dumps({{"objective": r["objective"], "final_time": r["final_time"], "solve": r["seconds"]}}))
"""


def moco(name, n):
    code = MOCO_RUN.format(oracle=os.path.join(ROOT, "tools", "oracle"), name=name, n=n)
    start = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    wall = time.perf_counter() - start
    import json
    last = [l for l in out.stdout.splitlines() if l.startswith("{")][-1]
    r = json.loads(last)
    return wall, r["solve"], r["objective"], r["final_time"]


def motus(name, n, tmp):
    text = open(os.path.join(ROOT, "examples", "ocp", name + ".toml")).read()
    text = re.sub(r"intervals = \d+", f"intervals = {n}", text)
    text = text.replace('model = "models/', f'model = "{os.path.join(ROOT, "examples", "ocp", "models")}/')
    path = os.path.join(tmp, name + ".toml")
    open(path, "w").write(text)
    start = time.perf_counter()
    out = subprocess.run([MOTUS, "ocp", path, "-o", os.path.join(tmp, name), "-q"], capture_output=True, text=True, check=True)
    wall = time.perf_counter() - start
    solve = float(re.search(r"solve time: ([0-9.]+) s", out.stdout).group(1))
    objective = float(re.search(r"objective: (\S+)", out.stdout).group(1))
    final = float(re.search(r"final time: ([0-9.]+) s", out.stdout).group(1))
    return wall, solve, objective, final


def main():
    if not os.path.exists(MOTUS):
        sys.exit("build Motus first: cargo build --release")
    print(f"{'problem':24} {'Moco J':>12} {'Motus J':>12} {'Moco s':>8} {'Motus s':>8} {'whole':>7} {'solve':>7}")
    ratios = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in PROBLEMS:
            m_runs, o_runs = [], []
            for _ in range(3):
                m_runs.append(moco(name, MOCO_N))
                o_runs.append(motus(name, 2 * MOCO_N, tmp))
            mw = statistics.median(r[0] for r in m_runs)
            ms = statistics.median(r[1] for r in m_runs)
            ow = statistics.median(r[0] for r in o_runs)
            os_ = statistics.median(r[1] for r in o_runs)
            key = 3 if name.endswith("min_time") else 2
            ratios.append(mw / ow)
            print(f"{name:24} {m_runs[0][key]:12.6f} {o_runs[0][key]:12.6f} {mw:8.3f} {ow:8.3f} {mw / ow:6.1f}x {ms / max(os_, 1e-9):6.1f}x")
    print(f"whole-process speed-up: median {statistics.median(ratios):.1f}x (range {min(ratios):.1f}x to {max(ratios):.1f}x)")


if __name__ == "__main__":
    main()
