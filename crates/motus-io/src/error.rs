//! Errors of every reader and writer, each naming the file and, where known, the line and the
//! element.

use std::path::PathBuf;

/// A file could not be read, parsed, validated or written.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// The file could not be opened or read.
    #[error("{path}: cannot read: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The file could not be written.
    #[error("{path}: cannot write: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// Syntax or schema error, with position when the parser gives one.
    #[error("{path}{}: {message}", .line.map(|l| format!(":{l}")).unwrap_or_default())]
    Parse {
        /// The file.
        path: PathBuf,
        /// Line (1-based).
        line: Option<usize>,
        /// What was expected.
        message: String,
    },
    /// The description parsed but does not make a valid model.
    #[error("{path}{}: {source}", .line.map(|l| format!(":{l}")).unwrap_or_default())]
    Model {
        /// The file.
        path: PathBuf,
        /// Line (1-based) of the offending element, when found.
        line: Option<usize>,
        /// Cause.
        source: motus_core::ModelError,
    },
    /// An element the reader does not support.
    #[error("{path}: {element}: {message}")]
    Unsupported {
        /// The file.
        path: PathBuf,
        /// Element path.
        element: String,
        /// What is not supported.
        message: String,
    },
    /// The file extension is not a known model format.
    #[error("{path}: unknown model format; expected {expected}")]
    UnknownFormat {
        /// The file.
        path: PathBuf,
        /// Supported formats.
        expected: &'static str,
    },
    /// No built-in model has this name.
    #[error("no built-in model '{name}' (built-in models: {known})")]
    UnknownBuiltin {
        /// Requested name.
        name: String,
        /// Known names.
        known: String,
    },
}
