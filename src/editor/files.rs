//! What the editor reads and writes: saving and opening graphs, the scene's art-direction
//! sidecar, autosave and crash recovery, style and material presets, and hot reload of the
//! project's files (whose errors badge exactly the kinds they name).

use super::canvas::Canvas;
use super::document::Document;
use super::presets::{self, ShelfAction};
use super::recovery;
use super::state::{EditorApp, LogLevel};
use crate::reload::LiveProject;
use crate::render::RenderRequest;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// A recovery file found at start, offered to the user.
#[derive(Debug, Clone)]
pub struct RecoveryOffer {
    pub path: PathBuf,
    pub graph: crate::graph::Graph,
    /// Unsaved art direction of the scene (paint, proxies, materials), if any was autosaved.
    pub art: Option<crate::scene::art::SceneArt>,
}

/// Autosave and recovery.
pub(super) struct Files {
    pub(super) recovery_offer: Option<RecoveryOffer>,
    recovery_dir: Option<PathBuf>,
    autosave_every: Duration,
    last_autosave: Instant,
    /// Set when a close was requested (unsaved edits are then in the recovery file).
    close_requested: bool,
    /// What waits for the answer to "save the edits?" (`super::prompt`).
    pub(super) pending: Option<super::prompt::Replacing>,
    /// Quit was allowed: close the window on the next frame.
    pub(super) quit: bool,
    /// The window is closing with the user's consent.
    pub(super) closing: bool,
    /// The graph's file changed on disk while the graph had unsaved edits (both kept).
    pub(super) changed_on_disk: bool,
}

impl Files {
    pub(super) fn new(recovery_dir: Option<PathBuf>, autosave_every: Duration) -> Files {
        Files {
            recovery_offer: None,
            recovery_dir,
            autosave_every,
            last_autosave: Instant::now(),
            close_requested: false,
            pending: None,
            quit: false,
            closing: false,
            changed_on_disk: false,
        }
    }
}

/// Removes a file that may not exist (a recovery file, a preset's thumbnail).
fn remove_if_there(path: &Path) {
    let _ = std::fs::remove_file(path);
}

impl EditorApp {
    pub fn save(&mut self) {
        if let Err(e) = self.doc.save_art() {
            self.log(
                LogLevel::Error,
                format!("art direction not saved (the file on disk is unchanged): {e}"),
            );
        }
        match self.doc.save() {
            Ok(()) => {
                self.log(
                    LogLevel::Info,
                    format!("saved {}", self.doc.path().display()),
                );
                let path = self.doc.path().to_path_buf();
                self.settings.now.remember(&path);
                self.files.changed_on_disk = false;
                if let Some(dir) = &self.files.recovery_dir {
                    remove_if_there(&recovery::file_for(dir, self.doc.path()));
                    remove_if_there(&recovery::art_file_for(dir, self.doc.path()));
                }
            }
            Err(e) => self.log(
                LogLevel::Error,
                format!("not saved (the file on disk is unchanged): {e}"),
            ),
        }
    }

    /// Replaces the graph with its file on disk, as an undoable step (the user chose the
    /// file's version over unsaved edits).
    pub(super) fn reload_from_disk(&mut self) {
        let path = self.doc.path().to_path_buf();
        match crate::graph::load(&path) {
            Ok(graph) => {
                self.doc.replace_from_disk(graph);
                self.files.changed_on_disk = false;
                self.changed();
                self.log(
                    LogLevel::Info,
                    format!("reloaded {} from disk", path.display()),
                );
            }
            Err(e) => self.log(
                LogLevel::Error,
                format!("not reloaded (the graph in the editor is unchanged): {e}"),
            ),
        }
    }

