//! C3D files from three systems against ezc3d (tools/oracle/ezc3d_files.py): marker labels,
//! rates, frames and coordinates (metres here, millimetres there), invalid samples, analog
//! channels and force-platform geometry.

use motus_io::c3d::read_c3d;
use serde_json::Value;
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn f(x: &Value) -> f64 {
    x.as_f64().unwrap()
}

#[test]
fn c3d_files_read_as_ezc3d_reads_them() {
    let golden: Value = serde_json::from_str(&std::fs::read_to_string(root().join("tests/golden/ezc3d_files.json")).unwrap()).unwrap();
    for g in golden["files"].as_array().unwrap() {
        let name = g["file"].as_str().unwrap();
        let d = read_c3d(&root().join("tests/data/c3d").join(name)).unwrap_or_else(|e| panic!("{e}"));
        let m = &d.markers;
        let labels: Vec<&str> = g["point_labels"].as_array().unwrap().iter().map(|l| l.as_str().unwrap().trim()).collect();
        assert_eq!(m.markers(), labels, "{name}");
        assert_eq!(m.nrows(), g["frames"].as_u64().unwrap() as usize, "{name}: frames");
        assert_eq!(m.meta("OrigUnits"), Some(g["point_units"].as_str().unwrap()));
        let rate: f64 = m.meta("DataRate").unwrap().parse().unwrap();
        assert!((rate - f(&g["point_rate"])).abs() < 1e-6);
        let scale = 1e-3; // the three files are in millimetres
        let (mut worst, mut nans) = (0.0f64, 0usize);
        for (r, row) in g["point_rows"].as_object().unwrap() {
            let r: usize = r.parse().unwrap();
            for (c, v) in row.as_array().unwrap().iter().enumerate() {
                match v.as_f64() {
                    Some(v) => worst = worst.max((m.row(r)[c] - v * scale).abs()),
                    None => {
                        nans += 1;
                        assert!(m.row(r)[c].is_nan(), "{name}: [{r}, {c}] invalid in ezc3d");
                    }
                }
            }
        }
        for c in 0..m.ncols() {
            let col = m.column_values(c);
            assert_eq!(col.iter().filter(|x| x.is_nan()).count() as u64, g["point_nans"][c].as_u64().unwrap(), "{name}: NaNs in {}", m.labels[c]);
            let sum: f64 = col.iter().filter(|x| !x.is_nan()).sum();
            let g_sum = f(&g["point_sums"][c]) * scale;
            assert!((sum - g_sum).abs() < 1e-6 * g_sum.abs().max(1.0), "{name}: sum of {}: {sum} vs {g_sum}", m.labels[c]);
        }
        eprintln!("{name}: {} markers × {} frames, worst coordinate {worst:.1e} m, {nans} invalid samples checked", labels.len(), m.nrows());
        assert!(worst < 1e-6, "{name}: {worst}");
        if let Some(alabels) = g["analog_labels"].as_array() {
            let a = &d.analogs;
            let alabels: Vec<String> = alabels.iter().map(|l| l.as_str().unwrap().split_whitespace().collect::<Vec<_>>().join("_")).collect();
            assert_eq!(a.labels, alabels, "{name}: analog labels, with '_' for spaces (OpenSim's Storage splits on whitespace)");
            assert_eq!(a.nrows(), g["samples"].as_u64().unwrap() as usize);
            let mut worst = 0.0f64;
            for (r, row) in g["analog_rows"].as_object().unwrap() {
                let r: usize = r.parse().unwrap();
                for (c, v) in row.as_array().unwrap().iter().enumerate() {
                    worst = worst.max((a.row(r)[c] - f(v)).abs() / f(v).abs().max(1.0));
                }
            }
            for c in 0..a.ncols() {
                let sum: f64 = a.column_values(c).iter().sum();
                let g_sum = f(&g["analog_sums"][c]);
                assert!((sum - g_sum).abs() < 1e-6 * g_sum.abs().max(1.0), "{name}: analog sum of {}", a.labels[c]);
            }
            eprintln!("{name}: {} analog channels × {} samples, worst {worst:.1e} (relative)", a.ncols(), a.nrows());
            assert!(worst < 1e-6);
        }
        if let Some(fp) = g["force_platforms"].as_object() {
            assert_eq!(d.force_platforms.len() as u64, fp["used"].as_u64().unwrap());
            for (k, p) in d.force_platforms.iter().enumerate() {
                for c in 0..4 {
                    for x in 0..3 {
                        assert!((p.corners[c][x] - f(&fp["corners"][k][c][x]) * scale).abs() < 1e-9, "{name}: platform {k} corner {c}");
                    }
                }
                for x in 0..3 {
                    assert!((p.origin[x] - f(&fp["origin"][k][x]) * scale).abs() < 1e-9, "{name}: platform {k} origin");
                }
                let channels: Vec<usize> = fp["channels"][k].as_array().unwrap().iter().map(|c| c.as_f64().unwrap() as usize).collect();
                assert_eq!(p.channels[..channels.len().min(p.channels.len())], channels[..channels.len().min(p.channels.len())]);
            }
        }
    }
}

