//! Every case of a manifest checked against the files it names and the graph it renders,
//! before the GPU opens: what is wrong here is bad input (`atelier ci` exits 2).

use super::RunOptions;
use super::manifest::{Case, load_manifest};
use crate::compile::CompileError;
use crate::graph::{ParamValue, SocketRef};
use crate::project::{LoadedGraph, Project};
use crate::render::RenderRequest;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A case checked against the files it names, ready to render.
pub(super) struct PreparedCase {
    pub(super) case: Case,
    /// Index into [`Prepared::projects`].
    pub(super) project: usize,
    /// The graph, or why it does not load (a failure of the case, not of the manifest).
    pub(super) graph: Result<LoadedGraph, String>,
    pub(super) request: RenderRequest,
}

/// A manifest whose cases all name files that exist and requests that fit their graphs.
pub struct Prepared {
    pub(super) manifest_path: PathBuf,
    pub(super) folder: PathBuf,
    pub(super) projects: Vec<Project>,
    pub(super) cases: Vec<PreparedCase>,
}

impl Prepared {
    pub fn len(&self) -> usize {
        self.cases.len()
    }

    pub fn is_empty(&self) -> bool {
        self.cases.is_empty()
    }
}

/// Reads the manifest and checks every case before anything renders: the files it names
/// exist, its target parses and names a socket of the graph, its exposed values fit the graph,
/// and a project holds the node kinds. Every problem is listed (bad input: `atelier ci` exits
/// 2). A graph that exists but does not load is the case's failure, reported when it runs.
pub fn prepare(manifest_path: &Path, options: &RunOptions) -> Result<Prepared, String> {
    let manifest = load_manifest(manifest_path)?;
    let folder = manifest_path
        .parent()
        .unwrap_or(Path::new("."))
        .to_path_buf();
    let mut projects = Vec::new();
    let mut problems = Vec::new();
    let mut cases = Vec::new();
    for case in &manifest.cases {
        match prepare_case(case, &folder, options, &mut projects) {
            Ok(prepared) => cases.push(prepared),
            Err(whys) => problems.extend(
                whys.into_iter()
                    .map(|why| format!("case `{}`: {why}", case.name)),
            ),
        }
    }
    if !problems.is_empty() {
        return Err(format!(
            "{}: {} problem(s) in the manifest; nothing was rendered:\n{}",
            manifest_path.display(),
            problems.len(),
            problems.join("\n")
        ));
    }
    Ok(Prepared {
        manifest_path: manifest_path.to_path_buf(),
        folder,
        projects,
        cases,
    })
}

/// What a case names, each checked on its own: the files exist, the preset reads, the target
/// parses.
struct CaseInputs {
    graph: PathBuf,
    scene: Option<PathBuf>,
    /// The preset's values, then the case's own.
    exposed: BTreeMap<String, ParamValue>,
    target: Option<SocketRef>,
}

/// One case: its inputs, its project (opened once for all the cases it holds) and, when its
/// graph loads, the errors its own target and exposed values cause there; or every problem
/// found.
fn prepare_case(
    case: &Case,
    folder: &Path,
    options: &RunOptions,
    projects: &mut Vec<Project>,
) -> Result<PreparedCase, Vec<String>> {
    let inputs = case_inputs(case, folder)?;
    let root = match &options.project {
        Some(p) => p.clone(),
        None => Project::find_root(&inputs.graph).map_err(|e| vec![e.to_string()])?,
    };
    let project = match projects.iter().position(|p| p.root == root) {
        Some(i) => i,
        None => {
            projects.push(Project::open(&root).map_err(|e| vec![e.to_string()])?);
            projects.len() - 1
        }
    };
    let request = RenderRequest {
        width: case.size.0,
        height: case.size.1,
        tier: case.quality,
        target: inputs.target,
        scene: inputs.scene,
        exposed: inputs.exposed,
        ..Default::default()
    };
    let graph = projects[project]
        .load_graph(&inputs.graph)
        .map_err(|e| e.to_string());
    if let Ok(g) = &graph {
        let errors = request_errors(&projects[project], g, &request);
        if !errors.is_empty() {
            return Err(errors);
        }
    }
    Ok(PreparedCase {
        case: case.clone(),
        project,
        graph,
        request,
    })
}

fn case_inputs(case: &Case, folder: &Path) -> Result<CaseInputs, Vec<String>> {
    let mut problems = Vec::new();
    let graph = folder.join(&case.graph);
    // A folder or FIFO is named as what it is, not as missing.
    if let Some(why) = crate::files::not_a_regular_file(&graph) {
        problems.push(format!("graph {} {why}", graph.display()));
    }
    let scene = case.scene.as_ref().map(|s| folder.join(s));
    if let Some(s) = &scene
        && let Some(why) = crate::files::not_a_regular_file(s)
    {
        problems.push(format!("scene {} {why}", s.display()));
    }
    let mut exposed = BTreeMap::new();
    if let Some(p) = &case.preset {
        match crate::preset::load(&folder.join(p)) {
            Ok(preset) => exposed.extend(preset.values),
            Err(e) => problems.push(format!("preset: {e}")),
        }
    }
    exposed.extend(case.exposed.clone());
    let target = match case.target.as_deref().map(SocketRef::parse) {
        Some(Ok(t)) => Some(t),
        Some(Err(e)) => {
            problems.push(format!("target: {e}"));
            None
        }
        None => None,
    };
    if !problems.is_empty() {
        return Err(problems);
    }
    Ok(CaseInputs {
        graph,
        scene,
        exposed,
        target,
    })
}

/// Errors a case's own `target` and `exposed` values cause in its graph (found by compiling on
/// the CPU with and without them), as opposed to problems of the graph itself.
fn request_errors(project: &Project, graph: &LoadedGraph, request: &RenderRequest) -> Vec<String> {
    let bare = crate::compile::Request {
        tier: request.tier,
        width: request.width,
        height: request.height,
        ..Default::default()
    };
    let with_case = crate::compile::Request {
        outputs: request.target.iter().cloned().collect(),
        exposed: request.exposed.clone(),
        ..bare.clone()
    };
    let errors_of = |r: &crate::compile::Request| {
        crate::compile::compile_with(&graph.graph, &project.registry, &project.groups, r)
            .err()
            .map(|e| e.0)
            .unwrap_or_default()
    };
    let own = errors_of(&bare);
    errors_of(&with_case)
        .into_iter()
        .filter(|e| {
            matches!(
                e,
                CompileError::Exposed { .. } | CompileError::UnknownTarget { .. }
            ) && !own.contains(e)
        })
        .map(|e| e.to_string())
        .collect()
}
