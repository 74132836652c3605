//! The open graph and its scene's art direction, with one undo history for both. Every edit
//! goes through [`Document::edit`] or [`Document::edit_art`], which snapshot first, so undo
//! and redo restore the exact graph (ids, positions, values) and the exact painted values,
//! material overrides and proxies, whatever the edit was.
//!
//! The document is the one owner of the open graph. What is on disk is kept as a fingerprint
//! of the file's text, not as a second graph: "unsaved" means "saving would write something
//! else".

use crate::graph::{self, Graph, GraphFileError};
use crate::project::LoadedGraph;
use crate::scene::art::SceneArt;
use std::cell::Cell;
use std::hash::{DefaultHasher, Hash, Hasher};
use std::path::{Path, PathBuf};

#[derive(Clone)]
struct Snapshot {
    graph: Graph,
    art: SceneArt,
}

/// How many steps undo keeps; older ones are dropped.
const HISTORY: usize = 256;

/// A fingerprint of the text a graph saves as (its debug form if it cannot be written, which
/// then never matches a saved file).
fn fingerprint(graph: &Graph) -> u64 {
    let mut hasher = DefaultHasher::new();
    match graph::to_ron_string(graph) {
        Ok(text) => text.hash(&mut hasher),
        Err(e) => format!("unsaveable: {e}").hash(&mut hasher),
    }
    hasher.finish()
}

pub struct Document {
    loaded: LoadedGraph,
    /// The art direction of the scene the graph renders (its sidecar file).
    pub art: SceneArt,
    /// Where the art direction is saved; `None`: no scene, or its sidecar could not be read
    /// (then nothing is written over it).
    art_path: Option<PathBuf>,
    saved_art: SceneArt,
    undo: Vec<Snapshot>,
    redo: Vec<Snapshot>,
    /// The gesture (a slider drag, a node drag) the last undo step belongs to: further edits
    /// of the same gesture join that step instead of making one step per frame.
    gesture: Option<String>,
    /// The fingerprint of the graph's file as last loaded or saved, for the unsaved mark.
    saved: u64,
    /// The fingerprint of the graph at a revision, computed when asked (not every edit).
    current: Cell<Option<(u64, u64)>>,
    /// Bumped on every change of the graph (not of the art direction), so the canvas knows
    /// when to rebuild.
    revision: u64,
    /// The inline groups entered, outermost first (the breadcrumb); empty: the graph itself.
    view: Vec<String>,
    /// For each entered group, its body when it is a library group (shared by every graph
    /// using it, so shown read-only); `None` for an inline group, read from the graph.
    shared: Vec<Option<Graph>>,
    /// The body of the innermost group entered, as a graph: what the canvas shows and edits.
    /// Each edit of it is written back into the group, as one undo step of the whole graph.
    view_graph: Graph,
}

impl Document {
    pub fn new(loaded: LoadedGraph) -> Document {
        Document {
            saved: fingerprint(&loaded.graph),
            current: Cell::new(None),
            loaded,
            art: SceneArt::new(),
            art_path: None,
            saved_art: SceneArt::new(),
            undo: Vec::new(),
            redo: Vec::new(),
            gesture: None,
            revision: 0,
            view: Vec::new(),
            shared: Vec::new(),
            view_graph: Graph::new(""),
        }
    }

    /// Reads the art direction of the scene at `scene` (its sidecar); on failure editing art
    /// stays off so the unreadable file is never overwritten.
    pub fn open_art(&mut self, scene: &Path) -> Result<(), String> {
        let path = crate::scene::art::path_for(scene);
        self.art_path = None;
        let art = SceneArt::read(&path)?;
        self.art = art.clone();
        self.saved_art = art;
        self.art_path = Some(path);
        Ok(())
    }

    /// The sidecar file art direction is saved to, if art can be edited.
    pub fn art_path(&self) -> Option<&Path> {
        self.art_path.as_deref()
    }

