//! Making a group of nodes and taking a group node apart again, as the editor's Group and
//! Ungroup do. Both keep what renders exactly as it was: the links that crossed the
//! selection become the group's sockets, the graph's exposed parameters bound to nodes inside
//! become the group's parameters, and ungrouping undoes both.

use super::edit::EditError;
use super::group::{Group, GroupLibrary, GroupParam, group_kind, group_name};
use super::{Graph, Link, SocketRef};
use std::collections::{BTreeMap, BTreeSet};

/// What [`make_group`] made.
#[derive(Debug, Clone, PartialEq)]
pub struct Grouped {
    /// The id of the group node that replaced the selection.
    pub node: String,
    /// The name of the new inline group.
    pub group: String,
}

fn unique(base: &str, taken: impl Fn(&str) -> bool) -> String {
    if !taken(base) {
        return base.to_string();
    }
    (2..)
        .map(|n| format!("{base}_{n}"))
        .find(|c| !taken(c))
        .unwrap_or_else(|| base.to_string())
}

/// Replaces the nodes `ids` of `graph` by one node of a new inline group (added to `groups`,
/// named after `name` and unique among `groups` and `library`). Links into the selection
/// become inputs (one per outside source, named after the first socket it feeds), links out
/// of it outputs (one per inside source); exposed parameters bound inside become group
/// parameters the exposed parameters are bound to instead.
pub fn make_group(
    graph: &mut Graph,
    groups: &mut BTreeMap<String, Group>,
    library: &GroupLibrary,
    ids: &[String],
    name: &str,
) -> Result<Grouped, EditError> {
    let chosen: BTreeSet<&str> = ids.iter().map(String::as_str).collect();
    if chosen.is_empty() {
        return Err(EditError::NothingToGroup);
    }
    for id in &chosen {
        if !graph.nodes.contains_key(*id) {
            return Err(EditError::UnknownNode {
                node: id.to_string(),
            });
        }
    }
    let group_name = unique(name, |n| groups.contains_key(n) || library.get(n).is_some());
    let mut group = Group {
        format: 0,
        name: String::new(),
        doc: String::new(),
        inputs: BTreeMap::new(),
        outputs: BTreeMap::new(),
        params: BTreeMap::new(),
        nodes: graph
            .nodes
            .iter()
            .filter(|(id, _)| chosen.contains(id.as_str()))
            .map(|(id, n)| (id.clone(), n.clone()))
            .collect(),
        links: Vec::new(),
    };
    let inside = |r: &SocketRef| chosen.contains(r.node.as_str());
    let node_id = unique(&group_name, |n| {
        graph.nodes.contains_key(n) && !chosen.contains(n)
    });
    // Outside source → the input standing for it; inside source → the output carrying it.
    let mut input_of: BTreeMap<SocketRef, String> = BTreeMap::new();
    let mut output_of: BTreeMap<SocketRef, String> = BTreeMap::new();
    let mut outer_links = Vec::new();
    for Link(from, to) in &graph.links {
        match (inside(from), inside(to)) {
            (true, true) => group.links.push(Link(from.clone(), to.clone())),
            (false, true) => {
                let input = match input_of.get(from) {
                    Some(i) => i.clone(),
                    None => {
                        let i = unique(&to.socket, |n| group.inputs.contains_key(n));
                        input_of.insert(from.clone(), i.clone());
                        outer_links.push(Link(from.clone(), SocketRef::new(&node_id, &i)));
                        i
                    }
                };
                group.inputs.entry(input).or_default().push(to.clone());
            }
            (true, false) => {
                let output = match output_of.get(from) {
                    Some(o) => o.clone(),
                    None => {
                        let o = unique(&from.socket, |n| group.outputs.contains_key(n));
                        output_of.insert(from.clone(), o.clone());
                        group.outputs.insert(o.clone(), from.clone());
                        o
                    }
                };
                outer_links.push(Link(SocketRef::new(&node_id, &output), to.clone()));
            }
            (false, false) => outer_links.push(Link(from.clone(), to.clone())),
        }
    }
    rebind_exposed(graph, &chosen, &node_id, &mut group);
    // The group node sits where the selection's top-left node was.
    let pos = group
        .nodes
        .values()
        .map(|n| n.pos)
        .fold((f32::INFINITY, f32::INFINITY), |a, p| {
            (a.0.min(p.0), a.1.min(p.1))
        });
    graph.nodes.retain(|id, _| !chosen.contains(id.as_str()));
    let mut node = super::Node::new(group_kind(&group_name));
    node.pos = pos;
    graph.nodes.insert(node_id.clone(), node);
    graph.links = outer_links;
    graph.links.sort();
    graph.links.dedup();
    group.links.sort();
    groups.insert(group_name.clone(), group);
    Ok(Grouped {
        node: node_id,
        group: group_name,
    })
}

