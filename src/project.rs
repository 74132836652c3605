//! A project folder: `nodes/`, `shaders/`, `graphs/`, `assets/`, and the registry built from it.

use crate::graph::{self, Graph, GraphFileError, GroupLibrary};
use crate::registry::Registry;
use std::path::{Path, PathBuf};

/// Why no project opens.
#[derive(Debug, thiserror::Error)]
pub enum ProjectError {
    #[error(
        "{} is not an Atelier project: it needs `nodes/` and `shaders/` folders",
        .root.display()
    )]
    NotAProject { root: PathBuf },
    #[error(
        "no Atelier project for {}: neither a folder above it nor the current folder {} holds `nodes/` and `shaders/` (the node kinds and their WGSL); copy them into the repository or name a checkout with --project DIR",
        .start.display(),
        .cwd.display()
    )]
    NotFound { start: PathBuf, cwd: PathBuf },
    /// The current folder, where the search ends, cannot be known.
    #[error("{source}")]
    CurrentDir { source: std::io::Error },
}

/// For front ends that still report errors as text.
impl From<ProjectError> for String {
    fn from(e: ProjectError) -> String {
        e.to_string()
    }
}

#[derive(Debug)]
pub struct Project {
    pub root: PathBuf,
    pub registry: Registry,
    /// The group library (`groups/`).
    pub groups: GroupLibrary,
}

/// A graph with the file it came from (its scene and images resolve against that folder).
#[derive(Debug, Clone)]
pub struct LoadedGraph {
    pub graph: Graph,
    pub path: PathBuf,
}

impl LoadedGraph {
    pub fn folder(&self) -> &Path {
        self.path.parent().unwrap_or(Path::new("."))
    }

    /// The graph's default scene, if it names one.
    pub fn scene_path(&self) -> Option<PathBuf> {
        if self.graph.scene.is_empty() {
            None
        } else {
            Some(self.folder().join(&self.graph.scene))
        }
    }
}

impl Project {
    /// Opens the project at `root` (the folder holding `nodes/` and `shaders/`).
    pub fn open(root: impl AsRef<Path>) -> Result<Project, ProjectError> {
        let root = root.as_ref();
        if !root.join("nodes").is_dir() || !root.join("shaders").is_dir() {
            return Err(ProjectError::NotAProject {
                root: root.to_path_buf(),
            });
        }
        Ok(Project {
            root: root.to_path_buf(),
            registry: Registry::load(root),
            groups: GroupLibrary::load(root),
        })
    }

    /// The project a file belongs to: the nearest folder above it with `nodes/` and
    /// `shaders/`, else the current directory.
    pub fn discover(start: &Path) -> Result<Project, ProjectError> {
        Project::open(Project::find_root(start)?)
    }

    /// The folder [`Project::discover`] would open, without loading its node kinds.
    pub fn find_root(start: &Path) -> Result<PathBuf, ProjectError> {
        let is_project = |d: &Path| d.join("nodes").is_dir() && d.join("shaders").is_dir();
        let abs = std::fs::canonicalize(start).unwrap_or_else(|_| start.to_path_buf());
        let mut dir = if abs.is_dir() {
            Some(abs.as_path())
        } else {
            abs.parent()
        };
        while let Some(d) = dir {
            if is_project(d) {
                return Ok(d.to_path_buf());
            }
            dir = d.parent();
        }
        let cwd = std::env::current_dir().map_err(|source| ProjectError::CurrentDir { source })?;
        if is_project(&cwd) {
            return Ok(cwd);
        }
        Err(ProjectError::NotFound {
            start: start.to_path_buf(),
            cwd,
        })
    }

    pub fn load_graph(&self, path: impl AsRef<Path>) -> Result<LoadedGraph, GraphFileError> {
        let path = path.as_ref();
        let path = if path.is_relative() && !path.exists() {
            self.root.join(path)
        } else {
            path.to_path_buf()
        };
        Ok(LoadedGraph {
            graph: graph::load(&path)?,
            path,
        })
    }
}
