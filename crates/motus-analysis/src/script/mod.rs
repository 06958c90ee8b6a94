//! The model script (the COMPAMM paper's symbolic manipulator): a small sandboxed language, Rhai
//! (C-like syntax, `if`/`for`/`while`, functions), with 3-vectors mixed with scalars, that
//! defines derived points and vectors from the measured (primary) points, frame by frame.
//!
//! ```text
//! let mid_hip = (RHipP + LHipP) / 2.0;
//! point("CentreTrunkP", (-LowerNeckP + LHipP/2.0 + RHipP/2.0) * 0.75 + LowerNeckP);
//! vector("LKneeV", unit((LHipP - LKneeP) ^ (LAnkleP - LKneeP)));
//! element("LThigh", "LHipP", "LKneeP");
//! ```
//! Primary points are variables named after the markers (characters other than letters,
//! digits and `_` become `_`: `R.ASIS` is `R_ASIS`). Vectors support `+ - * /` with scalars,
//! `^` (cross product), `dot`, `unit`, `norm`, `vec3(x, y, z)`, `.x .y .z`; the math library
//! (`sin`, `cos`, `sqrt`, `abs`, …) is Rhai's. `point(name, v)` and `vector(name, v)` declare
//! outputs, `element(name, p, q)` a rigid member between two points whose length is made
//! constant (its mean over the trial, the COMPAMM paper figure 6's `MeanLength`). Degrees of freedom:
//! `angle(a, b, c)` is the angle at `b` between `a − b` and `c − b` (from the dot and cross
//! products, in [0, π]); `signed_angle(a, b, c, axis)` takes its sign from `(a − b) × (c − b)`
//! along `axis`; `dof(name, value)` declares one (rad).
//!
//! The multibody mechanism (the COMPAMM paper figures 3-5): `element(name, [points], [vectors])` a
//! rigid body (its first point is its origin); `body(name, mass, com, from, to, k_long,
//! k_transverse)` its mass (kg), centre of mass and long axis (points, this frame) and radii of
//! gyration as fractions of the axis length; `revolute(name, parent, child, point, axis)`,
//! `cardan(name, parent, child, point, parent_axis, child_axis)` joints and `floating(name)`
//! the base. `BODY_MASS` (kg) is a constant. Functions (`fn hip(asis, side) { … }`) see their
//! arguments, the markers and `BODY_MASS`, but not the script's top-level `let` variables:
//! pass those as arguments. Integers mix with vectors as scalars (`P / 2`). Local frames can be conditioned by hand as in
//! the COMPAMM paper figure 6: `mean_length(p, q)` (alias `MeanLength`) is the mean distance of two
//! points over the trial, and `local_point(element, point, x, y, z)`,
//! `local_vector(element, vector, x, y, z)` give an element's local coordinates (all of its
//! points and vectors, in any frame of the element); otherwise they are averaged from the
//! trajectories.
//!
//! Segment inertia from de Leva (1996): `de_leva(element, segment, sex, from, to)` declares
//! the element's body with the table's mass fraction of `BODY_MASS`, centre of mass and
//! radii for the segment (`thigh`, `shank`, …; see [`crate::anthropometry`]) between its
//! endpoints `from` (the table's origin) and `to`. Static calibration ([`calibration`]):
//! `calibrate(name, point, a, b, c)` and `static_trial("file.trc")`.
//!
//! `unit` of a zero vector (coincident points, collinear points in a cross product) is an
//! error at its line; occluded (NaN) points propagate as NaN.
//!
//! Sandbox: no file, network or module access; at most 100 000 operations per frame, call
//! depth 32, strings of 1 000 characters and arrays of 10 000 entries; errors give the script
//! line and column (inside a function, the line in the function and the call's line; a
//! duplicate name or a missing point, the declaration's), and an unknown name the nearest
//! markers and the list of them.

pub mod calibration;

