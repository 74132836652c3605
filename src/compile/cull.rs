//! Stage 3: what the request asks for and what it needs. Requested sockets are followed
//! through muted and identity nodes to the active outputs producing them; from there, only the
//! passes (and so the nodes) those outputs depend on are kept.

use super::resolve::{Active, NodeInfo, names};
use super::{CompileError, CompileErrors, Request};
use crate::graph::SocketRef;
use crate::registry::{Builtin, Descriptor};
use std::collections::BTreeMap;

/// An active node's output: (node index, output index).
pub(super) type Source = (usize, usize);

/// Where a pass reads from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum PassInput {
    /// The node's input socket `k`.
    Socket(usize),
    /// The node's own target `t` (outputs first, then internals).
    Own(usize),
}

#[derive(Debug)]
pub(super) struct PassTable {
    pub inputs: Vec<PassInput>,
    /// Target index per output location.
    pub outputs: Vec<usize>,
}

/// A kind's passes with names resolved to indices once per compile.
#[derive(Debug)]
pub(super) struct KindTable {
    pub passes: Vec<PassTable>,
}

impl KindTable {
    pub fn new(desc: &Descriptor) -> KindTable {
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
    pub fn needed(&self, outputs: u64) -> (Vec<usize>, u64) {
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

/// Each node's pass table, built once per kind.
pub(super) struct PassTables {
    tables: Vec<KindTable>,
    of_node: Vec<usize>,
}

impl PassTables {
    pub fn new(nodes: &[NodeInfo]) -> PassTables {
        let mut by_kind: BTreeMap<&str, usize> = BTreeMap::new();
        let mut tables = Vec::new();
        let of_node = nodes
            .iter()
            .map(|info| {
                *by_kind
                    .entry(info.kind.desc.name.as_str())
                    .or_insert_with(|| {
                        tables.push(KindTable::new(&info.kind.desc));
                        tables.len() - 1
                    })
            })
            .collect();
        PassTables { tables, of_node }
    }

    pub fn of(&self, node: usize) -> &KindTable {
        &self.tables[self.of_node[node]]
    }
}

/// The sockets asked for, each with the output that feeds it: (as asked, source). Empty
/// `request.outputs` asks for the inputs of the graph's `output` nodes.
pub(super) fn requested(
    active: &Active,
    request: &Request,
) -> Result<Vec<(SocketRef, SocketRef)>, CompileErrors> {
    let asked: Vec<SocketRef> = if request.outputs.is_empty() {
        let outs: Vec<SocketRef> = active
            .nodes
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
    let mut errors = Vec::new();
    let mut requested = Vec::new();
    for socket in asked {
        let Some(&i) = active.index.get(socket.node.as_str()) else {
            errors.push(CompileError::UnknownTarget {
                target: socket.to_string(),
                why: "no such node".to_string(),
            });
            continue;
        };
        let info = &active.nodes[i];
        let source = if info.kind.desc.output(&socket.socket).is_some() {
            socket.clone()
        } else if info.kind.desc.input(&socket.socket).is_some() {
            match info.link_into(&socket.socket) {
                Some(src) => src.clone(),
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
            errors.push(unknown_output(info, &socket.to_string()));
            continue;
        };
        requested.push((socket, source));
    }
    if errors.is_empty() {
        Ok(requested)
    } else {
        Err(CompileErrors(errors))
    }
}

fn unknown_output(info: &NodeInfo, target: &str) -> CompileError {
    CompileError::UnknownTarget {
        target: target.to_string(),
        why: format!(
            "kind `{}` has outputs [{}]",
            info.kind.desc.name,
            names(&info.kind.desc.outputs).join(", ")
        ),
    }
}

/// What the requested outputs need.
#[derive(Debug, PartialEq)]
pub(super) struct Needs {
    /// node → bitmask of needed outputs (active nodes only).
    pub needed: Vec<u64>,
    /// node → input → where it resolves to: `None` not visited, `Some(None)` unconnected.
    pub input_src: Vec<Vec<Option<Option<Source>>>>,
    /// Nodes passed through on the way, with why.
    pub elided: BTreeMap<String, String>,
    /// Each requested socket (as asked) and the active output producing it.
    pub outputs: Vec<(SocketRef, Source)>,
}

impl Needs {
    /// Nodes nothing requested needs: neither run, nor passed through, nor an `output` node.
    pub fn culled(&self, active: &Active) -> Vec<String> {
        active
            .nodes
            .iter()
            .enumerate()
            .filter(|(i, info)| {
                let is_output = info.kind.desc.builtin == Some(Builtin::Output);
                self.needed[*i] == 0 && !self.elided.contains_key(info.id) && !is_output
            })
            .map(|(_, info)| info.id.to_string())
            .collect()
    }
}

/// Resolves the requested sockets through muted / identity nodes and marks what they need.
pub(super) fn cull(
    active: &Active,
    tables: &PassTables,
    requested: &[(SocketRef, SocketRef)],
) -> Result<Needs, CompileErrors> {
    let mut culler = Culler {
        active,
        tables,
        needs: Needs {
            needed: vec![0; active.nodes.len()],
            input_src: active
                .nodes
                .iter()
                .map(|i| vec![None; i.kind.desc.inputs.len()])
                .collect(),
            elided: BTreeMap::new(),
            outputs: Vec::new(),
        },
        errors: Vec::new(),
    };
    for (asked, source) in requested {
        let Some(&i) = active.index.get(source.node.as_str()) else {
            continue;
        };
        if let Some(src) = culler.resolve(i, &source.socket) {
            culler.need(src);
            culler.needs.outputs.push((asked.clone(), src));
        }
    }
    if culler.errors.is_empty() {
        Ok(culler.needs)
    } else {
        Err(CompileErrors(culler.errors))
    }
}

struct Culler<'a, 'g> {
    active: &'a Active<'g>,
    tables: &'a PassTables,
    needs: Needs,
    errors: Vec<CompileError>,
}

impl Culler<'_, '_> {
    /// Follows an output through muted / identity nodes to the active node producing it.
    fn resolve(&mut self, node: usize, output: &str) -> Option<Source> {
        let active = self.active;
        let mut at = node;
        let mut socket: &str = output;
        loop {
            let info = &active.nodes[at];
            let desc = &info.kind.desc;
            let Some(out) = desc.outputs.iter().position(|o| o.name == socket) else {
                self.errors
                    .push(unknown_output(info, &format!("{}.{socket}", info.id)));
                return None;
            };
            let Some(reason) = &info.bypass_reason else {
                return Some((at, out));
            };
            self.needs
                .elided
                .insert(info.id.to_string(), reason.clone());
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
            at = *active.index.get(src.node.as_str())?;
            socket = &src.socket;
        }
    }

    /// Marks an output as needed and, through the passes that write it, their inputs.
    fn need(&mut self, source: Source) {
        let (active, tables) = (self.active, self.tables);
        let mut stack = vec![source];
        while let Some((i, o)) = stack.pop() {
            if self.needs.needed[i] & (1 << o) != 0 {
                continue;
            }
            self.needs.needed[i] |= 1 << o;
            let info = &active.nodes[i];
            let table = tables.of(i);
            let (passes, _) = table.needed(self.needs.needed[i]);
            let mut sockets: Vec<usize> = Vec::new();
            for &p in &passes {
                for input in &table.passes[p].inputs {
                    if let PassInput::Socket(k) = *input
                        && self.needs.input_src[i][k].is_none()
                        && !sockets.contains(&k)
                    {
                        sockets.push(k);
                    }
                }
            }
            for k in sockets {
                let resolved = self.input_source(info, k);
                self.needs.input_src[i][k] = Some(resolved);
                if let Some(src) = resolved {
                    stack.push(src);
                }
            }
        }
    }

    /// The active output feeding input `k` of a needed node; an unconnected required input
    /// is an error.
    fn input_source(&mut self, info: &NodeInfo, k: usize) -> Option<Source> {
        let socket = &info.kind.desc.inputs[k];
        let active = self.active;
        match info.inputs[k] {
            Some(src) => match active.index.get(src.node.as_str()) {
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
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::resolve;
    use super::*;
    use crate::graph::{Graph, Node};
    use crate::registry::{NodeKind, Registry};

    /// A kind from a descriptor written as in `nodes/`, without a shader.
    fn kind(ron_text: &str) -> NodeKind {
        let mut desc: Descriptor = ron::from_str(ron_text).expect("test descriptor parses");
        desc.normalize_passes();
        NodeKind {
            desc,
            file: Default::default(),
            source: Default::default(),
            shader: None,
            identity: None,
        }
    }

    /// `source` (no inputs), `blur` (two passes through an internal target), `split` (one
    /// pass per output) and `output`.
    fn registry() -> Registry {
        let mut registry = Registry::default();
        for text in [
            r#"NodeKind(name: "source", category: Input,
                outputs: [(name: "color", type: Color)])"#,
            r#"NodeKind(name: "blur", category: Util,
                inputs: [(name: "color", type: Color)],
                outputs: [(name: "color", type: Color)],
                internals: [(name: "half", type: Color)],
                passes: [
                    (name: "h", entry: "fs_h", inputs: ["color"], outputs: ["half"]),
                    (name: "v", entry: "fs_v", inputs: ["half"], outputs: ["color"]),
                ])"#,
            r#"NodeKind(name: "split", category: Util,
                inputs: [(name: "color", type: Color)],
                outputs: [(name: "a", type: Color), (name: "b", type: Color)],
                passes: [
                    (name: "pa", entry: "fs_a", inputs: ["color"], outputs: ["a"]),
                    (name: "pb", entry: "fs_b", inputs: ["color"], outputs: ["b"]),
                ])"#,
            r#"NodeKind(name: "output", category: Output, builtin: Some(Output),
                inputs: [(name: "color", type: Color)])"#,
        ] {
            let k = kind(text);
            registry.kinds.insert(k.desc.name.clone(), k);
        }
        registry
    }

    /// A graph of `(id, kind)` nodes and `("a.x", "b.y")` links.
    fn graph(nodes: &[(&str, &str)], links: &[(&str, &str)]) -> Graph {
        let mut g = Graph::new("test");
        for (id, kind) in nodes {
            g.nodes.insert(id.to_string(), Node::new(*kind));
        }
        for (from, to) in links {
            let from = SocketRef::parse(from).expect("socket");
            let to = SocketRef::parse(to).expect("socket");
            g.connect(from, to);
        }
        g
    }

    /// Stages 1 and 2 on a graph that must pass them.
    fn active<'g>(graph: &'g Graph, registry: &'g Registry) -> Active<'g> {
        let mut errors = Vec::new();
        let mut resolved = resolve::kinds(graph, registry, &mut errors);
        resolve::tiers_and_bypass(graph, super::super::Tier::Final, &mut resolved);
        resolve::links(graph, &mut resolved, &mut errors);
        assert!(errors.is_empty(), "{errors:?}");
        resolved.into_active().expect("every kind is known")
    }

    fn run(active: &Active, request: &Request) -> Result<Needs, CompileErrors> {
        let tables = PassTables::new(&active.nodes);
        cull(active, &tables, &requested(active, request)?)
    }

    /// Index of a node id (ids sort: the graph's nodes are a BTreeMap).
    fn at(active: &Active, id: &str) -> usize {
        active.index[id]
    }

    #[test]
    fn only_nodes_upstream_of_the_output_are_needed() {
        let registry = registry();
        let g = graph(
            &[
                ("src", "source"),
                ("soft", "blur"),
                ("side", "blur"),
                ("lonely", "blur"),
                ("out", "output"),
            ],
            &[
                ("src.color", "soft.color"),
                ("soft.color", "out.color"),
                ("src.color", "side.color"),
            ],
        );
        let active = active(&g, &registry);
        // `lonely` has no input at all: being culled, it is no error.
        let needs = run(&active, &Request::default()).expect("compiles");
        assert_eq!(needs.needed[at(&active, "src")], 0b1);
        assert_eq!(needs.needed[at(&active, "soft")], 0b1);
        assert_eq!(needs.needed[at(&active, "side")], 0);
        assert_eq!(needs.culled(&active), ["lonely", "side"]);
        assert_eq!(
            needs.outputs,
            [(SocketRef::new("out", "color"), (at(&active, "soft"), 0))]
        );
        // The blur's first pass reads its input, resolved to the source's only output.
        let soft = at(&active, "soft");
        assert_eq!(needs.input_src[soft], [Some(Some((at(&active, "src"), 0)))]);
    }

    #[test]
    fn a_muted_node_is_passed_through_not_culled() {
        let registry = registry();
        let mut g = graph(
            &[("src", "source"), ("soft", "blur"), ("out", "output")],
            &[("src.color", "soft.color"), ("soft.color", "out.color")],
        );
        g.nodes.get_mut("soft").expect("node").muted = true;
        let active = active(&g, &registry);
        let needs = run(&active, &Request::default()).expect("compiles");
        assert_eq!(needs.needed[at(&active, "soft")], 0);
        assert_eq!(
            needs.elided,
            BTreeMap::from([("soft".to_string(), "muted".to_string())])
        );
        assert_eq!(needs.outputs[0].1, (at(&active, "src"), 0));
        assert_eq!(needs.culled(&active), Vec::<String>::new());
    }

    #[test]
    fn only_the_pass_writing_the_requested_output_is_kept() {
        let registry = registry();
        let g = graph(
            &[("src", "source"), ("s", "split")],
            &[("src.color", "s.color")],
        );
        let active = active(&g, &registry);
        let request = Request {
            outputs: vec![SocketRef::new("s", "b")],
            ..Request::default()
        };
        let needs = run(&active, &request).expect("compiles");
        let s = at(&active, "s");
        // Output `b` is bit 1; of the passes `pa`, `pb` only `pb` (index 1) writes it.
        assert_eq!(needs.needed[s], 0b10);
        let tables = PassTables::new(&active.nodes);
        assert_eq!(tables.of(s).needed(needs.needed[s]), (vec![1], 0b10));
    }

    #[test]
    fn an_output_behind_an_internal_target_keeps_both_passes() {
        let registry = registry();
        let blur = KindTable::new(&registry.kinds["blur"].desc);
        // Targets: output `color` = 0, internal `half` = 1. Pass `v` reads `half`, which
        // pass `h` writes, from input socket 0.
        assert_eq!(blur.passes[0].inputs, [PassInput::Socket(0)]);
        assert_eq!(blur.passes[1].inputs, [PassInput::Own(1)]);
        assert_eq!(blur.needed(0b01), (vec![0, 1], 0b11));
        assert_eq!(blur.needed(0), (vec![], 0));
    }

    #[test]
    fn a_needed_node_without_its_required_input_is_an_error() {
        let registry = registry();
        let g = graph(
            &[("soft", "blur"), ("out", "output")],
            &[("soft.color", "out.color")],
        );
        let active = active(&g, &registry);
        let e = run(&active, &Request::default()).expect_err("input missing");
        assert_eq!(
            e.0,
            [CompileError::MissingInput {
                node: "soft".to_string(),
                input: "color".to_string(),
                kind: "blur".to_string(),
            }]
        );
    }

    #[test]
    fn a_graph_without_an_output_node_asks_for_a_target() {
        let registry = registry();
        let g = graph(&[("src", "source")], &[]);
        let active = active(&g, &registry);
        let e = run(&active, &Request::default()).expect_err("nothing to render");
        assert_eq!(e.0, [CompileError::NoOutput]);
    }
}
