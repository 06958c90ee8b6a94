//! # motus-io
//!
//! File formats for Motus. A format module reads a file into plain structs with precise errors
//! (file, line, element), then builds a [`motus_core::Model`] through
//! [`motus_core::ModelBuilder`]; dynamics code never sees a file.
//!
//! - [`model_toml`]: the Motus model format (read and written losslessly),
//! - [`urdf`]: URDF import,
//! - [`osim`]: OpenSim 4 and 3 model and marker-set import (with muscles),
//! - [`xml`]: XML as OpenSim writes it (scoped element names),
//! - [`table`]: `.sto`, `.mot`, `.trc`, `.anc` and CSV time series,
//! - [`c3d`]: C3D markers, analogs and force platforms (through `c3dio`),
//! - [`atomic`]: writes that never leave a partial file behind.
//!
//! [`load_model`] picks the reader from the file extension, or a built-in model for
//! `builtin:NAME`.

#![warn(clippy::unwrap_used)]

pub mod atomic;
pub mod c3d;
pub mod cmc_setup;
pub mod error;
pub mod geometry;
pub mod model_toml;
pub mod muscle_toml;
pub mod osim;
pub mod osim_write;
pub mod plot;
pub mod results;
pub mod scale_setup;
pub mod setup;
pub mod table;
mod toml_common;
pub mod urdf;
pub mod xml;

pub use error::IoError;

use motus_core::Model;
use motus_muscle::Musculoskeletal;
use std::path::Path;

/// A model with its muscles and what the reader could not represent.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The model and its muscles (none for URDF and Motus TOML files).
    pub system: Musculoskeletal,
    /// Elements that were ignored, by path in the file.
    pub unsupported: Vec<String>,
    /// Elements read approximately.
    pub warnings: Vec<String>,
    /// The display meshes an `.osim` file attaches to its bodies (none for other models).
    pub meshes: Vec<geometry::MeshRef>,
}

/// Loads a model with its muscles: an OpenSim `.osim` file, a Motus TOML file, the built-in
/// human with its 2 × 27 arm muscles (`builtin:human40_hill`, `builtin:driver`), or anything
/// [`load_model`] reads.
pub fn load_system(spec: &str) -> Result<Loaded, IoError> {
    let path = Path::new(spec);
    if path.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("osim")) {
        let m = osim::read_file(path)?;
        return Ok(Loaded { system: m.system, unsupported: m.unsupported, warnings: m.warnings, meshes: m.meshes });
    }
    if path.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("toml")) {
        let system = model_toml::read_system_file(path)?;
        return Ok(Loaded { warnings: system.model.warnings.clone(), system, unsupported: vec![], meshes: vec![] });
    }
    if matches!(spec, "builtin:human40_hill" | "builtin:driver") {
        let system = motus_muscle::arm_muscles::with_arm_muscles(load_model(spec)?).map_err(|e| IoError::Unsupported { path: spec.into(), element: "arm muscles".into(), message: e.to_string() })?;
        return Ok(Loaded { system, unsupported: vec![], warnings: vec![], meshes: vec![] });
    }
    let model = load_model(spec)?;
    Ok(Loaded { warnings: model.warnings.clone(), system: Musculoskeletal::from_model(model), unsupported: vec![], meshes: vec![] })
}

/// Loads a model from a `.osim`, `.toml` or `.urdf` file, or a built-in model named
/// `builtin:NAME` (muscles are dropped; see [`load_system`]).
pub fn load_model(spec: &str) -> Result<Model, IoError> {
    if let Some(name) = spec.strip_prefix("builtin:") {
        return motus_core::models::builtin(name).ok_or_else(|| IoError::UnknownBuiltin {
            name: name.into(),
            known: motus_core::models::BUILTIN.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", "),
        });
    }
    let path = Path::new(spec);
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("toml") => model_toml::read_file(path),
        Some("urdf") => urdf::read_file(path),
        Some("osim") => Ok(osim::read_file(path)?.system.model),
        _ => Err(IoError::UnknownFormat { path: path.to_path_buf(), expected: ".osim (OpenSim 4), .toml (Motus model), .urdf, or builtin:NAME" }),
    }
}
