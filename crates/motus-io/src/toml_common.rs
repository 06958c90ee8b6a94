//! Pieces shared by the model file and its muscle sections: functions, rotations, flags, and
//! results that name the element at fault.

use motus_core::spatial::{rotation_xyz_body, xyz_body_from_rotation};
use motus_core::{Function, NaturalCubicSpline};
use nalgebra::Matrix3;
use serde::{Deserialize, Serialize};

/// Whether a flag is off (serde's `skip_serializing_if`).
pub(crate) fn is_false(b: &bool) -> bool {
    !*b
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub(crate) enum FunctionFile {
    Constant { value: f64 },
    Linear { slope: f64, intercept: f64 },
    NaturalCubicSpline { x: Vec<f64>, y: Vec<f64> },
    FmmSpline { x: Vec<f64>, y: Vec<f64> },
    Polynomial { coefficients: Vec<f64> },
    Multiplier { scale: f64, function: Box<FunctionFile> },
}

/// A result whose error names the element and what is wrong with it.
pub(crate) type Located<T> = Result<T, (String, String)>;

pub(crate) fn function_from(f: &FunctionFile, element: &str) -> Located<Function> {
    Ok(match f {
        FunctionFile::Constant { value } => Function::Constant(*value),
        FunctionFile::Linear { slope, intercept } => Function::Linear { slope: *slope, intercept: *intercept },
        FunctionFile::NaturalCubicSpline { x, y } => Function::NaturalCubicSpline(
            NaturalCubicSpline::new(x.clone(), y.clone()).map_err(|e| (element.to_string(), e.to_string()))?,
        ),
        FunctionFile::FmmSpline { x, y } => Function::FmmSpline(
            motus_core::FmmSpline::new(x.clone(), y.clone()).map_err(|e| (element.to_string(), e.to_string()))?,
        ),
        FunctionFile::Polynomial { coefficients } => Function::Polynomial(coefficients.clone()),
        FunctionFile::Multiplier { scale, function } => {
            Function::Multiplier { scale: *scale, function: Box::new(function_from(function, element)?) }
        }
    })
}

pub(crate) fn function_to(f: &Function) -> FunctionFile {
    match f {
        Function::Constant(value) => FunctionFile::Constant { value: *value },
        Function::Linear { slope, intercept } => FunctionFile::Linear { slope: *slope, intercept: *intercept },
        Function::NaturalCubicSpline(s) => FunctionFile::NaturalCubicSpline { x: s.x().to_vec(), y: s.y().to_vec() },
        Function::FmmSpline(s) => FunctionFile::FmmSpline { x: s.x().to_vec(), y: s.y().to_vec() },
        Function::Polynomial(c) => FunctionFile::Polynomial { coefficients: c.clone() },
        Function::Multiplier { scale, function } => {
            FunctionFile::Multiplier { scale: *scale, function: Box::new(function_to(function)) }
        }
    }
}

pub(crate) fn rotation_from(angles: Option<[f64; 3]>, matrix: Option<[[f64; 3]; 3]>, prefix: &str, element: &str) -> Located<Matrix3<f64>> {
    match (angles, matrix) {
        (Some(_), Some(_)) => Err((element.to_string(), format!("give `{prefix}rotation` or `{prefix}rotation_matrix`, not both"))),
        (Some(r), None) => Ok(rotation_xyz_body(&r)),
        (None, Some(m)) => Ok(Matrix3::from_fn(|r, c| m[r][c])),
        (None, None) => Ok(Matrix3::identity()),
    }
}

/// The file form of a rotation: none for the identity, Euler angles when they reproduce the
/// matrix exactly, else the matrix rows.
pub(crate) fn rotation_to(r: &Matrix3<f64>) -> (Option<[f64; 3]>, Option<[[f64; 3]; 3]>) {
    let angles = xyz_body_from_rotation(r);
    if r == &Matrix3::identity() {
        (None, None)
    } else if &rotation_xyz_body(&angles) == r {
        (Some(angles), None)
    } else {
        (None, Some([[r[(0, 0)], r[(0, 1)], r[(0, 2)]], [r[(1, 0)], r[(1, 1)], r[(1, 2)]], [r[(2, 0)], r[(2, 1)], r[(2, 2)]]]))
    }
}

