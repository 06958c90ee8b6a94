#!/usr/bin/env python3
"""Goldens for how OpenSim 4.6 runs InverseKinematicsTool setups unchanged: which files it
writes where, from the setup's folder.

Each case lays out the Gait10dof18musc pipeline's folders in a temporary tree (the setup in
IK/, the model and markers where its relative paths point), runs the setup from its own
folder with a short time range and `report_marker_locations` on, and records every file
written, relative to the tree (IK/results_walk exists beforehand, as in OpenSim's Rajagopal
pipeline: OpenSim 4.6 writes the motion before it makes the results folder). The nested case also keeps OpenSim's model marker locations.

Writes tests/golden/opensim_ik_setups.json and
tests/golden/opensim_ik_model_marker_locations.sto.
Run from the repository root (needs `pip install opensim`):
    python3 tools/oracle/opensim_ik_setups.py
"""
import json
import os
import re
import shutil
import tempfile

import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
MODELS = os.path.join(ROOT, "tests", "models", "opensim")
DATA = os.path.join(ROOT, "tests", "data", "opensim")
GOLDEN = os.path.join(ROOT, "tests", "golden")

FILES = {"subject01.osim": os.path.join(MODELS, "gait10dof18musc_subject01.osim"),
         "ExperimentalData/subject01_walk.trc": os.path.join(DATA, "gait10dof_walk.trc")}
# name, setup edits: the Gait10dof18musc setup as shipped (no tool name, results in ./), and
# with the layout of OpenSim's Rajagopal pipeline (a named tool whose output_motion_file
# already names its results_directory)
CASES = [
    ("shipped", []),
    ("nested", [("<InverseKinematicsTool>", '<InverseKinematicsTool name="walk">'),
                (r"<results_directory>[^<]*</results_directory>", "<results_directory>./results_walk</results_directory>"),
                (r"<output_motion_file>[^<]*</output_motion_file>", "<output_motion_file>./results_walk/ik_output_walk.mot</output_motion_file>")]),
]
SETUP = "gait10dof_Setup_IK.xml"
TIME_RANGE = "0.5 0.6"


def tree_setup(tmp, edits):
    os.makedirs(os.path.join(tmp, "IK", "results_walk"))
    for rel, src in FILES.items():
        os.makedirs(os.path.dirname(os.path.join(tmp, rel)) or tmp, exist_ok=True)
        shutil.copy(src, os.path.join(tmp, rel))
    text = open(os.path.join(DATA, SETUP)).read()
    for pattern, replacement in edits:
        text = re.sub(pattern, replacement, text, count=1)
    text = re.sub(r"<time_range>[^<]*</time_range>", f"<time_range>{TIME_RANGE}</time_range>", text)
    text = re.sub(r"<report_marker_locations>[^<]*</report_marker_locations>", "<report_marker_locations>true</report_marker_locations>", text)
    path = os.path.join(tmp, "IK", "setup.xml")
    open(path, "w").write(text)
    return path


def main():
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("error")
    out = {"source": f"OpenSim {osim.__version__}, tools/oracle/opensim_ik_setups.py", "setup": SETUP, "files": sorted(FILES),
           "time_range": TIME_RANGE, "cases": {}}
    for name, edits in CASES:
        with tempfile.TemporaryDirectory() as tmp:
            tree_setup(tmp, edits)
            before = {os.path.relpath(os.path.join(d, f), tmp) for d, _, fs in os.walk(tmp) for f in fs}
            cwd = os.getcwd()
            os.chdir(os.path.join(tmp, "IK"))
            try:
                osim.InverseKinematicsTool("setup.xml").run()
            finally:
                os.chdir(cwd)
            after = {os.path.relpath(os.path.join(d, f), tmp) for d, _, fs in os.walk(tmp) for f in fs}
            written = sorted(after - before)
            out["cases"][name] = {"edits": edits, "written": written}
            for w in written:
                if name == "nested" and w.endswith("_ik_model_marker_locations.sto"):
                    shutil.copy(os.path.join(tmp, w), os.path.join(GOLDEN, "opensim_ik_model_marker_locations.sto"))
            print(name, written)
    with open(os.path.join(GOLDEN, "opensim_ik_setups.json"), "w") as f:
        json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()
