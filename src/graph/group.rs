//! Node groups: named subgraphs used as nodes. A node whose kind is `group:NAME` stands for
//! the group `NAME`, found first among the graph's own (inline) groups, then in the project's
//! group library (`groups/*.ron`, one group per file, format-versioned like graphs).
//!
//! A group has typed inputs and outputs (each names the sockets inside it that it stands for;
//! their types are those sockets' types) and exposed parameters (each bound to parameters of
//! nodes inside it, as a graph's exposed parameters are). The compiler never sees a group:
//! [`super::flatten`] replaces each group node by its nodes, with ids that are paths
//! (`edge_chain/darken`).

use super::{Graph, GraphFileError, Link, Node, SocketRef};
use crate::registry::{Category, Descriptor, NodeKind, ParamDesc, Registry, SocketDesc};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The kind prefix of a group node: `group:edge_chain`.
pub const GROUP_PREFIX: &str = "group:";

/// The group a kind names, if it names one.
pub fn group_name(kind: &str) -> Option<&str> {
    kind.strip_prefix(GROUP_PREFIX)
}

/// The kind of a node that uses group `name`.
pub fn group_kind(name: &str) -> String {
    format!("{GROUP_PREFIX}{name}")
}

/// One exposed parameter of a group: a parameter of a node inside it, and further
/// `node.param` targets that receive the same value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroupParam {
    pub node: String,
    pub param: String,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub also: Vec<String>,
}

/// A named subgraph with its own typed inputs, outputs and exposed parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Group", deny_unknown_fields)]
pub struct Group {
    /// The file format (group files only; an inline group has the format of its graph).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub format: u32,
    /// The group's name (group files only; an inline group is named by its key).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub name: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub doc: String,
    /// Each input and the sockets inside the group it feeds.
    #[serde(
        default,
        skip_serializing_if = "BTreeMap::is_empty",
        deserialize_with = "super::unique_keys"
    )]
    pub inputs: BTreeMap<String, Vec<SocketRef>>,
    /// Each output and the socket inside the group it carries.
    #[serde(
        default,
        skip_serializing_if = "BTreeMap::is_empty",
        deserialize_with = "super::unique_keys"
    )]
    pub outputs: BTreeMap<String, SocketRef>,
    #[serde(
        default,
        skip_serializing_if = "BTreeMap::is_empty",
        deserialize_with = "super::unique_keys"
    )]
    pub params: BTreeMap<String, GroupParam>,
    #[serde(deserialize_with = "super::unique_keys")]
    pub nodes: BTreeMap<String, Node>,
    #[serde(default)]
    pub links: Vec<Link>,
}

fn is_zero(v: &u32) -> bool {
    *v == 0
}

impl Group {
    /// The group's body as a graph (the editor edits a group as one).
    pub fn body(&self, name: &str) -> Graph {
        let mut g = Graph::new(name);
        g.nodes = self.nodes.clone();
        g.links = self.links.clone();
        g
    }

    /// Takes a new body, keeping the interface entries whose nodes are still in it.
    pub fn set_body(&mut self, body: &Graph) {
        self.nodes = body.nodes.clone();
        self.links = body.links.clone();
        let has = |n: &str| body.nodes.contains_key(n);
        for targets in self.inputs.values_mut() {
            targets.retain(|t| has(&t.node));
        }
        self.inputs.retain(|_, t| !t.is_empty());
        self.outputs.retain(|_, s| has(&s.node));
        self.params.retain(|_, p| has(&p.node));
        for p in self.params.values_mut() {
            p.also.retain(|a| {
                a.rsplit_once('.')
                    .is_some_and(|(node, _)| body.nodes.contains_key(node))
            });
        }
    }
}

/// Where a group comes from, for messages.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum GroupSource {
    /// Inline in the graph being compiled.
    Inline,
    /// A file of the group library, relative to the project.
    Library(PathBuf),
}

impl std::fmt::Display for GroupSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GroupSource::Inline => f.write_str("inline in the graph"),
            GroupSource::Library(p) => write!(f, "{}", p.display()),
        }
    }
}

/// A group of the library with its file.
#[derive(Debug, Clone)]
pub struct LibraryGroup {
    pub group: Group,
    /// Relative to the project.
    pub file: PathBuf,
    /// Absolute (hot reload maps file changes to groups with it).
    pub source: PathBuf,
}