use crate::anthropometry::{de_leva, segments, Sex};
use calibration::{Calibration, Mode};
use nalgebra::Vector3;
use rhai::packages::Package;
use rhai::{Dynamic, Engine, EvalAltResult, NativeCallContext, Position, Scope, AST};
use std::sync::{Arc, Mutex};

/// A 3-vector in scripts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct V3(pub Vector3<f64>);

/// A script error with its place in the script.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("script line {line}, column {column}: {message}")]
pub struct ScriptError {
    /// Line (1-based; 0 when unknown).
    pub line: usize,
    /// Column (1-based; 0 when unknown).
    pub column: usize,
    /// What went wrong.
    pub message: String,
}

fn located(position: Position, message: String) -> ScriptError {
    ScriptError { line: position.line().unwrap_or(0), column: position.position().unwrap_or(0), message }
}

#[derive(Debug, Default)]
struct Outputs {
    points: Vec<(String, Vector3<f64>)>,
    vectors: Vec<(String, Vector3<f64>)>,
    angles: Vec<(String, f64)>,
    elements: Vec<(String, String, String)>,
    /// Where each two-point element is declared.
    element_calls: Vec<Position>,
    mechanism: MechanismDeclaration,
    /// The first name declared twice, where.
    duplicate: Option<(String, Position)>,
    /// The first invalid declaration, where.
    invalid: Option<(String, Position)>,
}

impl Outputs {
    fn twice(&mut self, name: &str, at: Position) {
        if self.duplicate.is_none() {
            self.duplicate = Some((name.to_string(), at));
        }
    }
}

/// Mass data of a rigid body at one frame, as `body(...)` declares it.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyDeclaration {
    /// Element name.
    pub element: String,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass (m).
    pub com: Vector3<f64>,
    /// Proximal end of the long axis.
    pub axis_from: Vector3<f64>,
    /// Distal end of the long axis.
    pub axis_to: Vector3<f64>,
    /// Radius of gyration about the long axis, as a fraction of its length.
    pub k_long: f64,
    /// Radius of gyration about the transverse axes, as a fraction of the axis length.
    pub k_transverse: f64,
}

/// The multibody mechanism a script declares: rigid bodies of points and vectors, joints and
/// the floating base.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MechanismDeclaration {
    /// Rigid bodies: name, points, vectors.
    pub bodies: Vec<(String, Vec<String>, Vec<String>)>,
    /// Mass data.
    pub masses: Vec<BodyDeclaration>,
    /// Joints: name, parent, child, point, axes (one: revolute; two: Cardan).
    pub joints: Vec<(String, String, String, String, Vec<String>)>,
    /// The floating element.
    pub base: Option<String>,
    /// Local coordinates given by the script (the COMPAMM paper figure 6's `LocalPoint` and
    /// `LocalVector`): element, entity, whether it is a vector, coordinates.
    pub locals: Vec<(String, String, bool, Vector3<f64>)>,
}

/// Trajectories by point name, for the trial-wide averages (`mean_length`).
type Trajectories = Arc<Mutex<std::collections::HashMap<String, Vec<Vector3<f64>>>>>;

/// A compiled model script.
pub struct ModelScript {
    engine: Engine,
    ast: AST,
    outputs: Arc<Mutex<Outputs>>,
    trajectories: Trajectories,
    known: Known,
    source: String,
    calibration: Arc<Mutex<Calibration>>,
    /// Markers of the static trial that the movement trial lacks (NaN vectors there).
    absent: Mutex<Vec<String>>,
}

/// The frame's markers and constants by script name, so that functions see them too.
type Known = Arc<Mutex<std::collections::HashMap<String, Dynamic>>>;

impl std::fmt::Debug for ModelScript {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ModelScript").finish_non_exhaustive()
    }
}

