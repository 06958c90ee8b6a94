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
    /// Convert a model, with its muscles, to the Motus TOML format (written atomically).
    Convert {
        /// Model: a .osim, .toml or .urdf file, or builtin:NAME.
        model: String,
        /// Output .toml file.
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
            let loaded = motus_io::load_system(&model)?;
            for w in &loaded.warnings {
                eprintln!("warning: {w}");
            }
            if !loaded.unsupported.is_empty() {
                eprintln!("warning: {} unsupported elements are not written (see `motus model info`)", loaded.unsupported.len());
            }
            let s = &loaded.system;
            motus_io::model_toml::write_system_file(s, &output)?;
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
