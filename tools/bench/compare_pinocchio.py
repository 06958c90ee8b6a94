#!/usr/bin/env python3
"""Times Motus and Pinocchio (C++, header-only, -O3 -march=native) on the same model and the
same states in one run and prints the per-call ratios. Pinocchio gets the model as its URDF
parser would build it: one revolute joint per axis (JointModelRX/RY/RZ where the axis is a
positive coordinate axis), massless bodies between the axes of a multi-axis joint.

Needs: pip install pin numpy; apt-get install libeigen3-dev g++.
Run from the repository root:  python3 tools/bench/compare_pinocchio.py [MODEL.toml] [--reps N]
Default model: tests/models/human40.toml (the built-in 40-DOF human).
"""
import argparse
import json
import os
import subprocess
import sys
import sysconfig
import tempfile

import numpy as np
import pinocchio as pin

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "tools", "oracle"))
from pinocchio_dynamics import pin_from_toml, random_state, v_names_of  # noqa: E402


def se3_text(m):
    return " ".join(repr(float(x)) for x in m.rotation.flatten()) + " " + " ".join(repr(float(x)) for x in m.translation)


def model_text(model):
    lines = ["G " + " ".join(repr(float(x)) for x in model.gravity.linear)]
    for jid in range(1, model.njoints):
        j = model.joints[jid]
        sc = j.shortname()
        if "FreeFlyer" in sc:
            t, axis = "F", [0, 0, 0]
        elif "Spherical" in sc:
            t, axis = "S", [0, 0, 0]
        elif sc in ("JointModelRX", "JointModelRY", "JointModelRZ"):
            t, axis = sc[-1], [0, 0, 0]
        elif "Prismatic" in sc:
            t, axis = "P", j.extract().axis
        else:
            t, axis = "R", j.extract().axis
        nums = lambda xs: " ".join(repr(float(x)) for x in xs)
        lines.append(f"J {model.parents[jid]} {t} {nums(axis)} {se3_text(model.jointPlacements[jid])}")
        inertia = model.inertias[jid]
        i = inertia.inertia
        lines.append(f"B {jid} {nums([inertia.mass, *inertia.lever])} "
                     f"{nums([i[0, 0], i[0, 1], i[0, 2], i[1, 1], i[1, 2], i[2, 2]])} {se3_text(pin.SE3.Identity())}")
    return lines


def pinocchio_include():
    prefix = os.path.join(sysconfig.get_paths()["purelib"], "cmeel.prefix", "include")
    if not os.path.isdir(os.path.join(prefix, "pinocchio")):
        raise SystemExit(f"Pinocchio headers not found under {prefix}; pip install pin")
    return prefix


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("model", nargs="?", default=os.path.join(ROOT, "tests", "models", "human40.toml"))
    ap.add_argument("--reps", type=int, default=20000)
    ap.add_argument("--states", type=int, default=16)
    ap.add_argument("--rounds", type=int, default=5, help="alternate runs of each program; medians are reported")
    ap.add_argument("--native", action="store_true",
                    help="build Motus with -C target-cpu=native (default: the baseline x86-64 target; "
                         "Pinocchio is always built with -march=native, its best case)")
    args = ap.parse_args()

    model, joints = pin_from_toml(args.model)
    rng = np.random.default_rng(7)
    vnames = v_names_of(joints)
    text = model_text(model)
    motus_states = []
    for _ in range(args.states):
        q, qnamed, v, a, tau = random_state(model, joints, rng)
        text.append("X " + " ".join(repr(float(x)) for x in np.concatenate([q, v, a, tau])))
        motus_states.append({"q": qnamed, "v": dict(zip(vnames, v.tolist())), "a": dict(zip(vnames, a.tolist())),
                             "tau": dict(zip(vnames, tau.tolist()))})
    with tempfile.TemporaryDirectory() as tmp:
        spec = os.path.join(tmp, "model.txt")
        with open(spec, "w") as fh:
            fh.write("\n".join(text) + "\n")
        states = os.path.join(tmp, "states.json")
        with open(states, "w") as fh:
            json.dump(motus_states, fh)
        exe = os.path.join(tmp, "pinocchio_timing")
        flags = ["-O3", "-march=native", "-DNDEBUG", "-std=c++17", "-DBOOST_MPL_LIMIT_LIST_SIZE=30",
                 "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30", "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
                 "-DBOOST_FUSION_INVOKE_MAX_ARITY=12", "-I/usr/include/eigen3", "-I" + pinocchio_include()]
        print("building the Pinocchio timing program (g++ -O3 -march=native)...", file=sys.stderr)
        subprocess.run(["g++", *flags, os.path.join(ROOT, "tools", "bench", "pinocchio_timing.cpp"), "-o", exe], check=True)
        env = dict(os.environ)
        target_dir = os.path.join(ROOT, "target", "bench-native" if args.native else "bench-portable")
        if args.native:
            env["RUSTFLAGS"] = (env.get("RUSTFLAGS", "") + " -C target-cpu=native").strip()
        print(f"building Motus (cargo --release, RUSTFLAGS={env.get('RUSTFLAGS', '')!r})...", file=sys.stderr)
        subprocess.run(["cargo", "build", "--release", "-q", "-p", "motus-io", "--example", "time_dynamics", "--target-dir", target_dir],
                       cwd=ROOT, check=True, env=env)
        motus_exe = os.path.join(target_dir, "release", "examples", "time_dynamics")
        pin_runs, mot_runs = [], []
        for _ in range(args.rounds):
            pin_runs.append(json.loads(subprocess.run([exe, spec, str(args.reps)], capture_output=True, text=True, check=True).stdout))
            mot_runs.append(json.loads(subprocess.run([motus_exe, args.model, states, str(args.reps)], capture_output=True, text=True, check=True).stdout))
        pin_t = {k: float(np.median([r[k] for r in pin_runs])) for k in pin_runs[0]}
        mot_t = {k: float(np.median([r[k] for r in mot_runs])) for k in mot_runs[0]}
    print(f"model {os.path.relpath(args.model, ROOT)}: nq = {model.nq}, nv = {model.nv}, {args.states} states x {args.reps} repetitions, median of {args.rounds} alternating rounds")
    print(f"Pinocchio {pin.__version__}: g++ -O3 -march=native, header-only; Motus: {'target-cpu=native' if args.native else 'baseline x86-64 (no target-cpu flags)'}")
    print(f"{'algorithm':<20} {'Motus (us)':>11} {'Pinocchio (us)':>15} {'Motus/Pinocchio':>16}")
    for k in ["forward_kinematics", "rnea", "crba", "aba", "rnea_derivatives", "aba_derivatives"]:
        print(f"{k:<20} {mot_t[k] / 1e3:>11.3f} {pin_t[k] / 1e3:>15.3f} {mot_t[k] / pin_t[k]:>16.2f}")
    print(f"Motus Data<f64> heap size: {int(mot_t['data_heap_bytes'])} bytes")


if __name__ == "__main__":
    main()
