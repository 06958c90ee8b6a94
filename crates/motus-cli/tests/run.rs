//! `motus run` on every example experiment, with outcomes checked against what each pattern
//! guarantees.

use motus_io::table::read_table;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs an example with its results in `dir`; returns the final row of states.sto (degrees).
fn run(name: &str, dir: &Path) -> (Vec<String>, Vec<f64>, PathBuf) {
    run_text(name, &std::fs::read_to_string(root().join("examples/experiments").join(name)).unwrap(), dir)
}

/// As [`run`], for an experiment's text.
fn run_text(name: &str, text: &str, dir: &Path) -> (Vec<String>, Vec<f64>, PathBuf) {
    let out = dir.join(name.trim_end_matches(".toml"));
    let text = text
        .lines()
        .map(|l| if l.starts_with("output =") { format!("output = \"{}\"", out.display()) } else { l.to_string() })
        .collect::<Vec<_>>()
        .join("\n")
        .replace("\"data/", &format!("\"{}/examples/experiments/data/", root().display()))
        .replace("\"../../tests/", &format!("\"{}/tests/", root().display()));
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_motus")).args(["run", path.to_str().unwrap()]).output().unwrap();
    assert!(o.status.success(), "{name}: {}", String::from_utf8_lossy(&o.stderr));
    let states = read_table(&out.join("states.sto")).unwrap();
    for f in ["accelerations.sto", "torques.sto", "internals.sto", "states.csv", "motion.svg", "summary.txt"] {
        assert!(out.join(f).exists(), "{name}: {f}");
    }
    (states.labels.clone(), states.row(states.nrows() - 1).to_vec(), out)
}

/// The forearm point 0.3411 m from the elbow (where the examples put their hand point).
fn hand(q_deg: &[f64]) -> nalgebra::Vector3<f64> {
    let m = motus_core::models::arm2();
    let mut d = motus_core::Data::new(&m);
    motus_core::forward_kinematics_position(&m, &mut d, &[q_deg[0].to_radians(), q_deg[1].to_radians()]);
    d.world_from_body[m.body_id("forearm").unwrap()].transform_point(&nalgebra::Vector3::new(0.0, -0.3411, 0.0))
}

