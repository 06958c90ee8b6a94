#!/usr/bin/env python3
"""Times the gait-lab pipeline IK -> ID -> SO in Motus and in OpenSim 4.6 on the same files and
prints the ratios.

Pipeline (Gait2354_Simbody subject01_walk1, 0.4-1.6 s, the OutputReference subject model):
  IK  tests/data/opensim/gait2354_Setup_IK.xml on subject01_walk1.trc
  ID  the IK motion, 6 Hz coordinate filter, force-plate ExternalLoads, muscles excluded
  SO  tests/data/opensim/gait2354_Setup_SO.xml on the IK motion (54 muscles, the pipeline's
      23 residual and reserve actuators, exponent 2)
Each step reads its inputs and writes its outputs. OpenSim: the tool's construction (which
loads the model) and run() in this Python process. Motus: wall time of the `motus ik`,
`motus id`, `motus so` commands (process start and model loading included), best of 3.

Needs: pip install opensim numpy; a release build (cargo build --release -p motus-cli).
Run from the repository root:
    python3 tools/bench/compare_opensim_pipeline.py
"""
import os
import shutil
import subprocess
import tempfile
import time

import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DATA = os.path.join(ROOT, "tests", "data", "opensim")
MODEL = os.path.join(ROOT, "tests", "models", "opensim", "gait2354_subject01.osim")
MOTUS = os.path.join(ROOT, "target", "release", "motus")


def id_setup(path, motion, results):
    with open(path, "w") as f:
        f.write(f"""<?xml version="1.0"?>
<OpenSimDocument Version="40000"><InverseDynamicsTool name="walk">
<results_directory>{results}</results_directory><model_file>{MODEL}</model_file>
<time_range>0.4 1.6</time_range><forces_to_exclude>Muscles</forces_to_exclude>
<external_loads_file>{os.path.join(DATA, "subject01_walk1_grf.xml")}</external_loads_file>
<coordinates_file>{motion}</coordinates_file>
<lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
<output_gen_force_file>id.sto</output_gen_force_file>
</InverseDynamicsTool></OpenSimDocument>
""")


def so_setup(path, motion, results):
    text = open(os.path.join(DATA, "gait2354_Setup_SO.xml")).read()
    text = text.replace("../../models/opensim/gait2354_subject01.osim", MODEL)
    text = text.replace(">gait2354_Actuators.xml<", ">" + os.path.join(DATA, "gait2354_Actuators.xml") + "<")
    text = text.replace(">subject01_walk1_grf.xml<", ">" + os.path.join(DATA, "subject01_walk1_grf.xml") + "<")
    text = text.replace(">subject01_walk1_ik.mot<", ">" + motion + "<")
    text = text.replace("<results_directory>ResultsSO", "<results_directory>" + results)
    with open(path, "w") as f:
        f.write(text)


def opensim_pipeline(work):
    times = {}
    t = time.perf_counter()
    ik = osim.InverseKinematicsTool(os.path.join(DATA, "gait2354_Setup_IK.xml"))
    ik.set_model_file(MODEL)
    ik.setMarkerDataFileName(os.path.join(DATA, "subject01_walk1.trc"))
    ik.setOutputMotionFileName(os.path.join(work, "ik.mot"))
    ik.set_results_directory(work)
    ik.run()
    times["IK"] = time.perf_counter() - t
    id_setup(os.path.join(work, "id.xml"), os.path.join(work, "ik.mot"), work)
    t = time.perf_counter()
    osim.InverseDynamicsTool(os.path.join(work, "id.xml")).run()
    times["ID"] = time.perf_counter() - t
    so_setup(os.path.join(work, "so.xml"), os.path.join(work, "ik.mot"), work)
    t = time.perf_counter()
    osim.AnalyzeTool(os.path.join(work, "so.xml")).run()
    times["SO"] = time.perf_counter() - t
    return times


def motus_pipeline(work):
    times = {}
    steps = [
        ("IK", ["ik", os.path.join(DATA, "gait2354_Setup_IK.xml"), "--model", MODEL, "--markers", os.path.join(DATA, "subject01_walk1.trc"), "--output", os.path.join(work, "ik.mot")]),
        ("ID", ["id", os.path.join(work, "id.xml")]),
        ("SO", ["so", os.path.join(work, "so.xml")]),
    ]
    id_setup(os.path.join(work, "id.xml"), os.path.join(work, "ik.mot"), work)
    so_setup(os.path.join(work, "so.xml"), os.path.join(work, "ik.mot"), work)
    for name, args in steps:
        best = float("inf")
        for _ in range(3):
            t = time.perf_counter()
            subprocess.run([MOTUS] + args, check=True, stdout=subprocess.DEVNULL, cwd=work)
            best = min(best, time.perf_counter() - t)
        times[name] = best
    return times


def main():
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("error")
    if not os.path.exists(MOTUS):
        raise SystemExit(f"{MOTUS} missing: run cargo build --release -p motus-cli")
    a, b = tempfile.mkdtemp(), tempfile.mkdtemp()
    try:
        theirs = opensim_pipeline(a)
        ours = motus_pipeline(b)
    finally:
        shutil.rmtree(a)
        shutil.rmtree(b)
    print(f"{'step':6s} {'OpenSim 4.6 (s)':>16s} {'Motus (s)':>10s} {'ratio':>7s}")
    for k in ["IK", "ID", "SO"]:
        print(f"{k:6s} {theirs[k]:16.3f} {ours[k]:10.4f} {theirs[k] / ours[k]:7.1f}x")
    total_t, total_o = sum(theirs.values()), sum(ours.values())
    print(f"{'total':6s} {total_t:16.3f} {total_o:10.4f} {total_t / total_o:7.1f}x")


if __name__ == "__main__":
    main()