    /// Saves the graph under a new name (Save As…): the scene path is rebased for the new
    /// folder, the recovery files of the old name go, and the new name is remembered.
    pub fn save_as(&mut self, path: &Path) {
        let mut path = path.to_path_buf();
        if path.extension().is_none() {
            path.set_extension("ron");
        }
        let canonical_dir = |p: &Path| {
            p.parent()
                .map(|d| std::fs::canonicalize(d).unwrap_or_else(|_| d.to_path_buf()))
        };
        let (old_dir, new_dir) = (canonical_dir(self.doc.path()), canonical_dir(&path));
        let scene = self.doc.root().scene.clone();
        let mut rebased = false;
        if let (Some(old), Some(new)) = (old_dir, new_dir)
            && old != new
            && !scene.is_empty()
        {
            let absolute = std::fs::canonicalize(old.join(&scene)).unwrap_or(old.join(&scene));
            let relative = super::presets::relative(&new, &absolute)
                .to_string_lossy()
                .replace('\\', "/");
            self.doc.edit_root(None, |g| g.scene = relative);
            rebased = true;
        }
        let old_path = self.doc.path().to_path_buf();
        if let Err(e) = self.doc.save_art() {
            self.log(
                LogLevel::Error,
                format!("art direction not saved (the file on disk is unchanged): {e}"),
            );
        }
        match self.doc.save_as(path.clone()) {
            Ok(()) => {
                self.log(LogLevel::Info, format!("saved as {}", path.display()));
                if let Some(dir) = &self.files.recovery_dir {
                    remove_if_there(&recovery::file_for(dir, &old_path));
                    remove_if_there(&recovery::art_file_for(dir, &old_path));
                }
                self.settings.now.remember(&path);
            }
            Err(e) => {
                if rebased {
                    // The scene path stays as the old folder needs it.
                    self.doc.undo();
                }
                self.log(
                    LogLevel::Error,
                    format!("not saved as {} (nothing was written): {e}", path.display()),
                )
            }
        }
    }

    /// Removes the current graph's recovery files (its edits were discarded on purpose).
    pub(super) fn forget_recovery(&mut self) {
        if let Some(dir) = &self.files.recovery_dir {
            remove_if_there(&recovery::file_for(dir, self.doc.path()));
            remove_if_there(&recovery::art_file_for(dir, self.doc.path()));
        }
    }

    /// Opens another graph (callers ask first about unsaved edits: `super::prompt`); what is
    /// unsaved of the current one stays in its recovery file.
    pub fn open(&mut self, path: &Path) {
        self.autosave_now();
        let root = self.session.project.root.clone();
        match LiveProject::open(&root, path, self.session.scene.clone()) {
            Ok((session, loaded)) => {
                self.doc = Document::new(loaded);
                // Another scene may not have the clip that played.
                self.renderer.set_animation(None);
                self.session = session;
                self.open_art();
                self.canvas = Canvas::default();
                self.preview.viewed = None;
                self.focus = None;
                self.preview.orbit = None;
                self.preview.thumbs.clear();
                self.preview.node_errors.clear();
                self.offer_recovery();
                self.changed();
                self.files.changed_on_disk = false;
                self.settings.now.remember(path);
                self.log(LogLevel::Info, format!("opened {}", path.display()));
            }
            Err(e) => self.log(LogLevel::Error, format!("not opened: {e}")),
        }
    }

    /// Reads the scene's art-direction sidecar into the document (after opening a graph).
    pub(super) fn open_art(&mut self) {
        let Some(scene) = self.scene_path() else {
            return;
        };
        self.renderer.set_scene_art(&scene, None);
        if let Err(e) = self.doc.open_art(&scene) {
            self.log(
                LogLevel::Error,
                format!("{e}; art direction is read-only until the file is fixed"),
            );
        }
    }

