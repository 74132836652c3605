//! Groups → one flat graph: each group node is replaced by the group's nodes, with ids that
//! are paths (`edge_chain/darken`), links through its sockets joined end to end, its
//! parameter values set on the nodes they are bound to, and the graph's exposed parameters
//! that name a group parameter bound to what it names inside. What comes out is an ordinary
//! graph, so culling, pooling, tiers, pass-through and the plan work exactly as for a graph
//! built flat by hand.

use super::group::{GroupScope, GroupSource, MAX_DEPTH, group_name};
use super::{Exposed, Graph, GroupLibrary, Link, Node, SocketRef};
use std::collections::BTreeMap;

/// Flattened nodes past this many mean groups nested into an explosion, not a pipeline.
pub const MAX_FLAT_NODES: usize = 1_000_000;

/// Why a graph's groups cannot be flattened. Each names the group node (by its path), the
/// group and, where it matters, the file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GroupError {
    #[error(
        "node `{node}`: unknown group `{group}` ({})",
        why.as_deref().unwrap_or("neither inline in the graph nor in the project's groups/")
    )]
    UnknownGroup {
        node: String,
        group: String,
        /// Why the library file of that name did not load, if one did not.
        why: Option<String>,
    },
    #[error("node `{node}`: group `{group}` uses itself: {}", chain.join(" → "))]
    Recursion {
        node: String,
        group: String,
        chain: Vec<String>,
    },
    #[error(
        "`{node}.{socket}`: group `{group}` ({source_text}) has no {direction} `{socket}`; it has [{}]",
        available.join(", ")
    )]
    NoSocket {
        node: String,
        group: String,
        source_text: String,
        socket: String,
        direction: &'static str,
        available: Vec<String>,
    },
    #[error(
        "node `{node}`: group `{group}` ({source_text}) has no parameter `{param}`; it has [{}]",
        available.join(", ")
    )]
    NoParam {
        node: String,
        group: String,
        source_text: String,
        param: String,
        available: Vec<String>,
    },
    #[error("node `{node}`: group `{group}` ({source_text}): {why}")]
    Interface {
        node: String,
        group: String,
        source_text: String,
        why: String,
    },
    #[error("node id `{node}`: `/` is reserved for the paths of nodes inside groups")]
    ReservedId { node: String },
    #[error(
        "the groups flatten to more than {MAX_FLAT_NODES} nodes (group node `{node}`); nest fewer"
    )]
    TooLarge { node: String },
}

impl GroupError {
    /// The node (a path for nodes inside groups) the error is about.
    pub fn node(&self) -> &str {
        match self {
            GroupError::UnknownGroup { node, .. }
            | GroupError::Recursion { node, .. }
            | GroupError::NoSocket { node, .. }
            | GroupError::NoParam { node, .. }
            | GroupError::Interface { node, .. }
            | GroupError::ReservedId { node }
            | GroupError::TooLarge { node } => node,
        }
    }
}

/// The sockets of one expanded group node, as flat sockets.
#[derive(Debug, Clone, Default)]
struct Ports {
    inputs: BTreeMap<String, Vec<SocketRef>>,
    outputs: BTreeMap<String, SocketRef>,
}

/// A graph with its groups flattened, and what is needed to map names back.
#[derive(Debug, Clone)]
pub struct Flat {
    pub graph: Graph,
    /// Each expanded group node, by path, with its group and where that came from.
    pub groups: BTreeMap<String, (String, GroupSource)>,
    ports: BTreeMap<String, Ports>,
}

impl Flat {
    /// The flat socket a group node's output stands for (`edge_chain.color` →
    /// `edge_chain/gaps.color`); `None` for a socket that is not a group output.
    pub fn output(&self, r: &SocketRef) -> Option<SocketRef> {
        let mut r = self.ports.get(&r.node)?.outputs.get(&r.socket)?.clone();
        // An output may carry a nested group's output; those are resolved when expanded,
        // but keep following in case a path still names a group node.
        for _ in 0..MAX_DEPTH {
            match self
                .ports
                .get(&r.node)
                .and_then(|p| p.outputs.get(&r.socket))
            {
                Some(next) => r = next.clone(),
                None => break,
            }
        }
        Some(r)
    }