#[test]
fn every_example_experiment_reaches_its_goal() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (labels, reach, _) = run("reach_computed_torque.toml", d);
    assert_eq!(labels[..2], ["shoulder_flexion", "elbow_flexion"]);
    assert!((reach[0] - 60.0).abs() < 1e-3 && (reach[1] - 80.0).abs() < 1e-3, "{reach:?}");
    let (_, hold, _) = run("hold_pid.toml", d);
    assert!((hold[0] - 45.0).abs() < 0.01 && (hold[1] - 30.0).abs() < 0.01, "{hold:?}");
    let (_, lqr, _) = run("posture_lqr.toml", d);
    assert!((lqr[0] - 90.0).abs() < 1e-3 && (lqr[1] - 70.0).abs() < 1e-3, "{lqr:?}");
    let (_, task, _) = run("reach_kinematic_task.toml", d);
    assert!((hand(&task) - nalgebra::Vector3::new(0.45, -0.15, 0.0)).norm() < 1e-4);
    let (_, contact, out) = run("push_contact.toml", d);
    assert!((hand(&contact) - nalgebra::Vector3::new(0.40, -0.25, 0.0)).norm() < 1e-4);
    let internals = read_table(&out.join("internals.sto")).unwrap();
    assert_eq!(internals.labels, ["contact_fx_N", "contact_fy_N", "contact_fz_N"]);
    let (_, push, _) = run("hold_against_push.toml", d);
    assert!((push[0] - 45.0).abs() < 0.01 && (push[1] - 30.0).abs() < 0.01, "integral action rejects the 15 N push: {push:?}");
    // Rusta et al. 2023's second stage on Arm26: static optimization shares the applied torques among
    // the six muscles, T = Σ rᵢ fᵢ (+ reserves) to 1e-6, 0.01 ≤ a ≤ 1, 0 ≤ f ≤ F₀.
    let (labels, arm26, out) = run("arm26_reach_muscles.toml", d);
    let at = |name: &str| arm26[labels.iter().position(|l| l == name).unwrap()];
    assert!((at("r_shoulder_elev") - 30.0).abs() < 0.01 && (at("r_elbow_flex") - 90.0).abs() < 0.01, "{arm26:?}");
    let muscles = read_table(&out.join("muscles.sto")).unwrap();
    let system = motus_io::load_system(root().join("tests/models/opensim/arm26.osim").to_str().unwrap()).unwrap().system;
    assert_eq!(muscles.ncols(), 6 * 4 + 2);
    for mu in &system.muscles {
        let (a, f) = (muscles.column_values(muscles.column(&format!("{}_activation", mu.name)).unwrap()), muscles.column_values(muscles.column(&format!("{}_force_N", mu.name)).unwrap()));
        assert!(a.iter().all(|x| (0.01 - 1e-9..=1.0 + 1e-9).contains(x)), "{}: activations {a:?}", mu.name);
        assert!(f.iter().all(|x| *x >= -1e-9 && *x <= mu.max_isometric_force + 1e-6), "{}: forces", mu.name);
    }
    let corr = std::fs::read_to_string(out.join("activation_correlation.csv")).unwrap();
    assert_eq!(corr.lines().count(), 1 + 15, "all 15 pairs of six muscles");
    for line in corr.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let (r, p): (f64, f64) = (f[2].parse().unwrap(), f[3].parse().unwrap());
        assert!(r.is_nan() || ((-1.0..=1.0).contains(&r) && (0.0..=1.0).contains(&p)), "{line}");
    }
    let summary = std::fs::read_to_string(out.join("summary.txt")).unwrap();
    let residual: f64 = summary.split("reproduced to ").nth(1).and_then(|s| s.split(' ').next()).and_then(|x| x.parse().ok()).unwrap();
    assert!(residual < 1e-6, "{summary}");
    let (labels, shoulder, out) = run("shoulder11_abduction.toml", d);
    let at = |name: &str| shoulder[labels.iter().position(|l| l == name).unwrap()];
    assert!((at("shoulder_abduction") - 90.0).abs() < 0.01 && (at("elbow_flexion") - 60.0).abs() < 0.01, "{shoulder:?}");
    let internals = read_table(&out.join("internals.sto")).unwrap();
    assert!(internals.labels.iter().filter(|l| l.starts_with("constraint_") && *l != "constraint_violation").count() == 2, "the scapular contacts: {:?}", internals.labels);
    let c = internals.column("constraint_violation").expect("violation channel");
    assert!(internals.column_values(c).iter().all(|v| *v < 1e-6), "the scapula stays on the thorax");
    muscle_driven_reach(d);
    six_muscle_arm_stages(d);
    let (labels, pid, out) = run("shoulder11_pid.toml", d);
    let at = |name: &str| pid[labels.iter().position(|l| l == name).unwrap()];
    assert!((at("shoulder_abduction") - 60.0).abs() < 1.0, "stable PID at 100 Hz: {pid:?}");
    let summary = std::fs::read_to_string(out.join("summary.txt")).unwrap();
    let violation: f64 = summary.split("largest violation ").nth(1).and_then(|s| s.split_whitespace().next()).and_then(|x| x.parse().ok()).unwrap();
    assert!(violation < 1e-5, "{summary}");
    let (_, table, out) = run("hand_on_table.toml", d);
    assert!((hand(&table).y - hand(&[40.0, 60.0]).y).abs() < 1e-8, "the hand stays on the table: {} vs {}", hand(&table).y, hand(&[40.0, 60.0]).y);
    let states = read_table(&out.join("states.sto")).unwrap();
    let m = motus_core::models::arm2();
    let mut data = motus_core::Data::new(&m);
    let energy = |row: &[f64], data: &mut motus_core::Data<f64>| {
        let q: Vec<f64> = row[..2].iter().map(|x| x.to_radians()).collect();
        let v: Vec<f64> = row[2..4].iter().map(|x| x.to_radians()).collect();
        motus_core::forward_kinematics(&m, data, &q, &v, &[0.0, 0.0]);
        motus_core::kinetic_energy(&m, data) + motus_core::potential_energy(&m, data)
    };
    let e0 = energy(states.row(0), &mut data);
    let e1 = energy(states.row(states.nrows() - 1), &mut data);
    assert!((e1 - e0).abs() < 1e-6, "the workless constraint keeps the energy: {e0} -> {e1} J");
    assert!(std::fs::read_to_string(out.join("summary.txt")).unwrap().contains("1 constraints, largest violation"));
    let (labels5, arm5, out5) = run("wrist_to_goal_arm5.toml", d);
    assert_eq!(labels5.len(), 10, "five coordinates and their speeds");
    let m5 = motus_core::models::arm5();
    let mut d5 = motus_core::Data::new(&m5);
    let q5: Vec<f64> = arm5[..5].iter().map(|x| x.to_radians()).collect();
    motus_core::forward_kinematics_position(&m5, &mut d5, &q5);
    let wrist = d5.world_from_body[m5.body_id("hand").unwrap()].translation;
    assert!((wrist - nalgebra::Vector3::new(0.30, -0.25, 0.35)).norm() < 1e-3, "wrist at {wrist:?}");
    assert!(read_table(&out5.join("torques.sto")).unwrap().labels.iter().all(|l| l.ends_with("_moment")));
    let (_, nmpc, out) = run("track_nmpc.toml", d);
    assert!((nmpc[0] - 51.5).abs() < 1e-3 && (nmpc[1] - 74.5).abs() < 1e-3, "{nmpc:?}");
    let torques = read_table(&out.join("torques.sto")).unwrap();
    assert!(torques.data.iter().all(|t| t.abs() <= 20.0 + 1e-12), "NMPC torques within their bounds");
    let (_, replay, _) = run("replay_torques.toml", d);
    for k in 0..4 {
        assert!((replay[k] - reach[k]).abs() < 1e-4, "replayed torques reproduce the reach: {replay:?} vs {reach:?}");
    }
}

