#!/usr/bin/env python3
"""Goldens for `motus scale`: OpenSim 4.6's ScaleTool run on ScaleTool setups.

Cases (tests/data/opensim/scale):
  - gait2354: the Gait2354 pipeline's own setup (subject01_Setup_Scale.xml, unchanged):
    uniform measurement scales, a manual scale set after them, preserved mass distribution,
    marker placement from a static trial;
  - gait10dof: a setup written for Gait10dof18musc on the same static trial: femurs scaled
    non-uniformly (length from hip to knee, width from the knee condyles), a manual torso
    scale after the measurements, masses scaled with segment volume, a coordinate task in
    marker placement, the placed markers written as a marker set;
  - rajagopal: Rajagopal2016 on frames 1.0-1.5 s of its pipeline's static trial, the model's
    markers renamed to the trial's names by a marker set, the torso scaled across only, its
    wrap surfaces, patellae and couplers scaled with their bodies.

The setup's model file is copied next to it in a temporary folder and the tool run there.
For each case the golden holds each measurement's scale factor (full precision, from OpenSim's
ModelScaler), the scale set OpenSim wrote (six digits), the scaled model before marker
placement (body masses, centres of mass and inertias, offset-frame translations, muscle
optimal fiber and tendon slack lengths, marker locations), the final model's marker
locations and coordinate values of the static pose, the same placement solved to
convergence (`converged_placement`), the final model's mass matrix and the
scaled model's body poses at seeded poses. When the release `motus` binary exists, it also runs `motus scale` on the same
setup, loads the model it writes in OpenSim, and records that model's file hash and mass
matrix at the same poses (the test compares them with OpenSim's own).

Run from the repository root (needs `pip install opensim`; `cargo build --release` first
for the Motus part):
    python3 tools/oracle/opensim_scale.py
Writes tests/golden/opensim_scale_<case>.json.
"""
import json
import os
import shutil
import subprocess
import tempfile
import xml.etree.ElementTree as ET

import numpy as np
import opensim as osim

from opensim_export import fnv1a64
from opensim_models import body_poses, couplers, mass_matrix, path_length, random_pose, set_pose, u_indices

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DATA = os.path.join(ROOT, "tests", "data", "opensim", "scale")
MODELS = os.path.join(ROOT, "tests", "models", "opensim")
GOLDEN = os.path.join(ROOT, "tests", "golden")
MOTUS = os.environ.get("MOTUS", os.path.join(ROOT, "target", "release", "motus"))
POSES = 3

CASES = [
    ("gait2354", "subject01_Setup_Scale.xml", "gait2354_simbody.osim", "gait2354_simbody.osim",
     "subject01_scaledOnly.osim", "subject01_simbody.osim", "subject01_scaleSet_applied.xml"),
    ("gait10dof", "gait10dof_Setup_Scale.xml", "gait10dof18musc_subject01.osim", "gait10dof18musc_subject01.osim",
     "gait10dof_scaled_only.osim", "gait10dof_scaled.osim", "gait10dof_scale_set.xml"),
    ("rajagopal", "rajagopal_Setup_Scale.xml", "Rajagopal2016.osim", "Rajagopal2016.osim",
     "rajagopal_scaled_only.osim", "rajagopal_scaled.osim", "rajagopal_scale_set.xml"),
]


def model_properties(path):
    model = osim.Model(path)
    state = model.initSystem()
    bodies = {}
    for b in model.getBodySet():
        i = b.getInertia()
        moments, products = i.getMoments(), i.getProducts()
        bodies[b.getName()] = {"mass": b.getMass(), "com": [b.getMassCenter().get(k) for k in range(3)],
                               "inertia": [moments.get(k) for k in range(3)] + [products.get(k) for k in range(3)]}
    frames = {}
    for f in model.getComponentsList():
        o = osim.PhysicalOffsetFrame.safeDownCast(f)
        if o is not None:
            frames[o.getAbsolutePathString()] = [o.get_translation().get(k) for k in range(3)]
    muscles = {}
    for k in range(model.getMuscles().getSize()):
        m = model.getMuscles().get(k)
        muscles[m.getName()] = [m.getOptimalFiberLength(), m.getTendonSlackLength()]
    markers = {}
    for m in model.getMarkerSet():
        markers[m.getName()] = {"body": m.getParentFrame().findBaseFrame().getName(),
                                "location": [m.get_location().get(k) for k in range(3)]}
    return model, state, {"bodies": bodies, "frames": frames, "muscles": muscles, "markers": markers,
                          "total_mass": model.getTotalMass(state)}


def meshes(path):
    """The Mesh elements attached directly to bodies in an .osim file OpenSim wrote:
    [body, mesh file, scale factors]."""
    out = []
    for body in ET.parse(path).getroot().iter("Body"):
        for mesh in body.iter("Mesh"):
            socket = (mesh.findtext("socket_frame") or "..").strip()
            if socket == "..":
                out.append([body.get("name"), mesh.findtext("mesh_file").strip(),
                            [float(x) for x in mesh.findtext("scale_factors").split()]])
    return out


