#!/usr/bin/env python3
"""Small OpenSim 4 models that exercise the classes of file OpenSim accepts and a strict
reader might not, written with OpenSim 4.6's own API so that they are exactly what OpenSim
writes:

  - odd_mass.osim: a point-mass pendulum (zero inertia), a toes-like body with two zero
    principal moments, a body whose moments break the triangle inequality, and a
    Hunt-Crossley contact whose parameters OpenSim serialises under scoped element names
    (`<HuntCrossleyForce::ContactParametersSet>`).

The OpenSim 3.x model next to it (leg_v3.osim) is hand-written: OpenSim 4 cannot write 3.x.
Run from the repository root (needs `pip install opensim`):
    python3 tools/oracle/opensim_synthetic_models.py
then tools/oracle/opensim_models.py for their goldens.
"""
import os

import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
OUT = os.path.join(ROOT, "tests", "models", "opensim", "synthetic")


def odd_mass():
    m = osim.Model()
    m.setName("odd_mass")
    m.setGravity(osim.Vec3(0, -9.80665, 0))
    g = m.getGround()
    rod = osim.Body("rod", 1.5, osim.Vec3(0, -0.4, 0), osim.Inertia(0, 0, 0))
    m.addBody(rod)
    hinge = osim.PinJoint("hinge", g, osim.Vec3(0, 1.2, 0), osim.Vec3(0.1, 0, 0.2), rod, osim.Vec3(0), osim.Vec3(0))
    m.addJoint(hinge)
    toes = osim.Body("toes", 0.2, osim.Vec3(0.03, -0.01, 0), osim.Inertia(0, 0, 9.0462e-4))
    m.addBody(toes)
    mtp = osim.PinJoint("mtp", rod, osim.Vec3(0, -0.8, 0), osim.Vec3(0), toes, osim.Vec3(0), osim.Vec3(0))
    m.addJoint(mtp)
    flat = osim.Body("flat", 0.7, osim.Vec3(0.05, 0, 0), osim.Inertia(9.659e-5, 1.9318e-4, 9.6588e-4))
    m.addBody(flat)
    m.addJoint(osim.GimbalJoint("gimbal", toes, osim.Vec3(0.06, 0, 0), osim.Vec3(0), flat, osim.Vec3(0), osim.Vec3(0, 0.3, 0)))
    for c in [hinge.upd_coordinates(0), mtp.upd_coordinates(0)]:
        c.setRangeMin(-2)
        c.setRangeMax(2)
    m.addContactGeometry(osim.ContactHalfSpace(osim.Vec3(0), osim.Vec3(0, 0, -1.5707963267949), g, "floor"))
    m.addContactGeometry(osim.ContactSphere(0.05, osim.Vec3(0), flat, "heel"))
    contact = osim.HuntCrossleyForce()
    contact.setName("contact")
    contact.addGeometry("floor")
    contact.addGeometry("heel")
    contact.setStiffness(1e7)
    contact.setDissipation(0.1)
    m.addForce(contact)
    m.addMarker(osim.Marker("tip", toes, osim.Vec3(0.1, 0, 0)))
    m.addMarker(osim.Marker("top", rod, osim.Vec3(0, 0, 0.02)))
    m.finalizeConnections()
    m.printToXML(os.path.join(OUT, "odd_mass.osim"))


if __name__ == "__main__":
    os.makedirs(OUT, exist_ok=True)
    odd_mass()
    print(f"wrote {OUT}/odd_mass.osim")
