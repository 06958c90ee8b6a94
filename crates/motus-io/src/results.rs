//! A results folder: named files (tables or text) written atomically into one folder, which
//! is created first; every path written is returned, so that callers can name them.

use crate::atomic::write_atomic;
use crate::table::{write_table, Table};
use crate::IoError;
use std::path::{Path, PathBuf};

/// One result file's content.
#[derive(Debug, Clone, PartialEq)]
pub enum ResultFile {
    /// A table, written as `.sto`/`.mot`, `.trc` or CSV by the file name's extension.
    Table(Table),
    /// Text (CSV, SVG, a summary).
    Text(String),
}

/// Creates `dir` (and its parents) if needed, with an error naming it.
pub fn create_folder(dir: &Path) -> Result<(), IoError> {
    std::fs::create_dir_all(dir).map_err(|source| IoError::Write { path: dir.to_path_buf(), source })
}

/// Checks, before any work, that `dir` can be created and written: it is a folder or can
/// become one, and its nearest existing ancestor accepts new entries. Nothing is left behind.
pub fn check_folder(dir: &Path) -> Result<(), IoError> {
    let refuse = |path: &Path, why: &str| IoError::Write { path: path.to_path_buf(), source: std::io::Error::other(why.to_string()) };
    let mut probe = dir;
    loop {
        if probe.as_os_str().is_empty() {
            probe = Path::new(".");
        }
        if probe.exists() {
            if !probe.is_dir() {
                return Err(refuse(probe, "exists and is not a folder, so the results folder cannot be made"));
            }
            return tempfile::tempdir_in(probe).map(drop).map_err(|source| IoError::Write { path: dir.to_path_buf(), source });
        }
        match probe.parent() {
            Some(parent) => probe = parent,
            None => return Err(refuse(dir, "no existing folder above it")),
        }
    }
}

/// Writes `files` (name, content) into `dir`, creating it; returns the paths in order.
pub fn write_results(dir: &Path, files: &[(String, ResultFile)]) -> Result<Vec<PathBuf>, IoError> {
    create_folder(dir)?;
    let mut written = Vec::with_capacity(files.len());
    for (name, content) in files {
        let path = dir.join(name);
        match content {
            ResultFile::Table(t) => write_table(t, &path)?,
            ResultFile::Text(s) => write_atomic(&path, s.as_bytes())?,
        }
        written.push(path);
    }
    Ok(written)
}