def fresh_length_ratios(generic, scaled):
    """Each muscle's path length after over before scaling at the default pose, measured with
    fresh tangent points (opensim_models.py's `path_length`). OpenSim's own ratio uses
    `getLength`, whose straight segments on paths over several wrap surfaces use tangent
    points from an earlier iteration (see `path_length`), so on those muscles its scaled
    fiber and tendon slack lengths are off by this much."""
    out = {}
    lengths = []
    for path in (generic, scaled):
        model = osim.Model(path)
        state = model.initSystem()
        model.realizePosition(state)
        lengths.append({model.getMuscles().get(k).getName(): path_length(model.getMuscles().get(k), state) for k in range(model.getMuscles().getSize())})
    for name, before in lengths[0].items():
        out[name] = lengths[1][name] / before
    return out


def generic_muscles(path):
    """Each muscle's optimal fiber and tendon slack lengths before scaling (m)."""
    model = osim.Model(path)
    model.initSystem()
    muscles = [model.getMuscles().get(k) for k in range(model.getMuscles().getSize())]
    return {m.getName(): [m.getOptimalFiberLength(), m.getTendonSlackLength()] for m in muscles}


def poses_of_bodies(path, poses):
    model = osim.Model(path)
    state = model.initSystem()
    out = []
    for q in poses:
        set_pose(model, state, q)
        out.append(body_poses(model, state))
    return out


def mass_matrices(path, poses, names):
    """The mass matrix at each pose, rows and columns in the order of `names`."""
    model = osim.Model(path)
    state = model.initSystem()
    by_name = dict(zip([c.getName() for c in model.getCoordinateSet()], u_indices(model, state)))
    uidx = [by_name[n] for n in names]
    out = []
    for q in poses:
        set_pose(model, state, q)
        out.append(mass_matrix(model, state, uidx))
    return out


def measurement_factors(tool):
    """Each applied measurement's scale factor at full precision (the scale set file has six
    significant digits)."""
    model = tool.createModel()
    scaler = tool.getModelScaler()
    markers = osim.MarkerData(scaler.getMarkerFileName())
    markers.convertToUnits(model.getLengthUnits())
    state = model.initSystem()
    out = {}
    for i in range(scaler.getMeasurementSet().getSize()):
        m = scaler.getMeasurementSet().get(i)
        if m.getApply():
            out[m.getName()] = scaler.computeMeasurementScaleFactor(state, model, markers, m)
    return out


def converged_placement(setup, scaled_only):
    """OpenSim's MarkerPlacer solved to full convergence: the same averaged static frame,
    tasks and marker movement, with InverseKinematicsSolver's accuracy at 1e-10 instead of
    the ScaleTool's default (whose solution stops short of the least-squares minimum by up
    to 0.085 rad on these trials). Returns the pose and the placed markers (body frame, m)."""
    placer = ET.parse(setup).getroot().find(".//MarkerPlacer")
    t0, t1 = [float(x) for x in placer.findtext("time_range").split()]
    trc = os.path.join(os.path.dirname(setup), placer.findtext("marker_file").strip())
    model = osim.Model(scaled_only)
    table = osim.TimeSeriesTableVec3(trc)
    times = list(table.getIndependentColumn())
    t0, t1 = max(t0, times[0]), min(t1, times[-1])
    average = table.averageRow(t0, t1)
    to_m = osim.Units(table.getTableMetaDataAsString("Units")).convertTo(model.getLengthUnits())
    frame = osim.TimeSeriesTableVec3()
    frame.setColumnLabels(table.getColumnLabels())
    row = osim.RowVectorVec3(average.size())
    for j in range(average.size()):
        row[j] = osim.Vec3(average[j][0] * to_m, average[j][1] * to_m, average[j][2] * to_m)
    frame.appendRow(t0, row)
    frame.addTableMetaDataString("Units", "m")
    names = list(table.getColumnLabels())
    markers = model.updMarkerSet()
    for i in reversed(range(markers.getSize())):
        if markers.get(i).getName() not in names:
            markers.remove(i)
    state = model.initSystem()
    weights = osim.SetMarkerWeights()
    for task in placer.iter("IKMarkerTask"):
        if task.findtext("apply").strip() == "true":
            weights.cloneAndAppend(osim.MarkerWeight(task.get("name"), float(task.findtext("weight"))))
    references = osim.SimTKArrayCoordinateReference()
    for task in placer.iter("IKCoordinateTask"):
        if task.findtext("apply").strip() == "true":
            manual = (task.findtext("value_type") or "default_value").strip() == "manual_value"
            value = float(task.findtext("value")) if manual else model.getCoordinateSet().get(task.get("name")).getValue(state)
            ref = osim.CoordinateReference(task.get("name"), osim.Constant(value))
            ref.setWeight(float(task.findtext("weight")))
            references.push_back(ref)
    solver = osim.InverseKinematicsSolver(model, osim.MarkersReference(frame, weights), references, float("inf"))
    solver.setAccuracy(1e-10)
    state.setTime(t0)
    solver.assemble(state)
    model.realizePosition(state)
    pose = {c.getName(): c.getValue(state) for c in model.getCoordinateSet()}
    data = osim.MarkerData(trc)
    data.averageFrames(-1, t0, t1)
    data.convertToUnits(model.getLengthUnits())
    measured = data.getFrame(0)
    placed = {}
    for m in model.getMarkerSet():
        p = measured.getMarker(data.getMarkerIndex(m.getName()))
        loc = model.getGround().findStationLocationInAnotherFrame(state, p, m.getParentFrame())
        placed[m.getName()] = [loc.get(k) for k in range(3)]
    return pose, placed


