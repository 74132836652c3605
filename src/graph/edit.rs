//! Edits of a [`Graph`] as the editor makes them: each checks what it can before it changes
//! anything and says why it refuses, so a front end never leaves a half-made edit behind.

use super::group::Kinds;
use super::{Frame, Graph, Link, Node, ParamValue, SocketRef};
use crate::registry::{ParamError, SocketType};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

/// Why an edit is refused; the graph is as it was before it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EditError {
    #[error("unknown node kind `{kind}`")]
    UnknownKind { kind: String },
    #[error("node `{node}` does not exist")]
    UnknownNode { node: String },
    /// The node is in the graph, but its kind is not loaded.
    #[error("node `{node}` has an unknown kind `{kind}`")]
    NodeOfUnknownKind { node: String, kind: String },
    #[error("kind `{kind}` has no {} socket `{socket}`", if *.output { "output" } else { "input" })]
    UnknownSocket {
        node: String,
        kind: String,
        socket: String,
        output: bool,
    },
    #[error(
        "`{from}` is {from_type:?} but `{to}` takes {to_type:?}; sockets of different types are never converted"
    )]
    TypeMismatch {
        from: SocketRef,
        to: SocketRef,
        from_type: SocketType,
        to_type: SocketType,
    },
    #[error("`{from}` → `{to}`: a node cannot feed itself")]
    FeedsItself { from: SocketRef, to: SocketRef },
    #[error("`{from}` → `{to}` would make a cycle: `{}` already feeds `{}`", .to.node, .from.node)]
    Cycle { from: SocketRef, to: SocketRef },
    #[error("node `{node}`: kind `{kind}` has no parameter `{param}`")]
    UnknownParam {
        node: String,
        kind: String,
        param: String,
    },
    #[error("node `{node}`: parameter `{param}`: {source}")]
    BadParam {
        node: String,
        param: String,
        source: ParamError,
    },
    /// The text is not RON of [`Clipboard`]; `source` has the line and column.
    #[error("the clipboard does not hold Atelier nodes: {source}")]
    NotNodes { source: ron::error::SpannedError },
    #[error("the clipboard holds no nodes")]
    EmptyClipboard,
    #[error("select the nodes to group first")]
    NothingToGroup,
    #[error("node `{node}` is of kind `{kind}`, not a group")]
    NotAGroup { node: String, kind: String },
    /// The editor shows a library group's nodes but does not edit them.
    #[error(
        "`{group}` is a library group, shown read-only: edit its file in groups/ (every graph using it updates), or leave (Tab) and Ungroup it to edit a copy"
    )]
    ReadOnly { group: String },
}

/// For front ends that still report errors as text.
impl From<EditError> for String {
    fn from(e: EditError) -> String {
        e.to_string()
    }
}

/// A node id not yet in the graph: `base`, else `base_2`, `base_3`, …
pub fn unique_id(graph: &Graph, base: &str) -> String {
    let base: String = base
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    let base = if base.is_empty() {
        "node".to_string()
    } else {
        base
    };
    if !graph.nodes.contains_key(&base) {
        return base;
    }
    (2..)
        .map(|n| format!("{base}_{n}"))
        .find(|id| !graph.nodes.contains_key(id))
        .unwrap_or(base)
}

/// Adds a node of a known kind with its descriptor's defaults (parameters stay unset, so they
/// follow the descriptor). Returns its id.
pub fn add_node<'k>(
    graph: &mut Graph,
    kinds: impl Into<Kinds<'k>>,
    kind: &str,
    pos: (f32, f32),
) -> Result<String, EditError> {
    let known = kinds.into().with_inline(graph).get(kind).is_some();
    if !known {
        return Err(EditError::UnknownKind {
            kind: kind.to_string(),
        });
    }
    // A group node is named after its group (`stroke_flow`, not `group_stroke_flow`).
    let id = unique_id(graph, super::group::group_name(kind).unwrap_or(kind));
    let mut node = Node::new(kind);
    node.pos = pos;
    graph.nodes.insert(id.clone(), node);
    Ok(id)
}

