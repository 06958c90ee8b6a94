//! Times FK (positions), RNEA, CRBA, ABA and the RNEA derivatives of the built-in 40-DOF human, generic and
//! generated, on the same states in alternating rounds; checks first that both agree.
//!
//! Usage: `codegen-race [REPETITIONS] [ROUNDS]`. Prints one JSON object: per algorithm the
//! median time per call (ns) of each and the range over rounds, and the machine's measured
//! scalar peak rate of double-precision multiply-adds (flop/s).

use motus_core::kinematics::forward_kinematics_position;
use motus_core::{aba, crba, rnea, Data, DynamicsDerivatives};
use std::hint::black_box;
use std::time::Instant;

const STATES: usize = 16;

struct Rng(u64);
impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        lo + (hi - lo) * ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Nanoseconds per call of `f` over every state, `reps` times.
fn time(reps: usize, n: usize, mut f: impl FnMut(usize)) -> f64 {
    for s in 0..n {
        f(s);
    }
    let start = Instant::now();
    for _ in 0..reps {
        for s in 0..n {
            f(s);
        }
    }
    start.elapsed().as_nanos() as f64 / (reps * n) as f64
}

/// Double-precision flop/s of independent scalar multiply-add chains (two flops each):
/// the machine's scalar peak, which straight-line scalar code can approach.
fn scalar_peak() -> f64 {
    let mut acc = [1.0f64, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8, 1.9, 2.0, 2.1];
    let (b, c) = (black_box(0.999999), black_box(1e-7));
    let n = 20_000_000;
    let start = Instant::now();
    for _ in 0..n {
        for a in acc.iter_mut() {
            *a = *a * b + c;
        }
    }
    let secs = start.elapsed().as_secs_f64();
    black_box(acc);
    (2 * acc.len() * n) as f64 / secs
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<usize> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let reps = args.first().copied().unwrap_or(20000);
    let rounds = args.get(1).copied().unwrap_or(5);
    let model = motus_core::models::builtin("human40").expect("the built-in human");
    assert_eq!((model.nq, model.nv), (generated::NQ, generated::NV), "the generated crate is not the built-in human40");
    let mut rng = Rng(3);
    let mut q = vec![[0.0; generated::NQ]; STATES];
    let mut v = vec![[0.0; generated::NV]; STATES];
    let mut a = vec![[0.0; generated::NV]; STATES];
    let mut tau = vec![[0.0; generated::NV]; STATES];
    for s in 0..STATES {
        let mut x: Vec<f64> = (0..model.nq).map(|_| rng.uniform(-1.0, 1.0)).collect();
        model.normalize(&mut x);
        q[s].copy_from_slice(&x);
        for k in 0..model.nv {
            (v[s][k], a[s][k], tau[s][k]) = (rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0), rng.uniform(-20.0, 20.0));
        }
    }
    let mut data = Data::<f64>::new(&model);
    let mut poses = [0.0; 12 * generated::NB];
    let mut out = [0.0; generated::NV];
    let mut mass = [0.0; generated::NV * generated::NV];
    let mut dq = [0.0; generated::NV * generated::NV];
    let mut dv = [0.0; generated::NV * generated::NV];
    let mut derivatives = DynamicsDerivatives::new(&model);
    let close = |x: &[f64], y: &[f64]| {
        let scale = y.iter().fold(1.0f64, |m, e| m.max(e.abs()));
        x.iter().zip(y).all(|(p, r)| (p - r).abs() <= 1e-12 * scale)
    };
    for s in 0..STATES {
        generated::rnea(&q[s], &v[s], &a[s], &mut out);
        assert!(close(&out, rnea(&model, &mut data, &q[s], &v[s], &a[s], None).as_slice()), "generated RNEA differs");
        generated::crba(&q[s], &mut mass);
        assert!(close(&mass, crba(&model, &mut data, &q[s]).transpose().as_slice()), "generated CRBA differs");
        assert!(generated::aba(&q[s], &v[s], &tau[s], &mut out));
        assert!(close(&out, aba(&model, &mut data, &q[s], &v[s], &tau[s], None).unwrap().as_slice()), "generated ABA differs");
        generated::rnea_derivatives(&q[s], &v[s], &a[s], &mut dq, &mut dv);
        derivatives.rnea_derivatives(&model, &q[s], &v[s], &a[s]);
        assert!(close(&dq, derivatives.dtau_dq.transpose().as_slice()) && close(&dv, derivatives.dtau_dv.transpose().as_slice()), "generated RNEA derivatives differ");
    }
    let names = ["fk", "rnea", "crba", "aba", "rnea_derivatives"];
    let mut generic: Vec<Vec<f64>> = vec![vec![]; names.len()];
    let mut gen: Vec<Vec<f64>> = vec![vec![]; names.len()];
    for _ in 0..rounds {
        generic[0].push(time(reps, STATES, |s| {
            forward_kinematics_position(&model, &mut data, black_box(&q[s]));
            black_box(&data.world_from_body);
        }));
        gen[0].push(time(reps, STATES, |s| {
            generated::fk(black_box(&q[s]), &mut poses);
            black_box(&poses);
        }));
        generic[1].push(time(reps, STATES, |s| {
            black_box(rnea(&model, &mut data, black_box(&q[s]), &v[s], &a[s], None));
        }));
        gen[1].push(time(reps, STATES, |s| {
            generated::rnea(black_box(&q[s]), &v[s], &a[s], &mut out);
            black_box(&out);
        }));
        generic[2].push(time(reps, STATES, |s| {
            black_box(crba(&model, &mut data, black_box(&q[s])));
        }));
        gen[2].push(time(reps, STATES, |s| {
            generated::crba(black_box(&q[s]), &mut mass);
            black_box(&mass);
        }));
        generic[3].push(time(reps, STATES, |s| {
            black_box(aba(&model, &mut data, black_box(&q[s]), &v[s], &tau[s], None).is_ok());
        }));
        gen[3].push(time(reps, STATES, |s| {
            black_box(generated::aba(black_box(&q[s]), &v[s], &tau[s], &mut out));
            black_box(&out);
        }));
        generic[4].push(time(reps / 10, STATES, |s| {
            derivatives.rnea_derivatives(&model, black_box(&q[s]), &v[s], &a[s]);
            black_box(&derivatives.dtau_dq);
        }));
        gen[4].push(time(reps / 10, STATES, |s| {
            generated::rnea_derivatives(black_box(&q[s]), &v[s], &a[s], &mut dq, &mut dv);
            black_box(&dq);
        }));
    }
    let range = |v: &[f64]| format!("[{:.1}, {:.1}]", v.iter().cloned().fold(f64::INFINITY, f64::min), v.iter().cloned().fold(0.0, f64::max));
    let mut fields = vec![];
    for k in 0..names.len() {
        fields.push(format!(
            "\"{}\": {{\"generic_ns\": {:.1}, \"generic_range\": {}, \"generated_ns\": {:.1}, \"generated_range\": {}}}",
            names[k],
            median(generic[k].clone()),
            range(&generic[k]),
            median(gen[k].clone()),
            range(&gen[k])
        ));
    }
    fields.push(format!("\"scalar_peak_flops\": {:.3e}", scalar_peak()));
    println!("{{{}}}", fields.join(", "));
}
