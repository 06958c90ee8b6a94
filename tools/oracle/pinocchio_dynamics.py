#!/usr/bin/env python3
"""Pinocchio goldens for motus-core: RNEA, CRBA, ABA, forward kinematics and body Jacobians.

Models:
  tests/models/arm7.urdf     7-DOF arm, loaded by Pinocchio's own URDF parser
  tests/models/tree30.toml   random 30-body tree (revolute, prismatic, spherical, weld),
                             generated here with a fixed seed and written in the Motus format
  tests/models/human40.toml  the built-in 40-DOF human (`motus model convert builtin:human40`)

The TOML models are rebuilt in Pinocchio through its Python API from the file contents, so
Motus's and Pinocchio's kinematic trees come from the same numbers but independent code.

Output: tests/golden/pinocchio_<model>.json, with every quantity in Motus conventions:
spatial vectors [angular; linear], quaternions keyed by name (J_qw, J_qx, ...), free-joint
velocity [ω; v] in the child frame, columns and rows keyed by the listed velocity names.

Run from the repository root:  python3 tools/oracle/pinocchio_dynamics.py
"""
import json
import math
import os
import sys
import tomllib

import numpy as np
import pinocchio as pin

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
MODELS = os.path.join(ROOT, "tests", "models")
GOLDEN = os.path.join(ROOT, "tests", "golden")
N_STATES = 12


def rot_xyz_body(a):
    cx, sx, cy, sy, cz, sz = math.cos(a[0]), math.sin(a[0]), math.cos(a[1]), math.sin(a[1]), math.cos(a[2]), math.sin(a[2])
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rx @ ry @ rz


def write_tree30(path, seed=30):
    """A random 30-body tree in the Motus TOML format."""
    rng = np.random.default_rng(seed)
    kinds = ["revolute"] * 14 + ["prismatic"] * 6 + ["spherical"] * 6 + ["weld"] * 4
    rng.shuffle(kinds)
    kinds[0] = "spherical"
    lines = ['name = "tree30"', "gravity = [0.3, -0.2, -9.81]", ""]
    for k in range(30):
        parent = "ground" if k == 0 else f"body{int(rng.integers(0, k))}"
        mass = float(rng.uniform(0.5, 3.0))
        moments = np.sort(rng.uniform(0.01, 0.05, 3))
        moments[2] = min(moments[2], 0.95 * (moments[0] + moments[1]))
        r = rot_xyz_body(rng.uniform(-math.pi, math.pi, 3))
        inertia = r @ np.diag(moments) @ r.T
        com = rng.uniform(-0.2, 0.2, 3)
        kind = kinds[k]
        f = lambda v: "[" + ", ".join(repr(float(x)) for x in v) + "]"
        lines += ["[[bodies]]", f'name = "body{k}"', f'parent = "{parent}"', f"mass = {mass!r}", f"com = {f(com)}",
                  f"inertia = {f([inertia[0,0], inertia[1,1], inertia[2,2], inertia[0,1], inertia[0,2], inertia[1,2]])}", "",
                  "[bodies.joint]", f'name = "joint{k}"', f'type = "{kind}"']
        if kind in ("revolute", "prismatic"):
            axis = rng.normal(size=3)
            lines.append(f"axis = {f(axis / np.linalg.norm(axis))}")
        lines += [f"translation = {f(rng.uniform(-0.4, 0.4, 3))}", f"rotation = {f(rng.uniform(-math.pi, math.pi, 3))}", ""]
        if kind in ("revolute", "prismatic"):
            lines += ["[[bodies.joint.coordinates]]", f'name = "q{k}"', ""]
    with open(path, "w") as fh:
        fh.write("# Random 30-body tree written by tools/oracle/pinocchio_dynamics.py (seed 30).\n")
        fh.write("\n".join(lines))


def revolute_model(axis):
    """Pinocchio's revolute joint about `axis`: JointModelRX/RY/RZ when it is a positive
    coordinate axis (as its URDF parser chooses), else JointModelRevoluteUnaligned."""
    a = np.array(axis, dtype=float) / np.linalg.norm(axis)
    for k, jm in enumerate((pin.JointModelRX, pin.JointModelRY, pin.JointModelRZ)):
        if a[k] == 1.0:
            return jm()
    return pin.JointModelRevoluteUnaligned(a)


