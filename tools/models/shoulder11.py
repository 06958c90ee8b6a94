"""Derives the geometry of Motus's built-in 11-DOF shoulder-arm (`shoulder11`) from OpenSim's
Arm26 model (Holzbaur et al. 2005 geometry, its bone meshes in the thorax frame):

- thorax ellipsoid: least-squares fit (geometric, normalized radius) of an axis-aligned
  ellipsoid to the rib-cage mesh (ground_ribs.vtp), as the Dutch shoulder model fits its
  thorax (van der Helm 1994);
- sterno-clavicular (SC) and acromio-clavicular (AC) joint centres: the mean of the 5 % of
  clavicle-mesh vertices at each end of its principal axis;
- scapular contact points: trigonum spinae (the most medial vertex of the scapula mesh) and
  angulus inferior (its lowest vertex), projected radially onto the ellipsoid (the soft
  tissue between scapula and ribs);
- glenohumeral centre, humerus and forearm-hand segments: Arm26's r_shoulder location and
  bodies;
- clavicle and scapula mass properties: the closed meshes as uniform solids at 1.8 g/cm^3 (bone;
  the segments' soft tissue is left out).

Run: python3 tools/models/shoulder11.py [path/to/opensim-models]   (prints the parameters)
"""
import sys
import re
import numpy as np

root = sys.argv[1] if len(sys.argv) > 1 else "../shared/data/opensim-models"


def vtp(name):
    s = open(f"{root}/Geometry/{name}").read()
    arrays = re.findall(r'<DataArray([^>]*)>(.*?)</DataArray>', s, re.S)
    pts = None
    conn = off = None
    for attrs, body in arrays:
        if 'NumberOfComponents="3"' in attrs and pts is None and 'Float' in attrs and 'Normals' not in attrs:
            pts = np.array(body.split(), float).reshape(-1, 3)
        if 'Name="connectivity"' in attrs:
            conn = np.array(body.split(), int)
        if 'Name="offsets"' in attrs:
            off = np.array(body.split(), int)
    polys = []
    if conn is not None:
        start = 0
        for o in off:
            polys.append(conn[start:o])
            start = o
    return pts, polys


def solid(points, polys, density):
    """Volume, centre of mass and inertia about it of a closed triangle mesh (signed tetrahedra
    from the origin; Mirtich 1996 in its simplest form)."""
    m = 0.0
    first = np.zeros(3)
    second = np.zeros((3, 3))
    for p in polys:
        for k in range(1, len(p) - 1):
            a, b, c = points[p[0]], points[p[k]], points[p[k + 1]]
            v = np.dot(a, np.cross(b, c)) / 6.0
            m += v
            first += v * (a + b + c) / 4.0
            # second moment of the tetrahedron (0, a, b, c)
            second += v / 20.0 * (np.outer(a, a) + np.outer(b, b) + np.outer(c, c) + np.outer(a + b + c, a + b + c))
    if m < 0:
        m, first, second = -m, -first, -second
    com = first / m
    s = second - m * np.outer(com, com)
    inertia = np.trace(s) * np.eye(3) - s
    return m * density, com, inertia * density, m


ribs, _ = vtp("ground_ribs.vtp")
clav, clav_polys = vtp("ground_r_clavicle.vtp")
scap, scap_polys = vtp("ground_r_scapula.vtp")

from scipy.optimize import least_squares


def residual(x):
    c, r = x[:3], x[3:]
    return np.linalg.norm((ribs - c) / r, axis=1) - 1.0


half = (ribs.max(0) - ribs.min(0)) / 2
fit = least_squares(residual, np.concatenate([(ribs.max(0) + ribs.min(0)) / 2, half]))
centre, radii = fit.x[:3], np.abs(fit.x[3:])
print("thorax fit RMS (normalized radius)", round(float(np.sqrt(np.mean(fit.fun ** 2))), 4))
print("thorax ellipsoid centre", centre.round(4), "radii", radii.round(4))

