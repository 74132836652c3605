//! `atelier bench --edit NODE.PARAM`: the latency of a parameter change with the pass cache
//! (what a slider costs in the editor), against the GPU time of the passes downstream of the
//! node (what it must cost at least) and against a whole frame without the cache.

use super::{Spread, pass_costs};
use crate::compile::{Plan, Tier};
use crate::graph::{ParamValue, SocketRef};
use crate::project::{LoadedGraph, Project};
use crate::render::{PASS_CACHE_BUDGET, RenderRequest, Renderer};
use serde::Serialize;
use std::time::Instant;

/// The goal of issue 18: an edit costs at most this many times the GPU time of what it
/// changes.
pub const EDIT_GOAL: f64 = 1.5;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EditReport {
    pub graph: String,
    pub adapter: String,
    pub width: u32,
    pub height: u32,
    pub tier: Tier,
    /// `node.param` as asked.
    pub edit: String,
    /// How the value was set: the graph's exposed parameter of that name, or the node's own.
    pub set_through: String,
    /// The two values the edit alternates between.
    pub values: (f64, f64),
    pub frames: usize,
    /// Compile, prepare, record, submit and wait for one change, with the pass cache.
    pub latency: Spread,
    /// The same change with every pass run (no cache).
    pub full_frame: Spread,
    pub passes_run: usize,
    pub passes_total: usize,
    /// The passes downstream of the node (its own and everything that reads them).
    pub downstream: Vec<String>,
    /// Sum of the median times of the downstream passes, measured without the cache.
    pub downstream_ms: f64,
    /// `gpu timestamps` or `cpu time with a device wait per pass`.
    pub pass_timing: String,
    /// Latency median / downstream time (goal: at most [`EDIT_GOAL`]).
    pub ratio: f64,
    pub goal_met: bool,
}

/// How the benchmark changes `node.param`.
enum Setter {
    Exposed(String),
    Node,
}

/// Where `node.param`'s value comes from, and the two values to alternate between: the one
/// in use and one a tenth of its range away.
fn setter_of(
    project: &Project,
    graph: &LoadedGraph,
    edit: &SocketRef,
) -> Result<(Setter, f64, f64), String> {
    let what = format!("--edit {}.{}", edit.node, edit.socket);
    let node = graph.graph.nodes.get(&edit.node).ok_or_else(|| {
        format!(
            "{what}: the graph {} has no node `{}`",
            graph.path.display(),
            edit.node
        )
    })?;
    let kinds = crate::graph::group::Kinds::new(
        &project.registry,
        crate::graph::GroupScope::new(&graph.graph, &project.groups),
    );
    let kind = kinds.get(&node.kind).ok_or_else(|| {
        format!(
            "{what}: node `{}` has unknown kind `{}`",
            edit.node, node.kind
        )
    })?;
    let desc = kind
        .desc
        .params
        .iter()
        .find(|p| p.name == edit.socket)
        .ok_or_else(|| {
            let names: Vec<&str> = kind.desc.params.iter().map(|p| p.name.as_str()).collect();
            format!(
                "{what}: kind `{}` has no parameter `{}` (it has: {})",
                node.kind,
                edit.socket,
                names.join(", ")
            )
        })?;
    let target = format!("{}.{}", edit.node, edit.socket);
    let exposed =
        graph.graph.exposed.iter().find(|(_, e)| {
            (e.node == edit.node && e.param == edit.socket) || e.also.contains(&target)
        });
    let (setter, current, range) = match exposed {
        Some((name, e)) => (Setter::Exposed(name.clone()), &e.default, Some(e.range)),
        None => (
            Setter::Node,
            node.params.get(&edit.socket).unwrap_or(&desc.default),
            desc.range,
        ),
    };
    let ParamValue::Number(v) = current else {
        return Err(format!(
            "{what}: only a number parameter can be benchmarked (it is {current})"
        ));
    };
    let (lo, hi) = range.unwrap_or((v - 1.0, v + 1.0));
    let step = (hi - lo) * 0.1;
    let other = if v + step <= hi { v + step } else { v - step };
    Ok((setter, *v, other))
}

/// The labels of `node`'s passes and of every pass that reads what they write, directly or
/// through others.
pub fn downstream_of(plan: &Plan, node: &str) -> Vec<String> {
    let mut dirty = vec![false; plan.resources.len()];
    let mut labels = Vec::new();
    for pass in &plan.passes {
        let reads_dirty = pass
            .reads
            .iter()
            .any(|r| r.resource.is_some_and(|r| dirty[r]));
        if pass.node == node || reads_dirty {
            for w in &pass.writes {
                dirty[w.resource] = true;
            }
            labels.push(pass.label());
        }
    }
    labels
}

/// The request and graph with the edited value set.
fn edited(
    graph: &LoadedGraph,
    request: &RenderRequest,
    setter: &Setter,
    edit: &SocketRef,
    value: f64,
) -> (LoadedGraph, RenderRequest) {
    let mut g = graph.clone();
    let mut r = request.clone();
    match setter {
        Setter::Exposed(name) => {
            r.exposed.insert(name.clone(), ParamValue::Number(value));
        }
        Setter::Node => {
            if let Some(n) = g.graph.nodes.get_mut(&edit.node) {
                n.params
                    .insert(edit.socket.clone(), ParamValue::Number(value));
            }
        }
    }
    (g, r)
}