/// What a script defines at one frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Evaluation {
    /// Derived points, in declaration order.
    pub points: Vec<(String, Vector3<f64>)>,
    /// Derived vectors.
    pub vectors: Vec<(String, Vector3<f64>)>,
    /// Rigid elements: name and the two points.
    pub elements: Vec<(String, String, String)>,
    /// Degrees of freedom (rad), e.g. joint angles from `angle` and `signed_angle`.
    pub angles: Vec<(String, f64)>,
    /// The multibody mechanism, if the script declares one.
    pub mechanism: MechanismDeclaration,
}

/// The script variable name of a marker.
pub fn identifier(marker: &str) -> String {
    let s: String = marker.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect();
    if s.chars().next().is_some_and(|c| c.is_ascii_digit()) { format!("_{s}") } else { s }
}

impl ModelScript {
    /// Compiles `source`.
    pub fn compile(source: &str) -> Result<Self, ScriptError> {
        let mut engine = Engine::new_raw();
        engine.register_global_module(rhai::packages::StandardPackage::new().as_shared_module());
        engine.set_max_operations(100_000);
        engine.set_max_call_levels(32);
        engine.set_max_expr_depths(64, 32);
        engine.set_max_string_size(1_000);
        engine.set_max_array_size(10_000);
        engine.set_max_map_size(1_000);
        engine.on_print(|_| {});
        engine.register_type_with_name::<V3>("Vec3");
        engine.register_fn("vec3", |x: f64, y: f64, z: f64| V3(Vector3::new(x, y, z)));
        engine.register_fn("+", |a: V3, b: V3| V3(a.0 + b.0));
        engine.register_fn("-", |a: V3, b: V3| V3(a.0 - b.0));
        engine.register_fn("-", |a: V3| V3(-a.0));
        engine.register_fn("*", |a: V3, k: f64| V3(a.0 * k));
        engine.register_fn("*", |k: f64, a: V3| V3(a.0 * k));
        engine.register_fn("/", |a: V3, k: f64| V3(a.0 / k));
        engine.register_fn("*", |a: V3, k: i64| V3(a.0 * k as f64));
        engine.register_fn("*", |k: i64, a: V3| V3(a.0 * k as f64));
        engine.register_fn("/", |a: V3, k: i64| V3(a.0 / k as f64));
        engine.register_fn("^", |a: V3, b: V3| V3(a.0.cross(&b.0)));
        engine.register_fn("==", |a: V3, b: V3| a.0 == b.0);
        engine.register_fn("dot", |a: V3, b: V3| a.0.dot(&b.0));
        engine.register_fn("cross", |a: V3, b: V3| V3(a.0.cross(&b.0)));
        engine.register_fn("norm", |a: V3| a.0.norm());
        engine.register_fn("unit", |a: V3| -> Result<V3, Box<EvalAltResult>> {
            let n = a.0.norm();
            if n < 1e-12 {
                return Err("unit(): the vector has zero length (coincident points, or collinear points in a cross product)".into());
            }
            Ok(V3(a.0 / n))
        });
        engine.register_fn("to_string", |a: V3| format!("[{}, {}, {}]", a.0.x, a.0.y, a.0.z));
        engine.register_fn("angle", |a: V3, b: V3, c: V3| {
            let (u, w) = (a.0 - b.0, c.0 - b.0);
            u.cross(&w).norm().atan2(u.dot(&w))
        });
        engine.register_fn("signed_angle", |a: V3, b: V3, c: V3, axis: V3| {
            let (u, w) = (a.0 - b.0, c.0 - b.0);
            let cross = u.cross(&w);
            let angle = cross.norm().atan2(u.dot(&w));
            if cross.dot(&axis.0) < 0.0 { -angle } else { angle }
        });
        engine.register_get("x", |a: &mut V3| a.0.x);
        engine.register_get("y", |a: &mut V3| a.0.y);
        engine.register_get("z", |a: &mut V3| a.0.z);
        let known: Known = Arc::default();
        let calibration: Arc<Mutex<Calibration>> = Arc::default();
        let (k, cal) = (Arc::clone(&known), Arc::clone(&calibration));
        // Rhai marks the variable resolver volatile (its signature may change), not obsolete.
        #[allow(deprecated)]
        engine.on_var(move |name, index, context| {
            if index > 0 || context.scope().contains(name) {
                return Ok(None);
            }
            let value = k.lock().ok().and_then(|k| k.get(name).cloned());
            let probing = cal.lock().is_ok_and(|c| c.mode == Mode::Probe);
            Ok(value.or_else(|| probing.then(|| Dynamic::from(V3(Vector3::repeat(f64::NAN))))))
        });
        let cal = Arc::clone(&calibration);
        engine.register_fn("calibrate", move |name: &str, point: V3, a: V3, b: V3, c: V3| -> Result<V3, Box<EvalAltResult>> {
            let mut cal = cal.lock().map_err(|_| "internal lock poisoned")?;
            Ok(V3(cal.apply(name, point.0, a.0, b.0, c.0)?))
        });
        let cal = Arc::clone(&calibration);
        engine.register_fn("static_trial", move |path: &str| {
            if let Ok(mut cal) = cal.lock() {
                cal.static_trial = Some(path.to_string());
            }
        });
        let outputs = Arc::new(Mutex::new(Outputs::default()));
        let declare = |kind: u8| {
            let o = Arc::clone(&outputs);
            move |ctx: NativeCallContext, name: &str, v: V3| {
                if let Ok(mut o) = o.lock() {
                    if o.points.iter().chain(o.vectors.iter()).any(|(n, _)| n == name) {
                        o.twice(name, ctx.call_position());
                    }
                    let list = if kind == 0 { &mut o.points } else { &mut o.vectors };
                    list.push((name.to_string(), v.0));
                }
            }
        };
        engine.register_fn("point", declare(0));
        engine.register_fn("vector", declare(1));
        let o = Arc::clone(&outputs);
        engine.register_fn("dof", move |ctx: NativeCallContext, name: &str, value: f64| {
            if let Ok(mut o) = o.lock() {
                if o.angles.iter().any(|(n, _)| n == name) {
                    o.twice(name, ctx.call_position());
                }
                o.angles.push((name.to_string(), value));
            }
        });
        let o = Arc::clone(&outputs);
        engine.register_fn("element", move |ctx: NativeCallContext, name: &str, p: &str, q: &str| {
            if let Ok(mut o) = o.lock() {
                o.elements.push((name.to_string(), p.to_string(), q.to_string()));
                o.element_calls.push(ctx.call_position());
            }
        });
        let o = Arc::clone(&outputs);
        engine.register_fn("element", move |ctx: NativeCallContext, name: &str, points: rhai::Array, vectors: rhai::Array| {
            if let Ok(mut o) = o.lock() {
                let names = |a: rhai::Array| -> Option<Vec<String>> { a.into_iter().map(|x| x.into_immutable_string().ok().map(|s| s.to_string())).collect() };
                match (names(points), names(vectors)) {
                    (Some(p), Some(v)) => {
                        if o.mechanism.bodies.iter().any(|(n, _, _)| n == name) {
                            o.twice(name, ctx.call_position());
                        }
                        o.mechanism.bodies.push((name.to_string(), p, v));
                    }
                    _ => o.invalid = Some((format!("element '{name}': points and vectors are lists of names, e.g. [\"RHipP\", \"RKneeP\"]"), ctx.call_position())),
                }
            }
        });
        let o = Arc::clone(&outputs);
        engine.register_fn("body", move |name: &str, mass: f64, com: V3, from: V3, to: V3, k_long: f64, k_transverse: f64| {
            if let Ok(mut o) = o.lock() {
                o.mechanism.masses.push(BodyDeclaration { element: name.to_string(), mass, com: com.0, axis_from: from.0, axis_to: to.0, k_long, k_transverse });
            }
        });
        let (o, k) = (Arc::clone(&outputs), Arc::clone(&known));
        engine.register_fn("de_leva", move |name: &str, segment: &str, sex: &str, from: V3, to: V3| -> Result<(), Box<EvalAltResult>> {
            let sex = match sex {
                "male" => Sex::Male,
                "female" => Sex::Female,
                other => return Err(format!("de_leva('{name}'): the sex is \"male\" or \"female\", not \"{other}\"").into()),
            };
            let s = de_leva(segment, sex).ok_or_else(|| {
                let known: Vec<String> = segments().map(|(n, a, b)| format!("{n} ({a}-{b})")).collect();
                format!("de_leva('{name}'): de Leva (1996) has no segment '{segment}'; its segments (origin-other endpoint): {}", known.join(", "))
            })?;
            let body_mass = k.lock().ok().and_then(|k| k.get("BODY_MASS").and_then(|m| m.as_float().ok())).ok_or("de_leva(): BODY_MASS is not set")?;
            if let Ok(mut o) = o.lock() {
                o.mechanism.masses.push(BodyDeclaration {
                    element: name.to_string(),
                    mass: s.mass * body_mass,
                    com: from.0 + (to.0 - from.0) * s.com,
                    axis_from: from.0,
                    axis_to: to.0,
                    k_long: s.r_longitudinal,
                    // One transverse radius: the RMS of the sagittal and transverse ones keeps
                    // the sum of the two transverse moments.
                    k_transverse: ((s.r_sagittal.powi(2) + s.r_transverse.powi(2)) / 2.0).sqrt(),
                });
            }
            Ok(())
        });
        let o = Arc::clone(&outputs);
        engine.register_fn("revolute", move |name: &str, parent: &str, child: &str, point: &str, axis: &str| {
            if let Ok(mut o) = o.lock() {
                o.mechanism.joints.push((name.into(), parent.into(), child.into(), point.into(), vec![axis.into()]));
            }
        });
        let o = Arc::clone(&outputs);
        engine.register_fn("cardan", move |name: &str, parent: &str, child: &str, point: &str, axis_parent: &str, axis_child: &str| {
            if let Ok(mut o) = o.lock() {
                o.mechanism.joints.push((name.into(), parent.into(), child.into(), point.into(), vec![axis_parent.into(), axis_child.into()]));
            }
        });
        let o = Arc::clone(&outputs);
        engine.register_fn("floating", move |ctx: NativeCallContext, name: &str| {
            if let Ok(mut o) = o.lock() {
                if o.mechanism.base.is_some() {
                    o.invalid = Some((format!("floating('{name}'): only one element can be the floating base"), ctx.call_position()));
                }
                o.mechanism.base = Some(name.to_string());
            }
        });
        let o = Arc::clone(&outputs);
        let local = move |vector: bool| {
            let o = Arc::clone(&o);
            move |element: &str, name: &str, x: f64, y: f64, z: f64| {
                if let Ok(mut o) = o.lock() {
                    o.mechanism.locals.push((element.to_string(), name.to_string(), vector, Vector3::new(x, y, z)));
                }
            }
        };
        engine.register_fn("local_point", local(false));
        engine.register_fn("local_vector", local(true));
        let trajectories: Trajectories = Arc::default();
        let tr = Arc::clone(&trajectories);
        let mean_length = move |a: &str, b: &str| -> f64 {
            let Ok(t) = tr.lock() else { return f64::NAN };
            match (t.get(a).or_else(|| t.get(&identifier(a))), t.get(b).or_else(|| t.get(&identifier(b)))) {
                (Some(pa), Some(pb)) => member_length("", &pa.iter().zip(pb).map(|(x, y)| (x - y).norm()).collect::<Vec<_>>()).length,
                _ => f64::NAN,
            }
        };
        engine.register_fn("mean_length", mean_length.clone());
        engine.register_fn("MeanLength", mean_length);
        let ast = engine.compile(source).map_err(|e| located(e.position(), e.to_string()))?;
        Ok(Self { engine, ast, outputs, trajectories, known, source: source.to_string(), calibration, absent: Mutex::default() })
    }

