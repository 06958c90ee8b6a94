//! A readable summary of a model (`motus model info`): bodies, joints, coordinates with
//! ranges and units, markers, muscles, wrap surfaces, couplers, actuators, constraints, and
//! what the reader could not represent.

use motus_core::{CoordinateKind, Model};
use motus_io::Loaded;
use motus_muscle::{Quadrant, WrapShape};

fn range_text(c: &motus_core::Coordinate) -> String {
    let (unit, f) = match c.kind {
        CoordinateKind::Rotational => ("deg", 180.0 / std::f64::consts::PI),
        CoordinateKind::Coupled => ("rad (coupled)", 1.0),
        _ => ("m", 1.0),
    };
    let fmt = |x: f64| if x.is_finite() { format!("{:.1}", x * f) } else if x > 0.0 { "+inf".into() } else { "-inf".into() };
    format!(
        "[{}, {}] {unit}, default {} {unit}{}{}",
        fmt(c.range[0]),
        fmt(c.range[1]),
        fmt(c.default),
        if c.clamped { ", clamped" } else { "" },
        if c.locked { ", locked" } else { "" }
    )
}

/// A readable summary of a model with its muscles, wrap surfaces, couplers, actuators and
/// what the reader could not represent.
pub fn summary(loaded: &Loaded) -> String {
    use std::fmt::Write;
    let system = &loaded.system;
    let mut s = skeleton_summary(&system.model);
    let model = &system.model;
    let body = |b: Option<usize>| b.map_or("ground", |b| model.bodies[b].name.as_str()).to_string();
    if !system.muscles.is_empty() {
        let _ = writeln!(s, "\nmuscles ({}): model, max isometric force, optimal fiber length, tendon slack length, path", system.muscles.len());
        for m in &system.muscles {
            let mapped = if m.source_type != m.kind.type_name() { format!(" (from {})", m.source_type) } else { String::new() };
            let wraps: Vec<&str> = m.path.wraps.iter().map(|w| system.wrap_objects[w.wrap].name.as_str()).collect();
            let _ = writeln!(
                s,
                "  {:<16} {}{mapped}  F0 {:.1} N  l0 {:.4} m  lts {:.4} m  {} points {} → {}{}",
                m.name,
                m.kind.type_name(),
                m.max_isometric_force,
                m.optimal_fiber_length,
                m.tendon_slack_length,
                m.path.points.len(),
                body(m.path.points[0].body),
                body(m.path.points[m.path.points.len() - 1].body),
                if wraps.is_empty() { String::new() } else { format!(", wraps over {}", wraps.join(", ")) }
            );
        }
    }
    if !system.wrap_objects.is_empty() {
        let _ = writeln!(s, "\nwrap surfaces:");
        for w in &system.wrap_objects {
            let shape = match w.shape {
                WrapShape::Cylinder { radius, length } => format!("cylinder r {radius:.4} m, length {length:.4} m"),
                WrapShape::Sphere { radius } => format!("sphere r {radius:.4} m"),
                WrapShape::Ellipsoid { radii } => format!("ellipsoid [{:.4}, {:.4}, {:.4}] m", radii[0], radii[1], radii[2]),
                WrapShape::Torus { inner_radius, outer_radius } => format!("torus {inner_radius:.4} / {outer_radius:.4} m"),
            };
            let quadrant = match w.quadrant {
                Quadrant::All => "all sides".to_string(),
                Quadrant::Half { axis, sign } => format!("{}{} side only", if sign < 0 { "-" } else { "+" }, ["x", "y", "z"][axis]),
            };
            let _ = writeln!(s, "  {:<24} on {:<16} {shape}, {quadrant}{}", w.name, body(w.body), if w.active { "" } else { ", inactive" });
        }
    }
    for c in &system.couplers {
        let _ = writeln!(s, "\ncoupler {}: {} = {} · f({})", c.name, model.q_names[c.dependent], c.scale, model.q_names[c.independent]);
    }
    if !system.actuators.is_empty() {
        let _ = writeln!(s, "\ncoordinate actuators:");
        for a in &system.actuators {
            let _ = writeln!(s, "  {:<20} on {:<20} optimal force {}", a.name, model.v_names[a.coordinate], a.optimal_force);
        }
    }
    if !loaded.warnings.is_empty() {
        let _ = writeln!(s, "\nread approximately:");
        for w in &loaded.warnings {
            let _ = writeln!(s, "  {w}");
        }
    }
    if !loaded.unsupported.is_empty() {
        let _ = writeln!(s, "\nnot supported, ignored ({}):", loaded.unsupported.len());
        for u in &loaded.unsupported {
            let _ = writeln!(s, "  {u}");
        }
    }
    s
}

fn skeleton_summary(model: &Model) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(s, "model {}: {} bodies, nq = {}, nv = {}, total mass {:.3} kg", model.name, model.nbodies(), model.nq, model.nv, model.total_mass());
    let g = model.gravity;
    let _ = writeln!(s, "gravity [{}, {}, {}] m/s²", g.x, g.y, g.z);
    let _ = writeln!(s, "\nbodies (mass kg, centre of mass m in the body frame):");
    for (b, j) in model.bodies.iter().zip(&model.joints) {
        let parent = b.parent.map_or("ground", |p| model.bodies[p].name.as_str());
        let mass = if b.massless { "massless".to_string() } else { format!("{:.4} kg", b.mass) };
        let kind = match &j.model {
            motus_core::JointModel::Axes(chain) if !matches!(j.kind, motus_core::JointKind::Universal { .. } | motus_core::JointKind::Planar) => {
                format!("{}, {} axes on one body", j.kind.type_name(), chain.axes.len())
            }
            _ => j.kind.type_name().to_string(),
        };
        let _ = writeln!(s, "  {:<22} {:<10} com [{:.4}, {:.4}, {:.4}]  joint {} ({kind}) to {}", b.name, mass, b.com.x, b.com.y, b.com.z, j.name, parent);
    }
    let _ = writeln!(s, "\ncoordinates (q names; v in matrix order: {}):", model.v_names.join(", "));
    for j in &model.joints {
        if j.model.has_quaternion() {
            let _ = writeln!(s, "  {:<22} quaternion joint: q {}", j.name, model.q_names[j.idx_q..j.idx_q + j.nq].join(", "));
        }
        for c in &j.coordinates {
            let _ = writeln!(s, "  {:<22} {}", c.name, range_text(c));
        }
    }
    if !model.markers.is_empty() {
        let _ = writeln!(s, "\nmarkers (offset m in the body frame):");
        for m in &model.markers {
            let body = m.body.map_or("ground", |b| model.bodies[b].name.as_str());
            let _ = writeln!(s, "  {:<22} on {:<18} [{:.4}, {:.4}, {:.4}]", m.name, body, m.offset.x, m.offset.y, m.offset.z);
        }
    }
    let constraints = motus_core::models::builtin_constraints(model);
    if !constraints.is_empty() {
        let _ = writeln!(s, "\nbuilt-in constraints (enforced by motus run and motus say):");
        for c in &constraints {
            if let motus_core::Constraint::PointOnEllipsoid { body, point, center, radii, .. } = c {
                let _ = writeln!(
                    s,
                    "  point [{:.4}, {:.4}, {:.4}] of {} on the ellipsoid centred at [{:.4}, {:.4}, {:.4}] m, semi-axes [{:.4}, {:.4}, {:.4}] m",
                    point.x, point.y, point.z, model.bodies[*body].name, center.x, center.y, center.z, radii.x, radii.y, radii.z
                );
            }
        }
    }
    s
}

