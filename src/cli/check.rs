//! `atelier check`: load, type-check and compile graphs and validate every node kind and
//! shader of their projects, without a GPU.

use super::{FrameArgs, load, open_project};
use crate::compile::{self, Plan};
use crate::project::{LoadedGraph, Project};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `atelier check`.
#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    #[arg(required = true)]
    graphs: Vec<PathBuf>,
    /// Print the pass list, culled nodes and memory figures.
    #[arg(long)]
    plan: bool,
    /// Print the plan of each graph as one JSON object per line.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    frame: FrameArgs,
}

pub(super) fn run(project: Option<&Path>, args: &CheckArgs) -> anyhow::Result<ExitCode> {
    let mut failures = Vec::new();
    let mut kinds = KindProblems::default();
    let mut projects = Projects::default();
    let mut graphs_ok = 0usize;
    for path in &args.graphs {
        let project = match projects.of(project, path) {
            Ok(p) => p,
            Err(e) => {
                failures.push(e);
                continue;
            }
        };
        kinds.note(project);
        match check_graph(args, project, path) {
            Ok(()) => graphs_ok += 1,
            Err(e) => failures.push(e),
        }
    }
    if failures.is_empty() && kinds.problems.is_empty() && kinds.group_problems.is_empty() {
        return Ok(ExitCode::SUCCESS);
    }
    let summary = kinds.summary(graphs_ok, args.graphs.len());
    failures.extend(kinds.problems);
    failures.extend(kinds.group_problems);
    failures.push(summary);
    Err(anyhow::Error::msg(failures.join("\n")))
}

/// The projects opened so far, each once: loading a project's kinds validates every shader,
/// and opening it again for each graph argument made 1000 graphs take a minute.
#[derive(Default)]
struct Projects {
    opened: Vec<Project>,
}

impl Projects {
    /// The project `--project` names, else the one found above `graph`.
    fn of(&mut self, explicit: Option<&Path>, graph: &Path) -> Result<&Project, String> {
        let root = match explicit {
            Some(p) => p.to_path_buf(),
            None => Project::find_root(graph).map_err(|e| e.to_string())?,
        };
        let at = match self.opened.iter().position(|p| p.root == root) {
            Some(i) => i,
            None => {
                self.opened.push(open_project(Some(&root), graph)?);
                self.opened.len() - 1
            }
        };
        Ok(&self.opened[at])
    }
}

/// Loads, compiles and prints one graph; a scene its passes draw must load too, since
/// `render` would fail on it.
fn check_graph(args: &CheckArgs, project: &Project, path: &Path) -> Result<(), String> {
    let loaded = load(project, path)?;
    let request = compile::Request {
        tier: args.frame.quality,
        width: args.frame.size.0,
        height: args.frame.size.1,
        ..Default::default()
    };
    let mut plan =
        compile::compile_with(&loaded.graph, &project.registry, &project.groups, &request)
            .map_err(|errors| format!("{}: {errors}", path.display()))?;
    // Distances that follow the scene, as the graph's own camera sees it.
    crate::render::resolve_scene_on_cpu(&loaded, None, 0.0, &mut plan);
    let variant = scene_variant(&loaded, &plan);
    // The plan is printed either way (`--plan` shows `scene variant: unknown (why)`); a
    // scene that cannot be read then fails the check, on stderr.
    let shown = variant
        .as_ref()
        .map(|v| v.clone().unwrap_or_else(|e| format!("unknown ({e})")));
    print_plan(args, path, shown.as_deref(), &plan).map_err(|e| e.to_string())?;
    match variant {
        Some(Err(e)) => Err(format!("{}: {e}", path.display())),
        _ => Ok(()),
    }
}

/// Problems of the projects' node kinds, reported after the graphs' own. Every shader of a
/// project is validated once, whether a graph uses it or not.
#[derive(Default)]
struct KindProblems {
    checked_projects: Vec<PathBuf>,
    problems: Vec<String>,
    /// The kinds that failed to load, quoted.
    failed_kinds: Vec<String>,
    /// Problems of the projects' group library files.
    group_problems: Vec<String>,
}

impl KindProblems {
    /// Takes the node kind problems of a project not seen before.
    fn note(&mut self, project: &Project) {
        if self.checked_projects.contains(&project.root) {
            return;
        }
        self.checked_projects.push(project.root.clone());
        for e in &project.registry.errors {
            self.problems.push(e.to_string());
        }
        self.failed_kinds.extend(
            project
                .registry
                .failed_kinds()
                .into_iter()
                .map(|k| format!("`{k}`")),
        );
        self.group_problems
            .extend(project.groups.errors.values().cloned());
    }

    /// The last line of a failed check.
    fn summary(&self, graphs_ok: usize, graphs: usize) -> String {
        // `check` validates the whole project, so a broken kind fails it even when no graph
        // given uses that kind: say so, or an `ok` line followed by exit 1 reads as a
        // contradiction.
        let mut summary = format!("check: {graphs_ok} of {graphs} graph(s) ok");
        if !self.problems.is_empty() {
            let which = if self.failed_kinds.is_empty() {
                String::new()
            } else {
                format!(" (kinds {})", self.failed_kinds.join(", "))
            };
            summary.push_str(&format!(
                "; the project has {} node kind problem(s){which}: `atelier check` validates every node kind and shader of the project, used by these graphs or not, and exits 1 until they load",
                self.problems.len()
            ));
        }
        if !self.group_problems.is_empty() {
            summary.push_str(&format!(
                "; the group library has {} file problem(s): `atelier check` loads every group of groups/ and exits 1 until they load",
                self.group_problems.len()
            ));
        }
        summary
    }
}

/// Prints a compiled graph: one JSON object (`--json`), the plan (`--plan`) or an `ok` line.
fn print_plan(
    args: &CheckArgs,
    path: &Path,
    variant: Option<&str>,
    plan: &Plan,
) -> anyhow::Result<()> {
    if args.json {
        let mut value = serde_json::to_value(plan)?;
        if let Some(obj) = value.as_object_mut() {
            obj.insert(
                "graph".to_string(),
                serde_json::json!(path.display().to_string()),
            );
            if let Some(v) = variant {
                obj.insert("scene_variant".to_string(), serde_json::json!(v));
            }
        }
        println!("{value}");
    } else if args.plan {
        println!("{}:", path.display());
        print!("{}", plan.describe());
        if let Some(v) = variant {
            println!("scene variant: {v}");
        }
    } else {
        println!(
            "ok: {} ({} pass(es), {} culled, {} bytes of targets)",
            path.display(),
            plan.passes.len(),
            plan.culled.len(),
            plan.memory_bytes
        );
    }
    Ok(())
}

/// The scene shader variant a plan's scene passes would run (read from the graph's scene file
/// on the CPU): its feature key, or why the scene cannot be read, which fails the check.
/// `None` without scene passes (or without a scene file).
fn scene_variant(graph: &LoadedGraph, plan: &Plan) -> Option<Result<String, String>> {
    if !plan
        .passes
        .iter()
        .any(|p| matches!(p.op, compile::PassOp::Scene { .. }))
    {
        return None;
    }
    let path = graph.scene_path()?;
    Some(
        crate::scene::load(&path)
            .map(|scene| crate::scene::variant::SceneFeatures::of(&scene).key())
            .map_err(|e| e.to_string()),
    )
}
