//! Graph → [`Plan`]. Pure: no GPU, no files. Resolves kinds, type-checks links, culls what the
//! requested outputs do not need, passes muted and identity nodes through, orders passes
//! deterministically, assigns versioned targets with lifetimes and pools them.

mod condition;
mod errors;
mod plan;
pub mod scene_relative;

pub use condition::Condition;
pub use errors::{CompileError, CompileErrors};
pub use plan::{
    Elided, MaterialOverride, PassOp, PassRead, PassWrite, Plan, PlanOutput, PlanPass, Resource,
    SceneRelative, Slot,
};

use crate::graph::{Graph, ParamValue, SocketRef};
use crate::registry::{
    Builtin, Descriptor, NodeKind, ParamType, Precision, Registry, SocketType, TargetFormat,
    UniformLayout,
};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BinaryHeap, HashMap};

/// Quality tiers: the speed/accuracy trade (DESIGN.md §8).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default, Serialize, Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Tier {
    Draft,
    Preview,
    #[default]
    Final,
    Reference,
}

impl Tier {
    pub const ALL: [Tier; 4] = [Tier::Draft, Tier::Preview, Tier::Final, Tier::Reference];
    pub fn name(self) -> &'static str {
        match self {
            Tier::Draft => "draft",
            Tier::Preview => "preview",
            Tier::Final => "final",
            Tier::Reference => "reference",
        }
    }
}

impl std::str::FromStr for Tier {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Tier::ALL
            .into_iter()
            .find(|t| t.name() == s)
            .ok_or_else(|| {
                format!("unknown quality tier `{s}`; use draft, preview, final or reference")
            })
    }
}

impl std::fmt::Display for Tier {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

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

impl<'a> NodeInfo<'a> {
    fn link_into(&self, input: &str) -> Option<&'a SocketRef> {
        let k = self.kind.desc.inputs.iter().position(|s| s.name == input)?;
        self.inputs[k]
    }
}

struct NodeInfo<'a> {
    id: &'a str,
    kind: &'a NodeKind,
    params: BTreeMap<String, ParamValue>,
    /// input socket → the output feeding it.
    /// The link into each input socket (descriptor order).
    inputs: Vec<Option<&'a SocketRef>>,
    /// Muted or identity: passes inputs through.
    bypass_reason: Option<String>,
}