    /// Gives `mean_length(a, b)` the trial's point trajectories (by point name or script
    /// identifier): the mean distance over the frames where both are seen. Before this,
    /// `mean_length` is NaN.
    pub fn set_trajectories(&self, trajectories: std::collections::HashMap<String, Vec<Vector3<f64>>>) {
        if let Ok(mut t) = self.trajectories.lock() {
            *t = trajectories;
        }
    }

    /// Sets what `calibrate` does (see [`calibration`]); the static trial's local
    /// coordinates are kept across modes.
    pub fn set_calibration_mode(&self, mode: Mode) {
        if let Ok(mut c) = self.calibration.lock() {
            c.mode = mode;
        }
    }

    /// The calibration state: local coordinates, whether `calibrate` was called, the static
    /// trial the script names.
    pub fn calibration(&self) -> Calibration {
        self.calibration.lock().map(|c| c.clone()).unwrap_or_default()
    }

    /// Names (markers of the static trial) defined as NaN vectors when a frame lacks them.
    pub fn set_absent(&self, names: Vec<String>) {
        if let Ok(mut a) = self.absent.lock() {
            *a = names;
        }
    }

    /// Runs the script on one frame's primary points (name, position; NaN where occluded).
    pub fn evaluate(&self, primary: &[(String, Vector3<f64>)]) -> Result<Evaluation, ScriptError> {
        self.evaluate_with(primary, &[])
    }

