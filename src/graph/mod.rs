//! The graph document: nodes with stable string ids, links between `node.socket` endpoints,
//! parameter values, exposed (style) parameters and editor positions.
//!
//! Files are RON with a `format` version. Maps are `BTreeMap`s so saved files are sorted and diff
//! cleanly; saving is atomic (write beside, then rename).

pub mod edit;
mod file;
mod flatten;
pub mod group;
pub mod layout;
pub mod regroup;

pub use file::{FORMAT_VERSION, GraphFileError, from_ron_str, load, save, to_ron_string};
pub use flatten::{Flat, GroupError, flatten};
pub use group::{Group, GroupLibrary, GroupParam, GroupScope, GroupSource};

pub use crate::registry::ParamValue;

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;

/// One node of the graph. Its id is the key in [`Graph::nodes`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Node {
    pub kind: String,
    #[serde(
        default,
        skip_serializing_if = "BTreeMap::is_empty",
        deserialize_with = "unique_keys"
    )]
    pub params: BTreeMap<String, ParamValue>,
    #[serde(default)]
    pub pos: (f32, f32),
    /// A muted node passes its inputs through and runs no pass.
    #[serde(default, skip_serializing_if = "is_false")]
    pub muted: bool,
}

/// A map whose keys must be unique: serde's maps keep the last of duplicate keys silently,
/// which would drop a node (and its links' meaning) without a word.
pub(crate) fn unique_keys<'de, D, V>(d: D) -> Result<BTreeMap<String, V>, D::Error>
where
    D: serde::Deserializer<'de>,
    V: Deserialize<'de>,
{
    struct Visit<V>(std::marker::PhantomData<V>);
    impl<'de, V: Deserialize<'de>> serde::de::Visitor<'de> for Visit<V> {
        type Value = BTreeMap<String, V>;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("a map with unique string keys")
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(
            self,
            mut map: A,
        ) -> Result<Self::Value, A::Error> {
            let mut out = BTreeMap::new();
            while let Some(key) = map.next_key::<String>()? {
                if out.contains_key(&key) {
                    return Err(serde::de::Error::custom(format!("duplicate key `{key}`")));
                }
                let value = map.next_value()?;
                out.insert(key, value);
            }
            Ok(out)
        }
    }
    d.deserialize_map(Visit(std::marker::PhantomData))
}

fn is_false(b: &bool) -> bool {
    !*b
}

impl Node {
    pub fn new(kind: impl Into<String>) -> Self {
        Node {
            kind: kind.into(),
            params: BTreeMap::new(),
            pos: (0.0, 0.0),
            muted: false,
        }
    }
}

/// A graph-level control bound to one node parameter (thesis 6.1.1, style parameters).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Exposed {
    pub node: String,
    pub param: String,
    /// Further `node.param` targets that receive the same value (a style global such as the
    /// paper colour feeds several passes).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub also: Vec<String>,
    pub default: ParamValue,
    /// Slider range of the control (the editor and presets need one).
    pub range: (f64, f64),
}

/// Text that is not `node.socket`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{text}` is not a socket reference; expected `node.socket`")]
pub struct SocketRefError {
    pub text: String,
}

/// `node.socket`, the endpoint of a link.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct SocketRef {
    pub node: String,
    pub socket: String,
}

impl SocketRef {
    pub fn new(node: impl Into<String>, socket: impl Into<String>) -> Self {
        SocketRef {
            node: node.into(),
            socket: socket.into(),
        }
    }

    /// Parses `node.socket`; the node id is everything before the last dot.
    pub fn parse(text: &str) -> Result<Self, SocketRefError> {
        match text.rsplit_once('.') {
            Some((node, socket)) if !node.is_empty() && !socket.is_empty() => {
                Ok(SocketRef::new(node, socket))
            }
            _ => Err(SocketRefError {
                text: text.to_string(),
            }),
        }
    }
}

impl fmt::Display for SocketRef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}.{}", self.node, self.socket)
    }
}

impl Serialize for SocketRef {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_string())
    }
}

impl<'de> Deserialize<'de> for SocketRef {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        SocketRef::parse(&text).map_err(serde::de::Error::custom)
    }
}

/// A link from an output socket to an input socket.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct Link(pub SocketRef, pub SocketRef);

impl Link {
    pub fn from(&self) -> &SocketRef {
        &self.0
    }
    pub fn to(&self) -> &SocketRef {
        &self.1
    }
}

/// The document. What the editor edits, what files hold, what the compiler reads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Graph", deny_unknown_fields)]
pub struct Graph {
    pub format: u32,
    #[serde(default)]
    pub name: String,
    /// Default scene, relative to the graph file's folder; empty when the graph has none.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub scene: String,
    #[serde(
        default,
        skip_serializing_if = "BTreeMap::is_empty",
        deserialize_with = "unique_keys"
    )]
    pub exposed: BTreeMap<String, Exposed>,
    #[serde(deserialize_with = "unique_keys")]
    pub nodes: BTreeMap<String, Node>,
    #[serde(default)]
    pub links: Vec<Link>,
    /// Named, coloured backdrops the editor draws behind groups of nodes; no effect on rendering.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub frames: Vec<Frame>,
    /// Inline groups, by name (nodes of kind `group:NAME` use them; see [`group`]).
    #[serde(
        default,
        skip_serializing_if = "BTreeMap::is_empty",
        deserialize_with = "unique_keys"
    )]
    pub groups: BTreeMap<String, Group>,
}

/// A backdrop in the editor's canvas (graph coordinates, like [`Node::pos`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Frame {
    pub name: String,
    /// sRGB, 0..=255.
    pub color: (u8, u8, u8),
    pub pos: (f32, f32),
    pub size: (f32, f32),
}

impl Graph {
    pub fn new(name: impl Into<String>) -> Self {
        Graph {
            format: FORMAT_VERSION,
            name: name.into(),
            scene: String::new(),
            exposed: BTreeMap::new(),
            nodes: BTreeMap::new(),
            links: Vec::new(),
            frames: Vec::new(),
            groups: BTreeMap::new(),
        }
    }

    /// Adds a link, keeping the list sorted so saved files stay stable.
    pub fn connect(&mut self, from: SocketRef, to: SocketRef) {
        let link = Link(from, to);
        if let Err(at) = self.links.binary_search(&link) {
            self.links.insert(at, link);
        }
    }

    /// The link that feeds an input socket, if any.
    pub fn link_into(&self, to: &SocketRef) -> impl Iterator<Item = &Link> {
        self.links.iter().filter(move |l| l.to() == to)
    }
}
