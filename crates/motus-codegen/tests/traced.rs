//! The traced programs against the generic algorithms they were traced from, on every
//! built-in model at random states.

use motus_codegen::functions::generic;
use motus_codegen::{program, Function};
use motus_muscle::Musculoskeletal;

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

/// A random input for `function`: coordinates in [-1, 1] (unit quaternions), speeds,
/// accelerations and torques in [-2, 2].
fn random_input(system: &Musculoskeletal, function: Function, rng: &mut Rng) -> Vec<f64> {
    let model = &system.model;
    let mut q: Vec<f64> = (0..model.nq).map(|_| rng.uniform(-1.0, 1.0)).collect();
    model.normalize(&mut q);
    if matches!(function, Function::Rnea | Function::Aba) {
        q.extend((0..2 * model.nv).map(|_| rng.uniform(-2.0, 2.0)));
    }
    q
}

/// Largest difference relative to the largest entry (or 1).
fn relative_error(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / scale
}

fn system(spec: &str) -> Musculoskeletal {
    motus_io::load_system(spec).unwrap().system
}

/// Every function of every built-in model (the driver's moment arms excepted: its human
/// hangs from the car by a free joint that is not the root, whose moment arms the generator
/// refuses by name).
#[test]
fn traced_programs_equal_the_generic_algorithms() {
    let mut rng = Rng(7);
    for spec in ["builtin:arm2", "builtin:arm5", "builtin:human40", "builtin:shoulder11", "builtin:human40_hill", "builtin:driver"] {
        let system = system(spec);
        for function in Function::ALL {
            if function.needs_muscles() && system.muscles.is_empty() {
                continue;
            }
            if spec == "builtin:driver" && function == Function::MomentArms {
                let refused = program(&system, function).unwrap_err().to_string();
                assert!(refused.contains("ball joint 'pelvis_free'"), "{refused}");
                continue;
            }
            let p = program(&system, function).unwrap_or_else(|e| panic!("{spec}: {e}"));
            let mut worst: f64 = 0.0;
            for _ in 0..10 {
                let x = random_input(&system, function, &mut rng);
                let ours = p.evaluate(&x).unwrap_or_else(|| panic!("{spec} {}: a check failed", function.name()));
                let theirs = generic(&system, function, &x).unwrap();
                assert_eq!(ours.len(), theirs.len());
                worst = worst.max(relative_error(&ours, &theirs));
            }
            println!("{spec} {}: {} operations, relative error {worst:.1e}", function.name(), p.flops());
            assert!(worst < 1e-12, "{spec} {}: relative error {worst:e}", function.name());
        }
    }
}
