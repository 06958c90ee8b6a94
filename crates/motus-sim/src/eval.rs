//! Model quantities at given states, JSON in and out (`motus eval`): what other languages
//! and cross-checks drive Motus with. [`SCHEMA`] documents the input and the quantities.

use anyhow::{anyhow, bail, Context, Result};
use motus_core::{
    aba, center_of_mass, crba, forward_kinematics, generalized_gravity, kinetic_energy, marker_kinematics, nonlinear_effects, potential_energy, rnea, Data, Model,
};
use motus_muscle::{MomentArms, Musculoskeletal};
use nalgebra::DMatrix;
use serde_json::{json, Map, Value};

/// The input schema and the quantities, for `--help`.
pub const SCHEMA: &str = r#"INPUT (JSON):
  {
    "quantities": ["mass_matrix", "inverse_dynamics", ...],
    "states": [
      { "q":   {"coordinate": value, ...},   # rad or m; missing coordinates take their default
        "v":   {"coordinate": value, ...},   # rad/s or m/s; missing entries are 0
        "a":   {"coordinate": value, ...},   # rad/s² or m/s²; missing entries are 0
        "tau": {"coordinate": value, ...},   # N·m or N; missing entries are 0
        "activations": {"muscle": value} }   # 0..1; missing muscles take their minimum activation
    ]
  }
  q, v, a and tau may also be arrays in model order (len nq for q, nv for the others).

QUANTITIES:
  mass_matrix        joint-space inertia matrix M(q), nv × nv, rows and columns in "coordinates" order
  inverse_dynamics   τ = M(q) a + C(q, v) v + g(q)          {coordinate: N·m or N}
  forward_dynamics   a = M(q)⁻¹ (τ − C(q, v) v − g(q))       {coordinate: rad/s² or m/s²}
  nonlinear_effects  C(q, v) v + g(q)                        {coordinate: N·m or N}
  gravity            g(q)                                    {coordinate: N·m or N}
  body_poses         {body: {"position": [x, y, z] m, "rotation": 3×3 rows, world_from_body}}
  marker_positions   {marker: [x, y, z] m, world frame}
  com                centre of mass [x, y, z] m, world frame
  energy             {"kinetic": J, "potential": J, "total": J} (potential relative to the world origin)
  muscle_lengths     {muscle: m} muscle-tendon length along its path (via points and wrapping)
  muscle_speeds      {muscle: m/s} lengthening speed dl/dt at (q, v)
  moment_arms        {muscle: {coordinate: m}} r = -dl/dq (exact, by automatic differentiation);
                     coordinates that cannot change the muscle's length are left out
  tension_moment_arms {muscle: {coordinate: m}} generalized force per newton of tension with
                     coordinate couplers applied: what OpenSim's computeMomentArm reports
  muscle_forces      {muscle: N} tendon force at the state's activations: rigid tendons at the
                     muscle's lengthening speed, elastic tendons at static equilibrium
  muscle_fiber_states {muscle: {fiber_length, pennation_angle, tendon_length, fiber_velocity,
                     active_force_length, passive_force_length, force_velocity, fiber_force,
                     tendon_force}} (m, rad, m, m/s, -, -, -, N, N)
  muscle_generalized_forces {coordinate: N·m or N} sum over muscles of tension × tension moment arm

