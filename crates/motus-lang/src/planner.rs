//! The planner (Multon et al. 1997 §4): orders become elementary motions with numbers. An articular
//! order's amplitude is the defuzzified fraction of the way from the current angle to the
//! range limit in the movement's direction (or the angle said); its duration comes from the
//! defuzzified speed, a peak angular speed between 30 and 300 °/s by default, with a
//! minimum-jerk profile (peak speed `1.875 Δ/T`). A Cartesian order moves a marker at a peak
//! speed between 0.1 and 1.0 m/s by default. A vocabulary can tune both ranges and the terms. Queries are answered from the state.

use crate::parser::{Clause, Order, Query, Sentence};
use crate::vocabulary::{BodyTable, Movement};
use crate::LangError;
use motus_core::{forward_kinematics_position, CoordinateKind, Data, Model};

/// A joint motion: one coordinate to a target.
#[derive(Debug, Clone, PartialEq)]
pub struct JointMotion {
    /// Velocity index of the coordinate.
    pub coordinate: usize,
    /// Coordinate name.
    pub name: String,
    /// Start and target values (rad or m).
    pub from: f64,
    /// Target.
    pub to: f64,
    /// Duration (s).
    pub duration: f64,
    /// What was understood, for people.
    pub description: String,
}

/// A Cartesian motion: a marker to a position in ground.
#[derive(Debug, Clone, PartialEq)]
pub struct CartesianMotion {
    /// Marker index.
    pub marker: usize,
    /// Target (m).
    pub target: [f64; 3],
    /// Duration (s).
    pub duration: f64,
    /// What was understood.
    pub description: String,
}

/// One step: motions run together, and answers to queries.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Step {
    /// Joint motions.
    pub joints: Vec<JointMotion>,
    /// Cartesian motions.
    pub cartesian: Vec<CartesianMotion>,
    /// Answers to queries (asked at the start of the step).
    pub answers: Vec<String>,
    /// Duration (s): the longest motion.
    pub duration: f64,
}

/// A plan: steps in sequence.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Plan {
    /// Steps.
    pub steps: Vec<Step>,
}

/// An angle (rad) in degrees with one decimal, without a sign on a rounded zero.
pub fn deg(x: f64) -> String {
    let s = format!("{:.1}°", x.to_degrees());
    if s == "-0.0°" {
        "0.0°".into()
    } else {
        s
    }
}

fn coordinate_of(model: &Model, table: &BodyTable, part: &str, side: Option<char>, movement: Movement, text: &str) -> Result<(usize, String, f64), LangError> {
    let Some((name, sign)) = table.lookup(part, side, movement) else {
        return Err(LangError::at(text, (0, text.len()), format!("model '{}' has no {} of the {part}", model.name, movement.noun())));
    };
    let v = model.v_index(&name).ok_or_else(|| LangError::at(text, (0, text.len()), format!("the body table names '{name}', which is not a coordinate of '{}'", model.name)))?;
    Ok((v, name, sign))
}