axis = np.linalg.svd(clav - clav.mean(0))[2][0]
proj = (clav - clav.mean(0)) @ axis
lo, hi = np.percentile(proj, 5), np.percentile(proj, 95)
end_a, end_b = clav[proj <= lo].mean(0), clav[proj >= hi].mean(0)
sc, ac = (end_a, end_b) if end_a[2] < end_b[2] else (end_b, end_a)
print("SC", sc.round(4), "AC", ac.round(4), "clavicle length", round(float(np.linalg.norm(ac - sc)), 4))


def onto(p):
    """The radial projection of p onto the ellipsoid (along the line from its centre)."""
    u = (p - centre) / radii
    return centre + (p - centre) / np.linalg.norm(u)


ts = scap[np.argmin(scap[:, 2])]
ai = scap[np.argmin(scap[:, 1])]
print("TS", ts.round(4), "-> on ellipsoid", onto(ts).round(4), "offset", round(float(np.linalg.norm(onto(ts) - ts)), 4))
print("AI", ai.round(4), "-> on ellipsoid", onto(ai).round(4), "offset", round(float(np.linalg.norm(onto(ai) - ai)), 4))
for name, (pts, polys) in [("clavicle", (clav, clav_polys)), ("scapula", (scap, scap_polys))]:
    mass, com, inertia, vol = solid(pts, polys, 1800.0)
    print(name, "volume cm3", round(vol * 1e6, 2), "mass", round(mass, 4), "com", com.round(4), "inertia", inertia.round(7).tolist())
gh = np.array([-0.017545, -0.007, 0.17])
print("GH (Arm26 r_shoulder in the thorax frame)", gh)
print("in the body frames (thorax-aligned at the default posture):")
print("  clavicle origin SC, AC - SC =", (ac - sc).round(5))
print("  scapula origin AC, GH - AC =", (gh - ac).round(5), "TS =", (onto(ts) - ac).round(5), "AI =", (onto(ai) - ac).round(5))
for name, (pts, polys), o in [("clavicle", (clav, clav_polys), sc), ("scapula", (scap, scap_polys), ac)]:
    mass, com, inertia, vol = solid(pts, polys, 1800.0)
    print(f"  {name} com - origin =", (com - o).round(5))

# Forearm and hand: Arm26's ulna_radius_hand split at the wrist (on its long axis at the
# level of the radial styloid marker)
# with de Leva's (1996) hand-to-forearm mass ratio and hand segment (length 0.0862 m, centre
# of mass at 79 %, radii of gyration 62.8/40.1/51.3 % about x/y/z), so that the two bodies
# together keep Arm26's mass and centre of mass at wrist angle zero.
def pa(d):
    return np.dot(d, d) * np.eye(3) - np.outer(d, d)


mt, ct, it = 1.534315, np.array([0.0, -0.181479, 0.0]), np.diag([0.019281, 0.001571, 0.020062])
wrist = np.array([0.0, -0.23559, 0.0])
mh = mt * 0.0061 / (0.0162 + 0.0061)
lh = 0.0862
ch = wrist + np.array([0.0, -0.79 * lh, 0.0])
ih = mh * np.diag([(0.628 * lh) ** 2, (0.401 * lh) ** 2, (0.513 * lh) ** 2])
mf = mt - mh
cf = (mt * ct - mh * ch) / mf
# The exact split (it - ih - parallel-axis terms) breaks the triangle inequality of the
# principal moments, so the forearm keeps Arm26's inertia scaled by its mass share.
i_f = it * mf / mt
print("hand mass", round(mh, 5), "com - wrist", (ch - wrist).round(5), "inertia diag", np.diag(ih).round(8))
print("forearm mass", round(mf, 5), "com", cf.round(5), "inertia", i_f.round(7).tolist(), "eigenvalues", np.linalg.eigvalsh(i_f).round(7))