    /// Runs the script with extra scalar constants (e.g. `BODY_MASS`).
    pub fn evaluate_with(&self, primary: &[(String, Vector3<f64>)], constants: &[(&str, f64)]) -> Result<Evaluation, ScriptError> {
        if let Ok(mut o) = self.outputs.lock() {
            *o = Outputs::default();
        }
        let mut scope = Scope::new();
        if let Ok(mut known) = self.known.lock() {
            known.clear();
            for (name, x) in constants {
                scope.push_constant(*name, *x);
                known.insert(name.to_string(), Dynamic::from(*x));
            }
            for (name, p) in primary {
                let id = identifier(name);
                scope.push_constant(id.clone(), V3(*p));
                known.insert(id, Dynamic::from(V3(*p)));
            }
            for name in self.absent.lock().iter().flat_map(|a| a.iter()) {
                known.entry(identifier(name)).or_insert_with(|| Dynamic::from(V3(Vector3::repeat(f64::NAN))));
            }
        }
        let result: Result<Dynamic, Box<EvalAltResult>> = self.engine.eval_ast_with_scope(&mut scope, &self.ast);
        if let Err(e) = result {
            return Err(self.explain(*e));
        }
        let o = self.outputs.lock().map_err(|_| ScriptError { line: 0, column: 0, message: "internal lock poisoned".into() })?;
        if let Some((name, at)) = &o.duplicate {
            return Err(located(*at, format!("'{name}' is defined twice")));
        }
        if let Some((message, at)) = &o.invalid {
            return Err(located(*at, message.clone()));
        }
        for ((name, p, q), at) in o.elements.iter().zip(&o.element_calls) {
            for end in [p, q] {
                if !o.points.iter().any(|(n, _)| n == end) && !primary.iter().any(|(n, _)| n == end || identifier(n) == *end) {
                    let known = o.points.iter().map(|(n, _)| n.clone()).chain(primary.iter().map(|(n, _)| identifier(n)));
                    return Err(located(*at, format!("element '{name}': no point '{end}'{}", suggest(end, known))));
                }
            }
        }
        Ok(Evaluation { points: o.points.clone(), vectors: o.vectors.clone(), elements: o.elements.clone(), angles: o.angles.clone(), mechanism: o.mechanism.clone() })
    }
}

