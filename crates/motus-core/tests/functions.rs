//! Coordinate functions against peers: the Forsythe-Malcolm-Moler spline against OpenSim 4.6's
//! SimmSpline (every SimmSpline of the Gait2354 and Rajagopal models plus small sets), the
//! natural cubic spline against SciPy, values and two derivatives (golden file from
//! tools/oracle/opensim_functions.py); polynomial and multiplier against closed forms.

use motus_core::{FmmSpline, Function, NaturalCubicSpline};
use serde_json::Value;

#[test]
fn splines_match_opensim_and_scipy() {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/golden/opensim_functions.json");
    let golden: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let nums = |v: &Value| -> Vec<f64> { v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect() };
    let mut counted = [0usize; 2];
    for case in golden["cases"].as_array().unwrap() {
        let (x, y) = (nums(&case["x"]), nums(&case["y"]));
        let kind = case["kind"].as_str().unwrap();
        let f = match kind {
            "simm_spline" => Function::FmmSpline(FmmSpline::new(x.clone(), y.clone()).unwrap()),
            "natural_cubic_spline" => Function::NaturalCubicSpline(NaturalCubicSpline::new(x.clone(), y.clone()).unwrap()),
            other => panic!("unknown kind {other}"),
        };
        let scale = y.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for (at, expected) in nums(&case["at"]).iter().zip(case["value_d1_d2"].as_array().unwrap()) {
            let (v, d1, d2): (f64, f64, f64) = f.eval(*at);
            let e = nums(expected);
            let source = case["source"].as_str().unwrap();
            assert!((v - e[0]).abs() <= 1e-12 * scale, "{kind} {source} at {at}: value {v} vs {}", e[0]);
            assert!((d1 - e[1]).abs() <= 1e-10 * (scale + e[1].abs()), "{kind} {source} at {at}: d1 {d1} vs {}", e[1]);
            assert!((d2 - e[2]).abs() <= 1e-8 * (scale + e[2].abs()), "{kind} {source} at {at}: d2 {d2} vs {}", e[2]);
        }
        counted[usize::from(kind == "natural_cubic_spline")] += 1;
    }
    assert!(counted[0] >= 10 && counted[1] >= 10, "golden coverage {counted:?}");
}

#[test]
fn polynomial_and_multiplier_match_closed_forms() {
    let p = Function::Polynomial(vec![2.0, -1.0, 0.5, 3.0]);
    let m = Function::Multiplier { scale: -1.5, function: Box::new(p.clone()) };
    for x in [-2.0f64, -0.3, 0.0, 1.7] {
        let (v, d1, d2): (f64, f64, f64) = p.eval(x);
        assert!((v - (2.0 * x * x * x - x * x + 0.5 * x + 3.0)).abs() < 1e-12);
        assert!((d1 - (6.0 * x * x - 2.0 * x + 0.5)).abs() < 1e-12);
        assert!((d2 - (12.0 * x - 2.0)).abs() < 1e-12);
        let (mv, md1, md2): (f64, f64, f64) = m.eval(x);
        assert!((mv + 1.5 * v).abs() < 1e-12 && (md1 + 1.5 * d1).abs() < 1e-12 && (md2 + 1.5 * d2).abs() < 1e-12);
    }
}
