//! The workspace folder the studio may read: paths given by the page are resolved inside it
//! or refused (`..`, absolute paths, symlinks that lead out), and its model, experiment and
//! result files are listed.

use anyhow::{bail, Result};
use serde::Serialize;
use std::path::{Component, Path, PathBuf};

/// The folder the studio serves files from.
#[derive(Debug, Clone)]
pub struct Workspace {
    root: PathBuf,
    geometry: Vec<PathBuf>,
}

/// A file of the workspace, by kind.
#[derive(Debug, Clone, Serialize, PartialEq, Eq, PartialOrd, Ord)]
pub struct Entry {
    /// What it is: `model`, `experiment`, `pipeline`, `motion` (`.sto`/`.mot`), `markers`
    /// (`.trc`) or `report`.
    pub kind: &'static str,
    /// Path relative to the workspace, with `/` separators.
    pub path: String,
}

/// Most files listed, and deepest folder visited.
const MAX_ENTRIES: usize = 5000;
const MAX_DEPTH: usize = 8;

impl Workspace {
    /// The workspace at `root` (which must exist).
    pub fn new(root: &Path) -> Result<Self> {
        let root = root.canonicalize().map_err(|e| anyhow::anyhow!("{}: {e}", root.display()))?;
        if !root.is_dir() {
            bail!("{}: not a folder", root.display());
        }
        Ok(Self { root, geometry: vec![] })
    }

    /// Also looks for model display geometry (`.vtp` meshes) in `folders`.
    pub fn with_geometry(mut self, folders: Vec<PathBuf>) -> Self {
        self.geometry = folders;
        self
    }

    /// Where the meshes of the model file `model` are looked for: its folder's `Geometry`,
    /// its folder, the workspace's `Geometry`, then the folders given.
    pub fn geometry_folders(&self, model: &Path) -> Vec<PathBuf> {
        let dir = model.parent().unwrap_or(Path::new(".")).to_path_buf();
        let mut out = vec![dir.join("Geometry"), dir, self.root.join("Geometry")];
        out.extend(self.geometry.iter().cloned());
        out
    }

    /// The workspace folder.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The file `relative` names inside the workspace, or why not: absolute paths, `..`,
    /// and paths whose real location (symlinks followed) is outside are refused.
    pub fn resolve(&self, relative: &str) -> Result<PathBuf> {
        let p = Path::new(relative);
        if relative.is_empty() || p.is_absolute() || p.components().any(|c| !matches!(c, Component::Normal(_) | Component::CurDir)) {
            bail!("'{relative}': only paths inside the workspace are served");
        }
        let full = self.root.join(p);
        let real = full.canonicalize().map_err(|_| anyhow::anyhow!("'{relative}': no such file in the workspace"))?;
        if !real.starts_with(&self.root) {
            bail!("'{relative}': only paths inside the workspace are served");
        }
        Ok(real)
    }

    /// Model, experiment, pipeline, motion and report files, sorted.
    pub fn list(&self) -> Vec<Entry> {
        let mut out = vec![];
        let mut stack = vec![(self.root.clone(), 0usize)];
        while let Some((dir, depth)) = stack.pop() {
            let Ok(read) = std::fs::read_dir(&dir) else { continue };
            for e in read.flatten() {
                let path = e.path();
                let Ok(kind) = e.file_type() else { continue };
                let name = e.file_name().to_string_lossy().into_owned();
                if name.starts_with('.') || name == "target" || name == "node_modules" {
                    continue;
                }
                if kind.is_dir() && depth < MAX_DEPTH {
                    stack.push((path, depth + 1));
                } else if kind.is_file() {
                    let Ok(rel) = path.strip_prefix(&self.root) else { continue };
                    let rel = rel.to_string_lossy().replace('\\', "/");
                    let ext = path.extension().and_then(|x| x.to_str()).unwrap_or("").to_ascii_lowercase();
                    let kind = match ext.as_str() {
                        "osim" | "urdf" => "model",
                        "toml" if rel.contains("experiments/") => "experiment",
                        "toml" if rel.contains("pipelines/") => "pipeline",
                        "toml" if rel.contains("models/") => "model",
                        "sto" | "mot" => "motion",
                        "trc" => "markers",
                        "html" if name == "report.html" => "report",
                        _ => continue,
                    };
                    out.push(Entry { kind, path: rel });
                    if out.len() >= MAX_ENTRIES {
                        out.sort();
                        return out;
                    }
                }
            }
        }
        out.sort();
        out
    }
}