impl ModelScript {
    /// A run-time error in words at its real place: inside a function, the line in the
    /// function (and which function, called from where); an unknown variable with the
    /// nearest names and the list of markers.
    fn explain(&self, error: EvalAltResult) -> ScriptError {
        match error {
            EvalAltResult::ErrorInFunctionCall(name, _, inner, call) => {
                let inner = self.explain(*inner);
                let at = if call.is_none() { String::new() } else { format!(" (called at line {})", call.line().unwrap_or(0)) };
                ScriptError { message: format!("in function '{name}'{at}: {}", inner.message), ..inner }
            }
            EvalAltResult::ErrorTooManyOperations(at) => located(at, "the script exceeded 100 000 operations on one frame (an endless loop?)".into()),
            EvalAltResult::ErrorVariableNotFound(name, at) => {
                let markers: Vec<String> = self.known.lock().map(|k| k.iter().filter(|(_, v)| v.is::<V3>()).map(|(n, _)| n.clone()).collect()).unwrap_or_default();
                let mut sorted = markers.clone();
                sorted.sort();
                if self.source.contains(&format!("let {name} ")) || self.source.contains(&format!("let {name}=")) {
                    return located(at, format!("'{name}' is a variable of the script's top level, which functions do not see (they see their arguments, the markers and BODY_MASS): pass it as an argument"));
                }
                located(at, format!("no variable or marker '{name}'{}; the markers are: {}", suggest(&name, markers.into_iter()), sorted.join(", ")))
            }
            EvalAltResult::ErrorStackOverflow(at) => located(at, "functions call each other more than 32 deep (an endless recursion?)".into()),
            EvalAltResult::ErrorRuntime(value, at) => located(at, value.to_string()),
            mut other => {
                let at = other.take_position();
                located(at, other.to_string())
            }
        }
    }
}

