//! One batch of file changes applied to a project: kind files through the registry, the graph
//! file checked by compiling it, everything else as assets.

use super::{ReloadError, ReloadReport};
use crate::compile::{CompileError, CompileErrors};
use crate::graph::Graph;
use crate::project::{LoadedGraph, Project};
use crate::render::Renderer;
use std::path::{Path, PathBuf};

/// Applies `changed` to `project` for `graph` (the front end's current version); returns what
/// happened and the graph file's new version when it is good and may replace `graph`.
pub(super) fn apply(
    project: &mut Project,
    graph: &LoadedGraph,
    unsaved_edits: bool,
    changed: &[PathBuf],
    renderer: &mut Renderer,
) -> (ReloadReport, Option<Graph>) {
    let root = project.root.clone();
    let mut report = ReloadReport {
        files: changed.to_vec(),
        ..Default::default()
    };
    let (kind_files, other): (Vec<PathBuf>, Vec<PathBuf>) = changed
        .iter()
        .cloned()
        .partition(|p| p.starts_with(root.join("shaders")) || p.starts_with(root.join("nodes")));
    if !kind_files.is_empty() {
        reload_kinds(project, graph, &kind_files, renderer, &mut report);
    }
    let (group_files, other): (Vec<PathBuf>, Vec<PathBuf>) =
        other.into_iter().partition(|p| project.groups.watches(p));
    if !group_files.is_empty() {
        reload_groups(project, graph, &group_files, &mut report);
    }
    let mut new_graph = None;
    for path in other {
        if path == graph.path {
            if unsaved_edits {
                report.graph_conflict = true;
                continue;
            }
            match reload_graph(project, &path) {
                Ok(g) => {
                    new_graph = Some(g);
                    report.graph = true;
                }
                Err(e) => report.errors.push(e),
            }
        } else if path.extension().is_some_and(|e| e != "ron") {
            report.assets.push(path);
        }
    }
    if !report.assets.is_empty() {
        renderer.invalidate_assets();
    }
    (report, new_graph)
}

/// Reloads changed kind files; each failure names the kinds it concerns, and a graph that
/// uses a reloaded kind is checked against its new version.
fn reload_kinds(
    project: &mut Project,
    graph: &LoadedGraph,
    kind_files: &[PathBuf],
    renderer: &mut Renderer,
    report: &mut ReloadReport,
) {
    let r = project.registry.reload(kind_files);
    for kind in &r.reloaded {
        renderer.executor.forget_kind(kind);
        if kind == "scene" {
            renderer.invalidate_assets();
        }
    }
    report.kinds = r.reloaded;
    let registry = &project.registry;
    report
        .errors
        .extend(r.errors.into_iter().map(|error| ReloadError::Kind {
            kinds: registry.kinds_of_file(&project.root.join(error.file())),
            error: Box::new(error),
        }));
    // A kind that changed its sockets or parameters may no longer fit the graph.
    let used = report
        .kinds
        .iter()
        .any(|k| graph.graph.nodes.values().any(|n| &n.kind == k));
    if used && let Err(errors) = check(&graph.graph, project) {
        report.errors.push(ReloadError::GraphNoLongerCompiles {
            graph: graph.path.clone(),
            errors,
        });
    }
}

/// Reloads changed group files (a file in error keeps its group's last good version); a graph
/// that uses a reloaded group is checked against its new version.
fn reload_groups(
    project: &mut Project,
    graph: &LoadedGraph,
    files: &[PathBuf],
    report: &mut ReloadReport,
) {
    let r = project.groups.reload(files);
    report
        .errors
        .extend(r.errors.into_iter().map(|(group, why)| ReloadError::Group {
            why,
            kinds: vec![crate::graph::group::group_kind(&group)],
        }));
    report.groups = r.reloaded;
    let used = report.groups.iter().any(|g| {
        let kind = crate::graph::group::group_kind(g);
        graph.graph.nodes.values().any(|n| n.kind == kind)
            || graph
                .graph
                .groups
                .values()
                .any(|inline| inline.nodes.values().any(|n| n.kind == kind))
    });
    if used && let Err(errors) = check(&graph.graph, project) {
        report.errors.push(ReloadError::GraphNoLongerCompiles {
            graph: graph.path.clone(),
            errors,
        });
    }
}

/// The graph file's new version, if it loads and compiles.
fn reload_graph(project: &Project, path: &Path) -> Result<Graph, ReloadError> {
    let g = crate::graph::load(path)?;
    // A graph that loads but does not compile (a cycle, a wrong link) is not good either.
    check(&g, project).map_err(|errors| ReloadError::GraphDoesNotCompile {
        graph: path.to_path_buf(),
        errors,
    })?;
    Ok(g)
}

/// Compiles `graph` to see that it fits the registry; a graph with no output yet is fine.
fn check(graph: &Graph, project: &Project) -> Result<(), CompileErrors> {
    match crate::compile::compile_with(
        graph,
        &project.registry,
        &project.groups,
        &Default::default(),
    ) {
        Err(errors) if !matches!(errors.0.as_slice(), [CompileError::NoOutput]) => Err(errors),
        _ => Ok(()),
    }
}
