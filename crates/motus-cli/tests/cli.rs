//! The `motus` binary end to end: `eval` against the library, bad input never panics, exits
//! non-zero with a clear message, and leaves no output file behind.

use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn motus(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_motus")).args(args).current_dir(dir).output().expect("motus runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn eval_returns_every_quantity_in_the_documented_schema() {
    let dir = tempfile::tempdir().unwrap();
    let input = json!({
        "quantities": ["mass_matrix", "inverse_dynamics", "forward_dynamics", "nonlinear_effects", "gravity",
                       "body_poses", "marker_positions", "com", "energy"],
        "states": [
            {"q": {"shoulder_flexion": 0.4, "elbow_flexion": 0.9}, "v": {"shoulder_flexion": 1.0}, "a": {"elbow_flexion": 2.0}, "tau": {"shoulder_flexion": 3.0}},
            {"q": [0.1, 0.2]}
        ]
    });
    std::fs::write(dir.path().join("in.json"), input.to_string()).unwrap();
    let o = motus(&["eval", "builtin:arm2", "--input", "in.json", "--output", "out.json"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let out: Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("out.json")).unwrap()).unwrap();
    assert_eq!(out["coordinates"], json!(["shoulder_flexion", "elbow_flexion"]));
    let r = &out["results"][0];
    let model = motus_core::models::arm2();
    let mut data = motus_core::Data::<f64>::new(&model);
    let tau = motus_core::rnea(&model, &mut data, &[0.4, 0.9], &[1.0, 0.0], &[0.0, 2.0], None).clone();
    assert!((r["inverse_dynamics"]["shoulder_flexion"].as_f64().unwrap() - tau[0]).abs() < 1e-12);
    assert!((r["inverse_dynamics"]["elbow_flexion"].as_f64().unwrap() - tau[1]).abs() < 1e-12);
    let ddq = motus_core::aba(&model, &mut data, &[0.4, 0.9], &[1.0, 0.0], &[3.0, 0.0], None).unwrap().clone();
    assert!((r["forward_dynamics"]["elbow_flexion"].as_f64().unwrap() - ddq[1]).abs() < 1e-12);
    assert_eq!(r["mass_matrix"].as_array().unwrap().len(), 2);
    assert!(r["body_poses"]["forearm"]["rotation"][2][2].as_f64().unwrap() == 1.0);
    assert!(r["marker_positions"]["hand"].as_array().unwrap().len() == 3);
    let e = &r["energy"];
    assert!((e["total"].as_f64().unwrap() - e["kinetic"].as_f64().unwrap() - e["potential"].as_f64().unwrap()).abs() < 1e-12);
    assert_eq!(out["results"].as_array().unwrap().len(), 2);
}

#[test]
fn eval_names_quaternion_entries_and_normalizes_them() {
    let dir = tempfile::tempdir().unwrap();
    let input = json!({"quantities": ["body_poses"], "states": [{"q": {"pelvis_free_qw": 2.0, "pelvis_free_tz": 0.9}, "v": {"pelvis_free_wx": 0.1}}]});
    std::fs::write(dir.path().join("in.json"), input.to_string()).unwrap();
    let o = motus(&["eval", "builtin:human40", "-i", "in.json"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let out: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(out["results"][0]["body_poses"]["pelvis"]["position"], json!([0.0, 0.0, 0.9]));
    assert_eq!(out["results"][0]["body_poses"]["pelvis"]["rotation"][0][0], json!(1.0));
    let help = motus(&["eval", "--help"], dir.path());
    let text = String::from_utf8_lossy(&help.stdout);
    for needle in ["J_qw", "J_wx", "J_tx", "mass_matrix", "energy", "coordinates"] {
        assert!(text.contains(needle), "--help must document {needle}");
    }
}

#[test]
fn bad_input_fails_cleanly_without_partial_output() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    std::fs::write(p.join("cycle.toml"), "name = \"c\"\n[[bodies]]\nname = \"a\"\nparent = \"b\"\nmass = 1.0\ninertia = [0.1, 0.1, 0.1, 0.0, 0.0, 0.0]\n[bodies.joint]\nname = \"ja\"\ntype = \"weld\"\n[[bodies]]\nname = \"b\"\nparent = \"a\"\nmass = 1.0\ninertia = [0.1, 0.1, 0.1, 0.0, 0.0, 0.0]\n[bodies.joint]\nname = \"jb\"\ntype = \"weld\"\n").unwrap();
    let good = json!({"quantities": ["inverse_dynamics"], "states": [{}]}).to_string();
    std::fs::write(p.join("good.json"), &good).unwrap();
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        ("builtin:arm2", "{\"quantities\": [\"mass_matrix\"], \"states\": [".into(), vec!["malformed JSON", "in.json:1"]),
        ("builtin:arm2", json!({"quantities": ["inertia"], "states": []}).to_string(), vec!["unknown quantity 'inertia'", "mass_matrix"]),
        ("builtin:arm2", json!({"quantities": ["gravity"], "states": [{"q": {"knee": 1.0}}]}).to_string(), vec!["states[0].q", "'knee'", "shoulder_flexion"]),
        ("builtin:arm2", json!({"quantities": ["gravity"], "states": [{"q": [1.0, 2.0, 3.0]}]}).to_string(), vec!["states[0].q", "3 values given", "needs 2"]),
        ("builtin:arm2", json!({"quantities": ["gravity"], "states": [{"v": {"elbow_flexion": "fast"}}]}).to_string(), vec!["states[0].v.elbow_flexion", "expected a number"]),
        ("builtin:arm2", "{\"quantities\": [\"gravity\"], \"states\": [{\"q\": [NaN, 0]}]}".into(), vec!["malformed JSON"]),
        ("builtin:arm2", "{\"quantities\": [\"gravity\"], \"states\": [{\"q\": [1e999, 0]}]}".into(), vec!["malformed JSON"]),
        ("builtin:human40", json!({"quantities": ["gravity"], "states": [{"q": {"pelvis_free_qw": 0.0}}]}).to_string(), vec!["quaternion of joint 'pelvis_free' is zero"]),
        ("builtin:arm2", json!({"quantities": ["gravity"], "states": [{"qq": {}}]}).to_string(), vec!["unknown key 'qq'"]),
        ("cycle.toml", good.clone(), vec!["cycle.toml", "cycle"]),
        ("missing.toml", good.clone(), vec!["missing.toml", "cannot read"]),
        ("builtin:nope", good.clone(), vec!["no built-in model 'nope'"]),
    ];
    for (model, input, needles) in cases {
        std::fs::write(p.join("in.json"), &input).unwrap();
        let o = motus(&["eval", model, "--input", "in.json", "--output", "out.json"], p);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{model} {input}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        for n in needles {
            assert!(err.contains(n), "expected {n:?} in: {err}");
        }
        assert!(!p.join("out.json").exists(), "no output may be left behind: {input}");
    }
}

#[test]
fn simulate_writes_a_sto_with_conserved_energy() {
    let dir = tempfile::tempdir().unwrap();
    let o = motus(&["simulate", "--duration", "1", "--output", "arm.sto"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(dir.path().join("arm.sto")).unwrap();
    let header_end = text.lines().position(|l| l == "endheader").unwrap();
    let columns: Vec<&str> = text.lines().nth(header_end + 1).unwrap().split('\t').collect();
    assert_eq!(columns[0], "time");
    assert_eq!(*columns.last().unwrap(), "total_energy_J");
    let rows: Vec<Vec<f64>> = text.lines().skip(header_end + 2).map(|l| l.split('\t').map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 101);
    let e0 = rows[0][columns.len() - 1];
    for r in &rows {
        assert!((r[columns.len() - 1] - e0).abs() < 1e-6 * e0.abs().max(1.0));
    }
    assert!(text.contains("inDegrees=yes") && (rows[0][1] - 45.0).abs() < 1e-9, "angles in degrees, as the header says");
    let o = motus(&["simulate", "--duration", "-1"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    for (bad, word) in [("--damping=-0.5", "damping"), ("--duration=1e12", "duration"), ("--sample=1e-12", "sampling")] {
        let o = motus(&["simulate", bad], dir.path());
        assert_eq!(o.status.code(), Some(2), "{bad}");
        assert!(stderr(&o).contains(word), "{bad}: {}", stderr(&o));
    }
    let o = motus(&["simulate", "builtin:shoulder11", "--duration", "1", "--output", "shoulder.sto"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("2 built-in constraints"));
    let t = motus_io::table::read_table(&dir.path().join("shoulder.sto")).unwrap();
    let m = motus_core::models::shoulder11();
    let mut set = motus_core::ConstraintSet::new(&m, motus_core::models::builtin_constraints(&m), motus_core::Enforcement::Lagrange { alpha: 20.0, beta: 20.0 });
    for r in 0..t.nrows() {
        let q: Vec<f64> = t.row(r)[..m.nq].iter().map(|x| x.to_radians()).collect();
        assert!(set.largest_violation(&m, &q) < 1e-6, "the scapula stays on the thorax at t = {}", t.time[r]);
    }
    let o = motus(&["simulate", "--set", "knee=3"], dir.path());
    assert!(stderr(&o).contains("'knee' is not a coordinate"));
}

#[test]
fn model_info_and_convert_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let o = motus(&["model", "info", "builtin:human40"], dir.path());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("nv = 40") && text.contains("knee_flexion_r") && text.contains("deg"), "{text}");
    let o = motus(&["model", "info", "builtin:shoulder11"], dir.path());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("nv = 11") && text.matches("of scapula on the ellipsoid").count() == 2, "{text}");
    let o = motus(&["model", "convert", "builtin:human40", "h.toml"], dir.path());
    assert!(o.status.success());
    let input = json!({"quantities": ["inverse_dynamics", "mass_matrix"], "states": [{"q": {"knee_flexion_r": 0.5, "pelvis_free_qx": 0.3}, "v": {"hip_flexion_l": 1.0}}]}).to_string();
    std::fs::write(dir.path().join("in.json"), input).unwrap();
    let a = motus(&["eval", "builtin:human40", "-i", "in.json"], dir.path());
    let b = motus(&["eval", "h.toml", "-i", "in.json"], dir.path());
    assert!(a.status.success() && b.status.success());
    assert_eq!(a.stdout, b.stdout, "the converted model evaluates identically");
}

/// `convert` writes OpenSim 4 files (their content is checked against OpenSim in
/// motus-io's osim_export test), says what it changed, and refuses a format it does not
/// write before reading anything, instead of writing TOML under another extension.
#[test]
fn convert_writes_osim_and_refuses_unknown_formats() {
    let dir = tempfile::tempdir().unwrap();
    let o = motus(&["model", "convert", "builtin:human40_hill", "out/h.osim"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(dir.path().join("out/h.osim")).unwrap();
    assert!(text.starts_with("<?xml") && text.contains("<OpenSimDocument Version=\"40000\">") && text.contains("<FreeJoint name=\"pelvis_free\">"));
    assert!(stderr(&o).contains("Millard2012EquilibriumMuscles"), "{}", stderr(&o));
    let read = motus(&["model", "info", "out/h.osim"], dir.path());
    assert!(read.status.success() && String::from_utf8_lossy(&read.stdout).contains("muscles (54)"), "{}", stderr(&read));
    for out in ["h.urdf", "h.xml", "h"] {
        let o = motus(&["model", "convert", "no_such_model.osim", out], dir.path());
        assert_eq!(o.status.code(), Some(2), "{out}");
        assert!(stderr(&o).contains("cannot write this format") && stderr(&o).contains(".osim"), "{}", stderr(&o));
        assert!(!dir.path().join(out).exists());
    }
}

/// `motus scale` runs the Gait2354 pipeline's ScaleTool setup (its numbers are checked against
/// OpenSim in motus-analysis's scale test) and refuses broken setups naming the line, writing
/// nothing.
#[test]
fn scale_runs_opensim_setups_and_refuses_broken_ones() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = tempfile::tempdir().unwrap();
    let setup = root.join("tests/data/opensim/scale/subject01_Setup_Scale.xml");
    let model = root.join("tests/models/opensim/gait2354_simbody.osim");
    let o = motus(&["scale", setup.to_str().unwrap(), "--model", model.to_str().unwrap(), "--results", "out"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("measurement thigh: scale factor 1.070633") && text.contains("scaled 3DGaitModel2354 to 72.600 kg") && text.contains("patella_r"), "{text}");
    for f in ["subject01_scaledOnly.osim", "subject01_scaleSet_applied.xml", "subject01_simbody.osim", "subject01_static_output.mot"] {
        assert!(dir.path().join("out").join(f).exists(), "{f}");
    }
    let info = motus(&["model", "info", "out/subject01_simbody.osim"], dir.path());
    assert!(info.status.success() && String::from_utf8_lossy(&info.stdout).contains("muscles (54)"), "{}", stderr(&info));
    let original = std::fs::read_to_string(&setup).unwrap();
    for (from, to, expected) in [
        ("<scaling_order> measurements manualScale </scaling_order>", "<scaling_order> measurements byEye </scaling_order>", "'byEye' must be measurements or manualScale"),
        ("<scales>       1.14724000       1.14724000       1.14724000 </scales>", "<scales> 1.1 big 1.1 </scales>", "must be three numbers"),
        ("<markers> R.ASIS L.ASIS </markers>", "<markers> R.ASIS </markers>", "must name two markers"),
        ("<axes> X Y Z </axes>", "<axes> X W Z </axes>", "axis 'W' must be X, Y or Z"),
    ] {
        assert!(original.contains(from), "{from}");
        let broken = dir.path().join("broken_Setup_Scale.xml");
        std::fs::write(&broken, original.replacen(from, to, 1)).unwrap();
        let o = motus(&["scale", broken.to_str().unwrap(), "--model", model.to_str().unwrap(), "--results", "broken"], dir.path());
        assert_eq!(o.status.code(), Some(2), "{to}");
        assert!(stderr(&o).contains("broken_Setup_Scale.xml:") && stderr(&o).contains(expected), "{to}: {}", stderr(&o));
        assert!(!dir.path().join("broken").exists(), "{to}: nothing written");
    }
    let o = motus(&["scale", setup.to_str().unwrap(), "--results", "none"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("gait2354_simbody.osim"), "the missing model is named: {}", stderr(&o));
}

/// Mutated `eval` inputs never crash the binary: it exits 0 or 2, never with a panic.
#[test]
fn mutated_eval_inputs_never_panic() {
    let dir = tempfile::tempdir().unwrap();
    let seed = json!({
        "quantities": ["mass_matrix", "inverse_dynamics", "forward_dynamics", "body_poses", "energy"],
        "states": [{"q": {"pelvis_free_qw": 1.0, "knee_flexion_r": 0.5}, "v": {"hip_flexion_l": 1e300}, "tau": [0.0]}]
    })
    .to_string();
    let pieces = ["0", "-", "1e308", "\"", "[", "]", "{", "}", ",", ":", "null", "true", "\"q\"", "-1e-320"];
    let mut state = 0x2545F4914F6CDD1Du64;
    let mut next = |n: usize| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % n as u64) as usize
    };
    for _ in 0..60 {
        let mut s: Vec<char> = seed.chars().collect();
        for _ in 0..1 + next(3) {
            let at = next(s.len());
            if next(2) == 0 {
                let end = (at + 1 + next(6)).min(s.len());
                s.drain(at..end);
            } else {
                for (k, c) in pieces[next(pieces.len())].chars().enumerate() {
                    s.insert(at + k, c);
                }
            }
        }
        let text: String = s.into_iter().collect();
        std::fs::write(dir.path().join("in.json"), &text).unwrap();
        let o = motus(&["eval", "builtin:human40", "-i", "in.json"], dir.path());
        let err = stderr(&o);
        assert!(matches!(o.status.code(), Some(0) | Some(2)) && !err.contains("panicked"), "input {text}\n{err}");
    }
}

#[test]
fn eval_reads_osim_models_and_reports_muscle_geometry_in_opensim_order() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let golden: Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("tests/golden/opensim_rajagopal2016.json")).unwrap()).unwrap();
    let pose = &golden["poses"][3];
    let dir = tempfile::tempdir().unwrap();
    let input = json!({
        "quantities": ["mass_matrix", "gravity", "muscle_lengths", "muscle_speeds", "moment_arms"],
        "states": [{"q": pose["q"], "v": {"knee_angle_r": 1.0}}]
    });
    std::fs::write(dir.path().join("in.json"), input.to_string()).unwrap();
    let model = root.join("tests/models/opensim/Rajagopal2016.osim");
    let o = motus(&["eval", model.to_str().unwrap(), "--input", "in.json", "--output", "out.json"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let out: Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("out.json")).unwrap()).unwrap();
    assert_eq!(out["coordinates"], golden["coordinates"], "OpenSim's coordinate order");
    let r = &out["results"][0];
    let n = golden["coordinates"].as_array().unwrap().len();
    for i in 0..n {
        let g = pose["gravity"][i].as_f64().unwrap();
        let name = golden["coordinates"][i].as_str().unwrap();
        assert!((r["gravity"][name].as_f64().unwrap() - g).abs() < 1e-9 * g.abs().max(1.0));
        for j in 0..n {
            let m = pose["mass_matrix"][i][j].as_f64().unwrap();
            assert!((r["mass_matrix"][i][j].as_f64().unwrap() - m).abs() < 1e-9 * m.abs().max(1.0));
        }
    }
    for (muscle, l) in pose["path_lengths"].as_object().unwrap() {
        assert!((r["muscle_lengths"][muscle].as_f64().unwrap() - l.as_f64().unwrap()).abs() < 1e-6, "{muscle}");
    }
    let arm = r["moment_arms"]["bflh_r"]["knee_angle_r"].as_f64().unwrap();
    let fd = pose["moment_arms"]["bflh_r"]["knee_angle_r"][2].as_f64().unwrap();
    assert!((arm - fd).abs() < 1e-6, "{arm} vs {fd}");
    let speed = r["muscle_speeds"]["bflh_r"].as_f64().unwrap();
    assert!((speed + arm).abs() < 1e-12, "a knee speed of 1 rad/s lengthens at -r: {speed} vs {arm}");
    assert!(r["moment_arms"]["bflh_r"].get("pelvis_tx").is_none(), "pelvis translation moves the hamstring rigidly");
}

#[test]
fn eval_computes_muscle_forces_and_their_generalized_forces() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let golden: Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("tests/golden/opensim_gait2354.json")).unwrap()).unwrap();
    let pose = &golden["poses"][5];
    let dir = tempfile::tempdir().unwrap();
    let input = json!({
        "quantities": ["muscle_forces", "muscle_fiber_states", "tension_moment_arms", "muscle_generalized_forces"],
        "states": [{"q": pose["q"], "activations": {"soleus_r": 0.8, "med_gas_r": 0.3}}]
    });
    std::fs::write(dir.path().join("in.json"), input.to_string()).unwrap();
    let model = root.join("tests/models/opensim/gait2354_simbody.osim");
    let o = motus(&["eval", model.to_str().unwrap(), "--input", "in.json"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let out: Value = serde_json::from_slice(&o.stdout).unwrap();
    let r = &out["results"][0];
    let system = motus_io::osim::read_file(&model).unwrap().system;
    let soleus = &system.muscles[system.muscle_index("soleus_r").unwrap()];
    let expected = soleus.static_equilibrium(0.8, pose["path_lengths"]["soleus_r"].as_f64().unwrap()).unwrap();
    let force = r["muscle_forces"]["soleus_r"].as_f64().unwrap();
    assert!((force - expected.tendon_force).abs() < 1e-6, "{force} vs {}", expected.tendon_force);
    assert!(force > 100.0, "an 80% active soleus pulls: {force} N");
    let fiber = &r["muscle_fiber_states"]["soleus_r"];
    assert!((fiber["tendon_force"].as_f64().unwrap() - force).abs() < 1e-12);
    let ankle: f64 = system
        .muscles
        .iter()
        .map(|m| {
            let arm = r["tension_moment_arms"][&m.name]["ankle_angle_r"].as_f64().unwrap_or(0.0);
            arm * r["muscle_forces"][&m.name].as_f64().unwrap()
        })
        .sum();
    let total = r["muscle_generalized_forces"]["ankle_angle_r"].as_f64().unwrap();
    assert!((total - ankle).abs() < 1e-9 * ankle.abs().max(1.0), "{total} vs {ankle}");
    assert!(total < -5.0, "plantarflexion (negative ankle angle) dominates: {total} N·m");
    let bad = json!({"quantities": ["muscle_forces"], "states": [{"activations": {"soleus_r": 1.5}}]});
    std::fs::write(dir.path().join("bad.json"), bad.to_string()).unwrap();
    let o = motus(&["eval", model.to_str().unwrap(), "--input", "bad.json"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("activation must be in [0, 1]"), "{}", stderr(&o));
}

#[test]
fn converted_osim_models_give_identical_eval_results() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = tempfile::tempdir().unwrap();
    let golden: Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("tests/golden/opensim_arm26.json")).unwrap()).unwrap();
    let input = json!({
        "quantities": ["mass_matrix", "inverse_dynamics", "marker_positions", "muscle_lengths", "muscle_speeds", "moment_arms",
                       "tension_moment_arms", "muscle_forces"],
        "states": [{"q": golden["poses"][1]["q"], "v": {"r_elbow_flex": 0.7}, "a": {"r_shoulder_elev": 1.0},
                    "activations": {"BIClong": 0.4}}]
    });
    std::fs::write(dir.path().join("in.json"), input.to_string()).unwrap();
    let osim = root.join("tests/models/opensim/arm26.osim");
    let o = motus(&["model", "convert", osim.to_str().unwrap(), "arm26.toml"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("6 muscles"), "{}", String::from_utf8_lossy(&o.stdout));
    let a = motus(&["eval", osim.to_str().unwrap(), "--input", "in.json"], dir.path());
    let b = motus(&["eval", "arm26.toml", "--input", "in.json"], dir.path());
    assert!(a.status.success() && b.status.success(), "{} {}", stderr(&a), stderr(&b));
    assert_eq!(a.stdout, b.stdout, "the .osim and its Motus TOML conversion give byte-identical results");
}

