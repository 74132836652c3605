//! Stages 1 and 2: every node's kind and parameter values (its own, the graph's exposed
//! parameters, the tier's overrides), whether it is passed through (muted or identity), and
//! every link checked against the sockets and types of the kinds at both ends.

use super::{CompileError, Request, Tier};
use crate::graph::{Graph, ParamValue, SocketRef};
use crate::registry::{NodeKind, Registry, SocketDesc};
use std::collections::{BTreeMap, HashMap};

/// A node whose kind is known, with its parameters resolved.
pub(super) struct NodeInfo<'g> {
    pub id: &'g str,
    pub kind: &'g NodeKind,
    pub params: BTreeMap<String, ParamValue>,
    /// The link into each input socket (descriptor order).
    pub inputs: Vec<Option<&'g SocketRef>>,
    /// Muted or identity: passes inputs through.
    pub bypass_reason: Option<String>,
}

impl<'g> NodeInfo<'g> {
    /// The output feeding an input socket.
    pub fn link_into(&self, input: &str) -> Option<&'g SocketRef> {
        let k = self.kind.desc.inputs.iter().position(|s| s.name == input)?;
        self.inputs[k]
    }
}

/// The graph's nodes by index (ids in sorted order); `None` where the kind is unknown.
pub(super) struct Resolved<'g> {
    pub ids: Vec<&'g str>,
    pub index: HashMap<&'g str, usize>,
    pub nodes: Vec<Option<NodeInfo<'g>>>,
}

/// Every node resolved, after stages 1 and 2 found no error.
pub(super) struct Active<'g> {
    pub index: HashMap<&'g str, usize>,
    pub nodes: Vec<NodeInfo<'g>>,
}

impl<'g> Resolved<'g> {
    /// The resolved nodes, or `None` while a kind is unknown.
    pub fn into_active(self) -> Option<Active<'g>> {
        let nodes: Option<Vec<NodeInfo>> = self.nodes.into_iter().collect();
        Some(Active {
            index: self.index,
            nodes: nodes?,
        })
    }
}

pub(super) fn names(sockets: &[SocketDesc]) -> Vec<String> {
    sockets.iter().map(|s| s.name.clone()).collect()
}

/// Stage 1: each node's kind, its descriptor's defaults and the node's own values.
pub(super) fn kinds<'g>(
    graph: &'g Graph,
    registry: &'g Registry,
    errors: &mut Vec<CompileError>,
) -> Resolved<'g> {
    let ids: Vec<&str> = graph.nodes.keys().map(String::as_str).collect();
    let index: HashMap<&str, usize> = ids.iter().enumerate().map(|(i, id)| (*id, i)).collect();
    let mut nodes = Vec::with_capacity(ids.len());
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
            nodes.push(None);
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
                        why: why.to_string(),
                    }),
                },
            }
        }
        nodes.push(Some(NodeInfo {
            id,
            kind,
            params,
            inputs: vec![None; kind.desc.inputs.len()],
            bypass_reason: None,
        }));
    }
    Resolved { ids, index, nodes }
}

/// Exposed parameters override node values (the bound parameter and every `also` target);
/// the request may set only parameters the graph exposes.
pub(super) fn exposed(
    graph: &Graph,
    request: &Request,
    resolved: &mut Resolved,
    errors: &mut Vec<CompileError>,
) {
    for (name, exposed) in &graph.exposed {
        // The default is checked even when the request replaces it: the editor shows it, and a
        // graph must not carry a value no render could use.
        let mut values = vec![("the default", &exposed.default)];
        if let Some(v) = request.exposed.get(name) {
            values.push(("as requested", v));
        }
        let mut targets = vec![(exposed.node.as_str(), exposed.param.as_str())];
        for extra in &exposed.also {
            // The last dot, as links split `node.socket`: a node id may hold dots.
            match extra.rsplit_once('.') {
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
            let Some(&i) = resolved.index.get(node) else {
                errors.push(CompileError::Exposed {
                    name: name.clone(),
                    why: format!("names node `{node}`, which is not in the graph"),
                });
                continue;
            };
            let Some(info) = resolved.nodes[i].as_mut() else {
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
                Some(p) => {
                    for (source, value) in &values {
                        match crate::registry::validate_param(p, value) {
                            Ok(()) => {
                                info.params.insert(param.to_string(), (*value).clone());
                            }
                            Err(why) => errors.push(CompileError::Exposed {
                                name: name.clone(),
                                why: format!("{why} ({source}, for `{node}.{param}`)"),
                            }),
                        }
                    }
                }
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
}

/// The tier's parameter overrides, subnormal values flushed to zero (as the GPU reads them),
/// then bypass: a muted node, or one whose identity condition holds on its final values,
/// passes its inputs through.
pub(super) fn tiers_and_bypass(graph: &Graph, tier: Tier, resolved: &mut Resolved) {
    for (info, node) in resolved.nodes.iter_mut().zip(graph.nodes.values()) {
        let Some(info) = info.as_mut() else { continue };
        if let Some(o) = info.kind.desc.tiers.get(&tier) {
            for (k, v) in &o.params {
                info.params.insert(k.clone(), v.clone());
            }
        }
        for v in info.params.values_mut() {
            *v = v.flushed();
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
}

/// Stage 2: each link's endpoints exist and their types agree; each input takes one link.
/// Returns the successors of every node, once per link (the whole graph, for stage 4).
pub(super) fn links<'g>(
    graph: &'g Graph,
    resolved: &mut Resolved<'g>,
    errors: &mut Vec<CompileError>,
) -> Vec<Vec<usize>> {
    let mut successors: Vec<Vec<usize>> = vec![Vec::new(); resolved.ids.len()];
    for link in &graph.links {
        let (from, to) = (link.from(), link.to());
        let index = &resolved.index;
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
        let (Some(f), Some(t)) = (resolved.nodes[fi].as_ref(), resolved.nodes[ti].as_ref()) else {
            continue;
        };
        if !link_types_agree(f, t, from, to, errors) {
            continue;
        }
        let k = t.kind.desc.inputs.iter().position(|s| s.name == to.socket);
        if let (Some(t), Some(k)) = (resolved.nodes[ti].as_mut(), k)
            && let Some(previous) = t.inputs[k].replace(from)
        {
            errors.push(CompileError::InputTwice {
                input: to.to_string(),
                first: previous.to_string(),
                second: from.to_string(),
            });
        }
        successors[fi].push(ti);
    }
    successors
}

/// Both sockets of a link exist and carry the same type; else the errors say which not.
fn link_types_agree(
    f: &NodeInfo,
    t: &NodeInfo,
    from: &SocketRef,
    to: &SocketRef,
    errors: &mut Vec<CompileError>,
) -> bool {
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
        return false;
    };
    if out.ty != inp.ty {
        errors.push(CompileError::TypeMismatch {
            from: from.to_string(),
            from_type: out.ty,
            to: to.to_string(),
            to_type: inp.ty,
        });
        return false;
    }
    true
}
