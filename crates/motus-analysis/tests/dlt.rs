//! DLT against synthetic cameras with known parameters: exact calibration and reconstruction
//! without noise, the first-order covariance `σ²(JᵀJ)⁻¹` with 1-pixel noise (Monte Carlo), and
//! clear errors for too few or coplanar calibration points and points seen by one camera.

use motus_analysis::dlt::{calibrate, field_times, image_jacobian, reconstruct, reconstruct_tracks, Camera, DltError, Track};
use nalgebra::{Matrix3, Matrix3x4, Rotation3, Vector3};

struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        (-2.0 * self.uniform().ln()).sqrt() * (2.0 * std::f64::consts::PI * self.uniform()).cos()
    }
}

/// A pinhole camera at `centre` looking at the origin: focal 1200 px, principal point (640, 360).
fn camera(centre: Vector3<f64>) -> Camera {
    let forward = (-centre).normalize();
    let right = forward.cross(&Vector3::z()).normalize();
    let down = forward.cross(&right);
    let r = Rotation3::from_basis_unchecked(&[right, down, forward]).transpose().into_inner();
    let k = Matrix3::new(1200.0, 0.0, 640.0, 0.0, 1200.0, 360.0, 0.0, 0.0, 1.0);
    let t = -(r * centre);
    let mut rt = Matrix3x4::zeros();
    rt.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    rt.set_column(3, &t);
    Camera::from_projection(&(k * rt))
}

fn cameras() -> Vec<Camera> {
    vec![camera(Vector3::new(4.0, -3.0, 1.5)), camera(Vector3::new(-3.5, -3.5, 1.2)), camera(Vector3::new(0.5, 4.5, 2.0))]
}

/// A calibration frame: the corners and edge midpoints of a 1 m cube.
fn structure() -> Vec<Vector3<f64>> {
    let mut p = vec![];
    for x in [-0.5, 0.0, 0.5] {
        for y in [-0.5, 0.0, 0.5] {
            for z in [0.0, 0.5, 1.0] {
                if [x, y, z - 0.5].iter().filter(|c| **c == 0.0).count() <= 1 {
                    p.push(Vector3::new(x, y, z));
                }
            }
        }
    }
    p
}

#[test]
fn noise_free_calibration_and_reconstruction_are_exact() {
    let truth = cameras();
    let frame = structure();
    let mut calibrated = vec![];
    for cam in &truth {
        let image: Vec<[f64; 2]> = frame.iter().map(|x| cam.project(x)).collect();
        let c = calibrate(&frame, &image).unwrap();
        assert!(c.rms < 1e-9, "reprojection RMS {} px", c.rms);
        calibrated.push(c.camera);
    }
    let mut rng = Rng(9);
    let mut worst = 0.0f64;
    for _ in 0..200 {
        let x = Vector3::new(rng.uniform() - 0.5, rng.uniform() - 0.5, 1.5 * rng.uniform());
        let obs: Vec<Option<[f64; 2]>> = truth.iter().map(|c| Some(c.project(&x))).collect();
        let r = reconstruct(&calibrated, &obs).unwrap();
        worst = worst.max((r.point - x).norm());
        assert_eq!(r.cameras, 3);
    }
    assert!(worst < 1e-9, "reconstruction error {worst} m");
    let two = reconstruct(&calibrated, &[Some(truth[0].project(&Vector3::new(0.1, 0.2, 0.3))), None, Some(truth[2].project(&Vector3::new(0.1, 0.2, 0.3)))]).unwrap();
    assert!((two.point - Vector3::new(0.1, 0.2, 0.3)).norm() < 1e-9 && two.cameras == 2, "an occluded camera is skipped");
}

