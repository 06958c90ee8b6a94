//! Mass, energy, momentum and joint loads of a [`Mechanism`] in natural coordinates.
//!
//! A point of element `e` is `r = Σₐ wₐ Eₐ` over the element's four basis entities, so with
//! `m̄ = ∫ w dm` and `M̄ = ∫ w wᵀ dm` (constant, [`super::ElementInertia`]):
//! `∫ r dm = Σ m̄ₐ Eₐ`, `∫ ṙ·ṙ dm = Σ M̄ₐᵦ Ėₐ·Ėᵦ`, `∫ r × r̈ dm = Σ M̄ₐᵦ Eₐ × Ëᵦ`. The mass
//! matrix is `M̄ ⊗ I₃` and the generalized gravity `m̄ ⊗ g` (García de Jalón & Bayo 1994,
//! §3.2). Joint reactions follow from the subtree of each joint: the force of the parent on
//! the child is `F = Σ (∫ r̈ dm − m g)` and its moment about the joint point `P` is
//! `Σ ∫ (r − P) × (r̈ − g) dm`.

use super::mechanism::Mechanism;
use nalgebra::Vector3;

fn block(x: &[f64], b: usize) -> Vector3<f64> {
    Vector3::new(x[b], x[b + 1], x[b + 2])
}

/// Per-element mechanical quantities at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct ElementState {
    /// Kinetic energy (J).
    pub kinetic: f64,
    /// Potential energy of gravity (J, zero at the origin).
    pub potential: f64,
    /// Linear momentum (kg·m/s).
    pub momentum: Vector3<f64>,
    /// Angular momentum about the origin (kg·m²/s).
    pub angular_momentum: Vector3<f64>,
    /// `∫ r dm` (kg·m).
    pub first: Vector3<f64>,
    /// `∫ r̈ dm` (N).
    pub inertial_force: Vector3<f64>,
    /// `∫ r × r̈ dm` (N·m).
    pub inertial_moment: Vector3<f64>,
}

/// The state of every element (massless ones give zeros).
pub fn element_states(mech: &Mechanism, q: &[f64], qd: &[f64], qdd: &[f64], gravity: &Vector3<f64>) -> Vec<ElementState> {
    mech.elements
        .iter()
        .map(|e| {
            let mut s = ElementState { kinetic: 0.0, potential: 0.0, momentum: Vector3::zeros(), angular_momentum: Vector3::zeros(), first: Vector3::zeros(), inertial_force: Vector3::zeros(), inertial_moment: Vector3::zeros() };
            if let Some(i) = &e.inertia {
                let blocks = e.basis_blocks(mech);
                let (x, v, a) = (blocks.map(|b| block(q, b)), blocks.map(|b| block(qd, b)), blocks.map(|b| block(qdd, b)));
                for p in 0..4 {
                    s.first += i.first[p] * x[p];
                    s.momentum += i.first[p] * v[p];
                    s.inertial_force += i.first[p] * a[p];
                    for r in 0..4 {
                        s.kinetic += 0.5 * i.second[(p, r)] * v[p].dot(&v[r]);
                        s.angular_momentum += i.second[(p, r)] * x[p].cross(&v[r]);
                        s.inertial_moment += i.second[(p, r)] * x[p].cross(&a[r]);
                    }
                }
                s.potential = -gravity.dot(&s.first);
            }
            s
        })
        .collect()
}

/// `Q − M q̈`: generalized gravity minus the inertial forces.
pub fn dynamic_residual(mech: &Mechanism, qdd: &[f64], gravity: &Vector3<f64>, out: &mut [f64]) {
    out.fill(0.0);
    for e in &mech.elements {
        if let Some(i) = &e.inertia {
            let blocks = e.basis_blocks(mech);
            for p in 0..4 {
                let mut f = i.first[p] * gravity;
                for r in 0..4 {
                    f -= i.second[(p, r)] * block(qdd, blocks[r]);
                }
                for k in 0..3 {
                    out[blocks[p] + k] += f[k];
                }
            }
        }
    }
}

/// An external load on an element at one instant (lab frame): a force through a point and a
/// free moment, e.g. a force plate's reaction at its centre of pressure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExternalLoad {
    /// Element index.
    pub element: usize,
    /// Point of application (m).
    pub point: Vector3<f64>,
    /// Force (N).
    pub force: Vector3<f64>,
    /// Free moment (N·m).
    pub moment: Vector3<f64>,
}

