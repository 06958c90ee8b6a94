//! Hill-type muscle-tendon force: normalized curves, the fixed-width pennation model, rigid
//! tendons, elastic tendons at static equilibrium, and first-order activation dynamics.
//!
//! Lengths are normalized by the optimal fiber length `l₀ᴹ` (fiber) or the tendon slack
//! length `lₛᵀ` (tendon), fiber velocities by `v_max · l₀ᴹ`, forces by `F₀`. The fiber
//! pennation follows a constant-width (constant-volume) model: `lᴹ sin α = l₀ᴹ sin α₀`, so
//! `lᴹ cos α = lᴹᵀ − lᵀ`.
//!
//! Curves:
//! - **Thelen 2003** (J Biomech Eng 125:70-77), as in OpenSim's `Thelen2003Muscle`: active
//!   force-length `exp(−(l̃−1)²/γ)`; passive `(exp(k_PE (l̃−1)/ε₀) − 1)/(exp(k_PE) − 1)` for
//!   `l̃ > 1`, else 0; tendon exponential toe to `F_toe = 0.33` then linear, continuous in
//!   slope; force-velocity from the paper's eq. 6 solved for the multiplier, with the maximum
//!   shortening velocity scaled by `0.25 + 0.75 a`.
//! - **Millard et al. 2013** ([`crate::millard`]), as in OpenSim's
//!   `Millard2012EquilibriumMuscle`, with fiber damping.
//! - **De Groote et al. 2016** (Ann Biomed Eng 44:2922-2936, supplement), with OpenSim 4's
//!   corrected constants (`b₁₁`, `c₂ = c₃ = 0.2`, `d₁`, `d₄` chosen so the curves pass through
//!   (1, 1), (1, 0) and (0, 1)): three Gaussian-like active terms, an exponential passive
//!   curve that is zero at `l̃ = 0.2`, tendon `c₁ exp(k_T (l̃ᵀ − c₂)) − c₃`, and
//!   `f_v = d₁ ln(d₂ ṽ + d₃ + √((d₂ ṽ + d₃)² + 1)) + d₄`; optional fiber damping.

use crate::muscle::{Muscle, MuscleCurves};

/// The fiber and tendon state and forces of one muscle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FiberState {
    /// Fiber length (m).
    pub fiber_length: f64,
    /// Pennation angle (rad).
    pub pennation_angle: f64,
    /// Tendon length (m).
    pub tendon_length: f64,
    /// Fiber lengthening velocity (m/s).
    pub fiber_velocity: f64,
    /// Active force-length multiplier.
    pub active_force_length: f64,
    /// Passive force-length multiplier.
    pub passive_force_length: f64,
    /// Force-velocity multiplier.
    pub force_velocity: f64,
    /// Force along the fiber (N).
    pub fiber_force: f64,
    /// Tendon force = muscle-tendon force (N).
    pub tendon_force: f64,
}

/// Why a fiber state cannot be found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MuscleError {
    /// The muscle-tendon unit is shorter than its tendon slack length plus the fiber width
    /// allows for a rigid tendon.
    #[error("muscle '{muscle}': muscle-tendon length {length} m is shorter than the tendon slack length {slack} m")]
    TooShort {
        /// Muscle.
        muscle: String,
        /// Length (m).
        length: f64,
        /// Tendon slack length (m).
        slack: f64,
    },
    /// An input is not finite or activation is outside [0, 1].
    #[error("muscle '{muscle}': {what}")]
    BadInput {
        /// Muscle.
        muscle: String,
        /// What is wrong.
        what: String,
    },
}

const DG_B: [[f64; 4]; 3] = [
    [0.8150671134243542, 1.055033428970575, 0.162384573599574, 0.063303448465465],
    [0.433004984392647, 0.716775413397760, -0.029947116970696, 0.200356847296188],
    [0.1, 1.0, 0.353553390593274, 0.0],
];
const DG_KPE: f64 = 4.0;
const DG_MIN_FIBER: f64 = 0.2;
const DG_C: [f64; 3] = [0.2, 1.0, 0.2];
const DG_D: [f64; 4] = [-0.3211346127989808, -8.149, -0.374, 0.8825327733249912];