/// Compiles a graph for a request.
pub fn compile(
    graph: &Graph,
    registry: &Registry,
    request: &Request,
) -> Result<Plan, CompileErrors> {
    let mut errors = Vec::new();
    if request.width == 0
        || request.height == 0
        || request.width > MAX_SIZE
        || request.height > MAX_SIZE
    {
        return Err(CompileErrors(vec![CompileError::Size {
            width: request.width,
            height: request.height,
        }]));
    }

    // 1. Resolve kinds and parameters.
    let ids: Vec<&str> = graph.nodes.keys().map(String::as_str).collect();
    let index: HashMap<&str, usize> = ids.iter().enumerate().map(|(i, id)| (*id, i)).collect();
    let mut infos: Vec<Option<NodeInfo>> = Vec::with_capacity(ids.len());
    for (id, node) in &graph.nodes {
        let Some(kind) = registry.get(&node.kind) else {
            errors.push(match registry.failure(&node.kind) {
                Some(why) => CompileError::FailedKind {
                    node: id.clone(),
                    kind: node.kind.clone(),
                    why,
                },
                None => CompileError::UnknownKind {
                    node: id.clone(),
                    kind: node.kind.clone(),
                },
            });
            infos.push(None);
            continue;
        };
        let mut params = BTreeMap::new();
        for p in &kind.desc.params {
            params.insert(p.name.clone(), p.default.clone());
        }
        for (name, value) in &node.params {
            match kind.desc.param(name) {
                None => errors.push(CompileError::UnknownParam {
                    node: id.clone(),
                    kind: node.kind.clone(),
                    param: name.clone(),
                }),
                Some(p) => match crate::registry::validate_param(p, value) {
                    Ok(()) => {
                        params.insert(name.clone(), value.clone());
                    }
                    Err(why) => errors.push(CompileError::BadParam {
                        node: id.clone(),
                        param: name.clone(),
                        why,
                    }),
                },
            }
        }
        infos.push(Some(NodeInfo {
            id,
            kind,
            params,
            inputs: vec![None; kind.desc.inputs.len()],
            bypass_reason: None,
        }));
    }

    // Exposed parameters override node values (the bound parameter and every `also` target).
    for (name, exposed) in &graph.exposed {
        let value = request.exposed.get(name).unwrap_or(&exposed.default);
        let mut targets = vec![(exposed.node.as_str(), exposed.param.as_str())];
        for extra in &exposed.also {
            match extra.split_once('.') {
                Some((node, param)) if !node.is_empty() && !param.is_empty() => {
                    targets.push((node, param))
                }
                _ => errors.push(CompileError::Exposed {
                    name: name.clone(),
                    why: format!("`also` entry `{extra}` is not of the form `node.param`"),
                }),
            }
        }
        for (node, param) in targets {
            let Some(&i) = index.get(node) else {
                errors.push(CompileError::Exposed {
                    name: name.clone(),
                    why: format!("names node `{node}`, which is not in the graph"),
                });
                continue;
            };
            let Some(info) = infos[i].as_mut() else {
                continue;
            };
            match info.kind.desc.param(param) {
                None => errors.push(CompileError::Exposed {
                    name: name.clone(),
                    why: format!(
                        "names parameter `{param}` of `{node}`, which kind `{}` does not have",
                        info.kind.desc.name
                    ),
                }),
                Some(p) => match crate::registry::validate_param(p, value) {
                    Ok(()) => {
                        info.params.insert(param.to_string(), value.clone());
                    }
                    Err(why) => errors.push(CompileError::Exposed {
                        name: name.clone(),
                        why,
                    }),
                },
            }
        }
    }
    for name in request.exposed.keys() {
        if !graph.exposed.contains_key(name) {
            errors.push(CompileError::Exposed {
                name: name.clone(),
                why: "is not an exposed parameter of this graph".to_string(),
            });
        }
    }

    // Tier overrides, then mute and identity.
    for (info, node) in infos.iter_mut().zip(graph.nodes.values()) {
        let Some(info) = info.as_mut() else { continue };
        if let Some(o) = info.kind.desc.tiers.get(&request.tier) {
            for (k, v) in &o.params {
                info.params.insert(k.clone(), v.clone());
            }
        }
        if node.muted {
            info.bypass_reason = Some("muted".to_string());
        } else if let Some(cond) = &info.kind.identity
            && cond.holds(&info.params)
        {
            let text = info.kind.desc.identity.as_deref().unwrap_or_default();
            info.bypass_reason = Some(format!("identity: {text}"));
        }
    }

    // 2. Links: endpoints exist and types agree.
    let mut edges: Vec<Vec<usize>> = vec![Vec::new(); ids.len()];
    let mut indegree = vec![0usize; ids.len()];
    for link in &graph.links {
        let (from, to) = (link.from(), link.to());
        let (Some(&fi), Some(&ti)) = (index.get(from.node.as_str()), index.get(to.node.as_str()))
        else {
            for end in [from, to] {
                if !index.contains_key(end.node.as_str()) {
                    errors.push(CompileError::MissingNode {
                        link: format!("{from} → {to}"),
                        node: end.node.clone(),
                    });
                }
            }
            continue;
        };
        let (Some(f), Some(t)) = (infos[fi].as_ref(), infos[ti].as_ref()) else {
            continue;
        };
        let out = f.kind.desc.output(&from.socket);
        let inp = t.kind.desc.input(&to.socket);
        if out.is_none() {
            errors.push(CompileError::UnknownSocket {
                socket: from.to_string(),
                kind: f.kind.desc.name.clone(),
                direction: "output",
                available: names(&f.kind.desc.outputs),
            });
        }
        if inp.is_none() {
            errors.push(CompileError::UnknownSocket {
                socket: to.to_string(),
                kind: t.kind.desc.name.clone(),
                direction: "input",
                available: names(&t.kind.desc.inputs),
            });
        }
        let (Some(out), Some(inp)) = (out, inp) else {
            continue;
        };
        if out.ty != inp.ty {
            errors.push(CompileError::TypeMismatch {
                from: from.to_string(),
                from_type: out.ty,
                to: to.to_string(),
                to_type: inp.ty,
            });
            continue;
        }
        let k = t.kind.desc.inputs.iter().position(|s| s.name == to.socket);
        if let (Some(t), Some(k)) = (infos[ti].as_mut(), k)
            && let Some(previous) = t.inputs[k].replace(from)
        {
            errors.push(CompileError::InputTwice {
                input: to.to_string(),
                first: previous.to_string(),
                second: from.to_string(),
            });
        }
        edges[fi].push(ti);
        indegree[ti] += 1;
    }

    // 4 (early). The whole graph must be acyclic, even parts the request does not need.
    let order = match topological_order(&edges, &indegree) {
        Ok(order) => order,
        Err(remaining) => {
            errors.push(CompileError::Cycle {
                nodes: find_cycle(&edges, &remaining)
                    .into_iter()
                    .map(|i| ids[i].to_string())
                    .collect(),
            });
            return Err(CompileErrors(errors));
        }
    };
    if !errors.is_empty() {
        return Err(CompileErrors(errors));
    }
    let infos: Vec<NodeInfo> = infos.into_iter().flatten().collect();

    // 3. What is requested.
    let mut requested: Vec<(SocketRef, SocketRef)> = Vec::new(); // (as asked, resolved source)
    let asked: Vec<SocketRef> = if request.outputs.is_empty() {
        let outs: Vec<SocketRef> = infos
            .iter()
            .filter(|i| i.kind.desc.builtin == Some(Builtin::Output))
            .flat_map(|i| {
                i.kind
                    .desc
                    .inputs
                    .iter()
                    .map(move |s| SocketRef::new(i.id, s.name.clone()))
            })
            .collect();
        if outs.is_empty() {
            return Err(CompileErrors(vec![CompileError::NoOutput]));
        }
        outs
    } else {
        request.outputs.clone()
    };
    for socket in asked {
        let Some(&i) = index.get(socket.node.as_str()) else {
            errors.push(CompileError::UnknownTarget {
                target: socket.to_string(),
                why: "no such node".to_string(),
            });
            continue;
        };
        let info = &infos[i];
        let source = if info.kind.desc.output(&socket.socket).is_some() {
            socket.clone()
        } else if info.kind.desc.input(&socket.socket).is_some() {
            match info.link_into(&socket.socket) {
                Some(src) => (*src).clone(),
                None => {
                    errors.push(CompileError::MissingInput {
                        node: info.id.to_string(),
                        input: socket.socket.clone(),
                        kind: info.kind.desc.name.clone(),
                    });
                    continue;
                }
            }
        } else {
            errors.push(CompileError::UnknownTarget {
                target: socket.to_string(),
                why: format!(
                    "kind `{}` has outputs [{}]",
                    info.kind.desc.name,
                    names(&info.kind.desc.outputs).join(", ")
                ),
            });
            continue;
        };
        requested.push((socket, source));
    }
    if !errors.is_empty() {
        return Err(CompileErrors(errors));
    }

    let mut kind_tables: HashMap<&str, KindTable> = HashMap::new();
    for info in &infos {
        kind_tables
            .entry(info.kind.desc.name.as_str())
            .or_insert_with(|| KindTable::new(&info.kind.desc));
    }
    let tables: Vec<&KindTable> = infos
        .iter()
        .map(|i| &kind_tables[i.kind.desc.name.as_str()])
        .collect();
    let mut builder = Builder {
        infos: &infos,
        tables: &tables,
        index: &index,
        request,
        needed: vec![0; infos.len()],
        input_src: infos
            .iter()
            .map(|i| vec![None; i.kind.desc.inputs.len()])
            .collect(),
        elided: BTreeMap::new(),
        errors: Vec::new(),
    };
    // Resolve requested sockets through muted / identity nodes and mark what is needed.
    let mut outputs = Vec::new();
    for (asked, source) in &requested {
        let Some(&i) = index.get(source.node.as_str()) else {
            continue;
        };
        if let Some(src) = builder.resolve(i, &source.socket) {
            builder.need(src);
            outputs.push((asked.clone(), src));
        }
    }
    if !builder.errors.is_empty() {
        return Err(CompileErrors(builder.errors));
    }
    let plan = builder.emit(&order, &outputs);
    plan.map_err(CompileErrors)
}

