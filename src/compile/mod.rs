//! Graph → [`Plan`]. Pure: no GPU, no files. Resolves kinds, type-checks links, culls what the
//! requested outputs do not need, passes muted and identity nodes through, orders passes
//! deterministically, assigns versioned targets with lifetimes and pools them.
//!
//! One module per stage of DESIGN.md §5, each a plain function from typed input to output:
//! `resolve` (1: kinds, parameters, exposed parameters, tiers, bypass; 2: links), `order`
//! (4: topological order, cycles), `cull` (3: requested outputs, pass-through, what they need),
//! `emit` (pass expansion and target versions with lifetimes), `slots` (5: pooling).

mod cull;
mod emit;
mod errors;
mod order;
mod plan;
mod resolve;
pub mod scene_relative;
mod slots;

pub use scene_relative::{MATERIAL_OVERRIDES, VisibleDepth};

pub use crate::registry::{Condition, Tier};
pub use emit::uniform_bytes;
pub use errors::{CompileError, CompileErrors};
pub use plan::{
    Elided, MaterialOverride, PassOp, PassRead, PassTraffic, PassWrite, Plan, PlanOutput, PlanPass,
    Resource, SceneRelative, Slot, TierChange,
};

use crate::graph::{Graph, GroupLibrary, ParamValue, SocketRef};
use crate::registry::Registry;

use std::collections::BTreeMap;

/// What to compile for.
#[derive(Debug, Clone, PartialEq)]
pub struct Request {
    /// Sockets to produce. Empty: the inputs of the graph's `output` nodes.
    pub outputs: Vec<SocketRef>,
    pub tier: Tier,
    pub width: u32,
    pub height: u32,
    /// Values for the graph's exposed parameters; absent ones take their default.
    pub exposed: BTreeMap<String, ParamValue>,
}

impl Default for Request {
    fn default() -> Self {
        Request {
            outputs: Vec::new(),
            tier: Tier::Final,
            width: 1280,
            height: 720,
            exposed: BTreeMap::new(),
        }
    }
}

/// Largest target side the compiler accepts; the runtime also checks the adapter's own limit.
pub const MAX_SIZE: u32 = 16384;

/// Compiles a graph that uses no library groups (inline ones are fine); see
/// [`compile_with`].
pub fn compile(
    graph: &Graph,
    registry: &Registry,
    request: &Request,
) -> Result<Plan, CompileErrors> {
    compile_with(graph, registry, &GroupLibrary::default(), request)
}

/// Compiles a graph for a request, stage by stage (DESIGN.md §5). Groups are flattened first
/// (their nodes get path ids such as `edge_chain/darken`; a requested group output becomes
/// the socket inside it), so every later stage sees an ordinary graph. Stages 1 and 2 report
/// every problem of the graph at once; the later stages run only on a graph without them.
/// Errors about nodes inside groups name the group node, the group and its file.
pub fn compile_with(
    graph: &Graph,
    registry: &Registry,
    groups: &GroupLibrary,
    request: &Request,
) -> Result<Plan, CompileErrors> {
    check_size(request)?;
    let flat = crate::graph::flatten(graph, groups)
        .map_err(|errors| CompileErrors(errors.into_iter().map(CompileError::Group).collect()))?;
    if !flat.has_groups() {
        return compile_flat(&flat.graph, registry, request);
    }
    let mut request = request.clone();
    // A plan output keeps the name it was asked by (`edge_chain.color`).
    let mut asked_as = BTreeMap::new();
    for r in &mut request.outputs {
        if let Some(inside) = flat.output(r) {
            asked_as.entry(inside.to_string()).or_insert(r.to_string());
            *r = inside;
        }
    }
    let result = compile_flat(&flat.graph, registry, &request).map(|mut plan| {
        for o in &mut plan.outputs {
            if let Some(asked) = asked_as.get(&o.socket) {
                o.socket = asked.clone();
            }
        }
        plan
    });
    result.map_err(|CompileErrors(errors)| {
        CompileErrors(
            errors
                .into_iter()
                .map(|error| {
                    let Some((path, group, source)) = error.node().and_then(|n| flat.origin(n))
                    else {
                        return error;
                    };
                    CompileError::InGroup {
                        path: path.to_string(),
                        group: group.to_string(),
                        file: source.to_string(),
                        error: Box::new(error),
                    }
                })
                .collect(),
        )
    })
}

fn compile_flat(
    graph: &Graph,
    registry: &Registry,
    request: &Request,
) -> Result<Plan, CompileErrors> {
    let mut errors = Vec::new();
    // 1. Kinds and parameters: the node's own, the exposed ones, the tier's; then bypass.
    let mut resolved = resolve::kinds(graph, registry, &mut errors);
    resolve::exposed(graph, request, &mut resolved, &mut errors);
    resolve::tiers_and_bypass(graph, request.tier, &mut resolved);
    // 2. Links: endpoints exist and types agree.
    let successors = resolve::links(graph, &mut resolved, &mut errors);
    // 4 (early). The whole graph must be acyclic, even parts the request does not need.
    let order = match order::topological(&successors) {
        Ok(order) => order,
        Err(remaining) => {
            let cycle = order::find_cycle(&successors, &remaining);
            errors.push(CompileError::Cycle {
                nodes: cycle
                    .into_iter()
                    .map(|i| resolved.ids[i].to_string())
                    .collect(),
            });
            return Err(CompileErrors(errors));
        }
    };
    let active = match resolved.into_active() {
        Some(active) if errors.is_empty() => active,
        _ => return Err(CompileErrors(errors)),
    };
    // 3. Cull: what is requested, followed through pass-through nodes, and what it needs.
    let requested = cull::requested(&active, request)?;
    let tables = cull::PassTables::new(&active.nodes);
    let needs = cull::cull(&active, &tables, &requested)?;
    // 5–6. Passes and target versions with their lifetimes, then pooled slots.
    let mut plan = emit::expand(&active, &tables, &needs, &order, request);
    plan.assign_slots();
    plan.tier_changes = tier_changes(&plan, registry);
    Ok(plan)
}

/// The overrides of the plan's tier in the descriptors of the nodes it runs.
fn tier_changes(plan: &Plan, registry: &Registry) -> Vec<plan::TierChange> {
    let mut seen = std::collections::BTreeSet::new();
    let mut changes = Vec::new();
    for pass in &plan.passes {
        if !seen.insert(pass.node.as_str()) {
            continue;
        }
        let Some(o) = registry
            .get(&pass.kind)
            .and_then(|k| k.desc.tiers.get(&plan.tier))
        else {
            continue;
        };
        let mut list: Vec<String> = o.params.iter().map(|(k, v)| format!("{k} = {v}")).collect();
        if let Some(scale) = o.scale {
            list.push(format!("scale {scale}"));
        }
        list.extend(o.precision.iter().map(|(t, p)| {
            let format = match p {
                crate::registry::Precision::Full => "f32",
                crate::registry::Precision::Half => "f16",
                crate::registry::Precision::Default => "its own format",
            };
            format!("`{t}` at {format}")
        }));
        if !list.is_empty() {
            changes.push(plan::TierChange {
                node: pass.node.clone(),
                kind: pass.kind.clone(),
                changes: list,
            });
        }
    }
    changes
}

/// Both sides within 1..=[`MAX_SIZE`].
fn check_size(request: &Request) -> Result<(), CompileErrors> {
    let fits = |side: u32| (1..=MAX_SIZE).contains(&side);
    if fits(request.width) && fits(request.height) {
        Ok(())
    } else {
        Err(CompileErrors(vec![CompileError::Size {
            width: request.width,
            height: request.height,
        }]))
    }
}