/// The project's group library: every `groups/**/*.ron`. A file that fails to load keeps its
/// group's last good version (and is reported), as node kinds do.
#[derive(Debug, Clone, Default)]
pub struct GroupLibrary {
    root: PathBuf,
    pub groups: BTreeMap<String, LibraryGroup>,
    /// Problems of the files, by file (relative).
    pub errors: BTreeMap<PathBuf, String>,
}

/// What [`GroupLibrary::reload`] did.
#[derive(Debug, Default)]
pub struct GroupReload {
    /// Groups whose new version replaced the old one (or that appeared or went).
    pub reloaded: Vec<String>,
    /// The group each failing file defines (its last good version, else its file's stem),
    /// and why it failed.
    pub errors: Vec<(String, String)>,
}

fn collect_ron(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut paths: Vec<PathBuf> = entries.flatten().map(|e| e.path()).collect();
    paths.sort();
    for p in paths {
        if p.is_dir() {
            collect_ron(&p, out);
        } else if p.extension().is_some_and(|e| e == "ron") {
            out.push(p);
        }
    }
}

impl GroupLibrary {
    /// The folder a project keeps its groups in.
    pub fn folder(root: &Path) -> PathBuf {
        root.join("groups")
    }

    pub fn load(root: &Path) -> GroupLibrary {
        let mut library = GroupLibrary {
            root: root.to_path_buf(),
            ..GroupLibrary::default()
        };
        let mut files = Vec::new();
        collect_ron(&Self::folder(root), &mut files);
        for f in files {
            library.load_file(&f);
        }
        library
    }

    pub fn get(&self, name: &str) -> Option<&LibraryGroup> {
        self.groups.get(name)
    }

    /// Why a group that is not loaded failed to: the problem of the file named after it.
    pub fn failure(&self, name: &str) -> Option<&str> {
        self.errors
            .iter()
            .find(|(file, _)| file.file_stem().is_some_and(|s| s == name))
            .map(|(_, why)| why.as_str())
    }

    fn shown(&self, p: &Path) -> PathBuf {
        p.strip_prefix(&self.root).unwrap_or(p).to_path_buf()
    }

    /// Loads one file; returns the group it (re)defined, or the one that went with it.
    fn load_file(&mut self, file: &Path) -> Option<String> {
        let shown = self.shown(file);
        if !file.exists() {
            let gone: Vec<String> = self
                .groups
                .iter()
                .filter(|(_, g)| g.source == file)
                .map(|(n, _)| n.clone())
                .collect();
            self.groups.retain(|_, g| g.source != file);
            self.errors.remove(&shown);
            return gone.into_iter().next();
        }
        match load_group(file) {
            Ok(group) => {
                let name = group.name.clone();
                if let Some(other) = self.groups.get(&name).filter(|g| g.source != file) {
                    let why = format!(
                        "{}: group `{name}` is already defined by {}",
                        shown.display(),
                        other.file.display()
                    );
                    self.errors.insert(shown.clone(), why);
                    return None;
                }
                self.groups.retain(|n, g| g.source != file || *n == name);
                self.errors.remove(&shown);
                self.groups.insert(
                    name.clone(),
                    LibraryGroup {
                        group,
                        file: shown,
                        source: file.to_path_buf(),
                    },
                );
                Some(name)
            }
            Err(e) => {
                self.errors.insert(shown, e.to_string());
                None
            }
        }
    }

    /// Applies file changes under `groups/`; other paths are ignored.
    pub fn reload(&mut self, changed: &[PathBuf]) -> GroupReload {
        let folder = Self::folder(&self.root);
        let mut report = GroupReload::default();
        for path in changed {
            if !path.starts_with(&folder) || path.extension().is_none_or(|e| e != "ron") {
                continue;
            }
            if let Some(name) = self.load_file(path) {
                report.reloaded.push(name);
            }
            if let Some(e) = self.errors.get(&self.shown(path)) {
                let name = self
                    .groups
                    .values()
                    .find(|g| g.source == *path)
                    .map(|g| g.group.name.clone())
                    .or_else(|| path.file_stem().map(|s| s.to_string_lossy().into_owned()))
                    .unwrap_or_default();
                report.errors.push((name, e.clone()));
            }
        }
        report.reloaded.sort();
        report.reloaded.dedup();
        report
    }