    pub(super) fn offer_recovery(&mut self) {
        let Some(dir) = &self.files.recovery_dir else {
            return;
        };
        let path = recovery::file_for(dir, self.doc.path());
        let art_path = recovery::art_file_for(dir, self.doc.path());
        let graph = match recovery::read(&path) {
            Ok(g) => g,
            Err(e) => {
                self.log(LogLevel::Warning, e);
                return;
            }
        };
        let art = match recovery::read_art(&art_path) {
            Ok(a) => a.filter(|a| *a != self.doc.art && self.doc.art_path().is_some()),
            Err(e) => {
                self.log(LogLevel::Warning, e);
                None
            }
        };
        let graph_changed = graph.as_ref().is_some_and(|g| g != self.doc.root());
        if graph_changed || art.is_some() {
            let shown = if graph.is_some() { path } else { art_path };
            self.files.recovery_offer = Some(RecoveryOffer {
                path: shown,
                graph: graph.unwrap_or_else(|| self.doc.root().clone()),
                art,
            });
        }
    }

    /// Takes the recovered graph as an undoable edit (saving is the user's choice).
    pub fn accept_recovery(&mut self) {
        if let Some(offer) = self.files.recovery_offer.take() {
            self.doc.edit_root(None, |g| *g = offer.graph.clone());
            if let Some(art) = offer.art {
                self.doc.end_gesture();
                self.doc.edit_art(None, |a| *a = art);
            }
            self.changed();
            self.log(
                LogLevel::Info,
                format!("recovered unsaved edits from {}", offer.path.display()),
            );
        }
    }

    pub fn discard_recovery(&mut self) {
        if self.files.recovery_offer.take().is_some()
            && let Some(dir) = &self.files.recovery_dir
        {
            remove_if_there(&recovery::file_for(dir, self.doc.path()));
            remove_if_there(&recovery::art_file_for(dir, self.doc.path()));
        }
    }

    /// Applies the project's changed files: kinds reload (a failure badges exactly the kinds
    /// it names), the graph is replaced from disk as an undoable step unless it has unsaved
    /// edits, assets re-upload.
    pub(super) fn poll_reload(&mut self) {
        let changed = match self.session.wait(Duration::ZERO) {
            Ok(c) => c,
            Err(e) => {
                self.log(LogLevel::Error, e.to_string());
                return;
            }
        };
        if changed.is_empty() {
            return;
        }
        self.apply_changed_files(&changed);
    }

    /// Applies changed project files as hot reload does (the watcher's, or files the editor
    /// wrote itself, such as a new kind).
    pub(super) fn apply_changed_files(&mut self, changed: &[PathBuf]) {
        let unsaved = self.doc.is_dirty();
        let (report, from_disk) =
            self.session
                .apply(changed, self.doc.loaded(), unsaved, &mut self.renderer);
        let root = self.session.project.root.clone();
        for k in &report.kinds {
            self.preview.kind_errors.remove(k);
        }
        for g in &report.groups {
            self.preview
                .kind_errors
                .remove(&crate::graph::group::group_kind(g));
        }
        for e in &report.errors {
            let message = e.to_string();
            for kind in e.kinds() {
                self.preview
                    .kind_errors
                    .insert(kind.clone(), message.clone());
            }
            self.log(LogLevel::Error, message);
        }
        if let Some(graph) = from_disk {
            self.doc.replace_from_disk(graph);
        }
        if report.graph_conflict {
            self.files.changed_on_disk = true;
            self.log(
                LogLevel::Warning,
                format!(
                    "{} changed on disk while it has unsaved edits; kept your edits (save to overwrite, or ⟳ changed on disk to take the file's version)",
                    self.doc.path().display()
                ),
            );
        }
        if !report.kinds.is_empty() || !report.groups.is_empty() {
            self.canvas.invalidate();
        }
        if !report.groups.is_empty() {
            let library = &self.session.project.groups;
            self.doc
                .refresh_shared(|name| library.get(name).map(|g| g.group.body(name)));
        }
        self.log(LogLevel::Info, format!("reload: {}", report.summary(&root)));
        if report.needs_render() || !report.errors.is_empty() {
            self.changed();
        }
    }