/// De Groote et al. 2016's curves, generic over the scalar so that optimal control can
/// differentiate them (they are smooth everywhere, which is why they were designed).
pub mod de_groote {
    use super::{DG_B, DG_C, DG_D, DG_KPE, DG_MIN_FIBER};
    use motus_core::Real;

    /// Active force-length multiplier at normalized fiber length `l`.
    pub fn active_force_length<T: Real>(l: T, width_scale: f64) -> T {
        let x = (l - T::c(1.0)) / T::c(width_scale) + T::c(1.0);
        DG_B.iter().fold(T::zero(), |sum, b| {
            let d = x - T::c(b[1]);
            let w = T::c(b[2]) + T::c(b[3]) * x;
            sum + T::c(b[0]) * (T::c(-0.5) * d * d / (w * w)).exp()
        })
    }

    /// Passive force-length multiplier at normalized fiber length `l`.
    pub fn passive_force_length<T: Real>(l: T, passive_strain: f64) -> T {
        let offset = (DG_KPE * (DG_MIN_FIBER - 1.0) / passive_strain).exp();
        ((T::c(DG_KPE / passive_strain) * (l - T::c(1.0))).exp() - T::c(offset)) / T::c(DG_KPE.exp() - offset)
    }

    /// Tendon force multiplier at normalized tendon length `l`.
    pub fn tendon_force_length<T: Real>(l: T, tendon_strain: f64) -> T {
        let kt = ((1.0 + DG_C[2]) / DG_C[0]).ln() / (1.0 + tendon_strain - DG_C[1]);
        T::c(DG_C[0]) * (T::c(kt) * (l - T::c(DG_C[1]))).exp() - T::c(DG_C[2])
    }

    /// Force-velocity multiplier at normalized fiber velocity `v` (lengthening positive).
    pub fn force_velocity<T: Real>(v: T) -> T {
        let t = T::c(DG_D[1]) * v + T::c(DG_D[2]);
        T::c(DG_D[0]) * (t + (t * t + T::c(1.0)).sqrt()).ln() + T::c(DG_D[3])
    }
}

/// Roller et al.'s Hill law (digital human braking, §2.1, eqs. 1-2),
/// `F = f_l(l) f_v(l̇) u F_max + k (l − l₀)`, in normalized fiber terms and generic over the
/// scalar. The paper gives `f_l` and `f_v` only as plots (its figure 2): here `f_l` is the
/// parabola `1 − ((l̃ − 1)/w)²` through zero at the minimum length `l̃₀ = 1 − w` and at
/// `1 + w`; `f_v` is Hill's hyperbola `(1 + ṽ)/(1 − ṽ/κ)` (κ = 0.25) when shortening
/// (`ṽ < 0`, zero at the maximal contraction velocity `ṽ = −1`) and
/// `1 + 0.8 ṽ/(ṽ + κ/(1 + κ)·0.8)` when lengthening, which tends to 1.8 and joins the
/// shortening branch with the same slope 5 at `ṽ = 0`; the parallel spring `k (l − l₀)` acts
/// beyond `l₀`. The clips at zero are smoothed as `½(y + √(y² + ε²))` (ε = 10⁻² for `f_l`,
/// 10⁻³ for `f_v` and the spring) so that Newton and interior-point solvers see continuous
/// slopes; this moves each curve by at most ε/2.
pub mod path_hill {
    use motus_core::Real;

    const KAPPA: f64 = 0.25;
    /// The lengthening branch's shape: `0.8 κ/(1 + κ)`, so both branches have slope
    /// `1 + 1/κ = 5` at zero velocity.
    const KAPPA_LENGTHENING: f64 = 0.8 * KAPPA / (1.0 + KAPPA);
    const EPS_ACTIVE: f64 = 1e-2;
    const EPS: f64 = 1e-3;

    fn positive<T: Real>(y: T, eps: f64) -> T {
        (y + (y * y + T::c(eps * eps)).sqrt()) * T::c(0.5)
    }

    /// Active force-length factor at normalized fiber length `l`, half-width `w`.
    pub fn active_force_length<T: Real>(l: T, width: f64) -> T {
        let x = (l - T::c(1.0)) / T::c(width);
        positive(T::c(1.0) - x * x, EPS_ACTIVE)
    }