#[test]
fn ik_runs_an_opensim_setup_and_writes_opensim_files() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = tempfile::tempdir().unwrap();
    let setup = root.join("tests/data/opensim/gait10dof_Setup_IK.xml");
    let model = root.join("tests/models/opensim/gait10dof18musc_subject01.osim");
    let trc = root.join("tests/data/opensim/gait10dof_walk.trc");
    let o = motus(
        &["ik", setup.to_str().unwrap(), "--model", model.to_str().unwrap(), "--markers", trc.to_str().unwrap(), "--output", "walk_ik.mot"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let ours = motus_io::table::read_table(&dir.path().join("walk_ik.mot")).unwrap();
    let golden = motus_io::table::read_table(&root.join("tests/golden/opensim_ik_gait10dof.mot")).unwrap();
    assert_eq!(ours.labels, golden.labels, "OpenSim's columns, in its order");
    assert_eq!(ours.nrows(), golden.nrows());
    assert_eq!(ours.in_degrees, Some(true));
    let worst = ours.data.iter().zip(&golden.data).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(worst < 0.2, "within 0.2 deg (or m) of OpenSim everywhere: {worst}");
    let errors = motus_io::table::read_table(&dir.path().join("_ik_marker_errors.sto")).unwrap();
    assert_eq!(errors.labels, ["total_squared_error", "marker_error_RMS", "marker_error_max"]);
    let o = motus(&["ik", setup.to_str().unwrap()], dir.path());
    assert_eq!(o.status.code(), Some(2), "the setup's own model path does not exist here");
    assert!(stderr(&o).contains("subject01.osim"), "{}", stderr(&o));
}

#[test]
fn ik_reports_frames_without_markers_and_skips_interpolates_or_fails() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = tempfile::tempdir().unwrap();
    let setup = root.join("tests/data/opensim/gait10dof_Setup_IK.xml");
    let model = root.join("tests/models/opensim/gait10dof18musc_subject01.osim");
    let text = std::fs::read_to_string(root.join("tests/data/opensim/gait10dof_walk.trc")).unwrap();
    // Frames 11 and 12 lose every marker (empty cells are gaps in .trc files).
    let gapped: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            let cells: Vec<&str> = l.split('\t').collect();
            if (i == 16 || i == 17) && cells.len() > 2 {
                let mut out = vec![cells[0], cells[1]];
                out.extend(std::iter::repeat_n("", cells.len() - 2));
                out.join("\t")
            } else {
                l.to_string()
            }
        })
        .collect();
    std::fs::write(dir.path().join("gaps.trc"), gapped.join("\n")).unwrap();
    let gap_times: Vec<f64> = [16, 17].iter().map(|&i| text.lines().nth(i).unwrap().split('\t').nth(1).unwrap().parse().unwrap()).collect();
    let run = |mode: &str, out: &str| {
        motus(&["ik", setup.to_str().unwrap(), "--model", model.to_str().unwrap(), "--markers", "gaps.trc", "--output", out, "--bad-frames", mode], dir.path())
    };
    let full = motus_io::table::read_table(&root.join("tests/golden/opensim_ik_gait10dof.mot")).unwrap();
    let o = run("skip", "skip.mot");
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("2 frames with fewer than three observed markers, skipped"));
    let skipped = motus_io::table::read_table(&dir.path().join("skip.mot")).unwrap();
    assert_eq!(skipped.nrows(), full.nrows() - 2);
    assert!(!skipped.time.iter().any(|t| gap_times.iter().any(|g| (t - g).abs() < 1e-9)));
    let o = run("interpolate", "interp.mot");
    assert!(o.status.success(), "{}", stderr(&o));
    let interp = motus_io::table::read_table(&dir.path().join("interp.mot")).unwrap();
    assert_eq!(interp.nrows(), full.nrows());
    let k = interp.time.iter().position(|t| (t - gap_times[0]).abs() < 1e-9).unwrap();
    for c in 0..interp.ncols() {
        let (a, m, b) = (interp.row(k - 1)[c], interp.row(k)[c], interp.row(k + 2)[c]);
        let w = (interp.time[k] - interp.time[k - 1]) / (interp.time[k + 2] - interp.time[k - 1]);
        assert!((m - (a + (b - a) * w)).abs() < 1e-8, "linear between the solved neighbours: {m} vs {a}..{b}");
    }
    let o = run("fail", "fail.mot");
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains(&format!("t = {}", gap_times[0])), "{}", stderr(&o));
    assert!(!dir.path().join("fail.mot").exists());
}