def pin_from_toml(path):
    """Pinocchio model from a Motus TOML file. Returns (model, joints) where joints lists
    (pinocchio joint id, kind, motus joint name, coordinate names)."""
    with open(path, "rb") as fh:
        spec = tomllib.load(fh)
    model = pin.Model()
    model.name = spec["name"]
    model.gravity = pin.Motion(np.array(spec.get("gravity", [0, 0, -9.81])), np.zeros(3))
    attach = {"ground": (0, pin.SE3.Identity())}
    joints = []
    children = {}
    for b in spec["bodies"]:
        children.setdefault(b["parent"], []).append(b)
    # Pinocchio's CRBA needs each subtree's joints contiguous: add them depth first.
    order = []
    stack = list(reversed(children.get("ground", [])))
    while stack:
        b = stack.pop()
        order.append(b)
        stack.extend(reversed(children.get(b["name"], [])))
    if len(order) != len(spec["bodies"]):
        raise SystemExit(f"{path}: some bodies do not lead to ground")
    for b in order:
        j = b["joint"]
        pj, pose_in_pj = attach[b["parent"]]
        if "rotation_matrix" in j:
            r = np.array(j["rotation_matrix"])
        else:
            r = rot_xyz_body(j.get("rotation", [0, 0, 0]))
        placement = pose_in_pj * pin.SE3(r, np.array(j.get("translation", [0, 0, 0]), dtype=float))
        ixx, iyy, izz, ixy, ixz, iyz = b.get("inertia", [0] * 6)
        inertia = pin.Inertia(float(b.get("mass", 0.0)), np.array(b.get("com", [0, 0, 0]), dtype=float),
                              np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]], dtype=float))
        kind = j["type"]
        coords = [c["name"] for c in j.get("coordinates", [])]
        if kind == "weld":
            model.appendBodyToJoint(pj, inertia, placement)
            model.addFrame(pin.Frame(b["name"], pj, placement, pin.FrameType.BODY))
            attach[b["name"]] = (pj, placement)
            continue
        if kind == "custom":
            # A multi-axis joint (identity rotations): Pinocchio's URDF form, one revolute joint
            # per axis with massless bodies between.
            rotations = j["rotations"]
            if j.get("translations") or any(r["function"] != {"type": "linear", "slope": 1.0, "intercept": 0.0} for r in rotations):
                raise SystemExit(f"{path}: custom joint {j['name']} is not a sequence of identity rotations")
            parent, at = pj, placement
            for r in rotations[:-1]:
                parent = model.addJoint(parent, revolute_model(r["axis"]), at, r["coordinate"])
                joints.append((parent, "revolute", r["coordinate"], [r["coordinate"]]))
                at = pin.SE3.Identity()
            jm, placement, pj = revolute_model(rotations[-1]["axis"]), at, parent
            coords = [rotations[-1]["coordinate"]]
        elif kind == "revolute":
            jm = revolute_model(j["axis"])
        elif kind == "prismatic":
            jm = pin.JointModelPrismaticUnaligned(np.array(j["axis"], dtype=float) / np.linalg.norm(j["axis"]))
        elif kind == "spherical":
            jm = pin.JointModelSpherical()
        elif kind == "free":
            jm = pin.JointModelFreeFlyer()
        else:
            raise SystemExit(f"{path}: joint type {kind} has no Pinocchio equivalent here")
        jname = coords[0] if kind == "custom" else j["name"]
        jid = model.addJoint(pj, jm, placement, jname)
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        model.addFrame(pin.Frame(b["name"], jid, pin.SE3.Identity(), pin.FrameType.BODY))
        attach[b["name"]] = (jid, pin.SE3.Identity())
        joints.append((jid, "revolute" if kind == "custom" else kind, jname, coords))
    return model, joints


def pin_from_urdf(path):
    model = pin.buildModelFromUrdf(path)
    joints = []
    for jid in range(1, model.njoints):
        sc = model.joints[jid].shortname()
        name = model.names[jid]
        if "RUB" in sc:
            kind = "continuous"
        elif "Revolute" in sc or sc.startswith("JointModelR"):
            kind = "revolute"
        elif "Prismatic" in sc or sc.startswith("JointModelP"):
            kind = "prismatic"
        else:
            raise SystemExit(f"unexpected joint {sc}")
        joints.append((jid, kind, name, [name]))
    return model, joints


