#!/usr/bin/env python3
"""Goldens for static optimization and joint reactions: OpenSim 4.6's AnalyzeTool run on
tests/data/opensim/gait10dof_Setup_SO.xml (StaticOptimization, activation exponent 2, muscle
physiology, the pipeline's reserve actuators, force plates, 6 Hz filter, 0.5-1.5 s of the
Gait10dof18musc walk) and then gait10dof_Setup_JR.xml (JointReaction at hip_r, knee_r,
ankle_r on the child bodies in their frames, muscle forces from the static optimization), and
the static optimization again with activation exponent 3.

Run from the repository root (needs `pip install opensim`):
    python3 tools/oracle/opensim_so_jr.py
Writes tests/golden/opensim_so_gait10dof_{activation,force}.sto, opensim_so3_gait10dof_activation.sto
and opensim_jr_gait10dof.sto.
"""
import os
import shutil

import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DATA = os.path.join(ROOT, "tests", "data", "opensim")
GOLDEN = os.path.join(ROOT, "tests", "golden")


def main():
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("error")
    try:
        for setup in ["gait10dof_Setup_SO.xml", "gait10dof_Setup_JR.xml"]:
            tool = osim.AnalyzeTool(os.path.join(DATA, setup))
            if not tool.run():
                raise RuntimeError(f"{setup}: AnalyzeTool failed")
        cubic = open(os.path.join(DATA, "gait10dof_Setup_SO.xml")).read()
        cubic = cubic.replace("<activation_exponent>2<", "<activation_exponent>3<").replace("<results_directory>ResultsSO<", "<results_directory>ResultsSO3<")
        with open(os.path.join(DATA, "so3.xml"), "w") as f:
            f.write(cubic)
        if not osim.AnalyzeTool(os.path.join(DATA, "so3.xml")).run():
            raise RuntimeError("exponent 3: AnalyzeTool failed")
        shutil.copy(os.path.join(DATA, "ResultsSO3", "walk_StaticOptimization_activation.sto"), os.path.join(GOLDEN, "opensim_so3_gait10dof_activation.sto"))
        shutil.copy(os.path.join(DATA, "ResultsSO", "walk_StaticOptimization_activation.sto"), os.path.join(GOLDEN, "opensim_so_gait10dof_activation.sto"))
        shutil.copy(os.path.join(DATA, "ResultsSO", "walk_StaticOptimization_force.sto"), os.path.join(GOLDEN, "opensim_so_gait10dof_force.sto"))
        shutil.copy(os.path.join(DATA, "ResultsJR", "walk_JointReaction_ReactionLoads.sto"), os.path.join(GOLDEN, "opensim_jr_gait10dof.sto"))
    finally:
        for d in ["ResultsSO", "ResultsJR", "ResultsSO3"]:
            shutil.rmtree(os.path.join(DATA, d), ignore_errors=True)
        if os.path.exists(os.path.join(DATA, "so3.xml")):
            os.remove(os.path.join(DATA, "so3.xml"))
    print("opensim_so_gait10dof_{activation,force}.sto, opensim_jr_gait10dof.sto")


if __name__ == "__main__":
    main()