/// A marker file cut short (its last row stops mid-way, fewer frames than the header says)
/// is refused naming the line, as OpenSim refuses it, and nothing is written;
/// `--lenient-markers` reads it with the missing samples as gaps.
#[test]
fn ik_refuses_a_truncated_marker_file_unless_asked_to_be_lenient() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = tempfile::tempdir().unwrap();
    let setup = root.join("tests/data/opensim/gait10dof_Setup_IK.xml");
    let model = root.join("tests/models/opensim/gait10dof18musc_subject01.osim");
    let text = std::fs::read_to_string(root.join("tests/data/opensim/gait10dof_walk.trc")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let cut = 30;
    let last: Vec<&str> = lines[cut].split('\t').collect();
    let truncated = format!("{}\n{}", lines[..cut].join("\n"), last[..last.len() / 2].join("\t"));
    std::fs::write(dir.path().join("cut.trc"), truncated).unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec!["ik", setup.to_str().unwrap(), "--model", model.to_str().unwrap(), "--markers", "cut.trc", "--output", "cut.mot"];
        args.extend_from_slice(extra);
        motus(&args, dir.path())
    };
    let o = run(&[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains(&format!("cut.trc:{}", cut + 1)) && stderr(&o).contains("marker coordinates"), "{}", stderr(&o));
    assert!(!dir.path().join("cut.mot").exists(), "nothing written");
    let o = run(&["--lenient-markers", "--bad-frames", "skip"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.path().join("cut.mot").exists());
}

/// `pattern` as the oracle's `re.sub(..., count=1)` applies it: a literal, or `<tag>[^<]*</tag>`.
fn edit_once(text: &str, pattern: &str, replacement: &str) -> String {
    match pattern.split_once("[^<]*") {
        Some((open, close)) => {
            let start = text.find(open).expect("element present");
            let end = start + text[start..].find(close).expect("element closed") + close.len();
            format!("{}{replacement}{}", &text[..start], &text[end..])
        }
        None => text.replacen(pattern, replacement, 1),
    }
}

fn files_under(root: &Path) -> std::collections::BTreeSet<String> {
    let mut out = std::collections::BTreeSet::new();
    let mut dirs = vec![root.to_path_buf()];
    while let Some(d) = dirs.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            if e.path().is_dir() {
                dirs.push(e.path());
            } else {
                out.insert(e.path().strip_prefix(root).unwrap().to_string_lossy().replace('\\', "/"));
            }
        }
    }
    out
}

