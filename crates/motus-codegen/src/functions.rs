//! The functions `motus codegen` can generate, each traced from the generic algorithm of
//! motus-core or motus-muscle on the model at hand.

use crate::program::{trace, Array, Program, Reads, TraceError};
use crate::tape::{gradient, Sym};
use motus_core::kinematics::forward_kinematics_position;
use motus_core::model::Model;
use motus_core::{aba, crba, rnea, Data};
use motus_muscle::length::{path_length, Entry};
use motus_muscle::{Musculoskeletal, PointKind};

/// A function the generator knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Function {
    /// Forward kinematics: every body's pose in the ground frame.
    Fk,
    /// Inverse dynamics (recursive Newton-Euler).
    Rnea,
    /// Joint-space inertia matrix (composite rigid bodies).
    Crba,
    /// Forward dynamics (articulated bodies).
    Aba,
    /// Muscle-tendon lengths along the via-point paths.
    MuscleLengths,
    /// Muscle moment arms `−∂l/∂q`.
    MomentArms,
}

impl Function {
    /// Every function, in the order they are generated.
    pub const ALL: [Function; 6] = [Function::Fk, Function::Rnea, Function::Crba, Function::Aba, Function::MuscleLengths, Function::MomentArms];

    /// The name on the command line and in the generated code.
    pub fn name(self) -> &'static str {
        match self {
            Function::Fk => "fk",
            Function::Rnea => "rnea",
            Function::Crba => "crba",
            Function::Aba => "aba",
            Function::MuscleLengths => "muscle_lengths",
            Function::MomentArms => "moment_arms",
        }
    }

    /// The function named `name`.
    pub fn parse(name: &str) -> Option<Function> {
        Function::ALL.into_iter().find(|f| f.name() == name)
    }

    /// Whether it needs muscles.
    pub fn needs_muscles(self) -> bool {
        matches!(self, Function::MuscleLengths | Function::MomentArms)
    }
}

/// A state at which the model is traced: values only matter where the algorithm reads them
/// (ABA's pivots), so it is the model's default pose at rest.
fn sample(model: &Model, extra: usize) -> Vec<f64> {
    let mut x = model.default_q();
    x.resize(model.nq + extra, 0.0);
    x
}