OUTPUT (JSON):
  { "coordinates": [velocity names in matrix order; for .osim models, OpenSim's coordinate order],
    "results": [ {quantity: value, ...} one object per state ] }

QUATERNION JOINTS:
  A spherical joint J has q entries J_qw, J_qx, J_qy, J_qz (unit quaternion, w first; default
  identity; normalized on input) and v entries J_wx, J_wy, J_wz (angular velocity in the child
  frame). A free joint J adds J_tx, J_ty, J_tz to q (child origin in the parent frame, m) and
  J_vx, J_vy, J_vz to v (velocity of the child origin in the child frame). Other joints use
  their coordinate names for both q and v.

EXAMPLE:
  echo '{"quantities": ["inverse_dynamics"], "states": [{"q": {"shoulder_flexion": 0.5}}]}' > s.json
  motus eval builtin:arm2 --input s.json"#;

const QUANTITIES: [&str; 16] = [
    "mass_matrix",
    "inverse_dynamics",
    "forward_dynamics",
    "nonlinear_effects",
    "gravity",
    "body_poses",
    "marker_positions",
    "com",
    "energy",
    "muscle_lengths",
    "muscle_speeds",
    "moment_arms",
    "tension_moment_arms",
    "muscle_forces",
    "muscle_fiber_states",
    "muscle_generalized_forces",
];

struct State {
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    tau: Vec<f64>,
    activations: Vec<f64>,
}

fn read_vector(model: &Model, value: Option<&Value>, names: &[String], defaults: Vec<f64>, what: &str, state: usize) -> Result<Vec<f64>> {
    let mut out = defaults;
    let Some(value) = value else { return Ok(out) };
    let number = |x: &Value, key: &str| -> Result<f64> {
        let f = x.as_f64().ok_or_else(|| anyhow!("states[{state}].{what}.{key}: expected a number, got {x}"))?;
        if !f.is_finite() {
            bail!("states[{state}].{what}.{key}: value must be finite");
        }
        Ok(f)
    };
    match value {
        Value::Object(map) => {
            for (key, x) in map {
                let k = names.iter().position(|n| n == key).ok_or_else(|| {
                    anyhow!(
                        "states[{state}].{what}: '{key}' is not a {} entry of model '{}' (known: {})",
                        what,
                        model.name,
                        names.join(", ")
                    )
                })?;
                out[k] = number(x, key)?;
            }
        }
        Value::Array(list) => {
            if list.len() != out.len() {
                bail!("states[{state}].{what}: {} values given, the model needs {}", list.len(), out.len());
            }
            for (k, x) in list.iter().enumerate() {
                out[k] = number(x, &k.to_string())?;
            }
        }
        other => bail!("states[{state}].{what}: expected an object {{name: value}} or an array, got {other}"),
    }
    Ok(out)
}

fn read_activations(system: &Musculoskeletal, value: Option<&Value>, state: usize) -> Result<Vec<f64>> {
    let mut out: Vec<f64> = system.muscles.iter().map(|m| m.minimum_activation).collect();
    let Some(value) = value else { return Ok(out) };
    let map = value.as_object().ok_or_else(|| anyhow!("states[{state}].activations: expected an object {{muscle: activation}}"))?;
    for (name, x) in map {
        let k = system.muscle_index(name).ok_or_else(|| {
            let known: Vec<&str> = system.muscles.iter().map(|m| m.name.as_str()).collect();
            anyhow!("states[{state}].activations: '{name}' is not a muscle of this model (known: {})", known.join(", "))
        })?;
        let a = x.as_f64().ok_or_else(|| anyhow!("states[{state}].activations.{name}: expected a number, got {x}"))?;
        if !(0.0..=1.0).contains(&a) {
            bail!("states[{state}].activations.{name}: activation must be in [0, 1], got {a}");
        }
        out[k] = a.max(system.muscles[k].minimum_activation);
    }
    Ok(out)
}

fn parse_states(system: &Musculoskeletal, input: &Value) -> Result<(Vec<String>, Vec<State>)> {
    let model = &system.model;
    let obj = input.as_object().ok_or_else(|| anyhow!("the input must be a JSON object with \"quantities\" and \"states\""))?;
    for key in obj.keys() {
        if key != "quantities" && key != "states" {
            bail!("unknown input key '{key}' (expected \"quantities\" and \"states\")");
        }
    }
    let quantities: Vec<String> = obj
        .get("quantities")
        .and_then(Value::as_array)
        .ok_or_else(|| anyhow!("\"quantities\" must be an array of names"))?
        .iter()
        .map(|q| {
            let name = q.as_str().ok_or_else(|| anyhow!("quantities: expected names, got {q}"))?;
            if !QUANTITIES.contains(&name) {
                bail!("unknown quantity '{name}' (known: {})", QUANTITIES.join(", "));
            }
            Ok(name.to_string())
        })
        .collect::<Result<_>>()?;
    let states = obj.get("states").and_then(Value::as_array).ok_or_else(|| anyhow!("\"states\" must be an array"))?;
    let mut out = vec![];
    for (k, s) in states.iter().enumerate() {
        let s = s.as_object().ok_or_else(|| anyhow!("states[{k}]: expected an object with q, v, a, tau"))?;
        for key in s.keys() {
            if !["q", "v", "a", "tau", "activations"].contains(&key.as_str()) {
                bail!("states[{k}]: unknown key '{key}' (expected q, v, a, tau, activations)");
            }
        }
        let mut q = read_vector(model, s.get("q"), &model.q_names, model.default_q(), "q", k)?;
        for j in &model.joints {
            if j.model.has_quaternion() {
                let quat = &q[j.idx_q..j.idx_q + 4];
                if quat.iter().map(|x| x * x).sum::<f64>() < 1e-24 {
                    bail!("states[{k}].q: the quaternion of joint '{}' is zero", j.name);
                }
            }
        }
        model.normalize(&mut q);
        let zeros = vec![0.0; model.nv];
        out.push(State {
            q,
            v: read_vector(model, s.get("v"), &model.v_names, zeros.clone(), "v", k)?,
            a: read_vector(model, s.get("a"), &model.v_names, zeros.clone(), "a", k)?,
            tau: read_vector(model, s.get("tau"), &model.v_names, zeros, "tau", k)?,
            activations: read_activations(system, s.get("activations"), k)?,
        });
    }
    Ok((quantities, out))
}

fn named(system: &Musculoskeletal, values: &[f64]) -> Value {
    let names = &system.model.v_names;
    Value::Object(system.coordinate_order.iter().map(|&k| (names[k].clone(), json!(values[k]))).collect())
}

fn per_muscle(system: &Musculoskeletal, values: &[f64]) -> Value {
    Value::Object(system.muscles.iter().zip(values).map(|(m, x)| (m.name.clone(), json!(x))).collect())
}

/// Evaluates the quantities for every state.
pub fn evaluate(system: &Musculoskeletal, input: &Value) -> Result<Value> {
    let model = &system.model;
    let (quantities, states) = parse_states(system, input)?;
    let mut speeds = vec![0.0; system.muscles.len()];
    let mut data = Data::<f64>::new(model);
    let mut geometry = MomentArms::new(system);
    let mut per = vec![0.0; system.muscles.len()];
    let mut arms = DMatrix::zeros(system.muscles.len(), model.nv);
    let order = &system.coordinate_order;
    let mut results = vec![];
    for (k, s) in states.iter().enumerate() {
        let mut r = Map::new();
        forward_kinematics(model, &mut data, &s.q, &s.v, &s.a);
        for quantity in &quantities {
            let value = match quantity.as_str() {
                "mass_matrix" => {
                    let m = crba(model, &mut data, &s.q);
                    json!(order.iter().map(|&i| order.iter().map(|&j| m[(i, j)]).collect::<Vec<_>>()).collect::<Vec<_>>())
                }
                "inverse_dynamics" => named(system, rnea(model, &mut data, &s.q, &s.v, &s.a, None).as_slice()),
                "forward_dynamics" => {
                    let ddq = aba(model, &mut data, &s.q, &s.v, &s.tau, None).with_context(|| format!("states[{k}]"))?;
                    named(system, ddq.as_slice())
                }
                "nonlinear_effects" => named(system, nonlinear_effects(model, &mut data, &s.q, &s.v).as_slice()),
                "gravity" => named(system, generalized_gravity(model, &mut data, &s.q).as_slice()),
                "body_poses" => {
                    forward_kinematics(model, &mut data, &s.q, &s.v, &s.a);
                    Value::Object(
                        model
                            .bodies
                            .iter()
                            .zip(&data.world_from_body)
                            .map(|(b, x)| {
                                let r = &x.rotation;
                                (
                                    b.name.clone(),
                                    json!({
                                        "position": [x.translation.x, x.translation.y, x.translation.z],
                                        "rotation": (0..3).map(|i| (0..3).map(|j| r[(i, j)]).collect::<Vec<_>>()).collect::<Vec<_>>(),
                                    }),
                                )
                            })
                            .collect(),
                    )
                }
                "marker_positions" => {
                    forward_kinematics(model, &mut data, &s.q, &s.v, &s.a);
                    marker_kinematics(model, &mut data);
                    Value::Object(
                        model.markers.iter().zip(&data.marker_position).map(|(m, p)| (m.name.clone(), json!([p.x, p.y, p.z]))).collect(),
                    )
                }
                "com" => {
                    forward_kinematics(model, &mut data, &s.q, &s.v, &s.a);
                    let c = center_of_mass(model, &mut data);
                    json!([c.x, c.y, c.z])
                }
                "energy" => {
                    forward_kinematics(model, &mut data, &s.q, &s.v, &s.a);
                    let (ke, pe) = (kinetic_energy(model, &data), potential_energy(model, &data));
                    json!({"kinetic": ke, "potential": pe, "total": ke + pe})
                }
                "muscle_lengths" => {
                    geometry.lengths(system, &s.q, &mut per).with_context(|| format!("states[{k}]"))?;
                    per_muscle(system, &per)
                }
                "muscle_speeds" => {
                    geometry.speeds(system, &s.q, &s.v, &mut per).with_context(|| format!("states[{k}]"))?;
                    per_muscle(system, &per)
                }
                "muscle_forces" | "muscle_fiber_states" | "muscle_generalized_forces" => {
                    geometry.lengths(system, &s.q, &mut per).with_context(|| format!("states[{k}]"))?;
                    geometry.speeds(system, &s.q, &s.v, &mut speeds).with_context(|| format!("states[{k}]"))?;
                    let mut fibers = Vec::with_capacity(system.muscles.len());
                    for (m, muscle) in system.muscles.iter().enumerate() {
                        let a = s.activations[m];
                        let fiber = muscle.fiber_state(a, per[m], speeds[m]);
                        fibers.push(fiber.with_context(|| format!("states[{k}]"))?);
                    }
                    match quantity.as_str() {
                        "muscle_forces" => Value::Object(
                            system.muscles.iter().zip(&fibers).map(|(m, f)| (m.name.clone(), json!(f.tendon_force))).collect(),
                        ),
                        "muscle_fiber_states" => Value::Object(
                            system
                                .muscles
                                .iter()
                                .zip(&fibers)
                                .map(|(m, f)| {
                                    (
                                        m.name.clone(),
                                        json!({"fiber_length": f.fiber_length, "pennation_angle": f.pennation_angle,
                                               "tendon_length": f.tendon_length, "fiber_velocity": f.fiber_velocity,
                                               "active_force_length": f.active_force_length, "passive_force_length": f.passive_force_length,
                                               "force_velocity": f.force_velocity, "fiber_force": f.fiber_force, "tendon_force": f.tendon_force}),
                                    )
                                })
                                .collect(),
                        ),
                        _ => {
                            geometry.tension_moment_arms(system, &s.q, &mut arms).with_context(|| format!("states[{k}]"))?;
                            let tau: Vec<f64> =
                                (0..model.nv).map(|c| (0..system.muscles.len()).map(|m| arms[(m, c)] * fibers[m].tendon_force).sum()).collect();
                            named(system, &tau)
                        }
                    }
                }
                "moment_arms" | "tension_moment_arms" => {
                    if quantity == "moment_arms" {
                        geometry.moment_arms(system, &s.q, &mut arms).with_context(|| format!("states[{k}]"))?;
                    } else {
                        geometry.tension_moment_arms(system, &s.q, &mut arms).with_context(|| format!("states[{k}]"))?;
                        system.couple_moment_arms(&s.q, &mut arms);
                    }
                    Value::Object(
                        system
                            .muscles
                            .iter()
                            .enumerate()
                            .map(|(m, muscle)| {
                                let row: Map<String, Value> = order
                                    .iter()
                                    .filter(|&&c| arms[(m, c)] != 0.0)
                                    .map(|&c| (model.v_names[c].clone(), json!(arms[(m, c)])))
                                    .collect();
                                (muscle.name.clone(), Value::Object(row))
                            })
                            .collect(),
                    )
                }
                other => bail!("unknown quantity '{other}'"),
            };
            r.insert(quantity.clone(), value);
        }
        results.push(Value::Object(r));
    }
    let names: Vec<&String> = order.iter().map(|&k| &model.v_names[k]).collect();
    Ok(json!({"coordinates": names, "results": results}))
}