#[test]
fn one_pixel_noise_gives_the_predicted_covariance() {
    let cams = cameras();
    let x = Vector3::new(0.1, -0.2, 0.8);
    let j = image_jacobian(&cams, &x);
    let predicted = (j.transpose() * &j).try_inverse().unwrap();
    let mut rng = Rng(21);
    let n = 4000;
    let mut samples = vec![];
    for _ in 0..n {
        let obs: Vec<Option<[f64; 2]>> = cams
            .iter()
            .map(|c| {
                let [u, v] = c.project(&x);
                Some([u + rng.normal(), v + rng.normal()])
            })
            .collect();
        samples.push(reconstruct(&cams, &obs).unwrap().point - x);
    }
    let mut cov = Matrix3::zeros();
    for s in &samples {
        cov += s * s.transpose() / n as f64;
    }
    for k in 0..3 {
        let ratio = cov[(k, k)] / predicted[(k, k)];
        assert!((ratio - 1.0).abs() < 0.1, "axis {k}: sample variance / predicted = {ratio}");
    }
    let trace_ratio = cov.trace() / predicted.trace();
    assert!((trace_ratio - 1.0).abs() < 0.06, "{trace_ratio}");
    eprintln!("1 px noise: predicted σ = {:.3e} m (trace), sample/predicted = {trace_ratio:.3}", predicted.trace().sqrt());
}

#[test]
fn bad_calibrations_and_observations_are_reported() {
    let cam = cameras()[0];
    let frame = structure();
    let image: Vec<[f64; 2]> = frame.iter().map(|x| cam.project(x)).collect();
    assert_eq!(calibrate(&frame[..5], &image[..5]), Err(DltError::TooFewPoints(5)));
    let plane: Vec<Vector3<f64>> = frame.iter().map(|p| Vector3::new(p.x, p.y, 0.0)).collect();
    let plane_img: Vec<[f64; 2]> = plane.iter().map(|x| cam.project(x)).collect();
    assert_eq!(calibrate(&plane, &plane_img), Err(DltError::Degenerate), "coplanar points");
    let mut gappy = image.clone();
    gappy[0] = [f64::NAN, f64::NAN];
    assert!(calibrate(&frame, &gappy).is_ok(), "NaN samples are skipped");
    assert_eq!(reconstruct(&cameras(), &[Some([1.0, 2.0]), None, Some([f64::NAN, 0.0])]).err(), Some(DltError::TooFewCameras(1)));
}

/// 25 Hz interlaced cameras give 50 Hz fields; camera 2's clock is 10 ms late and camera 3
/// misses a field. Interpolating each camera's track to common times restores the point,
/// where pairing fields by index does not.
#[test]
fn field_split_frames_are_reconstructed_by_their_time_stamps() {
    let cams = cameras();
    let path = |t: f64| Vector3::new(0.4 * (3.0 * t).sin(), 0.3 * (2.0 * t).cos(), 0.8 + 0.1 * t);
    let frames: Vec<f64> = (0..25).map(|k| k as f64 / 25.0).collect();
    let offsets = [0.0, 0.010, 0.004];
    let tracks: Vec<Track> = cams
        .iter()
        .zip(offsets)
        .enumerate()
        .map(|(c, (cam, offset))| {
            let times: Vec<f64> = field_times(&frames, 25.0).iter().map(|t| t + offset).collect();
            let image = times.iter().enumerate().map(|(k, &t)| if c == 2 && k == 20 { None } else { Some(cam.project(&path(t))) }).collect();
            Track { times, image }
        })
        .collect();
    assert_eq!(tracks[0].times.len(), 50);
    assert!((tracks[0].times[1] - 0.02).abs() < 1e-15);
    let times: Vec<f64> = (4..90).map(|k| k as f64 * 0.01).collect();
    let out = reconstruct_tracks(&cams, &tracks, &times, 0.021).unwrap();
    let worst = out.iter().zip(&times).map(|(r, &t)| (r.as_ref().unwrap().point - path(t)).norm()).fold(0.0, f64::max);
    // Cubic interpolation of 20 ms samples of a motion of ~1.2 m/s: well under a millimetre.
    assert!(worst < 3e-4, "time-stamped reconstruction error {worst} m");
    let naive = (2..48)
        .map(|k| {
            let image: Vec<Option<[f64; 2]>> = tracks.iter().map(|tr| tr.image[k]).collect();
            (reconstruct(&cams, &image).unwrap().point - path(tracks[0].times[k])).norm()
        })
        .fold(0.0, f64::max);
    assert!(naive > 20.0 * worst, "pairing fields by index: {naive} m against {worst} m");
    // Before the first field of every camera, nothing is bracketed.
    let early = reconstruct_tracks(&cams, &tracks, &[-0.01], 0.021).unwrap();
    assert!(matches!(early[0], Err(DltError::TooFewCameras(0))));
}
