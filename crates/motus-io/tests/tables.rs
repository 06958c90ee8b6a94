//! Time-series files against OpenSim 4.6's readers (tools/oracle/opensim_tables.py): labels,
//! times and values of `.trc` (converted to metres), `.mot` and `.sto` files; write/read
//! round trips in every format; malformed files fail with a line number.

use motus_io::table::{parse_storage, parse_trc, read_table, write_table, Leniency, Table};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1.0)
}

#[test]
fn opensim_files_read_as_opensim_reads_them() {
    let golden: Value = serde_json::from_str(&std::fs::read_to_string(root().join("tests/golden/opensim_tables.json")).unwrap()).unwrap();
    for g in golden["files"].as_array().unwrap() {
        let name = g["file"].as_str().unwrap();
        let t = read_table(&root().join("tests/data/opensim").join(name)).unwrap_or_else(|e| panic!("{e}"));
        let labels: Vec<&str> = g["labels"].as_array().unwrap().iter().map(|l| l.as_str().unwrap()).collect();
        assert_eq!(t.labels, labels, "{name}: labels");
        assert_eq!(t.nrows(), g["nrows"].as_u64().unwrap() as usize, "{name}: rows");
        for (r, time) in g["time"].as_array().unwrap().iter().enumerate() {
            assert!(close(t.time[r], time.as_f64().unwrap(), 1e-12), "{name}: time[{r}]");
        }
        for c in 0..t.ncols() {
            let col = t.column_values(c);
            let sum: f64 = col.iter().filter(|x| !x.is_nan()).sum();
            let sq: f64 = col.iter().filter(|x| !x.is_nan()).map(|x| x * x).sum();
            let nans = col.iter().filter(|x| x.is_nan()).count();
            assert_eq!(nans as u64, g["nans"][c].as_u64().unwrap(), "{name}: NaN count of {}", t.labels[c]);
            assert!(close(sum, g["sums"][c].as_f64().unwrap(), 1e-12), "{name}: sum of {}", t.labels[c]);
            assert!(close(sq, g["squares"][c].as_f64().unwrap(), 1e-12), "{name}: squares of {}", t.labels[c]);
        }
        for (r, row) in g["rows"].as_object().unwrap() {
            let r: usize = r.parse().unwrap();
            for (c, v) in row.as_array().unwrap().iter().enumerate() {
                match v.as_f64() {
                    Some(v) => assert!(close(t.row(r)[c], v, 1e-14), "{name}: [{r}, {c}]"),
                    None => assert!(t.row(r)[c].is_nan()),
                }
            }
        }
        if let Some(d) = g["in_degrees"].as_str() {
            assert_eq!(t.in_degrees, Some(d == "yes"), "{name}: inDegrees");
        }
    }
}

#[test]
fn tables_round_trip_through_every_format() {
    let dir = tempfile::tempdir().unwrap();
    let trc = read_table(&root().join("tests/data/opensim/subject01_walk1.trc")).unwrap();
    let sto = read_table(&root().join("tests/data/opensim/subject01_walk1_ik.mot")).unwrap();
    for (t, ext) in [(&trc, "trc"), (&trc, "csv"), (&sto, "sto"), (&sto, "mot"), (&sto, "csv")] {
        let path = dir.path().join(format!("out.{ext}"));
        write_table(t, &path).unwrap();
        let back = read_table(&path).unwrap();
        assert_eq!(back.labels, t.labels, "{ext}");
        assert_eq!(back.nrows(), t.nrows());
        for (a, b) in back.data.iter().zip(&t.data) {
            assert!((a.is_nan() && b.is_nan()) || (a - b).abs() < 1e-9, "{ext}: {a} vs {b}");
        }
        if ext != "csv" && ext != "trc" {
            assert_eq!(back.in_degrees, t.in_degrees);
        }
    }
    let mut t = Table::new("made", vec!["a".into(), "b".into()]);
    t.push_row(0.0, &[1.0, f64::NAN]);
    t.push_row(0.5, &[2.0, 3.0]);
    let path = dir.path().join("made.sto");
    write_table(&t, &path).unwrap();
    let back = read_table(&path).unwrap();
    assert!(back.row(0)[1].is_nan() && back.row(1)[1] == 3.0);
}

