//! `motus model info|convert|list`.

use anyhow::Result;
use clap::Subcommand;
use motus_core::{CoordinateKind, Model};
use std::path::PathBuf;

/// Model subcommands.
#[derive(Subcommand, Debug)]
pub enum ModelCommand {
    /// Print a readable summary: bodies, joints, coordinates with ranges and units, markers.
    Info {
        /// Model: a .toml or .urdf file, or builtin:NAME.
        model: String,
    },
    /// Convert a model to the Motus TOML format (written atomically).
    Convert {
        /// Model: a .toml or .urdf file, or builtin:NAME.
        model: String,
        /// Output .toml file.
        output: PathBuf,
    },
    /// List the built-in models.
    List,
}

fn range_text(c: &motus_core::Coordinate) -> String {
    let (unit, f) = match c.kind {
        CoordinateKind::Rotational => ("deg", 180.0 / std::f64::consts::PI),
        _ => ("m", 1.0),
    };
    let fmt = |x: f64| if x.is_finite() { format!("{:.1}", x * f) } else if x > 0.0 { "+inf".into() } else { "-inf".into() };
    format!("[{}, {}] {unit}, default {} {unit}{}", fmt(c.range[0]), fmt(c.range[1]), fmt(c.default), if c.locked { ", locked" } else { "" })
}

/// A readable summary of a model.
pub fn summary(model: &Model) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(s, "model {}: {} bodies, nq = {}, nv = {}, total mass {:.3} kg", model.name, model.nbodies(), model.nq, model.nv, model.total_mass());
    let g = model.gravity;
    let _ = writeln!(s, "gravity [{}, {}, {}] m/s²", g.x, g.y, g.z);
    let _ = writeln!(s, "\nbodies (mass kg, centre of mass m in the body frame):");
    for (b, j) in model.bodies.iter().zip(&model.joints) {
        let parent = b.parent.map_or("ground", |p| model.bodies[p].name.as_str());
        let mass = if b.massless { "massless".to_string() } else { format!("{:.4} kg", b.mass) };
        let _ = writeln!(s, "  {:<22} {:<10} com [{:.4}, {:.4}, {:.4}]  joint {} ({}) to {}", b.name, mass, b.com.x, b.com.y, b.com.z, j.name, j.kind.type_name(), parent);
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
    s
}

/// Runs a model subcommand.
pub fn run(command: ModelCommand) -> Result<()> {
    match command {
        ModelCommand::Info { model } => print!("{}", summary(&motus_io::load_model(&model)?)),
        ModelCommand::Convert { model, output } => {
            let m = motus_io::load_model(&model)?;
            motus_io::model_toml::write_file(&m, &output)?;
            println!("wrote {} ({} bodies, nv = {})", output.display(), m.nbodies(), m.nv);
        }
        ModelCommand::List => {
            for (name, about) in motus_core::models::BUILTIN {
                println!("builtin:{name:<10} {about}");
            }
        }
    }
    Ok(())
}
