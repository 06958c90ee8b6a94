//! Direct linear transformation (Abdel-Aziz & Karara 1971; the COMPAMM paper §2): camera calibration
//! from a structure of known 3-D points, and 3-D reconstruction from two or more calibrated
//! cameras by linear least squares.
//!
//! A camera maps a point `X` to image coordinates
//! `u = (L₁X + L₂Y + L₃Z + L₄)/(L₉X + L₁₀Y + L₁₁Z + 1)`,
//! `v = (L₅X + L₆Y + L₇Z + L₈)/(L₉X + L₁₀Y + L₁₁Z + 1)`. Calibration solves the homogeneous
//! form `P = [L₁ L₂ L₃ L₄; L₅ … L₈; L₉ L₁₀ L₁₁ 1]` by SVD after Hartley's normalization (points
//! centred and scaled to unit RMS distance; Hartley & Zisserman 2004, §4.4), then scales it to
//! `P₃₄ = 1`. Reconstruction stacks `(L₁ − uL₉)X + (L₂ − uL₁₀)Y + (L₃ − uL₁₁)Z = u − L₄` and the
//! `v` row of every camera that sees the point and solves them in the least-squares sense.
//! Interlaced video (25 Hz frames, 50 Hz fields) and cameras not synchronized to the field are
//! handled by time stamps: each camera's image track is interpolated to the reconstruction
//! times ([`field_times`], [`reconstruct_tracks`]).

use nalgebra::{DMatrix, DVector, Matrix3, Matrix3x4, Vector3, Vector4};

/// Why a calibration or reconstruction failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DltError {
    /// Too few usable calibration points.
    #[error("camera calibration needs at least 6 points with known 3-D and image coordinates, got {0}")]
    TooFewPoints(usize),
    /// The calibration points are (nearly) coplanar or collinear.
    #[error("the calibration points are coplanar or collinear: the 11 DLT parameters are not determined")]
    Degenerate,
    /// A point is seen by fewer than two cameras.
    #[error("a point needs two cameras or more, it is seen by {0}")]
    TooFewCameras(usize),
    /// Sizes differ.
    #[error("{0}")]
    Size(String),
}

/// A calibrated camera: its 11 DLT parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// `L₁ … L₁₁`.
    pub l: [f64; 11],
}

impl Camera {
    /// Image coordinates of `x` (`None` behind the camera's principal plane at infinity).
    pub fn project(&self, x: &Vector3<f64>) -> [f64; 2] {
        let l = &self.l;
        let w = l[8] * x.x + l[9] * x.y + l[10] * x.z + 1.0;
        [(l[0] * x.x + l[1] * x.y + l[2] * x.z + l[3]) / w, (l[4] * x.x + l[5] * x.y + l[6] * x.z + l[7]) / w]
    }

    /// From a 3 × 4 projection matrix (scaled so that its last entry is 1).
    pub fn from_projection(p: &Matrix3x4<f64>) -> Self {
        let p = p / p[(2, 3)];
        Self { l: [p[(0, 0)], p[(0, 1)], p[(0, 2)], p[(0, 3)], p[(1, 0)], p[(1, 1)], p[(1, 2)], p[(1, 3)], p[(2, 0)], p[(2, 1)], p[(2, 2)]] }
    }
}

/// A calibration result.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The camera.
    pub camera: Camera,
    /// Reprojection error of each calibration point (image units).
    pub residuals: Vec<f64>,
    /// Their RMS.
    pub rms: f64,
}

/// Similarity that centres `points` and scales their RMS distance to `sqrt(dim)`.
fn normalizer<const D: usize>(points: &[[f64; D]]) -> (Vec<f64>, f64) {
    let n = points.len() as f64;
    let centre: Vec<f64> = (0..D).map(|k| points.iter().map(|p| p[k]).sum::<f64>() / n).collect();
    let rms = (points.iter().map(|p| (0..D).map(|k| (p[k] - centre[k]).powi(2)).sum::<f64>()).sum::<f64>() / n).sqrt();
    let scale = if rms > 0.0 { (D as f64).sqrt() / rms } else { 1.0 };
    (centre, scale)
}