#[test]
fn malformed_tables_name_the_line() {
    let p = Path::new("bad.mot");
    let e = parse_storage("name\nversion=1\nendheader\ntime\tq\n0\t1\n0.1\tx\n", p).unwrap_err().to_string();
    assert!(e.starts_with("bad.mot:6:") && e.contains("'x' is not a number"), "{e}");
    let e = parse_storage("name\nversion=1\nendheader\ntime\tq\n0\t1\t2\n", p).unwrap_err().to_string();
    assert!(e.contains("bad.mot:5:") && e.contains("expected 2 values"), "{e}");
    let e = parse_storage("no header here\n", p).unwrap_err().to_string();
    assert!(e.contains("endheader"), "{e}");
    let e = parse_storage("n\nendheader\nq\tr\n", p).unwrap_err().to_string();
    assert!(e.contains("first column must be 'time'"), "{e}");
    let e = parse_trc("PathFileType\t4\nDataRate\tUnits\n60\tinches\nFrame#\tTime\tA\n\t\tX1\tY1\tZ1\n", Path::new("bad.trc"), Leniency::Strict).unwrap_err().to_string();
    assert!(e.contains("bad.trc:3:") && e.contains("Units 'inches'"), "{e}");
    let e = parse_trc("nonsense", Path::new("bad.trc"), Leniency::Strict).unwrap_err().to_string();
    assert!(e.contains("not a .trc file"), "{e}");
    let text = std::fs::read_to_string(root().join("tests/data/opensim/subject01_walk1_ik.mot")).unwrap();
    for cut in (0..text.len()).step_by(text.len() / 50) {
        let _ = parse_storage(&text[..cut], p);
    }
}

#[test]
fn anc_emg_file_reads_with_its_channels_and_rate() {
    let t = read_table(&root().join("tests/data/opensim/emg_walk_raw.anc")).unwrap();
    assert_eq!(t.ncols(), 28);
    assert_eq!(&t.labels[18..21], ["SOL", "GAS", "TA"]);
    assert_eq!(t.meta("DataRate"), Some("2000"));
    assert_eq!(t.meta("Range.GAS"), Some("2500"));
    assert_eq!(t.meta("BitDepth"), Some("16"));
    let duration: f64 = t.meta("Duration(Sec.)").unwrap().parse().unwrap();
    assert!((t.time[t.nrows() - 1] - t.time[0] - duration).abs() < 1e-9, "rows span the header's duration");
    let rate = (t.nrows() - 1) as f64 / (t.time[t.nrows() - 1] - t.time[0]);
    assert!((rate - 2000.0).abs() < 1e-6);
    assert_eq!(t.row(0)[18], -197.0);
    let e = motus_io::table::parse_anc("File_Type:\tx\nName\tA\tB\nRate\t10\nRange\t1\t1\n", Path::new("bad.anc")).unwrap_err().to_string();
    assert!(e.contains("bad.anc:3:") && e.contains("2 channel names but 1 rates"), "{e}");
}

#[test]
fn external_loads_file_names_the_force_columns() {
    let spec = motus_io::setup::read_external_loads(&root().join("tests/data/opensim/subject01_walk1_grf.xml")).unwrap();
    assert_eq!(spec.forces.len(), 2);
    assert_eq!(spec.forces[0].applied_to_body, "calcn_r");
    assert_eq!(spec.forces[1].force_identifier, "1_ground_force_v");
    assert_eq!(spec.forces[1].point_identifier.as_deref(), Some("1_ground_force_p"));
    let grf = read_table(&spec.datafile).unwrap();
    for f in &spec.forces {
        for a in ["x", "y", "z"] {
            assert!(grf.column(&format!("{}{a}", f.force_identifier)).is_some(), "{}{a}", f.force_identifier);
            assert!(grf.column(&format!("{}{a}", f.point_identifier.as_ref().unwrap())).is_some());
            assert!(grf.column(&format!("{}{a}", f.torque_identifier.as_ref().unwrap())).is_some());
        }
    }
}