    /// Whether a path is one this library watches.
    pub fn watches(&self, path: &Path) -> bool {
        path.starts_with(Self::folder(&self.root))
    }
}

/// Reads a group file: format-checked like a graph, its name taken from the file's stem when
/// it names none.
pub fn load_group(path: &Path) -> Result<Group, GraphFileError> {
    let shown = path.display().to_string();
    let text = crate::files::read_to_string(path).map_err(|source| GraphFileError::Read {
        path: shown.clone(),
        source,
    })?;
    group_from_ron_str(&text, &shown, path)
}

fn group_from_ron_str(text: &str, shown: &str, path: &Path) -> Result<Group, GraphFileError> {
    #[derive(Deserialize)]
    #[serde(rename = "Group")]
    struct Probe {
        #[serde(default)]
        format: u32,
    }
    let spanned = |e: ron::error::SpannedError| GraphFileError::Parse {
        path: shown.to_string(),
        line: e.span.start.line,
        col: e.span.start.col,
        message: e.code.to_string(),
    };
    let probe: Probe = ron::from_str(text).map_err(spanned)?;
    if probe.format > super::FORMAT_VERSION {
        return Err(GraphFileError::TooNew {
            path: shown.to_string(),
            found: probe.format,
        });
    }
    if probe.format == 0 {
        return Err(GraphFileError::Migration {
            path: shown.to_string(),
            found: 0,
            why: format!(
                "a group file needs `format: {}` (the first format is 1)",
                super::FORMAT_VERSION
            ),
        });
    }
    let mut group: Group = ron::from_str(text).map_err(spanned)?;
    if group.name.is_empty() {
        group.name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
    }
    group.links.sort();
    group.links.dedup();
    Ok(group)
}

/// The canonical text of a group file.
pub fn group_to_ron_string(group: &Group) -> Result<String, GraphFileError> {
    let mut g = group.clone();
    g.format = super::FORMAT_VERSION;
    g.links.sort();
    g.links.dedup();
    let body = ron::ser::to_string_pretty(&g, super::file::pretty(2))
        .map_err(|e| GraphFileError::Serialize(e.to_string()))?;
    Ok(format!("Group{body}\n"))
}

/// Saves a group file atomically.
pub fn save_group(group: &Group, path: &Path) -> Result<(), GraphFileError> {
    let text = group_to_ron_string(group)?;
    crate::files::write_atomically(path, text.as_bytes()).map_err(|source| GraphFileError::Write {
        path: path.display().to_string(),
        source,
    })
}

/// Where groups are looked up: the graph's inline groups, then the library. A library group
/// sees only the library.
#[derive(Clone, Copy)]
pub struct GroupScope<'a> {
    pub inline: &'a BTreeMap<String, Group>,
    pub library: &'a GroupLibrary,
}

impl<'a> GroupScope<'a> {
    pub fn new(graph: &'a Graph, library: &'a GroupLibrary) -> Self {
        GroupScope {
            inline: &graph.groups,
            library,
        }
    }

    /// The group `name` as seen from inside a group of `from` (`Inline` for the graph).
    pub fn find(&self, name: &str, from: &GroupSource) -> Option<(&'a Group, GroupSource)> {
        if *from == GroupSource::Inline
            && let Some(g) = self.inline.get(name)
        {
            return Some((g, GroupSource::Inline));
        }
        self.library
            .get(name)
            .map(|g| (&g.group, GroupSource::Library(g.file.clone())))
    }
}

/// Why a group's interface cannot be described.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("group `{group}` ({source_text}): {why}")]
pub struct InterfaceError {
    pub group: String,
    pub source_text: String,
    pub why: String,
}

/// How deep groups may nest: deeper is a mistake, not a design.
pub const MAX_DEPTH: usize = 32;

type KindOf<'k> = dyn Fn(&str, &mut Vec<String>) -> Result<NodeKind, InterfaceError> + 'k;