fn names(sockets: &[crate::registry::SocketDesc]) -> Vec<String> {
    sockets.iter().map(|s| s.name.clone()).collect()
}

/// Kahn's algorithm with the smallest ready index first, so the order is deterministic and
/// follows node ids when nothing else decides. On a cycle, returns the nodes left over.
fn topological_order(edges: &[Vec<usize>], indegree: &[usize]) -> Result<Vec<usize>, Vec<usize>> {
    let mut indegree = indegree.to_vec();
    let mut ready: BinaryHeap<std::cmp::Reverse<usize>> = indegree
        .iter()
        .enumerate()
        .filter(|(_, d)| **d == 0)
        .map(|(i, _)| std::cmp::Reverse(i))
        .collect();
    let mut order = Vec::with_capacity(edges.len());
    while let Some(std::cmp::Reverse(i)) = ready.pop() {
        order.push(i);
        for &j in &edges[i] {
            indegree[j] -= 1;
            if indegree[j] == 0 {
                ready.push(std::cmp::Reverse(j));
            }
        }
    }
    if order.len() == edges.len() {
        Ok(order)
    } else {
        Err((0..edges.len()).filter(|i| indegree[*i] > 0).collect())
    }
}

/// One cycle among the nodes Kahn could not order, as a closed walk `a, b, …, a`.
fn find_cycle(edges: &[Vec<usize>], remaining: &[usize]) -> Vec<usize> {
    let in_rest: std::collections::HashSet<usize> = remaining.iter().copied().collect();
    let Some(&start) = remaining.first() else {
        return Vec::new();
    };
    // Every remaining node has a remaining predecessor, so walking successors that stay in
    // the remaining set... is not guaranteed; walk predecessors instead, which always exist.
    let mut preds: HashMap<usize, usize> = HashMap::new();
    for (i, succ) in edges.iter().enumerate() {
        if !in_rest.contains(&i) {
            continue;
        }
        for &j in succ {
            if in_rest.contains(&j) {
                preds.entry(j).or_insert(i);
            }
        }
    }
    let mut seen: HashMap<usize, usize> = HashMap::new();
    let mut walk = Vec::new();
    let mut at = start;
    while !seen.contains_key(&at) {
        seen.insert(at, walk.len());
        walk.push(at);
        match preds.get(&at) {
            Some(&p) => at = p,
            None => break,
        }
    }
    let from = seen.get(&at).copied().unwrap_or(0);
    let mut cycle: Vec<usize> = walk[from..].to_vec();
    cycle.reverse(); // predecessors were walked: reverse to follow the links' direction
    // Start the cycle at its smallest node so the message is stable.
    if let Some(min_pos) = cycle
        .iter()
        .enumerate()
        .min_by_key(|(_, v)| **v)
        .map(|(i, _)| i)
    {
        cycle.rotate_left(min_pos);
    }
    if let Some(&first) = cycle.first() {
        cycle.push(first);
    }
    cycle
}