def scale_set(path):
    out = {}
    for s in ET.parse(path).getroot().iter("Scale"):
        out[s.findtext("segment").strip()] = [float(v) for v in s.findtext("scales").split()]
    return out


def main():
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("error")
    for name, setup, model_src, model_dst, scaled_only, final, scales in CASES:
        with tempfile.TemporaryDirectory() as tmp:
            for f in os.listdir(DATA):
                shutil.copy(os.path.join(DATA, f), tmp)
            shutil.copy(os.path.join(MODELS, model_src), os.path.join(tmp, model_dst))
            cwd = os.getcwd()
            os.chdir(tmp)
            try:
                tool = osim.ScaleTool(setup)
                measurements = measurement_factors(tool)
                tool.run()
            finally:
                os.chdir(cwd)
            _, _, before = model_properties(os.path.join(tmp, scaled_only))
            model, state, after = model_properties(os.path.join(tmp, final))
            coords = list(model.getCoordinateSet())
            static = osim.TimeSeriesTable(os.path.join(tmp, dict(
                gait2354="subject01_static_output.mot", gait10dof="gait10dof_static_output.mot",
                rajagopal="rajagopal_static_output.mot")[name]))
            labels = list(static.getColumnLabels())
            row = static.getRowAtIndex(0)
            static_pose = {}
            for c in coords:
                label = f"{c.getAbsolutePathString()}/value"
                if label in labels:
                    static_pose[c.getName()] = row[labels.index(label)]
            converged_pose, converged_markers = converged_placement(os.path.join(tmp, setup), os.path.join(tmp, scaled_only))
            rng = np.random.default_rng(20261217)
            coupled = couplers(model)
            poses = []
            for _ in range(POSES):
                q = random_pose(rng, coords, coupled)
                set_pose(model, state, q)
                poses.append({c.getName(): c.getValue(state) for c in coords})
            golden = {"source": f"OpenSim {osim.__version__}, tools/oracle/opensim_scale.py", "setup": setup,
                      "model": model_src, "measurements": measurements, "scale_set": scale_set(os.path.join(tmp, scales)),
                      "scaled_only": before, "final": after,
                      "meshes": {"scaled_only": meshes(os.path.join(tmp, scaled_only)), "final": meshes(os.path.join(tmp, final))}, "static_pose": static_pose,
                      "converged": {"static_pose": converged_pose, "markers": converged_markers},
                      "coordinates": [c.getName() for c in coords], "poses": poses,
                      "mass_matrix": mass_matrices(os.path.join(tmp, final), poses, [c.getName() for c in coords]),
                      "scaled_only_bodies": poses_of_bodies(os.path.join(tmp, scaled_only), poses),
                      "generic_muscles": generic_muscles(os.path.join(tmp, model_dst)),
                      "fresh_length_ratios": fresh_length_ratios(os.path.join(tmp, model_dst), os.path.join(tmp, scaled_only))}
            if os.path.exists(MOTUS):
                ours = os.path.join(tmp, "motus")
                subprocess.run([MOTUS, "scale", os.path.join(DATA, setup), "--model", os.path.join(MODELS, model_src),
                                "--results", ours], check=True, capture_output=True)
                written = os.path.join(ours, final)
                with open(written, "rb") as f:
                    golden["motus"] = {"file": final, "fnv1a64": fnv1a64(f.read()),
                                       "mass_matrix": mass_matrices(written, poses, [c.getName() for c in coords])}
            with open(os.path.join(GOLDEN, f"opensim_scale_{name}.json"), "w") as f:
                json.dump(golden, f, indent=None, separators=(",", ":"))
            print(name, {b: v for b, v in golden["scale_set"].items() if v != [1.0, 1.0, 1.0]})


if __name__ == "__main__":
    main()