    pub(super) fn autosave(&mut self) {
        if self.files.last_autosave.elapsed() >= self.files.autosave_every {
            self.autosave_now();
        }
    }

    /// Writes unsaved edits to the recovery file (atomically); removes it when there are none.
    pub fn autosave_now(&mut self) {
        self.files.last_autosave = Instant::now();
        let Some(dir) = &self.files.recovery_dir else {
            return;
        };
        let path = recovery::file_for(dir, self.doc.path());
        let art_path = recovery::art_file_for(dir, self.doc.path());
        let mut problems = Vec::new();
        if self.doc.graph_dirty() {
            problems.extend(recovery::write(&path, self.doc.root()).err());
        } else {
            remove_if_there(&path);
        }
        if self.doc.art_dirty() {
            problems.extend(recovery::write_art(&art_path, &self.doc.art).err());
        } else {
            remove_if_there(&art_path);
        }
        for e in problems {
            self.log(LogLevel::Warning, e);
        }
    }

    /// A close request: unsaved edits stay in the recovery file, so nothing is lost (after a
    /// Discard there are none).
    pub fn on_close(&mut self) {
        if !self.files.close_requested {
            self.files.close_requested = true;
            self.autosave_now();
            if let Err(e) = self.settings.flush(true) {
                eprintln!("atelier edit: {e}");
            }
        }
    }

    /// Applies, deletes or saves a style preset.
    pub fn shelf_action(&mut self, action: ShelfAction) {
        match action {
            ShelfAction::Apply(file) => self.apply_preset(&file),
            ShelfAction::Delete(file) => {
                let thumbnail = crate::preset::load(&file)
                    .ok()
                    .and_then(|p| p.thumbnail_path(&file));
                match std::fs::remove_file(&file) {
                    Ok(()) => {
                        if let Some(t) = thumbnail {
                            remove_if_there(&t);
                        }
                        self.log(LogLevel::Info, format!("deleted preset {}", file.display()));
                    }
                    Err(e) => self.log(
                        LogLevel::Error,
                        format!("{}: cannot delete the preset: {e}", file.display()),
                    ),
                }
                self.panels.shelf.invalidate();
            }
            ShelfAction::Save(name) => {
                if let Err(e) = self.save_preset(&name) {
                    self.log(LogLevel::Error, format!("preset `{name}` not saved: {e}"));
                }
                self.panels.shelf.invalidate();
            }
        }
    }

    /// Applies a preset; one of another graph opens that graph, after asking about unsaved
    /// edits of this one.
    pub fn apply_preset(&mut self, file: &Path) {
        let other = crate::preset::load(file)
            .ok()
            .and_then(|p| p.graph_path(file))
            .is_some_and(|graph| {
                std::fs::canonicalize(graph).ok() != std::fs::canonicalize(self.doc.path()).ok()
            });
        if other {
            self.replace_asking(super::prompt::Replacing::Preset(file.to_path_buf()));
        } else {
            self.apply_preset_here_or_there(file);
        }
    }

    /// Sets the style parameters a preset names (one undo step), opening its graph first when
    /// it is another one. Values for parameters the graph does not expose are reported.
    pub(super) fn apply_preset_here_or_there(&mut self, file: &Path) {
        let preset = match crate::preset::load(file) {
            Ok(p) => p,
            Err(e) => return self.log(LogLevel::Error, e.to_string()),
        };
        if let Some(graph) = preset.graph_path(file) {
            let same =
                std::fs::canonicalize(&graph).ok() == std::fs::canonicalize(self.doc.path()).ok();
            if !same {
                self.open(&graph);
            }
        }
        let mut unknown = Vec::new();
        let values = preset.values.clone();
        self.apply_root(None, |g| {
            for (name, value) in &values {
                match g.exposed.get_mut(name) {
                    Some(e) => e.default = value.clone(),
                    None => unknown.push(name.clone()),
                }
            }
            Ok(())
        });
        if !unknown.is_empty() {
            self.log(
                LogLevel::Warning,
                format!(
                    "{}: the graph exposes no [{}]; those values were skipped",
                    file.display(),
                    unknown.join(", ")
                ),
            );
        }
        self.log(LogLevel::Info, format!("applied preset {}", file.display()));
    }