/// An active node's output: (node index, output index).
type Source = (usize, usize);

/// Where a pass reads from.
#[derive(Debug, Clone, Copy)]
enum PassInput {
    /// The node's input socket `k`.
    Socket(usize),
    /// The node's own target `t` (outputs first, then internals).
    Own(usize),
}

#[derive(Debug)]
struct PassTable {
    inputs: Vec<PassInput>,
    /// Target index per output location.
    outputs: Vec<usize>,
}

/// A kind's passes with names resolved to indices once per compile.
#[derive(Debug)]
struct KindTable {
    passes: Vec<PassTable>,
}

impl KindTable {
    fn new(desc: &Descriptor) -> KindTable {
        let target = |name: &str| {
            desc.outputs
                .iter()
                .chain(desc.internals.iter())
                .position(|s| s.name == name)
        };
        let passes = desc
            .passes
            .iter()
            .map(|p| PassTable {
                inputs: p
                    .inputs
                    .iter()
                    // An input socket wins over an output of the same name (`color` → `color`).
                    .filter_map(|n| match desc.inputs.iter().position(|s| &s.name == n) {
                        Some(k) => Some(PassInput::Socket(k)),
                        None => target(n).map(PassInput::Own),
                    })
                    .collect(),
                outputs: p.outputs.iter().filter_map(|n| target(n)).collect(),
            })
            .collect();
        KindTable { passes }
    }