/// Removes nodes with their links and the exposed parameters bound to them.
pub fn remove_nodes(graph: &mut Graph, ids: &[String]) {
    let gone: BTreeSet<&String> = ids.iter().collect();
    graph.nodes.retain(|id, _| !gone.contains(id));
    graph
        .links
        .retain(|l| !gone.contains(&l.from().node) && !gone.contains(&l.to().node));
    graph.exposed.retain(|_, e| !gone.contains(&e.node));
    for e in graph.exposed.values_mut() {
        e.also.retain(|a| {
            SocketRef::parse(a)
                .map(|r| !gone.contains(&r.node))
                .unwrap_or(true)
        });
    }
}

/// Why a link may not be made, or `Ok` when it may: both sockets exist, the types are the same,
/// and the link makes no cycle.
pub fn check_link<'k>(
    graph: &Graph,
    kinds: impl Into<Kinds<'k>>,
    from: &SocketRef,
    to: &SocketRef,
) -> Result<(), EditError> {
    let kinds = kinds.into();
    let from_type = socket_type(graph, kinds, from, true)?;
    let to_type = socket_type(graph, kinds, to, false)?;
    if from_type != to_type {
        return Err(EditError::TypeMismatch {
            from: from.clone(),
            to: to.clone(),
            from_type,
            to_type,
        });
    }
    if from.node == to.node {
        return Err(EditError::FeedsItself {
            from: from.clone(),
            to: to.clone(),
        });
    }
    // A cycle: `to`'s node already reaches `from`'s node downstream.
    let mut stack = vec![to.node.as_str()];
    let mut seen = BTreeSet::new();
    while let Some(n) = stack.pop() {
        if n == from.node {
            return Err(EditError::Cycle {
                from: from.clone(),
                to: to.clone(),
            });
        }
        if seen.insert(n) {
            stack.extend(
                graph
                    .links
                    .iter()
                    .filter(|l| l.from().node == n)
                    .map(|l| l.to().node.as_str()),
            );
        }
    }
    Ok(())
}

/// The type of an output (`output`) or input socket of a node in the graph.
fn socket_type(
    graph: &Graph,
    kinds: Kinds,
    r: &SocketRef,
    output: bool,
) -> Result<SocketType, EditError> {
    let node = graph
        .nodes
        .get(&r.node)
        .ok_or_else(|| EditError::UnknownNode {
            node: r.node.clone(),
        })?;
    let kind =
        kinds
            .with_inline(graph)
            .get(&node.kind)
            .ok_or_else(|| EditError::NodeOfUnknownKind {
                node: r.node.clone(),
                kind: node.kind.clone(),
            })?;
    let socket = if output {
        kind.desc.output(&r.socket)
    } else {
        kind.desc.input(&r.socket)
    };
    socket
        .map(|s| s.ty)
        .ok_or_else(|| EditError::UnknownSocket {
            node: r.node.clone(),
            kind: node.kind.clone(),
            socket: r.socket.clone(),
            output,
        })
}

/// Links `from` to `to`, replacing the link that fed `to` before (an input takes one link).
pub fn connect<'k>(
    graph: &mut Graph,
    kinds: impl Into<Kinds<'k>>,
    from: SocketRef,
    to: SocketRef,
) -> Result<(), EditError> {
    check_link(graph, kinds, &from, &to)?;
    graph.links.retain(|l| l.to() != &to);
    graph.connect(from, to);
    Ok(())
}

pub fn disconnect(graph: &mut Graph, from: &SocketRef, to: &SocketRef) {
    graph.links.retain(|l| !(l.from() == from && l.to() == to));
}

/// Sets a node parameter; a value equal to the descriptor default is removed from the file, so
/// the node follows the descriptor again.
pub fn set_param<'k>(
    graph: &mut Graph,
    kinds: impl Into<Kinds<'k>>,
    node: &str,
    param: &str,
    value: ParamValue,
) -> Result<(), EditError> {
    let kind_name = graph
        .nodes
        .get(node)
        .map(|n| n.kind.clone())
        .ok_or_else(|| EditError::UnknownNode {
            node: node.to_string(),
        })?;
    let desc = kinds
        .into()
        .with_inline(graph)
        .get(&kind_name)
        .and_then(|k| k.desc.param(param).cloned())
        .ok_or_else(|| EditError::UnknownParam {
            node: node.to_string(),
            kind: kind_name.clone(),
            param: param.to_string(),
        })?;
    let desc = &desc;
    let n = graph
        .nodes
        .get_mut(node)
        .ok_or_else(|| EditError::UnknownNode {
            node: node.to_string(),
        })?;
    crate::registry::validate_param(desc, &value).map_err(|source| EditError::BadParam {
        node: node.to_string(),
        param: param.to_string(),
        source,
    })?;
    if value == desc.default {
        n.params.remove(param);
    } else {
        n.params.insert(param.to_string(), value);
    }
    Ok(())
}