/// Replaces group node `id` by the group's nodes (ids kept where free, else numbered), with
/// the node's parameter values set on the nodes they are bound to and every link and exposed
/// parameter through the group node joined to what it stood for. Returns the new ids. The
/// group itself stays (other nodes may use it).
pub fn ungroup(
    graph: &mut Graph,
    groups: &BTreeMap<String, Group>,
    library: &GroupLibrary,
    id: &str,
) -> Result<Vec<String>, EditError> {
    let node = graph
        .nodes
        .get(id)
        .cloned()
        .ok_or_else(|| EditError::UnknownNode {
            node: id.to_string(),
        })?;
    let Some(name) = group_name(&node.kind) else {
        return Err(EditError::NotAGroup {
            node: id.to_string(),
            kind: node.kind.clone(),
        });
    };
    let group = groups
        .get(name)
        .or_else(|| library.get(name).map(|g| &g.group))
        .cloned()
        .ok_or_else(|| EditError::UnknownKind {
            kind: node.kind.clone(),
        })?;
    let mut body = group.nodes.clone();
    for (param, value) in &node.params {
        let Some(bound) = group.params.get(param) else {
            return Err(EditError::UnknownParam {
                node: id.to_string(),
                kind: node.kind.clone(),
                param: param.clone(),
            });
        };
        let mut targets = vec![(bound.node.as_str(), bound.param.as_str())];
        targets.extend(bound.also.iter().filter_map(|a| a.rsplit_once('.')));
        for (n, p) in targets {
            if let Some(inner) = body.get_mut(n) {
                inner.params.insert(p.to_string(), value.clone());
            }
        }
    }
    // New ids: the inner ones where free (the group node's own id is freed).
    let mut renamed: BTreeMap<String, String> = BTreeMap::new();
    let mut taken: BTreeSet<String> = graph.nodes.keys().filter(|k| *k != id).cloned().collect();
    for inner in body.keys() {
        let new = unique(inner, |c| taken.contains(c));
        taken.insert(new.clone());
        renamed.insert(inner.clone(), new);
    }
    let rename = |r: &SocketRef| SocketRef::new(renamed[&r.node].clone(), &r.socket);
    // The body's top-left corner goes where the group node was.
    let corner = body
        .values()
        .map(|n| n.pos)
        .fold((f32::INFINITY, f32::INFINITY), |a, p| {
            (a.0.min(p.0), a.1.min(p.1))
        });
    let shift = if corner.0.is_finite() {
        (node.pos.0 - corner.0, node.pos.1 - corner.1)
    } else {
        (0.0, 0.0)
    };
    let mut links = Vec::new();
    for Link(from, to) in &graph.links {
        match (from.node == id, to.node == id) {
            (false, false) => links.push(Link(from.clone(), to.clone())),
            (false, true) => {
                for t in group.inputs.get(&to.socket).into_iter().flatten() {
                    if renamed.contains_key(&t.node) {
                        links.push(Link(from.clone(), rename(t)));
                    }
                }
            }
            (true, false) => {
                if let Some(s) = group.outputs.get(&from.socket)
                    && renamed.contains_key(&s.node)
                {
                    links.push(Link(rename(s), to.clone()));
                }
            }
            (true, true) => {}
        }
    }
    for Link(from, to) in &group.links {
        if renamed.contains_key(&from.node) && renamed.contains_key(&to.node) {
            links.push(Link(rename(from), rename(to)));
        }
    }
    unbind_exposed(graph, id, &group, &renamed);
    graph.nodes.remove(id);
    for (inner, mut n) in body {
        n.pos = (n.pos.0 + shift.0, n.pos.1 + shift.1);
        if node.muted {
            n.muted = true;
        }
        graph.nodes.insert(renamed[&inner].clone(), n);
    }
    graph.links = links;
    graph.links.sort();
    graph.links.dedup();
    Ok(renamed.into_values().collect())
}