    /// Passes whose outputs the needed targets depend on (in order), and every target they
    /// must write: the needed outputs plus the internals later kept passes read.
    fn needed(&self, outputs: u64) -> (Vec<usize>, u64) {
        let mut wanted = outputs;
        let mut keep = Vec::new();
        for (i, p) in self.passes.iter().enumerate().rev() {
            if p.outputs.iter().any(|t| wanted & (1 << t) != 0) {
                keep.push(i);
                for input in &p.inputs {
                    if let PassInput::Own(t) = input {
                        wanted |= 1 << t;
                    }
                }
            }
        }
        keep.reverse();
        (keep, wanted)
    }
}

struct Builder<'a, 'g> {
    infos: &'a [NodeInfo<'g>],
    /// Per node, its kind's pass table.
    tables: &'a [&'a KindTable],
    index: &'a HashMap<&'g str, usize>,
    request: &'a Request,
    /// node → bitmask of needed outputs (active nodes only).
    needed: Vec<u64>,
    /// node → input → where it resolves to: `None` not visited yet, `Some(None)` unconnected.
    input_src: Vec<Vec<Option<Option<Source>>>>,
    elided: BTreeMap<String, String>,
    errors: Vec<CompileError>,
}

impl<'a, 'g> Builder<'a, 'g> {
    fn table(&self, i: usize) -> &'a KindTable {
        self.tables[i]
    }

    /// Follows an output through muted / identity nodes to the active node producing it.
    fn resolve(&mut self, node: usize, output: &str) -> Option<Source> {
        let infos = self.infos;
        let mut at = node;
        let mut socket: &str = output;
        loop {
            let info = &infos[at];
            let desc = &info.kind.desc;
            let Some(out) = desc.outputs.iter().position(|o| o.name == socket) else {
                self.errors.push(CompileError::UnknownTarget {
                    target: format!("{}.{socket}", info.id),
                    why: format!(
                        "kind `{}` has outputs [{}]",
                        desc.name,
                        names(&desc.outputs).join(", ")
                    ),
                });
                return None;
            };
            let Some(reason) = &info.bypass_reason else {
                return Some((at, out));
            };
            self.elided.insert(info.id.to_string(), reason.clone());
            let Some(input) = desc.bypass_input(socket) else {
                self.errors.push(CompileError::NoBypass {
                    node: info.id.to_string(),
                    output: socket.to_string(),
                    reason: reason.clone(),
                });
                return None;
            };
            let Some(src) = info.link_into(&input.name) else {
                self.errors.push(CompileError::MissingInput {
                    node: info.id.to_string(),
                    input: input.name.clone(),
                    kind: desc.name.clone(),
                });
                return None;
            };
            at = *self.index.get(src.node.as_str())?;
            socket = &src.socket;
        }
    }

    /// Marks an output as needed and, through the passes that write it, their inputs.
    fn need(&mut self, source: Source) {
        let infos = self.infos;
        let mut stack = vec![source];
        while let Some((i, o)) = stack.pop() {
            if self.needed[i] & (1 << o) != 0 {
                continue;
            }
            self.needed[i] |= 1 << o;
            let info = &infos[i];
            let (passes, _) = self.table(i).needed(self.needed[i]);
            let mut sockets: Vec<usize> = Vec::new();
            for &p in &passes {
                for input in &self.table(i).passes[p].inputs {
                    if let PassInput::Socket(k) = *input
                        && self.input_src[i][k].is_none()
                        && !sockets.contains(&k)
                    {
                        sockets.push(k);
                    }
                }
            }
            for k in sockets {
                let socket = &info.kind.desc.inputs[k];
                let resolved = match info.inputs[k] {
                    Some(src) => match self.index.get(src.node.as_str()) {
                        Some(&si) => self.resolve(si, &src.socket),
                        None => None,
                    },
                    None => {
                        if !socket.optional {
                            self.errors.push(CompileError::MissingInput {
                                node: info.id.to_string(),
                                input: socket.name.clone(),
                                kind: info.kind.desc.name.clone(),
                            });
                        }
                        None
                    }
                };
                self.input_src[i][k] = Some(resolved);
                if let Some(src) = resolved {
                    stack.push(src);
                }
            }
        }
    }

    fn emit(
        mut self,
        order: &[usize],
        outputs: &[(SocketRef, Source)],
    ) -> Result<Plan, Vec<CompileError>> {
        if !self.errors.is_empty() {
            return Err(self.errors);
        }
        let request = self.request;
        let mut plan = Plan {
            tier: request.tier,
            width: request.width,
            height: request.height,
            ..Plan::default()
        };
        // node → target (outputs, then internals) → resource.
        let mut resource_of: Vec<Vec<Option<usize>>> = self
            .infos
            .iter()
            .map(|i| vec![None; i.kind.desc.outputs.len() + i.kind.desc.internals.len()])
            .collect();
        for &i in order {
            if self.needed[i] == 0 {
                continue;
            }
            let info = &self.infos[i];
            let desc = &info.kind.desc;
            let table = self.table(i);
            let tier = desc.tiers.get(&request.tier);
            let scale = tier.and_then(|t| t.scale).unwrap_or(1.0);
            let (w, h) = scaled(request.width, request.height, scale);
            let (passes, wanted) = table.needed(self.needed[i]);
            let uniform = info
                .kind
                .shader
                .as_ref()
                .and_then(|s| s.reflection.uniform.as_ref())
                .map(|layout| uniform_bytes(layout, &info.params))
                .unwrap_or_default();
            // Built-in kinds read all their parameters; shader kinds only the `Text` ones
            // (file textures), the rest travels in the uniform.
            let params = if desc.builtin.is_some() {
                info.params.clone()
            } else {
                info.params
                    .iter()
                    .filter(|(k, _)| {
                        desc.param(k)
                            .is_some_and(|p| p.ty == crate::registry::ParamType::Text)
                    })
                    .map(|(k, v)| (k.clone(), v.clone()))
                    .collect()
            };
            let first_pass = plan.passes.len();
            for &p in &passes {
                let pass_desc = &desc.passes[p];
                let pass_index = plan.passes.len();
                let mut reads = Vec::with_capacity(pass_desc.inputs.len());
                for (name, input) in pass_desc.inputs.iter().zip(&table.passes[p].inputs) {
                    let resource = match *input {
                        PassInput::Socket(k) => self.input_src[i][k]
                            .flatten()
                            .and_then(|(si, so)| resource_of[si][so]),
                        PassInput::Own(t) => resource_of[i][t],
                    };
                    if let Some(r) = resource {
                        plan.resources[r].last_pass = plan.resources[r].last_pass.max(pass_index);
                    }
                    reads.push(PassRead {
                        name: name.clone(),
                        resource,
                    });
                }
                let mut writes = Vec::new();
                for (location, &t) in table.passes[p].outputs.iter().enumerate() {
                    if wanted & (1 << t) == 0 {
                        continue;
                    }
                    let is_output = t < desc.outputs.len();
                    let socket = if is_output {
                        &desc.outputs[t]
                    } else {
                        &desc.internals[t - desc.outputs.len()]
                    };
                    let precision = tier
                        .and_then(|o| o.precision.get(&socket.name))
                        .copied()
                        .unwrap_or(Precision::Default);
                    let r = plan.resources.len();
                    plan.resources.push(Resource {
                        name: if is_output {
                            format!("{}.{}", info.id, socket.name)
                        } else {
                            format!("{}.{}#internal", info.id, socket.name)
                        },
                        socket_type: socket.ty,
                        format: socket.ty.format(precision),
                        width: w,
                        height: h,
                        slot: 0,
                        first_pass: pass_index,
                        last_pass: pass_index,
                    });
                    resource_of[i][t] = Some(r);
                    writes.push(PassWrite {
                        location: location as u32,
                        name: socket.name.clone(),
                        resource: r,
                    });
                }
                let op = match desc.builtin {
                    Some(Builtin::Scene) => {
                        let r = plan.resources.len();
                        plan.resources.push(Resource {
                            name: format!("{}.{}#zbuffer", info.id, pass_desc.name),
                            socket_type: SocketType::Depth,
                            format: TargetFormat::Depth32Float,
                            width: w,
                            height: h,
                            slot: 0,
                            first_pass: pass_index,
                            last_pass: pass_index,
                        });
                        PassOp::Scene {
                            entry: pass_desc.entry.clone(),
                            zbuffer: r,
                        }
                    }
                    Some(Builtin::Image) => PassOp::Image,
                    Some(Builtin::Output) => continue,
                    None => PassOp::Shader {
                        pass_index: p,
                        entry: pass_desc.entry.clone(),
                    },
                };
                plan.passes.push(PlanPass {
                    node: info.id.to_string(),
                    kind: desc.name.clone(),
                    pass: pass_desc.name.clone(),
                    op,
                    reads,
                    writes,
                    uniform: uniform.clone(),
                    params: params.clone(),
                });
            }
            let own: Vec<usize> = (first_pass..plan.passes.len()).collect();
            plan.scene_relative.extend(scene_relative::of_node(
                info.id,
                info.kind,
                &info.params,
                &own,
            ));
            if desc.builtin == Some(Builtin::Scene) {
                plan.material_overrides
                    .extend(scene_relative::material_overrides(info.id, &info.params));
            }
        }
        let end = plan.passes.len();
        for (asked, (si, so)) in outputs {
            if let Some(r) = resource_of[*si][*so] {
                plan.resources[r].last_pass = end;
                let info = &self.infos[*si];
                plan.outputs.push(PlanOutput {
                    socket: asked.to_string(),
                    source: format!("{}.{}", info.id, info.kind.desc.outputs[*so].name),
                    resource: r,
                });
            }
        }
        for (i, info) in self.infos.iter().enumerate() {
            let is_output = info.kind.desc.builtin == Some(Builtin::Output);
            if self.needed[i] == 0 && !self.elided.contains_key(info.id) && !is_output {
                plan.culled.push(info.id.to_string());
            }
        }
        plan.elided = std::mem::take(&mut self.elided)
            .into_iter()
            .map(|(node, reason)| Elided { node, reason })
            .collect();
        plan.assign_slots();
        Ok(plan)
    }
}

