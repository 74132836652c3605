//! Who sees the art direction: paint, proxies and materials belong to the scene's sidecar
//! file, so every graph that renders the scene sees them. For each control channel this says
//! which control map and component holds it, which nodes of the open graph read that map,
//! and which graphs of the project do.

use crate::graph::Graph;
use crate::scene::material::CHANNELS;
use std::path::Path;
use std::time::{Duration, Instant};

/// The scene node's outputs that hold the control maps, in the order of [`CHANNELS`] / 3.
pub const CONTROL_MAPS: [&str; 4] = [
    "pigment_ctrl",
    "substrate_ctrl",
    "edge_ctrl",
    "abstraction_ctrl",
];

/// How often the project's graphs are read again while the panel shows.
const RESCAN: Duration = Duration::from_secs(3);

/// The nodes of `graph` that read control map `map` (an index into [`CONTROL_MAPS`]) from a
/// scene node.
pub fn readers(graph: &Graph, map: usize) -> Vec<String> {
    let mut nodes: Vec<String> = graph
        .links
        .iter()
        .filter(|l| {
            l.from().socket == CONTROL_MAPS[map]
                && graph
                    .nodes
                    .get(&l.from().node)
                    .is_some_and(|n| n.kind == "scene")
        })
        .map(|l| l.to().node.clone())
        .collect();
    nodes.sort();
    nodes.dedup();
    nodes
}

#[derive(Default)]
pub struct ArtScope {
    /// Graph name → which control maps it reads, for every graph of the project's `graphs/`.
    graphs: Vec<(String, [bool; 4])>,
    scanned: Option<Instant>,
}

impl ArtScope {
    /// Reads the project's graphs again when the last read is older than [`RESCAN`].
    pub fn refresh(&mut self, project_root: &Path) {
        if self.scanned.is_some_and(|t| t.elapsed() < RESCAN) {
            return;
        }
        self.scanned = Some(Instant::now());
        let mut files: Vec<_> = std::fs::read_dir(project_root.join("graphs"))
            .map(|d| d.flatten().map(|e| e.path()).collect())
            .unwrap_or_default();
        files.retain(|p| p.extension().is_some_and(|e| e == "ron"));
        files.sort();
        self.graphs = files
            .iter()
            .filter_map(|p| {
                let g = crate::graph::load(p).ok()?;
                let name = p.file_stem()?.to_string_lossy().to_string();
                Some((name, std::array::from_fn(|m| !readers(&g, m).is_empty())))
            })
            .collect();
    }

    /// The graphs of the project that read channel `channel`'s control map.
    pub fn graphs_reading(&self, channel: usize) -> Vec<&str> {
        let map = channel / 3;
        self.graphs
            .iter()
            .filter(|(_, reads)| reads.get(map).copied().unwrap_or(false))
            .map(|(n, _)| n.as_str())
            .collect()
    }
}

/// A channel's name with where it lives and who reads it, e.g.
/// `pigment.density — pigment_ctrl.b (oil, watercolor)`.
pub fn channel_label(channel: usize, graphs: &[&str]) -> String {
    let name = CHANNELS[channel.min(CHANNELS.len() - 1)];
    let socket = CONTROL_MAPS[(channel / 3).min(3)];
    let component = ["r", "g", "b"][channel % 3];
    let readers = if graphs.is_empty() {
        "no graph reads it".to_string()
    } else {
        graphs.join(", ")
    };
    format!("{name} — {socket}.{component} ({readers})")
}

/// What the open graph does with a channel: the nodes that read its map, or that none do.
pub fn open_graph_use(graph: &Graph, channel: usize) -> String {
    let nodes = readers(graph, (channel / 3).min(3));
    if nodes.is_empty() {
        "this graph does not read it: paint here changes nothing in this style".to_string()
    } else {
        format!("read in this graph by {}", nodes.join(", "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_name_the_map_component_and_the_graphs() {
        assert_eq!(
            channel_label(2, &["oil", "watercolor"]),
            "pigment.density — pigment_ctrl.b (oil, watercolor)"
        );
        assert_eq!(
            channel_label(9, &[]),
            "abstraction.detail — abstraction_ctrl.r (no graph reads it)"
        );
    }
}