/// A group's inputs as sockets: each typed by the sockets inside it feeds (which must agree),
/// optional when all of them are.
fn group_inputs(
    group: &Group,
    kind_of: &KindOf,
    fail: &dyn Fn(String) -> InterfaceError,
    chain: &mut Vec<String>,
) -> Result<Vec<SocketDesc>, InterfaceError> {
    let mut inputs = Vec::new();
    for (input, targets) in &group.inputs {
        let mut socket: Option<SocketDesc> = None;
        for t in targets {
            let kind = kind_of(&t.node, chain)?;
            let inner = kind.desc.input(&t.socket).ok_or_else(|| {
                fail(format!(
                    "input `{input}` feeds `{t}`, but `{}` has no input `{}`",
                    t.node, t.socket
                ))
            })?;
            match &mut socket {
                None => {
                    socket = Some(SocketDesc {
                        name: input.clone(),
                        ty: inner.ty,
                        optional: inner.optional,
                        doc: format!("feeds {t}"),
                    })
                }
                Some(s) if s.ty != inner.ty => {
                    return Err(fail(format!(
                        "input `{input}` feeds sockets of different types ({:?} and {:?} at `{t}`)",
                        s.ty, inner.ty
                    )));
                }
                Some(s) => {
                    s.optional &= inner.optional;
                    s.doc.push_str(&format!(", {t}"));
                }
            }
        }
        if let Some(s) = socket {
            inputs.push(s);
        }
    }
    Ok(inputs)
}

/// The node kind a group node presents (its sockets and exposed parameters, typed by the
/// sockets and parameters inside it), so the editor shows and connects it like any node.
pub fn interface(
    name: &str,
    scope: GroupScope,
    from: &GroupSource,
    registry: &Registry,
) -> Result<NodeKind, InterfaceError> {
    interface_at(name, scope, from, registry, &mut Vec::new())
}

fn interface_at(
    name: &str,
    scope: GroupScope,
    from: &GroupSource,
    registry: &Registry,
    chain: &mut Vec<String>,
) -> Result<NodeKind, InterfaceError> {
    let Some((group, source)) = scope.find(name, from) else {
        return Err(InterfaceError {
            group: name.to_string(),
            source_text: from.to_string(),
            why: "no such group (neither inline in the graph nor in groups/)".to_string(),
        });
    };
    let fail = |why: String| InterfaceError {
        group: name.to_string(),
        source_text: source.to_string(),
        why,
    };
    if chain.iter().any(|c| c == name) || chain.len() >= MAX_DEPTH {
        let mut walk = chain.clone();
        walk.push(name.to_string());
        return Err(fail(format!("groups use each other: {}", walk.join(" → "))));
    }
    chain.push(name.to_string());
    let kind_of = |node: &str, chain: &mut Vec<String>| -> Result<NodeKind, InterfaceError> {
        let n = group
            .nodes
            .get(node)
            .ok_or_else(|| fail(format!("names node `{node}`, which is not in the group")))?;
        match group_name(&n.kind) {
            Some(inner) => interface_at(inner, scope, &source, registry, chain),
            None => registry
                .get(&n.kind)
                .cloned()
                .ok_or_else(|| fail(format!("node `{node}` has unknown kind `{}`", n.kind))),
        }
    };
    let mut desc = Descriptor {
        name: group_kind(name),
        label: format!("group {name}"),
        category: Category::Group,
        doc: group.doc.clone(),
        shader: None,
        builtin: None,
        inputs: Vec::new(),
        outputs: Vec::new(),
        params: Vec::new(),
        internals: Vec::new(),
        passes: Vec::new(),
        identity: None,
        bypass: BTreeMap::new(),
        tiers: BTreeMap::new(),
    };
    desc.inputs = group_inputs(group, &kind_of, &fail, chain)?;
    for (output, from_socket) in &group.outputs {
        let kind = kind_of(&from_socket.node, chain)?;
        let inner = kind.desc.output(&from_socket.socket).ok_or_else(|| {
            fail(format!(
                "output `{output}` carries `{from_socket}`, but `{}` has no output `{}`",
                from_socket.node, from_socket.socket
            ))
        })?;
        desc.outputs.push(SocketDesc {
            name: output.clone(),
            ty: inner.ty,
            optional: false,
            doc: format!("from {from_socket}"),
        });
    }
    for (param, bound) in &group.params {
        let kind = kind_of(&bound.node, chain)?;
        let inner = kind.desc.param(&bound.param).ok_or_else(|| {
            fail(format!(
                "parameter `{param}` is bound to `{}.{}`, which kind `{}` does not have",
                bound.node, bound.param, kind.desc.name
            ))
        })?;
        let mut p: ParamDesc = inner.clone();
        p.name = param.clone();
        if let Some(v) = group
            .nodes
            .get(&bound.node)
            .and_then(|n| n.params.get(&bound.param))
        {
            p.default = v.clone();
        }
        desc.params.push(p);
    }
    chain.pop();
    let file = match &source {
        GroupSource::Inline => PathBuf::new(),
        GroupSource::Library(f) => f.clone(),
    };
    Ok(NodeKind {
        desc,
        source: scope
            .library
            .get(name)
            .filter(|_| matches!(source, GroupSource::Library(_)))
            .map(|g| g.source.clone())
            .unwrap_or_default(),
        file,
        shader: None,
        identity: None,
    })
}