/// Traces `function` on `system`.
pub fn program(system: &Musculoskeletal, function: Function) -> Result<Program, TraceError> {
    let model = &system.model;
    let (nq, nv, nb) = (model.nq, model.nv, model.nbodies());
    let q_doc = "generalized coordinates (rad, m; quaternions w, x, y, z)";
    let v_doc = "generalized velocities (rad/s, m/s; free and ball joints: angular velocity in the child frame)";
    match function {
        Function::Fk => trace(
            "fk",
            "Forward kinematics: for each body, its rotation (row-major 3 × 3, columns the body axes in ground) then its origin in ground (m).",
            vec![Array::new("q", nq, q_doc)],
            vec![Array::new("poses", 12 * nb, "per body: rotation row-major (9), then origin (3, m)")],
            &sample(model, 0),
            Reads::Refuse,
            |x| {
                let mut data = Data::<Sym>::new(model);
                forward_kinematics_position(model, &mut data, x);
                data.world_from_body.iter().flat_map(|p| p.rotation.transpose().iter().copied().chain(p.translation.iter().copied()).collect::<Vec<_>>()).collect()
            },
        ),
        Function::Rnea => trace(
            "rnea",
            "Inverse dynamics: the generalized forces τ = M(q) a + C(q, v) v + g(q) (N·m, N).",
            vec![Array::new("q", nq, q_doc), Array::new("v", nv, v_doc), Array::new("a", nv, "generalized accelerations (rad/s², m/s²)")],
            vec![Array::new("tau", nv, "generalized forces (N·m, N)")],
            &sample(model, 2 * nv),
            Reads::Refuse,
            |x| {
                let mut data = Data::<Sym>::new(model);
                rnea(model, &mut data, &x[..nq], &x[nq..nq + nv], &x[nq + nv..], None).iter().copied().collect()
            },
        ),
        Function::Crba => trace(
            "crba",
            "Joint-space inertia matrix M(q), row-major nv × nv (kg·m², kg·m, kg).",
            vec![Array::new("q", nq, q_doc)],
            vec![Array::new("mass_matrix", nv * nv, "M(q) row-major")],
            &sample(model, 0),
            Reads::Refuse,
            |x| {
                let mut data = Data::<Sym>::new(model);
                crba(model, &mut data, x).transpose().iter().copied().collect()
            },
        ),
        Function::Aba => trace(
            "aba",
            "Forward dynamics: the generalized accelerations a = M(q)⁻¹ (τ − C(q, v) v − g(q)) (rad/s², m/s²); false when a joint's articulated inertia is not positive definite.",
            vec![Array::new("q", nq, q_doc), Array::new("v", nv, v_doc), Array::new("tau", nv, "generalized forces (N·m, N)")],
            vec![Array::new("a", nv, "generalized accelerations (rad/s², m/s²)")],
            &sample(model, 2 * nv),
            Reads::Pivots,
            |x| {
                let mut data = Data::<Sym>::new(model);
                match aba(model, &mut data, &x[..nq], &x[nq..nq + nv], &x[nq + nv..], None) {
                    Ok(a) => a.iter().copied().collect(),
                    Err(_) => vec![Sym::constant(f64::NAN); nv],
                }
            },
        ),
        Function::MuscleLengths => {
            check_paths(system, "muscle_lengths")?;
            trace(
                "muscle_lengths",
                "Muscle-tendon lengths along the via-point paths (m), in muscle order.",
                vec![Array::new("q", nq, q_doc)],
                vec![Array::new("lengths", system.muscles.len(), "muscle-tendon lengths (m)")],
                &sample(model, 0),
                Reads::Refuse,
                |x| lengths(system, x),
            )
        }
        Function::MomentArms => {
            check_paths(system, "moment_arms")?;
            let movable = scalar_coordinates(system)?;
            let nm = system.muscles.len();
            trace(
                "moment_arms",
                "Muscle moment arms r = −∂l/∂q (m or m/rad), row-major muscles × nv; zero for the free base, which moves every path rigidly.",
                vec![Array::new("q", nq, q_doc)],
                vec![Array::new("moment_arms", nm * nv, "moment arms, row-major muscles × nv (m)")],
                &sample(model, 0),
                Reads::Refuse,
                |x| {
                    let l = lengths(system, x);
                    let mut out = vec![Sym::constant(0.0); nm * nv];
                    for (m, lm) in l.iter().enumerate() {
                        let wrt: Vec<Sym> = movable.iter().map(|&(iq, _)| x[iq]).collect();
                        for (g, &(_, iv)) in gradient(*lm, &wrt).into_iter().zip(&movable) {
                            out[m * nv + iv] = -g;
                        }
                    }
                    out
                },
            )
        }
    }
}

/// The lengths of every muscle at `q`, with a free root joint (if any) held at the identity:
/// lengths do not change when the whole body moves rigidly.
fn lengths(system: &Musculoskeletal, x: &[Sym]) -> Vec<Sym> {
    let model = &system.model;
    let mut q = x.to_vec();
    if let Some(root) = rigid_root(model) {
        let j = &model.joints[root];
        for (k, value) in [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0].into_iter().enumerate() {
            q[j.idx_q + k] = Sym::constant(value);
        }
    }
    let mut data = Data::<Sym>::new(model);
    forward_kinematics_position(model, &mut data, &q);
    let mut entries: Vec<Entry<Sym>> = vec![];
    system
        .muscles
        .iter()
        .map(|m| path_length(system, &m.name, &m.path, &data.world_from_body, &q, &mut entries).unwrap_or_else(|_| Sym::constant(f64::NAN)))
        .collect()
}

/// The free joint at the root of the tree, when there is exactly one root and it is free.
fn rigid_root(model: &Model) -> Option<usize> {
    let roots: Vec<usize> = (0..model.nbodies()).filter(|&i| model.bodies[i].parent.is_none()).collect();
    match roots.as_slice() {
        [r] if matches!(model.joints[*r].model, motus_core::joint::JointModel::Free) => Some(*r),
        _ => None,
    }
}

