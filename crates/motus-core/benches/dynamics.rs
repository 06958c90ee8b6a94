//! Criterion benchmarks of the core algorithms on the 40-DOF human (`cargo bench -p motus-core`).
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use motus_core::{aba, crba, forward_kinematics, models, rnea, Data, DynamicsDerivatives};

fn states(model: &motus_core::Model) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut q = model.default_q();
    for (k, x) in q.iter_mut().enumerate() {
        *x += 0.3 * ((k as f64) * 1.7).sin();
    }
    model.normalize(&mut q);
    let v: Vec<f64> = (0..model.nv).map(|k| ((k as f64) * 0.9).cos()).collect();
    let a: Vec<f64> = (0..model.nv).map(|k| ((k as f64) * 1.3).sin()).collect();
    (q, v, a)
}

fn bench(c: &mut Criterion) {
    let model = models::human40();
    let mut data = Data::<f64>::new(&model);
    let (q, v, a) = states(&model);
    let mut g = c.benchmark_group("human40");
    g.bench_function("forward_kinematics", |b| b.iter(|| forward_kinematics(&model, &mut data, black_box(&q), black_box(&v), black_box(&a))));
    g.bench_function("rnea", |b| b.iter(|| rnea(&model, &mut data, black_box(&q), black_box(&v), black_box(&a), None)[0]));
    g.bench_function("crba", |b| b.iter(|| crba(&model, &mut data, black_box(&q))[(0, 0)]));
    g.bench_function("aba", |b| b.iter(|| aba(&model, &mut data, black_box(&q), black_box(&v), black_box(&a), None).map(|x| x[0]).ok()));
    let mut d = DynamicsDerivatives::new(&model);
    g.bench_function("rnea_derivatives", |b| b.iter(|| d.rnea_derivatives(&model, black_box(&q), black_box(&v), black_box(&a))));
    g.bench_function("aba_derivatives", |b| b.iter(|| d.aba_derivatives(&model, black_box(&q), black_box(&v), black_box(&a)).ok()));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