/// Calibrates a camera from known 3-D points and their image coordinates; pairs with a NaN
/// are skipped.
pub fn calibrate(world: &[Vector3<f64>], image: &[[f64; 2]]) -> Result<Calibration, DltError> {
    if world.len() != image.len() {
        return Err(DltError::Size(format!("{} 3-D points for {} image points", world.len(), image.len())));
    }
    let pairs: Vec<([f64; 3], [f64; 2])> =
        world.iter().zip(image).filter(|(w, i)| w.iter().all(|x| x.is_finite()) && i.iter().all(|x| x.is_finite())).map(|(w, i)| ([w.x, w.y, w.z], *i)).collect();
    if pairs.len() < 6 {
        return Err(DltError::TooFewPoints(pairs.len()));
    }
    let (cw, sw) = normalizer(&pairs.iter().map(|p| p.0).collect::<Vec<_>>());
    let (ci, si) = normalizer(&pairs.iter().map(|p| p.1).collect::<Vec<_>>());
    let mut a = DMatrix::zeros(2 * pairs.len(), 12);
    for (k, (w, i)) in pairs.iter().enumerate() {
        let x = Vector4::new((w[0] - cw[0]) * sw, (w[1] - cw[1]) * sw, (w[2] - cw[2]) * sw, 1.0);
        let (u, v) = ((i[0] - ci[0]) * si, (i[1] - ci[1]) * si);
        for c in 0..4 {
            a[(2 * k, c)] = x[c];
            a[(2 * k, 8 + c)] = -u * x[c];
            a[(2 * k + 1, 4 + c)] = x[c];
            a[(2 * k + 1, 8 + c)] = -v * x[c];
        }
    }
    let svd = a.svd(false, true);
    let Some(vt) = svd.v_t else { return Err(DltError::Degenerate) };
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j]));
    let (smallest, next, largest) = (svd.singular_values[order[0]], svd.singular_values[order[1]], svd.singular_values[order[order.len() - 1]]);
    if next <= 1e-8 * largest || smallest > 0.5 * next {
        return Err(DltError::Degenerate);
    }
    let h = vt.row(order[0]);
    let pn = Matrix3x4::from_fn(|r, c| h[4 * r + c]);
    // Undo the normalizations: P = T_img⁻¹ · P_n · T_world.
    let t_world = nalgebra::Matrix4::new(sw, 0.0, 0.0, -sw * cw[0], 0.0, sw, 0.0, -sw * cw[1], 0.0, 0.0, sw, -sw * cw[2], 0.0, 0.0, 0.0, 1.0);
    let t_img_inv = Matrix3::new(1.0 / si, 0.0, ci[0], 0.0, 1.0 / si, ci[1], 0.0, 0.0, 1.0);
    let p = t_img_inv * pn * t_world;
    if p[(2, 3)].abs() < 1e-300 {
        return Err(DltError::Degenerate);
    }
    let camera = Camera::from_projection(&p);
    let residuals: Vec<f64> = pairs
        .iter()
        .map(|(w, i)| {
            let [u, v] = camera.project(&Vector3::new(w[0], w[1], w[2]));
            ((u - i[0]).powi(2) + (v - i[1]).powi(2)).sqrt()
        })
        .collect();
    let rms = (residuals.iter().map(|r| r * r).sum::<f64>() / residuals.len() as f64).sqrt();
    Ok(Calibration { camera, residuals, rms })
}

/// A reconstructed point and its reprojection RMS over the cameras that saw it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reconstruction {
    /// Position (the calibration structure's units).
    pub point: Vector3<f64>,
    /// RMS reprojection error (image units).
    pub residual: f64,
    /// Cameras used.
    pub cameras: usize,
}

/// Reconstructs one point from its image coordinates in each camera (`None` or NaN where a
/// camera does not see it).
pub fn reconstruct(cameras: &[Camera], image: &[Option<[f64; 2]>]) -> Result<Reconstruction, DltError> {
    if cameras.len() != image.len() {
        return Err(DltError::Size(format!("{} cameras for {} observations", cameras.len(), image.len())));
    }
    let seen: Vec<(usize, [f64; 2])> = image.iter().enumerate().filter_map(|(k, o)| o.filter(|p| p.iter().all(|x| x.is_finite())).map(|p| (k, p))).collect();
    if seen.len() < 2 {
        return Err(DltError::TooFewCameras(seen.len()));
    }
    let mut a = DMatrix::zeros(2 * seen.len(), 3);
    let mut b = DVector::zeros(2 * seen.len());
    for (r, (k, [u, v])) in seen.iter().enumerate() {
        let l = &cameras[*k].l;
        for c in 0..3 {
            a[(2 * r, c)] = l[c] - u * l[8 + c];
            a[(2 * r + 1, c)] = l[4 + c] - v * l[8 + c];
        }
        b[2 * r] = u - l[3];
        b[2 * r + 1] = v - l[7];
    }
    let x = a.svd(true, true).solve(&b, 1e-12).map_err(|_| DltError::TooFewCameras(seen.len()))?;
    let point = Vector3::new(x[0], x[1], x[2]);
    let residual = (seen
        .iter()
        .map(|(k, [u, v])| {
            let [pu, pv] = cameras[*k].project(&point);
            (pu - u).powi(2) + (pv - v).powi(2)
        })
        .sum::<f64>()
        / seen.len() as f64)
        .sqrt();
    Ok(Reconstruction { point, residual, cameras: seen.len() })
}

