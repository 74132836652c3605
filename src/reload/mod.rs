//! Hot reload: file changes → exact invalidation of node kinds, graphs and assets, with the
//! last good version rendering until a new one parses, validates and composes (re_renderer's
//! policy). `atelier watch` drives a [`LiveSession`] (the project, the graph and the watcher);
//! the editor drives a [`LiveProject`] (the same without the graph, which its document owns).

mod apply;
mod watcher;

use watcher::Watcher;
pub use watcher::{DEBOUNCE, WatchError};

use crate::compile::CompileErrors;
use crate::graph::{Graph, GraphFileError};
use crate::project::{LoadedGraph, Project};
use crate::registry::RegistryError;
use crate::render::Renderer;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// A new version that was not taken; the last good version keeps rendering.
#[derive(Debug, thiserror::Error)]
pub enum ReloadError {
    /// A kind's descriptor or WGSL, or a `shaders/lib` module, failed to load.
    #[error("{error}")]
    Kind {
        /// Boxed: a registry error is large, and reload errors travel in `Result`s.
        error: Box<RegistryError>,
        /// The loaded kinds the failing file belongs to (its descriptor, its shader, or a
        /// module their shader imports): they keep their last good version.
        kinds: Vec<String>,
    },
    /// Kinds reloaded with sockets or parameters the graph no longer fits.
    #[error(
        "{}: no longer compiles with the reloaded kind(s): {errors}",
        .graph.display()
    )]
    GraphNoLongerCompiles {
        graph: PathBuf,
        errors: CompileErrors,
    },
    /// The graph file changed into a graph that does not compile (a cycle, a wrong link).
    #[error("{}: {errors}", .graph.display())]
    GraphDoesNotCompile {
        graph: PathBuf,
        errors: CompileErrors,
    },
    /// A group file of the library failed to load; its group keeps its last good version.
    #[error("{why}")]
    Group {
        why: String,
        /// The kind (`group:NAME`) of the nodes using the group, which keep its last good
        /// version.
        kinds: Vec<String>,
    },
    /// The graph file changed into one that does not load.
    #[error(transparent)]
    GraphFile(#[from] GraphFileError),
}

