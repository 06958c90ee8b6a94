#!/usr/bin/env python3
"""Goldens for `.osim` export: OpenSim 4.6 loads the files `motus model convert` writes and
evaluates them at seeded random poses.

For each model Motus reads (built-ins, a URDF, Motus TOML files, and OpenSim files written
back), the script converts it with the release `motus` binary, loads the result in OpenSim
and records, at POSES poses (coordinates uniform within their ranges, clipped to ±π, coupled
coordinates from their constraints):
  - the pose (OpenSim's coordinate values; locked coordinates keep their default),
  - every body's origin and rotation in ground and every marker's position,
  - the mass matrix in coordinate order,
  - each muscle's path length measured from its current tangent points (as
    opensim_models.py's `path_length`).
It also records the FNV-1a 64 hash of the written file, so the Rust test knows the golden
was made from exactly the text Motus writes today.

Run from the repository root (needs `pip install opensim` and `cargo build --release`):
    python3 tools/oracle/opensim_export.py [NAME ...]
Writes tests/golden/opensim_export_<name>.json.
"""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np
import opensim as osim

from opensim_models import body_poses, couplers, marker_positions, mass_matrix, path_length, random_pose, set_pose, u_indices

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
GOLDEN = os.path.join(ROOT, "tests", "golden")
MOTUS = os.path.join(ROOT, "target", "release", "motus")
POSES = 4

CASES = [
    ("arm2", "builtin:arm2"),
    ("arm5", "builtin:arm5"),
    ("human40", "builtin:human40"),
    ("human40_hill", "builtin:human40_hill"),
    ("driver", "builtin:driver"),
    ("shoulder11", "builtin:shoulder11"),
    ("arm7_urdf", "tests/models/arm7.urdf"),
    ("custom_knee_toml", "tests/models/custom_knee.toml"),
    ("tree30_toml", "tests/models/tree30.toml"),
    ("arm26", "tests/models/opensim/arm26.osim"),
    ("gait2354", "tests/models/opensim/gait2354_simbody.osim"),
    ("rajagopal2016", "tests/models/opensim/Rajagopal2016.osim"),
    ("leg_v3", "tests/models/opensim/synthetic/leg_v3.osim"),
]


def fnv1a64(data):
    h = 0xcbf29ce484222325
    for b in data:
        h = ((h ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return f"{h:016x}"


def main():
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("error")
    only = sys.argv[1:]
    with tempfile.TemporaryDirectory() as tmp:
        for name, source in CASES:
            if only and name not in only:
                continue
            out = os.path.join(tmp, f"{name}.osim")
            subprocess.run([MOTUS, "model", "convert", source, out], cwd=ROOT, check=True, capture_output=True)
            with open(out, "rb") as f:
                digest = fnv1a64(f.read())
            model = osim.Model(out)
            state = model.initSystem()
            gmodel = osim.Model(out)
            gstate = gmodel.initSystem()
            coords = list(model.getCoordinateSet())
            uidx = u_indices(gmodel, gstate)
            coupled = couplers(model)
            muscles = [model.getMuscles().get(i) for i in range(model.getMuscles().getSize())]
            rng = np.random.default_rng(20261217)
            poses = []
            for _ in range(POSES):
                q = random_pose(rng, coords, coupled)
                set_pose(model, state, q)
                q = {c.getName(): c.getValue(state) for c in coords}
                bodies = body_poses(model, state)
                markers = marker_positions(model, state)
                set_pose(gmodel, gstate, q)
                mass = mass_matrix(gmodel, gstate, uidx)
                poses.append({"q": q, "bodies": bodies, "markers": markers, "mass_matrix": mass,
                              "path_lengths": {m.getName(): path_length(m, state) for m in muscles}})
            golden = {"source": f"OpenSim {osim.__version__}, tools/oracle/opensim_export.py", "model": source,
                      "fnv1a64": digest, "coordinates": [c.getName() for c in coords], "poses": poses}
            with open(os.path.join(GOLDEN, f"opensim_export_{name}.json"), "w") as f:
                json.dump(golden, f, indent=None, separators=(",", ":"))
            print(f"{name}: {len(coords)} coordinates, {model.getNumBodies()} bodies, {len(muscles)} muscles")


if __name__ == "__main__":
    main()
