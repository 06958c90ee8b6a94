#!/usr/bin/env python3
"""Goldens for `.osim` import: OpenSim 4.6 evaluated at seeded random poses.

For each model in tests/models/opensim and each pose (coordinates uniform within their
ranges, coupled coordinates set from their CoordinateCouplerConstraint):
  - the pose itself, read back from OpenSim (locked coordinates keep their default),
  - body origins and rotations in ground,
  - marker positions in ground,
  - muscle-tendon lengths (`getLength`) and the lengths of the same paths measured with
    fresh tangent points (see `path_length`; they differ only on multi-surface wraps),
  - moment arms about every coordinate that moves the path: OpenSim's own central finite
    difference -(l(q+h) - l(q-h)) / 2h, its MomentArmSolver (`computeMomentArm`), and the
    finite difference of the fresh-point length; entries below 1e-9 m are left out,
  - the mass matrix and the gravity-only inverse dynamics (all forces disabled, u = 0,
    udot = 0), both in the model's coordinate order.

Run from the repository root (needs `pip install opensim`):
    python3 tools/oracle/opensim_models.py
Writes tests/golden/opensim_<model>.json.
"""
import json
import os
import sys

import numpy as np
import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
MODELS = os.path.join(ROOT, "tests", "models", "opensim")
GOLDEN = os.path.join(ROOT, "tests", "golden")
POSES = 50
H = 1e-6

CASES = [
    ("arm26", "arm26.osim", None),
    ("gait2354", "gait2354_simbody.osim", "gait2354_Scale_MarkerSet.xml"),
    ("gait10dof18musc", "gait10dof18musc_subject01.osim", None),
    ("rajagopal2016", "Rajagopal2016.osim", None),
    ("leg_v3", "synthetic/leg_v3.osim", None),
    ("odd_mass", "synthetic/odd_mass.osim", None),
    ("natural_spline", "synthetic/natural_spline.osim", None),
]


def load(path, markers, forces):
    model = osim.Model(path)
    if markers:
        model.updateMarkerSet(osim.MarkerSet(os.path.join(MODELS, markers)))
    if not forces:
        for i in range(model.getForceSet().getSize()):
            model.getForceSet().get(i).set_appliesForce(False)
    state = model.initSystem()
    return model, state


def u_indices(model, state):
    """The mobility index of each coordinate, in coordinate-set order."""
    out = []
    for c in model.getCoordinateSet():
        state.setU(osim.Vector(state.getNU(), 0.0))
        c.setSpeedValue(state, 1.0)
        u = state.getU()
        hits = [i for i in range(state.getNU()) if u.get(i) == 1.0]
        assert len(hits) == 1, c.getName()
        out.append(hits[0])
    state.setU(osim.Vector(state.getNU(), 0.0))
    return out


def couplers(model):
    out = []
    for i in range(model.getConstraintSet().getSize()):
        c = osim.CoordinateCouplerConstraint.safeDownCast(model.getConstraintSet().get(i))
        if c is None:
            continue
        names = c.getIndependentCoordinateNames()
        out.append((c.getDependentCoordinateName(), [names.get(k) for k in range(names.getSize())],
                    c.getFunction(), c.getPropertyByName("scale_factor").toString()))
    return out


def random_pose(rng, coords, coupled):
    q = {}
    for c in coords:
        lo, hi = c.getRangeMin(), c.getRangeMax()
        lo, hi = max(lo, -np.pi), min(hi, np.pi)
        q[c.getName()] = float(rng.uniform(lo, hi))
    for dep, ind, fun, scale in coupled:
        x = osim.Vector(len(ind), 0.0)
        for k, name in enumerate(ind):
            x.set(k, q[name])
        q[dep] = float(scale) * fun.calcValue(x)
    return q


def set_pose(model, state, q):
    """Sets every coordinate; OpenSim keeps locked coordinates at their value, so callers
    read the pose back."""
    for c in model.getCoordinateSet():
        c.setValue(state, q[c.getName()], False)
    model.realizePosition(state)


def mass_matrix(model, state, uidx):
    """The mass matrix at `state`, rows and columns taken at the mobilities `uidx`."""
    mm = osim.Matrix()
    model.getMatterSubsystem().calcM(state, mm)
    return [[mm.get(i, j) for j in uidx] for i in uidx]


def body_poses(model, state):
    """Each body's origin and rotation matrix in ground."""
    bodies = {}
    for b in model.getBodySet():
        t = b.getTransformInGround(state)
        r = t.R()
        bodies[b.getName()] = {
            "position": [t.p().get(k) for k in range(3)],
            "rotation": [[r.get(i, j) for j in range(3)] for i in range(3)],
        }
    return bodies


