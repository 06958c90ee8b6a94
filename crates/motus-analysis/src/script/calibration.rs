//! Static calibration of anatomical points in marker triads. In a static trial the subject
//! wears extra markers (epicondyles, malleoli) from which a script computes joint centres;
//! `calibrate(name, point, a, b, c)` expresses each such point in the orthonormal frame of
//! three tracking markers of its segment (origin `a`, x towards `b`, z normal to the plane
//! of `a`, `b`, `c`), averaged over the static trial; in the movement trial, where the extra
//! markers are gone, it rebuilds the point from the same triad: `p = a + R ℓ`.

use nalgebra::{Matrix3, Vector3};

/// What `calibrate` does on this evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Mode {
    /// A first look at the script: `calibrate` returns its point, unknown names are NaN
    /// vectors, and `static_trial(...)` is noted.
    Probe,
    /// The static trial: `calibrate` records the point's local coordinates and returns it.
    Static,
    /// The movement trial: `calibrate` rebuilds the point from the triad.
    #[default]
    Dynamic,
}

/// The calibration state shared with the script engine.
#[derive(Debug, Clone, Default)]
pub struct Calibration {
    /// The current mode.
    pub mode: Mode,
    /// Local coordinates (m) by calibrated point, from the static trial.
    pub locals: Vec<(String, Vector3<f64>)>,
    /// Whether the script called `calibrate`.
    pub used: bool,
    /// The static trial the script names with `static_trial(...)`.
    pub static_trial: Option<String>,
}

/// The triad frame's rotation (columns: its axes in the lab), `None` when the markers are
/// (nearly) collinear or missing.
pub fn triad(a: Vector3<f64>, b: Vector3<f64>, c: Vector3<f64>) -> Option<Matrix3<f64>> {
    let x = (b - a).try_normalize(1e-9)?;
    let z = x.cross(&(c - a)).try_normalize(1e-9)?;
    Some(Matrix3::from_columns(&[x, z.cross(&x), z]))
}

impl Calibration {
    /// `calibrate(name, point, a, b, c)` in the current mode.
    pub fn apply(&mut self, name: &str, point: Vector3<f64>, a: Vector3<f64>, b: Vector3<f64>, c: Vector3<f64>) -> Result<Vector3<f64>, String> {
        self.used = true;
        match self.mode {
            Mode::Probe => Ok(point),
            Mode::Static => {
                let r = triad(a, b, c).ok_or_else(|| format!("calibrate('{name}'): its three markers are collinear or missing in the static trial"))?;
                if !point.iter().all(|x| x.is_finite()) {
                    return Err(format!("calibrate('{name}'): the point is missing in the static trial (are its markers in it?)"));
                }
                self.locals.retain(|(n, _)| n != name);
                self.locals.push((name.to_string(), r.transpose() * (point - a)));
                Ok(point)
            }
            Mode::Dynamic => {
                let local = self.locals.iter().find(|(n, _)| n == name).map(|(_, l)| *l).ok_or_else(|| format!("calibrate('{name}'): the static trial did not calibrate this point"))?;
                Ok(match triad(a, b, c) {
                    Some(r) => a + r * local,
                    None => Vector3::repeat(f64::NAN),
                })
            }
        }
    }
}