/// The graph's exposed parameters bound to nodes of the selection: each target becomes a
/// parameter of the group, and the exposed parameter binds to the group node's instead.
fn rebind_exposed(graph: &mut Graph, chosen: &BTreeSet<&str>, node_id: &str, group: &mut Group) {
    let param_for = |node: &str, param: &str, group: &mut Group| -> String {
        if let Some((name, _)) = group
            .params
            .iter()
            .find(|(_, p)| p.node == node && p.param == param)
        {
            return name.clone();
        }
        let name = unique(param, |n| group.params.contains_key(n));
        let name = if name == param {
            name
        } else {
            unique(&format!("{node}_{param}"), |n| group.params.contains_key(n))
        };
        group.params.insert(
            name.clone(),
            GroupParam {
                node: node.to_string(),
                param: param.to_string(),
                also: Vec::new(),
            },
        );
        name
    };
    for e in graph.exposed.values_mut() {
        if chosen.contains(e.node.as_str()) {
            e.param = param_for(&e.node, &e.param, group);
            e.node = node_id.to_string();
        }
        for also in &mut e.also {
            if let Some((node, param)) = also.rsplit_once('.')
                && chosen.contains(node)
            {
                let p = param_for(node, param, group);
                *also = format!("{node_id}.{p}");
            }
        }
    }
}

/// Exposed parameters bound to group node `id`'s parameters: bound to what those are bound to
/// inside (the nodes by their new ids).
fn unbind_exposed(graph: &mut Graph, id: &str, group: &Group, renamed: &BTreeMap<String, String>) {
    let through = |param: &str| -> Vec<String> {
        group
            .params
            .get(param)
            .map(|b| {
                let mut t = vec![(b.node.clone(), b.param.clone())];
                t.extend(
                    b.also
                        .iter()
                        .filter_map(|a| a.rsplit_once('.'))
                        .map(|(n, p)| (n.to_string(), p.to_string())),
                );
                t.into_iter()
                    .filter_map(|(n, p)| renamed.get(&n).map(|r| format!("{r}.{p}")))
                    .collect()
            })
            .unwrap_or_default()
    };
    for e in graph.exposed.values_mut() {
        let mut also = Vec::new();
        for a in &e.also {
            match a.rsplit_once('.') {
                Some((n, p)) if n == id => also.extend(through(p)),
                _ => also.push(a.clone()),
            }
        }
        if e.node == id {
            let mut targets = through(&e.param).into_iter();
            if let Some((n, p)) = targets.next().as_deref().and_then(|t| t.rsplit_once('.')) {
                e.node = n.to_string();
                e.param = p.to_string();
            }
            also.extend(targets);
        }
        e.also = also;
    }
}

/// Whether any node of the graph or of its inline groups uses group `name`.
pub fn group_in_use(graph: &Graph, groups: &BTreeMap<String, Group>, name: &str) -> bool {
    let kind = group_kind(name);
    graph.nodes.values().any(|n| n.kind == kind)
        || groups
            .values()
            .any(|g| g.nodes.values().any(|n| n.kind == kind))
}