    /// Parallel spring force (normalized by `F_max`) at normalized fiber length `l`: the
    /// normalized stiffness `k̃ = k l_opt / F_max` times the stretch beyond `1 − w`.
    pub fn passive_force_length<T: Real>(l: T, width: f64, stiffness: f64) -> T {
        T::c(stiffness) * positive(l - T::c(1.0 - width), EPS)
    }

    /// Force-velocity factor at normalized fiber velocity `v` (lengthening positive, in
    /// maximal contraction velocities).
    pub fn force_velocity<T: Real>(v: T) -> T {
        if v.value() < 0.0 {
            // shifted so that the branch meets the lengthening one exactly at zero velocity
            let at_zero = 0.5 * (1.0 + (1.0 + EPS * EPS).sqrt()) - 1.0;
            positive((T::c(1.0) + v) / (T::c(1.0) - v / T::c(KAPPA)), EPS) - T::c(at_zero)
        } else {
            T::c(1.0) + T::c(0.8) * v / (v + T::c(KAPPA_LENGTHENING))
        }
    }

    /// The velocity at which [`force_velocity`] equals `fv` (unsmoothed branches).
    pub fn force_velocity_inverse(fv: f64) -> f64 {
        if fv <= 1.0 {
            (fv - 1.0) / (1.0 + fv / KAPPA)
        } else {
            KAPPA_LENGTHENING * (fv - 1.0) / (1.8 - fv).max(1e-12)
        }
    }
}

impl MuscleCurves {
    /// Active force-length multiplier at normalized fiber length `l`.
    pub fn active_force_length(&self, l: f64) -> f64 {
        match *self {
            MuscleCurves::Thelen2003 { kshape_active, .. } => (-(l - 1.0).powi(2) / kshape_active).exp(),
            MuscleCurves::Millard2012(m) => m.active.eval(l).0,
            MuscleCurves::DeGroote2016 { active_force_width_scale, .. } => de_groote::active_force_length(l, active_force_width_scale),
            MuscleCurves::PathHill { width, .. } => path_hill::active_force_length(l, width),
        }
    }

    /// Passive force-length multiplier at normalized fiber length `l`.
    pub fn passive_force_length(&self, l: f64) -> f64 {
        match *self {
            MuscleCurves::Thelen2003 { kshape_passive, fmax_muscle_strain, .. } => {
                if l > 1.0 {
                    ((kshape_passive * (l - 1.0) / fmax_muscle_strain).exp() - 1.0) / (kshape_passive.exp() - 1.0)
                } else {
                    0.0
                }
            }
            MuscleCurves::Millard2012(m) => m.passive.eval(l).0,
            MuscleCurves::DeGroote2016 { passive_strain, .. } => de_groote::passive_force_length(l, passive_strain),
            MuscleCurves::PathHill { width, passive_stiffness } => path_hill::passive_force_length(l, width, passive_stiffness),
        }
    }

    /// Tendon force multiplier at normalized tendon length `l`.
    pub fn tendon_force_length(&self, l: f64) -> f64 {
        match *self {
            MuscleCurves::Thelen2003 { fmax_tendon_strain: e0, .. } => {
                let x = l - 1.0;
                let (k_toe, f_toe): (f64, f64) = (3.0, 0.33);
                let e3 = 3.0f64.exp();
                let e_toe = 99.0 * e0 * e3 / (166.0 * e3 - 67.0);
                let k_lin = 0.67 / (e0 - e_toe);
                if x > e_toe {
                    k_lin * (x - e_toe) + f_toe
                } else if x > 0.0 {
                    f_toe / (k_toe.exp() - 1.0) * ((k_toe * x / e_toe).exp() - 1.0)
                } else {
                    0.0
                }
            }
            MuscleCurves::Millard2012(m) => m.tendon.eval(l).0,
            MuscleCurves::DeGroote2016 { tendon_strain, .. } => de_groote::tendon_force_length(l, tendon_strain),
            // Roller et al.'s muscles have rigid tendons; should one be made compliant, it
            // gets De Groote's default tendon.
            MuscleCurves::PathHill { .. } => de_groote::tendon_force_length(l, 0.049),
        }
    }

