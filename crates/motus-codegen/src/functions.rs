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
    /// `∂τ/∂q` and `∂τ/∂v` of inverse dynamics.
    RneaDerivatives,
    /// Muscle-tendon lengths along the via-point paths.
    MuscleLengths,
    /// Muscle moment arms `−∂l/∂q`.
    MomentArms,
}

impl Function {
    /// Every function, in the order they are generated.
    pub const ALL: [Function; 7] = [Function::Fk, Function::Rnea, Function::Crba, Function::Aba, Function::RneaDerivatives, Function::MuscleLengths, Function::MomentArms];

    /// The name on the command line and in the generated code.
    pub fn name(self) -> &'static str {
        match self {
            Function::Fk => "fk",
            Function::Rnea => "rnea",
            Function::Crba => "crba",
            Function::Aba => "aba",
            Function::RneaDerivatives => "rnea_derivatives",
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

/// Joints whose motion is a spline of a coordinate (OpenSim's knees), which straight-line
/// code cannot evaluate without locating the knot interval.
pub fn spline_joints(model: &Model) -> Vec<String> {
    fn is_spline(f: &motus_core::Function) -> bool {
        match f {
            motus_core::Function::NaturalCubicSpline(_) | motus_core::Function::FmmSpline(_) => true,
            motus_core::Function::Multiplier { function, .. } => is_spline(function),
            _ => false,
        }
    }
    model
        .joints
        .iter()
        .filter(|j| match &j.model {
            motus_core::joint::JointModel::Custom(c) => c.rotations.iter().chain(&c.translations).any(|a| a.coordinate.is_some() && is_spline(&a.function)),
            _ => false,
        })
        .map(|j| j.name.clone())
        .collect()
}

/// Body poses flattened as the `fk` output: per body the rotation row-major, then the origin.
fn flat_poses<T: motus_core::Real>(poses: &[motus_core::spatial::Pose<T>]) -> Vec<T> {
    poses.iter().flat_map(|p| p.rotation.transpose().iter().copied().chain(p.translation.iter().copied()).collect::<Vec<_>>()).collect()
}

/// Traces `function` on `system`.
pub fn program(system: &Musculoskeletal, function: Function) -> Result<Program, TraceError> {
    let model = &system.model;
    let splines = spline_joints(model);
    if !splines.is_empty() {
        return Err(TraceError::Unsupported { function: function.name().into(), what: format!("spline functions of a coordinate in the joints {}", splines.join(", ")) });
    }
    let (nq, nv, nb) = (model.nq, model.nv, model.nbodies());
    let unrolled = crate::unroll::unrolled(model);
    let (tree, tree_bodies) = (&unrolled.model, &unrolled.bodies);
    let q_doc = "generalized coordinates (rad, m; quaternions w, x, y, z)";
    let v_doc = "generalized velocities (rad/s, m/s; free and ball joints: angular velocity in the child frame)";
    let state = |third: &str, doc: &str| vec![Array::new("q", nq, q_doc), Array::new("v", nv, v_doc), Array::new(third, nv, doc)];
    match function {
        Function::Fk => trace(
            "fk",
            "Forward kinematics: for each body, its rotation (row-major 3 × 3, columns the body axes in ground) then its origin in ground (m).",
            vec![Array::new("q", nq, q_doc)],
            vec![Array::new("poses", 12 * nb, "per body: rotation row-major (9), then origin (3, m)")],
            &sample(model, 0),
            Reads::Refuse,
            |x| {
                let mut data = Data::<Sym>::new(tree);
                forward_kinematics_position(tree, &mut data, x);
                let poses: Vec<_> = tree_bodies.iter().map(|&b| data.world_from_body[b]).collect();
                flat_poses(&poses)
            },
        ),
        Function::Rnea => trace(
            "rnea",
            "Inverse dynamics: the generalized forces τ = M(q) a + C(q, v) v + g(q) (N·m, N).",
            state("a", "generalized accelerations (rad/s², m/s²)"),
            vec![Array::new("tau", nv, "generalized forces (N·m, N)")],
            &sample(model, 2 * nv),
            Reads::Refuse,
            |x| {
                let mut data = Data::<Sym>::new(tree);
                rnea(tree, &mut data, &x[..nq], &x[nq..nq + nv], &x[nq + nv..], None).iter().copied().collect()
            },
        ),
        Function::Crba => trace(
            "crba",
            "Joint-space inertia matrix M(q), row-major nv × nv (kg·m², kg·m, kg), by the composite rigid-body algorithm in body frames.",
            vec![Array::new("q", nq, q_doc)],
            vec![Array::new("mass_matrix", nv * nv, "M(q) row-major")],
            &sample(model, 0),
            Reads::Refuse,
            |x| crate::body_frame::crba(tree, x),
        ),
        Function::Aba => trace(
            "aba",
            "Forward dynamics: the generalized accelerations a = M(q)⁻¹ (τ − C(q, v) v − g(q)) (rad/s², m/s²); false when a joint's articulated inertia is not positive definite.",
            state("tau", "generalized forces (N·m, N)"),
            vec![Array::new("a", nv, "generalized accelerations (rad/s², m/s²)")],
            &sample(model, 2 * nv),
            Reads::Pivots,
            |x| {
                crate::body_frame::aba(tree, &x[..nq], &x[nq..nq + nv], &x[nq + nv..]).unwrap_or_else(|| vec![Sym::constant(f64::NAN); nv])
            },
        ),
        Function::RneaDerivatives => trace(
            "rnea_derivatives",
            "Derivatives of inverse dynamics at (q, v, a): ∂τ/∂q and ∂τ/∂v, row-major nv × nv, columns along the velocity directions (for free and ball joints, the child-frame rotation and translation), as motus-core's `DynamicsDerivatives` gives them.",
            state("a", "generalized accelerations (rad/s², m/s²)"),
            vec![Array::new("dtau_dq", nv * nv, "∂τ/∂q row-major"), Array::new("dtau_dv", nv * nv, "∂τ/∂v row-major")],
            &sample(model, 2 * nv),
            Reads::Refuse,
            |x| {
                let mut data = Data::<Sym>::new(tree);
                let tau: Vec<Sym> = rnea(tree, &mut data, &x[..nq], &x[nq..nq + nv], &x[nq + nv..], None).iter().copied().collect();
                let tangents = tangent_map(tree, &x[..nq]);
                let mut dq = vec![Sym::constant(0.0); nv * nv];
                let mut dv = vec![Sym::constant(0.0); nv * nv];
                for (i, t) in tau.iter().enumerate() {
                    let g = gradient(*t, &x[..nq + nv]);
                    for (k, column) in tangents.iter().enumerate() {
                        dq[i * nv + k] = column.iter().fold(Sym::constant(0.0), |acc, &(j, c)| acc + g[j] * c);
                        dv[i * nv + k] = g[nq + k];
                    }
                }
                dq.into_iter().chain(dv).collect()
            },
        ),
        Function::MuscleLengths => {
            let muscles = covered(system, "muscle_lengths")?;
            trace(
                "muscle_lengths",
                &format!("Muscle-tendon lengths along the via-point paths (m), in the order {}.", names(system, &muscles)),
                vec![Array::new("q", nq, q_doc)],
                vec![Array::new("lengths", muscles.len(), "muscle-tendon lengths (m)")],
                &sample(model, 0),
                Reads::Refuse,
                |x| lengths(system, &muscles, x),
            )
        }
        Function::MomentArms => {
            let muscles = covered(system, "moment_arms")?;
            let movable = scalar_coordinates(system)?;
            let nm = muscles.len();
            trace(
                "moment_arms",
                &format!(
                    "Muscle moment arms r = −∂l/∂q (m or m/rad), row-major muscles × nv, muscles in the order {}{}.",
                    names(system, &muscles),
                    if rigid_root(model).is_some() { "; zero for the free base, which moves every path rigidly" } else { "" }
                ),
                vec![Array::new("q", nq, q_doc)],
                vec![Array::new("moment_arms", nm * nv, "moment arms, row-major muscles × nv (m)")],
                &sample(model, 0),
                Reads::Refuse,
                |x| {
                    let l = lengths(system, &muscles, x);
                    let mut out = vec![Sym::constant(0.0); nm * nv];
                    let wrt: Vec<Sym> = movable.iter().map(|&(iq, _)| x[iq]).collect();
                    for (m, lm) in l.iter().enumerate() {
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

/// For each velocity direction k, `∂q/∂δ_k` of `q ⊕ δ` at δ = 0 as (q index, coefficient)
/// pairs: the coordinate itself for scalar joints; for a quaternion `p` turned by
/// `p ⊗ exp(δω/2)`, `½ p ⊗ (0, e_k)`; for a free joint's origin moved by `R δv`, column k of
/// `R` (as `Model::integrate`).
fn tangent_map(model: &Model, q: &[Sym]) -> Vec<Vec<(usize, Sym)>> {
    use motus_core::joint::JointModel;
    let mut map = vec![vec![]; model.nv];
    for j in &model.joints {
        let (iq, iv) = (j.idx_q, j.idx_v);
        match j.model {
            JointModel::Spherical | JointModel::Free => {
                let [w, x, y, z] = [q[iq], q[iq + 1], q[iq + 2], q[iq + 3]];
                let h = Sym::constant(0.5);
                let turns = [[-x, w, z, -y], [-y, -z, w, x], [-z, y, -x, w]];
                for (k, t) in turns.iter().enumerate() {
                    map[iv + k] = t.iter().enumerate().map(|(c, &e)| (iq + c, e * h)).collect();
                }
                if matches!(j.model, JointModel::Free) {
                    let r = motus_core::spatial::quat_to_matrix(w, x, y, z);
                    for k in 0..3 {
                        map[iv + 3 + k] = (0..3).map(|row| (iq + 4 + row, r[(row, k)])).collect();
                    }
                }
            }
            _ => {
                for k in 0..j.nv {
                    map[iv + k] = vec![(iq + k, Sym::constant(1.0))];
                }
            }
        }
    }
    map
}

/// The muscles' names, comma-separated.
fn names(system: &Musculoskeletal, muscles: &[usize]) -> String {
    muscles.iter().map(|&m| system.muscles[m].name.as_str()).collect::<Vec<_>>().join(", ")
}

/// The lengths of `muscles` at `q`, with a free root joint (if any) held at the identity:
/// lengths do not change when the whole body moves rigidly.
fn lengths(system: &Musculoskeletal, muscles: &[usize], x: &[Sym]) -> Vec<Sym> {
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
    muscles
        .iter()
        .map(|&k| {
            let m = &system.muscles[k];
            path_length(system, &m.name, &m.path, &data.world_from_body, &q, &mut entries).unwrap_or_else(|_| Sym::constant(f64::NAN))
        })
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

/// Whether straight-line path code can follow each muscle: not over wrap surfaces, nor
/// through conditional or moving path points, nor from the ground under a free root.
fn muscle_support(system: &Musculoskeletal) -> Vec<Result<(), String>> {
    let root = rigid_root(&system.model);
    system
        .muscles
        .iter()
        .map(|m| {
            if !m.path.wraps.is_empty() {
                return Err(format!("{} (wrap surfaces)", m.name));
            }
            for p in &m.path.points {
                if !matches!(p.kind, PointKind::Fixed) {
                    return Err(format!("{} (the conditional or moving path point '{}')", m.name, p.name));
                }
                if p.body.is_none() && root.is_some() {
                    return Err(format!("{} (the ground point '{}' under a free base)", m.name, p.name));
                }
            }
            Ok(())
        })
        .collect()
}

/// The muscles the muscle functions cover, in model order.
pub fn generated_muscles(system: &Musculoskeletal) -> Vec<usize> {
    muscle_support(system).iter().enumerate().filter(|(_, s)| s.is_ok()).map(|(k, _)| k).collect()
}

/// The muscles left out of the muscle functions, each with its reason.
pub fn muscles_left_out(system: &Musculoskeletal) -> Vec<String> {
    muscle_support(system).into_iter().filter_map(Result::err).collect()
}

/// The covered muscles, or why none is.
fn covered(system: &Musculoskeletal, function: &str) -> Result<Vec<usize>, TraceError> {
    let muscles = generated_muscles(system);
    if muscles.is_empty() {
        let why = muscles_left_out(system);
        return Err(TraceError::Unsupported { function: function.into(), what: format!("no muscle on a via-point path: {}", why.join(", ")) });
    }
    Ok(muscles)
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
            flat_poses(&data.world_from_body)
        }
        Function::Rnea => rnea(model, &mut data, q, &input[nq..nq + nv], &input[nq + nv..], None).iter().copied().collect(),
        Function::Crba => crba(model, &mut data, q).transpose().iter().copied().collect(),
        Function::Aba => aba(model, &mut data, q, &input[nq..nq + nv], &input[nq + nv..], None).ok()?.iter().copied().collect(),
        Function::RneaDerivatives => {
            let mut d = motus_core::DynamicsDerivatives::new(model);
            d.rnea_derivatives(model, q, &input[nq..nq + nv], &input[nq + nv..]);
            d.dtau_dq.transpose().iter().chain(d.dtau_dv.transpose().iter()).copied().collect()
        }
        Function::MuscleLengths => {
            let mut out = vec![0.0; system.muscles.len()];
            motus_muscle::MomentArms::new(system).lengths(system, q, &mut out).ok()?;
            generated_muscles(system).iter().map(|&m| out[m]).collect()
        }
        Function::MomentArms => {
            let mut out = nalgebra::DMatrix::zeros(system.muscles.len(), nv);
            motus_muscle::MomentArms::new(system).moment_arms(system, q, &mut out).ok()?;
            generated_muscles(system).iter().flat_map(|&m| out.row(m).iter().copied().collect::<Vec<_>>()).collect()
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
