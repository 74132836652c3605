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
        now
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

    pub fn graph(&self) -> &Graph {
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
        match self.try_edit(gesture, |g| Ok::<R, String>(f(g))) {
            Ok(r) => r,
            Err(_) => unreachable!("an infallible edit failed"),
        }
    }

    /// Applies an edit that may refuse; a refused edit leaves the graph as it was.
    pub fn try_edit<R, E>(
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
        self.edit(None, |g| *g = graph);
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