/// One edit to time: the graph and request it applies to, how the value is set, the two values
/// it alternates between, and how many changes to warm up with and to time.
struct EditRun<'a> {
    project: &'a Project,
    graph: &'a LoadedGraph,
    request: &'a RenderRequest,
    setter: &'a Setter,
    edit: &'a SocketRef,
    values: (f64, f64),
    warmup: usize,
    frames: usize,
}

impl EditRun<'_> {
    /// Times `frames` changes of the parameter (after `warmup`) with the pass cache at
    /// `cache` (`None`: off), alternating its two values; returns the times and the passes the
    /// last change ran. The cache is left off.
    fn time(&self, renderer: &mut Renderer, cache: Option<u64>) -> Result<(Spread, usize), String> {
        renderer.set_pass_cache(cache);
        let timed = self.changes(renderer);
        renderer.set_pass_cache(None);
        timed
    }

    fn changes(&self, renderer: &mut Renderer) -> Result<(Spread, usize), String> {
        let mut samples = Vec::with_capacity(self.frames);
        let mut ran = 0;
        for i in 0..self.warmup + self.frames + 1 {
            let value = if i % 2 == 0 {
                self.values.0
            } else {
                self.values.1
            };
            let (g, r) = edited(self.graph, self.request, self.setter, self.edit, value);
            let t = Instant::now();
            let mut plan = renderer
                .compile(self.project, &g, &r)
                .map_err(|e| e.to_string())?;
            let stats = renderer
                .execute_resolving(self.project, &g, &r, &mut plan)
                .map_err(|e| e.to_string())?;
            // The first render fills the cache; it is no edit.
            if i > self.warmup {
                samples.push(t.elapsed().as_secs_f64() * 1e3);
            }
            ran = stats.passes.iter().filter(|p| !p.cached).count();
        }
        Ok((Spread::of(samples), ran))
    }
}

/// Runs the edit benchmark of `edit` (`node.param`).
pub fn bench_edit(
    renderer: &mut Renderer,
    project: &Project,
    graph: &LoadedGraph,
    request: &RenderRequest,
    edit: &SocketRef,
    warmup: usize,
    frames: usize,
) -> Result<EditReport, String> {
    let frames = frames.max(1);
    let (setter, v0, v1) = setter_of(project, graph, edit)?;
    let plan = renderer
        .compile(project, graph, request)
        .map_err(|e| e.to_string())?;
    if !plan.passes.iter().any(|p| p.node == edit.node) {
        return Err(format!(
            "--edit {}.{}: node `{}` runs no pass in this plan (culled or passed through): its edits cost nothing",
            edit.node, edit.socket, edit.node
        ));
    }
    let downstream = downstream_of(&plan, &edit.node);
    let (costs, used_gpu) = pass_costs(renderer, project, graph, request, &plan, frames)?;
    let downstream_ms: f64 = costs
        .iter()
        .filter(|c| downstream.contains(&c.pass))
        .map(|c| c.time.median_ms)
        .sum();
    let run = EditRun {
        project,
        graph,
        request,
        setter: &setter,
        edit,
        values: (v0, v1),
        warmup,
        frames,
    };
    let (full_frame, _) = run.time(renderer, None)?;
    let (latency, passes_run) = run.time(renderer, Some(PASS_CACHE_BUDGET))?;
    let ratio = latency.median_ms / downstream_ms.max(1e-9);
    Ok(EditReport {
        graph: graph.path.display().to_string(),
        adapter: renderer.context().adapter_name(),
        width: request.width,
        height: request.height,
        tier: request.tier,
        edit: format!("{}.{}", edit.node, edit.socket),
        set_through: match &setter {
            Setter::Exposed(name) => format!("exposed parameter `{name}`"),
            Setter::Node => "the node's parameter".to_string(),
        },
        values: (v0, v1),
        frames,
        latency,
        full_frame,
        passes_run,
        passes_total: plan.passes.len(),
        downstream,
        downstream_ms,
        pass_timing: if used_gpu {
            "gpu timestamps"
        } else {
            "cpu time with a device wait per pass"
        }
        .to_string(),
        ratio,
        goal_met: ratio <= EDIT_GOAL,
    })
}

impl EditReport {
    pub fn markdown(&self) -> String {
        let verdict = if self.goal_met { "met" } else { "missed" };
        let mut s = format!(
            "# Edit latency of `{}` in {}\n\n{}x{}, {} tier, on {}; the value alternates between {} and {} (set through the {}); {} changes.\n\n",
            self.edit,
            self.graph,
            self.width,
            self.height,
            self.tier,
            self.adapter,
            self.values.0,
            self.values.1,
            self.set_through,
            self.frames
        );
        s.push_str("| measure | median (ms) | min | max |\n|---|---:|---:|---:|\n");
        for (name, t) in [
            ("edit with the pass cache", &self.latency),
            ("edit without it (whole frame)", &self.full_frame),
        ] {
            s.push_str(&format!(
                "| {name} | {:.3} | {:.3} | {:.3} |\n",
                t.median_ms, t.min_ms, t.max_ms
            ));
        }
        s.push_str(&format!(
            "\n- passes run per edit: {} of {} (downstream of `{}`: {})\n- downstream passes' time ({}): {:.3} ms\n- edit / downstream: {:.2} (goal <= {EDIT_GOAL}): **{verdict}**\n- whole frame / edit: {:.2}x\n",
            self.passes_run,
            self.passes_total,
            self.edit.split('.').next().unwrap_or_default(),
            self.downstream.join(", "),
            self.pass_timing,
            self.downstream_ms,
            self.ratio,
            self.full_frame.median_ms / self.latency.median_ms.max(1e-9),
        ));
        s
    }
}
