//! RON load/save of [`Graph`] with format versioning and atomic writes.

use super::Graph;
use std::path::Path;

/// The graph file format this build writes and reads.
pub const FORMAT_VERSION: u32 = 1;

#[derive(Debug, thiserror::Error)]
pub enum GraphFileError {
    #[error("{path}: cannot read graph file: {source}")]
    Read {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}:{line}:{col}: malformed graph file: {message}")]
    Parse {
        path: String,
        line: usize,
        col: usize,
        message: String,
    },
    #[error(
        "{path}: graph format {found} is newer than this Atelier supports (format {FORMAT_VERSION}); update Atelier to open it"
    )]
    TooNew { path: String, found: u32 },
    #[error("{path}: graph format {found} cannot be migrated: {why}")]
    Migration {
        path: String,
        found: u32,
        why: String,
    },
    #[error("{path}: cannot save graph: {source}")]
    Write {
        path: String,
        source: std::io::Error,
    },
    #[error("cannot serialize graph: {0}")]
    Serialize(String),
    #[error("{path}: {what}")]
    Layout { path: String, what: String },
}

/// Largest canvas coordinate accepted: far beyond any layout, small enough that the editor's
/// sums of positions and sizes stay finite in f32.
const MAX_CANVAS: f32 = 1e9;

/// Refuses node and frame positions that are not finite (or absurdly far): they mean nothing
/// to the render, but the editor's canvas cannot place them. Refused rather than reset with a
/// warning because the loader has no warning channel, and because the editor never writes such
/// a value: the file was corrupted or hand-edited, and saving a silently moved layout would
/// hide that.
fn check_layout(graph: &Graph, path: &str) -> Result<(), GraphFileError> {
    let bad = |(x, y): (f32, f32)| !(x.abs() <= MAX_CANVAS && y.abs() <= MAX_CANVAS);
    let refuse = |what: String| GraphFileError::Layout {
        path: path.to_string(),
        what,
    };
    for (id, node) in &graph.nodes {
        if bad(node.pos) {
            return Err(refuse(format!(
                "node `{id}`: position ({}, {}) is not a finite canvas position (within ±{MAX_CANVAS:e})",
                node.pos.0, node.pos.1
            )));
        }
    }
    for frame in &graph.frames {
        for (what, v) in [("position", frame.pos), ("size", frame.size)] {
            if bad(v) {
                return Err(refuse(format!(
                    "frame `{}`: {what} ({}, {}) is not finite (within ±{MAX_CANVAS:e})",
                    frame.name, v.0, v.1
                )));
            }
        }
    }
    Ok(())
}

/// Only the version, read before the rest so that a newer file is refused with a clear
/// message instead of a field error.
#[derive(serde::Deserialize)]
#[serde(rename = "Graph")]
struct FormatProbe {
    format: u32,
}

/// One step per historical format: `MIGRATIONS[v]` turns a format-`v` document into format
/// `v + 1`. Format 1 is the first published format, so no step exists yet; the loader already
/// runs the chain so that adding format 2 is a matter of appending a function. A step fails
/// as RON's own conversions do (`ron::Error::Message` for what it says in words).
type Migration = fn(ron::Value) -> Result<ron::Value, ron::Error>;
const MIGRATIONS: &[(u32, Migration)] = &[];

fn spanned(path: &str, e: &ron::error::SpannedError) -> GraphFileError {
    GraphFileError::Parse {
        path: path.to_string(),
        line: e.span.start.line,
        col: e.span.start.col,
        message: e.code.to_string(),
    }
}

