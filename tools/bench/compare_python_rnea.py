#!/usr/bin/env python3
"""Python call cost of inverse dynamics on the 40-DOF human: motus.rnea against Pinocchio's
own Python bindings (pin.rnea), the same states for both, alternating rounds in one run.
Needs the motus package (pip install ./crates/motus-py) and `pip install pin numpy`.

    python3 tools/bench/compare_python_rnea.py
"""
import os
import statistics
import sys
import time

import numpy as np
import pinocchio as pin

import motus

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools", "oracle"))
from pinocchio_dynamics import pin_from_toml, random_state, v_names_of  # noqa: E402

path = os.path.join(ROOT, "tests", "models", "human40.toml")
pmodel, joints = pin_from_toml(path)
pdata = pmodel.createData()
mmodel = motus.load_model(path)
mdata = mmodel.create_data()
rng = np.random.default_rng(40)
pin_names = v_names_of(joints)
states = []
for _ in range(16):
    q, qnamed, v, a, _ = random_state(pmodel, joints, rng)
    qm = np.array([qnamed[n] for n in mmodel.q_names])
    by_name = dict(zip(pin_names, range(len(pin_names))))
    vm = np.array([v[by_name[n]] for n in mmodel.v_names])
    am = np.array([a[by_name[n]] for n in mmodel.v_names])
    states.append(((q, v, a), (qm, vm, am)))
reps = 2000


def time_pin():
    t = time.perf_counter()
    for _ in range(reps):
        for (q, v, a), _ in states:
            pin.rnea(pmodel, pdata, q, v, a)
    return (time.perf_counter() - t) / (reps * len(states)) * 1e6


def time_motus():
    t = time.perf_counter()
    for _ in range(reps):
        for _, (q, v, a) in states:
            motus.rnea(mmodel, mdata, q, v, a)
    return (time.perf_counter() - t) / (reps * len(states)) * 1e6


rounds = [(time_pin(), time_motus()) for _ in range(5)]
p = statistics.median(r[0] for r in rounds)
m = statistics.median(r[1] for r in rounds)
print(f"rnea from Python on human40 (nv = {mmodel.nv}), medians of 5 rounds of {reps * len(states)} calls:")
print(f"  Pinocchio {pin.__version__} pin.rnea: {p:.2f} us per call")
print(f"  motus.rnea:                {m:.2f} us per call")
print(f"  ratio motus / Pinocchio:   {m / p:.2f}")
