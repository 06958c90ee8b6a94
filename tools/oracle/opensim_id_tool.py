#!/usr/bin/env python3
"""Goldens for the inverse dynamics tool: OpenSim 4.6's InverseDynamicsTool run on the
Gait2354 and Gait10dof18musc walks (each pipeline's OutputReference model and IK motion, the
force-plate ExternalLoads, 6 Hz coordinate filter, muscles excluded), and on the Gait2354 motion
that OpenSim 4.6's IK writes (times rounded to 1 ms, so the filter resamples first).

Also a Rajagopal2016 motion with coupled coordinates (`knee_angle_r_beta`: OpenSim stores
them unconverted in a degrees file and names their generalized force `_force`): smooth
sinusoids within each free coordinate's range, the dependent coordinates from their couplers,
converted to degrees by OpenSim itself (tests/data/opensim/rajagopal_motion.mot), then run
through the tool (6 Hz filter, no external loads).

Also records the tool's coordinate conditioning step by step (Storage::pad by half the rows,
Storage::lowpassIIR at 6 Hz, GCVSplineSet of degree 5 with its first and second derivatives)
for a few coordinates, so the filter and the splines are checked on their own.

Run from the repository root (needs `pip install opensim numpy`):
    python3 tools/oracle/opensim_id_tool.py
Writes tests/golden/opensim_id_tool_*.sto and tests/golden/opensim_coordinate_filter.json.
"""
import json
import os
import shutil
import tempfile

import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DATA = os.path.join(ROOT, "tests", "data", "opensim")
MODELS = os.path.join(ROOT, "tests", "models", "opensim")
GOLDEN = os.path.join(ROOT, "tests", "golden")

RUNS = [
    ("gait2354", "gait2354_subject01.osim", os.path.join(DATA, "subject01_walk1_ik.mot"), "subject01_walk1_grf.xml", (0.4, 1.6)),
    ("gait2354_rounded", "gait2354_subject01.osim", os.path.join(GOLDEN, "opensim_ik_gait2354.mot"), "subject01_walk1_grf.xml", (0.4, 1.6)),
    ("gait10dof", "gait10dof18musc_subject01.osim", os.path.join(DATA, "gait10dof_walk_ik.mot"), "gait10dof_walk_grf.xml", (0.0, 2.5)),
]
FILTER_COLUMNS = ["knee_angle_r", "hip_flexion_r", "pelvis_ty"]
RAJAGOPAL_MOTION = os.path.join(DATA, "rajagopal_motion.mot")


def rajagopal_motion():
    """Smooth sinusoids within each coordinate's range (100 Hz, 1 s; locked coordinates at
    their default, as IK leaves them), couplers applied, written in degrees by OpenSim's own
    conversion."""
    import math
    model = osim.Model(os.path.join(MODELS, "Rajagopal2016.osim"))
    state = model.initSystem()
    coords = list(model.getCoordinateSet())
    labels = osim.ArrayStr()
    labels.append("time")
    for c in coords:
        labels.append(c.getName())
    store = osim.Storage()
    store.setColumnLabels(labels)
    couplers = [osim.CoordinateCouplerConstraint.safeDownCast(model.getConstraintSet().get(i)) for i in range(model.getConstraintSet().getSize())]
    couplers = [c for c in couplers if c is not None]
    for k in range(101):
        t = k / 100.0
        q = {}
        for j, c in enumerate(coords):
            if c.get_locked():
                q[c.getName()] = c.getDefaultValue()
                continue
            lo, hi = max(c.getRangeMin(), -1.0), min(c.getRangeMax(), 1.0)
            mid, amp = 0.5 * (lo + hi), 0.3 * (hi - lo)
            q[c.getName()] = mid + amp * math.sin(2 * math.pi * (0.7 + 0.05 * j) * t + 0.3 * j)
        for cc in couplers:
            names = cc.getIndependentCoordinateNames()
            x = osim.Vector(names.getSize(), 0.0)
            for i in range(names.getSize()):
                x.set(i, q[names.get(i)])
            q[cc.getDependentCoordinateName()] = cc.getFunction().calcValue(x)
        row = osim.Vector(len(coords), 0.0)
        for j, c in enumerate(coords):
            row.set(j, q[c.getName()])
        store.append(t, row)
    store.setName("rajagopal motion")
    store.setInDegrees(False)
    model.getSimbodyEngine().convertRadiansToDegrees(store)
    store.printResult(store, "rajagopal_motion", DATA, -1, ".mot")
    return RAJAGOPAL_MOTION


def run_tool(name, model, motion, loads, time_range, cutoff=6.0):
    work = tempfile.mkdtemp()
    try:
        loaded = osim.Model(os.path.join(MODELS, model))
        tool = osim.InverseDynamicsTool()
        tool.setModel(loaded)
        tool.setCoordinatesFileName(motion)
        if loads:
            tool.setExternalLoadsFileName(os.path.join(DATA, loads))
        tool.setLowpassCutoffFrequency(cutoff)
        tool.setStartTime(time_range[0])
        tool.setEndTime(time_range[1])
        excluded = osim.ArrayStr()
        excluded.append("Muscles")
        tool.setExcludedForces(excluded)
        tool.setResultsDir(work)
        tool.setOutputGenForceFileName("id.sto")
        if not tool.run():
            raise RuntimeError(f"{name}: InverseDynamicsTool failed")
        shutil.copy(os.path.join(work, "id.sto"), os.path.join(GOLDEN, f"opensim_id_tool_{name}.sto"))
    finally:
        shutil.rmtree(work)


def conditioning(motion):
    raw = osim.Storage(motion)
    n = raw.getSize()
    s = osim.Storage(motion)
    s.pad(n // 2)
    s.lowpassIIR(6.0)
    times = osim.ArrayDouble()
    s.getTimeColumn(times)
    splines = osim.GCVSplineSet(5, s)
    raw_times = osim.ArrayDouble()
    raw.getTimeColumn(raw_times)
    at = [raw_times.get(i) for i in range(n)]
    out = {"motion": os.path.relpath(motion, ROOT), "pad": n // 2, "cutoff_hz": 6.0,
           "filtered_time": [times.get(i) for i in range(times.getSize())], "columns": {}}
    for c in FILTER_COLUMNS:
        col = osim.ArrayDouble()
        s.getDataColumn(s.getStateIndex(c), col)
        f = splines.get(c)
        out["columns"][c] = {
            "filtered": [col.get(i) for i in range(col.getSize())],
            "spline_at_input_times": [[f.calcValue(osim.Vector(1, t)),
                                       f.calcDerivative(osim.StdVectorInt([0]), osim.Vector(1, t)),
                                       f.calcDerivative(osim.StdVectorInt([0, 0]), osim.Vector(1, t))] for t in at],
        }
    out["input_time"] = at
    return out


def main():
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("error")
    for run in RUNS:
        run_tool(*run)
        print(f"opensim_id_tool_{run[0]}.sto")
    run_tool("rajagopal", "Rajagopal2016.osim", rajagopal_motion(), None, (0.1, 0.9))
    print("opensim_id_tool_rajagopal.sto")
    filt = {"source": "OpenSim 4.6 Storage::pad, Storage::lowpassIIR, GCVSplineSet(5); tools/oracle/opensim_id_tool.py",
            "cases": [conditioning(RUNS[0][2]), conditioning(RUNS[1][2])]}
    with open(os.path.join(GOLDEN, "opensim_coordinate_filter.json"), "w") as f:
        json.dump(filt, f, separators=(",", ":"))
    print("opensim_coordinate_filter.json")


if __name__ == "__main__":
    main()
