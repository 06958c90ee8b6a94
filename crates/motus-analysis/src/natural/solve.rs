//! Kinematic simulation and inverse dynamics of a [`Mechanism`] (the COMPAMM paper eqs. 1-5).
//!
//! With every degree of freedom driven, the constraints `φ(q, c(t)) = 0` fix the motion.
//! - Positions: Newton-Raphson in the least-squares sense, `Φ_qᵀΦ_q Δq = −Φ_qᵀ φ` (eq. 2),
//!   until the step is below 1e-10.
//! - Velocities: `Φ_q q̇ = −φ_c ċ` (eq. 3 with rheonomic drivers).
//! - Accelerations: `Φ_q q̈ = −(Φ̇_q q̇ + …) = −(ẋᵀ ∇²φ ẋ + φ_c c̈)`, `x = (q, c)` (eq. 4).
//! - Inverse dynamics: `M q̈ + Φ_qᵀ λ = Q` (eq. 5), `λ = Φ_q (Φ_qᵀΦ_q)⁻¹ (Q − M q̈)`, the
//!   least-norm multipliers. Redundant rigid-body equations (entities shared by elements) then
//!   share their load, while the multipliers of the drivers, which remove independent degrees
//!   of freedom, are unique: they are the joint torques and the base (ground) reaction.
//!
//! Constraint derivatives are exact: closed forms for the dot-product and linear rows, and
//! forward-mode dual numbers for the drivers (first order for `Φ_q`, second order along `ẋ`
//! for the acceleration term). The normal matrix `Φ_qᵀΦ_q` is
//! factored once per frame by a sparse Cholesky decomposition whose symbolic analysis
//! (pattern, ordering) is done once per mechanism.

use super::mechanism::{bryant_matrix, Channel, Constraint, Dir, Mechanism};
use nalgebra::{DVector, Vector3};
use num_dual::{Dual2_64, Dual64, DualNum};

/// Why a frame of the kinematic simulation failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KinematicsError {
    /// The normal matrix is singular: some degree of freedom is not driven or not constrained.
    #[error("singular constraint Jacobian: the mechanism has an undriven degree of freedom or a degenerate element; free motion of {0}")]
    Singular(String),
    /// Newton-Raphson did not converge.
    #[error("the position problem did not converge (largest constraint residual {0:.3e})")]
    NotConverged(f64),
    /// Non-finite input.
    #[error("non-finite coordinates or driving values")]
    NotFinite,
}

fn dir<D: DualNum<Primitive = f64> + Copy>(m: &Mechanism, d: Dir, x: &dyn Fn(usize) -> D) -> [D; 3] {
    let (p, o) = m.dir_blocks(d);
    match o {
        Some(o) => [x(p) - x(o), x(p + 1) - x(o + 1), x(p + 2) - x(o + 2)],
        None => [x(p), x(p + 1), x(p + 2)],
    }
}