fn scaled(width: u32, height: u32, scale: f32) -> (u32, u32) {
    let s = |v: u32| ((v as f32 * scale).round() as u32).clamp(1, MAX_SIZE);
    (s(width), s(height))
}

/// Packs resolved parameter values at the offsets naga computed for the WGSL struct.
pub fn uniform_bytes(layout: &UniformLayout, params: &BTreeMap<String, ParamValue>) -> Vec<u8> {
    let mut bytes = vec![0u8; layout.size as usize];
    for f in &layout.fields {
        let Some(v) = params.get(&f.param) else {
            continue;
        };
        let at = f.offset as usize;
        let mut put = |i: usize, b: [u8; 4]| {
            if let Some(dst) = bytes.get_mut(at + 4 * i..at + 4 * i + 4) {
                dst.copy_from_slice(&b);
            }
        };
        match (f.ty, v) {
            (ParamType::Float, ParamValue::Number(x)) => put(0, (*x as f32).to_le_bytes()),
            (ParamType::Int, ParamValue::Number(x)) => put(0, (*x as i32).to_le_bytes()),
            (ParamType::Enum, ParamValue::Number(x)) => put(0, (*x as u32).to_le_bytes()),
            (ParamType::Bool, ParamValue::Bool(b)) => put(0, u32::from(*b).to_le_bytes()),
            (ParamType::Color | ParamType::Vec2, ParamValue::Vector(xs)) => {
                let n = if f.ty == ParamType::Color { 4 } else { 2 };
                for k in 0..n {
                    let x = xs.get(k).copied().unwrap_or(1.0);
                    put(k, (x as f32).to_le_bytes());
                }
            }
            _ => {}
        }
    }
    bytes
}
