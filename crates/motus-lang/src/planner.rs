//! The planner (Multon et al. 1997 §4): orders become elementary motions with numbers. An articular
//! order's amplitude is the defuzzified fraction of the way from the current angle to the
//! range limit in the movement's direction (or the angle said); its duration comes from the
//! defuzzified speed, a peak angular speed between 30 and 300 °/s by default, with a
//! minimum-jerk profile (peak speed `1.875 Δ/T`). A Cartesian order moves a marker at a peak
//! speed between 0.1 and 1.0 m/s by default. A vocabulary can tune both ranges and the terms. Queries are answered from the state.

use crate::parser::{Amount, Clause, Direction, Order, Query, Sentence};
use crate::vocabulary::{BodyTable, Movement};
use crate::LangError;
use motus_core::{forward_kinematics_position, CoordinateKind, Data, Model};
use nalgebra::Vector3;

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

/// A coordinate value with its unit: degrees for rotations, metres for translations.
fn unit_of(x: f64, kind: CoordinateKind) -> String {
    if kind == CoordinateKind::Rotational {
        deg(x)
    } else {
        format!("{x:.3} m")
    }
}

/// A length (m) to the millimetre, without a sign on a rounded zero.
fn mm(x: f64) -> String {
    motus_core::format::fixed(x, 3)
}

/// An angle (rad) in degrees with one decimal, without a sign on a rounded zero.
pub fn deg(x: f64) -> String {
    format!("{}°", motus_core::format::fixed(x.to_degrees(), 1))
}

fn coordinate_of(model: &Model, table: &BodyTable, part: &str, side: Option<char>, movement: Movement, text: &str) -> Result<(usize, String, f64), LangError> {
    let Some((name, sign)) = table.lookup(part, side, movement) else {
        let at = text.find(part).map_or((0, text.len()), |k| (k, k + part.len()));
        if let Some(why) = table.wrong_side(part, side) {
            return Err(LangError::at(text, at, format!("model '{}': {why}", model.name)));
        }
        let mut can: Vec<String> = table.entries.iter().filter(|e| e.parts.contains(&part) && table.side_matches(e, side)).map(|e| format!("{}/{}", e.movement.noun(), e.movement.opposite().noun())).collect();
        can.dedup();
        let offer = if can.is_empty() { format!("it has no {part} in its body table") } else { format!("the {part} can do {}", can.join(", ")) };
        return Err(LangError::at(text, at, format!("model '{}' has no {} of the {part}; {offer}", model.name, movement.noun())));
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
                    let to = match angle {
                        Some(Amount::To(x)) => sign * x,
                        Some(Amount::By(x)) => from + sign * x,
                        None => from + fraction * (limit - from),
                    };
                    if angle.is_some() && (to < c.range[0] - 1e-9 || to > c.range[1] + 1e-9) {
                        let (most, least) = if sign > 0.0 { (c.range[1], -c.range[0]) } else { (-c.range[0], c.range[1]) };
                        let said = match angle {
                            Some(Amount::By(x)) => format!("by {} (to {} from {})", unit_of(*x, c.kind), unit_of(sign * to, c.kind), unit_of(sign * from, c.kind)),
                            _ => format!("to {}", unit_of(sign * to, c.kind)),
                        };
                        let range = match (most > 0.0, least > 0.0) {
                            (true, true) => format!("{} of {} and {} of {}", unit_of(most, c.kind), movement.noun(), unit_of(least, c.kind), movement.opposite().noun()),
                            (true, false) => format!("{} to {} of {}", unit_of(-least, c.kind), unit_of(most, c.kind), movement.noun()),
                            (false, _) => format!("no {} at all (its range is [{}, {}])", movement.noun(), unit_of(c.range[0], c.kind), unit_of(c.range[1], c.kind)),
                        };
                        return Err(LangError::at(text, (0, text.len()), format!("{} of the {part} {said} is out of range: {name} allows {range}", movement.noun())));
                    }
                    let s = speed.defuzzify(s);
                    let peak = (w0 + (w1 - w0) * s).to_radians();
                    let duration = (1.875 * (to - from).abs() / peak).max(0.2);
                    let unit = |x: f64| unit_of(x, c.kind);
                    let how = match angle {
                        Some(Amount::To(_)) => format!("{} of {} from neutral", unit_of(sign * to, c.kind), movement.noun()),
                        Some(Amount::By(x)) => format!("{} more {}", unit_of(*x, c.kind), movement.noun()),
                        None => format!("{:.0} % of the way to its limit", 100.0 * fraction),
                    };
                    let description = format!("{} of the {part}: {name} {} → {} ({how}), {duration:.2} s (peak {:.0}°/s)", movement.noun(), unit(from), unit(to), (w0 + (w1 - w0) * s));
                    q[qi] = to;
                    step.duration = step.duration.max(duration);
                    step.joints.push(JointMotion { coordinate: v, name, from, to, duration, description });
                }
                Clause::Order(order @ (Order::Cartesian { part, side, speed: s, .. } | Order::Shift { part, side, speed: s, .. })) => {
                    let marker_name = table.marker(part, *side).ok_or_else(|| LangError::at(text, (0, text.len()), format!("model '{}' has no point for the {part}", model.name)))?;
                    let marker = model.markers.iter().position(|m| m.name == marker_name).ok_or_else(|| LangError::at(text, (0, text.len()), format!("no marker '{marker_name}'")))?;
                    let mut data = Data::new(model);
                    forward_kinematics_position(model, &mut data, &q);
                    let mk = &model.markers[marker];
                    let start = mk.body.map_or(mk.offset, |b| data.world_from_body[b].transform_point(&mk.offset));
                    let target = match order {
                        Order::Cartesian { target, frame: None, .. } => Vector3::from(*target),
                        Order::Cartesian { target, frame: Some(name), .. } => {
                            let b = model.body_id(name).ok_or_else(|| {
                                let bodies: Vec<&str> = model.bodies.iter().map(|b| b.name.as_str()).collect();
                                LangError::at(text, (0, text.len()), format!("no frame '{name}' in '{}' (ground or a body: {})", model.name, bodies.join(", ")))
                            })?;
                            data.world_from_body[b].transform_point(&Vector3::from(*target))
                        }
                        Order::Shift { distance, direction, .. } => start + *distance * lab_direction(model, *direction),
                        Order::Articular { .. } => continue,
                    };
                    if let Some((origin, reach, joint)) = reach_of(model, &data, marker) {
                        let d = (target - origin).norm();
                        if d > reach * (1.0 + 1e-9) {
                            return Err(LangError::at(
                                text,
                                (0, text.len()),
                                format!("out of reach: the {part} (marker {marker_name}) reaches at most {reach:.2} m from the joint '{joint}', and [{:.3}, {:.3}, {:.3}] m is {d:.2} m from it", target.x, target.y, target.z),
                            ));
                        }
                    }
                    let distance = (target - start).norm();
                    let peak = l0 + (l1 - l0) * speed.defuzzify(s);
                    let duration = (1.875 * distance / peak).max(0.3);
                    let description = format!(
                        "move the {part} (marker {marker_name}) from [{}, {}, {}] to [{}, {}, {}] m, {duration:.2} s (peak {peak:.2} m/s)",
                        mm(start.x), mm(start.y), mm(start.z), mm(target.x), mm(target.y), mm(target.z)
                    );
                    step.duration = step.duration.max(duration);
                    step.cartesian.push(CartesianMotion { marker, target: [target.x, target.y, target.z], duration, description });
                }
                Clause::Query(query) => step.answers.push(answer(model, table, query, &q, text)?),
            }
        }
        steps.push(step);
    }
    Ok(Plan { steps })
}