/// What the clipboard holds: nodes and the links among them, as RON text, so a selection can
/// be pasted into another window (or a text editor) and back.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "AtelierNodes", deny_unknown_fields)]
pub struct Clipboard {
    pub nodes: BTreeMap<String, Node>,
    #[serde(default)]
    pub links: Vec<Link>,
    /// The inline groups the nodes use (directly or through other groups), so a group node
    /// pasted into another graph brings its definition.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub groups: BTreeMap<String, super::Group>,
}

/// The selected nodes and the links between them as clipboard text (with the graph's own
/// inline groups).
pub fn copy(graph: &Graph, ids: &[String]) -> String {
    copy_with_groups(graph, &graph.groups, ids)
}

/// The inline groups of `groups` that `nodes` use, directly or through other groups.
fn groups_used(
    nodes: &BTreeMap<String, Node>,
    groups: &BTreeMap<String, super::Group>,
) -> BTreeMap<String, super::Group> {
    let mut used = BTreeMap::new();
    let mut todo: Vec<&Node> = nodes.values().collect();
    while let Some(n) = todo.pop() {
        let Some(name) = super::group::group_name(&n.kind) else {
            continue;
        };
        if used.contains_key(name) {
            continue;
        }
        if let Some(g) = groups.get(name) {
            used.insert(name.to_string(), g.clone());
            todo.extend(g.nodes.values());
        }
    }
    used
}

/// [`copy`] of nodes shown apart from the graph holding the groups (inside a group).
pub fn copy_with_groups(
    graph: &Graph,
    groups: &BTreeMap<String, super::Group>,
    ids: &[String],
) -> String {
    let chosen: BTreeSet<&String> = ids.iter().collect();
    let clip = Clipboard {
        nodes: graph
            .nodes
            .iter()
            .filter(|(id, _)| chosen.contains(id))
            .map(|(id, n)| (id.clone(), n.clone()))
            .collect(),
        links: graph
            .links
            .iter()
            .filter(|l| chosen.contains(&l.from().node) && chosen.contains(&l.to().node))
            .cloned()
            .collect(),
        groups: BTreeMap::new(),
    };
    let clip = Clipboard {
        groups: groups_used(&clip.nodes, groups),
        ..clip
    };
    // The struct name makes the text recognisable as Atelier nodes wherever it is pasted.
    ron::ser::to_string_pretty(&clip, ron::ser::PrettyConfig::default().struct_names(true))
        .unwrap_or_default()
}

/// Pastes clipboard text: every node gets a new id (the old id as the base) and moves by
/// `offset`; links among the pasted nodes follow them. Returns the new ids.
pub fn paste(graph: &mut Graph, text: &str, offset: (f32, f32)) -> Result<Vec<String>, EditError> {
    let mut groups = std::mem::take(&mut graph.groups);
    let pasted = paste_with_groups(graph, &mut groups, text, offset);
    graph.groups = groups;
    pasted
}

