#!/usr/bin/env python3
"""Goldens for inverse dynamics with external loads: OpenSim 4.6's InverseDynamicsSolver on
the Gait2354 subject model (muscles disabled, gravity on) at seeded random states (q within
ranges, random speeds and accelerations) with a ground-frame force, point and torque applied
to calcn_r, as an ExternalForce does.

Writes tests/golden/opensim_id_states.json: per state, q, u, udot (by coordinate), the
external load (N, m, N·m, ground frame) and the generalized forces (coordinate order).
Run from the repository root (needs `pip install opensim numpy`):
    python3 tools/oracle/opensim_id.py
"""
import json
import os

import numpy as np
import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
MODEL = os.path.join(ROOT, "tests", "models", "opensim", "gait2354_subject01.osim")


def main():
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("error")
    model = osim.Model(MODEL)
    for i in range(model.getForceSet().getSize()):
        model.getForceSet().get(i).set_appliesForce(False)
    state = model.initSystem()
    coords = list(model.getCoordinateSet())
    uidx = []
    for c in coords:
        state.setU(osim.Vector(state.getNU(), 0.0))
        c.setSpeedValue(state, 1.0)
        uidx.append([i for i in range(state.getNU()) if state.getU().get(i) == 1.0][0])
    body = model.getBodySet().get("calcn_r")
    mbi = body.getMobilizedBodyIndex()
    rng = np.random.default_rng(4)
    states = []
    for _ in range(20):
        q = {c.getName(): float(rng.uniform(max(c.getRangeMin(), -1.5), min(c.getRangeMax(), 1.5))) for c in coords}
        u = {c.getName(): float(rng.normal()) for c in coords}
        a = {c.getName(): float(rng.normal() * 3) for c in coords}
        for c in coords:
            c.setValue(state, q[c.getName()], False)
        q = {c.getName(): c.getValue(state) for c in coords}
        for c in coords:
            c.setSpeedValue(state, u[c.getName()])
        model.realizeVelocity(state)
        udot = osim.Vector(state.getNU(), 0.0)
        for k, c in enumerate(coords):
            udot.set(uidx[k], a[c.getName()])
        force = [float(x) for x in rng.normal(size=3) * [100, 700, 80]]
        point = [float(x) for x in rng.normal(size=3) * 0.3]
        torque = [float(x) for x in rng.normal(size=3) * 5]
        origin = body.getPositionInGround(state)
        r = np.array([point[k] - origin.get(k) for k in range(3)])
        moment = np.array(torque) + np.cross(r, np.array(force))
        body_forces = osim.VectorOfSpatialVec(model.getBodySet().getSize() + 1, osim.SpatialVec(osim.Vec3(0), osim.Vec3(0)))
        body_forces.set(mbi, osim.SpatialVec(osim.Vec3(*moment), osim.Vec3(*force)))
        solver = osim.InverseDynamicsSolver(model)
        # With explicit applied forces the solver adds none of the model's (gravity), so the
        # external load's share is the difference from the solve with no applied forces.
        none = osim.VectorOfSpatialVec(model.getBodySet().getSize() + 1, osim.SpatialVec(osim.Vec3(0), osim.Vec3(0)))
        zero = osim.Vector(state.getNU(), 0.0)
        with_model_forces = solver.solve(state, udot)
        load_share = [solver.solve(state, udot, zero, body_forces).get(i) - solver.solve(state, udot, zero, none).get(i)
                      for i in range(state.getNU())]
        tau = [with_model_forces.get(uidx[k]) + load_share[uidx[k]] for k in range(len(coords))]
        states.append({"q": q, "u": u, "udot": a, "force": force, "point": point, "torque": torque, "tau": tau})
    out = {"source": f"OpenSim {osim.__version__}, tools/oracle/opensim_id.py", "model": "gait2354_subject01.osim",
           "body": "calcn_r", "coordinates": [c.getName() for c in coords], "states": states}
    dest = os.path.join(ROOT, "tests", "golden", "opensim_id_states.json")
    with open(dest, "w") as f:
        json.dump(out, f, separators=(",", ":"))
    print(f"{dest}: {len(states)} states")


if __name__ == "__main__":
    main()