static NO_GROUPS: BTreeMap<String, Group> = BTreeMap::new();
static NO_LIBRARY: std::sync::LazyLock<GroupLibrary> =
    std::sync::LazyLock::new(GroupLibrary::default);

/// Node kinds as a graph sees them: the registry's, and the interfaces of the groups in scope
/// (the root graph's inline groups and the library). Edits take one, so a group node connects
/// and takes values like any node; a bare `&Registry` converts into one without groups.
#[derive(Clone, Copy)]
pub struct Kinds<'a> {
    pub registry: &'a Registry,
    pub scope: GroupScope<'a>,
}

impl<'a> From<&'a Registry> for Kinds<'a> {
    fn from(registry: &'a Registry) -> Self {
        Kinds {
            registry,
            scope: GroupScope {
                inline: &NO_GROUPS,
                library: &NO_LIBRARY,
            },
        }
    }
}

impl<'a> Kinds<'a> {
    pub fn new(registry: &'a Registry, scope: GroupScope<'a>) -> Self {
        Kinds { registry, scope }
    }

    /// The same, seeing `graph`'s inline groups when none were given.
    pub fn with_inline(self, graph: &'a Graph) -> Self {
        if self.scope.inline.is_empty() {
            Kinds {
                scope: GroupScope {
                    inline: &graph.groups,
                    library: self.scope.library,
                },
                ..self
            }
        } else {
            self
        }
    }

    /// A registry kind, or the interface of the group a `group:NAME` kind names (`None` when
    /// neither exists or the group's interface is broken).
    pub fn get(&self, kind: &str) -> Option<std::borrow::Cow<'a, NodeKind>> {
        match group_name(kind) {
            Some(name) => interface(name, self.scope, &GroupSource::Inline, self.registry)
                .ok()
                .map(std::borrow::Cow::Owned),
            None => self.registry.get(kind).map(std::borrow::Cow::Borrowed),
        }
    }

    /// Every group in scope by name, inline ones first (for the add-node search).
    pub fn group_names(&self) -> Vec<String> {
        let mut names: Vec<String> = self.scope.inline.keys().cloned().collect();
        for n in self.scope.library.groups.keys() {
            if !names.contains(n) {
                names.push(n.clone());
            }
        }
        names
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str = r#"Group(
    format: 1,
    name: "chain",
    inputs: {
        "color": ["a.color", "b.color"],
    },
    outputs: {
        "color": "b.color",
    },
    nodes: {
        "a": (kind: "blur", pos: (0.0, 0.0)),
        "b": (kind: "blend", pos: (0.0, 0.0)),
    },
    links: [],
)
"#;

    #[test]
    fn a_group_file_round_trips_to_the_same_text() {
        let g = group_from_ron_str(FILE, "chain.ron", Path::new("chain.ron"))
            .expect("the group parses");
        assert_eq!(g.inputs["color"].len(), 2);
        let text = group_to_ron_string(&g).expect("it writes");
        assert_eq!(text, FILE);
    }

    #[test]
    fn a_group_file_without_format_is_refused() {
        let e = group_from_ron_str(
            "Group(nodes: {})",
            "groups/x.ron",
            Path::new("groups/x.ron"),
        )
        .expect_err("no format");
        assert!(e.to_string().contains("needs `format: 1`"), "{e}");
    }
}
