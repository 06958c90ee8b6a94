//! Natural-coordinate mechanism: restitution of a known motion, velocity and acceleration
//! problems against finite differences, inverse dynamics against a closed-form pendulum, the
//! momentum laws and Newton-Euler joint loads.

use motus_analysis::natural::analysis::{analyse, AnalysisOptions};
use motus_analysis::natural::{add_external_loads, dynamic_residual, ExternalLoad, element_states, joint_loads, BodySpec, ElementSpec, JointSpec, Mechanism, MechanismError, MechanismSpec, Workspace};
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

fn rot(axis: Vector3<f64>, angle: f64) -> Matrix3<f64> {
    Rotation3::from_axis_angle(&Unit::new_normalize(axis), angle).into_inner()
}

/// The pose of a three-element leg (pelvis floating, Cardan hip, revolute knee) at time `t`:
/// points O, Hip, Knee, Ankle; vectors PelvisV, HipU (pelvis), HipV (thigh), KneeV.
struct Leg;

impl Leg {
    fn channels(t: f64) -> [f64; 9] {
        [0.4 * (1.3 * t).sin(), 0.3 * (0.7 * t).cos(), 0.9 + 0.5 * (2.0 * t).sin(), 0.2 * t, 1.0 + 0.02 * (3.0 * t).sin(), 0.1 * t * t, 0.1 * (t).sin(), 0.2 * (0.5 * t).cos(), 0.3 * t]
    }

    fn pose(t: f64) -> (Vec<Vector3<f64>>, Vec<Vector3<f64>>) {
        let c = Self::channels(t);
        let r0 = rot(Vector3::x(), c[6]) * rot(Vector3::y(), c[7]) * rot(Vector3::z(), c[8]);
        let p0 = Vector3::new(c[3], c[4], c[5]);
        let u = r0 * Vector3::z();
        let rh = r0 * rot(Vector3::z(), c[0]) * rot(Vector3::x(), c[1]);
        let v = rh * Vector3::x();
        let knee_axis = rh * Vector3::new(0.0, 0.2, 1.0).normalize();
        let rk = rh * rot(Vector3::new(0.0, 0.2, 1.0), c[2]);
        let hip = p0 + r0 * Vector3::new(0.05, -0.08, 0.09);
        let knee = hip + rh * Vector3::new(0.01, -0.42, 0.02);
        let ankle = knee + rk * Vector3::new(-0.02, -0.40, 0.0);
        (vec![p0, hip, knee, ankle], vec![r0 * Vector3::x(), u, v, knee_axis])
    }

    fn spec(times: &[f64]) -> MechanismSpec {
        let poses: Vec<_> = times.iter().map(|&t| Self::pose(t)).collect();
        let names = ["O", "Hip", "Knee", "Ankle"];
        let vnames = ["PelvisV", "HipU", "HipV", "KneeV"];
        let body = |a: usize, b: usize, mass: f64| BodySpec {
            mass,
            com: poses.iter().map(|(p, _)| p[a] + 0.43 * (p[b] - p[a])).collect(),
            axis_from: poses.iter().map(|(p, _)| p[a]).collect(),
            axis_to: poses.iter().map(|(p, _)| p[b]).collect(),
            k_long: 0.15,
            k_transverse: 0.32,
        };
        let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        MechanismSpec {
            points: names.iter().enumerate().map(|(i, n)| (n.to_string(), poses.iter().map(|(p, _)| p[i]).collect())).collect(),
            vectors: vnames.iter().enumerate().map(|(i, n)| (n.to_string(), poses.iter().map(|(_, v)| v[i]).collect())).collect(),
            elements: vec![
                ElementSpec { name: "Pelvis".into(), points: s(&["O", "Hip"]), vectors: s(&["PelvisV", "HipU"]), body: Some(body(0, 1, 11.0)), locals: vec![] },
                ElementSpec { name: "Thigh".into(), points: s(&["Hip", "Knee"]), vectors: s(&["HipV", "KneeV"]), body: Some(body(1, 2, 8.0)), locals: vec![] },
                ElementSpec { name: "Shank".into(), points: s(&["Knee", "Ankle"]), vectors: s(&["KneeV"]), body: Some(body(2, 3, 3.5)), locals: vec![] },
            ],
            joints: vec![
                JointSpec { name: "Hip".into(), elements: ("Pelvis".into(), "Thigh".into()), point: "Hip".into(), axes: s(&["HipU", "HipV"]) },
                JointSpec { name: "Knee".into(), elements: ("Shank".into(), "Thigh".into()), point: "Knee".into(), axes: s(&["KneeV"]) },
            ],
            base: "Pelvis".into(),
        }
    }
}

