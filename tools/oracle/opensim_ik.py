#!/usr/bin/env python3
"""Goldens for inverse kinematics: OpenSim 4.6's InverseKinematicsTool on the Gait2354 walk
(subject01_simbody.osim of the pipeline's OutputReference, 0.4-1.6 s) and the Gait10dof18musc
walk (its OutputReference subject01.osim, 0-2.5 s), with the pipelines' own task sets.

Writes, per case, tests/golden/opensim_ik_<case>.mot (coordinates; degrees for rotations)
and tests/golden/opensim_ik_<case>_marker_errors.sto (total squared error, RMS and max, m).
Run from the repository root (needs `pip install opensim`):
    python3 tools/oracle/opensim_ik.py
"""
import os
import shutil
import tempfile

import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
MODELS = os.path.join(ROOT, "tests", "models", "opensim")
DATA = os.path.join(ROOT, "tests", "data", "opensim")
GOLDEN = os.path.join(ROOT, "tests", "golden")

CASES = [
    ("gait2354", "gait2354_subject01.osim", "gait2354_Setup_IK.xml", "subject01_walk1.trc", (0.4, 1.6)),
    ("gait10dof", "gait10dof18musc_subject01.osim", "gait10dof_Setup_IK.xml", "gait10dof_walk.trc", (0.0, 2.5)),
]


def main():
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("error")
    for name, model_file, setup, trc, (t0, t1) in CASES:
        with tempfile.TemporaryDirectory() as tmp:
            tool = osim.InverseKinematicsTool(os.path.join(DATA, setup))
            model = osim.Model(os.path.join(MODELS, model_file))
            tool.setModel(model)
            tool.set_marker_file(os.path.join(DATA, trc))
            tool.setStartTime(t0)
            tool.setEndTime(t1)
            tool.set_results_directory(tmp)
            tool.set_report_errors(True)
            out = os.path.join(tmp, f"{name}_ik.mot")
            tool.set_output_motion_file(out)
            tool.run()
            shutil.copy(out, os.path.join(GOLDEN, f"opensim_ik_{name}.mot"))
            errors = [f for f in os.listdir(tmp) if f.endswith("marker_errors.sto")]
            shutil.copy(os.path.join(tmp, errors[0]), os.path.join(GOLDEN, f"opensim_ik_{name}_marker_errors.sto"))
            print(f"{name}: {out} -> tests/golden/opensim_ik_{name}.mot")


if __name__ == "__main__":
    main()