/// The (q index, v index) of every coordinate that is not part of a quaternion joint;
/// refuses quaternion joints other than a free root.
fn scalar_coordinates(system: &Musculoskeletal) -> Result<Vec<(usize, usize)>, TraceError> {
    let model = &system.model;
    let root = rigid_root(model);
    let mut out = vec![];
    for (i, j) in model.joints.iter().enumerate() {
        if j.model.has_quaternion() {
            if Some(i) != root {
                return Err(TraceError::Unsupported { function: "moment_arms".into(), what: format!("the ball joint '{}' (moment arms about quaternion joints)", j.name) });
            }
            continue;
        }
        out.extend((0..j.nq).map(|k| (j.idx_q + k, j.idx_v + k)));
    }
    Ok(out)
}

/// Refuses what straight-line path code cannot follow: wrap surfaces, conditional and
/// moving path points, points on the ground under a free root.
fn check_paths(system: &Musculoskeletal, function: &str) -> Result<(), TraceError> {
    let root = rigid_root(&system.model);
    for m in &system.muscles {
        let refuse = |what: String| Err(TraceError::Unsupported { function: function.into(), what });
        if !m.path.wraps.is_empty() {
            return refuse(format!("wrap surfaces (muscle '{}'; via-point paths only)", m.name));
        }
        for p in &m.path.points {
            if !matches!(p.kind, PointKind::Fixed) {
                return refuse(format!("the conditional or moving path point '{}' of muscle '{}'", p.name, m.name));
            }
            if p.body.is_none() && root.is_some() {
                return refuse(format!("the ground point '{}' of muscle '{}' in a model with a free base", p.name, m.name));
            }
        }
    }
    Ok(())
}

/// What the generic algorithm gives for `function` at the flattened `input` (the reference
/// the generated code is checked against); `None` where it fails (a singular joint).
pub fn generic(system: &Musculoskeletal, function: Function, input: &[f64]) -> Option<Vec<f64>> {
    let model = &system.model;
    let (nq, nv) = (model.nq, model.nv);
    let mut data = Data::<f64>::new(model);
    let q = &input[..nq];
    Some(match function {
        Function::Fk => {
            forward_kinematics_position(model, &mut data, q);
            data.world_from_body.iter().flat_map(|p| p.rotation.transpose().iter().copied().chain(p.translation.iter().copied()).collect::<Vec<_>>()).collect()
        }
        Function::Rnea => rnea(model, &mut data, q, &input[nq..nq + nv], &input[nq + nv..], None).iter().copied().collect(),
        Function::Crba => crba(model, &mut data, q).transpose().iter().copied().collect(),
        Function::Aba => aba(model, &mut data, q, &input[nq..nq + nv], &input[nq + nv..], None).ok()?.iter().copied().collect(),
        Function::MuscleLengths => {
            let mut out = vec![0.0; system.muscles.len()];
            motus_muscle::MomentArms::new(system).lengths(system, q, &mut out).ok()?;
            out
        }
        Function::MomentArms => {
            let mut out = nalgebra::DMatrix::zeros(system.muscles.len(), nv);
            motus_muscle::MomentArms::new(system).moment_arms(system, q, &mut out).ok()?;
            out.transpose().iter().copied().collect()
        }
    })
}

/// `count` reproducible random inputs for `program` on `model` (SplitMix64 from `seed`):
/// coordinates uniform in [−1, 1] rad or m with unit quaternions, every other entry (speeds,
/// accelerations, torques) in [−2, 2].
pub fn random_inputs(model: &Model, program: &Program, count: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut state = seed;
    let mut uniform = |lo: f64, hi: f64| {
        state = state.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        lo + (hi - lo) * ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let n: usize = program.inputs.iter().map(|a| a.len).sum();
    (0..count)
        .map(|_| {
            let mut x: Vec<f64> = (0..model.nq).map(|_| uniform(-1.0, 1.0)).collect();
            model.normalize(&mut x);
            x.extend((model.nq..n).map(|_| uniform(-2.0, 2.0)));
            x
        })
        .collect()
}
