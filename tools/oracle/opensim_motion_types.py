#!/usr/bin/env python3
"""Golden for the motion type OpenSim 4.6 gives each coordinate (rotational, translational or
coupled), which decides whether files store it in degrees and whether its generalized force
is a `_moment` or a `_force`, for every model in tests/models/opensim (synthetic ones too).

Run from the repository root (needs `pip install opensim`):
    python3 tools/oracle/opensim_motion_types.py
Writes tests/golden/opensim_motion_types.json.
"""
import json
import os

import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
MODELS = os.path.join(ROOT, "tests", "models", "opensim")
NAMES = {1: "rotational", 2: "translational", 3: "coupled"}


def main():
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("error")
    out = {"source": f"OpenSim {osim.__version__}, tools/oracle/opensim_motion_types.py", "models": {}}
    for d, _, files in sorted(os.walk(MODELS)):
        for f in sorted(files):
            if f.endswith(".osim"):
                rel = os.path.relpath(os.path.join(d, f), MODELS)
                model = osim.Model(os.path.join(d, f))
                out["models"][rel] = {c.getName(): NAMES[c.getMotionType()] for c in model.getCoordinateSet()}
    with open(os.path.join(ROOT, "tests", "golden", "opensim_motion_types.json"), "w") as fh:
        json.dump(out, fh, indent=1)
    print(f"{len(out['models'])} models")


if __name__ == "__main__":
    main()