    /// The innermost expanded group a flat node id lies in: its path, group name and source.
    pub fn origin(&self, node: &str) -> Option<(&str, &str, &GroupSource)> {
        let mut best: Option<(&str, &str, &GroupSource)> = None;
        for (path, (group, source)) in &self.groups {
            let inside = node
                .strip_prefix(path.as_str())
                .is_some_and(|rest| rest.starts_with('/'));
            if inside && best.is_none_or(|(p, _, _)| p.len() < path.len()) {
                best = Some((path, group, source));
            }
        }
        best
    }

    /// Whether any group was expanded.
    pub fn has_groups(&self) -> bool {
        !self.groups.is_empty()
    }
}

struct Cx<'a> {
    scope: GroupScope<'a>,
    nodes: BTreeMap<String, Node>,
    links: Vec<Link>,
    groups: BTreeMap<String, (String, GroupSource)>,
    ports: BTreeMap<String, Ports>,
    errors: Vec<GroupError>,
}

/// Flattens a graph's groups (inline ones and the library's). A graph without group nodes
/// comes back as it is.
pub fn flatten(graph: &Graph, library: &GroupLibrary) -> Result<Flat, Vec<GroupError>> {
    let uses_groups = graph.nodes.values().any(|n| group_name(&n.kind).is_some());
    if !uses_groups {
        let mut flat = graph.clone();
        flat.groups.clear();
        return Ok(Flat {
            graph: flat,
            groups: BTreeMap::new(),
            ports: BTreeMap::new(),
        });
    }
    let mut cx = Cx {
        scope: GroupScope::new(graph, library),
        nodes: BTreeMap::new(),
        links: Vec::new(),
        groups: BTreeMap::new(),
        ports: BTreeMap::new(),
        errors: Vec::new(),
    };
    let root = expand(
        &graph.nodes,
        &graph.links,
        "",
        &GroupSource::Inline,
        &mut Vec::new(),
        &mut cx,
    );
    let _ = root;
    let mut exposed = BTreeMap::new();
    let inline = GroupSource::Inline;
    for (name, e) in &graph.exposed {
        let mut targets = Vec::new();
        let mut wanted = vec![(e.node.as_str(), e.param.as_str())];
        for extra in &e.also {
            match extra.rsplit_once('.') {
                Some(target) => wanted.push(target),
                // Left for the compiler, which names the malformed entry.
                None => targets.push(extra.clone()),
            }
        }
        let mut mapped = Vec::new();
        for (node, param) in wanted {
            match bound_params(&graph.nodes, "", node, param, &inline, &cx, 0) {
                Ok(t) => mapped.extend(t),
                Err(err) => cx.errors.push(*err),
            }
        }
        mapped.extend(targets);
        let targets = mapped;
        let mut targets = targets.into_iter();
        let first = targets.next().unwrap_or_default();
        let (node, param) = first
            .rsplit_once('.')
            .map(|(n, p)| (n.to_string(), p.to_string()))
            .unwrap_or((e.node.clone(), e.param.clone()));
        exposed.insert(
            name.clone(),
            Exposed {
                node,
                param,
                also: targets.collect(),
                default: e.default.clone(),
                range: e.range,
            },
        );
    }
    if !cx.errors.is_empty() {
        return Err(cx.errors);
    }
    let mut flat = Graph::new(graph.name.clone());
    flat.format = graph.format;
    flat.scene = graph.scene.clone();
    flat.frames = graph.frames.clone();
    flat.exposed = exposed;
    flat.nodes = cx.nodes;
    flat.links = cx.links;
    flat.links.sort();
    flat.links.dedup();
    Ok(Flat {
        graph: flat,
        groups: cx.groups,
        ports: cx.ports,
    })
}

