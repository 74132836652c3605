//! Compile errors: each names the node, socket or parameter and says why.

use crate::registry::SocketType;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CompileError {
    #[error("node `{node}`: unknown node kind `{kind}`")]
    UnknownKind { node: String, kind: String },
    /// The project declares the kind, but its descriptor or shader did not load.
    #[error("node `{node}`: kind `{kind}` failed to load: {why}")]
    FailedKind {
        node: String,
        kind: String,
        why: String,
    },
    #[error("node `{node}`: kind `{kind}` has no parameter `{param}`")]
    UnknownParam {
        node: String,
        kind: String,
        param: String,
    },
    #[error("node `{node}`: parameter `{param}`: {why}")]
    BadParam {
        node: String,
        param: String,
        why: String,
    },
    #[error("exposed parameter `{name}` {why}")]
    Exposed { name: String, why: String },
    #[error("link {link}: node `{node}` does not exist")]
    MissingNode { link: String, node: String },
    #[error("`{socket}`: kind `{kind}` has no {direction} socket `{}`; it has [{}]", socket.rsplit('.').next().unwrap_or(""), available.join(", "))]
    UnknownSocket {
        socket: String,
        kind: String,
        direction: &'static str,
        available: Vec<String>,
    },
    #[error(
        "type mismatch: `{from}` is {from_type:?} but `{to}` takes {to_type:?}; connect sockets of the same type"
    )]
    TypeMismatch {
        from: String,
        from_type: SocketType,
        to: String,
        to_type: SocketType,
    },
    #[error(
        "input `{input}` is linked twice (from `{first}` and `{second}`); an input takes one link"
    )]
    InputTwice {
        input: String,
        first: String,
        second: String,
    },
    /// `nodes` is the closed walk `a, b, …, a`, whole (the editor marks every node of it);
    /// the message names only the first few.
    #[error("cycle in the graph: {}", cycle_text(nodes))]
    Cycle { nodes: Vec<String> },
    #[error("node `{node}`: required input `{input}` of kind `{kind}` is not connected")]
    MissingInput {
        node: String,
        input: String,
        kind: String,
    },
    #[error(
        "node `{node}` is {reason} but output `{output}` has no input of its type to pass through"
    )]
    NoBypass {
        node: String,
        output: String,
        reason: String,
    },
    #[error("the graph has no `output` node; add one or request a target (node.socket)")]
    NoOutput,
    #[error("target `{target}`: {why}")]
    UnknownTarget { target: String, why: String },
    #[error(
        "size {width}x{height} is not renderable: each side must be 1..={}",
        super::MAX_SIZE
    )]
    Size { width: u32, height: u32 },
    /// A group node that cannot be expanded.
    #[error("{0}")]
    Group(crate::graph::GroupError),
    /// An error about a node inside a group: `error` names it by its path; this names the
    /// group node, the group and its file.
    #[error("{error} (inside group node `{path}`: group `{group}`, {file})")]
    InGroup {
        path: String,
        group: String,
        file: String,
        error: Box<CompileError>,
    },
}

/// Nodes of a cycle named in its message; a longer cycle is cut after them, with its length.
const CYCLE_NODES_SHOWN: usize = 8;

/// `a → b → c → a`, or for a long cycle `a → b → … → h → … → a (a cycle of N nodes)`: a
/// 10^5-node cycle named in full made a message of a megabyte.
fn cycle_text(nodes: &[String]) -> String {
    // The walk repeats its first node at the end.
    let distinct = nodes.len().saturating_sub(1);
    if distinct <= CYCLE_NODES_SHOWN {
        return nodes.join(" → ");
    }
    let first = nodes[..CYCLE_NODES_SHOWN].join(" → ");
    format!("{first} → … → {} (a cycle of {distinct} nodes)", nodes[0])
}

/// All errors found in one compile, in graph order.
#[derive(Debug, Clone, PartialEq)]
pub struct CompileErrors(pub Vec<CompileError>);

impl std::fmt::Display for CompileErrors {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for (i, e) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for CompileErrors {}

impl CompileError {
    /// The node an error is about, for the editor's error badges.
    pub fn node(&self) -> Option<&str> {
        fn prefix(s: &str) -> Option<&str> {
            s.split('.').next()
        }
        match self {
            CompileError::UnknownKind { node, .. }
            | CompileError::FailedKind { node, .. }
            | CompileError::UnknownParam { node, .. }
            | CompileError::BadParam { node, .. }
            | CompileError::MissingInput { node, .. }
            | CompileError::NoBypass { node, .. } => Some(node),
            CompileError::MissingNode { link, .. } => link.split(" → ").nth(1).and_then(prefix),
            CompileError::UnknownSocket { socket, .. } => prefix(socket),
            CompileError::TypeMismatch { to, .. } => prefix(to),
            CompileError::InputTwice { input, .. } => prefix(input),
            CompileError::Cycle { nodes } => nodes.first().map(String::as_str),
            CompileError::UnknownTarget { target, .. } => prefix(target),
            CompileError::Group(e) => Some(e.node()),
            CompileError::InGroup { error, .. } => error.node(),
            CompileError::Exposed { .. } | CompileError::NoOutput | CompileError::Size { .. } => {
                None
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cycle(n: usize) -> CompileError {
        let mut nodes: Vec<String> = (1..=n).map(|i| format!("n{i}")).collect();
        nodes.push("n1".to_string());
        CompileError::Cycle { nodes }
    }

    #[test]
    fn a_short_cycle_is_named_in_full() {
        assert_eq!(
            cycle(3).to_string(),
            "cycle in the graph: n1 → n2 → n3 → n1"
        );
        assert_eq!(
            cycle(8).to_string(),
            "cycle in the graph: n1 → n2 → n3 → n4 → n5 → n6 → n7 → n8 → n1"
        );
    }

    #[test]
    fn a_long_cycle_names_its_first_nodes_and_its_length() {
        let message = cycle(100_000).to_string();
        assert_eq!(
            message,
            "cycle in the graph: n1 → n2 → n3 → n4 → n5 → n6 → n7 → n8 → … → n1 (a cycle of 100000 nodes)"
        );
        assert_eq!(cycle(100_000).node(), Some("n1"));
    }
}