fn frames(n: usize, dt: f64) -> Vec<f64> {
    (0..n).map(|k| k as f64 * dt).collect()
}

#[test]
fn builds_constraints_and_channels() {
    let spec = Leg::spec(&frames(30, 0.05));
    let mech = Mechanism::build(&spec).expect("mechanism");
    // Shank: two points and one vector give two directions: an auxiliary vector is added.
    assert_eq!(mech.vector_names.len(), 5);
    assert_eq!(mech.vector_names[4], "Shank.aux");
    let names: Vec<String> = (0..mech.channels.len()).map(|k| motus_analysis::natural::analysis::channel_name(&mech, k)).collect();
    assert_eq!(names, ["Hip.1", "Hip.2", "Knee", "Pelvis.x", "Pelvis.y", "Pelvis.z", "Pelvis.rotx", "Pelvis.roty", "Pelvis.rotz"]);
    assert!(mech.nconstraints() >= mech.ncoords());
}

#[test]
fn kinematic_simulation_restitutes_the_motion_and_differentiates_it() {
    let times = frames(30, 0.05);
    let spec = Leg::spec(&times);
    let mech = Mechanism::build(&spec).expect("mechanism");
    let mut ws = Workspace::new(&mech);
    let n = mech.ncoords();
    // The driving values measured on the exact pose, differentiated by central differences.
    let measure = |t: f64| mech.channel_values(&mech.measured_coordinates(&Leg::spec(&[t]), 0));
    let channels = |t: f64, d: usize| -> Vec<f64> {
        let h = 1e-4;
        match d {
            0 => measure(t),
            1 => measure(t + h).iter().zip(measure(t - h)).map(|(a, b)| (a - b) / (2.0 * h)).collect(),
            _ => measure(t + h).iter().zip(measure(t)).zip(measure(t - h)).map(|((a, b), c)| (a - 2.0 * b + c) / (h * h)).collect(),
        }
    };
    let mut worst = 0.0f64;
    for k in [3usize, 11, 22] {
        let t = times[k];
        let measured = mech.measured_coordinates(&spec, k);
        let mut q = mech.measured_coordinates(&spec, k - 1);
        let it = ws.positions(&mech, &mut q, &channels(t, 0)).expect("positions");
        assert!(it <= 8, "{it} iterations");
        worst = q.iter().zip(&measured).map(|(a, b)| (a - b).abs()).fold(worst, f64::max);
        let (mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n]);
        ws.velocities(&channels(t, 1), &mut qd);
        ws.accelerations(&mech, &q, &qd, [&channels(t, 0), &channels(t, 1), &channels(t, 2)], &mut qdd);
        // Central differences of the restituted positions.
        let h = 1e-3;
        let mut at = |s: f64| {
            let mut x = q.clone();
            ws.positions(&mech, &mut x, &channels(s, 0)).expect("positions");
            x
        };
        let (qp, qm) = (at(t + h), at(t - h));
        for i in 0..n {
            let v = (qp[i] - qm[i]) / (2.0 * h);
            let a = (qp[i] - 2.0 * q[i] + qm[i]) / (h * h);
            assert!((v - qd[i]).abs() < 1e-5, "coordinate {i}: velocity {} vs {v}", qd[i]);
            assert!((a - qdd[i]).abs() < 1e-3, "coordinate {i}: acceleration {} vs {a}", qdd[i]);
        }
    }
    assert!(worst < 1e-9, "restitution error {worst:e}");
}

