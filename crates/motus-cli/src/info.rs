//! `motus model info|convert|list`.

use anyhow::Result;
use clap::Subcommand;
use motus_sim::model_info::summary;
use std::path::PathBuf;

/// Model subcommands.
#[derive(Subcommand, Debug)]
pub enum ModelCommand {
    /// Print a readable summary: bodies, joints, coordinates with ranges and units, markers,
    /// muscles, wrap surfaces, and what was not supported.
    Info {
        /// Model: a .osim, .toml or .urdf file, or builtin:NAME.
        model: String,
    },
    /// Convert a model, with its muscles, to the Motus TOML format (`OUT.toml`) or to an
    /// OpenSim 4 model (`OUT.osim`) that OpenSim's GUI and API open. Written atomically.
    ///
    /// In the .osim file, multi-axis joints built from massless links become one CustomJoint
    /// each, quaternion joints become FreeJoint/BallJoint (x-y-z angle coordinates), and
    /// Roller et al.'s path Hill muscles become rigid-tendon Millard2012EquilibriumMuscles; the command
    /// lists every such change.
    Convert {
        /// Model: a .osim, .toml or .urdf file, or builtin:NAME.
        model: String,
        /// Output file: .toml or .osim.
        output: PathBuf,
    },
    /// List the built-in models.
    List,
}

/// Runs a model subcommand.
pub fn run(command: ModelCommand) -> Result<()> {
    match command {
        ModelCommand::Info { model } => print!("{}", summary(&motus_io::load_system(&model)?)),
        ModelCommand::Convert { model, output } => {
            let format = output.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
            if !matches!(format.as_deref(), Some("toml" | "osim")) {
                anyhow::bail!("{}: cannot write this format; give an output ending in .toml (Motus model) or .osim (OpenSim 4 model)", output.display());
            }
            let loaded = motus_io::load_system(&model)?;
            for w in &loaded.warnings {
                eprintln!("warning: {w}");
            }
            if !loaded.unsupported.is_empty() {
                eprintln!("warning: {} unsupported elements are not written (see `motus model info`)", loaded.unsupported.len());
            }
            let s = &loaded.system;
            if format.as_deref() == Some("osim") {
                for w in motus_io::osim_write::write_file(s, &model, &loaded.meshes, &output)? {
                    eprintln!("note: {w}");
                }
            } else {
                motus_io::model_toml::write_system_file(s, &output)?;
            }
            println!(
                "wrote {} ({} bodies, nv = {}, {} muscles, {} wrap surfaces)",
                output.display(),
                s.model.nbodies(),
                s.model.nv,
                s.muscles.len(),
                s.wrap_objects.len()
            );
        }
        ModelCommand::List => {
            for (name, about) in motus_core::models::BUILTIN {
                println!("builtin:{name:<10} {about}");
            }
        }
    }
    Ok(())
}