/// The Jacobian `∂(u, v)/∂X` of every camera at `x`, stacked (2m × 3): with image noise of
/// standard deviation `σ`, the reconstruction's covariance is `σ² (JᵀJ)⁻¹` to first order.
pub fn image_jacobian(cameras: &[Camera], x: &Vector3<f64>) -> DMatrix<f64> {
    let mut j = DMatrix::zeros(2 * cameras.len(), 3);
    for (k, cam) in cameras.iter().enumerate() {
        let l = &cam.l;
        let w = l[8] * x.x + l[9] * x.y + l[10] * x.z + 1.0;
        let [u, v] = cam.project(x);
        for c in 0..3 {
            j[(2 * k, c)] = (l[c] - u * l[8 + c]) / w;
            j[(2 * k + 1, c)] = (l[4 + c] - v * l[8 + c]) / w;
        }
    }
    j
}

/// The time stamps of the two fields of interlaced video frames: a frame exposed at `t`
/// holds the first field at `t` and the second at `t + 1/(2·frame_rate)` (25 Hz frames give
/// 50 Hz fields). Returns the field times in order.
pub fn field_times(frame_times: &[f64], frame_rate: f64) -> Vec<f64> {
    let half = 0.5 / frame_rate;
    frame_times.iter().flat_map(|&t| [t, t + half]).collect()
}

/// One camera's image track of a point: time-stamped observations (`None` or NaN when
/// unseen), e.g. one per video field.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Track {
    /// Observation times (s), increasing.
    pub times: Vec<f64>,
    /// Image coordinates at those times.
    pub image: Vec<Option<[f64; 2]>>,
}

impl Track {
    /// The image coordinates at `t`: cubic Lagrange interpolation on the four nearest seen
    /// samples when they span at most `max_gap` around `t` (linear on two otherwise), `None`
    /// when `t` is not bracketed by seen samples closer than `max_gap`.
    pub fn at(&self, t: f64, max_gap: f64) -> Option<[f64; 2]> {
        let seen: Vec<(f64, [f64; 2])> = self.times.iter().zip(&self.image).filter_map(|(&s, o)| o.filter(|p| p.iter().all(|x| x.is_finite())).map(|p| (s, p))).collect();
        let k = seen.partition_point(|(s, _)| *s < t);
        if let Some((s, p)) = seen.get(k) {
            if (*s - t).abs() < 1e-12 {
                return Some(*p);
            }
        }
        if k == 0 || k >= seen.len() || seen[k].0 - seen[k - 1].0 > max_gap {
            return None;
        }
        let window: &[(f64, [f64; 2])] = if k >= 2 && k + 1 < seen.len() && seen[k + 1].0 - seen[k - 2].0 <= 3.0 * max_gap { &seen[k - 2..k + 2] } else { &seen[k - 1..k + 1] };
        let mut out = [0.0; 2];
        for (i, (si, pi)) in window.iter().enumerate() {
            let w: f64 = window.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, (sj, _))| (t - sj) / (si - sj)).product();
            out[0] += w * pi[0];
            out[1] += w * pi[1];
        }
        Some(out)
    }
}

/// Reconstructs a point at `times` from cameras whose observations carry their own time
/// stamps (field-split interlaced frames, cameras not synchronized to the field): each
/// camera's track is interpolated to the requested time ([`Track::at`]), then the cameras
/// seeing it are combined by [`reconstruct`]. A time seen by fewer than two cameras gives
/// [`DltError::TooFewCameras`].
pub fn reconstruct_tracks(cameras: &[Camera], tracks: &[Track], times: &[f64], max_gap: f64) -> Result<Vec<Result<Reconstruction, DltError>>, DltError> {
    if cameras.len() != tracks.len() {
        return Err(DltError::Size(format!("{} cameras for {} tracks", cameras.len(), tracks.len())));
    }
    Ok(times
        .iter()
        .map(|&t| {
            let image: Vec<Option<[f64; 2]>> = tracks.iter().map(|tr| tr.at(t, max_gap)).collect();
            reconstruct(cameras, &image)
        })
        .collect())
}
