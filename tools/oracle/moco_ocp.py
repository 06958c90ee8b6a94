#!/usr/bin/env python3
"""Goldens for optimal control: OpenSim Moco 4.6 (MocoCasADiSolver, Hermite-Simpson
transcription, IPOPT) on the problems of examples/ocp: the sliding mass at least effort and
at minimum time, Bryson-Denham, the pendulum swing-up and the two-link reach, each at 25,
50 and 100 mesh intervals.

The models are built here with OpenSim's API to match examples/ocp/models/*.toml (masses,
centres of mass, inertias about the centre of mass, pins about z, gravity −9.81 y);
controls are CoordinateActuators of optimal force 1, so a control is the torque (N·m) or
force (N), and MocoControlGoal is ∫u² dt.

Run from the repository root (needs `pip install opensim`):
    python3 tools/oracle/moco_ocp.py
Writes tests/golden/moco_ocp.json.
"""
import json
import math
import os
import time

import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
OUT = os.path.join(ROOT, "tests", "golden", "moco_ocp.json")


def add_actuator(model, coord, name):
    act = osim.CoordinateActuator()
    act.setCoordinate(coord)
    act.setName(name)
    act.setOptimalForce(1.0)
    model.addComponent(act)


def slider_model(mass):
    model = osim.Model()
    model.setName("slider")
    body = osim.Body("block", mass, osim.Vec3(0), osim.Inertia(0.01))
    model.addComponent(body)
    joint = osim.SliderJoint("slider", model.getGround(), body)
    coord = joint.updCoordinate()
    coord.setName("x")
    model.addComponent(joint)
    add_actuator(model, coord, "x_actuator")
    model.finalizeConnections()
    return model


def chain_model(links):
    model = osim.Model()
    model.setName("chain")
    parent = model.getGround()
    for i in range(links):
        body = osim.Body(f"link{i + 1}", 1.0, osim.Vec3(0, -1, 0), osim.Inertia(0.01))
        model.addComponent(body)
        offset = osim.Vec3(0) if i == 0 else osim.Vec3(0, -1, 0)
        joint = osim.PinJoint(f"pin{i + 1}", parent, offset, osim.Vec3(0), body, osim.Vec3(0), osim.Vec3(0))
        coord = joint.updCoordinate()
        coord.setName(f"q{i + 1}")
        model.addComponent(joint)
        add_actuator(model, coord, f"q{i + 1}_actuator")
        parent = body
    model.finalizeConnections()
    return model


def solve(model, states, controls, final_time, goals, intervals):
    study = osim.MocoStudy()
    problem = study.updProblem()
    problem.setModel(model)
    if isinstance(final_time, tuple):
        problem.setTimeBounds(osim.MocoInitialBounds(0.0), osim.MocoFinalBounds(*final_time))
    else:
        problem.setTimeBounds(osim.MocoInitialBounds(0.0), osim.MocoFinalBounds(final_time))
    for path, bounds, initial, final in states:
        problem.setStateInfo(path, bounds, initial, final)
    for path, bounds in controls:
        problem.setControlInfo(path, osim.MocoBounds(*bounds))
    for goal in goals:
        problem.addGoal(goal)
    solver = study.initCasADiSolver()
    solver.set_num_mesh_intervals(intervals)
    solver.set_optim_convergence_tolerance(1e-8)
    solver.set_optim_constraint_tolerance(1e-8)
    started = time.perf_counter()
    sol = study.solve()
    seconds = time.perf_counter() - started
    assert sol.success(), sol.getStatus()
    times = [sol.getTime()[i] for i in range(sol.getNumTimes())]
    out = {"intervals": intervals, "objective": sol.getObjective(), "final_time": times[-1], "seconds": seconds, "time": times, "states": {}, "controls": {}}
    for name in sol.getStateNames():
        col = sol.getStateMat(name)
        out["states"][name] = [col[i] for i in range(sol.getNumTimes())]
    for name in sol.getControlNames():
        col = sol.getControlMat(name)
        out["controls"][name] = [col[i] for i in range(sol.getNumTimes())]
    return out


def effort(weight=1.0):
    g = osim.MocoControlGoal("effort")
    g.setWeight(weight)
    return g


def problems():
    yield "sliding_mass", lambda n: solve(
        slider_model(2.0),
        [("/slider/x/value", [-5, 5], [0], [1]), ("/slider/x/speed", [-50, 50], [0], [0])],
        [("/x_actuator", (-1000, 1000))],
        1.0,
        [effort()],
        n,
    )
    yield "sliding_mass_min_time", lambda n: solve(
        slider_model(2.0),
        [("/slider/x/value", [-5, 5], [0], [1]), ("/slider/x/speed", [-50, 50], [0], [0])],
        [("/x_actuator", (-10, 10))],
        (0.1, 5.0),
        [osim.MocoFinalTimeGoal("time")],
        n,
    )
    yield "bryson_denham", lambda n: solve(
        slider_model(1.0),
        [("/slider/x/value", [-10, 1.0 / 9.0], [0], [0]), ("/slider/x/speed", [-50, 50], [1], [-1])],
        [("/x_actuator", (-1000, 1000))],
        1.0,
        [effort(0.5)],
        n,
    )
    yield "pendulum_swing_up", lambda n: solve(
        chain_model(1),
        [("/pin1/q1/value", [-10, 10], [0], [math.pi]), ("/pin1/q1/speed", [-50, 50], [0], [0])],
        [("/q1_actuator", (-100, 100))],
        2.0,
        [effort()],
        n,
    )
    yield "double_pendulum_reach", lambda n: solve(
        chain_model(2),
        [
            ("/pin1/q1/value", [-10, 10], [0], [math.pi / 2]),
            ("/pin1/q1/speed", [-50, 50], [0], [0]),
            ("/pin2/q2/value", [-10, 10], [0], [math.pi / 2]),
            ("/pin2/q2/speed", [-50, 50], [0], [0]),
        ],
        [("/q1_actuator", (-200, 200)), ("/q2_actuator", (-200, 200))],
        1.5,
        [effort()],
        n,
    )


def main():
    golden = {"opensim": osim.__version__, "solver": "MocoCasADiSolver, Hermite-Simpson, tolerances 1e-8", "problems": {}}
    for name, run in problems():
        golden["problems"][name] = [run(n) for n in (25, 50, 100)]
        print(name, [round(r["objective"], 8) for r in golden["problems"][name]])
    tmp = OUT + ".tmp"
    with open(tmp, "w") as f:
        json.dump(golden, f, indent=1)
    os.replace(tmp, OUT)


if __name__ == "__main__":
    main()