    /// Force-velocity multiplier at normalized fiber velocity `v` (lengthening positive,
    /// in units of `v_max l₀ᴹ`) and activation `a`.
    pub fn force_velocity(&self, v: f64, a: f64) -> f64 {
        match *self {
            MuscleCurves::Thelen2003 { af, flen, .. } => {
                let v = v / (0.25 + 0.75 * a);
                if v <= 0.0 {
                    ((1.0 + v) / (1.0 - v / af)).max(0.0)
                } else {
                    let k = v * (2.0 + 2.0 / af);
                    (k * flen + flen - 1.0) / (k + flen - 1.0)
                }
            }
            MuscleCurves::Millard2012(m) => m.velocity.eval(v).0,
            MuscleCurves::DeGroote2016 { .. } => de_groote::force_velocity(v),
            MuscleCurves::PathHill { .. } => path_hill::force_velocity(v),
        }
    }

    /// The force-velocity multiplier and its slope `∂f_V/∂ṽ`, for the curves that have fiber
    /// damping (Millard 2012, De Groote 2016; neither depends on activation).
    fn force_velocity_and_slope(&self, v: f64) -> Option<(f64, f64)> {
        match *self {
            MuscleCurves::Millard2012(m) => Some(m.velocity.eval(v)),
            MuscleCurves::DeGroote2016 { .. } => {
                let x = DG_D[1] * v + DG_D[2];
                Some((de_groote::force_velocity(v), DG_D[0] * DG_D[1] / (x * x + 1.0).sqrt()))
            }
            MuscleCurves::Thelen2003 { .. } | MuscleCurves::PathHill { .. } => None,
        }
    }

    fn damping(&self) -> f64 {
        match *self {
            MuscleCurves::DeGroote2016 { fiber_damping, .. } => fiber_damping,
            MuscleCurves::Millard2012(m) => m.fiber_damping,
            MuscleCurves::Thelen2003 { .. } | MuscleCurves::PathHill { .. } => 0.0,
        }
    }
}

impl Muscle {
    fn check(&self, activation: f64, length: f64, speed: f64) -> Result<(), MuscleError> {
        let bad = |what: String| Err(MuscleError::BadInput { muscle: self.name.clone(), what });
        if !(0.0..=1.0).contains(&activation) {
            return bad(format!("activation {activation} is outside [0, 1]"));
        }
        if !length.is_finite() || !speed.is_finite() {
            return bad("muscle-tendon length and speed must be finite".into());
        }
        Ok(())
    }

    fn fiber_width(&self) -> f64 {
        self.optimal_fiber_length * self.pennation_angle_at_optimal.sin()
    }

    fn state_at(&self, activation: f64, fiber_length: f64, tendon_length: f64, fiber_velocity: f64) -> FiberState {
        let l0 = self.optimal_fiber_length;
        let w = self.fiber_width();
        let sin = (w / fiber_length).min(1.0);
        let cos = (1.0 - sin * sin).sqrt();
        let v_norm = fiber_velocity / (self.max_contraction_velocity * l0);
        let c = &self.curves;
        let fal = c.active_force_length(fiber_length / l0);
        let fpe = c.passive_force_length(fiber_length / l0);
        let fv = c.force_velocity(v_norm, activation);
        let mut fiber_force = self.max_isometric_force * (activation * fal * fv + fpe + c.damping() * v_norm);
        if matches!(c, MuscleCurves::Millard2012(_)) {
            // Millard's fibers cannot push (OpenSim clamps the damped fiber force at zero).
            fiber_force = fiber_force.max(0.0);
        }
        FiberState {
            fiber_length,
            pennation_angle: sin.asin(),
            tendon_length,
            fiber_velocity,
            active_force_length: fal,
            passive_force_length: fpe,
            force_velocity: fv,
            fiber_force,
            tendon_force: fiber_force * cos,
        }
    }

    /// The fiber state at activation `activation`, path length `length` (m) and lengthening
    /// speed `speed` (m/s): [`rigid_tendon`](Self::rigid_tendon) for a rigid tendon, else
    /// [`static_equilibrium`](Self::static_equilibrium) (its tendon force is what the
    /// muscle pulls with).
    pub fn fiber_state(&self, activation: f64, length: f64, speed: f64) -> Result<FiberState, MuscleError> {
        if self.rigid_tendon {
            self.rigid_tendon(activation, length, speed)
        } else {
            self.static_equilibrium(activation, length)
        }
    }

