//! What a tool run gives back: its result files with their paths and the lines it reports.

use anyhow::{bail, Result};
use motus_core::{Cancel, Progress};
use motus_io::results::{create_folder, ResultFile};
use motus_io::table::write_table;
use std::path::{Path, PathBuf};

/// A finished tool run.
#[derive(Debug, Clone)]
pub struct ToolOutcome {
    /// Each result file and where it goes.
    pub files: Vec<(PathBuf, ResultFile)>,
    /// What the run reports, one line each.
    pub lines: Vec<String>,
}

impl ToolOutcome {
    /// The table written to `path`, if any.
    pub fn table(&self, name: &str) -> Option<&motus_io::table::Table> {
        self.files.iter().find(|(p, _)| p.file_name().is_some_and(|n| n == name)).and_then(|(_, f)| match f {
            ResultFile::Table(t) => Some(t),
            ResultFile::Text(_) => None,
        })
    }

    /// Writes every file (atomically, creating folders), each on its own thread so that
    /// their flushes to disk overlap; returns the paths.
    pub fn write(&self) -> Result<Vec<PathBuf>> {
        for (path, _) in &self.files {
            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                create_folder(dir)?;
            }
        }
        let write = |(path, file): &(PathBuf, ResultFile)| match file {
            ResultFile::Table(t) => write_table(t, path),
            ResultFile::Text(s) => motus_io::atomic::write_atomic(path, s.as_bytes()),
        };
        std::thread::scope(|scope| {
            let writers: Vec<_> = self.files.iter().map(|file| scope.spawn(move || write(file))).collect();
            writers.into_iter().try_for_each(|w| w.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic)))
        })?;
        Ok(self.files.iter().map(|(p, _)| p.clone()).collect())
    }
}

/// Checks before any work that the folder of `path` can be made and written.
pub(crate) fn check_parent(path: &Path) -> Result<()> {
    Ok(motus_io::results::check_folder(folder_of(path))?)
}

/// [`check_parent`] for several files, each distinct folder checked once.
pub(crate) fn check_parents<'a>(paths: impl IntoIterator<Item = &'a Path>) -> Result<()> {
    let mut checked: Vec<&Path> = vec![];
    for folder in paths.into_iter().map(folder_of) {
        if !checked.contains(&folder) {
            motus_io::results::check_folder(folder)?;
            checked.push(folder);
        }
    }
    Ok(())
}

/// The folder a file is written in (`.` for a bare name).
fn folder_of(path: &Path) -> &Path {
    path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."))
}

/// Reports frame `done` of the current stage and stops if the caller cancelled (at frame
/// time `t`, s): a cancelled tool writes nothing.
pub(crate) fn tick(progress: &mut dyn Progress, cancel: &Cancel, done: u64, t: f64) -> Result<()> {
    progress.advance(done);
    if cancel.is_cancelled() {
        progress.finish();
        bail!("cancelled at t = {t} s; nothing was written");
    }
    Ok(())
}
