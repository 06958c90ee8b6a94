#!/usr/bin/env python3
"""Times OpenSim 4.6's CMCTool and `motus cmc` on the same setups, in one run, and prints the
ratios.

Setups (tests/data/opensim): arm26_Setup_CMC.xml (the CMC tutorial's arm, 0-1 s, 10 ms
windows) and gait10dof_Setup_CMC.xml (the Gait10dof18musc pipeline's CMC setup on its IK
kinematics, 0.6-1.9 s, 5 ms windows). Whole process each time: OpenSim builds the tool from
the setup and runs it (model, reserves, filtering, initial states, tracking, result files) in
this Python process with the setup's own optimizer settings (IPOPT, as OpenSim's users run
it); Motus is the `motus cmc` command with --opensim-pennation, timed from exec to exit.
Rounds alternate between the two; the best and worst of ROUNDS are printed.

Needs: pip install opensim; a release build (cargo build --release -p motus-cli).
Run from the repository root:
    python3 tools/bench/compare_opensim_cmc.py [ROUNDS]
"""
import os
import shutil
import subprocess
import sys
import tempfile
import time

import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DATA = os.path.join(ROOT, "tests", "data", "opensim")
MOTUS = os.path.join(ROOT, "target", "release", "motus")
CASES = [("arm26", "arm26_Setup_CMC.xml", "ResultsCMC_arm26"), ("Gait10dof18musc", "gait10dof_Setup_CMC.xml", "ResultsCMC_gait10dof")]


def opensim_run(setup, results):
    """OpenSim's time; its model summary (printed by C++ to standard output) is discarded."""
    sys.stdout.flush()
    saved = os.dup(1)
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, 1)
    try:
        t = time.perf_counter()
        ok = osim.CMCTool(os.path.join(DATA, setup)).run()
        elapsed = time.perf_counter() - t
    finally:
        os.dup2(saved, 1)
        os.close(null)
        os.close(saved)
    shutil.rmtree(os.path.join(DATA, results), ignore_errors=True)
    if not ok:
        raise RuntimeError(f"OpenSim CMC failed on {setup}")
    return elapsed


def motus_run(setup):
    with tempfile.TemporaryDirectory() as out:
        t = time.perf_counter()
        subprocess.run([MOTUS, "cmc", os.path.join(DATA, setup), "--results", out, "--opensim-pennation"], check=True, stdout=subprocess.DEVNULL)
        return time.perf_counter() - t


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("error")
    print(f"{'setup':18s} {'OpenSim 4.6 (s)':>22s} {'motus cmc (s)':>20s} {'ratio':>14s}")
    for name, setup, results in CASES:
        theirs, ours = [], []
        for _ in range(rounds):
            theirs.append(opensim_run(setup, results))
            ours.append(motus_run(setup))
        ratios = sorted(a / b for a, b in zip(theirs, ours))
        print(f"{name:18s} {min(theirs):9.2f} - {max(theirs):8.2f} {min(ours):9.3f} - {max(ours):7.3f} {ratios[0]:6.0f}x - {ratios[-1]:.0f}x")


if __name__ == "__main__":
    main()