/// Rusta et al. 2023's NMPC and muscle stage: tracking within 0.5° RMS, torques within the NMPC's
/// bounds, the six forces reproducing the torques (T = −W F) to 1e-6 N·m within
/// [0, σ_max PCSA], and the 15-pair activation correlation matrix.
fn six_muscle_arm_stages(d: &Path) {
    let (_, _, out) = run("rusta2023_nmpc_muscles.toml", d);
    let summary = std::fs::read_to_string(out.join("summary.txt")).unwrap();
    let rms: Vec<f64> = summary.lines().filter_map(|l| l.split("tracking RMS ").nth(1)).filter_map(|x| x.split(' ').next()?.parse().ok()).collect();
    assert!(rms.len() == 2 && rms.iter().all(|x| *x < 0.5), "{summary}");
    let residual: f64 = summary.split("reproduced to ").nth(1).and_then(|s| s.split(' ').next()).and_then(|x| x.parse().ok()).unwrap();
    assert!(residual < 1e-6, "{summary}");
    let torques = read_table(&out.join("torques.sto")).unwrap();
    assert!(torques.data.iter().all(|t| t.abs() <= 30.0 + 1e-9));
    let muscles = read_table(&out.join("muscles.sto")).unwrap();
    let limits = [246.0, 180.0, 420.0, 138.0, 210.0, 240.0]; // σ_max·PCSA of the illustrative file
    for (i, name) in ["AD", "PD", "PM", "LBB", "LOTB", "LATB"].iter().enumerate() {
        let c = muscles.column(&format!("{name}_force_N")).unwrap();
        let a = muscles.column(&format!("{name}_activation")).unwrap();
        for r in 0..muscles.nrows() {
            let (f, act) = (muscles.row(r)[c], muscles.row(r)[a]);
            assert!((-1e-9..=limits[i] + 1e-6).contains(&f) && (0.0..=1.0).contains(&act), "{name}: {f} N, activation {act}");
        }
    }
    let corr = std::fs::read_to_string(out.join("activation_correlation.csv")).unwrap();
    assert_eq!(corr.lines().count(), 1 + 15);
}