/// Expands one body (the graph's, or a group's) into `cx`; returns the ports of its group
/// nodes by their ids in the body.
fn expand(
    nodes: &BTreeMap<String, Node>,
    links: &[Link],
    prefix: &str,
    source: &GroupSource,
    chain: &mut Vec<String>,
    cx: &mut Cx,
) -> BTreeMap<String, Ports> {
    let mut ports: BTreeMap<String, Ports> = BTreeMap::new();
    for (id, node) in nodes {
        let path = format!("{prefix}{id}");
        if id.contains('/') {
            cx.errors.push(GroupError::ReservedId { node: path });
            continue;
        }
        if cx.nodes.len() >= MAX_FLAT_NODES {
            cx.errors.push(GroupError::TooLarge { node: path });
            return ports;
        }
        let Some(name) = group_name(&node.kind) else {
            cx.nodes.insert(path, node.clone());
            continue;
        };
        if let Some(own) = expand_group_node(node, name, &path, source, chain, cx) {
            cx.ports.insert(path, own.clone());
            ports.insert(id.clone(), own);
        }
    }
    join_links(nodes, links, prefix, source, &ports, cx);
    ports
}

/// Expands one group node (at `path`) into `cx`: its body with the node's values on the
/// parameters they are bound to; returns its sockets as flat sockets (`None`: it could not be
/// expanded, and `cx` says why).
fn expand_group_node(
    node: &Node,
    name: &str,
    path: &str,
    source: &GroupSource,
    chain: &mut Vec<String>,
    cx: &mut Cx,
) -> Option<Ports> {
    let path = path.to_string();
    let Some((group, group_source)) = cx.scope.find(name, source) else {
        cx.errors.push(GroupError::UnknownGroup {
            node: path,
            group: name.to_string(),
            why: cx
                .scope
                .library
                .failure(name)
                .map(|w| format!("its file failed to load: {w}")),
        });
        return None;
    };
    if chain.iter().any(|c| c == name) || chain.len() >= MAX_DEPTH {
        let mut walk = chain.clone();
        walk.push(name.to_string());
        cx.errors.push(GroupError::Recursion {
            node: path,
            group: name.to_string(),
            chain: walk,
        });
        return None;
    }
    let interface_error = |why: String| GroupError::Interface {
        node: path.clone(),
        group: name.to_string(),
        source_text: group_source.to_string(),
        why,
    };
    // The group node's values go onto the nodes its parameters are bound to.
    let mut body = group.nodes.clone();
    for (param, value) in &node.params {
        let Some(bound) = group.params.get(param) else {
            cx.errors.push(GroupError::NoParam {
                node: path.clone(),
                group: name.to_string(),
                source_text: group_source.to_string(),
                param: param.clone(),
                available: group.params.keys().cloned().collect(),
            });
            continue;
        };
        let mut targets = vec![(bound.node.as_str(), bound.param.as_str())];
        targets.extend(bound.also.iter().filter_map(|a| a.rsplit_once('.')));
        for (n, p) in targets {
            match body.get_mut(n) {
                Some(inner) => {
                    inner.params.insert(p.to_string(), value.clone());
                }
                None => cx.errors.push(interface_error(format!(
                    "parameter `{param}` is bound to `{n}.{p}`, and the group has no node `{n}`"
                ))),
            }
        }
    }
    if node.muted {
        for inner in body.values_mut() {
            inner.muted = true;
        }
    }
    cx.groups
        .insert(path.clone(), (name.to_string(), group_source.clone()));
    chain.push(name.to_string());
    let inner = expand(
        &body,
        &group.links,
        &format!("{path}/"),
        &group_source,
        chain,
        cx,
    );
    chain.pop();
    let mut own = Ports::default();
    for (input, targets) in &group.inputs {
        let mut flat = Vec::new();
        for t in targets {
            if !body.contains_key(&t.node) {
                cx.errors.push(interface_error(format!(
                    "input `{input}` feeds `{t}`, and the group has no node `{}`",
                    t.node
                )));
                continue;
            }
            match inner.get(&t.node) {
                Some(p) => match p.inputs.get(&t.socket) {
                    Some(fs) => flat.extend(fs.iter().cloned()),
                    None => cx.errors.push(interface_error(format!(
                        "input `{input}` feeds `{t}`, a group node without input `{}`",
                        t.socket
                    ))),
                },
                None => flat.push(SocketRef::new(format!("{path}/{}", t.node), &t.socket)),
            }
        }
        own.inputs.insert(input.clone(), flat);
    }
    for (output, from) in &group.outputs {
        if !body.contains_key(&from.node) {
            cx.errors.push(interface_error(format!(
                "output `{output}` carries `{from}`, and the group has no node `{}`",
                from.node
            )));
            continue;
        }
        let flat = match inner.get(&from.node) {
            Some(p) => match p.outputs.get(&from.socket) {
                Some(s) => s.clone(),
                None => {
                    cx.errors.push(interface_error(format!(
                        "output `{output}` carries `{from}`, a group node without output `{}`",
                        from.socket
                    )));
                    continue;
                }
            },
            None => SocketRef::new(format!("{path}/{}", from.node), &from.socket),
        };
        own.outputs.insert(output.clone(), flat);
    }
    Some(own)
}

