//! Natural quintic splines against SciPy, and OpenSim's coordinate conditioning (padding,
//! third-order forward-backward low-pass, degree-5 GCV splines at zero error variance) against
//! OpenSim 4.6 (`tools/oracle/quintic_splines.py`, `tools/oracle/opensim_id_tool.py`).

use motus_signal::{opensim_lowpass, QuinticSpline};
use serde_json::Value;

fn golden(name: &str) -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/golden/").to_string() + name;
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn column(path: &str, name: &str) -> (Vec<f64>, Vec<f64>) {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../").to_string() + path).unwrap();
    let mut lines = text.lines().skip_while(|l| l.trim() != "endheader").skip(1);
    let header: Vec<&str> = lines.next().unwrap().split('\t').map(str::trim).collect();
    let j = header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<f64>> = lines.filter(|l| !l.trim().is_empty()).map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect()).collect();
    (rows.iter().map(|r| r[0]).collect(), rows.iter().map(|r| r[j]).collect())
}

#[test]
fn quintic_spline_matches_scipy() {
    for set in golden("quintic_splines.json")["sets"].as_array().unwrap() {
        let s = QuinticSpline::natural(&floats(&set["x"]), &floats(&set["y"])).unwrap();
        let scale = floats(&set["y"]).iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut worst = [0.0f64; 3];
        for (t, f) in floats(&set["at"]).iter().zip(set["f"].as_array().unwrap()) {
            let (v, d, dd) = s.eval(*t);
            let f = floats(f);
            for (k, (a, b)) in [v, d, dd].iter().zip(&f).enumerate() {
                worst[k] = worst[k].max((a - b).abs() / (scale * (1.0 + b.abs() / scale)));
            }
        }
        assert!(worst[0] < 1e-11 && worst[1] < 1e-9 && worst[2] < 1e-7, "{}: {worst:?}", set["name"]);
    }
}

#[test]
fn interpolates_and_reproduces_cubics() {
    let x: Vec<f64> = (0..12).map(|i| (i as f64).powf(1.3)).collect();
    let y: Vec<f64> = x.iter().map(|t| 1.0 - 2.0 * t + 0.5 * t * t).collect();
    let s = QuinticSpline::natural(&x, &y).unwrap();
    for (t, v) in x.iter().zip(&y) {
        assert!((s.eval(*t).0 - v).abs() < 1e-10);
    }
    let (v, d, dd) = s.eval(3.3);
    assert!((v - (1.0 - 6.6 + 0.5 * 3.3 * 3.3)).abs() < 1e-9 && (d - (-2.0 + 3.3)).abs() < 1e-9 && (dd - 1.0).abs() < 1e-8);
    assert!(QuinticSpline::natural(&[0.0, 1.0], &[0.0, 1.0]).is_err());
    assert!(QuinticSpline::natural(&[0.0, 1.0, 1.0], &[0.0, 1.0, 2.0]).is_err());
    assert!(QuinticSpline::natural(&[0.0, f64::NAN, 1.0], &[0.0, 1.0, 2.0]).is_err());
}

#[test]
fn coordinate_conditioning_matches_opensim() {
    for case in golden("opensim_coordinate_filter.json")["cases"].as_array().unwrap() {
        let motion = case["motion"].as_str().unwrap();
        assert_eq!(case["pad"].as_u64(), Some(36));
        let want_t = floats(&case["filtered_time"]);
        for (name, c) in case["columns"].as_object().unwrap() {
            let (t, y) = column(motion, name);
            let (ft, fy) = opensim_lowpass(&t, &[y], case["cutoff_hz"].as_f64().unwrap()).unwrap();
            let fy = &fy[0];
            assert_eq!(ft.len(), want_t.len(), "{motion} {name}");
            let dt = ft.iter().zip(&want_t).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            let want = floats(&c["filtered"]);
            let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let dy = fy.iter().zip(&want).fold(0.0f64, |m, (a, b)| m.max((a - b).abs())) / scale;
            assert!(dt < 1e-12 && dy < 1e-13, "{motion} {name}: time {dt:e}, value {dy:e} of {scale}");
            let s = QuinticSpline::natural(&ft, fy).unwrap();
            let mut worst = [0.0f64; 3];
            for (tt, f) in floats(&case["input_time"]).iter().zip(c["spline_at_input_times"].as_array().unwrap()) {
                let (v, d, dd) = s.eval(*tt);
                for (k, (a, b)) in [v, d, dd].iter().zip(floats(f)).enumerate() {
                    worst[k] = worst[k].max((a - b).abs());
                }
            }
            eprintln!("{motion} {name}: filter {dy:.1e}, spline value/d/dd {worst:?}");
            assert!(worst[0] < 1e-12 * scale && worst[1] < 1e-10 * scale && worst[2] < 1e-8 * scale, "{motion} {name}: {worst:?}");
        }
    }
}
