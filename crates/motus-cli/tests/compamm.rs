//! `motus compamm` with the shipped Gait2354 marker script: derived points written with the
//! primary ones, member lengths reported, script errors located.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Runs `motus compamm SCRIPT --points POINTS EXTRA… -o OUT`.
fn compamm(script: &Path, points: &Path, extra: &[&str], out: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_motus")).arg("compamm").arg(script).arg("--points").arg(points).args(extra).arg("-o").arg(out).output().unwrap()
}

fn root() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs a shipped script (`examples/compamm/SCRIPT`) on `points` with the Gait2354 walk's
/// force plates and its subject's 72.6 kg, plus `extra` options.
fn with_plates(script: &str, points: &Path, extra: &[&str], out: &Path) -> std::process::Output {
    let grf = root().join("tests/data/opensim/subject01_walk1_grf.mot");
    let mut args = vec!["--grf", grf.to_str().unwrap(), "--mass", "72.6"];
    args.extend(extra);
    compamm(&root().join("examples/compamm").join(script), points, &args, out)
}

#[test]
fn gait2354_markers_give_a_consistent_point_model() {
    let root = root();
    let dir = tempfile::tempdir().unwrap();
    let o = compamm(&root.join("examples/compamm/gait2354_markers.rhai"), &root.join("tests/data/opensim/subject01_walk1.trc"), &[], dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let points = motus_io::table::read_table(&dir.path().join("points.trc")).unwrap();
    assert!(points.column("RHipP.x").is_some() && points.column("R.ASIS.x").is_some());
    let r = points.column("RHipP.x").unwrap();
    let asis = points.column("R.ASIS.x").unwrap();
    let gap = (0..3).map(|k| (points.row(0)[r + k] - points.row(0)[asis + k]).powi(2)).sum::<f64>().sqrt();
    assert!(gap > 0.05 && gap < 0.15, "the hip centre sits a few centimetres from the ASIS: {gap} m");
    let csv = std::fs::read_to_string(dir.path().join("member_lengths.csv")).unwrap();
    let pelvis: Vec<&str> = csv.lines().find(|l| l.starts_with("Pelvis,")).unwrap().split(',').collect();
    let (length, rms): (f64, f64) = (pelvis[1].parse().unwrap(), pelvis[2].parse().unwrap());
    assert!((0.15..0.25).contains(&length) && rms < 1.0, "pelvis width {length} m, RMS {rms} %");
    assert_eq!(csv.lines().count(), 26, "14 rods and the 11 origin-to-point distances of the multibody elements that no rod measures");
    assert!(dir.path().join("member_lengths.svg").exists());
    let consistent = motus_io::table::read_table(&dir.path().join("points_consistent.trc")).unwrap();
    let length = |t: &motus_io::table::Table, row: usize, a: &str, b: &str| {
        let (ca, cb) = (t.column(&format!("{a}.x")).unwrap(), t.column(&format!("{b}.x")).unwrap());
        (0..3).map(|k| (t.row(row)[ca + k] - t.row(row)[cb + k]).powi(2)).sum::<f64>().sqrt()
    };
    let first = length(&consistent, 0, "RHipP", "RKneeP");
    for r in [10, 75, 140] {
        assert!((length(&consistent, r, "RHipP", "RKneeP") - first).abs() < 1e-6, "the consistent thigh keeps its length");
    }
    assert!(std::fs::read_to_string(dir.path().join("summary.txt")).unwrap().contains("consistent model: 151 frames projected onto 14 rods"));
    let angles = motus_io::table::read_table(&dir.path().join("angles.sto")).unwrap();
    assert_eq!(angles.labels, ["RKneeFlexion", "LKneeFlexion", "RHipFlexion", "LHipFlexion"]);
    let knee = angles.column_values(0);
    let (lo, hi) = knee.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(*x), b.max(*x)));
    assert!(lo > -10.0 && hi < 90.0 && hi - lo > 20.0, "knee flexion over a gait cycle: {lo:.1}° to {hi:.1}°");
    // The point model's angles follow OpenSim's IK of the same trial (OutputReference motion).
    let ik = motus_io::table::read_table(&root.join("tests/data/opensim/subject01_walk1_ik.mot")).unwrap();
    for (ours, theirs, sign) in [("RKneeFlexion", "knee_angle_r", -1.0), ("LKneeFlexion", "knee_angle_l", -1.0), ("RHipFlexion", "hip_flexion_r", 1.0), ("LHipFlexion", "hip_flexion_l", 1.0)] {
        let a = motus_signal::resample_linear(&angles.time, &angles.column_values(angles.column(ours).unwrap()), &ik.time);
        let b: Vec<f64> = ik.column_values(ik.column(theirs).unwrap()).iter().map(|x| sign * x).collect();
        let r = motus_signal::pearson(&a, &b).unwrap().r;
        assert!(r > 0.9, "{ours} against OpenSim's {theirs}: r = {r}");
    }
    std::fs::write(dir.path().join("bad.rhai"), "point(\"A\", R_ASIS);\npoint(\"B\", R_ASSIS);\n").unwrap();
    let o = compamm(&dir.path().join("bad.rhai"), &root.join("tests/data/opensim/subject01_walk1.trc"), &[], &dir.path().join("bad_out"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(err.contains("line 2") && err.contains("R_ASSIS") && err.contains("frame 1"), "{err}");
    assert!(!dir.path().join("bad_out").exists());
}

/// The COMPAMM paper figure 9 on real data: the total external force of the inverse dynamics, driven
/// by the markers of Gait2354 subject01_walk1 (72.6 kg, the mass of OpenSim's scaled model),
/// against the two force plates of the trial.
#[test]
fn gait2354_ground_reaction_follows_the_force_plates() {
    let root = root();
    let dir = tempfile::tempdir().unwrap();
    let o = with_plates("gait2354_markers.rhai", &root.join("tests/data/opensim/subject01_walk1.trc"), &[], dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.path().join("grf_comparison.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv.lines().skip(1).map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 151);
    let (measured, computed): (Vec<f64>, Vec<f64>) = rows.iter().map(|r| (r[1], r[2])).unzip();
    let r = motus_signal::pearson(&measured, &computed).unwrap().r;
    let rms = motus_signal::rms_error(&measured, &computed);
    assert!(r >= 0.9, "vertical ground reaction r = {r}");
    assert!(rms < 40.0, "RMS error {rms} N");
    let mean = computed.iter().sum::<f64>() / computed.len() as f64;
    assert!((mean / (72.6 * 9.81) - 1.0).abs() < 0.03, "mean vertical force {mean} N against the weight");
    assert!(dir.path().join("grf_comparison.svg").exists());
    let summary = std::fs::read_to_string(dir.path().join("summary.txt")).unwrap();
    assert!(summary.contains("vertical r = ") && summary.contains("21 driven degrees of freedom"), "{summary}");
    let efforts = motus_io::table::read_table(&dir.path().join("motor_efforts.sto")).unwrap();
    assert_eq!(efforts.ncols(), 15);
    assert!(efforts.column("RKnee_moment").is_some() && efforts.column("LHip.1_moment").is_some());
    let ground = motus_io::table::read_table(&dir.path().join("ground_reaction.sto")).unwrap();
    let momentum = motus_io::table::read_table(&dir.path().join("momentum.sto")).unwrap();
    // The ground reaction is the rate of the linear momentum plus the weight (central differences).
    let (ly, fy) = (momentum.column_values(momentum.column("linear_y").unwrap()), ground.column_values(ground.column("ground_force_vy").unwrap()));
    let dt = momentum.time[1] - momentum.time[0];
    for k in (10..140).step_by(13) {
        let rate = (ly[k + 1] - ly[k - 1]) / (2.0 * dt) + 72.6 * 9.81;
        assert!((rate - fy[k]).abs() < 0.05 * fy[k], "frame {k}: dL/dt + mg = {rate} N, ground {} N", fy[k]);
    }
    for name in ["motor_efforts.svg", "energy.svg"] {
        let svg = std::fs::read_to_string(dir.path().join(name)).unwrap();
        assert!(svg.starts_with("<svg") && svg.matches("<polyline").count() >= 12, "{name}");
    }
    for name in ["energy.sto", "joint_reactions.sto", "nc_angles.sto", "nc_points.trc"] {
        assert!(motus_io::table::read_table(&dir.path().join(name)).unwrap().nrows() == 151, "{name}");
    }
    // One naming of points: the simulated points keep the trial's marker names.
    let measured = motus_io::table::read_table(&dir.path().join("points.trc")).unwrap();
    let simulated = motus_io::table::read_table(&dir.path().join("nc_points.trc")).unwrap();
    assert!(simulated.labels.iter().any(|l| l == "R.Heel.x"));
    assert!(simulated.labels.iter().all(|l| measured.labels.contains(l)), "{:?}", simulated.labels);
}

#[test]
fn a_bad_joint_is_named_and_nothing_is_written() {
    let root = root();
    let dir = tempfile::tempdir().unwrap();
    let script = std::fs::read_to_string(root.join("examples/compamm/gait2354_markers.rhai")).unwrap().replace("revolute(\"RKnee\", \"RThigh\", \"RShank\", \"RKneeP\", \"RKneeAxisV\");", "revolute(\"RKnee\", \"RThigh\", \"RShank\", \"RAnkleP\", \"RKneeAxisV\");");
    std::fs::write(dir.path().join("bad_joint.rhai"), script).unwrap();
    let o = compamm(&dir.path().join("bad_joint.rhai"), &root.join("tests/data/opensim/subject01_walk1.trc"), &[], &dir.path().join("out"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("joint 'RKnee'") && err.contains("RThigh") && err.contains("RAnkleP"), "{err}");
    assert!(!dir.path().join("out").exists(), "no partial output");
}

/// The shipped 32-element whole-body model (22 primary points, 28 revolute and 3 Cardan
/// joints, floating pelvis) on the same trial.
#[test]
fn whole_body_32_element_model_runs_the_trial() {
    let root = root();
    let dir = tempfile::tempdir().unwrap();
    let o = with_plates("whole_body_32.rhai", &root.join("tests/data/opensim/subject01_walk1.trc"), &[], dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary = std::fs::read_to_string(dir.path().join("summary.txt")).unwrap();
    assert!(summary.contains("multibody: 32 elements, 31 joints, 40 driven degrees of freedom"), "{summary}");
    let csv = std::fs::read_to_string(dir.path().join("grf_comparison.csv")).unwrap();
    let (measured, computed): (Vec<f64>, Vec<f64>) = csv.lines().skip(1).map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect::<Vec<_>>()).map(|r| (r[1], r[2])).unzip();
    let r = motus_signal::pearson(&measured, &computed).unwrap().r;
    assert!(r >= 0.9, "vertical ground reaction r = {r}");
    let lengths = std::fs::read_to_string(dir.path().join("member_lengths.csv")).unwrap();
    let shank = lengths.lines().find(|l| l.starts_with("RShankExt RKneeP-RAnkleP,")).unwrap_or_else(|| panic!("the multibody elements' member lengths:\n{lengths}"));
    let length: f64 = shank.split(',').nth(1).unwrap().parse().unwrap();
    assert!((0.3..0.6).contains(&length), "shank {length} m");
    let efforts = motus_io::table::read_table(&dir.path().join("motor_efforts.sto")).unwrap();
    assert_eq!(efforts.ncols(), 34, "28 revolute angles and 3 Cardan pairs");
    assert!(efforts.data.iter().all(|x| x.is_finite()));
}

/// With the force plates applied to the feet, the natural-coordinate inverse dynamics of the
/// marker model gives joint torques like OpenSim's inverse dynamics of the same trial (its
/// OutputReference, a different model: Gait2354 scaled and fitted by IK), and the floating
/// base is left a small residual.
#[test]
fn force_plates_on_the_feet_give_opensim_like_joint_torques() {
    let root = root();
    let dir = tempfile::tempdir().unwrap();
    let o = with_plates("gait2354_markers.rhai", &root.join("tests/data/opensim/subject01_walk1.trc"), &["--apply-grf", "ground_force_v=RFoot,1_ground_force_v=LFoot"], dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary = std::fs::read_to_string(dir.path().join("summary.txt")).unwrap();
    let line = summary.lines().find(|l| l.contains("force plates applied")).unwrap_or_else(|| panic!("{summary}"));
    let percent: f64 = line.split('(').nth(1).and_then(|s| s.split(' ').next()).and_then(|x| x.parse().ok()).unwrap_or_else(|| panic!("{summary}"));
    assert!(percent < 8.0, "residual force {percent} % of the weight\n{summary}");
    let ours = motus_io::table::read_table(&dir.path().join("motor_efforts.sto")).unwrap();
    let opensim = motus_io::table::read_table(&root.join("tests/data/opensim/gait2354_walk1_id_reference.sto")).unwrap();
    for (a, b, least) in [("RAnkle.1_moment", "ankle_angle_r_moment", 0.98), ("LAnkle.1_moment", "ankle_angle_l_moment", 0.98), ("RKnee_moment", "knee_angle_r_moment", 0.8), ("LKnee_moment", "knee_angle_l_moment", 0.8), ("RHip.1_moment", "hip_flexion_r_moment", 0.75), ("LHip.1_moment", "hip_flexion_l_moment", 0.75)] {
        let x = motus_signal::resample_linear(&ours.time, &ours.column_values(ours.column(a).unwrap()), &opensim.time);
        let y = opensim.column_values(opensim.column(b).unwrap());
        let r = motus_signal::pearson(&x, &y).unwrap().r;
        assert!(r.abs() >= least, "{a} against OpenSim's {b}: r = {r}");
    }
}

/// subject01_walk1 with `marker` blank in the data rows `rows` (0-based), written in `dir`.
fn blank_marker(dir: &Path, marker: &str, rows: std::ops::Range<usize>) -> PathBuf {
    blank_markers(dir, &[(marker, rows)])
}

/// subject01_walk1 with each marker blank in its data rows (0-based), written in `dir`.
fn blank_markers(dir: &Path, gaps: &[(&str, std::ops::Range<usize>)]) -> PathBuf {
    let text = std::fs::read_to_string(root().join("tests/data/opensim/subject01_walk1.trc")).unwrap();
    let mut lines: Vec<String> = text.split('\n').map(String::from).collect();
    let header: Vec<String> = lines[3].split('\t').map(String::from).collect();
    let first_data = lines.iter().position(|l| l.starts_with("1\t")).unwrap();
    for (marker, rows) in gaps {
        let column = header.iter().position(|h| h == marker).unwrap();
        for r in rows.clone() {
            let mut f: Vec<&str> = lines[first_data + r].split('\t').collect();
            f[column..column + 3].iter_mut().for_each(|x| *x = "");
            lines[first_data + r] = f.join("\t");
        }
    }
    let path = dir.join(format!("{}_{}.trc", gaps[0].0, gaps[0].1.start));
    std::fs::write(&path, lines.join("\n")).unwrap();
    path
}

/// Occluded markers (blank in the .trc for 7 frames): the seen runs are filtered, the frames
/// without the foot are solved with the points they have, and every output stays finite.
#[test]
fn occluded_markers_are_bridged() {
    let dir = tempfile::tempdir().unwrap();
    let o = with_plates("gait2354_markers.rhai", &blank_marker(dir.path(), "R.Heel", 50..57), &[], &dir.path().join("out"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let points = motus_io::table::read_table(&dir.path().join("out/points.trc")).unwrap();
    let c = points.column("R.Heel.x").unwrap();
    assert!(points.row(52)[c].is_nan() && points.row(40)[c].is_finite(), "the gap stays a gap in points.trc");
    for name in ["motor_efforts.sto", "ground_reaction.sto", "nc_points.trc"] {
        let t = motus_io::table::read_table(&dir.path().join("out").join(name)).unwrap();
        assert!(t.data.iter().all(|x| x.is_finite()), "{name}");
    }
    let csv = std::fs::read_to_string(dir.path().join("out/grf_comparison.csv")).unwrap();
    let (measured, computed): (Vec<f64>, Vec<f64>) = csv.lines().skip(1).map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect::<Vec<_>>()).map(|r| (r[1], r[2])).unzip();
    assert!(motus_signal::pearson(&measured, &computed).unwrap().r >= 0.9);
}

/// The heel marker lost for 16 frames, at heel strike, mid-stance and in swing: each frame
/// is solved with the points it has (the knee angle from the toe marker through the foot),
/// the foot's rotations that the toe alone does not fix are interpolated, the summary says
/// which, and the vertical ground reaction's correlation with the plates moves by less than
/// 0.003 (it moved by up to 832 N when every degree of freedom was interpolated).
#[test]
fn a_lost_heel_marker_barely_changes_the_ground_reaction() {
    let dir = tempfile::tempdir().unwrap();
    let full = with_plates("gait2354_markers.rhai", &root().join("tests/data/opensim/subject01_walk1.trc"), &[], &dir.path().join("full"));
    assert!(full.status.success());
    let summary = |out: &Path| std::fs::read_to_string(out.join("summary.txt")).unwrap();
    let r_full = summary_number(&summary(&dir.path().join("full")), "vertical r");
    let angles_full = motus_io::table::read_table(&dir.path().join("full/nc_angles.sto")).unwrap();
    for start in [10usize, 50, 90] {
        let out = dir.path().join(format!("gap{start}"));
        let o = with_plates("gait2354_markers.rhai", &blank_marker(dir.path(), "R.Heel", start..start + 16), &[], &out);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = summary(&out);
        let r = summary_number(&text, "vertical r");
        assert!((r - r_full).abs() < 0.003, "gap at frame {}: r {r} against {r_full}", start + 1);
        let frames = format!("frames {}–{}", start + 1, start + 16);
        assert!(text.contains(&format!("gaps in the measured points: R.Heel {frames} (16 frames)")), "{text}");
        assert!(text.contains(&format!("{frames}: RKnee solved by least squares over the points present")), "{text}");
        assert!(text.contains(&format!("{frames}: RAnkle.1, RAnkle.2 interpolated by the splines")), "{text}");
        let angles = motus_io::table::read_table(&out.join("nc_angles.sto")).unwrap();
        let knee = angles.column("RKnee").unwrap();
        let rms = ((start..start + 16).map(|k| (angles.row(k)[knee] - angles_full.row(k)[knee]).powi(2)).sum::<f64>() / 16.0).sqrt();
        assert!(rms < 2.0, "gap at frame {}: knee angle RMS {rms}° from the complete trial", start + 1);
    }
    // Overlapping gaps of two foot markers: each run of frames with the same markers seen is
    // solved on its own (the knee from the toe while only the heel is lost).
    let out = dir.path().join("overlap");
    let o = with_plates("gait2354_markers.rhai", &blank_markers(dir.path(), &[("R.Heel", 40..56), ("R.Toe.Tip", 50..66)]), &[], &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = summary(&out);
    assert!(text.contains("frames 41–50: RKnee solved by least squares") && text.contains("frames 51–56: RKnee, RAnkle.1, RAnkle.2 interpolated") && text.contains("frames 57–66: RAnkle.1, RAnkle.2 interpolated"), "{text}");
    let r = summary_number(&text, "vertical r");
    assert!((r - r_full).abs() < 0.003, "overlapping gaps: r {r} against {r_full}");
}

/// `--step`: the kinematic simulation and inverse dynamics between the measured frames, from
/// the driving splines (5 ms here against the markers' 16.7 ms).
#[test]
fn a_finer_simulation_step_runs_between_frames() {
    let root = root();
    let dir = tempfile::tempdir().unwrap();
    let o = with_plates("gait2354_markers.rhai", &root.join("tests/data/opensim/subject01_walk1.trc"), &["--step", "0.005"], dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let efforts = motus_io::table::read_table(&dir.path().join("motor_efforts.sto")).unwrap();
    assert_eq!(efforts.nrows(), 501, "2.5 s every 5 ms");
    assert!((efforts.time[1] - efforts.time[0] - 0.005).abs() < 1e-12);
    let csv = std::fs::read_to_string(dir.path().join("grf_comparison.csv")).unwrap();
    let (measured, computed): (Vec<f64>, Vec<f64>) = csv.lines().skip(1).map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect::<Vec<_>>()).map(|r| (r[1], r[2])).unzip();
    assert_eq!(measured.len(), 501);
    assert!(motus_signal::pearson(&measured, &computed).unwrap().r >= 0.9);
    let o = compamm(&root.join("examples/compamm/gait2354_markers.rhai"), &root.join("tests/data/opensim/subject01_walk1.trc"), &["--step=0"], &dir.path().join("bad"));
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--step"));
}

/// The first number after `key` in the summary.
fn summary_number(summary: &str, key: &str) -> f64 {
    let at = summary.find(key).unwrap_or_else(|| panic!("no '{key}' in\n{summary}")) + key.len();
    summary[at..].trim_start_matches([' ', '=']).split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-')).next().unwrap().parse().unwrap()
}

/// How many frames the ground-reaction comparison used.
fn frames_compared(summary: &str) -> usize {
    let at = summary.find(" frames with the plates loaded beyond").unwrap_or_else(|| panic!("{summary}"));
    summary[..at].rsplit('(').next().unwrap().parse().unwrap()
}

/// The plates of subject01_walk1 edited: `edit(time, row)` changes a data row's values.
fn edited_plates(dir: &Path, name: &str, edit: impl Fn(f64, &mut [f64])) -> PathBuf {
    let text = std::fs::read_to_string(root().join("tests/data/opensim/subject01_walk1_grf.mot")).unwrap();
    let mut out = String::new();
    let mut data = false;
    for line in text.lines() {
        if data && !line.starts_with("time") {
            let mut v: Vec<f64> = line.split_whitespace().map(|x| x.parse().unwrap()).collect();
            let t = v[0];
            edit(t, &mut v[1..]);
            out += &v.iter().map(|x| x.to_string()).collect::<Vec<_>>().join("\t");
        } else {
            out += line;
        }
        out.push('\n');
        data |= line.trim() == "endheader";
    }
    let path = dir.join(name);
    std::fs::write(&path, out).unwrap();
    path
}

/// Plates recorded at 600 Hz with a 150 Hz, 80 N vibration on both vertical channels give the
/// comparison the clean plates give (they are filtered like the markers before comparing);
/// plates unloaded for the first 0.3 s (as in a flight phase) are left out of the statistics
/// and reported apart, their centres of pressure ignored; `--time-range` trims; every force
/// and moment component is compared.
#[test]
fn plates_are_filtered_and_unloaded_frames_left_out() {
    let root = root();
    let dir = tempfile::tempdir().unwrap();
    let trc = root.join("tests/data/opensim/subject01_walk1.trc");
    let script = root.join("examples/compamm/gait2354_markers.rhai");
    let run = |grf: &Path, extra: &[&str], out: &str| -> String {
        let mut args = vec!["--grf", grf.to_str().unwrap(), "--mass", "72.6"];
        args.extend(extra);
        let o = compamm(&script, &trc, &args, &dir.path().join(out));
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read_to_string(dir.path().join(out).join("summary.txt")).unwrap()
    };
    let clean = run(&root.join("tests/data/opensim/subject01_walk1_grf.mot"), &[], "clean");
    for key in ["force x r", "vertical r", "force z r", "moment about the lab origin x r", "moment about the lab origin y r", "moment about the lab origin z r"] {
        assert!(summary_number(&clean, key) > 0.9, "{key}\n{clean}");
    }
    let vibrating = edited_plates(dir.path(), "vibrating.mot", |t, v| {
        let hum = 80.0 * (2.0 * std::f64::consts::PI * 150.0 * t).sin();
        v[1] += hum;
        v[7] += hum;
    });
    let noisy = run(&vibrating, &[], "noisy");
    let (r_clean, r_noisy) = (summary_number(&clean, "vertical r"), summary_number(&noisy, "vertical r"));
    assert!((r_clean - r_noisy).abs() < 0.003, "vertical r {r_clean} clean, {r_noisy} with the vibration\n{noisy}");
    let flight = edited_plates(dir.path(), "flight.mot", |t, v| {
        if t < 0.3 {
            for c in [0, 1, 2, 6, 7, 8] {
                v[c] = 0.0;
            }
        }
    });
    let with_flight = run(&flight, &[], "flight");
    let compared = frames_compared(&with_flight);
    assert!((130..=136).contains(&compared), "frames compared: {compared} (151 less the 18 before 0.3 s, give or take the filter's edge)\n{with_flight}");
    assert!(with_flight.contains("frames with the plates unloaded (flight or off the plates, t = 0.000-"), "{with_flight}");
    // The subject stood on the plates then, so the report shows the model needing about its
    // weight where the edited plates carry nothing.
    assert!(summary_number(&with_flight, "the model's vertical force there averages") > 500.0, "{with_flight}");
    let trimmed = run(&root.join("tests/data/opensim/subject01_walk1_grf.mot"), &["--time-range", "0.5,2"], "trimmed");
    assert!(frames_compared(&trimmed) == 91 && trimmed.contains("window 0.5-2 s"), "{trimmed}");
    let o = compamm(&script, &trc, &["--grf", vibrating.to_str().unwrap(), "--time-range", "2,1"], &dir.path().join("bad"));
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("two increasing times"));
}

/// `--apply-grf` checks the feet: swapped plates are named in a warning (the summary was
/// identical before), a plate acts only while loaded beyond the contact threshold (no filtered
/// drift on a foot in the air), and the comparison table is the one the comparison mode writes.
#[test]
fn applied_plates_are_checked_against_the_feet() {
    let root = root();
    let dir = tempfile::tempdir().unwrap();
    let trc = root.join("tests/data/opensim/subject01_walk1.trc");
    let summary = |out: &str| std::fs::read_to_string(dir.path().join(out).join("summary.txt")).unwrap();
    let o = with_plates("gait2354_markers.rhai", &trc, &["--apply-grf", "ground_force_v=RFoot,1_ground_force_v=LFoot"], &dir.path().join("right"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let right = summary("right");
    assert!(right.contains("plate ground_force_v under RFoot") && right.contains("plate 1_ground_force_v under LFoot") && !right.contains("warning"), "{right}");
    let o = with_plates("gait2354_markers.rhai", &trc, &["--apply-grf", "ground_force_v=LFoot,1_ground_force_v=RFoot"], &dir.path().join("swapped"));
    assert!(o.status.success());
    let swapped = summary("swapped");
    assert!(swapped.contains("warning: plate ground_force_v's centre of pressure lies under RFoot") && swapped.contains("are the feet swapped?"), "{swapped}");
    let o = with_plates("gait2354_markers.rhai", &trc, &[], &dir.path().join("compared"));
    assert!(o.status.success());
    let vertical = |s: &str| summary_number(s, "vertical r");
    assert_eq!(vertical(&right), vertical(&summary("compared")), "the same comparison in both modes");
    // Plates zeroed for the first 0.3 s: while unloaded they apply nothing, so the base's
    // residual there is the whole external force of the comparison mode.
    let flight = edited_plates(dir.path(), "flight.mot", |t, v| {
        if t < 0.3 {
            for c in [0, 1, 2, 6, 7, 8] {
                v[c] = 0.0;
            }
        }
    });
    let run = |args: &[&str], out: &str| {
        let mut all = vec!["--grf", flight.to_str().unwrap(), "--mass", "72.6"];
        all.extend(args);
        let o = compamm(&root.join("examples/compamm/gait2354_markers.rhai"), &trc, &all, &dir.path().join(out));
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        motus_io::table::read_table(&dir.path().join(out).join("ground_reaction.sto")).unwrap()
    };
    let applied = run(&["--apply-grf", "ground_force_v=RFoot,1_ground_force_v=LFoot"], "applied_flight");
    let total = run(&[], "total_flight");
    let c = applied.column("ground_force_vy").unwrap();
    for r in (0..applied.nrows()).filter(|&r| applied.time[r] < 0.2) {
        assert!((applied.row(r)[c] - total.row(r)[c]).abs() < 1e-6, "t = {}: the unloaded plates pushed {} N", applied.time[r], total.row(r)[c] - applied.row(r)[c]);
    }
}

/// A joint whose elements share more than the joint needs is refused, naming what they share:
/// the shipped model's old Cardan ankle (the foot held the shank's ankle vector, so the second
/// ankle angle was 0 in every frame). The fixed model's ankles turn about both axes.
#[test]
fn joints_that_shared_entities_lock_are_refused() {
    let root = root();
    let dir = tempfile::tempdir().unwrap();
    let trc = root.join("tests/data/opensim/subject01_walk1.trc");
    let script = std::fs::read_to_string(root.join("examples/compamm/whole_body_32.rhai")).unwrap();
    let hinge = script.replace(
        r#"element(side + "Foot", [side + "AnkleP", he, side + "MtpP"], [side + "FootLongV", side + "MtpV"]);"#,
        r#"element(side + "Foot", [side + "AnkleP", he, side + "MtpP"], [side + "FootLongV", side + "MtpV", side + "AnkleV"]);"#,
    );
    assert_ne!(hinge, script);
    std::fs::write(dir.path().join("hinge.rhai"), hinge).unwrap();
    let o = compamm(&dir.path().join("hinge.rhai"), &trc, &[], &dir.path().join("hinge"));
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("joint 'RAnkle': declared as a Cardan joint (2 rotations), but 'RShankExt' and 'RFoot' share vector 'RAnkleV'") && e.contains("0 in every frame"), "{e}");
    assert!(!dir.path().join("hinge").exists());
    let o = compamm(&root.join("examples/compamm/whole_body_32.rhai"), &trc, &["--mass", "72.6"], &dir.path().join("fixed"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let angles = motus_io::table::read_table(&dir.path().join("fixed/nc_angles.sto")).unwrap();
    for name in ["RAnkle.2", "LAnkle.2", "Throat.2"] {
        let v = angles.column_values(angles.column(name).unwrap());
        let range = v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min);
        assert!(range > 2.0, "{name} spans {range} degrees");
    }
}

/// An OpenSim ExternalLoads file maps the plates to the feet: the forces applied to calcn_r
/// and calcn_l, mapped to the script's feet, give exactly the torques of the column-prefix
/// form; a body left unmapped, a body the file does not name, and a force in a body's frame
/// are refused with the names and nothing written; swapped feet are warned about.
#[test]
fn external_loads_map_the_plates_to_the_feet() {
    let dir = tempfile::tempdir().unwrap();
    let trc = root().join("tests/data/opensim/subject01_walk1.trc");
    let xml = root().join("tests/data/opensim/subject01_walk1_grf.xml");
    let script = root().join("examples/compamm/gait2354_markers.rhai");
    let run = |extra: &[&str], out: &str| {
        let mut args = vec!["--mass", "72.6"];
        args.extend_from_slice(extra);
        compamm(&script, &trc, &args, &dir.path().join(out))
    };
    let by_columns = with_plates("gait2354_markers.rhai", &trc, &["--apply-grf", "ground_force_v=RFoot,1_ground_force_v=LFoot"], &dir.path().join("columns"));
    assert!(by_columns.status.success());
    let o = run(&["--external-loads", xml.to_str().unwrap(), "--apply-grf", "calcn_r=RFoot,calcn_l=LFoot"], "xml");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let torques = |out: &str| std::fs::read_to_string(dir.path().join(out).join("motor_efforts.sto")).unwrap();
    assert_eq!(torques("xml"), torques("columns"));
    let summary = std::fs::read_to_string(dir.path().join("xml/summary.txt")).unwrap();
    assert!(summary.contains("plate right under RFoot") && summary.contains("plate left under LFoot"), "{summary}");
    assert!(dir.path().join("xml/grf_comparison.csv").exists(), "the data file is compared with");
    let swapped = run(&["--external-loads", xml.to_str().unwrap(), "--apply-grf", "calcn_r=LFoot,calcn_l=RFoot"], "swapped");
    assert!(String::from_utf8_lossy(&swapped.stdout).contains("are the feet swapped?"));
    for (extra, expected) in [
        (vec!["--apply-grf", "calcn_r=RFoot"], "ExternalForce 'left' is applied to body 'calcn_l', which is not an element of the script; map it with --apply-grf calcn_l=ELEMENT (elements: Pelvis"),
        (vec!["--apply-grf", "calcn_r=RFoot,calcn_l=LFoot,toes_r=RFoot"], "no force of"),
        (vec!["--apply-grf", "calcn_r=RFoot,calcn_l=Left"], "not an element of the script"),
    ] {
        let mut args = vec!["--external-loads", xml.to_str().unwrap()];
        args.extend(extra);
        let o = run(&args, "bad");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(expected), "{err}");
        assert!(!dir.path().join("bad").exists(), "nothing written");
    }
    let in_body = dir.path().join("in_body.xml");
    std::fs::write(&in_body, std::fs::read_to_string(&xml).unwrap().replacen("<force_expressed_in_body> ground", "<force_expressed_in_body> calcn_r", 1).replace("<datafile> subject01_walk1_grf.mot", &format!("<datafile> {}", root().join("tests/data/opensim/subject01_walk1_grf.mot").display()))).unwrap();
    let o = run(&["--external-loads", in_body.to_str().unwrap(), "--apply-grf", "calcn_r=RFoot,calcn_l=LFoot"], "bad");
    assert!(String::from_utf8_lossy(&o.stderr).contains("ExternalForce 'right' gives its force in body 'calcn_r'; the plates must be expressed in ground"));
}

/// The member-length report is on the raw trajectories (the COMPAMM paper figure 11): the
/// same whatever the filter.
#[test]
fn member_lengths_are_reported_on_the_raw_trajectories() {
    let dir = tempfile::tempdir().unwrap();
    let script = root().join("examples/compamm/whole_body_32.rhai");
    let trc = root().join("tests/data/opensim/subject01_walk1.trc");
    let report = |cutoff: &str, out: &str| {
        let o = compamm(&script, &trc, &["--cutoff-hz", cutoff, "--mass", "72.6"], &dir.path().join(out));
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read_to_string(dir.path().join(out).join("member_lengths.csv")).unwrap()
    };
    let (filtered, unfiltered) = (report("6", "six"), report("0", "none"));
    assert_eq!(filtered, unfiltered);
    let summary = std::fs::read_to_string(dir.path().join("six/summary.txt")).unwrap();
    assert!(summary.contains("member lengths on the raw (unfiltered) trajectories"), "{summary}");
}

/// Static calibration on OpenSim's static trial of the same subject: the knee and ankle
/// centres (epicondyle and malleolus midpoints) rebuilt from the segments' marker triads.
/// On the static trial itself they stay within 3 mm RMS (8 mm at most) of the midpoints of
/// the markers they replace; on the walk, where those markers are absent, the whole-body model
/// follows the plates better than with the guessed centres.
#[test]
fn a_static_trial_calibrates_the_joint_centres() {
    let dir = tempfile::tempdir().unwrap();
    let root = root();
    let script = root.join("examples/compamm/gait2354_calibrated.rhai");
    let static_trc = root.join("tests/data/opensim/scale/subject01_static.trc");
    let o = compamm(&script, &static_trc, &["--mass", "72.6"], &dir.path().join("static"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let points = motus_io::table::read_table(&dir.path().join("static/points.trc")).unwrap();
    let at = |r: usize, n: &str| {
        let c = points.column(&format!("{n}.x")).unwrap();
        nalgebra::Vector3::new(points.row(r)[c], points.row(r)[c + 1], points.row(r)[c + 2])
    };
    for (centre, lat, med) in [("RKneeP", "R.Knee.Lat", "R.Knee.Med"), ("LKneeP", "L.Knee.Lat", "L.Knee.Med"), ("RAnkleP", "R.Ankle.Lat", "R.Ankle.Med"), ("LAnkleP", "L.Ankle.Lat", "L.Ankle.Med")] {
        let gaps: Vec<f64> = (0..points.nrows()).map(|r| (at(r, centre) - (at(r, lat) + at(r, med)) / 2.0).norm()).collect();
        let rms = (gaps.iter().map(|g| g * g).sum::<f64>() / gaps.len() as f64).sqrt();
        let worst = gaps.iter().copied().fold(0.0, f64::max);
        assert!(rms < 0.003 && worst < 0.008, "{centre}: RMS {rms} m, largest {worst} m from the markers' midpoint");
    }
    let csv = std::fs::read_to_string(dir.path().join("static/calibration.csv")).unwrap();
    assert!(csv.starts_with("point,x_mm,y_mm,z_mm\nRKneeP,"), "{csv}");
    let walk = |name: &str, out: &str| {
        let o = with_plates(name, &root.join("tests/data/opensim/subject01_walk1.trc"), &[], &dir.path().join(out));
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read_to_string(dir.path().join(out).join("summary.txt")).unwrap()
    };
    let (calibrated, guessed) = (walk("gait2354_calibrated.rhai", "walk"), walk("gait2354_markers.rhai", "guessed"));
    assert!(calibrated.contains("static calibration on") && calibrated.contains("(300 frames averaged): 4 points"), "{calibrated}");
    let (r, r0) = (summary_number(&calibrated, "vertical r"), summary_number(&guessed, "vertical r"));
    assert!(r > r0 && r >= 0.98, "vertical r {r} calibrated, {r0} guessed");
    let without = std::fs::read_to_string(&script).unwrap().replace("static_trial(", "// static_trial(");
    std::fs::write(dir.path().join("no_static.rhai"), without).unwrap();
    let o = compamm(&dir.path().join("no_static.rhai"), &root.join("tests/data/opensim/subject01_walk1.trc"), &[], &dir.path().join("bad"));
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("calibrates points with calibrate(...) but no static trial is given: --static FILE"));
    let o = compamm(&dir.path().join("no_static.rhai"), &root.join("tests/data/opensim/subject01_walk1.trc"), &["--static", root.join("tests/data/opensim/subject01_walk1.trc").to_str().unwrap()], &dir.path().join("bad"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("on the static trial") && err.contains("no variable or marker 'R_Knee_Lat'"), "{err}");
    assert!(!dir.path().join("bad").exists());
}

/// `--rename` lets a script read another marker set: the trial with its heel markers renamed
/// (as another lab names them) gives the same results once renamed back; a name the trial
/// lacks is refused with the list of its markers.
#[test]
fn markers_are_renamed_for_the_script() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join("tests/data/opensim/subject01_walk1.trc")).unwrap();
    let renamed = dir.path().join("other_lab.trc");
    std::fs::write(&renamed, text.replacen("\tR.Heel\t", "\tRHEE\t", 1).replacen("\tL.Heel\t", "\tLHEE\t", 1)).unwrap();
    let script = root().join("examples/compamm/gait2354_markers.rhai");
    let o = compamm(&script, &renamed, &["--rename", "RHEE=R.Heel,LHEE=L.Heel"], &dir.path().join("renamed"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = compamm(&script, &root().join("tests/data/opensim/subject01_walk1.trc"), &[], &dir.path().join("original"));
    assert!(o.status.success());
    for name in ["motor_efforts.sto", "points.trc"] {
        // The .trc header names its source file; everything after it must be equal.
        let body = |out: &str| std::fs::read_to_string(dir.path().join(out).join(name)).unwrap().split_once('\n').unwrap().1.to_string();
        assert!(body("renamed") == body("original"), "{name} differs");
    }
    let o = compamm(&script, &renamed, &["--rename", "RHEL=R.Heel"], &dir.path().join("bad"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("--rename RHEL=R.Heel: the trial has no marker 'RHEL' (markers: R.ASIS"), "{err}");
}