/// The links of a body, joined through the sockets of its group nodes.
fn join_links(
    nodes: &BTreeMap<String, Node>,
    links: &[Link],
    prefix: &str,
    source: &GroupSource,
    ports: &BTreeMap<String, Ports>,
    cx: &mut Cx,
) {
    for link in links {
        let (from, to) = (link.from(), link.to());
        let flat_from = match ports.get(&from.node) {
            Some(p) => match p.outputs.get(&from.socket) {
                Some(s) => s.clone(),
                None => {
                    cx.errors
                        .push(no_socket(cx, nodes, prefix, source, from, "output", p));
                    continue;
                }
            },
            None => SocketRef::new(format!("{prefix}{}", from.node), &from.socket),
        };
        let flat_to = match ports.get(&to.node) {
            Some(p) => match p.inputs.get(&to.socket) {
                Some(list) => list.clone(),
                None => {
                    cx.errors
                        .push(no_socket(cx, nodes, prefix, source, to, "input", p));
                    continue;
                }
            },
            None => vec![SocketRef::new(format!("{prefix}{}", to.node), &to.socket)],
        };
        for t in flat_to {
            cx.links.push(Link(flat_from.clone(), t));
        }
    }
}

fn no_socket(
    cx: &Cx,
    nodes: &BTreeMap<String, Node>,
    prefix: &str,
    source: &GroupSource,
    r: &SocketRef,
    direction: &'static str,
    ports: &Ports,
) -> GroupError {
    let group = nodes
        .get(&r.node)
        .and_then(|n| group_name(&n.kind))
        .unwrap_or_default()
        .to_string();
    let source_text = cx
        .scope
        .find(&group, source)
        .map(|(_, s)| s.to_string())
        .unwrap_or_default();
    let available = if direction == "input" {
        ports.inputs.keys().cloned().collect()
    } else {
        ports.outputs.keys().cloned().collect()
    };
    GroupError::NoSocket {
        node: format!("{prefix}{}", r.node),
        group,
        source_text,
        socket: r.socket.clone(),
        direction,
        available,
    }
}

/// The flat `node.param` targets a parameter of a node of a body stands for: itself, or for
/// a group node's parameter, what that parameter is bound to inside (followed down). A node
/// that does not exist is left for the compiler to name.
fn bound_params(
    nodes: &BTreeMap<String, Node>,
    prefix: &str,
    node: &str,
    param: &str,
    source: &GroupSource,
    cx: &Cx,
    depth: usize,
) -> Result<Vec<String>, Box<GroupError>> {
    let itself = || vec![format!("{prefix}{node}.{param}")];
    let Some(n) = nodes.get(node) else {
        return Ok(itself());
    };
    let Some(name) = group_name(&n.kind) else {
        return Ok(itself());
    };
    // An unknown group or a recursion is reported by the expansion.
    let Some((group, group_source)) = cx.scope.find(name, source) else {
        return Ok(itself());
    };
    if depth >= MAX_DEPTH {
        return Ok(itself());
    }
    let Some(bound) = group.params.get(param) else {
        return Err(Box::new(GroupError::NoParam {
            node: format!("{prefix}{node}"),
            group: name.to_string(),
            source_text: group_source.to_string(),
            param: param.to_string(),
            available: group.params.keys().cloned().collect(),
        }));
    };
    let mut out = Vec::new();
    let mut targets = vec![(bound.node.as_str(), bound.param.as_str())];
    targets.extend(bound.also.iter().filter_map(|a| a.rsplit_once('.')));
    let inner_prefix = format!("{prefix}{node}/");
    for (n, p) in targets {
        out.extend(bound_params(
            &group.nodes,
            &inner_prefix,
            n,
            p,
            &group_source,
            cx,
            depth + 1,
        )?);
    }
    Ok(out)
}