/// `; did you mean 'A' or 'B'?` for the names nearest to `name`, or nothing.
fn suggest(name: &str, known: impl Iterator<Item = String>) -> String {
    let mut near: Vec<(f64, String)> = known.map(|k| (strsim::jaro_winkler(&name.to_lowercase(), &k.to_lowercase()), k)).filter(|(s, _)| *s >= 0.8).collect();
    near.sort_by(|a, b| b.0.total_cmp(&a.0));
    near.dedup_by(|a, b| a.1 == b.1);
    match near.len() {
        0 => String::new(),
        1 => format!("; did you mean '{}'?", near[0].1),
        _ => format!("; did you mean '{}' or '{}'?", near[0].1, near[1].1),
    }
}

/// Length statistics of a rigid element over a trial: the constant length (the mean over
/// frames where both ends are seen) and the raw trajectories' error against it (the COMPAMM paper
/// figure 11), in percent.
#[derive(Debug, Clone, PartialEq)]
pub struct MemberLength {
    /// Element name.
    pub name: String,
    /// Mean length (m).
    pub length: f64,
    /// RMS error of the raw lengths (% of the mean).
    pub rms_percent: f64,
    /// Largest error (% of the mean).
    pub max_percent: f64,
    /// Frames used.
    pub frames: usize,
}

/// Member lengths from the per-frame distances `lengths[frame]` (NaN where unseen).
pub fn member_length(name: &str, lengths: &[f64]) -> MemberLength {
    let seen: Vec<f64> = lengths.iter().copied().filter(|x| x.is_finite()).collect();
    let n = seen.len().max(1) as f64;
    let mean = seen.iter().sum::<f64>() / n;
    let rel: Vec<f64> = seen.iter().map(|l| 100.0 * (l - mean) / mean).collect();
    MemberLength {
        name: name.to_string(),
        length: mean,
        rms_percent: (rel.iter().map(|e| e * e).sum::<f64>() / n).sqrt(),
        max_percent: rel.iter().fold(0.0f64, |m, e| m.max(e.abs())),
        frames: seen.len(),
    }
}