def v_names_of(joints):
    names = []
    for _, kind, jname, coords in joints:
        if kind == "spherical":
            names += [f"{jname}_wx", f"{jname}_wy", f"{jname}_wz"]
        elif kind == "free":
            names += [f"{jname}_{s}" for s in ("vx", "vy", "vz", "wx", "wy", "wz")]
        else:
            names += coords
    return names


def random_state(model, joints, rng):
    q = np.zeros(model.nq)
    qnamed = {}
    for jid, kind, jname, coords in joints:
        iq = model.joints[jid].idx_q
        if kind in ("spherical", "free"):
            quat = rng.normal(size=4)
            quat /= np.linalg.norm(quat)
            w, x, y, z = quat
            off = 0
            if kind == "free":
                t = rng.uniform(-1, 1, 3)
                q[iq:iq + 3] = t
                for s, val in zip(("tx", "ty", "tz"), t):
                    qnamed[f"{jname}_{s}"] = float(val)
                off = 3
            q[iq + off:iq + off + 4] = [x, y, z, w]
            for s, val in zip(("qw", "qx", "qy", "qz"), (w, x, y, z)):
                qnamed[f"{jname}_{s}"] = float(val)
        elif kind == "continuous":
            th = rng.uniform(-math.pi, math.pi)
            q[iq:iq + 2] = [math.cos(th), math.sin(th)]
            qnamed[coords[0]] = th
        else:
            lo, hi = (-0.5, 0.5) if kind == "prismatic" else (-math.pi, math.pi)
            th = rng.uniform(lo, hi)
            q[iq] = th
            qnamed[coords[0]] = th
    v = rng.uniform(-2, 2, model.nv)
    a = rng.uniform(-3, 3, model.nv)
    tau = rng.uniform(-10, 10, model.nv)
    return q, qnamed, v, a, tau


def motion_rows(six):
    """Pinocchio [linear; angular] rows to Motus [angular; linear]."""
    return np.vstack([six[3:6], six[0:3]])


def golden_for(name, model, joints, seed):
    rng = np.random.default_rng(seed)
    data = model.createData()
    vnames = v_names_of(joints)
    states = []
    for _ in range(N_STATES):
        q, qnamed, v, a, tau = random_state(model, joints, rng)
        tau_id = pin.rnea(model, data, q, v, a).copy()
        m = pin.crba(model, data, q).copy()
        m = np.triu(m) + np.triu(m, 1).T
        ddq = pin.aba(model, data, q, v, tau).copy()
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        bodies = {}
        for fid, frame in enumerate(model.frames):
            if frame.type != pin.FrameType.BODY or frame.name == "universe":
                continue
            x = data.oMf[fid]
            jac = motion_rows(pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL))
            bodies[frame.name] = {"position": x.translation.tolist(), "rotation": x.rotation.tolist(), "jacobian_local": jac.tolist()}
        states.append({
            "q": qnamed,
            "v": dict(zip(vnames, v.tolist())),
            "a": dict(zip(vnames, a.tolist())),
            "tau": dict(zip(vnames, tau.tolist())),
            "rnea": tau_id.tolist(),
            "crba": m.tolist(),
            "aba": ddq.tolist(),
            "bodies": bodies,
        })
    out = {"generator": "tools/oracle/pinocchio_dynamics.py", "pinocchio": pin.__version__, "model": name, "v_names": vnames, "states": states}
    path = os.path.join(GOLDEN, f"pinocchio_{os.path.splitext(os.path.basename(name))[0]}.json")
    with open(path, "w") as fh:
        json.dump(out, fh, indent=None, separators=(",", ":"))
        fh.write("\n")
    print(f"wrote {os.path.relpath(path, ROOT)}: {N_STATES} states, nv = {model.nv}")


def main():
    os.makedirs(GOLDEN, exist_ok=True)
    write_tree30(os.path.join(MODELS, "tree30.toml"))
    m, j = pin_from_urdf(os.path.join(MODELS, "arm7.urdf"))
    golden_for("tests/models/arm7.urdf", m, j, 1)
    for k, name in enumerate(["tree30.toml", "human40.toml"]):
        m, j = pin_from_toml(os.path.join(MODELS, name))
        golden_for(f"tests/models/{name}", m, j, 2 + k)


if __name__ == "__main__":
    sys.exit(main())