/// Why a live project or session could not open.
#[derive(Debug, thiserror::Error)]
pub enum OpenError {
    #[error(transparent)]
    Project(#[from] crate::project::ProjectError),
    #[error(transparent)]
    Graph(#[from] GraphFileError),
    #[error(transparent)]
    Watch(#[from] WatchError),
}

impl ReloadError {
    /// The node kinds the error is about (none: it is about the graph).
    pub fn kinds(&self) -> &[String] {
        match self {
            ReloadError::Kind { kinds, .. } | ReloadError::Group { kinds, .. } => kinds,
            _ => &[],
        }
    }
}

/// What one batch of file changes did.
#[derive(Debug, Default)]
pub struct ReloadReport {
    /// The files that changed.
    pub files: Vec<PathBuf>,
    /// Kinds whose new version replaced the old one.
    pub kinds: Vec<String>,
    /// Library groups whose new version replaced the old one.
    pub groups: Vec<String>,
    /// The graph file changed and its new version replaced the old one.
    pub graph: bool,
    /// The graph file changed while the session had unsaved edits: nothing was replaced; the
    /// front end asks whether to reload.
    pub graph_conflict: bool,
    /// Scenes, textures or images changed (they re-upload on the next render).
    pub assets: Vec<PathBuf>,
    /// Problems with the new versions; the last good versions keep rendering.
    pub errors: Vec<ReloadError>,
}

impl ReloadReport {
    /// Whether the next frame can differ from the last one.
    pub fn needs_render(&self) -> bool {
        !self.kinds.is_empty() || !self.groups.is_empty() || self.graph || !self.assets.is_empty()
    }

    /// One line: `shaders/util/blend.wgsl: kinds [blend]`.
    pub fn summary(&self, root: &Path) -> String {
        let files: Vec<String> = self
            .files
            .iter()
            .map(|f| f.strip_prefix(root).unwrap_or(f).display().to_string())
            .collect();
        let mut parts = Vec::new();
        if !self.kinds.is_empty() {
            parts.push(format!("kinds [{}]", self.kinds.join(", ")));
        }
        if !self.groups.is_empty() {
            parts.push(format!("groups [{}]", self.groups.join(", ")));
        }
        if self.graph {
            parts.push("graph".to_string());
        }
        if self.graph_conflict {
            parts.push(
                "graph changed on disk while it has unsaved edits (not reloaded)".to_string(),
            );
        }
        if !self.assets.is_empty() {
            parts.push(format!("{} asset(s)", self.assets.len()));
        }
        if parts.is_empty() {
            parts.push(if self.errors.is_empty() {
                "nothing to reload".to_string()
            } else {
                "nothing reloaded; the last good versions keep rendering".to_string()
            });
        }
        format!("{}: {}", files.join(", "), parts.join(", "))
    }
}

/// A project and the watcher over its files, without a graph of its own: the front end keeps
/// the graph (the editor, in its document with its undo history) and hands it to
/// [`LiveProject::apply`].
pub struct LiveProject {
    pub project: Project,
    /// Scene rendered instead of the graph's own (watched too).
    pub scene: Option<PathBuf>,
    watch: Watch,
}

/// A project, a graph and the watcher over their files (`atelier watch`).
pub struct LiveSession {
    pub project: Project,
    pub graph: LoadedGraph,
    /// Set by a front end while the graph has edits that are not saved.
    pub unsaved_edits: bool,
    /// Scene rendered instead of the graph's own (watched too).
    pub scene: Option<PathBuf>,
    watch: Watch,
}

/// The watcher, and the files it does not report.
struct Watch {
    watcher: Watcher,
    /// Files the front end writes itself (`atelier watch -o`): a change to them is its own
    /// output, not an edit, or every render would trigger the next.
    own_outputs: Vec<PathBuf>,
}

fn absolute(p: &Path) -> PathBuf {
    std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf())
}

impl Watch {
    /// Opens the project with its root made absolute (so watcher paths match registry paths)
    /// and starts watching `shaders/`, `nodes/`, the graph's folder and the scene's folder.
    fn open(
        project_root: &Path,
        graph: &Path,
        scene: Option<PathBuf>,
    ) -> Result<(Project, LoadedGraph, Option<PathBuf>, Watch), OpenError> {
        let root = absolute(project_root);
        let project = Project::open(&root)?;
        let graph_path = absolute(graph);
        let graph = project.load_graph(&graph_path)?;
        let scene = scene.map(|s| absolute(&s));
        let mut folders = vec![
            root.join("shaders"),
            root.join("nodes"),
            crate::graph::GroupLibrary::folder(&root),
            graph.folder().to_path_buf(),
        ];
        if let Some(s) = scene
            .clone()
            .or_else(|| graph.scene_path().map(|p| absolute(&p)))
            && let Some(parent) = s.parent()
        {
            folders.push(parent.to_path_buf());
        }
        let watch = Watch {
            watcher: Watcher::new(&folders)?,
            own_outputs: Vec::new(),
        };
        Ok((project, graph, scene, watch))
    }

    fn ignore(&mut self, path: &Path) {
        let absolute_path = match (path.parent(), path.file_name()) {
            (Some(parent), Some(name)) => {
                let parent = if parent.as_os_str().is_empty() {
                    Path::new(".")
                } else {
                    parent
                };
                absolute(parent).join(name)
            }
            _ => absolute(path),
        };
        self.own_outputs.push(absolute_path);
    }

    fn wait(&self, timeout: Duration) -> Result<Vec<PathBuf>, WatchError> {
        let mut changed = self.watcher.wait(timeout)?;
        changed.retain(|p| !self.own_outputs.contains(p));
        Ok(changed)
    }
}

impl LiveProject {
    /// Opens the project (its root made absolute, so watcher paths match registry paths) and
    /// the graph, and starts watching `shaders/`, `nodes/`, the graph's folder and the scene's
    /// folder. The graph is returned for the front end to keep.
    pub fn open(
        project_root: &Path,
        graph: &Path,
        scene: Option<PathBuf>,
    ) -> Result<(LiveProject, LoadedGraph), OpenError> {
        let (project, graph, scene, watch) = Watch::open(project_root, graph, scene)?;
        let live = LiveProject {
            project,
            scene,
            watch,
        };
        Ok((live, graph))
    }

    /// Marks `path` as written by the front end: its changes are never reported. The path
    /// need not exist yet; it is compared in the watcher's absolute form.
    pub fn ignore_own_output(&mut self, path: &Path) {
        self.watch.ignore(path);
    }

    /// Waits up to `timeout` for file changes (empty on timeout, and when only the front
    /// end's own outputs changed).
    pub fn wait(&self, timeout: Duration) -> Result<Vec<PathBuf>, WatchError> {
        self.watch.wait(timeout)
    }

    /// Applies changed files to the project, given the front end's `graph`: kinds through
    /// the registry's exact invalidation, assets by dropping the renderer's uploads. When the
    /// graph's file changed into a good graph (and `unsaved_edits` is false) its new version
    /// comes back for the front end to take.
    pub fn apply(
        &mut self,
        changed: &[PathBuf],
        graph: &LoadedGraph,
        unsaved_edits: bool,
        renderer: &mut Renderer,
    ) -> (ReloadReport, Option<Graph>) {
        apply::apply(&mut self.project, graph, unsaved_edits, changed, renderer)
    }
}

impl LiveSession {
    /// Opens the project with its root made absolute (so watcher paths match registry paths)
    /// and starts watching `shaders/`, `nodes/`, the graph's folder and the scene's folder.
    pub fn open(
        project_root: &Path,
        graph: &Path,
        scene: Option<PathBuf>,
    ) -> Result<LiveSession, OpenError> {
        let (project, graph, scene, watch) = Watch::open(project_root, graph, scene)?;
        Ok(LiveSession {
            project,
            graph,
            unsaved_edits: false,
            scene,
            watch,
        })
    }

    /// Marks `path` as written by the front end: its changes are never reported. The path
    /// need not exist yet; it is compared in the watcher's absolute form.
    pub fn ignore_own_output(&mut self, path: &Path) {
        self.watch.ignore(path);
    }

    /// Waits up to `timeout` for file changes (empty on timeout, and when only the front
    /// end's own outputs changed).
    pub fn wait(&self, timeout: Duration) -> Result<Vec<PathBuf>, WatchError> {
        self.watch.wait(timeout)
    }

    /// Applies changed files: kinds through the registry's exact invalidation, the graph
    /// (unless it has unsaved edits), assets by dropping the renderer's uploads.
    pub fn apply(&mut self, changed: &[PathBuf], renderer: &mut Renderer) -> ReloadReport {
        let (report, graph) = apply::apply(
            &mut self.project,
            &self.graph,
            self.unsaved_edits,
            changed,
            renderer,
        );
        if let Some(g) = graph {
            self.graph.graph = g;
        }
        report
    }
}