def marker_positions(model, state):
    """Each marker's position in ground."""
    out = {}
    for m in model.getMarkerSet():
        p = m.getLocationInGround(state)
        out[m.getName()] = [p.get(k) for k in range(3)]
    return out


def path_length(muscle, state):
    """The length of the muscle's current path recomputed from fresh tangent points.

    OpenSim 4.6 sums the straight segments of a wrapped path with Point::getLocationInGround,
    which caches a point's ground location once per realization; PathWrapPoint::setLocation
    does not invalidate that cache, so on paths with several wrap surfaces (iterated up to
    8 times) the straight segments use tangent points from an earlier iteration while the
    surface lengths are current. This function returns the length of the path OpenSim
    actually computed: the same tangent points, measured consistently."""
    path = muscle.getGeometryPath().getCurrentPath(state)
    total = 0.0
    prev = None
    for i in range(path.getSize()):
        pt = path.get(i)
        wp = osim.PathWrapPoint.safeDownCast(pt)
        loc = pt.getLocation(state)
        g = pt.getParentFrame().getTransformInGround(state).shiftFrameStationToBase(loc)
        g = np.array([g.get(k) for k in range(3)])
        if prev is not None:
            pwp, pg = prev
            if wp is not None and pwp is not None and wp.getWrapObject().getName() == pwp.getWrapObject().getName():
                total += wp.getWrapLength(state)
            else:
                total += float(np.linalg.norm(g - pg))
        prev = (wp, g)
    return total


def main():
    osim.Logger.removeFileSink()
    os.makedirs(GOLDEN, exist_ok=True)
    only = sys.argv[1:]
    for name, file, markers in CASES:
        if only and name not in only:
            continue
        path = os.path.join(MODELS, file)
        model, state = load(path, markers, True)
        gmodel, gstate = load(path, markers, False)
        coords = list(model.getCoordinateSet())
        names = [c.getName() for c in coords]
        uidx = u_indices(gmodel, gstate)
        coupled = couplers(model)
        muscles = [model.getMuscles().get(i) for i in range(model.getMuscles().getSize())]
        rng = np.random.default_rng(20261213)
        poses = []
        for _ in range(POSES):
            q = random_pose(rng, coords, coupled)
            set_pose(model, state, q)
            q = {c.getName(): c.getValue(state) for c in coords}
            bodies = body_poses(model, state)
            marker_pos = marker_positions(model, state)
            lengths = {m.getName(): m.getLength(state) for m in muscles}
            consistent = {m.getName(): path_length(m, state) for m in muscles}
            moment_arms = {}
            for k, c in enumerate(coords):
                if c.getLocked(state):
                    continue
                up, down = dict(q), dict(q)
                up[c.getName()] += H
                down[c.getName()] -= H
                set_pose(model, state, up)
                lu = {m.getName(): (m.getLength(state), path_length(m, state)) for m in muscles}
                set_pose(model, state, down)
                ld = {m.getName(): (m.getLength(state), path_length(m, state)) for m in muscles}
                set_pose(model, state, q)
                for m in muscles:
                    n = m.getName()
                    fd = -(lu[n][0] - ld[n][0]) / (2 * H)
                    fd_path = -(lu[n][1] - ld[n][1]) / (2 * H)
                    if abs(fd) < 1e-9 and abs(fd_path) < 1e-9:
                        continue
                    solver = m.computeMomentArm(state, c)
                    moment_arms.setdefault(n, {})[c.getName()] = [fd, solver, fd_path]
            set_pose(gmodel, gstate, q)
            mass = mass_matrix(gmodel, gstate, uidx)
            gstate.setU(osim.Vector(gstate.getNU(), 0.0))
            gmodel.realizeAcceleration(gstate)
            tau = osim.InverseDynamicsSolver(gmodel).solve(gstate, osim.Vector(gstate.getNU(), 0.0))
            gravity = [tau.get(uidx[i]) for i in range(len(coords))]
            poses.append({"q": q, "bodies": bodies, "markers": marker_pos, "muscle_lengths": lengths, "path_lengths": consistent,
                          "moment_arms": moment_arms, "mass_matrix": mass, "gravity": gravity})
        out = {"source": f"OpenSim {osim.__version__}, tools/oracle/opensim_models.py",
               "model": file, "marker_set": markers, "coordinates": names, "fd_step": H, "poses": poses}
        dest = os.path.join(GOLDEN, f"opensim_{name}.json")
        with open(dest, "w") as f:
            json.dump(out, f, indent=None, separators=(",", ":"))
        print(f"{dest}: {len(poses)} poses, {len(names)} coordinates, {len(muscles)} muscles")


if __name__ == "__main__":
    main()