/// [`paste`] into nodes shown apart from the graph holding the groups (inside a group). The
/// clipboard's groups join `groups`: one already there and the same is shared, one of the
/// same name but different is added under a new name, and the pasted nodes use that.
pub fn paste_with_groups(
    graph: &mut Graph,
    groups: &mut BTreeMap<String, super::Group>,
    text: &str,
    offset: (f32, f32),
) -> Result<Vec<String>, EditError> {
    let clip: Clipboard =
        ron::from_str(text.trim()).map_err(|source| EditError::NotNodes { source })?;
    if clip.nodes.is_empty() {
        return Err(EditError::EmptyClipboard);
    }
    // Each clipboard group under the name it takes here, compared after the groups it uses
    // took theirs (one round per level of nesting).
    let rename_kinds = |group: &super::Group, names: &BTreeMap<String, String>| {
        let mut group = group.clone();
        for n in group.nodes.values_mut() {
            n.kind = renamed_kind(&n.kind, names);
        }
        group
    };
    let mut group_names: BTreeMap<String, String> =
        clip.groups.keys().map(|n| (n.clone(), n.clone())).collect();
    for _ in 0..=clip.groups.len() {
        let mut next = BTreeMap::new();
        for (name, group) in &clip.groups {
            let here = rename_kinds(group, &group_names);
            let free = |c: &String| groups.get(c).is_none_or(|g| *g == here);
            let chosen = std::iter::once(name.clone())
                .chain((2..).map(|n| format!("{name}_{n}")))
                .find(free)
                .unwrap_or_else(|| name.clone());
            next.insert(name.clone(), chosen);
        }
        if next == group_names {
            break;
        }
        group_names = next;
    }
    for (name, group) in &clip.groups {
        groups
            .entry(group_names[name].clone())
            .or_insert_with(|| rename_kinds(group, &group_names));
    }
    let mut renamed = BTreeMap::new();
    for (old, node) in clip.nodes {
        let id = unique_id(graph, &old);
        let mut node = node;
        node.kind = renamed_kind(&node.kind, &group_names);
        node.pos = (node.pos.0 + offset.0, node.pos.1 + offset.1);
        graph.nodes.insert(id.clone(), node);
        renamed.insert(old, id);
    }
    for Link(from, to) in clip.links {
        if let (Some(f), Some(t)) = (renamed.get(&from.node), renamed.get(&to.node)) {
            graph.connect(
                SocketRef::new(f.clone(), from.socket),
                SocketRef::new(t.clone(), to.socket),
            );
        }
    }
    Ok(renamed.into_values().collect())
}

/// A kind with its group renamed as `names` says (other kinds as they are).
fn renamed_kind(kind: &str, names: &BTreeMap<String, String>) -> String {
    match super::group::group_name(kind).and_then(|g| names.get(g)) {
        Some(name) => super::group::group_kind(name),
        None => kind.to_string(),
    }
}

/// A frame around the given nodes (or at `pos` when there are none), named and coloured.
/// Moves a frame and the nodes inside it (their top-left corner within the frame) by `delta`.
pub fn move_frame(graph: &mut Graph, frame: usize, delta: (f32, f32)) {
    let Some(f) = graph.frames.get(frame).cloned() else {
        return;
    };
    let inside = |p: (f32, f32)| {
        p.0 >= f.pos.0 && p.1 >= f.pos.1 && p.0 <= f.pos.0 + f.size.0 && p.1 <= f.pos.1 + f.size.1
    };
    for n in graph.nodes.values_mut() {
        if inside(n.pos) {
            n.pos = (n.pos.0 + delta.0, n.pos.1 + delta.1);
        }
    }
    if let Some(f) = graph.frames.get_mut(frame) {
        f.pos = (f.pos.0 + delta.0, f.pos.1 + delta.1);
    }
}

pub fn add_frame(graph: &mut Graph, name: &str, around: &[String], pos: (f32, f32)) -> usize {
    let points: Vec<(f32, f32)> = around
        .iter()
        .filter_map(|id| graph.nodes.get(id))
        .map(|n| n.pos)
        .collect();
    let (pos, size) = if points.is_empty() {
        (pos, (320.0, 200.0))
    } else {
        let min_x = points.iter().map(|p| p.0).fold(f32::INFINITY, f32::min);
        let min_y = points.iter().map(|p| p.1).fold(f32::INFINITY, f32::min);
        let max_x = points.iter().map(|p| p.0).fold(f32::NEG_INFINITY, f32::max);
        let max_y = points.iter().map(|p| p.1).fold(f32::NEG_INFINITY, f32::max);
        // Node positions are top-left corners; leave room for a node's body.
        (
            (min_x - 30.0, min_y - 50.0),
            (max_x - min_x + 260.0, max_y - min_y + 220.0),
        )
    };
    const COLOURS: [(u8, u8, u8); 5] = [
        (70, 110, 160),
        (150, 100, 60),
        (80, 140, 90),
        (140, 80, 130),
        (130, 130, 70),
    ];
    graph.frames.push(Frame {
        name: name.to_string(),
        color: COLOURS[graph.frames.len() % COLOURS.len()],
        pos,
        size,
    });
    graph.frames.len() - 1
}

/// Lays the nodes out in layers by their distance from the sources, in one band (see
/// [`super::layout::arrange_in`], which also wraps the layers to fit a view).
pub fn arrange(graph: &mut Graph) {
    super::layout::arrange_in(graph, f32::INFINITY);
}