/// The muscle-actuated reach: the posture is reached; activations stay in their bounds and
/// meet their targets once the motion is held; the recorded joint torques are the muscles'
/// forces through their moment arms (recomputed here from the recorded posture) plus the
/// reserves.
fn muscle_driven_reach(d: &Path) {
    let (labels, last, out) = run("arm26_reach_muscle_driven.toml", d);
    let at = |name: &str| last[labels.iter().position(|l| l == name).unwrap()];
    assert!((at("r_shoulder_elev") - 20.0).abs() < 0.01 && (at("r_elbow_flex") - 80.0).abs() < 0.01, "{last:?}");
    let internals = read_table(&out.join("internals.sto")).unwrap();
    let states = read_table(&out.join("states.sto")).unwrap();
    let torques = read_table(&out.join("torques.sto")).unwrap();
    let system = motus_io::load_system(root().join("tests/models/opensim/arm26.osim").to_str().unwrap()).unwrap().system;
    let mut geometry = motus_muscle::MomentArms::new(&system);
    let nm = system.muscles.len();
    let mut arms = nalgebra::DMatrix::zeros(nm, 2);
    let col = |name: &str| internals.column(name).unwrap_or_else(|| panic!("no {name}"));
    let mut worst = 0.0f64;
    for k in 0..states.nrows() {
        let q: Vec<f64> = states.row(k)[..2].iter().map(|x| x.to_radians()).collect();
        geometry.tension_moment_arms(&system, &q, &mut arms).unwrap();
        for c in 0..2 {
            let reserve = internals.row(k)[col(&format!("{}_reserve_N_m", system.model.v_names[c]))];
            let made: f64 = (0..nm).map(|i| arms[(i, c)] * internals.row(k)[col(&format!("{}_force_N", system.muscles[i].name))]).sum::<f64>() + reserve;
            worst = worst.max((made - torques.row(k)[c]).abs());
        }
        for muscle in &system.muscles {
            let a = internals.row(k)[col(&format!("{}_activation", muscle.name))];
            assert!((muscle.minimum_activation - 1e-12..=1.0).contains(&a), "{}: activation {a}", muscle.name);
        }
    }
    assert!(worst < 1e-9, "torques vs muscle forces through the moment arms: {worst:e} N·m");
    // Between instants the activations follow Thelen's first-order dynamics under the held
    // excitation: a fine explicit Euler integration from each recorded activation lands on
    // the next one.
    let mut drift = 0.0f64;
    for muscle in &system.muscles {
        let (cu, ca) = (col(&format!("{}_excitation", muscle.name)), col(&format!("{}_activation", muscle.name)));
        for k in 0..internals.nrows() - 1 {
            let h = (internals.time[k + 1] - internals.time[k]) / 2000.0;
            let (u, mut a) = (internals.row(k)[cu], internals.row(k)[ca]);
            for _ in 0..2000 {
                a += h * motus_muscle::activation_rate(u, a, muscle.activation_time_constant, muscle.deactivation_time_constant, muscle.minimum_activation);
            }
            drift = drift.max((a.clamp(muscle.minimum_activation, 1.0) - internals.row(k + 1)[ca]).abs());
        }
    }
    assert!(drift < 1e-5, "activation dynamics vs a fine Euler integration: {drift:e}");
    eprintln!("muscle drive: torques {worst:.1e} N·m from Σ r F + reserves; activations {drift:.1e} from a fine Euler integration");
    let end = internals.nrows() - 1;
    for muscle in &system.muscles {
        let (a, goal) = (internals.row(end)[col(&format!("{}_activation", muscle.name))], internals.row(end)[col(&format!("{}_target_activation", muscle.name))]);
        assert!((a - goal).abs() < 1e-3, "{}: activation {a} vs target {goal} at rest", muscle.name);
    }
    assert_eq!(internals.row(end)[col("allocation_failures")], 0.0);
    let plot = std::fs::read_to_string(out.join("muscle_activity.svg")).unwrap();
    assert_eq!(plot.matches("<polyline").count(), 3 * nm, "excitation, activation and force of every muscle");
}

/// accelerations.sto holds the forward dynamics under each instant's held torques: the
/// speeds' forward differences match it to first order in the control period; the three
/// integrators agree on the reach.
#[test]
fn accelerations_and_integrators() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (_, rk4, out) = run("reach_computed_torque.toml", d);
    let states = read_table(&out.join("states.sto")).unwrap();
    let acc = read_table(&out.join("accelerations.sto")).unwrap();
    assert_eq!(acc.labels, ["shoulder_flexion_acceleration", "elbow_flexion_acceleration"]);
    let (mut worst, mut peak) = (0.0f64, 0.0f64);
    for k in 0..states.nrows() - 1 {
        let h = states.time[k + 1] - states.time[k];
        for j in 0..2 {
            let fd = (states.row(k + 1)[2 + j] - states.row(k)[2 + j]) / h;
            worst = worst.max((fd - acc.row(k)[j]).abs());
            peak = peak.max(acc.row(k)[j].abs());
        }
    }
    assert!(peak > 10.0 && worst < 0.02 * peak, "largest difference {worst} deg/s² of {peak}");
    let text = std::fs::read_to_string(root().join("examples/experiments/reach_computed_torque.toml")).unwrap();
    for (integrator, tol) in [("semi_implicit_euler", 0.05), ("dormand_prince", 1e-4)] {
        let (_, other, _) = run_text(&format!("reach_{integrator}.toml"), &format!("integrator = \"{integrator}\"\n{text}"), d);
        let diff = rk4.iter().zip(&other).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(diff < tol, "{integrator}: {diff} from RK4");
    }
}