/// Every table the repository ships (and OpenSim's own, when ../shared/data is present)
/// reads under the strict rules.
#[test]
fn shipped_tables_read_strictly() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut dirs = vec![root.join("tests"), root.join("examples")];
    if root.join("../shared/data").is_dir() {
        dirs.push(root.join("../shared/data"));
    }
    let mut count = 0;
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).expect("readable folder").flatten() {
            let path = entry.path();
            if path.is_dir() {
                dirs.push(path);
            } else if path.extension().and_then(|e| e.to_str()).is_some_and(|e| matches!(e, "trc" | "sto" | "mot")) {
                read_table(&path).unwrap_or_else(|e| panic!("{e}"));
                count += 1;
            }
        }
    }
    assert!(count >= 20, "{count} tables read");
}

const TRC_HEAD: &str = "PathFileType\t4\t(X/Y/Z)\tt.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n100\t100\t3\t2\tmm\t100\t1\t3\nFrame#\tTime\tA\t\t\tB\t\t\n\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n\n";

fn trc(rows: &[&str]) -> String {
    format!("{TRC_HEAD}{}\n", rows.join("\n"))
}

fn trc_error(text: &str) -> String {
    parse_trc(text, Path::new("t.trc"), Leniency::Strict).expect_err("must be refused").to_string()
}

/// The strict `.trc` rules, each with the line it names (rows start at line 7).
#[test]
fn corrupt_marker_files_are_refused_naming_the_line() {
    let ok = ["1\t0.00\t1\t2\t3\t4\t5\t6", "2\t0.01\t1\t2\t3\t4\t5\t6", "3\t0.02\t1\t2\t3\t4\t5\t6"];
    let t = parse_trc(&trc(&ok), Path::new("t.trc"), Leniency::Strict).expect("valid");
    assert_eq!((t.nrows(), t.row(1)[2]), (3, 0.003));
    let cases: [(Vec<&str>, &[&str]); 7] = [
        (vec![ok[0], "2\t0.01\t1\t2\t3\t4\t5", ok[2]], &["t.trc:8", "5 of the 6 marker coordinates", "stops at B"]),
        (vec![ok[0], ok[1]], &["NumFrames is 3", "2 frames", "truncated"]),
        (vec![ok[0], "2\t0.01\t1\t2\tinf\t4\t5\t6", ok[2]], &["t.trc:8", "A.z", "'inf' is not a plausible value"]),
        (vec![ok[0], "2\t0.01\t1\t2\t1e308\t4\t5\t6", ok[2]], &["t.trc:8", "1e308"]),
        (vec![ok[0], "2\t0.00\t1\t2\t3\t4\t5\t6", ok[2]], &["t.trc:8", "time 0 repeats"]),
        (vec![ok[0], ok[2], ok[1]], &["t.trc:9", "time 0.01 goes back from the previous row's 0.02"]),
        (vec![ok[0], "2\t\t1\t2\t3\t4\t5\t6", ok[2]], &["t.trc:8", "time is missing"]),
    ];
    for (rows, needles) in cases {
        let e = trc_error(&trc(&rows));
        for n in needles {
            assert!(e.contains(n), "expected {n:?} in: {e}");
        }
    }
    let e = trc_error(&trc(&ok).replacen("\tB\t", "\tA\t", 1));
    assert!(e.contains("t.trc:4") && e.contains("marker name 'A' appears twice"), "{e}");
    let short = trc(&[ok[0], "2\t0.01\t1\t2\t3\t4\t5", ok[2]]);
    let t = parse_trc(&short, Path::new("t.trc"), Leniency::Lenient).expect("lenient reading pads the row");
    assert!(t.row(1)[5].is_nan() && t.row(1)[4] == 0.005);
    let t = parse_trc(&trc(&ok[..2]), Path::new("t.trc"), Leniency::Lenient).expect("lenient reading accepts a short file");
    assert_eq!(t.nrows(), 2);
}

