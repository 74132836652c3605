//! Readable layouts of a graph: layers by longest path from the sources (wires run left to
//! right), the order within each layer by barycentres swept down and up a few times (fewer
//! crossings), and the layer sequence wrapped into bands stacked top to bottom so that the whole
//! graph fits a view of the given aspect — a style's 15-to-26-node pipeline is otherwise one
//! row too long to read when fitted. Frames are refitted around the nodes they held.

use super::{Graph, Node};
use std::collections::BTreeMap;

/// Horizontal distance between layers and vertical distance between rows (graph units: the
/// widest node of the editor, title and header buttons, is about 340 wide, 290 tall with its
/// thumbnail).
pub const COLUMN: f32 = 380.0;
pub const ROW: f32 = 320.0;
/// Space between two bands, for the wires that run from the end of one to the next.
const BAND_GAP: f32 = 160.0;
/// Barycentre sweeps (down and up count as one).
const SWEEPS: usize = 4;

/// The longest path from a source to each node; a cycle stops growing after `n` rounds.
fn layers(graph: &Graph) -> BTreeMap<&str, usize> {
    let mut depth: BTreeMap<&str, usize> = graph.nodes.keys().map(|i| (i.as_str(), 0)).collect();
    for _ in 0..graph.nodes.len() {
        let mut changed = false;
        for l in &graph.links {
            let (Some(&f), Some(&t)) = (
                depth.get(l.from().node.as_str()),
                depth.get(l.to().node.as_str()),
            ) else {
                continue;
            };
            if t < f + 1 {
                depth.insert(l.to().node.as_str(), f + 1);
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    depth
}

/// The nodes of each layer, ordered to reduce crossings: each layer sorted by the mean row
/// of its neighbours in the layer before (sweeping down) or after (sweeping up).
fn ordered(graph: &Graph, depth: &BTreeMap<&str, usize>) -> Vec<Vec<String>> {
    let count = depth.values().copied().max().map_or(0, |m| m + 1);
    let mut columns: Vec<Vec<String>> = vec![Vec::new(); count];
    for (id, d) in depth {
        columns[*d].push(id.to_string());
    }
    let neighbours = |id: &str, upstream: bool| -> Vec<&str> {
        graph
            .links
            .iter()
            .filter_map(|l| {
                if upstream && l.to().node == id {
                    Some(l.from().node.as_str())
                } else if !upstream && l.from().node == id {
                    Some(l.to().node.as_str())
                } else {
                    None
                }
            })
            .collect()
    };
    let mut row: BTreeMap<String, f32> = BTreeMap::new();
    let remember = |columns: &Vec<Vec<String>>, row: &mut BTreeMap<String, f32>| {
        for c in columns {
            for (i, id) in c.iter().enumerate() {
                row.insert(id.clone(), i as f32);
            }
        }
    };
    remember(&columns, &mut row);
    for sweep in 0..SWEEPS * 2 {
        let down = sweep % 2 == 0;
        let order: Vec<usize> = if down {
            (1..count).collect()
        } else {
            (0..count.saturating_sub(1)).rev().collect()
        };
        for c in order {
            let mut keyed: Vec<(f32, String)> = columns[c]
                .iter()
                .map(|id| {
                    let rows: Vec<f32> = neighbours(id, down)
                        .iter()
                        .filter_map(|n| row.get(*n).copied())
                        .collect();
                    let key = if rows.is_empty() {
                        row.get(id).copied().unwrap_or(0.0)
                    } else {
                        rows.iter().sum::<f32>() / rows.len() as f32
                    };
                    (key, id.clone())
                })
                .collect();
            keyed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            columns[c] = keyed.into_iter().map(|(_, id)| id).collect();
            for (i, id) in columns[c].iter().enumerate() {
                row.insert(id.clone(), i as f32);
            }
        }
    }
    columns
}

/// How many layers per band make the laid-out graph's width / height closest to `aspect`.
fn layers_per_band(columns: &[Vec<String>], aspect: f32) -> usize {
    let count = columns.len().max(1);
    if !aspect.is_finite() || aspect <= 0.0 {
        return count;
    }
    let mut best = (f32::INFINITY, count);
    for per_band in 1..=count {
        let bands = count.div_ceil(per_band);
        let width = per_band as f32 * COLUMN;
        let height: f32 = columns
            .chunks(per_band)
            .map(|band| band.iter().map(Vec::len).max().unwrap_or(1) as f32 * ROW)
            .sum::<f32>()
            + (bands - 1) as f32 * BAND_GAP;
        // Compare in log space: twice too wide is as bad as twice too tall.
        let error = ((width / height) / aspect).ln().abs();
        if error < best.0 - 1e-6 {
            best = (error, per_band);
        }
    }
    best.1
}

/// Lays `graph` out in layers, wrapped into bands so that it fits a view of `aspect` (width /
/// height; `f32::INFINITY`: one band), and refits each frame around the nodes it held.
pub fn arrange_in(graph: &mut Graph, aspect: f32) {
    let held = frame_members(graph);
    let depth = layers(graph);
    let columns = ordered(graph, &depth);
    let per_band = layers_per_band(&columns, aspect);
    let mut top = 0.0;
    let mut place: BTreeMap<String, (f32, f32)> = BTreeMap::new();
    for band in columns.chunks(per_band.max(1)) {
        let rows = band.iter().map(Vec::len).max().unwrap_or(1);
        for (c, column) in band.iter().enumerate() {
            // Centre short layers on the band's tallest one.
            let offset = (rows - column.len()) as f32 * ROW / 2.0;
            for (r, id) in column.iter().enumerate() {
                place.insert(
                    id.clone(),
                    (c as f32 * COLUMN, top + offset + r as f32 * ROW),
                );
            }
        }
        top += rows as f32 * ROW + BAND_GAP;
    }
    for (id, node) in graph.nodes.iter_mut() {
        if let Some(p) = place.get(id) {
            node.pos = *p;
        }
    }
    refit_frames(graph, &held);
}

/// The nodes each frame holds (their top-left corner inside it).
fn frame_members(graph: &Graph) -> Vec<Vec<String>> {
    graph
        .frames
        .iter()
        .map(|f| {
            graph
                .nodes
                .iter()
                .filter(|(_, n)| {
                    let (x, y) = n.pos;
                    x >= f.pos.0
                        && y >= f.pos.1
                        && x <= f.pos.0 + f.size.0
                        && y <= f.pos.1 + f.size.1
                })
                .map(|(id, _)| id.clone())
                .collect()
        })
        .collect()
}

/// Each frame around the nodes it held before the layout (a margin for its title).
fn refit_frames(graph: &mut Graph, held: &[Vec<String>]) {
    const MARGIN: f32 = 40.0;
    for (frame, members) in graph.frames.iter_mut().zip(held) {
        let nodes: Vec<&Node> = members
            .iter()
            .filter_map(|id| graph.nodes.get(id))
            .collect();
        if nodes.is_empty() {
            continue;
        }
        let min_x = nodes.iter().map(|n| n.pos.0).fold(f32::INFINITY, f32::min);
        let min_y = nodes.iter().map(|n| n.pos.1).fold(f32::INFINITY, f32::min);
        let max_x = nodes
            .iter()
            .map(|n| n.pos.0)
            .fold(f32::NEG_INFINITY, f32::max)
            + COLUMN;
        let max_y = nodes
            .iter()
            .map(|n| n.pos.1)
            .fold(f32::NEG_INFINITY, f32::max)
            + ROW;
        frame.pos = (min_x - MARGIN, min_y - MARGIN * 2.0);
        frame.size = (max_x - min_x + MARGIN * 2.0, max_y - min_y + MARGIN * 3.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::SocketRef;

    /// A chain of `n` nodes, each feeding the next.
    fn chain(n: usize) -> Graph {
        let mut g = Graph::new("chain");
        for i in 0..n {
            g.nodes.insert(format!("n{i:02}"), Node::new("k"));
            if i > 0 {
                g.connect(
                    SocketRef::new(format!("n{:02}", i - 1), "color"),
                    SocketRef::new(format!("n{i:02}"), "color"),
                );
            }
        }
        g
    }

    fn bounds(g: &Graph) -> (f32, f32) {
        let xs = g.nodes.values().map(|n| n.pos.0);
        let ys = g.nodes.values().map(|n| n.pos.1);
        let (x0, x1) = xs.fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
        let (y0, y1) = ys.fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), y| {
            (a.min(y), b.max(y))
        });
        (x1 - x0 + COLUMN, y1 - y0 + ROW)
    }

    #[test]
    fn a_long_chain_wraps_into_bands_that_fit_the_view() {
        let mut g = chain(16);
        arrange_in(&mut g, 4.0 / 3.0);
        let (w, h) = bounds(&g);
        assert!((w / h) > 0.6 && (w / h) < 3.0, "{w} x {h}");
        // Sources first within a band, bands top to bottom.
        assert!(g.nodes["n00"].pos.0 < g.nodes["n01"].pos.0);
        assert!(g.nodes["n15"].pos.1 > g.nodes["n00"].pos.1);
        // One band when the view is very wide.
        let mut wide = chain(16);
        arrange_in(&mut wide, f32::INFINITY);
        assert!(wide.nodes.values().all(|n| n.pos.1 == 0.0));
    }

    #[test]
    fn no_two_nodes_share_a_place() {
        let mut g = chain(9);
        // A branch beside the chain.
        g.nodes.insert("side".into(), Node::new("k"));
        g.connect(
            SocketRef::new("n02", "color"),
            SocketRef::new("side", "color"),
        );
        g.connect(
            SocketRef::new("side", "color"),
            SocketRef::new("n08", "mask"),
        );
        arrange_in(&mut g, 1.0);
        let places: std::collections::BTreeSet<(i64, i64)> = g
            .nodes
            .values()
            .map(|n| (n.pos.0 as i64, n.pos.1 as i64))
            .collect();
        assert_eq!(places.len(), g.nodes.len());
    }

    #[test]
    fn barycentre_sweeps_untangle_two_crossed_pairs() {
        // a→d, b→c with a above b: sorted by their sources, c and d swap so nothing crosses.
        let mut g = Graph::new("x");
        for id in ["a", "b", "c", "d"] {
            g.nodes.insert(id.into(), Node::new("k"));
        }
        g.connect(SocketRef::new("a", "o"), SocketRef::new("d", "i"));
        g.connect(SocketRef::new("b", "o"), SocketRef::new("c", "i"));
        arrange_in(&mut g, f32::INFINITY);
        let y = |id: &str| g.nodes[id].pos.1;
        assert_eq!(y("a") < y("b"), y("d") < y("c"), "the wires cross");
    }
}
