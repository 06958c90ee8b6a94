#!/usr/bin/env python3
"""Races MuJoCo (its C API, as its users call it) against Motus's generic algorithms and the
code `motus codegen` generates, on the built-in 40-DOF human, on the same states, rounds
alternating, and prints the ratios.

MuJoCo gets the model in its natural form: each multi-axis joint becomes one body with several
hinges, and the massless ulna link is folded into the forearm (16 bodies; Motus has 18). Before
timing, the script checks on the states that MuJoCo's mass matrix and bias forces equal
Motus's (through the free joint's velocity map: MuJoCo's linear velocity is in the world
frame and comes first, Motus's is [angular; linear] in the body frame).

Needs: pip install mujoco numpy; gcc; a Rust toolchain. Run from the repository root:
    python3 tools/bench/compare_mujoco.py [--reps N] [--rounds K]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import tomllib

import mujoco
import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
MODEL = os.path.join(ROOT, "tests", "models", "human40.toml")
RACE = os.path.join(ROOT, "tools", "bench", "codegen_race")


def mjcf(spec):
    """MJCF text of a Motus TOML tree: a multi-axis joint (identity rotations) becomes several
    hinges; massless bodies whose single child sits at their origin are folded into that child,
    their hinges first."""
    bodies = {b["name"]: b for b in spec["bodies"]}
    children = {}
    for b in spec["bodies"]:
        children.setdefault(b["parent"], []).append(b["name"])
    f = lambda v: " ".join(repr(float(x)) for x in v)

    def folded(name):
        """The joints leading to the first massive body from `name`, and that body."""
        joints = []
        while True:
            b = bodies[name]
            j = b["joint"]
            if j.get("rotation") or j.get("rotation_matrix"):
                raise SystemExit(f"{name}: rotated joint frames are not folded here")
            joints.append(j)
            kids = children.get(name, [])
            if not b.get("massless") or len(kids) != 1 or any(bodies[kids[0]]["joint"].get("translation", [0, 0, 0])):
                return joints, b
            name = kids[0]

    def emit(name, depth):
        joints, body = folded(name)
        pad = "  " * depth
        out = [f'{pad}<body name="{body["name"]}" pos="{f(joints[0].get("translation", [0, 0, 0]))}">']
        for j in joints:
            if j["type"] == "free":
                out.append(f'{pad}  <freejoint name="{j["name"]}"/>')
            elif j["type"] == "revolute":
                out.append(f'{pad}  <joint name="{j["name"]}" type="hinge" axis="{f(j["axis"])}"/>')
            elif j["type"] == "custom" and not j.get("translations") and all(
                    r["function"] == {"type": "linear", "slope": 1.0, "intercept": 0.0} for r in j["rotations"]):
                for r in j["rotations"]:
                    out.append(f'{pad}  <joint name="{r["coordinate"]}" type="hinge" axis="{f(r["axis"])}"/>')
            else:
                raise SystemExit(f"{j['name']}: joint type {j['type']} not mapped")
        ixx, iyy, izz, ixy, ixz, iyz = body["inertia"]
        out.append(f'{pad}  <inertial pos="{f(body["com"])}" mass="{body["mass"]!r}" fullinertia="{f([ixx, iyy, izz, ixy, ixz, iyz])}"/>')
        for c in children.get(body["name"], []):
            out += emit(c, depth + 1)
        out.append(f"{pad}</body>")
        return out

    lines = [f'<mujoco model="{spec["name"]}">', '  <compiler angle="radian" inertiafromgeom="false"/>',
             f'  <option gravity="{f(spec.get("gravity", [0, 0, -9.81]))}"/>', "  <worldbody>"]
    for root in children["ground"]:
        lines += emit(root, 2)
    lines += ["  </worldbody>", "</mujoco>"]
    return "\n".join(lines) + "\n"


def quat_matrix(w, x, y, z):
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def to_mujoco(q, v, nv):
    """MuJoCo qpos, and the matrix T with qvel = T v (Motus v = [ω_body; v_body; hinges])."""
    r = quat_matrix(*q[:4])
    qpos = np.concatenate([q[4:7], q[:4], q[7:]])
    t = np.eye(nv)
    t[:6, :6] = 0
    t[0:3, 3:6] = r
    t[3:6, 0:3] = np.eye(3)
    return qpos, t


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--reps", type=int, default=20000)
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    with open(MODEL, "rb") as fh:
        spec = tomllib.load(fh)
    rng = np.random.default_rng(5)
    with tempfile.TemporaryDirectory() as tmp:
        xml = os.path.join(tmp, "human40.xml")
        with open(xml, "w") as fh:
            fh.write(mjcf(spec))
        m = mujoco.MjModel.from_xml_path(xml)
        d = mujoco.MjData(m)
        nv = m.nv
        print(f"MuJoCo {mujoco.__version__}: {m.nbody - 1} bodies, nq = {m.nq}, nv = {nv}", file=sys.stderr)
        states = []
        for _ in range(16):
            q = rng.uniform(-1, 1, 41)
            q[:4] /= np.linalg.norm(q[:4])
            v, a, tau = rng.uniform(-2, 2, nv), rng.uniform(-2, 2, nv), rng.uniform(-2, 2, nv)
            states.append((q, v, a, tau))
        # Equality of M and C v + g, through the velocity map.
        probe = os.path.join(tmp, "probe.json")
        with open(probe, "w") as fh:
            json.dump({"quantities": ["mass_matrix", "nonlinear_effects"], "states": [{"q": list(q), "v": list(v)} for q, v, _, _ in states]}, fh)
        motus = os.path.join(ROOT, "target", "release", "motus")
        subprocess.run(["cargo", "build", "--release", "-q", "-p", "motus-cli"], cwd=ROOT, check=True)
        ours = json.loads(subprocess.run([motus, "eval", "builtin:human40", "--input", probe], check=True, capture_output=True, text=True).stdout)
        names = ours["coordinates"]
        worst = 0.0
        mj_lines = []
        for (q, v, a, tau), res in zip(states, ours["results"]):
            qpos, t = to_mujoco(q, v, nv)
            qvel = t @ v
            w, vo = v[:3], v[3:6]
            tdot_v = np.zeros(nv)
            tdot_v[:3] = quat_matrix(*q[:4]) @ np.cross(w, vo)
            d.qpos[:], d.qvel[:] = qpos, qvel
            mujoco.mj_forward(m, d)
            full = np.zeros((nv, nv))
            mujoco.mj_fullM(m, d, full)
            mm = np.array(res["mass_matrix"])
            nle = np.array([res["nonlinear_effects"][n] for n in names])
            worst = max(worst, np.abs(t.T @ full @ t - mm).max() / np.abs(mm).max(),
                        np.abs(t.T @ (d.qfrc_bias + full @ tdot_v) - nle).max() / np.abs(nle).max())
            qacc = t @ a + tdot_v
            mj_lines.append(" ".join(repr(float(x)) for x in np.concatenate([qpos, qvel, qacc, np.linalg.solve(t.T, tau)])))
        print(f"MuJoCo against Motus on the 16 states: M and C v + g agree to {worst:.1e} (relative)")
        if worst > 1e-9:
            raise SystemExit("the MJCF model is not the Motus model")
        states_txt = os.path.join(tmp, "states.txt")
        with open(states_txt, "w") as fh:
            fh.write("\n".join(mj_lines) + "\n")
        include = os.path.join(os.path.dirname(mujoco.__file__), "include")
        lib = os.path.dirname(mujoco.__file__)
        exe = os.path.join(tmp, "mujoco_timing")
        subprocess.run(["gcc", "-O2", "-o", exe, os.path.join(ROOT, "tools", "bench", "mujoco_timing.c"), f"-I{include}", f"-L{lib}",
                        f"-l:libmujoco.so.{mujoco.__version__}", f"-Wl,-rpath,{lib}"], check=True)
        subprocess.run([motus, "codegen", "builtin:human40", "--lang", "rust", "--out", os.path.join(RACE, "generated"),
                        "--functions", "fk,rnea,crba,aba,rnea_derivatives"], check=True, capture_output=True)
        subprocess.run(["cargo", "build", "--release", "-q"], cwd=RACE, check=True)
        race = os.path.join(RACE, "target", "release", "codegen-race")
        theirs, mine = [], []
        for _ in range(args.rounds):
            theirs.append(json.loads(subprocess.run([exe, xml, states_txt, str(args.reps)], check=True, capture_output=True, text=True).stdout))
            mine.append(json.loads(subprocess.run([race, str(args.reps), "1"], check=True, capture_output=True, text=True).stdout))
    med = lambda xs: float(np.median(xs))
    labels = {"fk": "FK (poses; MuJoCo mj_kinematics)", "rnea": "inverse dynamics (MuJoCo mj_rne after its position and velocity stages)",
              "crba": "mass matrix (MuJoCo mj_crb after its position stage)", "aba": "forward dynamics (Motus ABA; MuJoCo mj_forward)"}
    print(f"built-in human40, 16 states x {args.reps} repetitions, median (range) of {args.rounds} alternating rounds")
    print("| call | Motus generic | Motus generated | MuJoCo | generic / MuJoCo | generated / MuJoCo |")
    print("|---|---|---|---|---|---|")
    for k, label in labels.items():
        mj = [r[k] for r in theirs]
        gen = [r[k]["generic_ns"] for r in mine]
        cg = [r[k]["generated_ns"] for r in mine]
        span = lambda xs: f"{med(xs) / 1e3:.2f} µs ({min(xs) / 1e3:.2f}–{max(xs) / 1e3:.2f})"
        print(f"| {label} | {span(gen)} | {span(cg)} | {span(mj)} | {med(gen) / med(mj):.2f} | {med(cg) / med(mj):.2f} |")


if __name__ == "__main__":
    main()