fn dot<D: DualNum<Primitive = f64> + Copy>(a: &[D; 3], b: &[D; 3]) -> D {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross<D: DualNum<Primitive = f64> + Copy>(a: &[D; 3], b: &[D; 3]) -> [D; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn eval<D: DualNum<Primitive = f64> + Copy>(m: &Mechanism, c: &Constraint, x: &dyn Fn(usize) -> D, ch: &dyn Fn(usize) -> D) -> D {
    match *c {
        Constraint::Dot { a, b, value } => dot(&dir(m, a, x), &dir(m, b, x)) - value,
        Constraint::Linear { target, origin, terms, comp } => {
            let t = match origin {
                Some(o) => x(m.point_block(target) + comp) - x(m.point_block(o) + comp),
                None => x(m.vector_block(target) + comp),
            };
            terms.iter().fold(t, |acc, (d, k)| acc - dir(m, *d, x)[comp] * *k)
        }
        Constraint::Angle { axis, from, to, channel, scale } => {
            let (w, f, t) = (dir(m, axis, x), dir(m, from, x), dir(m, to, x));
            let theta = ch(channel);
            let s = dot(&cross(&f, &t), &w);
            let c = dot(&f, &t) - dot(&f, &w) * dot(&t, &w);
            (theta.cos() * s - theta.sin() * c) * scale
        }
        Constraint::BasePosition { point, comp, channel } => x(m.point_block(point) + comp) - ch(channel + comp),
        Constraint::BaseOrientation { dir: d, local, reference, comp, channel } => {
            let r = bryant_matrix(ch(channel), ch(channel + 1), ch(channel + 2));
            let mut target = D::from(0.0);
            for (i, row) in r.iter().enumerate() {
                target += (row[0] * local.x + row[1] * local.y + row[2] * local.z) * reference[(comp, i)];
            }
            dir(m, d, x)[comp] - target
        }
    }
}

fn pattern(m: &Mechanism, c: &Constraint) -> (Vec<usize>, Vec<usize>) {
    let mut cols = vec![];
    let add_dir = |d: Dir, cols: &mut Vec<usize>, comp: Option<usize>| {
        let (p, o) = m.dir_blocks(d);
        for b in std::iter::once(p).chain(o) {
            match comp {
                Some(k) => cols.push(b + k),
                None => cols.extend(b..b + 3),
            }
        }
    };
    let channels = match *c {
        Constraint::Dot { a, b, .. } => {
            add_dir(a, &mut cols, None);
            add_dir(b, &mut cols, None);
            vec![]
        }
        Constraint::Linear { target, origin, terms, comp } => {
            match origin {
                Some(o) => cols.extend([m.point_block(target) + comp, m.point_block(o) + comp]),
                None => cols.push(m.vector_block(target) + comp),
            }
            for (d, _) in terms {
                add_dir(d, &mut cols, Some(comp));
            }
            vec![]
        }
        Constraint::Angle { axis, from, to, channel, .. } => {
            for d in [axis, from, to] {
                add_dir(d, &mut cols, None);
            }
            vec![channel]
        }
        Constraint::BasePosition { point, comp, channel } => {
            cols.push(m.point_block(point) + comp);
            vec![channel + comp]
        }
        Constraint::BaseOrientation { dir: d, comp, channel, .. } => {
            add_dir(d, &mut cols, Some(comp));
            vec![channel, channel + 1, channel + 2]
        }
    };
    cols.sort_unstable();
    cols.dedup();
    (cols, channels)
}

/// The reusable workspace of the kinematic and dynamic problems of one mechanism.
#[derive(Debug, Clone)]
pub struct Workspace {
    rows: Vec<(Vec<usize>, Vec<usize>)>,
    /// Constraint residuals `φ`.
    pub phi: DVector<f64>,
    jac: Vec<Vec<f64>>,
    jac_c: Vec<Vec<f64>>,
    normal: Normal,
    rhs: DVector<f64>,
    /// Lagrange multipliers of the last inverse dynamics.
    pub lambda: DVector<f64>,
    work: DVector<f64>,
    row_work: DVector<f64>,
    general: Vec<f64>,
    linear_done: bool,
}

impl Workspace {
    /// A workspace for `mech`.
    pub fn new(mech: &Mechanism) -> Self {
        let rows: Vec<_> = mech.constraints.iter().map(|c| pattern(mech, c)).collect();
        let jac = rows.iter().map(|(c, _)| vec![0.0; c.len()]).collect();
        let jac_c = rows.iter().map(|(_, c)| vec![0.0; c.len()]).collect();
        let n = mech.ncoords();
        let m = rows.len();
        let normal = Normal::new(n, rows.iter().map(|(c, _)| c.as_slice()));
        Self { rows, phi: DVector::zeros(m), jac, jac_c, normal, rhs: DVector::zeros(n), lambda: DVector::zeros(m), work: DVector::zeros(n), row_work: DVector::zeros(m), general: vec![0.0; n], linear_done: false }
    }

    /// `φ`, `Φ_q` and `φ_c` at `(q, c)`.
    fn assemble(&mut self, mech: &Mechanism, q: &[f64], c: &[f64]) {
        for (k, con) in mech.constraints.iter().enumerate() {
            let (cols, chans) = &self.rows[k];
            self.phi[k] = eval(mech, con, &|i| q[i], &|j| c[j]);
            match *con {
                // Linear rows have constant gradients, set once.
                Constraint::Linear { .. } if self.linear_done => {}
                // ∇(a·b) = bᵀ∇a + aᵀ∇b, with ∇a = ±I on the blocks of a.
                Constraint::Dot { a, b, .. } => {
                    let row = &mut self.jac[k];
                    row.fill(0.0);
                    let (va, vb) = (mech.dir_value(q, a), mech.dir_value(q, b));
                    for (d, other) in [(a, vb), (b, va)] {
                        let (plus, minus) = mech.dir_blocks(d);
                        for comp in 0..3 {
                            if let Ok(s) = cols.binary_search(&(plus + comp)) {
                                row[s] += other[comp];
                            }
                            if let Some(m) = minus {
                                if let Ok(s) = cols.binary_search(&(m + comp)) {
                                    row[s] -= other[comp];
                                }
                            }
                        }
                    }
                }
                _ => {
                    for (slot, &i) in cols.iter().enumerate() {
                        let x = |j: usize| if j == i { Dual64::new(q[j], 1.0) } else { Dual64::from(q[j]) };
                        self.jac[k][slot] = eval(mech, con, &x, &|j| Dual64::from(c[j])).eps;
                    }
                }
            }
            for (slot, &ch) in chans.iter().enumerate() {
                let y = |j: usize| if j == ch { Dual64::new(c[j], 1.0) } else { Dual64::from(c[j]) };
                self.jac_c[k][slot] = eval(mech, con, &|j| Dual64::from(q[j]), &y).eps;
            }
        }
        self.linear_done = true;
    }

    fn factor(&mut self, mech: &Mechanism) -> Result<(), KinematicsError> {
        self.normal.assemble(self.rows.iter().map(|(c, _)| c.as_slice()).zip(&self.jac));
        if self.normal.factor() {
            Ok(())
        } else {
            Err(KinematicsError::Singular(self.free_motion(mech)))
        }
    }

    /// The entities moving most in the null space of `Φ_q` (for the error message).
    fn free_motion(&self, mech: &Mechanism) -> String {
        let n = mech.ncoords();
        let mut j = nalgebra::DMatrix::zeros(self.rows.len().max(n), n);
        for (k, (cols, _)) in self.rows.iter().enumerate() {
            for (slot, &i) in cols.iter().enumerate() {
                j[(k, i)] = self.jac[k][slot];
            }
        }
        let svd = j.svd(false, true);
        let Some(vt) = svd.v_t else { return "unknown entities".into() };
        let k = svd.singular_values.imin();
        let v = vt.row(k);
        let np = mech.point_names.len();
        let mut blocks: Vec<(f64, String)> = (0..n / 3)
            .map(|b| {
                let w = (v[3 * b].powi(2) + v[3 * b + 1].powi(2) + v[3 * b + 2].powi(2)).sqrt();
                (w, if b < np { format!("point {}", mech.point_names[b]) } else { format!("vector {}", mech.vector_names[b - np]) })
            })
            .collect();
        blocks.sort_by(|a, b| b.0.total_cmp(&a.0));
        blocks.iter().take(4).filter(|b| b.0 > 0.05).map(|b| b.1.clone()).collect::<Vec<_>>().join(", ")
    }

    /// `rhs ← Φ_qᵀ v`.
    fn jac_t_times(&mut self, v: &DVector<f64>) {
        self.rhs.fill(0.0);
        for (k, (cols, _)) in self.rows.iter().enumerate() {
            for (slot, &i) in cols.iter().enumerate() {
                self.rhs[i] += self.jac[k][slot] * v[k];
            }
        }
    }

    /// Solves the position problem at driving values `c`, starting from `q` (updated in
    /// place); returns the iterations used. The Jacobian stays factored for
    /// [`Self::velocities`], [`Self::accelerations`] and [`Self::inverse_dynamics`].
    pub fn positions(&mut self, mech: &Mechanism, q: &mut [f64], c: &[f64]) -> Result<usize, KinematicsError> {
        if !q.iter().chain(c).all(|x| x.is_finite()) {
            return Err(KinematicsError::NotFinite);
        }
        for it in 1..=50 {
            self.assemble(mech, q, c);
            self.factor(mech)?;
            let phi = std::mem::take(&mut self.phi);
            self.jac_t_times(&phi);
            self.phi = phi;
            self.normal.solve(&mut self.rhs);
            for (x, d) in q.iter_mut().zip(self.rhs.iter()) {
                *x -= d;
            }
            // Quadratic convergence: after a step below 1e-10 the residual is O(1e-20), and the
            // factored Jacobian (at the previous iterate) is exact to O(1e-10) for the linear
            // problems that follow.
            if self.rhs.amax() < 1e-10 {
                return Ok(it);
            }
            if !self.rhs.iter().all(|x| x.is_finite()) {
                return Err(KinematicsError::NotFinite);
            }
        }
        self.assemble(mech, q, c);
        Err(KinematicsError::NotConverged(self.phi.amax()))
    }

    /// Velocities `q̇` from the channel rates `ċ` (after [`Self::positions`]).
    pub fn velocities(&mut self, cd: &[f64], qd: &mut [f64]) {
        let mut v = std::mem::take(&mut self.row_work);
        for (k, (_, chans)) in self.rows.iter().enumerate() {
            v[k] = -chans.iter().zip(&self.jac_c[k]).map(|(&j, g)| g * cd[j]).sum::<f64>();
        }
        self.jac_t_times(&v);
        self.row_work = v;
        self.normal.solve(&mut self.rhs);
        qd.copy_from_slice(self.rhs.as_slice());
    }

    /// Accelerations `q̈` from `q̇` and the driving values `[c, ċ, c̈]` (after
    /// [`Self::positions`]).
    pub fn accelerations(&mut self, mech: &Mechanism, q: &[f64], qd: &[f64], drive: [&[f64]; 3], qdd: &mut [f64]) {
        let [c, cd, cdd] = drive;
        let mut v = std::mem::take(&mut self.row_work);
        for (k, con) in mech.constraints.iter().enumerate() {
            let chans = &self.rows[k].1;
            let second = if chans.is_empty() && matches!(con, Constraint::Linear { .. }) {
                0.0
            } else {
                eval(mech, con, &|i| Dual2_64::new(q[i], qd[i], 0.0), &|j| Dual2_64::new(c[j], cd[j], 0.0)).v2
            };
            v[k] = -(second + chans.iter().zip(&self.jac_c[k]).map(|(&j, g)| g * cdd[j]).sum::<f64>());
        }
        self.jac_t_times(&v);
        self.row_work = v;
        self.normal.solve(&mut self.rhs);
        qdd.copy_from_slice(self.rhs.as_slice());
    }

    /// Multipliers `λ` of `M q̈ + Φ_qᵀλ = Q` for the generalized forces `residual = Q − M q̈`
    /// (after [`Self::positions`]).
    pub fn inverse_dynamics(&mut self, residual: &[f64]) -> &DVector<f64> {
        self.work.copy_from_slice(residual);
        let mut work = std::mem::take(&mut self.work);
        self.normal.solve(&mut work);
        self.work = work;
        for (k, (cols, _)) in self.rows.iter().enumerate() {
            self.lambda[k] = cols.iter().zip(&self.jac[k]).map(|(&i, g)| g * self.work[i]).sum();
        }
        &self.lambda
    }

    /// The generalized force `−Σ λₖ ∇φₖ` of the constraints selected by `keep`, as the net
    /// force and the net moment about the origin it exerts (a unit vector's generalized
    /// force `f_u` contributes the moment `u × f_u`).
    pub fn constraint_wrench(&mut self, mech: &Mechanism, q: &[f64], keep: impl Fn(usize) -> bool) -> (Vector3<f64>, Vector3<f64>) {
        let g = &mut self.general;
        g.fill(0.0);
        for (k, (cols, _)) in self.rows.iter().enumerate() {
            if keep(k) {
                for (slot, &i) in cols.iter().enumerate() {
                    g[i] -= self.lambda[k] * self.jac[k][slot];
                }
            }
        }
        let np = mech.point_names.len();
        let (mut f, mut m) = (Vector3::zeros(), Vector3::zeros());
        for b in 0..np + mech.vector_names.len() {
            let x = Vector3::new(q[3 * b], q[3 * b + 1], q[3 * b + 2]);
            let gb = Vector3::new(g[3 * b], g[3 * b + 1], g[3 * b + 2]);
            if b < np {
                f += gb;
            }
            m += x.cross(&gb);
        }
        (f, m)
    }

    /// Indices of the constraints driving the base.
    pub fn base_drivers(mech: &Mechanism) -> impl Fn(usize) -> bool + '_ {
        |k| matches!(mech.constraints[k], Constraint::BasePosition { .. } | Constraint::BaseOrientation { .. })
    }

    /// The joint torque of each angle channel (N·m, the torque of the parent element on the
    /// child about the angle's axis), from the multipliers: `τ = −λ`.
    pub fn motor_efforts(&self, mech: &Mechanism) -> Vec<f64> {
        let n = mech.channels.iter().filter(|c| matches!(c, Channel::Angle { .. })).count();
        let mut out = vec![f64::NAN; n];
        for (k, c) in mech.constraints.iter().enumerate() {
            if let Constraint::Angle { channel, .. } = *c {
                out[channel] = -self.lambda[k];
            }
        }
        out
    }
}

/// The normal matrix `Φ_qᵀΦ_q` in compressed columns under a fill-reducing permutation,
/// with its sparse Cholesky factor (symbolic analysis once, numeric refactoring per frame).
#[derive(Debug, Clone)]
struct Normal {
    /// `perm[i]`: the position of coordinate `i` in the factored matrix.
    perm: Vec<usize>,
    matrix: nalgebra_sparse::CscMatrix<f64>,
    /// Per constraint row, the value slot of each pair of its columns (row-major).
    slots: Vec<Vec<usize>>,
    diagonal: Vec<usize>,
    factor: Option<nalgebra_sparse::factorization::CscCholesky<f64>>,
    work: nalgebra::DVector<f64>,
}

/// A minimum-degree elimination order of the graph with `adjacency` (George & Liu 1989):
/// eliminating the node of least degree and joining its neighbours keeps the Cholesky fill low;
/// for the tree-like graphs of mechanisms it is nearly fill-free.
fn minimum_degree(mut adjacency: Vec<std::collections::BTreeSet<usize>>) -> Vec<usize> {
    let n = adjacency.len();
    let mut done = vec![false; n];
    let mut perm = vec![0; n];
    for step in 0..n {
        let Some(v) = (0..n).filter(|&i| !done[i]).min_by_key(|&i| (adjacency[i].len(), i)) else { break };
        done[v] = true;
        perm[v] = step;
        let neighbours: Vec<usize> = adjacency[v].iter().copied().collect();
        for &a in &neighbours {
            adjacency[a].remove(&v);
            for &b in &neighbours {
                if a != b {
                    adjacency[a].insert(b);
                }
            }
        }
        adjacency[v].clear();
    }
    perm
}

impl Normal {
    fn new<'a>(n: usize, rows: impl Iterator<Item = &'a [usize]> + Clone) -> Self {
        let mut adjacency = vec![std::collections::BTreeSet::new(); n];
        for cols in rows.clone() {
            for &i in cols {
                for &j in cols {
                    if i != j {
                        adjacency[i].insert(j);
                    }
                }
            }
        }
        let perm = minimum_degree(adjacency.clone());
        let mut columns: Vec<Vec<usize>> = (0..n).map(|j| vec![j]).collect();
        for (i, adj) in adjacency.iter().enumerate() {
            for &j in adj {
                columns[perm[j]].push(perm[i]);
            }
        }
        let mut offsets = vec![0];
        let mut indices = vec![];
        for c in columns.iter_mut() {
            c.sort_unstable();
            c.dedup();
            indices.extend_from_slice(c);
            offsets.push(indices.len());
        }
        let slot = |row: usize, col: usize| offsets[col] + indices[offsets[col]..offsets[col + 1]].binary_search(&row).unwrap_or(0);
        let slots = rows.map(|cols| cols.iter().flat_map(|&a| cols.iter().map(move |&b| (a, b))).map(|(a, b)| slot(perm[a], perm[b])).collect()).collect();
        let diagonal = (0..n).map(|j| slot(j, j)).collect();
        let nnz = indices.len();
        let matrix = nalgebra_sparse::CscMatrix::try_from_csc_data(n, n, offsets, indices, vec![0.0; nnz]).unwrap_or_else(|_| nalgebra_sparse::CscMatrix::zeros(n, n));
        Self { perm, matrix, slots, diagonal, factor: None, work: nalgebra::DVector::zeros(n) }
    }

    fn assemble<'a>(&mut self, rows: impl Iterator<Item = (&'a [usize], &'a Vec<f64>)>) {
        let values = self.matrix.values_mut();
        values.fill(0.0);
        for ((cols, vals), slots) in rows.zip(&self.slots) {
            let m = cols.len();
            for a in 0..m {
                for b in 0..m {
                    values[slots[a * m + b]] += vals[a] * vals[b];
                }
            }
        }
    }

    /// Factors the matrix; a pivot below `1e-12` of the largest diagonal entry means a
    /// rank-deficient Jacobian.
    fn factor(&mut self) -> bool {
        let values = self.matrix.values();
        let largest = self.diagonal.iter().map(|&s| values[s]).fold(0.0f64, f64::max);
        let ok = match &mut self.factor {
            Some(f) => f.refactor(values).is_ok(),
            None => {
                self.factor = nalgebra_sparse::factorization::CscCholesky::factor(&self.matrix).ok();
                self.factor.is_some()
            }
        };
        let Some(f) = self.factor.as_ref().filter(|_| ok) else {
            self.factor = None;
            return false;
        };
        let l = f.l();
        (0..l.ncols()).all(|j| {
            let col = l.col(j);
            col.row_indices().first() == Some(&j) && col.values()[0].powi(2) > 1e-12 * largest
        })
    }

    fn solve(&mut self, b: &mut DVector<f64>) {
        if let Some(f) = &self.factor {
            for (i, &p) in self.perm.iter().enumerate() {
                self.work[p] = b[i];
            }
            f.solve_mut(&mut self.work);
            for (i, &p) in self.perm.iter().enumerate() {
                b[i] = self.work[p];
            }
        }
    }
}
