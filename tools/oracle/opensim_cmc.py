#!/usr/bin/env python3
"""Goldens for computed muscle control: OpenSim 4.6's CMCTool run on
tests/data/opensim/arm26_Setup_CMC.xml (the CMC tutorial's arm: 6 Thelen muscles, two reserves,
its IK kinematics filtered at 6 Hz, 10 ms window, 0-1 s) and gait10dof_Setup_CMC.xml (the
Gait10dof18musc pipeline's CMC setup on the IK kinematics instead of RRA's, which are not
shipped: 18 Millard muscles, the pipeline's reserves and residuals, force plates, 6 Hz, 5 ms
window, 0.6-1.9 s).

Run from the repository root (needs `pip install opensim`):
    python3 tools/oracle/opensim_cmc.py
Writes tests/golden/opensim_cmc_{arm26,gait10dof}_{controls,pErr,states}.sto: the controls of
every window (the nodes of OpenSim's NAME_controls.xml), the position errors, and the states
at the window ends (interpolated linearly between OpenSim's integration steps).
"""
import os
import shutil
import sys
import time
import xml.etree.ElementTree as ET

import numpy as np
import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DATA = os.path.join(ROOT, "tests", "data", "opensim")
GOLDEN = os.path.join(ROOT, "tests", "golden")
CASES = {"arm26": ("arm26_Setup_CMC.xml", "ResultsCMC_arm26", "arm26"), "gait10dof": ("gait10dof_Setup_CMC.xml", "ResultsCMC_gait10dof", "walk")}


def read_sto(path):
    lines = open(path).read().splitlines()
    end = next(k for k, l in enumerate(lines) if l.strip() == "endheader")
    labels = lines[end + 1].split("\t")
    rows = np.array([[float(x) for x in l.split()] for l in lines[end + 2:] if l.strip()])
    return labels, rows


def write_sto(path, name, labels, rows):
    with open(path, "w") as f:
        f.write(f"{name}\nversion=1\nnRows={len(rows)}\nnColumns={len(labels)}\ninDegrees=no\nendheader\n")
        f.write("\t".join(labels) + "\n")
        for r in rows:
            f.write("\t".join(f"{x:.10g}" for x in r) + "\n")


def control_nodes(path):
    """Each control's nodes (time, value) from a ControlSet file."""
    out = {}
    for c in ET.parse(path).getroot().iter("ControlLinear"):
        name = c.get("name").removesuffix(".excitation")
        nodes = c.find("x_nodes")
        out[name] = [(float(n.find("t").text), float(n.find("value").text)) for n in nodes.iter("ControlLinearNode")]
    return out


def main(cases):
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("error")
    for case in cases:
        setup, results, name = CASES[case]
        out = os.path.join(DATA, results)
        try:
            start = time.perf_counter()
            if not osim.CMCTool(os.path.join(DATA, setup)).run():
                raise RuntimeError(f"{setup}: CMCTool failed")
            print(f"{case}: OpenSim CMC {time.perf_counter() - start:.1f} s")
            nodes = control_nodes(os.path.join(out, f"{name}_controls.xml"))
            names = list(nodes)
            times = [t for t, _ in nodes[names[0]]]
            for n in names:
                if [t for t, _ in nodes[n]] != times:
                    raise RuntimeError(f"control {n} has its own node times")
            rows = [[t] + [nodes[n][k][1] for n in names] for k, t in enumerate(times)]
            write_sto(os.path.join(GOLDEN, f"opensim_cmc_{case}_controls.sto"), "controls", ["time"] + names, rows)
            shutil.copy(os.path.join(out, f"{name}_pErr.sto"), os.path.join(GOLDEN, f"opensim_cmc_{case}_pErr.sto"))
            labels, states = read_sto(os.path.join(out, f"{name}_states.sto"))
            at = np.array(times)
            at = at[(at >= states[0, 0]) & (at <= states[-1, 0])]
            sampled = [at] + [np.interp(at, states[:, 0], states[:, c]) for c in range(1, len(labels))]
            write_sto(os.path.join(GOLDEN, f"opensim_cmc_{case}_states.sto"), "states", labels, np.array(sampled).T)
        finally:
            shutil.rmtree(out, ignore_errors=True)


if __name__ == "__main__":
    main(sys.argv[1:] or list(CASES))
