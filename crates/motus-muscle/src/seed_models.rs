//! The two simple Hill laws of the seed studies.
//!
//! - [`ViscoHill`], seed 002 (wheelchair propulsion, §2.6.2, eqs. 9-12):
//!   `f = p (1 − c v) α f₀ − p c₀ v` with `p = 0.9 l₀ / (0.9 l₀ + |v|)` and
//!   `c = 0.25 / (0.9 l₀)` for `v ≥ 0`, `2.25 / (0.9 l₀)` for `v < 0`, where `v` is the
//!   contraction (shortening) speed, `α` the activation and `c₀` the intrinsic viscosity.
//! - [`PathHill`], seed 004 (digital human braking, §2.1, eqs. 1-2):
//!   `F = f_l(l) f_v(l̇) u F_max + k (l − l₀)` on a piecewise-linear path. The paper gives
//!   `f_l` and `f_v` only as plots; here `f_l` is the parabola through `(l₀, 0)`, `(l_opt, 1)`
//!   and `(2 l_opt − l₀, 0)` (zero outside), `f_v` is Hill's hyperbola
//!   `(1 − l̇/v_max) / (1 + l̇/(κ v_max))` with `κ = 0.25` when shortening (`l̇ < 0`, zero at
//!   `l̇ = v_max < 0`) and `1 + 0.8 l̇ / (l̇ + κ |v_max|)` when lengthening (tending to 1.8),
//!   and the parallel spring acts only when stretched beyond `l₀`.

/// Seed 002's visco-elastic Hill law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViscoHill {
    /// Maximum isometric force f₀ (N).
    pub max_force: f64,
    /// Rest length l₀ (m).
    pub rest_length: f64,
    /// Intrinsic viscosity c₀ (N·s/m).
    pub viscosity: f64,
}

impl ViscoHill {
    /// `p` of eq. 10 at contraction speed `v` (m/s, shortening positive).
    pub fn p(&self, v: f64) -> f64 {
        0.9 * self.rest_length / (0.9 * self.rest_length + v.abs())
    }

    /// `c` of eq. 11 (1/(m/s)).
    pub fn c(&self, v: f64) -> f64 {
        if v >= 0.0 {
            0.25 / (0.9 * self.rest_length)
        } else {
            2.25 / (0.9 * self.rest_length)
        }
    }

    /// Muscle force (N) at activation `a` ∈ [0, 1] and contraction speed `v` (eq. 9).
    pub fn force(&self, a: f64, v: f64) -> f64 {
        let p = self.p(v);
        p * (1.0 - self.c(v) * v) * a * self.max_force - p * self.viscosity * v
    }
}

const KAPPA: f64 = 0.25;

/// Seed 004's Hill law on a point-to-point path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathHill {
    /// Maximum isometric force F_max (N).
    pub max_force: f64,
    /// Optimal length l_opt (m).
    pub optimal_length: f64,
    /// Minimum length l₀, where the contractile force vanishes and the parallel spring
    /// starts (m).
    pub minimum_length: f64,
    /// Maximum contraction velocity v_max (m/s, negative).
    pub max_velocity: f64,
    /// Parallel spring stiffness k (N/m).
    pub stiffness: f64,
}

impl PathHill {
    /// Force-length factor `f_l(l)`.
    pub fn force_length(&self, l: f64) -> f64 {
        let x = (l - self.optimal_length) / (self.optimal_length - self.minimum_length);
        (1.0 - x * x).max(0.0)
    }

    /// Force-velocity factor `f_v(l̇)` (lengthening positive).
    pub fn force_velocity(&self, v: f64) -> f64 {
        let vmax = self.max_velocity;
        if v < 0.0 {
            ((1.0 - v / vmax) / (1.0 + v / (KAPPA * vmax))).max(0.0)
        } else {
            1.0 + 0.8 * v / (v + KAPPA * vmax.abs())
        }
    }

    /// Muscle force `F_m` (N) at actuation `u` ∈ [0, 1], length `l` and lengthening speed `v`
    /// (eq. 2).
    pub fn force(&self, u: f64, l: f64, v: f64) -> f64 {
        self.force_length(l) * self.force_velocity(v) * u * self.max_force + self.stiffness * (l - self.minimum_length).max(0.0)
    }
}