/// A unit direction of the lab's anatomical frame: anterior `+x`, superior against gravity,
/// left = superior × anterior.
pub fn lab_direction(model: &Model, direction: Direction) -> Vector3<f64> {
    let up = if model.gravity.norm() > 0.0 { -model.gravity.normalize() } else { Vector3::z() };
    let forward = Vector3::x();
    let left = up.cross(&forward);
    match direction {
        Direction::Up => up,
        Direction::Down => -up,
        Direction::Forward => forward,
        Direction::Backward => -forward,
        Direction::Left => left,
        Direction::Right => -left,
    }
}

/// How far a marker can get from the first moving joint of its chain: the origin of that
/// joint (world), the reach (the sum of the segment lengths below it), and its name.
pub fn reach_of(model: &Model, data: &Data<f64>, marker: usize) -> Option<(Vector3<f64>, f64, String)> {
    let mk = &model.markers[marker];
    let mut chain = vec![];
    let mut b = mk.body;
    while let Some(x) = b {
        chain.push(x);
        b = model.bodies[x].parent;
    }
    let top = chain.iter().rposition(|&b| model.joints[b].nv > 0)?;
    let mut reach = mk.offset.norm();
    for &b in &chain[..top] {
        reach += model.joints[b].placement.translation.norm() + model.joints[b].child_placement.translation.norm();
    }
    let t = chain[top];
    reach += model.joints[t].child_placement.translation.norm();
    let parent_pose = model.bodies[t].parent.map(|p| data.world_from_body[p].transform_point(&model.joints[t].placement.translation)).unwrap_or(model.joints[t].placement.translation);
    Some((parent_pose, reach, model.joints[t].name.clone()))
}

/// Answers a query at configuration `q`.
pub fn answer(model: &Model, table: &BodyTable, query: &Query, q: &[f64], text: &str) -> Result<String, LangError> {
    match query {
        Query::Position { part, side } => {
            let marker_name = table.marker(part, *side).ok_or_else(|| LangError::at(text, (0, text.len()), format!("model '{}' has no point for the {part}", model.name)))?;
            let mk = model.markers.iter().find(|m| m.name == marker_name).ok_or_else(|| LangError::at(text, (0, text.len()), format!("no marker '{marker_name}'")))?;
            let mut data = Data::new(model);
            forward_kinematics_position(model, &mut data, q);
            let x = mk.body.map_or(mk.offset, |b| data.world_from_body[b].transform_point(&mk.offset));
            Ok(format!("the {part} (marker {marker_name}) is at [{}, {}, {}] m in the lab frame (x forward)", mm(x.x), mm(x.y), mm(x.z)))
        }
        Query::Angle { part, side } => {
            let entries: Vec<&crate::vocabulary::Entry> = table.entries.iter().filter(|e| e.parts.contains(&part.as_str()) && table.side_matches(e, *side)).collect();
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