#[test]
fn bad_experiments_fail_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("half.toml"), "upper_arm_length = 0.3\nsigma_max = 3e5\n[AD]\nattachments = [0.04, 0.12]\npcsa = 8e-4\nrest_length = 0.12\nviscosity = 20\n").unwrap();
    for (text, expect) in [
        ("model = \"builtin:arm2\"\nduration = 1\n[controller]\nkind = \"pdi\"\n", "pdi"),
        ("model = \"builtin:arm2\"\nduration = 1\n[controller]\nkind = \"computed_torque\"\nomega = 5\nreference = { to = { knee = 10 } }\n", "knee"),
        ("model = \"builtin:arm2\"\nduration = -1\n[controller]\nkind = \"computed_torque\"\nomega = 5\nreference = { to = {} }\n", "positive"),
        ("model = \"builtin:nope\"\nduration = 1\n[controller]\nkind = \"computed_torque\"\nomega = 5\nreference = { to = {} }\n", "nope"),
        ("model = \"builtin:arm2\"\nduration = 1\n[controller]\nkind = \"pid\"\nkp = 5\nomega = 5\nreference = { to = {} }\n", "either kp and kd"),
        ("model = \"builtin:arm2\"\nduration = 1\nintegrator = \"leapfrog\"\n[controller]\nkind = \"none\"\n", "leapfrog"),
        ("model = \"builtin:arm5\"\nduration = 1\n[controller]\nkind = \"none\"\n[six_muscle_arm]\nparameters = \"arm.toml\"\n", "two coordinates"),
        ("model = \"builtin:arm2\"\nduration = 1\n[controller]\nkind = \"none\"\n[six_muscle_arm]\nparameters = \"half.toml\"\n", "missing field `PD`"),
    ] {
        std::fs::write(d.join("bad.toml"), text).unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_motus")).args(["run", "bad.toml"]).current_dir(d).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(expect), "{expect}: {err}");
    }
    assert!(!d.join("results").exists());
}

/// Diverging simulations stop with the time and the cause, and keep the results up to the
/// last completed control instant: a diagonal PID at 1 kHz on the 11-DOF shoulder (whose
/// scapula's light modes it cannot stabilize) pulls the scapula off the thorax, and absurd
/// gains at 100 Hz on the two-segment arm overflow its state.
#[test]
fn a_diverging_simulation_keeps_its_results() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let shoulder = "model = \"builtin:shoulder11\"\nduration = 3.0\ncontrol_rate = 1000\noutput = \"div\"\n[controller]\nkind = \"pid\"\nkp = 200\nkd = 20\nki = 100\nreference = { to = { shoulder_abduction = 60 } }\n";
    let arm = "model = \"builtin:arm2\"\nduration = 3.0\ncontrol_rate = 100\nstep = 0.01\noutput = \"div\"\n[controller]\nkind = \"pid\"\nkp = 1e6\nkd = 1e4\nreference = { to = { elbow_flexion = 60 } }\n";
    for (text, cause) in [(shoulder, "the constraint point_on_ellipsoid on 'scapula' is violated by"), (arm, "is not finite")] {
        std::fs::write(d.join("diverge.toml"), text).unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_motus")).args(["run", "diverge.toml"]).current_dir(d).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains("at t = ") && err.contains(cause) && err.contains("results up to t = "), "{err}");
        let states = read_table(&d.join("div/states.sto")).unwrap();
        assert!(states.nrows() >= 2 && states.time[states.nrows() - 1] < 3.0);
        assert!(states.data.iter().all(|x| x.is_finite()));
    }
}
