//! # motus-io
//!
//! File formats for Motus. A format module reads a file into plain structs with precise errors
//! (file, line, element), then builds a [`motus_core::Model`] through
//! [`motus_core::ModelBuilder`]; dynamics code never sees a file.
//!
//! - [`model_toml`]: the Motus model format (read and written losslessly),
//! - [`urdf`]: URDF import,
//! - [`atomic`]: writes that never leave a partial file behind.
//!
//! [`load_model`] picks the reader from the file extension, or a built-in model for
//! `builtin:NAME`.

#![warn(clippy::unwrap_used)]

pub mod atomic;
pub mod error;
pub mod model_toml;
pub mod osim;
pub mod urdf;

pub use error::IoError;

use motus_core::Model;
use std::path::Path;

/// Loads a model from a `.toml` or `.urdf` file, or a built-in model named `builtin:NAME`.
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
        _ => Err(IoError::UnknownFormat { path: path.to_path_buf(), expected: ".toml (Motus model), .urdf, or builtin:NAME" }),
    }
}
