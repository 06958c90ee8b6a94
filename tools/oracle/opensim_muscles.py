#!/usr/bin/env python3
"""Goldens for muscle force models: OpenSim 4.6 Thelen2003Muscle and DeGrooteFregly2016Muscle
on a one-coordinate test rig (a slider along x carries the insertion, so the muscle-tendon
length is the coordinate value and its speed the coordinate speed).

For each model, parameter set, activation and muscle-tendon length:
  - elastic tendon at static equilibrium (`equilibrateMuscles` at zero speed): fiber length,
    pennation angle, tendon length, active force-length and passive multipliers, fiber and
    tendon force;
  - rigid tendon (`ignore_tendon_compliance`), also at lengthening and shortening speeds:
    fiber length and velocity, force-velocity multiplier, tendon force.

Run from the repository root (needs `pip install opensim numpy`):
    python3 tools/oracle/opensim_muscles.py
Writes tests/golden/opensim_muscles.json.
"""
import json
import os

import numpy as np
import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))

# (name, F0 N, l0 m, tendon slack m, pennation rad, vmax l0/s): Arm26 TRIlong and BRA,
# Gait2354 soleus_r.
PARAMETERS = [
    ("TRIlong", 798.52, 0.134, 0.143, 0.20943951, 10.0),
    ("BRA", 987.26, 0.0858, 0.0535, 0.0, 10.0),
    ("soleus", 2839.0, 0.05, 0.25, 0.4363323, 10.0),
]
ACTIVATIONS = [0.01, 0.2, 0.6, 1.0]
STRETCH = [0.85, 0.95, 1.0, 1.05, 1.15]
SPEEDS = [-0.5, -0.1, 0.0, 0.1, 0.5]


def rig(kind, p, rigid):
    name, f0, l0, lts, penn, vmax = p
    m = osim.Model()
    m.setGravity(osim.Vec3(0))
    body = osim.Body("b", 1.0, osim.Vec3(0), osim.Inertia(1))
    m.addBody(body)
    j = osim.SliderJoint("slide", m.getGround(), body)
    m.addJoint(j)
    if kind == "Thelen2003":
        mus = osim.Thelen2003Muscle(name, f0, l0, lts, penn)
    elif kind == "Millard2012":
        mus = osim.Millard2012EquilibriumMuscle(name, f0, l0, lts, penn)
    else:
        mus = osim.DeGrooteFregly2016Muscle()
        mus.setName(name)
        mus.set_max_isometric_force(f0)
        mus.set_optimal_fiber_length(l0)
        mus.set_tendon_slack_length(lts)
        mus.set_pennation_angle_at_optimal(penn)
    mus.set_max_contraction_velocity(vmax)
    mus.set_ignore_tendon_compliance(rigid)
    mus.addNewPathPoint("origin", m.getGround(), osim.Vec3(0, 0, 0))
    mus.addNewPathPoint("insertion", body, osim.Vec3(0, 0, 0))
    m.addForce(mus)
    state = m.initSystem()
    return m, mus, state


def sample(m, mus, state, coord, length, speed, activation):
    coord.setValue(state, length)
    coord.setSpeedValue(state, speed)
    mus.setActivation(state, activation)
    m.equilibrateMuscles(state)
    m.realizeDynamics(state)
    return {
        "activation": activation, "length": length, "speed": speed,
        "fiber_length": mus.getFiberLength(state), "pennation_angle": mus.getPennationAngle(state),
        "tendon_length": mus.getTendonLength(state), "fiber_velocity": mus.getFiberVelocity(state),
        "active_force_length": mus.getActiveForceLengthMultiplier(state),
        "passive_force_length": mus.getPassiveForceMultiplier(state),
        "force_velocity": mus.getForceVelocityMultiplier(state),
        "fiber_force": mus.getFiberForce(state), "tendon_force": mus.getTendonForce(state),
    }


