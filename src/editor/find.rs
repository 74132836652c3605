//! Find node (Ctrl+F): the graph's nodes ranked by how well the typed letters match their id,
//! their kind's label or their kind; picking one brings it to the middle of the canvas and
//! into the inspector.

use super::palette::Fuzzy;
use crate::graph::Graph;
use crate::graph::group::Kinds;

/// The ids of the nodes matching `search`, best first (all of them, by id, without text).
pub fn matches(graph: &Graph, registry: Kinds, search: &str) -> Vec<String> {
    let needle = search.trim();
    if needle.is_empty() {
        return graph.nodes.keys().cloned().collect();
    }
    let mut fuzzy = Fuzzy::new(needle);
    let mut ranked: Vec<(u32, &String)> = graph
        .nodes
        .iter()
        .filter_map(|(id, node)| {
            let label = registry
                .get(&node.kind)
                .map(|k| k.desc.label.clone())
                .unwrap_or_default();
            // The id is what the user named; a match there counts a little more.
            let by_id = fuzzy.score(id).map(|s| s + s / 4);
            let best = by_id
                .max(fuzzy.score(&label))
                .max(fuzzy.score(&node.kind))?;
            Some((best, id))
        })
        .collect();
    ranked.sort_by(|(sa, a), (sb, b)| sb.cmp(sa).then(a.len().cmp(&b.len())).then(a.cmp(b)));
    ranked.into_iter().map(|(_, id)| id.clone()).collect()
}

/// The search field and the matching nodes; returns the node picked (click, or Enter for the
/// first match).
pub fn show(
    ui: &mut egui::Ui,
    graph: &Graph,
    registry: Kinds,
    search: &mut String,
) -> Option<String> {
    let enter =
        super::palette::search_field(ui, search, "atelier.find.search", "node id, kind or label");
    let found = matches(graph, registry, search);
    if enter && let Some(first) = found.first() {
        return Some(first.clone());
    }
    let mut picked = None;
    egui::ScrollArea::vertical()
        .max_height(320.0)
        .show(ui, |ui| {
            for id in &found {
                let kind = graph.nodes.get(id).map(|n| n.kind.as_str()).unwrap_or("");
                if ui
                    .button(format!("{id}  ({kind})"))
                    .on_hover_text("bring it to the middle of the canvas")
                    .clicked()
                {
                    picked = Some(id.clone());
                }
            }
            if found.is_empty() {
                ui.label("no node matches");
            }
        });
    picked
}