    /// Fiber state and force with a rigid tendon (`lᵀ = lₛᵀ`) at muscle-tendon length
    /// `length` (m) and lengthening speed `speed` (m/s).
    pub fn rigid_tendon(&self, activation: f64, length: f64, speed: f64) -> Result<FiberState, MuscleError> {
        self.check(activation, length, speed)?;
        let along = length - self.tendon_slack_length;
        if along <= 0.0 {
            return Err(MuscleError::TooShort { muscle: self.name.clone(), length, slack: self.tendon_slack_length });
        }
        let w = self.fiber_width();
        let fiber_length = (along * along + w * w).sqrt();
        let fiber_velocity = speed * along / fiber_length;
        Ok(self.state_at(activation, fiber_length, self.tendon_slack_length, fiber_velocity))
    }

    /// Fiber state and force with an elastic tendon at static equilibrium (fiber velocity
    /// zero): the fiber length where `F₀ f_T(lᵀ/lₛᵀ) = F₀ (a f_L + f_PE) cos α`, found by
    /// bisection on the fiber length (the residual increases with it).
    pub fn static_equilibrium(&self, activation: f64, length: f64) -> Result<FiberState, MuscleError> {
        self.check(activation, length, 0.0)?;
        let w = self.fiber_width();
        let tendon_of = |lm: f64| length - (lm * lm - w * w).max(0.0).sqrt();
        let residual = |lm: f64| {
            let s = self.state_at(activation, lm, tendon_of(lm), 0.0);
            s.tendon_force - self.max_isometric_force * self.curves.tendon_force_length(s.tendon_length / self.tendon_slack_length)
        };
        let lo = w.max(1e-3 * self.optimal_fiber_length) * (1.0 + 1e-12);
        let mut hi = (length * length + w * w).sqrt();
        if residual(lo) > 0.0 {
            hi = lo;
        }
        let lm = bisect(residual, lo, hi);
        Ok(self.state_at(activation, lm, tendon_of(lm), 0.0))
    }
}

impl MuscleCurves {
    /// Normalized fiber velocity at which the active fiber force `a f_L f_V` equals `force`
    /// (normalized by `F₀`): the inverse of the force-velocity relation. Thelen 2003 uses the
    /// paper's eq. 6 with OpenSim's linear extrapolation beyond `f_V ≤ 0` and
    /// `f_V ≥ 0.95 F_len`; De Groote 2016 its closed-form inverse; Millard 2012 bisection on
    /// its curve within `[−1, 1]`.
    pub fn force_velocity_inverse(&self, force: f64, a: f64, fal: f64) -> f64 {
        match *self {
            MuscleCurves::Thelen2003 { af, flen, .. } => {
                let afl = a * fal;
                let scale = 0.25 + 0.75 * a;
                let b_of = |fm: f64| if fm <= afl { (afl + fm / af, 1.0 / af) } else { ((2.0 + 2.0 / af) * (afl * flen - fm) / (flen - 1.0), -(2.0 + 2.0 / af) / (flen - 1.0)) };
                let threshold = 0.95 * afl * flen;
                if force > 0.0 && force < threshold {
                    scale * (force - afl) / b_of(force).0
                } else {
                    let f0 = if force <= 0.0 { 0.0 } else { threshold };
                    let (b, db) = b_of(f0);
                    let v0 = scale * (f0 - afl) / b;
                    let slope = scale / b - scale * (f0 - afl) / (b * b) * db;
                    v0 + slope * (force - f0)
                }
            }
            MuscleCurves::DeGroote2016 { .. } => {
                let fv = force / (a * fal);
                (((fv - DG_D[3]) / DG_D[0]).sinh() - DG_D[2]) / DG_D[1]
            }
            MuscleCurves::Millard2012(m) => {
                let fv = force / (a * fal);
                bisect(|v| m.velocity.eval(v).0 - fv, -1.0, 1.0)
            }
            MuscleCurves::PathHill { .. } => path_hill::force_velocity_inverse(force / (a * fal)),
        }
    }
}

