//! Millard et al. (2013) muscle curves (J Biomech Eng 135:021005; OpenSim's
//! `Millard2012EquilibriumMuscle`): C²-continuous chains of quintic Bézier segments through
//! "corners" given by end points, slopes and a curviness, continued linearly outside their
//! domain.
//!
//! Each corner from `(x₀, y₀, slope s₀)` to `(x₁, y₁, s₁)` meets at the intersection `C` of
//! the two tangent lines; its control points are `P₀, M₀, M₀, M₁, M₁, P₁` with
//! `Mᵢ = Pᵢ + c (C − Pᵢ)` and `c = 0.1 + 0.8 curviness`. A curve is evaluated by solving
//! `x(u) = x` on its segment (Newton, safeguarded by bisection, to 1e-14) and returning
//! `y(u)` and `dy/dx = y′(u)/x′(u)`.

/// A chain of quintic Bézier segments with linear extensions.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segments<const N: usize> {
    x: [[f64; 6]; N],
    y: [[f64; 6]; N],
    /// Domain ends, values and slopes there.
    ends: [(f64, f64, f64); 2],
}

fn corner(x0: f64, y0: f64, s0: f64, x1: f64, y1: f64, s1: f64, curviness: f64) -> ([f64; 6], [f64; 6]) {
    let c = 0.1 + 0.8 * curviness;
    let xc = if (s0 - s1).abs() > f64::EPSILON.sqrt() { (y1 - y0 - x1 * s1 + x0 * s0) / (s0 - s1) } else { 0.5 * (x1 + x0) };
    let yc = (xc - x1) * s1 + y1;
    let (xm0, ym0) = (x0 + c * (xc - x0), y0 + c * (yc - y0));
    let (xm1, ym1) = (x1 + c * (xc - x1), y1 + c * (yc - y1));
    ([x0, xm0, xm0, xm1, xm1, x1], [y0, ym0, ym0, ym1, ym1, y1])
}

fn bezier(p: &[f64; 6], u: f64) -> (f64, f64) {
    let v = 1.0 - u;
    let b = [v.powi(5), 5.0 * u * v.powi(4), 10.0 * u * u * v.powi(3), 10.0 * u.powi(3) * v * v, 5.0 * u.powi(4) * v, u.powi(5)];
    let value = b.iter().zip(p).map(|(b, p)| b * p).sum();
    let d = [
        -5.0 * v.powi(4),
        5.0 * v.powi(4) - 20.0 * u * v.powi(3),
        20.0 * u * v.powi(3) - 30.0 * u * u * v * v,
        30.0 * u * u * v * v - 20.0 * u.powi(3) * v,
        20.0 * u.powi(3) * v - 5.0 * u.powi(4),
        5.0 * u.powi(4),
    ];
    (value, d.iter().zip(p).map(|(d, p)| d * p).sum())
}

impl<const N: usize> Segments<N> {
    fn new(corners: [([f64; 6], [f64; 6]); N], start: (f64, f64, f64), end: (f64, f64, f64)) -> Self {
        Self { x: corners.map(|c| c.0), y: corners.map(|c| c.1), ends: [start, end] }
    }

    /// Value and slope at `x`.
    fn eval(&self, x: f64) -> (f64, f64) {
        let [(x0, y0, s0), (x1, y1, s1)] = self.ends;
        if x < x0 {
            return (y0 + s0 * (x - x0), s0);
        }
        if x > x1 {
            return (y1 + s1 * (x - x1), s1);
        }
        let k = (0..N).find(|&k| x >= self.x[k][0] && x < self.x[k][5]).unwrap_or(N - 1);
        let px = &self.x[k];
        let (mut lo, mut hi) = (0.0, 1.0);
        let mut u = ((x - px[0]) / (px[5] - px[0])).clamp(0.0, 1.0);
        for _ in 0..100 {
            let (xu, dxu) = bezier(px, u);
            let f = xu - x;
            if f.abs() <= 1e-14 {
                break;
            }
            if f > 0.0 {
                hi = u;
            } else {
                lo = u;
            }
            let newton = u - f / dxu;
            u = if dxu != 0.0 && newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
        }
        let (_, dxu) = bezier(px, u);
        let (yu, dyu) = bezier(&self.y[k], u);
        (yu, if dxu != 0.0 { dyu / dxu } else { 0.0 })
    }
}

/// Active force-length curve parameters (OpenSim's `ActiveForceLengthCurve`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct ActiveForceLength {
    /// Normalized fiber length where the force falls to `minimum_value` on the short side.
    pub min_norm_active_fiber_length: f64,
    /// Where the shallow ascending limb begins.
    pub transition_norm_fiber_length: f64,
    /// Where the force falls to `minimum_value` on the long side.
    pub max_norm_active_fiber_length: f64,
    /// Slope of the shallow ascending limb.
    pub shallow_ascending_slope: f64,
    /// The curve's floor.
    pub minimum_value: f64,
}