def main():
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("error")
    out = {"source": f"OpenSim {osim.__version__}, tools/oracle/opensim_muscles.py", "cases": []}
    for kind in ["Thelen2003", "DeGroote2016", "Millard2012"]:
        for p in PARAMETERS:
            name, f0, l0, lts, penn, vmax = p
            params = {"max_isometric_force": f0, "optimal_fiber_length": l0, "tendon_slack_length": lts,
                      "pennation_angle_at_optimal": penn, "max_contraction_velocity": vmax}
            for rigid in [False, True]:
                if kind == "Thelen2003" and rigid:
                    continue
                m, mus, state = rig(kind, p, rigid)
                if kind == "Thelen2003":
                    params.update({"FmaxTendonStrain": mus.get_FmaxTendonStrain(), "FmaxMuscleStrain": mus.get_FmaxMuscleStrain(),
                                   "KshapeActive": mus.get_KshapeActive(), "KshapePassive": mus.get_KshapePassive(),
                                   "Af": mus.get_Af(), "Flen": mus.get_Flen()})
                elif kind == "Millard2012":
                    params.update({"fiber_damping": mus.get_fiber_damping()})
                else:
                    params.update({"active_force_width_scale": mus.get_active_force_width_scale(),
                                   "passive_fiber_strain_at_one_norm_force": mus.get_passive_fiber_strain_at_one_norm_force(),
                                   "tendon_strain_at_one_norm_force": mus.get_tendon_strain_at_one_norm_force(),
                                   "fiber_damping": mus.get_fiber_damping()})
                coord = m.getCoordinateSet().get(0)
                samples = []
                for a in ACTIVATIONS:
                    for s in STRETCH:
                        length = lts + s * l0 * np.cos(penn)
                        for v in (SPEEDS if rigid else [0.0]):
                            samples.append(sample(m, mus, state, coord, float(length), v, a))
                out["cases"].append({"model": kind, "name": name, "rigid_tendon": rigid, "parameters": params, "samples": samples})
    # Millard 2012 curves: OpenSim's defaults and the Rajagopal2016 (addbrev_r) settings.
    curves = []
    grid = [float(x) for x in np.linspace(-0.2, 2.2, 97)]
    for label, afl, fv, fpe, ft in [
        ("default", osim.ActiveForceLengthCurve(), osim.ForceVelocityCurve(), osim.FiberForceLengthCurve(),
         osim.TendonForceLengthCurve()),
        ("rajagopal", osim.ActiveForceLengthCurve(0.25, 0.77, 1.9, 0.75, 0.0),
         osim.ForceVelocityCurve(0.0, 0.25, 5.0, 0.0, 0.15, 1.4, 0.6, 0.9), osim.FiberForceLengthCurve(),
         osim.TendonForceLengthCurve(0.049)),
    ]:
        entry = {"label": label}
        for key, c, xs in [("active", afl, grid), ("velocity", fv, [float(x) for x in np.linspace(-1.3, 1.3, 105)]),
                           ("passive", fpe, grid), ("tendon", ft, [float(x) for x in np.linspace(0.9, 1.2, 61)])]:
            entry[key] = [[x, c.calcValue(x), c.calcDerivative(x, 1)] for x in xs]
        entry["parameters"] = {
            "active": [afl.get_min_norm_active_fiber_length(), afl.get_transition_norm_fiber_length(),
                       afl.get_max_norm_active_fiber_length(), afl.get_shallow_ascending_slope(), afl.get_minimum_value()],
            "velocity": [fv.get_concentric_slope_at_vmax(), fv.get_concentric_slope_near_vmax(), fv.get_isometric_slope(),
                         fv.get_eccentric_slope_at_vmax(), fv.get_eccentric_slope_near_vmax(),
                         fv.get_max_eccentric_velocity_force_multiplier(), fv.get_concentric_curviness(),
                         fv.get_eccentric_curviness()],
            "passive": [fpe.get_strain_at_zero_force(), fpe.get_strain_at_one_norm_force(), fpe.getStiffnessAtLowForceInUse(),
                        fpe.getStiffnessAtOneNormForceInUse(), fpe.getCurvinessInUse()],
            "tendon": [ft.get_strain_at_one_norm_force(), ft.getStiffnessAtOneNormForceInUse(), ft.getNormForceAtToeEndInUse(),
                       ft.getCurvinessInUse()],
        }
        curves.append(entry)
    out["millard_curves"] = curves

    # Thelen 2003 with its fiber length as the state: fiber velocity from equilibrium.
    velocity = []
    for p in PARAMETERS:
        name, f0, l0, lts, penn, vmax = p
        m, mus, state = rig("Thelen2003", p, False)
        coord = m.getCoordinateSet().get(0)
        for a in [0.05, 0.5, 1.0]:
            for s_mt in [0.9, 1.0, 1.1]:
                length = lts * 1.02 + s_mt * l0 * np.cos(penn)
                for s_f in [0.8, 0.95, 1.0, 1.05, 1.2]:
                    lm = s_f * l0
                    coord.setValue(state, float(length))
                    coord.setSpeedValue(state, 0.0)
                    mus.setActivation(state, a)
                    mus.setFiberLength(state, float(lm))
                    m.realizeVelocity(state)
                    velocity.append({"name": name, "activation": a, "length": float(length), "fiber_length": float(lm),
                                     "fiber_velocity": mus.getFiberVelocity(state), "tendon_force": mus.getTendonForce(state),
                                     "force_velocity": mus.getForceVelocityMultiplier(state)})
    out["thelen_fiber_velocity"] = velocity
    act = osim.MuscleFirstOrderActivationDynamicModel()
    out["activation_dynamics"] = {
        "activation_time_constant": act.get_activation_time_constant(),
        "deactivation_time_constant": act.get_deactivation_time_constant(),
        "minimum_activation": act.get_minimum_activation(),
        "samples": [{"activation": a, "excitation": u, "rate": act.calcDerivative(a, u)}
                    for a in [0.0, 0.01, 0.2, 0.5, 0.9, 1.0, 1.2] for u in [0.0, 0.3, 0.7, 1.0]],
    }
    dest = os.path.join(ROOT, "tests", "golden", "opensim_muscles.json")
    with open(dest, "w") as f:
        json.dump(out, f, indent=1)
    print(f"{dest}: {sum(len(c['samples']) for c in out['cases'])} samples")


if __name__ == "__main__":
    main()
