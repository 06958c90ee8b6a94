//! Muscle-actuated experiments: the loop of Multon et al. 1997 (figure 2) with its actuation stage.
//! At each control instant the pattern's controller asks for joint torques; static
//! optimization (Rusta et al. 2023, eqs. 42-45) turns them into target activations `a*`; the
//! excitations `u` are those that bring the first-order activation dynamics (Thelen 2003)
//! from `a` to `a*` over one control period `h`, inverting `a(t + h) = u + (a − u) e^{−h/τ}`
//! as computed muscle control does (Thelen & Anderson 2006), clamped to `[0, 1]`; the
//! dynamics then carry the activations between instants, and the muscles apply
//! `τ = Σᵢ rᵢ aᵢ F₀ᵢ f_L f_V cos αᵢ` (rigid tendon) plus the reserve torques the optimization
//! needed. The muscles follow the demand one control period late, and more when their
//! excitation saturates.

use motus_analysis::{ActuatorKind, IdealActuator, StaticOptimization, StaticOptimizationOptions};
use motus_control::Controller;
use motus_core::Model;
use motus_muscle::{activation_rate, Musculoskeletal};

/// Static optimization of experiments: force-length-velocity physiology, no passive forces,
/// squared activations.
pub(crate) const SO_OPTIONS: StaticOptimizationOptions = StaticOptimizationOptions { muscle_physiology: true, passive_forces: false, opensim_millard_pennation: false, exponent: 2.0 };

/// A reserve actuator of `reserve` N·m (or N) per unit control on every coordinate.
pub(crate) fn reserves(m: &Model, reserve: f64) -> Vec<IdealActuator> {
    m.v_names.iter().enumerate().map(|(v, n)| IdealActuator { name: format!("{n}_reserve"), kind: ActuatorKind::Coordinate(v), optimal_force: reserve, control_range: [-1e4, 1e4] }).collect()
}

/// Activation sub-steps per control period (at most 0.5 ms each).
const SUBSTEP: f64 = 5e-4;

/// A controller whose torques are made by the model's muscles.
pub(crate) struct MuscleDrive {
    inner: Box<dyn Controller>,
    system: Musculoskeletal,
    so: StaticOptimization,
    reserves: Vec<IdealActuator>,
    demand: Vec<f64>,
    target: Vec<f64>,
    excitation: Vec<f64>,
    activation: Vec<f64>,
    force: Vec<f64>,
    reserve: Vec<f64>,
    last_t: Option<f64>,
    period: Option<f64>,
    failures: usize,
}

impl MuscleDrive {
    /// Drives `inner`'s torques through the muscles of `system`, with a reserve actuator of
    /// `reserve` N·m per unit control on every coordinate.
    pub(crate) fn new(inner: Box<dyn Controller>, system: Musculoskeletal, reserve: f64) -> Self {
        let m = &system.model;
        let reserves = reserves(m, reserve);
        let so = StaticOptimization::new(&system, SO_OPTIONS);
        let (nm, nv) = (system.muscles.len(), m.nv);
        let floor: Vec<f64> = system.muscles.iter().map(|x| x.minimum_activation).collect();
        Self {
            inner,
            so,
            reserves,
            demand: vec![0.0; nv],
            target: floor.clone(),
            excitation: floor.clone(),
            activation: floor,
            force: vec![0.0; nm],
            reserve: vec![0.0; nv],
            last_t: None,
            period: None,
            failures: 0,
            system,
        }
    }

    /// The excitations that take the activations to the targets in one period `h`.
    fn excite(&mut self, h: f64) {
        for (i, muscle) in self.system.muscles.iter().enumerate() {
            let (a, goal) = (self.activation[i], self.target[i]);
            let tau = if goal > a { muscle.activation_time_constant * (0.5 + 1.5 * a) } else { muscle.deactivation_time_constant / (0.5 + 1.5 * a) };
            let decay = (-h / tau).exp();
            self.excitation[i] = ((goal - a * decay) / (1.0 - decay)).clamp(0.0, 1.0);
        }
    }

    /// Integrates the activations over `dt` under the held excitations (RK4 sub-steps).
    fn activate(&mut self, dt: f64) {
        let steps = (dt / SUBSTEP).ceil().max(1.0) as usize;
        let h = dt / steps as f64;
        for (i, muscle) in self.system.muscles.iter().enumerate() {
            let rate = |a: f64| activation_rate(self.excitation[i], a, muscle.activation_time_constant, muscle.deactivation_time_constant, muscle.minimum_activation);
            let mut a = self.activation[i];
            for _ in 0..steps {
                let k1 = rate(a);
                let k2 = rate(a + 0.5 * h * k1);
                let k3 = rate(a + 0.5 * h * k2);
                let k4 = rate(a + h * k3);
                a += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            }
            self.activation[i] = a.clamp(muscle.minimum_activation, 1.0);
        }
    }
}

impl Controller for MuscleDrive {
    fn torques(&mut self, model: &Model, t: f64, q: &[f64], v: &[f64], tau: &mut [f64]) {
        if let Some(t0) = self.last_t {
            self.activate(t - t0);
            self.period = Some(t - t0);
        }
        self.last_t = Some(t);
        self.demand.fill(0.0);
        self.inner.torques(model, t, q, v, &mut self.demand);
        let nm = self.system.muscles.len();
        match self.so.solve(&self.system, &self.reserves, q, v, &self.demand) {
            Ok(frame) => {
                self.target.copy_from_slice(&frame.controls[..nm]);
                match self.period {
                    Some(h) => self.excite(h),
                    None => {
                        self.activation.copy_from_slice(&self.target);
                        self.excitation.copy_from_slice(&self.target);
                    }
                }
                for i in 0..nm {
                    self.force[i] = self.activation[i] * frame.unit_forces[i];
                }
                self.reserve.copy_from_slice(&frame.forces[nm..]);
            }
            Err(_) => {
                self.failures += 1;
                self.reserve.fill(0.0);
            }
        }
        let arms = self.so.moment_arms();
        for (c, out) in tau.iter_mut().enumerate() {
            *out = (0..nm).map(|i| arms[(i, c)] * self.force[i]).sum::<f64>() + self.reserve[c];
        }
    }

    fn internals(&self) -> Vec<(String, f64)> {
        let mut out = self.inner.internals();
        for (i, muscle) in self.system.muscles.iter().enumerate() {
            out.push((format!("{}_target_activation", muscle.name), self.target[i]));
            out.push((format!("{}_excitation", muscle.name), self.excitation[i]));
            out.push((format!("{}_activation", muscle.name), self.activation[i]));
            out.push((format!("{}_force_N", muscle.name), self.force[i]));
        }
        for (c, name) in self.system.model.v_names.iter().enumerate() {
            out.push((format!("{name}_demand_N_m"), self.demand[c]));
            out.push((format!("{name}_reserve_N_m"), self.reserve[c]));
        }
        out.push(("allocation_failures".into(), self.failures as f64));
        out
    }
}