/// Plans `sentence` on `model` from configuration `q` (velocity-indexed values for models
/// with `nq = nv`); `text` is used for error messages.
pub fn plan(model: &Model, table: &BodyTable, sentence: &Sentence, q: &[f64], text: &str) -> Result<Plan, LangError> {
    let amplitude = &table.tuning.amplitude;
    let speed = &table.tuning.speed;
    let [w0, w1] = table.tuning.angular_speed_deg_s;
    let [l0, l1] = table.tuning.linear_speed_m_s;
    let mut q = q.to_vec();
    let mut steps = vec![];
    for clauses in &sentence.steps {
        let mut step = Step::default();
        for clause in clauses {
            match clause {
                Clause::Order(Order::Articular { movement, part, side, amplitude: a, speed: s, angle }) => {
                    let (v, name, sign) = coordinate_of(model, table, part, *side, *movement, text)?;
                    let c = model.coordinates().find(|c| c.name == name).ok_or_else(|| LangError::at(text, (0, text.len()), format!("no coordinate '{name}'")))?;
                    let qi = model.q_index(&name).unwrap_or(v);
                    let from = q[qi];
                    let fraction = amplitude.defuzzify(a);
                    let limit = if sign > 0.0 { c.range[1] } else { c.range[0] };
                    if step.joints.iter().any(|j| j.coordinate == v) {
                        return Err(LangError::at(text, (0, text.len()), format!("contradictory orders: {name} is moved twice in one step (use 'then' to sequence them)")));
                    }
                    let mut note = String::new();
                    let to = match angle {
                        Some(x) if *x < c.range[0] || *x > c.range[1] => {
                            let clamped = (*x).clamp(c.range[0], c.range[1]);
                            note = format!("; {} is outside {name}'s range [{}, {}], clamped", deg(*x), deg(c.range[0]), deg(c.range[1]));
                            clamped
                        }
                        Some(x) => *x,
                        None => from + fraction * (limit - from),
                    };
                    let s = speed.defuzzify(s);
                    let peak = (w0 + (w1 - w0) * s).to_radians();
                    let duration = (1.875 * (to - from).abs() / peak).max(0.2);
                    let unit = |x: f64| if c.kind == CoordinateKind::Rotational { deg(x) } else { format!("{x:.3} m") };
                    let how = match angle {
                        Some(_) => "to the angle given".to_string(),
                        None => format!("{:.0} % of the way to its limit", 100.0 * fraction),
                    };
                    let description = format!("{} of the {part}: {name} {} → {} ({how}), {duration:.2} s (peak {:.0}°/s){note}", movement.noun(), unit(from), unit(to), (w0 + (w1 - w0) * s));
                    q[qi] = to;
                    step.duration = step.duration.max(duration);
                    step.joints.push(JointMotion { coordinate: v, name, from, to, duration, description });
                }
                Clause::Order(Order::Cartesian { part, side, target, frame, speed: s }) => {
                    let marker_name = table.marker(part, *side).ok_or_else(|| LangError::at(text, (0, text.len()), format!("model '{}' has no point for the {part}", model.name)))?;
                    let marker = model.markers.iter().position(|m| m.name == marker_name).ok_or_else(|| LangError::at(text, (0, text.len()), format!("no marker '{marker_name}'")))?;
                    let mut data = Data::new(model);
                    forward_kinematics_position(model, &mut data, &q);
                    let target = match frame {
                        None => *target,
                        Some(name) => {
                            let b = model.body_id(name).ok_or_else(|| {
                                let bodies: Vec<&str> = model.bodies.iter().map(|b| b.name.as_str()).collect();
                                LangError::at(text, (0, text.len()), format!("no frame '{name}' in '{}' (ground or a body: {})", model.name, bodies.join(", ")))
                            })?;
                            let x = data.world_from_body[b].transform_point(&nalgebra::Vector3::from(*target));
                            [x.x, x.y, x.z]
                        }
                    };
                    let target = &target;
                    let mk = &model.markers[marker];
                    let start = mk.body.map_or(mk.offset, |b| data.world_from_body[b].transform_point(&mk.offset));
                    let distance = (nalgebra::Vector3::from(*target) - start).norm();
                    let peak = l0 + (l1 - l0) * speed.defuzzify(s);
                    let duration = (1.875 * distance / peak).max(0.3);
                    let description = format!(
                        "move the {part} (marker {marker_name}) from [{:.3}, {:.3}, {:.3}] to [{:.3}, {:.3}, {:.3}] m, {duration:.2} s (peak {peak:.2} m/s)",
                        start.x, start.y, start.z, target[0], target[1], target[2]
                    );
                    step.duration = step.duration.max(duration);
                    step.cartesian.push(CartesianMotion { marker, target: *target, duration, description });
                }
                Clause::Query(query) => step.answers.push(answer(model, table, query, &q, text)?),
            }
        }
        steps.push(step);
    }
    Ok(Plan { steps })
}

/// Answers a query at configuration `q`.
pub fn answer(model: &Model, table: &BodyTable, query: &Query, q: &[f64], text: &str) -> Result<String, LangError> {
    match query {
        Query::Angle { part, side } => {
            let entries: Vec<&crate::vocabulary::Entry> =
                table.entries.iter().filter(|e| e.parts.contains(&part.as_str()) && (e.side == *side || (side.is_none() && (e.side.is_none() || e.side == Some('r'))))).collect();
            if entries.is_empty() {
                return Err(LangError::at(text, (0, text.len()), format!("model '{}' has no angle for the {part}", model.name)));
            }
            let mut seen = vec![];
            let mut parts = vec![];
            for e in entries {
                if seen.contains(&e.coordinate) {
                    continue;
                }
                seen.push(e.coordinate.clone());
                let k = model.q_index(&e.coordinate).unwrap_or(0);
                parts.push(format!("{} {}", e.coordinate, deg(q[k])));
            }
            Ok(format!("the {part}: {}", parts.join(", ")))
        }
        Query::Is { part, side, movement } => {
            let (_, name, sign) = coordinate_of(model, table, part, *side, *movement, text)?;
            let c = model.coordinates().find(|c| c.name == name).ok_or_else(|| LangError::at(text, (0, text.len()), format!("no coordinate '{name}'")))?;
            let k = model.q_index(&name).unwrap_or(0);
            let limit = if sign > 0.0 { c.range[1] } else { c.range[0] };
            let neutral = 0.0f64.clamp(c.range[0], c.range[1]);
            let fraction = if (limit - neutral).abs() > 1e-12 { ((q[k] - neutral) / (limit - neutral)).clamp(0.0, 1.0) } else { 0.0 };
            let amplitude = &table.tuning.amplitude;
            let grade = amplitude.terms.iter().map(|(n, t)| (*n, t.membership(fraction))).max_by(|a, b| a.1.total_cmp(&b.1)).map_or("not", |(n, _)| n);
            let past = participle(*movement);
            Ok(if fraction > 0.05 {
                format!("yes, the {part} is {grade} {past} ({name} {}, {:.0} % of its range in that direction)", deg(q[k]), 100.0 * fraction)
            } else {
                format!("no, the {part} is not {past} ({name} {})", deg(q[k]))
            })
        }
    }
}

fn participle(m: Movement) -> &'static str {
    crate::vocabulary::MOVEMENT_WORDS.iter().find(|(w, mv)| *mv == m && w.ends_with("ed")).map_or("moved", |(w, _)| *w)
}
