#!/usr/bin/env python3
"""Goldens for cylinder wrapping: OpenSim 4.6 path lengths of a two-point path over a
ground-fixed WrapCylinder (radius 1 m, length 10 m), for hand-picked and seeded random end
points, every quadrant setting, with one wrap (OpenSim skips its tangency refinement) and with
a second, far-away wrap surface (refinement on).

Run from the repository root (needs `pip install opensim numpy`):
    python3 tools/oracle/opensim_wrap.py
Also WrapSphere (radius 1 m) and WrapEllipsoid (semi-axes 35, 20, 25 mm, the size of Arm26's)
and WrapTorus (tube 0.3 m, ring 1 m, paths through the hole) on seeded random end points,
every quadrant and, for the ellipsoid, every method.
Writes tests/golden/opensim_wrap.json.
"""
import json
import os

import numpy as np
import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
QUADRANTS = ["all", "+x", "-x", "+y", "-y"]
ELLIPSOID = (0.035, 0.02, 0.025)
TORUS = (0.3, 1.0)


def length(p1, p2, quadrant, refine, shape="cylinder", method=None):
    m = osim.Model()
    g = m.getGround()
    if shape == "cylinder":
        c = osim.WrapCylinder()
        c.set_length(10.0)
        c.set_radius(1.0)
    elif shape == "sphere":
        c = osim.WrapSphere()
        c.set_radius(1.0)
    elif shape == "ellipsoid":
        c = osim.WrapEllipsoid()
        c.set_dimensions(osim.Vec3(*ELLIPSOID))
    else:
        c = osim.WrapTorus()
        c.set_inner_radius(TORUS[0])
        c.set_outer_radius(TORUS[1])
    c.setName("cyl")
    c.set_quadrant(quadrant)
    g.addWrapObject(c)
    spring = osim.PathSpring("spring", 1.0, 1.0, 0.0)
    path = spring.updGeometryPath()
    path.appendNewPathPoint("p1", g, osim.Vec3(*p1))
    path.appendNewPathPoint("p2", g, osim.Vec3(*p2))
    path.addPathWrap(c)
    if method:
        path.updWrapSet().get(0).setMethod({"hybrid": osim.PathWrap.hybrid, "axial": osim.PathWrap.axial,
                                             "midpoint": osim.PathWrap.midpoint}[method])
    if refine:
        far = osim.WrapCylinder()
        far.setName("far")
        far.set_radius(0.1)
        far.set_length(0.1)
        far.set_translation(osim.Vec3(50, 50, 50))
        g.addWrapObject(far)
        path.addPathWrap(far)
    m.addForce(spring)
    state = m.initSystem()
    m.realizePosition(state)
    return spring.getLength(state)


def main():
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("error")
    rng = np.random.default_rng(11)
    ends = [([-2.0, 0.5, 0.0], [2.0, 0.3, dz]) for dz in (0.0, 0.3, 1.0, 2.5, -1.5)]
    for _ in range(20):
        a, b = rng.uniform(0, 2 * np.pi, 2)
        ra, rb = rng.uniform(1.2, 3.0, 2)
        ends.append(([ra * np.cos(a), ra * np.sin(a), rng.uniform(-2, 2)], [rb * np.cos(b), rb * np.sin(b), rng.uniform(-2, 2)]))
    cases = []
    for p1, p2 in ends:
        for q in QUADRANTS:
            for refine in (False, True):
                cases.append({"p1": p1, "p2": p2, "quadrant": q, "refine": refine, "length": length(p1, p2, q, refine)})
    spheres = []
    for _ in range(40):
        d1, d2 = rng.normal(size=3), rng.normal(size=3)
        p1 = list(d1 / np.linalg.norm(d1) * rng.uniform(1.2, 3.0))
        p2 = list(d2 / np.linalg.norm(d2) * rng.uniform(1.2, 3.0))
        for q in QUADRANTS:
            spheres.append({"p1": p1, "p2": p2, "quadrant": q, "length": length(p1, p2, q, False, "sphere")})
    ellipsoids = []
    for _ in range(60):
        d1, d2 = rng.normal(size=3), rng.normal(size=3)
        p1 = list(d1 / np.linalg.norm(d1) * rng.uniform(0.04, 0.09))
        p2 = list(d2 / np.linalg.norm(d2) * rng.uniform(0.04, 0.09))
        for q in QUADRANTS:
            for method in ["hybrid", "axial", "midpoint"]:
                ellipsoids.append({"p1": p1, "p2": p2, "quadrant": q, "method": method,
                                   "length": length(p1, p2, q, False, "ellipsoid", method)})
    tori = []
    for _ in range(40):
        # through the hole: from above to below the ring, near the centre circle
        a, b = rng.uniform(0, 2 * np.pi, 2)
        r1, r2 = rng.uniform(0.2, 1.6, 2)
        p1 = [r1 * np.cos(a), r1 * np.sin(a), float(rng.uniform(0.5, 2.0))]
        p2 = [r2 * np.cos(b), r2 * np.sin(b), float(rng.uniform(-2.0, -0.5))]
        for q in QUADRANTS:
            tori.append({"p1": p1, "p2": p2, "quadrant": q, "length": length(p1, p2, q, False, "torus")})
    out = {"source": f"OpenSim {osim.__version__}, tools/oracle/opensim_wrap.py", "radius": 1.0, "cylinder_length": 10.0,
           "cases": cases, "sphere_cases": spheres, "ellipsoid_radii": list(ELLIPSOID), "ellipsoid_cases": ellipsoids,
           "torus_radii": list(TORUS), "torus_cases": tori}
    dest = os.path.join(ROOT, "tests", "golden", "opensim_wrap.json")
    with open(dest, "w") as f:
        json.dump(out, f, indent=1)
    print(f"{dest}: {len(cases)} cylinder cases, {len(spheres)} sphere cases")


if __name__ == "__main__":
    main()
