//! Time-series files against OpenSim 4.6's readers (tools/oracle/opensim_tables.py): labels,
//! times and values of `.trc` (converted to metres), `.mot` and `.sto` files; write/read
//! round trips in every format; malformed files fail with a line number.

use motus_io::table::{parse_storage, parse_trc, read_table, write_table, Table};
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
    let e = parse_trc("PathFileType\t4\nDataRate\tUnits\n60\tinches\nFrame#\tTime\tA\n\t\tX1\tY1\tZ1\n", Path::new("bad.trc")).unwrap_err().to_string();
    assert!(e.contains("bad.trc:3:") && e.contains("Units 'inches'"), "{e}");
    let e = parse_trc("nonsense", Path::new("bad.trc")).unwrap_err().to_string();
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