impl Default for ActiveForceLength {
    fn default() -> Self {
        Self {
            min_norm_active_fiber_length: 0.47 - 0.0259,
            transition_norm_fiber_length: 0.73,
            max_norm_active_fiber_length: 1.8123,
            shallow_ascending_slope: 0.8616,
            minimum_value: 0.1,
        }
    }
}

impl ActiveForceLength {
    fn curve(&self) -> Segments<5> {
        let (x0, x1, x2, x3) = (self.min_norm_active_fiber_length, self.transition_norm_fiber_length, 1.0, self.max_norm_active_fiber_length);
        let (ylow, slope, c) = (self.minimum_value, self.shallow_ascending_slope, 1.0);
        let dx = 0.05 * x2;
        let xs = x2 - dx;
        let y1 = 1.0 - slope * (xs - x1);
        let s01 = 1.25 * y1 / (x1 - x0);
        let (x01, y01) = (x0 + 0.5 * (x1 - x0), 0.5 * y1);
        let (x1s, y1s) = (x1 + 0.5 * (xs - x1), y1 + 0.5 * (1.0 - y1));
        let x23 = (x2 + dx) + 0.5 * (x3 - (x2 + dx));
        let y23 = 0.5;
        let s23 = -1.0 / ((x3 - dx) - (x2 + dx));
        Segments::new(
            [
                corner(x0, ylow, 0.0, x01, y01, s01, c),
                corner(x01, y01, s01, x1s, y1s, slope, c),
                corner(x1s, y1s, slope, x2, 1.0, 0.0, c),
                corner(x2, 1.0, 0.0, x23, y23, s23, c),
                corner(x23, y23, s23, x3, ylow, 0.0, c),
            ],
            (x0, ylow, 0.0),
            (x3, ylow, 0.0),
        )
    }

    /// Multiplier and slope at normalized fiber length `l`.
    pub fn eval(&self, l: f64) -> (f64, f64) {
        self.curve().eval(l)
    }
}

/// Force-velocity curve parameters (OpenSim's `ForceVelocityCurve`); velocity normalized by
/// the maximum contraction velocity, lengthening positive.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct ForceVelocity {
    /// Slope at −1.
    pub concentric_slope_at_vmax: f64,
    /// Slope at −0.9.
    pub concentric_slope_near_vmax: f64,
    /// Slope at 0.
    pub isometric_slope: f64,
    /// Slope at +1.
    pub eccentric_slope_at_vmax: f64,
    /// Slope at +0.9.
    pub eccentric_slope_near_vmax: f64,
    /// Value at +1.
    pub max_eccentric_velocity_force_multiplier: f64,
    /// Curviness of the concentric side.
    pub concentric_curviness: f64,
    /// Curviness of the eccentric side.
    pub eccentric_curviness: f64,
}

impl Default for ForceVelocity {
    fn default() -> Self {
        Self {
            concentric_slope_at_vmax: 0.0,
            concentric_slope_near_vmax: 0.25,
            isometric_slope: 5.0,
            eccentric_slope_at_vmax: 0.0,
            eccentric_slope_near_vmax: 0.15,
            max_eccentric_velocity_force_multiplier: 1.4,
            concentric_curviness: 0.6,
            eccentric_curviness: 0.9,
        }
    }
}

impl ForceVelocity {
    fn curve(&self) -> Segments<4> {
        let (sc, snc, siso, se, sne) = (
            self.concentric_slope_at_vmax,
            self.concentric_slope_near_vmax,
            self.isometric_slope,
            self.eccentric_slope_at_vmax,
            self.eccentric_slope_near_vmax,
        );
        let fmax = self.max_eccentric_velocity_force_multiplier;
        let (cc, ce) = (self.concentric_curviness, self.eccentric_curviness);
        let (xnc, ync) = (-0.9, 0.5 * snc * 0.1 + 0.5 * sc * 0.1);
        let (xne, yne) = (0.9, fmax + 0.5 * sne * (-0.1) + 0.5 * se * (-0.1));
        Segments::new(
            [corner(-1.0, 0.0, sc, xnc, ync, snc, cc), corner(xnc, ync, snc, 0.0, 1.0, siso, cc), corner(0.0, 1.0, siso, xne, yne, sne, ce), corner(xne, yne, sne, 1.0, fmax, se, ce)],
            (-1.0, 0.0, sc),
            (1.0, fmax, se),
        )
    }

    /// Multiplier and slope at normalized fiber velocity `v`.
    pub fn eval(&self, v: f64) -> (f64, f64) {
        self.curve().eval(v)
    }
}

