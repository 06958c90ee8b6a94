#!/usr/bin/env python3
"""Goldens for AnalyzeTool setups that OpenSim 4.6 runs and Motus used to refuse or run
differently, on the Gait10dof18musc walk of tests/data/opensim:

  - a states file: OpenSim's StatesReporter writes the model's states from the IK motion
    (6 Hz filter, 0.5-1.5 s) to tests/data/opensim/gait10dof_walk_states.sto; the static
    optimization setup is then run on it with `states_file` instead of `coordinates_file`
    (tests/data/opensim/gait10dof_Setup_SO_states.xml),
  - JointReaction with `step_interval` 10 (tests/data/opensim/gait10dof_Setup_JR_step10.xml),
    on the forces of the shipped static optimization setup.

Run from the repository root (needs `pip install opensim`):
    python3 tools/oracle/opensim_analyze_setups.py
Writes tests/golden/opensim_so_states_gait10dof_activation.sto and
tests/golden/opensim_jr_step10_gait10dof.sto, and the data files named above.
"""
import os
import re
import shutil

import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DATA = os.path.join(ROOT, "tests", "data", "opensim")
GOLDEN = os.path.join(ROOT, "tests", "golden")
STATES_REPORTER = """<StatesReporter name="StatesReporter">
					<on>true</on>
					<start_time>-Inf</start_time>
					<end_time>Inf</end_time>
					<step_interval>1</step_interval>
					<in_degrees>false</in_degrees>
				</StatesReporter>"""


def write(name, text):
    with open(os.path.join(DATA, name), "w") as f:
        f.write(text)
    return os.path.join(DATA, name)


def run(path):
    if not osim.AnalyzeTool(path).run():
        raise RuntimeError(f"{path}: AnalyzeTool failed")


def main():
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("error")
    so = open(os.path.join(DATA, "gait10dof_Setup_SO.xml")).read()
    jr = open(os.path.join(DATA, "gait10dof_Setup_JR.xml")).read()
    temporary = ["states_reporter.xml"]
    try:
        reporter = re.sub(r"<StaticOptimization name=.*?</StaticOptimization>", STATES_REPORTER, so, flags=re.S)
        reporter = reporter.replace("<results_directory>ResultsSO<", "<results_directory>ResultsStates<")
        run(write("states_reporter.xml", reporter))
        shutil.copy(os.path.join(DATA, "ResultsStates", "walk_StatesReporter_states.sto"), os.path.join(DATA, "gait10dof_walk_states.sto"))
        from_states = so.replace("<coordinates_file>gait10dof_walk_ik.mot</coordinates_file>", "<states_file>gait10dof_walk_states.sto</states_file>")
        from_states = from_states.replace("<lowpass_cutoff_frequency_for_coordinates>6<", "<lowpass_cutoff_frequency_for_coordinates>-1<")
        from_states = from_states.replace("<results_directory>ResultsSO<", "<results_directory>ResultsSOStates<")
        run(write("gait10dof_Setup_SO_states.xml", from_states))
        shutil.copy(os.path.join(DATA, "ResultsSOStates", "walk_StaticOptimization_activation.sto"), os.path.join(GOLDEN, "opensim_so_states_gait10dof_activation.sto"))
        run(os.path.join(DATA, "gait10dof_Setup_SO.xml"))
        step10 = jr.replace("<step_interval>1</step_interval>", "<step_interval>10</step_interval>").replace("<results_directory>ResultsJR<", "<results_directory>ResultsJR10<")
        run(write("gait10dof_Setup_JR_step10.xml", step10))
        shutil.copy(os.path.join(DATA, "ResultsJR10", "walk_JointReaction_ReactionLoads.sto"), os.path.join(GOLDEN, "opensim_jr_step10_gait10dof.sto"))
    finally:
        for d in ["ResultsStates", "ResultsSOStates", "ResultsSO", "ResultsJR10"]:
            shutil.rmtree(os.path.join(DATA, d), ignore_errors=True)
        for f in temporary:
            if os.path.exists(os.path.join(DATA, f)):
                os.remove(os.path.join(DATA, f))
    print("opensim_so_states_gait10dof_activation.sto, opensim_jr_step10_gait10dof.sto")


if __name__ == "__main__":
    main()