/// IK setups run as OpenSim 4.6 runs them (tools/oracle/opensim_ik_setups.py): the motion at
/// `output_motion_file` from the setup's folder even when it already names
/// `results_directory`, the reports in `results_directory` under the tool's name, the
/// model's marker locations when `report_marker_locations` is on; the same files, and the
/// same marker columns, as OpenSim writes.
#[test]
fn ik_setups_write_the_files_opensim_writes_where_it_writes_them() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let golden: Value = serde_json::from_str(&std::fs::read_to_string(root.join("tests/golden/opensim_ik_setups.json")).unwrap()).unwrap();
    let sources = [("subject01.osim", root.join("tests/models/opensim/gait10dof18musc_subject01.osim")), ("ExperimentalData/subject01_walk.trc", root.join("tests/data/opensim/gait10dof_walk.trc"))];
    let shipped = std::fs::read_to_string(root.join("tests/data/opensim").join(golden["setup"].as_str().unwrap())).unwrap();
    for (name, case) in golden["cases"].as_object().unwrap() {
        let tree = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(tree.path().join("IK/results_walk")).unwrap();
        for (rel, src) in &sources {
            std::fs::create_dir_all(tree.path().join(rel).parent().unwrap()).unwrap();
            std::fs::copy(src, tree.path().join(rel)).unwrap();
        }
        let mut text = shipped.clone();
        for e in case["edits"].as_array().unwrap() {
            text = edit_once(&text, e[0].as_str().unwrap(), e[1].as_str().unwrap());
        }
        text = edit_once(&text, "<time_range>[^<]*</time_range>", &format!("<time_range>{}</time_range>", golden["time_range"].as_str().unwrap()));
        text = edit_once(&text, "<report_marker_locations>[^<]*</report_marker_locations>", "<report_marker_locations>true</report_marker_locations>");
        std::fs::write(tree.path().join("IK/setup.xml"), text).unwrap();
        let before = files_under(tree.path());
        let elsewhere = tempfile::tempdir().unwrap();
        let o = motus(&["ik", tree.path().join("IK/setup.xml").to_str().unwrap()], elsewhere.path());
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let written: Vec<String> = files_under(tree.path()).difference(&before).cloned().collect();
        let expected: Vec<String> = case["written"].as_array().unwrap().iter().map(|w| w.as_str().unwrap().to_string()).collect();
        assert_eq!(written, expected, "{name}: the files OpenSim writes");
        assert!(files_under(elsewhere.path()).is_empty(), "{name}: nothing in the working folder");
        if name == "nested" {
            let ours = motus_io::table::read_table(&tree.path().join("IK/results_walk/walk_ik_model_marker_locations.sto")).unwrap();
            let theirs = motus_io::table::read_table(&root.join("tests/golden/opensim_ik_model_marker_locations.sto")).unwrap();
            assert_eq!(ours.labels, theirs.labels, "OpenSim's marker columns in its order");
            assert_eq!(ours.time, theirs.time);
            let worst = ours.data.iter().zip(&theirs.data).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            eprintln!("model marker locations: worst difference from OpenSim {:.2} mm", 1e3 * worst);
            assert!(worst < 2e-3, "model marker locations within 2 mm of OpenSim's: {worst} m");
        }
    }
}

