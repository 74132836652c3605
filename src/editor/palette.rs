//! The add-node search palette: type to rank kinds by how well their name matches (fuzzy),
//! without text kinds grouped by category; optionally only the kinds that fit a dropped wire.

use crate::graph::group::Kinds;
use crate::registry::{NodeKind, SocketType};
use std::borrow::Cow;

/// Restricts the palette to kinds that can take a dropped wire.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Filter {
    /// Kinds with an input of this type (a wire dragged out of an output).
    TakesInput(SocketType),
    /// Kinds with an output of this type (a wire dragged out of an input).
    GivesOutput(SocketType),
}

/// A fuzzy matcher over short names: the typed letters in order, word starts and runs of
/// consecutive letters scored higher (Helix's matcher).
pub struct Fuzzy {
    matcher: nucleo_matcher::Matcher,
    pattern: nucleo_matcher::pattern::Pattern,
    buffer: Vec<char>,
}

impl Fuzzy {
    pub fn new(needle: &str) -> Fuzzy {
        use nucleo_matcher::pattern::{CaseMatching, Normalization, Pattern};
        Fuzzy {
            matcher: nucleo_matcher::Matcher::new(nucleo_matcher::Config::DEFAULT),
            pattern: Pattern::parse(needle, CaseMatching::Ignore, Normalization::Smart),
            buffer: Vec::new(),
        }
    }

    /// How well `text` matches (higher is better), `None` when it does not.
    pub fn score(&mut self, text: &str) -> Option<u32> {
        let haystack = nucleo_matcher::Utf32Str::new(text, &mut self.buffer);
        self.pattern.score(haystack, &mut self.matcher)
    }
}

/// Kinds matching the search text and the filter. With no text: in category order, then name.
/// With text: kinds whose name or label match it (fuzzily: the letters in order) first, best
/// match first and shorter names before longer ones on a tie; then kinds whose description
/// alone contains it.
pub fn matches<'r>(
    kinds: impl Into<Kinds<'r>>,
    search: &str,
    filter: Option<Filter>,
) -> Vec<Cow<'r, NodeKind>> {
    let kinds = kinds.into();
    // The registry's kinds, then the groups in scope (inline and library) as the nodes
    // they make; a group whose interface is broken is left out (its file's error says why).
    let mut all: Vec<Cow<'r, NodeKind>> =
        kinds.registry.kinds.values().map(Cow::Borrowed).collect();
    all.extend(
        kinds
            .group_names()
            .iter()
            .filter_map(|g| kinds.get(&crate::graph::group::group_kind(g))),
    );
    let needle = search.trim();
    let fits = |k: &NodeKind| match filter {
        None => true,
        Some(Filter::TakesInput(t)) => k.desc.inputs.iter().any(|s| s.ty == t),
        Some(Filter::GivesOutput(t)) => k.desc.outputs.iter().any(|s| s.ty == t),
    };
    if needle.is_empty() {
        let mut kinds: Vec<Cow<NodeKind>> = all.into_iter().filter(|k| fits(k)).collect();
        kinds.sort_by(|a, b| (a.desc.category, &a.desc.name).cmp(&(b.desc.category, &b.desc.name)));
        return kinds;
    }
    let mut fuzzy = Fuzzy::new(needle);
    let lower = needle.to_lowercase();
    // (0: name or label, 1: description only; score; the kind)
    let mut ranked: Vec<(u8, u32, Cow<NodeKind>)> = Vec::new();
    for kind in all.into_iter().filter(|k| fits(k)) {
        let d = &kind.desc;
        let name = fuzzy.score(&d.name).max(fuzzy.score(&d.label));
        match name {
            Some(score) => ranked.push((0, score, kind)),
            None if d.doc.to_lowercase().contains(&lower) => ranked.push((1, 0, kind)),
            None => {}
        }
    }
    ranked.sort_by(|(ta, sa, a), (tb, sb, b)| {
        ta.cmp(tb)
            .then(sb.cmp(sa))
            .then(a.desc.name.len().cmp(&b.desc.name.len()))
            .then(a.desc.name.cmp(&b.desc.name))
    });
    ranked.into_iter().map(|(_, _, k)| k).collect()
}

/// A search field that takes the keyboard when it opens (empty); true when Enter was pressed
/// in it this frame.
pub fn search_field(ui: &mut egui::Ui, search: &mut String, id: &str, hint: &str) -> bool {
    let field = ui.add(
        egui::TextEdit::singleline(search)
            .hint_text(hint)
            .id(egui::Id::new(id)),
    );
    if !field.has_focus() && search.is_empty() {
        field.request_focus();
    }
    field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter))
}

/// Shows the search field and the matching kinds; returns the kind picked (click, or Enter for
/// the first match).
pub fn show(
    ui: &mut egui::Ui,
    registry: Kinds,
    search: &mut String,
    filter: Option<Filter>,
) -> Option<String> {
    let enter = search_field(ui, search, "atelier.palette.search", "search node kinds");
    let found = matches(registry, search, filter);
    if enter && let Some(first) = found.first() {
        return Some(first.desc.name.clone());
    }
    let mut picked = None;
    egui::ScrollArea::vertical()
        .max_height(320.0)
        .show(ui, |ui| {
            let ranked = !search.trim().is_empty();
            let mut category = None;
            for kind in &found {
                let d = &kind.desc;
                // Ranked results keep their order; the category is named on hover instead.
                if !ranked && category != Some(d.category) {
                    category = Some(d.category);
                    ui.label(
                        egui::RichText::new(format!("{:?}", d.category))
                            .weak()
                            .small(),
                    );
                }
                let label = if d.label.is_empty() {
                    &d.name
                } else {
                    &d.label
                };
                if ui
                    .button(label.as_str())
                    .on_hover_text(format!("`{}` ({:?}): {}", d.name, d.category, d.doc))
                    .clicked()
                {
                    picked = Some(d.name.clone());
                }
            }
            if found.is_empty() {
                ui.label("no kind matches");
            }
        });
    picked
}