/// Passive fiber force-length curve parameters (OpenSim's `FiberForceLengthCurve`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct FiberForceLength {
    /// Fiber strain where the force starts.
    pub strain_at_zero_force: f64,
    /// Fiber strain at one normalized force.
    pub strain_at_one_norm_force: f64,
    /// Slope near zero force (default 0.2).
    pub stiffness_at_low_force: f64,
    /// Slope at one normalized force (default 2 / (ε₁ − ε₀)).
    pub stiffness_at_one_norm_force: f64,
    /// Curviness (default 0.75).
    pub curviness: f64,
}

impl FiberForceLength {
    /// OpenSim's fitted defaults for the two strains.
    pub fn fitted(strain_at_zero_force: f64, strain_at_one_norm_force: f64) -> Self {
        Self {
            strain_at_zero_force,
            strain_at_one_norm_force,
            stiffness_at_low_force: 0.2,
            stiffness_at_one_norm_force: 2.0 / (strain_at_one_norm_force - strain_at_zero_force),
            curviness: 0.75,
        }
    }

    fn curve(&self) -> Segments<2> {
        let c = self.curviness;
        let (x_zero, x_iso) = (1.0 + self.strain_at_zero_force, 1.0 + self.strain_at_one_norm_force);
        let (k_low, k_iso) = (self.stiffness_at_low_force, self.stiffness_at_one_norm_force);
        let dx = (0.1 / k_iso).min(0.1 * (x_iso - x_zero));
        let x_low = x_zero + dx;
        let x_foot = x_zero + 0.5 * (x_low - x_zero);
        let y_low = k_low * (x_low - x_foot);
        Segments::new([corner(x_zero, 0.0, 0.0, x_low, y_low, k_low, c), corner(x_low, y_low, k_low, x_iso, 1.0, k_iso, c)], (x_zero, 0.0, 0.0), (x_iso, 1.0, k_iso))
    }

    /// Multiplier and slope at normalized fiber length `l`.
    pub fn eval(&self, l: f64) -> (f64, f64) {
        self.curve().eval(l)
    }
}

/// Tendon force-length curve parameters (OpenSim's `TendonForceLengthCurve`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct TendonForceLength {
    /// Tendon strain at one normalized force.
    pub strain_at_one_norm_force: f64,
    /// Slope at one normalized force (default 1.375 / ε₀).
    pub stiffness_at_one_norm_force: f64,
    /// Force where the toe region ends (default 2/3).
    pub norm_force_at_toe_end: f64,
    /// Curviness (default 0.5).
    pub curviness: f64,
}

impl TendonForceLength {
    /// OpenSim's fitted defaults for a strain.
    pub fn fitted(strain_at_one_norm_force: f64) -> Self {
        Self { strain_at_one_norm_force, stiffness_at_one_norm_force: 1.375 / strain_at_one_norm_force, norm_force_at_toe_end: 2.0 / 3.0, curviness: 0.5 }
    }

    fn curve(&self) -> Segments<2> {
        let c = self.curviness;
        let (x_iso, k_iso, y_toe) = (1.0 + self.strain_at_one_norm_force, self.stiffness_at_one_norm_force, self.norm_force_at_toe_end);
        let x_toe = (y_toe - 1.0) / k_iso + x_iso;
        let x_foot = 1.0 + (x_toe - 1.0) / 10.0;
        let y_toe_mid = 0.5 * y_toe;
        let x_toe_mid = (y_toe_mid - 1.0) / k_iso + x_iso;
        let s_toe_mid = y_toe_mid / (x_toe_mid - x_foot);
        let x_ctrl = x_foot + 0.5 * (x_toe_mid - x_foot);
        let y_ctrl = s_toe_mid * (x_ctrl - x_foot);
        Segments::new(
            [corner(1.0, 0.0, 0.0, x_ctrl, y_ctrl, s_toe_mid, c), corner(x_ctrl, y_ctrl, s_toe_mid, x_toe, y_toe, k_iso, c)],
            (1.0, 0.0, 0.0),
            (x_toe, y_toe, k_iso),
        )
    }

    /// Multiplier and slope at normalized tendon length `l`.
    pub fn eval(&self, l: f64) -> (f64, f64) {
        self.curve().eval(l)
    }
}

/// The four curves of a Millard 2012 muscle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct MillardCurves {
    /// Active force-length.
    pub active: ActiveForceLength,
    /// Force-velocity.
    pub velocity: ForceVelocity,
    /// Passive fiber force-length.
    pub passive: FiberForceLength,
    /// Tendon force-length.
    pub tendon: TendonForceLength,
    /// Normalized fiber damping.
    pub fiber_damping: f64,
}

impl Default for FiberForceLength {
    fn default() -> Self {
        Self::fitted(0.0, 0.7)
    }
}

impl Default for TendonForceLength {
    fn default() -> Self {
        Self::fitted(0.049)
    }
}
