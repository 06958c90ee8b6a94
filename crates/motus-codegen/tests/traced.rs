//! The traced programs against the generic algorithms they were traced from, on every
//! built-in model at random states.

use motus_codegen::functions::{generic, random_inputs};
use motus_codegen::{program, Function};
use motus_muscle::Musculoskeletal;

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
/// refuses by name), and of OpenSim's Arm26 (its one via-point muscle); Gait10dof18musc's spline knees are
/// refused by name.
#[test]
fn traced_programs_equal_the_generic_algorithms() {
    let models = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/models/opensim");
    let arm26 = models.join("arm26.osim").display().to_string();
    let gait = models.join("gait10dof18musc_subject01.osim").display().to_string();
    for spec in ["builtin:arm2", "builtin:arm5", "builtin:human40", "builtin:shoulder11", "builtin:human40_hill", "builtin:driver", &arm26, &gait] {
        let system = system(spec);
        for function in Function::ALL {
            if function.needs_muscles() && motus_codegen::functions::generated_muscles(&system).is_empty() {
                continue;
            }
            if spec == gait {
                let refused = program(&system, function).unwrap_err().to_string();
                assert!(refused.contains("spline functions of a coordinate in the joints knee_r, knee_l"), "{refused}");
                continue;
            }
            if spec == "builtin:driver" && function == Function::MomentArms {
                let refused = program(&system, function).unwrap_err().to_string();
                assert!(refused.contains("ball joint 'pelvis_free'"), "{refused}");
                continue;
            }
            let p = program(&system, function).unwrap_or_else(|e| panic!("{spec}: {e}"));
            let mut worst: f64 = 0.0;
            for x in random_inputs(&system.model, &p, 10, 7) {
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