    /// Applies an edit to the art direction; `gesture` joins the edits of one brush stroke
    /// or drag into one undo step.
    pub fn edit_art<R>(&mut self, gesture: Option<&str>, f: impl FnOnce(&mut SceneArt) -> R) -> R {
        // A dab of a stroke already under way joins its step: no snapshot to take.
        if gesture.is_some() && self.gesture.as_deref() == gesture {
            let r = f(&mut self.art);
            self.art.tidy();
            return r;
        }
        let before = self.snapshot();
        let r = f(&mut self.art);
        self.art.tidy();
        if self.art != before.art {
            self.push_step(before, gesture);
        }
        r
    }

    fn snapshot(&self) -> Snapshot {
        Snapshot {
            graph: self.loaded.graph.clone(),
            art: self.art.clone(),
        }
    }

    fn restore(&mut self, s: Snapshot) -> Snapshot {
        let now = self.snapshot();
        self.loaded.graph = s.graph;
        self.art = s.art;
        self.refresh_view();
        now
    }

    /// Re-reads the entered group's body from the graph (after undo, redo or a reload); leaves
    /// groups that no longer exist.
    fn refresh_view(&mut self) {
        while let Some(name) = self.view.last() {
            if let Some(Some(body)) = self.shared.last() {
                self.view_graph = body.clone();
                return;
            }
            match self.loaded.graph.groups.get(name) {
                Some(group) => {
                    self.view_graph = group.body(name);
                    return;
                }
                None => {
                    self.view.pop();
                    self.shared.pop();
                }
            }
        }
    }

    /// Enters the library group `name`, whose body is `body`: shown, not edited (its file is
    /// shared by every graph that uses it).
    pub fn enter_shared(&mut self, name: &str, body: Graph) {
        self.view_graph = body.clone();
        self.view.push(name.to_string());
        self.shared.push(Some(body));
        self.gesture = None;
        self.revision += 1;
    }

    /// Takes the library groups' new bodies (`body_of` gives `None` for one that went: the
    /// view leaves it).
    pub fn refresh_shared(&mut self, body_of: impl Fn(&str) -> Option<Graph>) {
        for i in 0..self.view.len() {
            if self.shared[i].is_some() {
                match body_of(&self.view[i]) {
                    Some(body) => self.shared[i] = Some(body),
                    None => {
                        self.view.truncate(i);
                        self.shared.truncate(i);
                        break;
                    }
                }
            }
        }
        self.revision += 1;
        self.refresh_view();
    }

    /// The library group shown, if the canvas is inside one (then nothing can be edited).
    pub fn read_only(&self) -> Option<&str> {
        self.view
            .iter()
            .zip(&self.shared)
            .find(|(_, s)| s.is_some())
            .map(|(name, _)| name.as_str())
    }

    fn read_only_refusal(&self) -> Option<crate::graph::edit::EditError> {
        self.read_only()
            .map(|name| crate::graph::edit::EditError::ReadOnly {
                group: name.to_string(),
            })
    }

    /// The groups entered, outermost first (empty: the graph itself).
    pub fn view(&self) -> &[String] {
        &self.view
    }

    /// Enters the inline group `name` (from the current view); false when the graph has no
    /// such inline group.
    pub fn enter(&mut self, name: &str) -> bool {
        let Some(group) = self.loaded.graph.groups.get(name) else {
            return false;
        };
        self.view_graph = group.body(name);
        self.view.push(name.to_string());
        self.shared.push(None);
        self.gesture = None;
        self.revision += 1;
        true
    }

    /// Leaves groups until `depth` remain entered (0: back to the graph).
    pub fn leave_to(&mut self, depth: usize) {
        if depth >= self.view.len() {
            return;
        }
        self.view.truncate(depth);
        self.shared.truncate(depth);
        self.gesture = None;
        self.revision += 1;
        self.refresh_view();
    }