/// `motus c3d`: `--rotate x:-90` turns the Z-up lab into OpenSim's Y-up (markers and every
/// force, point and torque: y' = z, z' = −y), outputs must be distinct files, and a broken
/// C3D is described in words.
#[test]
fn c3d_export_rotates_to_opensims_frame_and_refuses_clashing_outputs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = tempfile::tempdir().unwrap();
    let c3d = root.join("tests/data/c3d/Qualisys.c3d");
    let run = |extra: &[&str], m: &str, f: &str| motus(&[&["c3d", c3d.to_str().unwrap(), "--markers", m, "--forces", f][..], extra].concat(), dir.path());
    assert!(run(&[], "z.trc", "z.mot").status.success());
    let o = run(&["--rotate", "x:-90"], "y.trc", "y.mot");
    assert!(o.status.success(), "{}", stderr(&o));
    for (z, y, pairs) in [("z.trc", "y.trc", vec![(".x", ".y", ".z")]), ("z.mot", "y.mot", vec![("_vx", "_vy", "_vz"), ("_px", "_py", "_pz"), ("_torque_x", "_torque_y", "_torque_z")])] {
        let (a, b) = (motus_io::table::read_table(&dir.path().join(z)).unwrap(), motus_io::table::read_table(&dir.path().join(y)).unwrap());
        assert_eq!(a.labels, b.labels);
        let mut checked = 0;
        for (c, label) in a.labels.iter().enumerate() {
            for (sx, sy, sz) in &pairs {
                let Some(stem) = label.strip_suffix(sx) else { continue };
                let col = |s: &str| a.column(&format!("{stem}{s}")).unwrap();
                for r in (0..a.nrows()).step_by(37) {
                    let (x, yv, zv) = (a.row(r)[c], a.row(r)[col(sy)], a.row(r)[col(sz)]);
                    let (x2, y2, z2) = (b.row(r)[c], b.row(r)[col(sy)], b.row(r)[col(sz)]);
                    if x.is_nan() {
                        continue;
                    }
                    assert!((x2 - x).abs() < 1e-9 && (y2 - zv).abs() < 1e-9 && (z2 + yv).abs() < 1e-9, "{label} at row {r}");
                    checked += 1;
                }
            }
        }
        assert!(checked > 20, "{z}: {checked} vectors checked");
    }
    assert!(motus(&["c3d", c3d.to_str().unwrap(), "--analogs", "a.sto"], dir.path()).status.success());
    let header = std::fs::read_to_string(dir.path().join("a.sto")).unwrap();
    let labels = header.split("endheader\n").nth(1).unwrap().lines().next().unwrap();
    assert_eq!(labels.split_whitespace().count(), labels.split('\t').count(), "OpenSim's Storage splits labels on any whitespace: {labels}");
    let o = run(&[], "same.trc", "same.trc");
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("same.trc is named twice"), "{}", stderr(&o));
    let o = motus(&["c3d", c3d.to_str().unwrap(), "--rotate", "w:90", "--markers", "m.trc"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("the axis must be x, y or z"), "{}", stderr(&o));
    let bytes = std::fs::read(&c3d).unwrap();
    std::fs::write(dir.path().join("cut.c3d"), &bytes[..300]).unwrap();
    let o = motus(&["c3d", "cut.c3d", "--markers", "cut.trc"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("cut.c3d") && !e.contains("InsufficientBlocks") && (e.contains("truncated") || e.contains("corrupt")), "{e}");
    assert!(!dir.path().join("cut.trc").exists());
    for (found, says) in [
        ("regression-missing-channel", "FORCE_PLATFORM:CHANNEL"),
        ("regression-parameter-past-end", "runs past its end"),
        ("regression-name-length-128", "name length of -128"),
        ("regression-parameter-block-zero", "block number, is 0"),
        ("regression-data-block-zero", "not after the parameter section"),
        ("regression-offset-backwards", "data type C3D does not define"),
    ] {
        let o = motus(&["c3d", root.join("fuzz/corpus/c3d").join(found).to_str().unwrap(), "--markers", "f.trc"], dir.path());
        assert_eq!(o.status.code(), Some(2));
        let e = stderr(&o);
        assert!(e.contains(says) && !e.contains("panicked"), "{found}, found by fuzzing: {e}");
    }
}

/// `motus codegen` writes its folder whole, replaces a folder it wrote, refuses any other and
/// names what it cannot generate: an unknown function, muscle functions without muscles, a
/// ball joint inside the tree; muscles over wrap surfaces are left out and listed in the header.
#[test]
fn codegen_writes_whole_folders_and_names_what_it_cannot_generate() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = tempfile::tempdir().unwrap();
    let o = motus(&["codegen", "builtin:human40", "--lang", "c", "--out", "gen"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("rnea: 3320 floating-point operations") && text.contains("aba:"), "{text}");
    let header = std::fs::read_to_string(dir.path().join("gen/human40.h")).unwrap();
    assert!(header.contains("void human40_rnea(const double q[41], const double v[40], const double a[40], double tau[40]);"), "{header}");
    assert!(header.contains("int human40_aba("), "{header}");
    let again = motus(&["codegen", "builtin:human40", "--lang", "rust", "--out", "gen", "--functions", "fk"], dir.path());
    assert!(again.status.success(), "{}", stderr(&again));
    assert!(dir.path().join("gen/src/lib.rs").exists() && !dir.path().join("gen/human40.h").exists());

    std::fs::create_dir(dir.path().join("mine")).unwrap();
    std::fs::write(dir.path().join("mine/notes.txt"), "keep").unwrap();
    let foreign = motus(&["codegen", "builtin:arm2", "--lang", "c", "--out", "mine"], dir.path());
    assert_eq!(foreign.status.code(), Some(2));
    assert!(stderr(&foreign).contains("was not written by motus codegen"), "{}", stderr(&foreign));
    assert_eq!(std::fs::read_to_string(dir.path().join("mine/notes.txt")).unwrap(), "keep");

    let arm26 = root.join("tests/models/opensim/arm26.osim");
    let gait = root.join("tests/models/opensim/gait10dof18musc_subject01.osim");
    for (model, functions, expected) in [
        ("builtin:arm2", "fk,inverse", "unknown function 'inverse'"),
        ("builtin:human40", "muscle_lengths", "muscle_lengths: the model has no muscles"),
        ("builtin:driver", "fk,moment_arms", "the ball joint 'pelvis_free'"),
        (gait.to_str().unwrap(), "fk", "the joints knee_r, knee_l move by spline functions of a coordinate"),
    ] {
        let o = motus(&["codegen", model, "--lang", "c", "--out", "refused", "--functions", functions], dir.path());
        assert_eq!(o.status.code(), Some(2), "{functions}");
        assert!(stderr(&o).contains(expected), "{}", stderr(&o));
        assert!(!o.status.success() && !stderr(&o).contains("panicked"));
        assert!(!dir.path().join("refused").exists());
    }
    let o = motus(&["codegen", arm26.to_str().unwrap(), "--lang", "c", "--out", "arm26"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let header = std::fs::read_to_string(dir.path().join("arm26/arm26.h")).unwrap();
    assert!(header.contains("Muscles left out of muscle_lengths and moment_arms: TRIlong (wrap surfaces), TRIlat (wrap surfaces)"), "{header}");
    assert!(header.contains("muscles in the order BICshort.") && header.contains("double lengths[1]"), "{header}");
}