    /// Writes the current style parameters as a preset, with a thumbnail rendered now.
    pub fn save_preset(&mut self, name: &str) -> Result<PathBuf, String> {
        let folder = self.panels.shelf.folder().to_path_buf();
        std::fs::create_dir_all(&folder)
            .map_err(|e| format!("cannot create {}: {e}", folder.display()))?;
        let values = self
            .doc
            .graph()
            .exposed
            .iter()
            .map(|(k, e)| (k.clone(), e.default.clone()))
            .collect();
        let preset = presets::preset_for(name, &folder, self.doc.path(), values);
        let file = folder.join(format!("{}.ron", presets::file_stem(name)));
        let (w, h) = presets::THUMBNAIL_SIZE;
        let request = RenderRequest {
            width: w,
            height: h,
            ..self.request()
        };
        let rendered = self.render_aside(&request)?;
        if let Some(t) = preset.thumbnail_path(&file) {
            crate::image_io::write_image(&t, &rendered.image, rendered.socket_type)
                .map_err(|e| e.to_string())?;
        }
        let text = ron::ser::to_string_pretty(
            &preset,
            ron::ser::PrettyConfig::default().struct_names(true),
        )
        .map_err(|e| e.to_string())?;
        crate::files::write_atomically(&file, format!("{text}\n").as_bytes())
            .map_err(|e| format!("{}: {e}", file.display()))?;
        self.log(LogLevel::Info, format!("saved preset {}", file.display()));
        Ok(file)
    }

    /// Saves, applies or deletes a material preset of the selected object's material; false
    /// when there is no material to take it from or give it to (nothing changed).
    pub(super) fn material_preset_action(
        &mut self,
        scene: &Path,
        action: super::art::ArtAction,
    ) -> bool {
        use super::art::{self, ArtAction};
        match action {
            ArtAction::SaveMaterialPreset(name) => {
                let Some(m) = self.selected_material(scene) else {
                    return false;
                };
                let keys = m.painterly.to_extras(
                    self.panels.art.preset_noise,
                    self.panels.art.preset_textures,
                );
                self.panels.art.rescan_presets();
                match art::write_material_preset(&self.session.project.root, &name, &keys) {
                    Ok(path) => self.log(
                        LogLevel::Info,
                        format!("saved material preset {}", path.display()),
                    ),
                    Err(e) => self.log(LogLevel::Error, format!("material preset not saved: {e}")),
                }
            }
            ArtAction::ApplyMaterialPreset(path) => {
                let Some(m) = self.selected_material(scene) else {
                    return false;
                };
                let name = m.name.clone();
                match art::read_material_preset(&path) {
                    Ok(keys) => {
                        self.doc.edit_art(None, |a| {
                            a.materials.insert(name, keys);
                        });
                    }
                    Err(e) => {
                        self.log(LogLevel::Error, format!("material preset not applied: {e}"))
                    }
                }
            }
            ArtAction::DeleteMaterialPreset(path) => {
                self.panels.art.rescan_presets();
                if let Err(e) = std::fs::remove_file(&path) {
                    self.log(
                        LogLevel::Error,
                        format!("{}: not deleted: {e}", path.display()),
                    );
                }
            }
            _ => {}
        }
        true
    }

    fn selected_material(&self, scene: &Path) -> Option<crate::scene::Material> {
        let s = self.renderer.scene(scene)?;
        let mesh = s.meshes.get(self.panels.art.mesh?)?;
        s.materials.get(mesh.material?).cloned()
    }
}