#[test]
fn corrupt_c3d_files_fail_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let good = std::fs::read(root().join("tests/data/c3d/Optotrak.c3d")).unwrap();
    for cut in [0, 10, 512, 1000, good.len() / 2] {
        let p = dir.path().join(format!("cut{cut}.c3d"));
        std::fs::write(&p, &good[..cut]).unwrap();
        let r = std::panic::catch_unwind(|| read_c3d(&p));
        assert!(r.is_ok(), "reading a truncated file must not panic (cut at {cut})");
    }
}

#[test]
fn mutated_c3d_bytes_never_panic() {
    let dir = tempfile::tempdir().unwrap();
    let good = std::fs::read(root().join("tests/data/c3d/Optotrak.c3d")).unwrap();
    let mut state = 99u64;
    let mut failures = 0;
    for k in 0..200 {
        let mut bytes = good.clone();
        for _ in 0..4 {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let at = (state >> 33) as usize % 4096.min(bytes.len());
            bytes[at] = (state >> 20) as u8;
        }
        let p = dir.path().join(format!("m{k}.c3d"));
        std::fs::write(&p, &bytes).unwrap();
        failures += read_c3d(&p).is_err() as usize;
    }
    eprintln!("{failures} of 200 mutated files rejected, none panicked");
}

#[test]
fn force_platform_wrenches_match_ezc3d() {
    let golden: Value = serde_json::from_str(&std::fs::read_to_string(root().join("tests/golden/ezc3d_files.json")).unwrap()).unwrap();
    let entry = golden["files"].as_array().unwrap().iter().find(|e| e["file"] == "Qualisys.c3d").unwrap();
    let path = root().join("tests/data/c3d/Qualisys.c3d");
    let data = motus_io::c3d::read_c3d(&path).unwrap();
    let grf = motus_io::c3d::ground_reactions(&data, &path, 20.0).unwrap();
    assert_eq!(grf.ncols(), 18);
    let samples: Vec<usize> = entry["platform_samples"].as_array().unwrap().iter().map(|s| s.as_u64().unwrap() as usize).collect();
    let (mut worst_f, mut worst_cop, mut worst_t, mut compared) = (0.0f64, 0.0f64, 0.0f64, 0);
    for (k, plate) in entry["platform_data"].as_array().unwrap().iter().enumerate() {
        assert_eq!(plate["units"][1], "Nmm");
        let col = |name: &str| grf.column(&format!("{}_{name}", k + 1)).unwrap();
        for (i, &s) in samples.iter().enumerate() {
            let fz = f(&plate["force"][i][2]);
            for a in 0..3 {
                let force = grf.row(s)[col(&format!("ground_force_v{}", ["x", "y", "z"][a]))];
                worst_f = worst_f.max((force - f(&plate["force"][i][a])).abs());
            }
            if fz.abs() < 20.0 {
                continue;
            }
            compared += 1;
            for a in 0..3 {
                let cop = grf.row(s)[col(&format!("ground_force_p{}", ["x", "y", "z"][a]))];
                worst_cop = worst_cop.max((cop - 1e-3 * f(&plate["center_of_pressure"][i][a])).abs());
                let tz = grf.row(s)[col(&format!("ground_torque_{}", ["x", "y", "z"][a]))];
                worst_t = worst_t.max((tz - 1e-3 * f(&plate["Tz"][i][a])).abs());
            }
        }
    }
    eprintln!("compared {compared}: force {worst_f:e} N, CoP {worst_cop:e} m, free moment {worst_t:e} N·m");
    assert!(compared > 50, "loaded samples compared: {compared}");
    assert!(worst_f < 1e-9 && worst_cop < 1e-12 && worst_t < 1e-9, "force {worst_f} N, CoP {worst_cop} m, free moment {worst_t} N·m");
}

/// Kistler (type 3, eight sensor channels) and type 1 (centre of pressure given) platforms
/// against ezc3d's force-platform module on synthetic files (tools/oracle/ezc3d_plate_types.py).
#[test]
fn kistler_and_type1_platforms_match_ezc3d() {
    let golden: Value = serde_json::from_str(&std::fs::read_to_string(root().join("tests/golden/ezc3d_plate_types.json")).unwrap()).unwrap();
    for (name, plate) in golden["files"].as_object().unwrap() {
        let path = root().join("tests/data/c3d").join(name);
        let data = motus_io::c3d::read_c3d(&path).unwrap();
        assert_eq!(data.force_platforms[0].plate_type as u64, plate["type"].as_u64().unwrap());
        let grf = motus_io::c3d::ground_reactions(&data, &path, 20.0).unwrap();
        assert_eq!(grf.nrows(), plate["force"].as_array().unwrap().len());
        let (mut worst_f, mut worst_cop, mut worst_t) = (0.0f64, 0.0f64, 0.0f64);
        for r in 0..grf.nrows() {
            let row = grf.row(r);
            for a in 0..3 {
                worst_f = worst_f.max((row[a] - f(&plate["force"][r][a])).abs());
                worst_cop = worst_cop.max((row[3 + a] - 1e-3 * f(&plate["center_of_pressure"][r][a])).abs());
                worst_t = worst_t.max((row[6 + a] - 1e-3 * f(&plate["Tz"][r][a])).abs());
            }
        }
        eprintln!("{name}: force {worst_f:.1e} N, CoP {worst_cop:.1e} m, free moment {worst_t:.1e} N·m");
        assert!(worst_f < 1e-9 && worst_cop < 1e-12 && worst_t < 1e-9, "{name}: force {worst_f} N, CoP {worst_cop} m, free moment {worst_t} N·m");
    }
}