    /// The prefix of flat node ids of the entered group (`edges/` for a group used by node
    /// `edges`): the path of the first group node along the breadcrumb. `Some("")` for the
    /// graph itself; `None` when an entered group is used by no node, so nothing of it runs.
    pub fn view_prefix(&self) -> Option<String> {
        let mut prefix = String::new();
        let mut nodes = &self.loaded.graph.nodes;
        for (name, shared) in self.view.iter().zip(&self.shared) {
            let kind = crate::graph::group::group_kind(name);
            let (id, _) = nodes.iter().find(|(_, n)| n.kind == kind)?;
            prefix.push_str(id);
            prefix.push('/');
            nodes = match shared {
                Some(body) => &body.nodes,
                None => &self.loaded.graph.groups.get(name)?.nodes,
            };
        }
        Some(prefix)
    }

    fn push_step(&mut self, before: Snapshot, gesture: Option<&str>) {
        let joins = gesture.is_some() && self.gesture.as_deref() == gesture;
        if !joins {
            self.undo.push(before);
            if self.undo.len() > HISTORY {
                self.undo.remove(0);
            }
        }
        self.gesture = gesture.map(str::to_string);
        self.redo.clear();
    }

    /// What the canvas shows: the body of the entered group, else the graph.
    pub fn graph(&self) -> &Graph {
        if self.view.is_empty() {
            &self.loaded.graph
        } else {
            &self.view_graph
        }
    }

    /// The whole graph (what is saved, compiled and rendered), whichever group is entered.
    pub fn root(&self) -> &Graph {
        &self.loaded.graph
    }

    /// The graph with the file it came from (scenes and images resolve against its folder).
    pub fn loaded(&self) -> &LoadedGraph {
        &self.loaded
    }

    /// Bumped on every change of the graph (not of the art direction).
    pub fn revision(&self) -> u64 {
        self.revision
    }

    fn current_fingerprint(&self) -> u64 {
        match self.current.get() {
            Some((revision, f)) if revision == self.revision => f,
            _ => {
                let f = fingerprint(&self.loaded.graph);
                self.current.set(Some((self.revision, f)));
                f
            }
        }
    }

    pub fn path(&self) -> &Path {
        &self.loaded.path
    }

    pub fn is_dirty(&self) -> bool {
        self.graph_dirty() || self.art_dirty()
    }

    /// Whether the graph has edits that are not in its file.
    pub fn graph_dirty(&self) -> bool {
        self.current_fingerprint() != self.saved
    }

    /// Whether the art direction has edits that are not in its sidecar file.
    pub fn art_dirty(&self) -> bool {
        self.art != self.saved_art
    }

    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    /// Applies an edit that cannot fail. `gesture` joins consecutive edits of one drag into
    /// one undo step. An edit that changes nothing leaves no step.
    pub fn edit<R>(&mut self, gesture: Option<&str>, f: impl FnOnce(&mut Graph) -> R) -> R {
        if self.read_only().is_some() {
            // Inside a library group nothing is written (a node dragged there springs back).
            let mut scratch = self.view_graph.clone();
            return f(&mut scratch);
        }
        match self.try_edit(gesture, |g| Ok::<R, String>(f(g))) {
            Ok(r) => r,
            Err(_) => unreachable!("an infallible edit failed"),
        }
    }

    /// Applies an edit that may refuse; a refused edit leaves the graph as it was.
    pub fn try_edit<R, E: From<crate::graph::edit::EditError>>(
        &mut self,
        gesture: Option<&str>,
        f: impl FnOnce(&mut Graph) -> Result<R, E>,
    ) -> Result<R, E> {
        if let Some(why) = self.read_only_refusal() {
            return Err(E::from(why));
        }
        let Some(name) = self.view.last().cloned() else {
            return self.try_edit_root(gesture, f);
        };
        let mut body = self.view_graph.clone();
        let result = f(&mut body)?;
        if body == self.view_graph {
            return Ok(result);
        }
        self.try_edit_root(gesture, |g| {
            if let Some(group) = g.groups.get_mut(&name) {
                group.set_body(&body);
            }
            Ok::<(), E>(())
        })?;
        self.refresh_view();
        Ok(result)
    }

