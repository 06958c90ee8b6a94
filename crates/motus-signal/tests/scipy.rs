//! Butterworth designs, steady-state initial conditions, zero-phase filtering and Pearson
//! correlation against SciPy goldens (tools/oracle/scipy_signal.py).

use motus_signal::{pearson, Band, Filter};
use serde_json::Value;

fn golden() -> Value {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/golden/scipy_signal.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn list(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn butterworth_and_filtfilt_match_scipy() {
    for d in golden()["designs"].as_array().unwrap() {
        let c = list(&d["cutoff"]);
        let band = match d["band"].as_str().unwrap() {
            "low" => Band::LowPass(c[0]),
            "high" => Band::HighPass(c[0]),
            _ => Band::BandPass(c[0], c[1]),
        };
        let f = Filter::butterworth(d["order"].as_u64().unwrap() as usize, band, d["fs"].as_f64().unwrap()).unwrap();
        let (b, a) = (list(&d["b"]), list(&d["a"]));
        let scale = b.iter().chain(&a).fold(0.0f64, |m, x| m.max(x.abs()));
        let coeff = f.b.iter().zip(&b).chain(f.a.iter().zip(&a)).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / scale;
        let zg = list(&d["zi"]);
        let zscale = zg.iter().fold(1.0f64, |m, x| m.max(x.abs()));
        let zi = f.initial_state().iter().zip(&zg).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / zscale;
        let x = list(&d["x"]);
        let xscale = x.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let y = f.filtfilt(&x).unwrap();
        let out = y.iter().zip(list(&d["filtfilt"])).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / xscale;
        eprintln!("{band:?} order {}: coefficients {coeff:.1e}, zi {zi:.1e}, filtfilt {out:.1e} (relative)", d["order"]);
        assert_eq!((f.b.len(), f.a.len()), (b.len(), a.len()));
        // Direct-form filters of high order amplify rounding: the 8th-order case agrees to
        // ~1e-8, the others to ~1e-12.
        assert!(coeff < 1e-12 && zi < 1e-7 && out < 1e-7, "{band:?}: {coeff} {zi} {out}");
    }
}

#[test]
fn pearson_matches_scipy() {
    for c in golden()["correlations"].as_array().unwrap() {
        let r = pearson(&list(&c["x"]), &list(&c["y"])).unwrap();
        assert!((r.r - c["r"].as_f64().unwrap()).abs() < 1e-12, "r {} vs {}", r.r, c["r"]);
        let p = c["p"].as_f64().unwrap();
        assert!((r.p - p).abs() < 1e-10 * p.max(1e-3), "p {} vs {p}", r.p);
    }
}