/// Adds the generalized force of a force `f` at the lab point `p` of element `e`: with `p`'s
/// basis coordinates `c = X⁻¹(p − r₀)` at `q`, `Qₐ += wₐ(c) f` (virtual work `f·δp`).
fn add_point_force(mech: &Mechanism, q: &[f64], e: usize, p: &Vector3<f64>, f: &Vector3<f64>, out: &mut [f64]) {
    let el = &mech.elements[e];
    let x = nalgebra::Matrix3::from_columns(&el.basis.map(|d| mech.dir_value(q, d)));
    let Some(inverse) = x.try_inverse() else { return };
    let c = inverse * (p - mech.point(q, el.points[0]));
    let mut w = [1.0, c[0], c[1], c[2]];
    for (k, d) in el.basis.iter().enumerate() {
        if matches!(d, super::mechanism::Dir::Diff(..)) {
            w[0] -= c[k];
        }
    }
    for (b, wa) in el.basis_blocks(mech).iter().zip(w) {
        for i in 0..3 {
            out[b + i] += wa * f[i];
        }
    }
}

/// Adds the generalized forces of external loads. A free moment `M` acts as two couples about
/// the element origin `P`: `M × x̂` at `P + x̂` against `P` gives `M − (M·x̂)x̂`, and
/// `(M·x̂)ẑ` at `P + ŷ` against `P` gives `(M·x̂)x̂`.
pub fn add_external_loads(mech: &Mechanism, q: &[f64], loads: &[ExternalLoad], out: &mut [f64]) {
    for l in loads {
        add_point_force(mech, q, l.element, &l.point, &l.force, out);
        let o = mech.point(q, mech.elements[l.element].points[0]);
        let couples = [(Vector3::x(), l.moment.cross(&Vector3::x())), (Vector3::y(), Vector3::z() * l.moment.x)];
        for (arm, f) in couples {
            add_point_force(mech, q, l.element, &(o + arm), &f, out);
            add_point_force(mech, q, l.element, &o, &(-f), out);
        }
    }
}

/// The load a joint transmits: force and moment of the parent on the child, at the joint
/// point, in the global frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLoad {
    /// Force (N).
    pub force: Vector3<f64>,
    /// Moment about the joint point (N·m).
    pub moment: Vector3<f64>,
}

/// Joint loads from the element states and the external loads (Newton-Euler on each joint's
/// subtree), in joint order.
pub fn joint_loads(mech: &Mechanism, q: &[f64], states: &[ElementState], gravity: &Vector3<f64>, external: &[ExternalLoad]) -> Vec<JointLoad> {
    let n = mech.elements.len();
    let mut force = vec![Vector3::zeros(); n];
    let mut moment = vec![Vector3::zeros(); n];
    let mut first = vec![Vector3::zeros(); n];
    let mut mass = vec![0.0; n];
    for (k, s) in states.iter().enumerate() {
        force[k] = s.inertial_force;
        moment[k] = s.inertial_moment;
        first[k] = s.first;
        mass[k] = mech.elements[k].inertia.as_ref().map(|i| i.mass).unwrap_or(0.0);
    }
    // An external load enters the subtree balance as minus an inertial one: F_ext at p adds
    // −F_ext to Σ∫r̈ dm and −(p × F_ext + M_ext) to Σ∫r × r̈ dm.
    for l in external {
        force[l.element] -= l.force;
        moment[l.element] -= l.point.cross(&l.force) + l.moment;
    }
    let mut loads = vec![JointLoad { force: Vector3::zeros(), moment: Vector3::zeros() }; mech.joints.len()];
    for &e in mech.order.iter().rev() {
        if let Some(j) = mech.parent_joint[e] {
            let joint = &mech.joints[j];
            let p = block(q, mech.point_block(joint.point()));
            loads[j] = JointLoad {
                force: force[e] - mass[e] * gravity,
                moment: moment[e] - p.cross(&force[e]) - first[e].cross(gravity) + mass[e] * p.cross(gravity),
            };
            let parent = joint.parent;
            let (f, m, c, w) = (force[e], moment[e], first[e], mass[e]);
            force[parent] += f;
            moment[parent] += m;
            first[parent] += c;
            mass[parent] += w;
        }
    }
    loads
}