/// Gaps: empty fields and NaN are missing samples (markers at the origin are kept for the
/// tools to report, see motus-analysis/tests/lost_markers.rs).
#[test]
fn lost_markers_are_missing_samples() {
    let rows = ["1\t0.00\t1\t2\t3\t4\t5\t6", "2\t0.01\t\t\t\t4\t5\t6", "3\t0.02\tNaN\tNaN\tNaN\t0\t5\t6"];
    let t = parse_trc(&trc(&rows), Path::new("t.trc"), Leniency::Strict).expect("valid");
    assert!(t.row(1)[..3].iter().all(|v| v.is_nan()), "empty fields");
    assert!(t.row(2)[..3].iter().all(|v| v.is_nan()), "NaN");
    assert_eq!(&t.row(2)[3..], &[0.0, 0.005, 0.006]);
}

#[test]
fn corrupt_storage_files_are_refused_naming_the_line() {
    let head = "walk\nversion=1\ninDegrees=yes\nendheader\ntime\tknee\thip\n";
    let e = parse_storage(&format!("{head}0\t1\t2\n0.01\t1e306\t2\n"), Path::new("m.mot")).unwrap_err().to_string();
    assert!(e.contains("m.mot:7") && e.contains("knee") && e.contains("1e306"), "{e}");
    let e = parse_storage(&format!("{head}0\t1\t2\n0\t1\t2\n"), Path::new("m.mot")).unwrap_err().to_string();
    assert!(e.contains("m.mot:7") && e.contains("repeats"), "{e}");
    let e = parse_storage(&format!("{head}0\t1\t2\n-0.01\t1\t2\n"), Path::new("m.mot")).unwrap_err().to_string();
    assert!(e.contains("m.mot:7") && e.contains("goes back"), "{e}");
    let e = parse_storage(&head.replace("hip", "knee"), Path::new("m.mot")).unwrap_err().to_string();
    assert!(e.contains("m.mot:5") && e.contains("column 'knee' appears twice"), "{e}");
}

/// Setups: an object type OpenSim does not know (a misspelled task or load) and a marker
/// weight that OpenSim's IK refuses are errors naming the line.
#[test]
fn setups_with_unknown_objects_or_bad_weights_are_refused() {
    let dir = tempfile::tempdir().expect("temp");
    let ik = std::fs::read_to_string(root().join("tests/data/opensim/gait10dof_Setup_IK.xml")).unwrap();
    let write = |name: &str, text: String| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let bad_task = ik.replacen("<IKMarkerTask name=\"Sternum\">", "<IKMarkerTsk name=\"Sternum\">", 1).replacen("</IKMarkerTask>", "</IKMarkerTsk>", 1);
    let e = motus_io::setup::read_ik_setup(&write("task.xml", bad_task)).unwrap_err().to_string();
    assert!(e.contains("task.xml:17") && e.contains("<IKMarkerTsk> is not a task type"), "{e}");
    for w in ["NaN", "-1", "inf"] {
        let e = motus_io::setup::read_ik_setup(&write("w.xml", ik.replacen("<weight>1</weight>", &format!("<weight>{w}</weight>"), 1))).unwrap_err().to_string();
        assert!(e.contains("w.xml:17") && e.contains("must be a finite number ≥ 0"), "{w}: {e}");
    }
    let grf = std::fs::read_to_string(root().join("tests/data/opensim/subject01_walk1_grf.xml")).unwrap();
    let e = motus_io::setup::read_external_loads(&write("grf.xml", grf.replacen("<ExternalForce name=\"right\">", "<ExternalFroce name=\"right\">", 1).replacen("</ExternalForce>", "</ExternalFroce>", 1)))
        .unwrap_err()
        .to_string();
    assert!(e.contains("grf.xml:5") && e.contains("<ExternalFroce> is not a load type"), "{e}");
}