#[test]
fn ground_reaction_is_the_rate_of_momentum_and_torques_match_newton_euler() {
    let times = frames(61, 0.02);
    let spec = Leg::spec(&times);
    let mech = Mechanism::build(&spec).expect("mechanism");
    let g = Vector3::new(0.0, -9.81, 0.0);
    let a = analyse(&mech, &spec, &times, &AnalysisOptions { step: None, gravity: g, loads: None }, |_| true).expect("analysis");
    let total_mass = 22.5;
    for k in 0..times.len() {
        let (f, m) = a.ground[k];
        let inertial: Vector3<f64> = a.elements[k].iter().map(|s| s.inertial_force).sum();
        let moment: Vector3<f64> = a.elements[k].iter().map(|s| s.inertial_moment - s.first.cross(&g)).sum();
        assert!((f - (inertial - total_mass * g)).norm() < 1e-8 * f.norm(), "frame {k}: {f} vs {}", inertial - total_mass * g);
        assert!((m - moment).norm() < 1e-8 * (1.0 + m.norm()), "frame {k}: moment {m} vs {moment}");
        // Torques from the multipliers equal the Newton-Euler joint moments about the axes.
        let q = &a.q[k];
        let axis = |v: usize| mech.vector(q, v);
        let (hip, knee) = (&a.joints[k][0], &a.joints[k][1]);
        let tau = &a.efforts[k];
        let [hu, hv, kv] = [1, 2, 3].map(axis);
        assert!((tau[0] - hip.moment.dot(&hu)).abs() < 1e-7 * (1.0 + hip.moment.norm()), "hip 1: {} vs {}", tau[0], hip.moment.dot(&hu));
        assert!((tau[1] - hip.moment.dot(&hv)).abs() < 1e-7 * (1.0 + hip.moment.norm()), "hip 2: {} vs {}", tau[1], hip.moment.dot(&hv));
        // The knee joint is declared shank-first; the thigh is its parent from the base.
        assert!((tau[2] - knee.moment.dot(&kv)).abs() < 1e-7 * (1.0 + knee.moment.norm()), "knee: {} vs {}", tau[2], knee.moment.dot(&kv));
    }
    assert!(a.iterations as f64 / (times.len() as f64) < 4.0);
}

