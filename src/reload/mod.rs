//! Hot reload: file changes → exact invalidation of node kinds, graphs and assets, with the
//! last good version rendering until a new one parses, validates and composes (re_renderer's
//! policy). The editor and `atelier watch` both drive a [`LiveSession`].

mod watcher;

pub use watcher::{DEBOUNCE, Watcher, relevant};

use crate::project::{LoadedGraph, Project};
use crate::registry::RegistryError;
use crate::render::Renderer;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// What one batch of file changes did.
#[derive(Debug, Clone, Default)]
pub struct ReloadReport {
    /// The files that changed.
    pub files: Vec<PathBuf>,
    /// Kinds whose new version replaced the old one.
    pub kinds: Vec<String>,
    /// The graph file changed and its new version replaced the old one.
    pub graph: bool,
    /// The graph file changed while the session had unsaved edits: nothing was replaced; the
    /// front end asks whether to reload.
    pub graph_conflict: bool,
    /// Scenes, textures or images changed (they re-upload on the next render).
    pub assets: Vec<PathBuf>,
    /// Problems with the new versions; the last good versions keep rendering.
    pub errors: Vec<String>,
}

impl ReloadReport {
    /// Whether the next frame can differ from the last one.
    pub fn needs_render(&self) -> bool {
        !self.kinds.is_empty() || self.graph || !self.assets.is_empty()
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

/// A project, a graph and the watcher over their files.
pub struct LiveSession {
    pub project: Project,
    pub graph: LoadedGraph,
    /// Set by a front end while the graph has edits that are not saved.
    pub unsaved_edits: bool,
    /// Scene rendered instead of the graph's own (watched too).
    pub scene: Option<PathBuf>,
    watcher: Watcher,
    /// Files the front end writes itself (`atelier watch -o`): a change to them is its own
    /// output, not an edit, or every render would trigger the next.
    own_outputs: Vec<PathBuf>,
}

fn absolute(p: &Path) -> PathBuf {
    std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf())
}

impl LiveSession {
    /// Opens the project with its root made absolute (so watcher paths match registry paths)
    /// and starts watching `shaders/`, `nodes/`, the graph's folder and the scene's folder.
    pub fn open(
        project_root: &Path,
        graph: &Path,
        scene: Option<PathBuf>,
    ) -> Result<LiveSession, String> {
        let root = absolute(project_root);
        let project = Project::open(&root)?;
        let graph_path = absolute(graph);
        let graph = project.load_graph(&graph_path).map_err(|e| e.to_string())?;
        let scene = scene.map(|s| absolute(&s));
        let mut folders = vec![
            root.join("shaders"),
            root.join("nodes"),
            graph.folder().to_path_buf(),
        ];
        if let Some(s) = scene
            .clone()
            .or_else(|| graph.scene_path().map(|p| absolute(&p)))
            && let Some(parent) = s.parent()
        {
            folders.push(parent.to_path_buf());
        }
        let watcher = Watcher::new(&folders)?;
        Ok(LiveSession {
            project,
            graph,
            unsaved_edits: false,
            scene,
            watcher,
            own_outputs: Vec::new(),
        })
    }

    /// Marks `path` as written by the front end: its changes are never reported. The path
    /// need not exist yet; it is compared in the watcher's absolute form.
    pub fn ignore_own_output(&mut self, path: &Path) {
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

    /// Waits up to `timeout` for file changes (empty on timeout, and when only the front
    /// end's own outputs changed).
    pub fn wait(&self, timeout: Duration) -> Result<Vec<PathBuf>, String> {
        let mut changed = self.watcher.wait(timeout)?;
        changed.retain(|p| !self.own_outputs.contains(p));
        Ok(changed)
    }

    /// Applies changed files: kinds through the registry's exact invalidation, the graph
    /// (unless it has unsaved edits), assets by dropping the renderer's uploads.
    pub fn apply(&mut self, changed: &[PathBuf], renderer: &mut Renderer) -> ReloadReport {
        let root = self.project.root.clone();
        let mut report = ReloadReport {
            files: changed.to_vec(),
            ..Default::default()
        };
        let (kind_files, other): (Vec<PathBuf>, Vec<PathBuf>) =
            changed.iter().cloned().partition(|p| {
                p.starts_with(root.join("shaders")) || p.starts_with(root.join("nodes"))
            });
        if !kind_files.is_empty() {
            let r = self.project.registry.reload(&kind_files);
            for kind in &r.reloaded {
                renderer.executor.pipelines.forget_kind(kind);
                if kind == "scene" {
                    renderer.invalidate_assets();
                }
            }
            report.kinds = r.reloaded;
            report
                .errors
                .extend(r.errors.iter().map(RegistryError::to_string));
            // A kind that changed its sockets or parameters may no longer fit the graph.
            let used = report
                .kinds
                .iter()
                .any(|k| self.graph.graph.nodes.values().any(|n| &n.kind == k));
            if used {
                let check = crate::compile::compile(
                    &self.graph.graph,
                    &self.project.registry,
                    &Default::default(),
                );
                if let Err(errors) = check
                    && !matches!(
                        errors.0.as_slice(),
                        [crate::compile::CompileError::NoOutput]
                    )
                {
                    report.errors.push(format!(
                        "{}: no longer compiles with the reloaded kind(s): {errors}",
                        self.graph.path.display()
                    ));
                }
            }
        }
        for path in other {
            if path == self.graph.path {
                if self.unsaved_edits {
                    report.graph_conflict = true;
                    continue;
                }
                match crate::graph::load(&path) {
                    Ok(g) => {
                        // A graph that loads but does not compile (a cycle, a wrong link) is
                        // not good either.
                        let check = crate::compile::compile(
                            &g,
                            &self.project.registry,
                            &Default::default(),
                        );
                        match check {
                            Err(errors)
                                if !matches!(
                                    errors.0.as_slice(),
                                    [crate::compile::CompileError::NoOutput]
                                ) =>
                            {
                                report.errors.push(format!("{}: {errors}", path.display()));
                            }
                            _ => {
                                self.graph.graph = g;
                                report.graph = true;
                            }
                        }
                    }
                    Err(e) => report.errors.push(e.to_string()),
                }
            } else if path.extension().is_some_and(|e| e != "ron") {
                report.assets.push(path);
            }
        }
        if !report.assets.is_empty() {
            renderer.invalidate_assets();
        }
        report
    }
}
