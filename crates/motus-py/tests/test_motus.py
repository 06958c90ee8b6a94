"""The motus Python package: dynamics against Pinocchio's goldens and finite differences,
the library's analyses and experiments against the files they write, names, errors, pickling
and a process pool."""
import json
import pathlib
import pickle
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

import motus

ROOT = pathlib.Path(__file__).resolve().parents[3]


def vec(model, names, values):
    """A vector in the model's order from a {name: value} dict."""
    return np.array([values[n] for n in names], dtype=float)


def test_dynamics_agree_with_pinocchio():
    golden = json.loads((ROOT / "tests/golden/pinocchio_arm7.json").read_text())
    model = motus.load_model(str(ROOT / "tests/models/arm7.urdf"))
    data = model.create_data()
    assert model.v_names == golden["v_names"]
    for s in golden["states"]:
        q, v = vec(model, model.q_names, s["q"]), vec(model, model.v_names, s["v"])
        a, tau = vec(model, model.v_names, s["a"]), vec(model, model.v_names, s["tau"])
        np.testing.assert_allclose(motus.rnea(model, data, q, v, a), s["rnea"], rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(motus.crba(model, data, q), np.array(s["crba"]), rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(motus.aba(model, data, q, v, tau), s["aba"], rtol=1e-9, atol=1e-8)


def test_identities_and_derivatives_by_finite_differences():
    model = motus.load_model("builtin:arm5")
    data = model.create_data()
    rng = np.random.default_rng(7)
    q, v, a = rng.normal(size=5) * 0.5, rng.normal(size=5), rng.normal(size=5)
    tau = motus.rnea(model, data, q, v, a)
    np.testing.assert_allclose(motus.aba(model, data, q, v, tau), a, atol=1e-9)
    m = motus.crba(model, data, q)
    np.testing.assert_allclose(m, m.T, atol=1e-12)
    np.testing.assert_allclose(m @ a + motus.nonlinear_effects(model, data, q, v), tau, atol=1e-9)
    dq, dv = motus.rnea_derivatives(model, data, q, v, a)
    h = 1e-6
    for k in range(5):
        e = np.eye(5)[k] * h
        fq = (motus.rnea(model, data, q + e, v, a) - motus.rnea(model, data, q - e, v, a)) / (2 * h)
        fv = (motus.rnea(model, data, q, v + e, a) - motus.rnea(model, data, q, v - e, a)) / (2 * h)
        np.testing.assert_allclose(dq[:, k], fq, rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(dv[:, k], fv, rtol=1e-5, atol=1e-6)
    daq, dav, datau = motus.aba_derivatives(model, data, q, v, tau)
    np.testing.assert_allclose(datau, np.linalg.inv(m), rtol=1e-8, atol=1e-9)
    positions, rotations = motus.forward_kinematics(model, data, q)
    assert positions.shape == (len(model.bodies), 3) and rotations.shape == (len(model.bodies), 3, 3)
    np.testing.assert_allclose(rotations[2] @ rotations[2].T, np.eye(3), atol=1e-12)


def test_muscles_of_an_osim_model():
    model = motus.load_model(str(ROOT / "tests/models/opensim/arm26.osim"))
    data = model.create_data()
    q = model.neutral()
    lengths = motus.muscle_lengths(model, data, q)
    arms = motus.moment_arms(model, data, q)
    assert lengths.shape == (6,) and arms.shape == (6, 2) and np.all(lengths > 0.1)
    elbow = model.coordinate("r_elbow_flex")["v_index"]
    h = 1e-6
    e = np.zeros(2)
    e[elbow] = h
    fd = -(motus.muscle_lengths(model, data, q + e) - motus.muscle_lengths(model, data, q - e)) / (2 * h)
    np.testing.assert_allclose(arms[:, elbow], fd, atol=1e-6)
    v = np.array([0.3, -0.7])
    np.testing.assert_allclose(motus.muscle_speeds(model, data, q, v), -arms @ v, atol=1e-9)
    forces = motus.muscle_forces(model, data, q, np.zeros(2), np.full(6, 0.5))
    weak = motus.muscle_forces(model, data, q, np.zeros(2), np.full(6, 0.1))
    assert forces.shape == (6,) and np.all(forces > weak) and np.all(weak > 0)


def test_wrong_sizes_and_names_raise():
    model = motus.load_model("builtin:arm2")
    data = model.create_data()
    with pytest.raises(ValueError, match="q has 3 entries; model 'arm2' needs 2"):
        motus.rnea(model, data, np.zeros(3), np.zeros(2), np.zeros(2))
    with pytest.raises(ValueError, match="NaN"):
        motus.crba(model, data, np.array([np.nan, 0.0]))
    with pytest.raises(KeyError, match="not a coordinate"):
        model.coordinate("knee")
    with pytest.raises(ValueError):
        motus.load_model("builtin:nope")
    other = motus.load_model("builtin:arm5").create_data()
    with pytest.raises(ValueError, match="made for"):
        motus.crba(model, other, np.zeros(2))


def _gravity_torque(payload):
    model, data, q = pickle.loads(payload)
    return motus.rnea(model, data, q, np.zeros(model.nv), np.zeros(model.nv))


def test_objects_pickle_and_run_in_a_process_pool():
    model = motus.load_model("builtin:arm2")
    data = model.create_data()
    back = pickle.loads(pickle.dumps(model))
    assert back.name == model.name and back.nv == model.nv
    qs = [np.array([x, 0.3]) for x in np.linspace(0, 1, 6)]
    with ProcessPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(_gravity_torque, [pickle.dumps((model, data, q)) for q in qs]))
    for q, r in zip(qs, results):
        np.testing.assert_allclose(r, motus.rnea(model, data, q, np.zeros(2), np.zeros(2)), atol=1e-12)


def read_sto(path):
    lines = pathlib.Path(path).read_text().splitlines()
    start = lines.index("endheader") + 1
    names = lines[start].split("\t")
    values = np.array([[float(x) for x in l.split("\t")] for l in lines[start + 1:]])
    return names, values


def test_an_experiment_returns_the_database_it_writes(tmp_path):
    text = (ROOT / "examples/experiments/reach_computed_torque.toml").read_text()
    text = "\n".join(f'output = "{tmp_path / "out"}"' if l.startswith("output =") else l for l in text.splitlines())
    experiment = tmp_path / "reach.toml"
    experiment.write_text(text)
    result = motus.run(str(experiment))
    db = result["database"]
    names, values = read_sto(tmp_path / "out/states.sto")
    np.testing.assert_allclose(db.time, values[:, 0], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(db["elbow_flexion"], values[:, names.index("elbow_flexion")], rtol=1e-10, atol=1e-10)  # the file prints 10 decimals
    assert result["units"]["elbow_flexion"] == "deg" and result["stopped"] is None
    assert abs(db["elbow_flexion"][-1] - 80.0) < 1e-3
    heard = []
    motus.run(str(experiment), progress=lambda stage, done, total: heard.append((stage, done, total)))
    assert heard and heard[-1] == ("simulation", 1501, 1501) and all(b[1] >= a[1] for a, b in zip(heard, heard[1:]))
    frame = db.to_pandas()
    assert list(frame.columns) == db.columns and len(frame) == len(db)


def test_orders_and_a_pipeline():
    session = motus.Session("builtin:arm5")
    reply = session.say("flex the elbow to 90 degrees, then where is the hand?")
    assert "elbow_flexion" in reply["plan"][0][0] and reply["answers"]
    assert abs(session.database()["elbow_flexion"][-1] - 90.0) < 0.05
    assert "undid" in session.undo()
    with pytest.raises(ValueError, match="did you mean 'elbow'"):
        session.say("flex the elbw")
    result = motus.so(str(ROOT / "tests/data/opensim/gait10dof_Setup_SO.xml"))
    activations = result["tables"]["walk_StaticOptimization_activation.sto"]
    assert "soleus_r" in activations.columns and activations.data.shape == (61, len(activations.columns))
    assert np.all((activations["soleus_r"] >= 0) & (activations["soleus_r"] <= 1))


def test_computed_muscle_control_on_the_tutorial_arm():
    result = motus.cmc(str(ROOT / "tests/data/opensim/arm26_Setup_CMC.xml"))
    controls = result["tables"]["arm26_controls.sto"]
    assert controls.data.shape == (97, 8) and abs(controls.time[0] - 0.03) < 1e-12
    assert np.all((controls["BIClong"] >= 0.02) & (controls["BIClong"] <= 1))
    assert "6 muscles, 2 actuators, 96 windows" in result["report"]
    with pytest.raises(ValueError, match="CMCTool"):
        motus.cmc(str(ROOT / "tests/data/opensim/gait10dof_Setup_SO.xml"))


def sweep_file(tmp_path, name, runs=20):
    base = ROOT / "examples/experiments/reach_computed_torque.toml"
    text = f"""base = "{base}"
output = "{tmp_path / name}"
[design]
kind = "random"
runs = {runs}
seed = 3
[[parameter]]
name = "controller.omega"
range = [4, 16]
[[parameter]]
name = "duration"
range = [0.6, 1.0]
[[metric]]
name = "elbow_final_deg"
channel = "elbow_flexion"
statistic = "final"
"""
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return path


def test_a_sweep_on_a_dask_cluster_equals_the_local_one(tmp_path):
    import motus.sweep
    from dask.distributed import Client, LocalCluster

    local = motus.sweep.run(sweep_file(tmp_path, "local"), threads=2)
    assert len(local["runs"]) == 20 and all(r["status"] == "done" for r in local["runs"])
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, Client(cluster) as client:
        remote = motus.sweep.run(sweep_file(tmp_path, "dask"), client=client)
    assert remote["missing"] == []
    assert [r["metrics"] for r in remote["runs"]] == [r["metrics"] for r in local["runs"]]
    assert [r["parameters"] for r in remote["runs"]] == [r["parameters"] for r in local["runs"]]
    assert pathlib.Path(local["csv"]).read_text() == pathlib.Path(remote["csv"]).read_text()
    import sqlite3

    with sqlite3.connect(remote["sqlite"]) as db:
        assert db.execute("SELECT COUNT(*) FROM runs WHERE status = 'done'").fetchone()[0] == 20
    with pytest.raises(ValueError, match="controller.omgea"):
        bad = tmp_path / "bad.toml"
        bad.write_text(sweep_file(tmp_path, "x").read_text().replace("controller.omega", "controller.omgea"))
        motus.sweep.run(bad)


def test_long_calls_release_the_gil():
    import threading
    import time

    done = threading.Event()
    thread = threading.Thread(target=lambda: (motus.analyze(str(ROOT / "examples/pipelines/rajagopal_walk_emg.toml")), done.set()))
    ticks = 0
    start = time.perf_counter()
    thread.start()
    while not done.is_set() and time.perf_counter() - start < 60:
        ticks += 1
    thread.join()
    assert done.is_set()
    assert ticks > 10000, f"the main thread ran {ticks} loop turns while the analysis ran"


def test_optimal_control_of_the_sliding_mass(tmp_path):
    """motus.ocp solves a problem file: J → 48 (u = 12 − 24t), the files written as motus ocp does."""
    calls = []
    result = motus.ocp(str(ROOT / "examples/ocp/sliding_mass.toml"), output=str(tmp_path), progress=lambda *a: calls.append(a))
    assert result["optimal"] and result["status"] == "optimal solution found"
    assert abs(result["objective"] - 48.0300187617) < 1e-6
    controls = result["tables"]["controls.sto"]
    assert controls.columns == ["x_force_N"]
    u = np.asarray(controls.data)[:40, 0]
    t = np.asarray(controls.time)[:40] + 0.0125
    assert np.max(np.abs(u - (12 - 24 * t))) < 0.05
    assert (tmp_path / "states.sto").is_file() and (tmp_path / "summary.txt").is_file()
    with pytest.raises(ValueError, match="no coordinate 'elbow'"):
        bad = tmp_path / "bad.toml"
        bad.write_text((ROOT / "examples/ocp/sliding_mass.toml").read_text().replace('coordinate = "x"', 'coordinate = "elbow"').replace('model = "models/', f'model = "{ROOT}/examples/ocp/models/'))
        motus.ocp(str(bad))
