#!/usr/bin/env python3
"""Times OpenSim 4.6's ScaleTool and `motus scale` on the same setups, in one run, and prints
the ratios.

Setups (tests/data/opensim/scale): the Gait2354 pipeline's own subject01_Setup_Scale.xml, the
Gait10dof18musc and Rajagopal2016 setups written for the tests. Whole process each time:
OpenSim constructs the tool from the setup (which loads nothing yet) and runs it (generic
model, measurements, scaling, marker placement, four output files) in this Python process;
Motus is the `motus scale` command (process start, model loading and file output included),
timed from exec to exit by bash.
Rounds alternate between the two; the best and worst of ROUNDS are printed.

Needs: pip install opensim; a release build (cargo build --release -p motus-cli).
Run from the repository root:
    python3 tools/bench/compare_opensim_scale.py
"""
import os
import shlex
import shutil
import subprocess
import tempfile
import time

import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DATA = os.path.join(ROOT, "tests", "data", "opensim", "scale")
MODELS = os.path.join(ROOT, "tests", "models", "opensim")
MOTUS = os.path.join(ROOT, "target", "release", "motus")
ROUNDS = 9
CASES = [
    ("Gait2354", "subject01_Setup_Scale.xml", "gait2354_simbody.osim"),
    ("Gait10dof18musc", "gait10dof_Setup_Scale.xml", "gait10dof18musc_subject01.osim"),
    ("Rajagopal2016", "rajagopal_Setup_Scale.xml", "Rajagopal2016.osim"),
]


def opensim_run(work, setup):
    cwd = os.getcwd()
    os.chdir(work)
    try:
        t = time.perf_counter()
        osim.ScaleTool(setup).run()
        return time.perf_counter() - t
    finally:
        os.chdir(cwd)


def motus_run(work, setup, model):
    """Wall time of the command from its start to its exit, taken by bash's `time` so that
    forking this (large) Python process is not counted."""
    command = " ".join(shlex.quote(a) for a in [MOTUS, "scale", os.path.join(work, setup), "--model", os.path.join(MODELS, model), "--results", os.path.join(work, "motus")])
    out = subprocess.run(["bash", "-c", f"TIMEFORMAT=%4R; time {command} > /dev/null"], check=True, capture_output=True, text=True)
    return float(out.stderr.strip().splitlines()[-1])


def main():
    osim.Logger.setLevelString("error")
    print("| setup | OpenSim 4.6 ScaleTool | motus scale | speed-up |")
    print("|---|---|---|---|")
    for label, setup, model in CASES:
        with tempfile.TemporaryDirectory() as work:
            for f in os.listdir(DATA):
                shutil.copy(os.path.join(DATA, f), work)
            shutil.copy(os.path.join(MODELS, model), os.path.join(work, model))
            theirs, ours = [], []
            for _ in range(ROUNDS):
                theirs.append(opensim_run(work, setup))
                ours.append(motus_run(work, setup, model))
        lo, hi = min(theirs) / max(ours), max(theirs) / min(ours)
        print(f"| {label} | {min(theirs):.2f}–{max(theirs):.2f} s | {1e3 * min(ours):.0f}–{1e3 * max(ours):.0f} ms | {min(theirs) / min(ours):.0f}x (range {lo:.0f}–{hi:.0f}x) |")


if __name__ == "__main__":
    main()