impl Muscle {
    /// The fiber state of an equilibrium model whose state is the fiber length: at activation
    /// `a`, fiber length `fiber_length` and muscle-tendon length `length`, the tendon force
    /// `F₀ f_T(lᵀ/lₛᵀ)` fixes the fiber force, and the fiber velocity follows from the inverse
    /// force-velocity relation (Thelen 2003 eqs. 6-7; De Groote's inverse, with fiber damping
    /// solved by bisection). The returned forces are the tendon's, `F₀ f_T` and `F₀ f_T / cos α`
    /// along the fiber, and `force_velocity` is the multiplier that balances them (beyond the
    /// curve's asymptotes where the extrapolated velocity applies, as OpenSim reports it).
    pub fn equilibrium_velocity(&self, activation: f64, fiber_length: f64, length: f64) -> Result<FiberState, MuscleError> {
        self.check(activation, length, 0.0)?;
        let w = self.fiber_width();
        if !(fiber_length > w && fiber_length.is_finite()) {
            return Err(MuscleError::BadInput {
                muscle: self.name.clone(),
                what: format!("fiber length {fiber_length} m must exceed the fiber width {w} m"),
            });
        }
        let l0 = self.optimal_fiber_length;
        let cos = (1.0 - (w / fiber_length).powi(2)).sqrt();
        let tendon_length = length - fiber_length * cos;
        let ft = self.curves.tendon_force_length(tendon_length / self.tendon_slack_length);
        let fal = self.curves.active_force_length(fiber_length / l0);
        let fpe = self.curves.passive_force_length(fiber_length / l0);
        let active = ft / cos - fpe;
        let a = activation.max(1e-6);
        let damping = self.curves.damping();
        let v_norm = if damping == 0.0 {
            self.curves.force_velocity_inverse(active, a, fal)
        } else {
            // The residual rises at least as fast as the damping and f_V(0) = 1, so the root
            // lies within |a f_L − active| / damping of zero.
            let reach = (a * fal - active).abs() / damping * (1.0 + 1e-9) + 1e-12;
            let curves = self.curves;
            newton_bisect(
                |v| {
                    let (fv, slope) = curves.force_velocity_and_slope(v).unwrap_or((f64::NAN, f64::NAN));
                    (a * fal * fv + damping * v - active, a * fal * slope + damping)
                },
                -reach,
                reach,
            )
        };
        Ok(FiberState {
            fiber_length,
            pennation_angle: (w / fiber_length).min(1.0).asin(),
            tendon_length,
            fiber_velocity: v_norm * self.max_contraction_velocity * l0,
            active_force_length: fal,
            passive_force_length: fpe,
            force_velocity: (active - damping * v_norm) / (a * fal),
            fiber_force: self.max_isometric_force * ft / cos,
            tendon_force: self.max_isometric_force * ft,
        })
    }
}

/// The root of an increasing `f` (value and slope) in `[lo, hi]`: Newton steps while they stay
/// inside the shrinking bracket, bisection otherwise, to round-off.
fn newton_bisect(f: impl Fn(f64) -> (f64, f64), mut lo: f64, mut hi: f64) -> f64 {
    let mut x = 0.5 * (lo + hi);
    for _ in 0..200 {
        let (r, slope) = f(x);
        if r == 0.0 {
            return x;
        }
        if r > 0.0 {
            hi = x;
        } else {
            lo = x;
        }
        let newton = x - r / slope;
        let next = if slope > 0.0 && newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
        if (next - x).abs() <= 4.0 * f64::EPSILON * x.abs().max(1e-12) || hi - lo <= 1e-15 * hi.abs().max(1e-300) {
            return next;
        }
        x = next;
    }
    x
}

/// The root of an increasing `f` in `[lo, hi]`, by bisection to round-off.
fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
        if hi - lo <= 1e-15 * hi.abs().max(1e-300) {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// First-order activation dynamics (Thelen 2003; OpenSim's
/// `MuscleFirstOrderActivationDynamicModel`): `ȧ = (u − a)/τ` with
/// `τ = τ_act (0.5 + 1.5 a)` when `u > a`, else `τ_deact / (0.5 + 1.5 a)`; `a` is first
/// clamped to `[a_min, 1]` and `u` to `[0, 1]`.
pub fn activation_rate(excitation: f64, activation: f64, tau_activation: f64, tau_deactivation: f64, minimum: f64) -> f64 {
    let a = activation.clamp(minimum, 1.0);
    let u = excitation.clamp(0.0, 1.0);
    let tau = if u > a { tau_activation * (0.5 + 1.5 * a) } else { tau_deactivation / (0.5 + 1.5 * a) };
    (u - a) / tau
}