/// Parses a graph from RON text; `path` is used in messages only.
pub fn from_ron_str(text: &str, path: &str) -> Result<Graph, GraphFileError> {
    let probe: FormatProbe = ron::from_str(text).map_err(|e| spanned(path, &e))?;
    if probe.format > FORMAT_VERSION {
        return Err(GraphFileError::TooNew {
            path: path.to_string(),
            found: probe.format,
        });
    }
    if probe.format < FORMAT_VERSION {
        let mut value: ron::Value = ron::from_str(text).map_err(|e| spanned(path, &e))?;
        for v in probe.format..FORMAT_VERSION {
            let step = MIGRATIONS
                .iter()
                .find(|(from, _)| *from == v)
                .ok_or_else(|| GraphFileError::Migration {
                    path: path.to_string(),
                    found: probe.format,
                    why: format!("no known graph format {v} (the first format is 1)"),
                })?;
            value = (step.1)(value).map_err(|e| GraphFileError::Migration {
                path: path.to_string(),
                found: probe.format,
                why: e.to_string(),
            })?;
        }
        let mut graph: Graph = value.into_rust().map_err(|e| GraphFileError::Migration {
            path: path.to_string(),
            found: probe.format,
            why: e.to_string(),
        })?;
        graph.format = FORMAT_VERSION;
        check_layout(&graph, path)?;
        return Ok(graph);
    }
    let mut graph: Graph = ron::from_str(text).map_err(|e| spanned(path, &e))?;
    graph.links.sort();
    graph.links.dedup();
    for g in graph.groups.values_mut() {
        g.links.sort();
        g.links.dedup();
    }
    check_layout(&graph, path)?;
    Ok(graph)
}

/// The canonical text of a graph: sorted maps, sorted links, stable indentation.
pub fn to_ron_string(graph: &Graph) -> Result<String, GraphFileError> {
    let mut sorted = graph.clone();
    sorted.links.sort();
    sorted.links.dedup();
    // Inline groups are written after the rest, each laid out as a group file is (one line
    // per node and link); inside the graph's depth limit they would be one line each.
    let groups = std::mem::take(&mut sorted.groups);
    // One line per node, link and exposed parameter (depth limit 2), no inner struct names:
    // short diffs, and the layout DESIGN.md shows. Only the outer `Graph` name is written.
    let ser = |e: ron::Error| GraphFileError::Serialize(e.to_string());
    let mut body = ron::ser::to_string_pretty(&sorted, pretty(2)).map_err(ser)?;
    if !groups.is_empty() {
        let end = body.rfind(')').unwrap_or(body.len());
        body.truncate(end);
        body.push_str("    groups: {\n");
        for (name, group) in &groups {
            let mut g = group.clone();
            g.links.sort();
            g.links.dedup();
            let text = ron::ser::to_string_pretty(&g, pretty(2)).map_err(ser)?;
            let name = ron::ser::to_string(name).map_err(ser)?;
            body.push_str(&format!("        {name}: "));
            for (i, line) in text.lines().enumerate() {
                if i > 0 {
                    body.push_str("\n        ");
                }
                body.push_str(line);
            }
            body.push_str(",\n");
        }
        body.push_str("    },\n)");
    }
    Ok(format!("Graph{body}\n"))
}

/// The layout of graph and group files: `depth` levels of one item per line, no inner
/// struct names.
pub(super) fn pretty(depth: usize) -> ron::ser::PrettyConfig {
    ron::ser::PrettyConfig::new()
        .indentor("    ".to_string())
        .struct_names(false)
        .depth_limit(depth)
        .separate_tuple_members(false)
        .enumerate_arrays(false)
        .compact_arrays(false)
}

pub fn load(path: impl AsRef<Path>) -> Result<Graph, GraphFileError> {
    let path = path.as_ref();
    let shown = path.display().to_string();
    let text = crate::files::read_to_string(path).map_err(|source| GraphFileError::Read {
        path: shown.clone(),
        source,
    })?;
    from_ron_str(&text, &shown)
}

/// Saves atomically: the text goes to a temporary file beside the target, is flushed to disk
/// and then renamed over it, so a failure never leaves a truncated graph behind.
pub fn save(graph: &Graph, path: impl AsRef<Path>) -> Result<(), GraphFileError> {
    let path = path.as_ref();
    let text = to_ron_string(graph)?;
    crate::files::write_atomically(path, text.as_bytes()).map_err(|source| GraphFileError::Write {
        path: path.display().to_string(),
        source,
    })
}