#[test]
fn pendulum_torque_matches_the_closed_form() {
    // A link of mass m and length L hangs from the origin and swings about z:
    // τ = (m k² L² + m l²) θ̈ + m g l sin θ with l = L/2.
    let (m, l_len, k) = (2.0, 0.8, 0.3);
    let theta = |t: f64| 0.6 * (2.0 * t).sin();
    let times = frames(15, 0.1);
    let end = |t: f64| l_len * Vector3::new(theta(t).sin(), -theta(t).cos(), 0.0);
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let spec = MechanismSpec {
        points: vec![
            ("O".into(), times.iter().map(|_| Vector3::zeros()).collect()),
            ("X".into(), times.iter().map(|_| Vector3::new(0.0, -1.0, 0.0)).collect()),
            ("E".into(), times.iter().map(|&t| end(t)).collect()),
        ],
        vectors: vec![("Z".into(), times.iter().map(|_| Vector3::z()).collect())],
        elements: vec![
            ElementSpec { name: "Ground".into(), points: s(&["O", "X"]), vectors: s(&["Z"]), body: None, locals: vec![] },
            ElementSpec {
                name: "Link".into(),
                points: s(&["O", "E"]),
                vectors: s(&["Z"]),
                body: Some(BodySpec { mass: m, com: times.iter().map(|&t| end(t) / 2.0).collect(), axis_from: times.iter().map(|_| Vector3::zeros()).collect(), axis_to: times.iter().map(|&t| end(t)).collect(), k_long: 0.05, k_transverse: k }),
                // Local coordinates given by hand (the COMPAMM paper figure 6), in a frame of the link's own.
                locals: vec![("O".into(), false, Vector3::new(0.1, 0.2, 0.0)), ("E".into(), false, Vector3::new(0.1 + l_len, 0.2, 0.0)), ("Z".into(), true, Vector3::new(0.0, 0.0, 2.0))],
            },
        ],
        joints: vec![JointSpec { name: "Pivot".into(), elements: ("Ground".into(), "Link".into()), point: "O".into(), axes: s(&["Z"]) }],
        base: "Ground".into(),
    };
    let mech = Mechanism::build(&spec).expect("mechanism");
    let mut ws = Workspace::new(&mech);
    let n = mech.ncoords();
    let g = Vector3::new(0.0, -9.81, 0.0);
    for &t in &[0.13, 0.71, 1.2] {
        let (th, thd, thdd) = (theta(t), 1.2 * (2.0 * t).cos(), -2.4 * (2.0 * t).sin());
        let mut c = mech.channel_values(&mech.measured_coordinates(&spec, 0));
        c[0] += th;
        let cd = [thd, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let cdd = [thdd, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let mut q = mech.measured_coordinates(&spec, 0);
        ws.positions(&mech, &mut q, &c).expect("positions");
        assert!((mech.point(&q, 2) - end(t)).norm() < 1e-12, "link end {} vs {}", mech.point(&q, 2), end(t));
        let (mut qd, mut qdd, mut r) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        ws.velocities(&cd, &mut qd);
        ws.accelerations(&mech, &q, &qd, [&c, &cd, &cdd], &mut qdd);
        dynamic_residual(&mech, &qdd, &g, &mut r);
        ws.inverse_dynamics(&r);
        let tau = ws.motor_efforts(&mech)[0];
        let l = l_len / 2.0;
        let expected = (m * (k * l_len).powi(2) + m * l * l) * thdd + m * 9.81 * l * th.sin();
        assert!((tau - expected).abs() < 1e-9 * (1.0 + expected.abs()), "t = {t}: τ = {tau}, closed form {expected}");
        // Energy: kinetic ½ I_O θ̇², potential m g l (−cos θ) with the origin as reference.
        let states = element_states(&mech, &q, &qd, &qdd, &g);
        let kinetic = 0.5 * (m * (k * l_len).powi(2) + m * l * l) * thd * thd;
        assert!((states[1].kinetic - kinetic).abs() < 1e-10, "kinetic {} vs {kinetic}", states[1].kinetic);
        assert!((states[1].potential + m * 9.81 * l * th.cos()).abs() < 1e-10);
        let loads = joint_loads(&mech, &q, &states, &g, &[]);
        assert!((loads[0].moment.z - tau).abs() < 1e-9 * (1.0 + tau.abs()));
        // A force at the link's end and a free moment change the torque by −(E × F)_z − M_z.
        let end_point = mech.point(&q, 2);
        let load = ExternalLoad { element: 1, point: end_point, force: Vector3::new(3.0, -2.0, 0.5), moment: Vector3::new(0.2, -0.1, 0.7) };
        add_external_loads(&mech, &q, &[load], &mut r);
        ws.inverse_dynamics(&r);
        let loaded = ws.motor_efforts(&mech)[0];
        let expected = tau - end_point.cross(&load.force).z - load.moment.z;
        assert!((loaded - expected).abs() < 1e-9 * (1.0 + expected.abs()), "with a load: τ = {loaded}, expected {expected}");
        let loads = joint_loads(&mech, &q, &states, &g, &[load]);
        assert!((loads[0].moment.z - loaded).abs() < 1e-9 * (1.0 + loaded.abs()), "joint moment {} vs {loaded}", loads[0].moment.z);
    }
}

#[test]
fn bad_mechanisms_are_reported() {
    let times = frames(10, 0.1);
    let mut spec = Leg::spec(&times);
    spec.joints[1].axes = vec!["HipV".into()];
    match Mechanism::build(&spec) {
        Err(MechanismError::Joint(name, why)) => {
            assert_eq!(name, "Knee");
            assert!(why.contains("Shank") && why.contains("HipV"), "{why}");
        }
        other => panic!("expected a joint error, got {other:?}"),
    }
    let mut spec = Leg::spec(&times);
    spec.joints.pop();
    assert!(matches!(Mechanism::build(&spec), Err(MechanismError::Topology(m)) if m.contains("Shank")));
    let mut spec = Leg::spec(&times);
    spec.elements[2].vectors.clear();
    spec.joints.pop();
    spec.elements[2].points = vec!["Knee".into(), "Ankle".into()];
    assert!(matches!(Mechanism::build(&spec), Err(MechanismError::Element(n, _)) if n == "Shank"));
    let mut spec = Leg::spec(&times);
    spec.elements[0].points[1] = "Nowhere".into();
    assert!(matches!(Mechanism::build(&spec), Err(MechanismError::Unknown(m)) if m.contains("Nowhere")));
}

/// A point missing for 10 frames: the frames are solved with the entities they have. Without
/// the knee point the thigh and shank still show the knee angle through the ankle, so the
/// exact motion is recovered; without the ankle the shank's rotation about the knee axis is
/// seen by nothing, so the knee angle alone is left to the splines.
#[test]
fn frames_with_a_missing_point_are_solved_with_the_others() {
    let times = frames(30, 0.05);
    let gap = 10..20;
    let run = |point: &str| {
        let mut spec = Leg::spec(&times);
        let mech = Mechanism::build(&spec).expect("mechanism");
        if let Some(slot) = spec.points.iter().position(|(n, _)| n == point) {
            gap.clone().for_each(|k| spec.points[slot].1[k] = Vector3::repeat(f64::NAN));
        }
        let options = AnalysisOptions { step: None, gravity: Vector3::new(0.0, -9.81, 0.0), loads: None };
        (analyse(&mech, &spec, &times, &options, |_| true).expect("analysis"), mech)
    };
    let (complete, _) = run("none");
    assert!(complete.gaps.is_empty());
    let error = |a: &motus_analysis::natural::analysis::Analysis, channel: usize| gap.clone().map(|k| (a.channels[k][channel] - complete.channels[k][channel]).abs()).fold(0.0, f64::max);
    let (knee_missing, mech) = run("Knee");
    let knee = (0..mech.channels.len()).find(|&k| motus_analysis::natural::analysis::channel_name(&mech, k) == "Knee").expect("knee channel");
    assert_eq!(knee_missing.gaps.iter().map(|g| g.frame).collect::<Vec<_>>(), gap.clone().collect::<Vec<_>>());
    assert!(knee_missing.gaps.iter().all(|g| g.interpolated.is_empty() && !g.solved.is_empty()), "{:?}", knee_missing.gaps[0]);
    let solved = (0..mech.channels.len()).map(|c| error(&knee_missing, c)).fold(0.0, f64::max);
    // Exact data: only the prior's pull remains, weighed by the 1 mm least scatter assumed.
    assert!(solved < 1e-5, "largest driving-value error {solved:e}");
    let (ankle_missing, _) = run("Ankle");
    assert!(ankle_missing.gaps.iter().all(|g| g.interpolated == [knee] && g.solved.is_empty()), "{:?}", ankle_missing.gaps[0]);
    let interpolated = error(&ankle_missing, knee);
    assert!(interpolated > 100.0 * solved && interpolated < 0.05, "the knee angle interpolated over 0.5 s: {interpolated:e} rad");
}