    /// An edit of the graph with the groups kept apart: `f` gets what the canvas shows (the
    /// entered group's body, or the graph without its groups) and the graph's inline groups,
    /// so it can make a group of part of either.
    pub fn try_edit_with_groups<R, E: From<crate::graph::edit::EditError>>(
        &mut self,
        gesture: Option<&str>,
        f: impl FnOnce(
            &mut Graph,
            &mut std::collections::BTreeMap<String, crate::graph::Group>,
        ) -> Result<R, E>,
    ) -> Result<R, E> {
        if let Some(why) = self.read_only_refusal() {
            return Err(E::from(why));
        }
        let view = self.view.last().cloned();
        let mut body = self.graph().clone();
        let result = self.try_edit_root(gesture, |g| {
            let mut groups = std::mem::take(&mut g.groups);
            let r = match &view {
                None => f(g, &mut groups),
                Some(name) => {
                    let r = f(&mut body, &mut groups);
                    if let Some(group) = groups.get_mut(name) {
                        group.set_body(&body);
                    }
                    r
                }
            };
            g.groups = groups;
            r
        });
        self.refresh_view();
        result
    }

    /// An edit of the whole graph, whichever group is entered (its scene, a reload).
    pub fn edit_root<R>(&mut self, gesture: Option<&str>, f: impl FnOnce(&mut Graph) -> R) -> R {
        let r = match self.try_edit_root(gesture, |g| Ok::<R, String>(f(g))) {
            Ok(r) => r,
            Err(_) => unreachable!("an infallible edit failed"),
        };
        self.refresh_view();
        r
    }

    /// [`Document::try_edit`] of the whole graph, whichever group is entered.
    pub fn try_edit_root<R, E>(
        &mut self,
        gesture: Option<&str>,
        f: impl FnOnce(&mut Graph) -> Result<R, E>,
    ) -> Result<R, E> {
        let before = self.snapshot();
        let result = f(&mut self.loaded.graph);
        if result.is_err() {
            self.loaded.graph = before.graph;
            return result;
        }
        if self.loaded.graph == before.graph {
            return result;
        }
        self.push_step(before, gesture);
        self.revision += 1;
        self.refresh_view();
        result
    }

    /// Ends the current gesture (pointer released): the next edit starts a new undo step.
    pub fn end_gesture(&mut self) {
        self.gesture = None;
    }

    pub fn undo(&mut self) -> bool {
        let Some(previous) = self.undo.pop() else {
            return false;
        };
        let now = self.restore(previous);
        self.redo.push(now);
        self.gesture = None;
        self.revision += 1;
        true
    }

    pub fn redo(&mut self) -> bool {
        let Some(next) = self.redo.pop() else {
            return false;
        };
        let now = self.restore(next);
        self.undo.push(now);
        self.gesture = None;
        self.revision += 1;
        true
    }

    /// Replaces the graph with the version on disk (hot reload), as an undoable step.
    pub fn replace_from_disk(&mut self, graph: Graph) {
        self.saved = fingerprint(&graph);
        self.edit_root(None, |g| *g = graph);
    }

    /// Saves atomically (write beside, then rename): a failed save keeps the old file.
    pub fn save(&mut self) -> Result<(), GraphFileError> {
        graph::save(&self.loaded.graph, &self.loaded.path)?;
        self.saved = self.current_fingerprint();
        Ok(())
    }

    /// Treats what is in memory as saved without writing it: the user discarded the edits and
    /// the document is about to be replaced (another graph opens, or the editor quits), so
    /// no autosave keeps them.
    pub fn forget_edits(&mut self) {
        self.saved = self.current_fingerprint();
        self.saved_art = self.art.clone();
    }

    /// Saves the art direction to the scene's sidecar (atomically; none left: removed).
    pub fn save_art(&mut self) -> Result<(), String> {
        let Some(path) = &self.art_path else {
            return Ok(());
        };
        if !self.art_dirty() {
            return Ok(());
        }
        self.art.write(path)?;
        self.saved_art = self.art.clone();
        Ok(())
    }

    /// Saves under a new path, which becomes the document's path.
    pub fn save_as(&mut self, path: PathBuf) -> Result<(), GraphFileError> {
        graph::save(&self.loaded.graph, &path)?;
        self.loaded.path = path;
        self.saved = self.current_fingerprint();
        self.revision += 1;
        Ok(())
    }
}
