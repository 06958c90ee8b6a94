//! The built-in 5-DOF arm is human40's right arm on a fixed, upright trunk: its mass matrix
//! and gravity torques equal the right-arm block of human40's at the same arm angles, with
//! the rest of the body standing (the block depends only on the arm's bodies and the
//! shoulder's pose).

use motus_core::models::{arm5, human40};
use motus_core::{crba, generalized_gravity, Data};

#[test]
fn arm5_is_human40s_right_arm() {
    let (a, h) = (arm5(), human40());
    assert_eq!(a.nv, 5);
    let names = ["shoulder_flexion", "shoulder_adduction", "shoulder_rotation", "elbow_flexion", "pronation"];
    let (mut da, mut dh) = (Data::new(&a), Data::new(&h));
    let mut seed = 3u64;
    let mut rand = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut worst = 0.0f64;
    for _ in 0..20 {
        let mut qa = a.default_q();
        let mut qh = h.default_q();
        for n in names {
            let c = a.coordinates().find(|c| c.name == n).unwrap();
            let x = c.range[0] + (c.range[1] - c.range[0]) * rand();
            qa[a.q_index(n).unwrap()] = x;
            qh[h.q_index(&format!("{n}_r")).unwrap()] = x;
        }
        let ma = crba(&a, &mut da, &qa).clone();
        let mh = crba(&h, &mut dh, &qh).clone();
        let ga = generalized_gravity(&a, &mut da, &qa).clone();
        let gh = generalized_gravity(&h, &mut dh, &qh).clone();
        for ni in names {
            let hi = h.v_index(&format!("{ni}_r")).unwrap();
            worst = worst.max((ga[a.v_index(ni).unwrap()] - gh[hi]).abs());
            for nj in names {
                let hj = h.v_index(&format!("{nj}_r")).unwrap();
                worst = worst.max((ma[(a.v_index(ni).unwrap(), a.v_index(nj).unwrap())] - mh[(hi, hj)]).abs());
            }
        }
    }
    assert!(worst < 1e-12, "{worst}");
    let hand = a.body_id("hand").unwrap();
    let mass: f64 = a.bodies.iter().map(|b| b.mass).sum();
    let human_arm: f64 = ["upper_arm_r", "forearm_r", "hand_r"].iter().map(|n| h.bodies[h.body_id(n).unwrap()].mass).sum();
    assert!((mass - human_arm).abs() < 1e-12 && a.bodies[hand].mass > 0.0);
}
