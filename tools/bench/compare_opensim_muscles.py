#!/usr/bin/env python3
"""Times Motus and OpenSim 4.6 in one run on the same model and poses and prints the ratios.

Timed, per pose, for every muscle: the muscle-tendon length, and the moment arm about every
coordinate of the model (OpenSim: `Muscle.getLength` and `Muscle.computeMomentArm`, its
MomentArmSolver, after `Coordinate.setValue` and `realizePosition`; Motus: `MomentArms::lengths`
and `MomentArms::moment_arms`, which return the full muscles x coordinates matrix, zeros
included). Also the time to load the model file (OpenSim: `Model(path)` + `initSystem`;
Motus: `osim::read_file`).

Needs: pip install opensim numpy. Run from the repository root:
    python3 tools/bench/compare_opensim_muscles.py [MODEL.osim] [--poses N]
Default model: tests/models/opensim/Rajagopal2016.osim.
"""
import argparse
import json
import os
import subprocess
import tempfile
import time

import numpy as np
import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("model", nargs="?", default=os.path.join(ROOT, "tests/models/opensim/Rajagopal2016.osim"))
    ap.add_argument("--poses", type=int, default=5)
    args = ap.parse_args()
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("error")
    path = os.path.abspath(args.model)
    loads = []
    for _ in range(3):
        t = time.perf_counter()
        model = osim.Model(path)
        state = model.initSystem()
        loads.append(time.perf_counter() - t)
    coords = list(model.getCoordinateSet())
    muscles = [model.getMuscles().get(i) for i in range(model.getMuscles().getSize())]
    rng = np.random.default_rng(7)
    poses = []
    for _ in range(args.poses):
        poses.append({c.getName(): float(rng.uniform(max(c.getRangeMin(), -np.pi), min(c.getRangeMax(), np.pi))) for c in coords})
    t_len = t_all = 0.0
    for q in poses:
        for c in coords:
            c.setValue(state, q[c.getName()], False)
        model.realizePosition(state)
        t = time.perf_counter()
        for m in muscles:
            m.getLength(state)
        t_len += time.perf_counter() - t
        t = time.perf_counter()
        for m in muscles:
            m.getLength(state)
            for c in coords:
                m.computeMomentArm(state, c)
        t_all += time.perf_counter() - t
    opensim_us = {"load_us": float(np.median(loads)) * 1e6, "lengths_us": t_len / len(poses) * 1e6,
                  "lengths_and_moment_arms_us": t_all / len(poses) * 1e6}
    with tempfile.TemporaryDirectory() as tmp:
        pfile = os.path.join(tmp, "poses.json")
        with open(pfile, "w") as f:
            json.dump(poses, f)
        subprocess.run(["cargo", "build", "--release", "-q", "-p", "motus-io", "--example", "time_muscles"], cwd=ROOT, check=True)
        exe = os.path.join(ROOT, "target", "release", "examples", "time_muscles")
        out = subprocess.run([exe, path, pfile, "200"], check=True, capture_output=True, text=True).stdout
    motus_us = json.loads(out)
    print(f"model {os.path.basename(path)}: {len(muscles)} muscles, {len(coords)} coordinates, {len(poses)} poses")
    print(f"{'quantity':<28} {'OpenSim 4.6':>14} {'Motus':>12} {'speed-up':>9}")
    for key, label in [("load_us", "load model"), ("lengths_us", "all lengths, per pose"),
                       ("lengths_and_moment_arms_us", "lengths + all moment arms")]:
        o, m = opensim_us[key], motus_us[key]
        print(f"{label:<28} {o:>11.1f} us {m:>9.1f} us {o / m:>8.1f}x")


if __name__ == "__main__":
    main()
