//! Times Rusta et al. 2023's NMPC (eqs. 35-41: bounded Levenberg-Marquardt over a receding horizon) on
//! the built-in two-segment arm with a horizon of Np = 10 steps of 10 ms, tracking a 0.8 s
//! minimum-jerk reach at a 100 Hz control rate; ±20 N·m bounds. Timed: every controller call
//! (the optimization) over the 1.2 s motion, repeated 5 times; the plant integration is
//! excluded. Target: 100 control steps per second of wall time.
//!
//! Run: cargo run --release -p motus-control --example time_nmpc

use motus_control::{simulate, Controller, Nmpc, Reference, SimulationOptions};
use motus_core::{models::arm2, Integrator, Model};
use std::time::{Duration, Instant};

/// Times the wrapped controller's calls.
struct Timed<'a> {
    inner: &'a mut Nmpc,
    spent: Duration,
    calls: usize,
}

impl Controller for Timed<'_> {
    fn torques(&mut self, m: &Model, t: f64, q: &[f64], v: &[f64], tau: &mut [f64]) {
        let start = Instant::now();
        self.inner.torques(m, t, q, v, tau);
        self.spent += start.elapsed();
        self.calls += 1;
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let m = arm2();
    let from = vec![11.5f64.to_radians(), 23f64.to_radians()];
    let to = vec![51.5f64.to_radians(), 74.5f64.to_radians()];
    let reference = Reference::MinimumJerk { from: from.clone(), to: to.clone(), start: 0.1, duration: 0.8 };
    let options = SimulationOptions { duration: 1.2, control_rate: 100.0, integrator: Integrator::Rk4 { step: 0.0025 } };
    let mut rates = vec![];
    let mut rms = 0.0;
    for _ in 0..5 {
        let mut nmpc = Nmpc::new(&m, reference.clone(), 10, 0.01, vec![[-20.0, 20.0]; m.nv]);
        let mut timed = Timed { inner: &mut nmpc, spent: Duration::ZERO, calls: 0 };
        let rec = simulate(&m, &mut timed, &from, &[0.0, 0.0], &options)?;
        rates.push(timed.calls as f64 / timed.spent.as_secs_f64());
        let mut sum = 0.0;
        let (mut qd, mut vd, mut ad) = (vec![0.0; m.nv], vec![0.0; m.nv], vec![0.0; m.nv]);
        for (t, q) in rec.time.iter().zip(&rec.q) {
            reference.at(*t, &mut qd, &mut vd, &mut ad);
            sum += q.iter().zip(&qd).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / m.nv as f64;
        }
        rms = (sum / rec.time.len() as f64).sqrt().to_degrees();
    }
    rates.sort_by(f64::total_cmp);
    println!("NMPC, arm2, Np = 10 x 10 ms, 121 control steps: median {:.0} control steps/s of wall time (min {:.0}, max {:.0}); tracking RMS {rms:.3} deg; target 100 steps/s", rates[2], rates[0], rates[4]);
    Ok(())
}
