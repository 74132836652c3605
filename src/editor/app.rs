//! The editor's state and frame: canvas, viewport, inspector, operation breakdown and log,
//! and the edits they make to the document. One type, [`EditorApp`], serves the real window
//! (eframe) and the tests (egui_kittest), so both run the same code on the same device.

use super::camera::Orbit;
use super::canvas::{Canvas, CanvasAction, DroppedWire, NodeDecor};
use super::document::Document;
use super::inspector::{self, Change};
use super::palette;
use super::presets::{self, Shelf, ShelfAction};
use super::recovery;
use super::viewer::{self, Channel, Display, ViewSettings, ViewerGpu};
use crate::compile::{self, CompileErrors, Plan, Request, Tier};
use crate::gpu::{Context, FrameStats, Timing};
use crate::graph::{ParamValue, SocketRef, edit};
use crate::registry::{Builtin, TargetFormat};
use crate::reload::LiveSession;
use crate::render::{RenderRequest, Renderer};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// How the editor starts.
#[derive(Debug, Clone)]
pub struct EditorOptions {
    pub project_root: PathBuf,
    pub graph: PathBuf,
    /// Scene instead of the graph's own.
    pub scene: Option<PathBuf>,
    pub size: (u32, u32),
    pub tier: Tier,
    /// Where unsaved work is kept between autosaves (None: no autosave).
    pub recovery_dir: Option<PathBuf>,
    /// Seconds between autosaves of a graph with unsaved edits.
    pub autosave_every: Duration,
}

impl EditorOptions {
    pub fn new(project_root: impl Into<PathBuf>, graph: impl Into<PathBuf>) -> EditorOptions {
        let project_root = project_root.into();
        EditorOptions {
            recovery_dir: Some(project_root.join(".atelier").join("recovery")),
            project_root,
            graph: graph.into(),
            scene: None,
            size: (512, 288),
            tier: Tier::Preview,
            autosave_every: Duration::from_secs(20),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogLevel {
    Info,
    Warning,
    Error,
}

pub const THUMBNAIL_WIDTH: u32 = 128;

/// A recovery file found at start, offered to the user.
#[derive(Debug, Clone)]
pub struct RecoveryOffer {
    pub path: PathBuf,
    pub graph: crate::graph::Graph,
    /// Unsaved art direction of the scene (paint, proxies, materials), if any was autosaved.
    pub art: Option<crate::scene::art::SceneArt>,
}

pub struct EditorApp {
    pub session: LiveSession,
    pub doc: Document,
    pub canvas: Canvas,
    pub renderer: Renderer,
    egui_renderer: Arc<egui::mutex::RwLock<egui_wgpu::Renderer>>,
    viewer_gpu: ViewerGpu,
    pub view: ViewSettings,
    /// The socket in the viewport; `None`: what the graph's output shows.
    pub viewed: Option<SocketRef>,
    pub main_display: Option<Display>,
    thumbs: BTreeMap<String, Display>,
    pub thumbnails: bool,
    pub size: (u32, u32),
    pub tier: Tier,
    needs_render: bool,
    pub plan: Option<Plan>,
    pub stats: Option<FrameStats>,
    /// Node → message, drawn as badges.
    pub node_errors: BTreeMap<String, String>,
    /// Kind → why its new version failed to load (the last good one keeps running).
    kind_errors: BTreeMap<String, String>,
    pub log: Vec<(LogLevel, String)>,
    /// The last refused edit (an incompatible link …), shown in the status bar.
    pub refusal: Option<String>,
    pub focus: Option<String>,
    clipboard: Option<String>,
    pub palette_open: bool,
    palette_search: String,
    orbit: Option<Orbit>,
    /// The texel under the cursor: (x, y, value).
    pub probe: Option<(u32, u32, [f32; 4])>,
    open_path: String,
    pub recovery_offer: Option<RecoveryOffer>,
    recovery_dir: Option<PathBuf>,
    autosave_every: Duration,
    last_autosave: Instant,
    /// Frame times of the UI (seconds), newest last, for the status bar and benchmarks.
    pub frame_times: Vec<f32>,
    /// Set when a close was requested with unsaved edits.
    close_requested: bool,
    /// Hides what changes from run to run (pass times), for snapshot tests and screenshots.
    pub stable_text: bool,
    /// The style preset shelf.
    pub shelf: Shelf,
    /// Playback of the scene's glTF animation.
    pub timeline: super::timeline::Timeline,
    /// PaintFX, proxies, material and NoiseFX of the scene.
    pub art_panel: super::art::ArtPanel,
    /// Where the viewport picture was drawn last frame (screen points).
    pub viewport_rect: Option<egui::Rect>,
    /// The last brush dab of the stroke in progress (picture pixels).
    last_dab: Option<egui::Pos2>,
}

impl EditorApp {
    /// Builds the editor on the device egui renders with, so targets show without copies.
    pub fn new(
        render_state: &egui_wgpu::RenderState,
        options: EditorOptions,
    ) -> Result<EditorApp, String> {
        let ctx = Context::from_parts(
            render_state.instance.clone(),
            render_state.adapter.clone(),
            render_state.device.clone(),
            render_state.queue.clone(),
        );
        let session = LiveSession::open(&options.project_root, &options.graph, options.scene)?;
        let root = session.project.root.clone();
        let doc = Document::new(session.graph.clone());
        let renderer = Renderer::with_context(ctx);
        let viewer_gpu = ViewerGpu::new(&renderer.ctx.device);
        let mut app = EditorApp {
            session,
            doc,
            canvas: Canvas::default(),
            renderer,
            egui_renderer: render_state.renderer.clone(),
            viewer_gpu,
            view: ViewSettings::default(),
            viewed: None,
            main_display: None,
            thumbs: BTreeMap::new(),
            thumbnails: true,
            size: options.size,
            tier: options.tier,
            needs_render: true,
            plan: None,
            stats: None,
            node_errors: BTreeMap::new(),
            kind_errors: BTreeMap::new(),
            log: Vec::new(),
            refusal: None,
            focus: None,
            clipboard: None,
            palette_open: false,
            palette_search: String::new(),
            orbit: None,
            probe: None,
            open_path: String::new(),
            recovery_offer: None,
            recovery_dir: options.recovery_dir,
            autosave_every: options.autosave_every,
            last_autosave: Instant::now(),
            frame_times: Vec::new(),
            close_requested: false,
            stable_text: false,
            shelf: Shelf::new(&root),
            timeline: Default::default(),
            art_panel: Default::default(),
            viewport_rect: None,
            last_dab: None,
        };
        app.open_art();
        let errors: Vec<String> = app
            .session
            .project
            .registry
            .errors
            .iter()
            .map(|e| e.to_string())
            .collect();
        for e in errors {
            app.log(LogLevel::Error, e);
        }
        app.offer_recovery();
        app.log(
            LogLevel::Info,
            format!(
                "opened {} on {}",
                app.doc.path().display(),
                app.renderer.ctx.adapter_name()
            ),
        );
        Ok(app)
    }

    /// Adds a line to the log panel; paths inside the project are shown relative to it.
    pub fn log(&mut self, level: LogLevel, message: String) {
        let root = format!("{}/", self.session.project.root.display());
        let message = message.replace(&root, "");
        self.log.push((level, message));
        if self.log.len() > 500 {
            self.log.remove(0);
        }
    }

    fn offer_recovery(&mut self) {
        let Some(dir) = &self.recovery_dir else {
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
        let graph_changed = graph.as_ref().is_some_and(|g| g != self.doc.graph());
        if graph_changed || art.is_some() {
            let shown = if graph.is_some() { path } else { art_path };
            self.recovery_offer = Some(RecoveryOffer {
                path: shown,
                graph: graph.unwrap_or_else(|| self.doc.graph().clone()),
                art,
            });
        }
    }

    /// Takes the recovered graph as an undoable edit (saving is the user's choice).
    pub fn accept_recovery(&mut self) {
        if let Some(offer) = self.recovery_offer.take() {
            self.doc.edit(None, |g| *g = offer.graph.clone());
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
        if self.recovery_offer.take().is_some()
            && let Some(dir) = &self.recovery_dir
        {
            let _ = std::fs::remove_file(recovery::file_for(dir, self.doc.path()));
            let _ = std::fs::remove_file(recovery::art_file_for(dir, self.doc.path()));
        }
    }

    fn changed(&mut self) {
        self.needs_render = true;
    }

    // ---------------------------------------------------------------- edits

    pub fn undo(&mut self) {
        if self.doc.undo() {
            self.changed();
        }
    }

    pub fn redo(&mut self) {
        if self.doc.redo() {
            self.changed();
        }
    }

    pub fn save(&mut self) {
        match self.doc.save_art() {
            Ok(()) => {}
            Err(e) => self.log(
                LogLevel::Error,
                format!("art direction not saved (the file on disk is unchanged): {e}"),
            ),
        }
        match self.doc.save() {
            Ok(()) => {
                self.log(
                    LogLevel::Info,
                    format!("saved {}", self.doc.path().display()),
                );
                if let Some(dir) = &self.recovery_dir {
                    let _ = std::fs::remove_file(recovery::file_for(dir, self.doc.path()));
                    let _ = std::fs::remove_file(recovery::art_file_for(dir, self.doc.path()));
                }
            }
            Err(e) => self.log(
                LogLevel::Error,
                format!("not saved (the file on disk is unchanged): {e}"),
            ),
        }
    }

    /// Opens another graph; unsaved edits of the current one stay in its recovery file.
    pub fn open(&mut self, path: &Path) {
        self.autosave_now();
        let root = self.session.project.root.clone();
        match LiveSession::open(&root, path, self.session.scene.clone()) {
            Ok(session) => {
                self.doc = Document::new(session.graph.clone());
                self.session = session;
                self.open_art();
                self.canvas = Canvas::default();
                self.viewed = None;
                self.focus = None;
                self.orbit = None;
                self.thumbs.clear();
                self.node_errors.clear();
                self.offer_recovery();
                self.changed();
                self.log(LogLevel::Info, format!("opened {}", path.display()));
            }
            Err(e) => self.log(LogLevel::Error, format!("not opened: {e}")),
        }
    }

    fn refuse(&mut self, why: String) {
        self.log(LogLevel::Warning, why.clone());
        self.refusal = Some(why);
    }

    /// Applies an edit through the document (one undo step), reporting a refusal.
    fn apply<R>(
        &mut self,
        gesture: Option<&str>,
        f: impl FnOnce(&mut crate::graph::Graph, &crate::registry::Registry) -> Result<R, String>,
    ) -> Option<R> {
        let registry = &self.session.project.registry;
        match self.doc.try_edit(gesture, |g| f(g, registry)) {
            Ok(r) => {
                self.refusal = None;
                self.changed();
                Some(r)
            }
            Err(why) => {
                self.refuse(why);
                None
            }
        }
    }

    /// An undoable edit of node positions only: nothing the renderer sees changes.
    fn layout(&mut self, gesture: Option<&str>, f: impl FnOnce(&mut crate::graph::Graph)) {
        self.doc.edit(gesture, f);
        self.refusal = None;
    }

    pub fn add_node(&mut self, kind: &str, pos: (f32, f32)) -> Option<String> {
        let id = self.apply(None, |g, r| edit::add_node(g, r, kind, pos))?;
        self.focus = Some(id.clone());
        Some(id)
    }

    pub fn connect(&mut self, from: SocketRef, to: SocketRef) -> bool {
        self.apply(None, |g, r| edit::connect(g, r, from, to))
            .is_some()
    }

    pub fn remove_nodes(&mut self, ids: &[String]) {
        let ids = ids.to_vec();
        self.apply(None, |g, _| {
            edit::remove_nodes(g, &ids);
            Ok(())
        });
        if self.focus.as_ref().is_some_and(|f| ids.contains(f)) {
            self.focus = None;
        }
        if self.viewed.as_ref().is_some_and(|v| ids.contains(&v.node)) {
            self.viewed = None;
        }
    }

    pub fn set_muted(&mut self, id: &str, muted: bool) {
        self.apply(None, |g, _| {
            let n = g
                .nodes
                .get_mut(id)
                .ok_or_else(|| format!("node `{id}` does not exist"))?;
            n.muted = muted;
            Ok(())
        });
    }

    pub fn apply_change(&mut self, change: Change) {
        let gesture = change.gesture();
        match change {
            Change::Param { node, param, value } => {
                self.apply(Some(&gesture), |g, r| {
                    edit::set_param(g, r, &node, &param, value)
                });
            }
            Change::Exposed { name, value } => {
                self.apply(Some(&gesture), |g, _| {
                    let e = g
                        .exposed
                        .get_mut(&name)
                        .ok_or_else(|| format!("no exposed parameter `{name}`"))?;
                    if let (Some(v), (lo, hi)) = (value.as_f64(), e.range)
                        && !(lo..=hi).contains(&v)
                    {
                        return Err(format!("`{name}` = {v} is outside its range ({lo}, {hi})"));
                    }
                    e.default = value;
                    Ok(())
                });
            }
        }
    }

    pub fn copy(&mut self, ids: &[String]) -> Option<String> {
        if ids.is_empty() {
            return None;
        }
        let text = edit::copy(self.doc.graph(), ids);
        self.clipboard = Some(text.clone());
        Some(text)
    }

    /// Pastes clipboard text (from this or another window) 40 points down and right.
    pub fn paste(&mut self, text: &str) -> Vec<String> {
        self.apply(None, |g, _| edit::paste(g, text, (40.0, 40.0)))
            .unwrap_or_default()
    }

    /// Applies what the canvas reports (tests drive the editor through this too).
    pub fn canvas_action(&mut self, action: CanvasAction) {
        self.apply_canvas(vec![action]);
    }

    fn apply_canvas(&mut self, actions: Vec<CanvasAction>) {
        for action in actions {
            match action {
                CanvasAction::Connect(from, to) => {
                    self.connect(from, to);
                }
                CanvasAction::Disconnect(from, to) => {
                    self.apply(None, |g, _| {
                        edit::disconnect(g, &from, &to);
                        Ok(())
                    });
                }
                CanvasAction::DropInput(to) => {
                    self.apply(None, |g, _| {
                        g.links.retain(|l| l.to() != &to);
                        Ok(())
                    });
                }
                CanvasAction::DropOutput(from) => {
                    self.apply(None, |g, _| {
                        g.links.retain(|l| l.from() != &from);
                        Ok(())
                    });
                }
                CanvasAction::AddNode { kind, pos, link } => {
                    let Some(id) = self.add_node(&kind, pos) else {
                        continue;
                    };
                    let Some(wire) = link else { continue };
                    let desc = self
                        .session
                        .project
                        .registry
                        .get(&kind)
                        .map(|k| k.desc.clone());
                    let Some(desc) = desc else { continue };
                    let made = match wire {
                        DroppedWire::FromOutput(from, t) => desc
                            .inputs
                            .iter()
                            .find(|s| s.ty == t)
                            .map(|s| (from, SocketRef::new(id.clone(), s.name.clone()))),
                        DroppedWire::IntoInput(to, t) => desc
                            .outputs
                            .iter()
                            .find(|s| s.ty == t)
                            .map(|s| (SocketRef::new(id.clone(), s.name.clone()), to)),
                    };
                    if let Some((from, to)) = made {
                        // Joins the add's undo step: one Ctrl+Z removes the node and its link.
                        self.doc.end_gesture();
                        self.connect(from, to);
                    }
                }
                CanvasAction::Move(moves) => self.layout(Some("move"), |g| {
                    for (id, p) in &moves {
                        if let Some(n) = g.nodes.get_mut(id) {
                            n.pos = *p;
                        }
                    }
                }),
                CanvasAction::MoveFrame(i, delta) => {
                    self.layout(Some("move frame"), |g| edit::move_frame(g, i, delta))
                }
                CanvasAction::View(r) => {
                    self.viewed = Some(r);
                    self.changed();
                }
                CanvasAction::Focus(id) => self.focus = Some(id),
                CanvasAction::Mute(id, muted) => self.set_muted(&id, muted),
                CanvasAction::Remove(ids) => self.remove_nodes(&ids),
            }
        }
    }

    // ---------------------------------------------------------------- rendering

    /// The socket the graph's first `output` node shows.
    pub fn graph_output(&self) -> Option<SocketRef> {
        let g = self.doc.graph();
        let registry = &self.session.project.registry;
        g.nodes
            .iter()
            .filter(|(_, n)| {
                registry
                    .get(&n.kind)
                    .is_some_and(|k| k.desc.builtin == Some(Builtin::Output))
            })
            .find_map(|(id, _)| g.links.iter().find(|l| &l.to().node == id))
            .map(|l| l.from().clone())
    }

    pub fn request(&self) -> RenderRequest {
        RenderRequest {
            width: self.size.0,
            height: self.size.1,
            tier: self.tier,
            target: None,
            scene: self.session.scene.clone(),
            exposed: Default::default(),
            timing: Timing::Gpu,
            camera: self.orbit_camera(),
            time: self.timeline.time,
        }
    }

    /// The scene file the viewport renders, if the graph names one.
    pub fn scene_path(&self) -> Option<PathBuf> {
        self.session
            .scene
            .clone()
            .or_else(|| self.doc.loaded.scene_path())
    }

    /// Reads the scene's art-direction sidecar into the document (after opening a graph).
    fn open_art(&mut self) {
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

    /// Hands the document's art direction to the renderer (it keeps a copy only when the art
    /// changed).
    fn push_art(&mut self) {
        if let (Some(scene), Some(_)) = (self.scene_path(), self.doc.art_path()) {
            self.renderer.set_scene_art(&scene, Some(&self.doc.art));
        }
    }

    /// The camera the viewport renders with: the orbit camera, or the scene's (animated) one.
    fn view_camera(&self) -> Option<crate::scene::Camera> {
        self.orbit_camera().or_else(|| {
            self.scene_path()
                .and_then(|p| self.renderer.last_camera(&p))
        })
    }

    /// The orbit camera, unless the timeline looks through the scene's own.
    fn orbit_camera(&self) -> Option<crate::scene::Camera> {
        match self.timeline.scene_camera {
            true => None,
            false => self.orbit.map(|o| o.camera()),
        }
    }

    /// Applies an art-direction edit as one undo step (a gesture joins a stroke or a drag).
    pub fn art_action(&mut self, action: super::art::ArtAction) {
        use super::art::ArtAction;
        let Some(scene) = self.scene_path() else {
            return;
        };
        let channel = self.art_panel.brush.channel;
        match action {
            ArtAction::Flood => {
                let Some(mesh) = self.art_panel.mesh else {
                    return;
                };
                let value = if self.art_panel.brush.negative {
                    -self.art_panel.brush.strength
                } else {
                    self.art_panel.brush.strength
                };
                if let Some(base) = self.renderer.scene_base(&scene) {
                    self.doc.edit_art(None, |art| {
                        super::art::flood(art, base, mesh, channel, value)
                    });
                }
            }
            ArtAction::Reset => {
                let mesh = self.art_panel.mesh;
                self.doc
                    .edit_art(None, |art| super::art::reset(art, mesh, channel));
            }
            ArtAction::AddProxy(primitive) => {
                let bounds = self
                    .renderer
                    .scene_camera(&scene)
                    .map(|(_, b)| b)
                    .unwrap_or((glam::Vec3::splat(-1.0), glam::Vec3::ONE));
                let index = self.doc.edit_art(None, |art| {
                    let p = super::art::new_proxy(art, primitive, bounds, channel);
                    art.proxies.push(p);
                    art.proxies.len() - 1
                });
                self.art_panel.proxy = Some(index);
            }
            ArtAction::RemoveProxy(i) => {
                self.doc.edit_art(None, |art| {
                    if i < art.proxies.len() {
                        art.proxies.remove(i);
                    }
                });
            }
            ArtAction::EditProxy(i, shape) => {
                self.doc.edit_art(Some(&format!("proxy {i}")), |art| {
                    if let Some(p) = art.proxies.get_mut(i) {
                        *p = shape;
                    }
                });
            }
            ArtAction::Material {
                material,
                key,
                value,
            } => {
                let gesture = format!("material {material} {key}");
                self.doc.edit_art(Some(&gesture), |art| {
                    let keys = art.materials.entry(material).or_default();
                    match key.strip_prefix("noise.") {
                        Some(channel) => {
                            let noise = keys
                                .entry("noise".to_string())
                                .or_insert_with(|| serde_json::json!({}));
                            if let Some(map) = noise.as_object_mut() {
                                map.insert(channel.to_string(), value);
                            }
                        }
                        None => {
                            keys.insert(key, value);
                        }
                    }
                });
            }
            ArtAction::SaveMaterialPreset(name) => {
                let material = self.selected_material(&scene);
                let Some(m) = material else {
                    return;
                };
                let keys = m
                    .painterly
                    .to_extras(self.art_panel.preset_noise, self.art_panel.preset_textures);
                self.art_panel.rescan_presets();
                match super::art::write_material_preset(&self.session.project.root, &name, &keys) {
                    Ok(path) => self.log(
                        LogLevel::Info,
                        format!("saved material preset {}", path.display()),
                    ),
                    Err(e) => self.log(LogLevel::Error, format!("material preset not saved: {e}")),
                }
            }
            ArtAction::ApplyMaterialPreset(path) => {
                let Some(m) = self.selected_material(&scene) else {
                    return;
                };
                let name = m.name.clone();
                match super::art::read_material_preset(&path) {
                    Ok(keys) => {
                        self.doc.edit_art(None, |art| {
                            art.materials.insert(name, keys);
                        });
                    }
                    Err(e) => {
                        self.log(LogLevel::Error, format!("material preset not applied: {e}"))
                    }
                }
            }
            ArtAction::DeleteMaterialPreset(path) => {
                self.art_panel.rescan_presets();
                if let Err(e) = std::fs::remove_file(&path) {
                    self.log(
                        LogLevel::Error,
                        format!("{}: not deleted: {e}", path.display()),
                    );
                }
            }
        }
        self.needs_render = true;
    }

    /// Drags the selected proxy in the view plane; scrolling scales it.
    fn move_proxy(&mut self, response: &egui::Response, view_height: f32) {
        let (Some(i), Some(camera)) = (self.art_panel.proxy, self.view_camera()) else {
            return;
        };
        let Some(mut shape) = self.doc.art.proxies.get(i).cloned() else {
            return;
        };
        let center = glam::Vec3::from(shape.center);
        let eye = camera.world_from_camera.transform_point3(glam::Vec3::ZERO);
        let per_point =
            2.0 * eye.distance(center) * (camera.yfov * 0.5).tan() / view_height.max(1.0);
        let before = shape.clone();
        if response.dragged_by(egui::PointerButton::Primary) {
            let d = response.drag_delta();
            let right = camera
                .world_from_camera
                .transform_vector3(glam::Vec3::X)
                .normalize_or_zero();
            let up = camera
                .world_from_camera
                .transform_vector3(glam::Vec3::Y)
                .normalize_or_zero();
            let moved = center + (right * d.x - up * d.y) * per_point;
            shape.center = moved.to_array();
        }
        if response.hovered() {
            let scroll = response.ctx.input(|inp| inp.smooth_scroll_delta.y);
            if scroll != 0.0 {
                let k = (scroll * 0.005).exp();
                for s in &mut shape.size {
                    *s = (*s * k).clamp(1e-3, 1e4);
                }
            }
        }
        if shape != before {
            self.art_action(super::art::ArtAction::EditProxy(i, shape));
        }
    }

    fn selected_material(&self, scene: &Path) -> Option<crate::scene::Material> {
        let s = self.renderer.scene(scene)?;
        let mesh = s.meshes.get(self.art_panel.mesh?)?;
        s.materials.get(mesh.material?).cloned()
    }

    /// The surface under a pixel of the rendered image, on the scene as the file gives it at
    /// the timeline's pose: (scene path, camera, mesh worlds, mesh index, world point).
    fn surface_at(
        &self,
        px: f32,
        py: f32,
    ) -> Option<(
        PathBuf,
        crate::scene::Camera,
        Vec<glam::Mat4>,
        usize,
        glam::Vec3,
    )> {
        let scene = self.scene_path()?;
        let camera = self.view_camera()?;
        let base = self.renderer.scene_base(&scene)?;
        let worlds = base.rig.mesh_worlds(&base.meshes, self.timeline.time);
        let (origin, dir) = super::art::pixel_ray(&camera, self.size, px, py);
        let (mesh, point) = super::art::pick(base, &worlds, origin, dir)?;
        Some((scene, camera, worlds, mesh, point))
    }

    /// The object (mesh index) under a pixel of the rendered image.
    pub fn pick_at(&self, px: f32, py: f32) -> Option<usize> {
        self.surface_at(px, py).map(|(_, _, _, mesh, _)| mesh)
    }

    /// One brush dab at a pixel of the rendered image: picks the surface under it (the first
    /// dab of a stroke also selects that object) and paints the vertices around it.
    pub fn paint_at(&mut self, px: f32, py: f32, first: bool) -> bool {
        let Some((scene, camera, worlds, mesh, point)) = self.surface_at(px, py) else {
            return false;
        };
        let Some(base) = self.renderer.scene_base(&scene) else {
            return false;
        };
        if first {
            self.art_panel.mesh = Some(mesh);
        }
        let eye = camera.world_from_camera.transform_point3(glam::Vec3::ZERO);
        let distance = eye.distance(point);
        let radius = self.art_panel.brush.radius / self.size.1.max(1) as f32
            * 2.0
            * distance
            * (camera.yfov * 0.5).tan();
        let brush = self.art_panel.brush;
        let touched = self.doc.edit_art(Some("paint stroke"), |art| {
            super::art::dab(art, base, &worlds, eye, point, radius, &brush)
        });
        self.needs_render = true;
        touched > 0
    }

    /// The length of the scene's animation in seconds (0: not animated, or not loaded yet).
    pub fn scene_duration(&self) -> f32 {
        self.session
            .scene
            .clone()
            .or_else(|| self.doc.loaded.scene_path())
            .and_then(|p| self.renderer.scene_duration(&p))
            .unwrap_or(0.0)
    }

    fn compile(&self, outputs: Vec<SocketRef>) -> Result<Plan, CompileErrors> {
        let request = Request {
            outputs,
            tier: self.tier,
            width: self.size.0,
            height: self.size.1,
            exposed: Default::default(),
        };
        compile::compile(self.doc.graph(), &self.session.project.registry, &request)
    }

    fn badge_errors(&mut self, errors: &CompileErrors) {
        for e in &errors.0 {
            let Some(node) = e.node() else {
                continue;
            };
            let mut message = e.to_string();
            if let compile::CompileError::UnknownKind { kind, .. } = e {
                for r in &self.session.project.registry.errors {
                    let text = r.to_string();
                    if text.contains(kind.as_str()) {
                        message.push_str(&format!("\n{text}"));
                    }
                }
            }
            self.node_errors
                .entry(node.to_string())
                .and_modify(|m| {
                    m.push('\n');
                    m.push_str(&message)
                })
                .or_insert(message);
        }
    }

    /// Compiles and runs what the viewport and the thumbnails show, then draws them into their
    /// display textures. On failure the last good pictures stay and the nodes get badges.
    pub fn render(&mut self) {
        self.needs_render = false;
        self.push_art();
        self.node_errors.clear();
        for (kind, why) in &self.kind_errors {
            for (id, n) in &self.doc.graph().nodes {
                if &n.kind == kind {
                    self.node_errors.insert(id.clone(), why.clone());
                }
            }
        }
        let Some(main) = self.viewed.clone().or_else(|| self.graph_output()) else {
            self.log(
                LogLevel::Warning,
                "nothing to show: the graph has no connected `output` node; click a socket to view it"
                    .to_string(),
            );
            return;
        };
        let plan = match self.compile(vec![main.clone()]) {
            Ok(p) => p,
            Err(errors) => {
                self.badge_errors(&errors);
                self.log(
                    LogLevel::Error,
                    format!("{}: {errors}", self.doc.path().display()),
                );
                return;
            }
        };
        // Thumbnails: every node's first output, dropping nodes that cannot run (their
        // badges say why) so one broken branch does not blank the others.
        let mut plan = plan;
        if self.thumbnails {
            let mut outputs = vec![main.clone()];
            for (id, n) in &self.doc.graph().nodes {
                let first = self
                    .session
                    .project
                    .registry
                    .get(&n.kind)
                    .and_then(|k| k.desc.outputs.first().map(|s| s.name.clone()));
                if let Some(socket) = first {
                    let r = SocketRef::new(id.clone(), socket);
                    if r != main {
                        outputs.push(r);
                    }
                }
            }
            for _ in 0..3 {
                match self.compile(outputs.clone()) {
                    Ok(p) => {
                        plan = p;
                        break;
                    }
                    Err(errors) => {
                        self.badge_errors(&errors);
                        let bad: Vec<String> = errors
                            .0
                            .iter()
                            .filter_map(|e| e.node().map(str::to_string))
                            .collect();
                        let before = outputs.len();
                        outputs.retain(|o| *o == main || !bad.contains(&o.node));
                        if outputs.len() == before {
                            break;
                        }
                    }
                }
            }
        }
        let request = self.request();
        let stats = match self.renderer.execute_resolving(
            &self.session.project,
            &self.doc.loaded,
            &request,
            &mut plan,
        ) {
            Ok(s) => s,
            Err(e) => {
                self.log(LogLevel::Error, e.to_string());
                self.node_errors
                    .entry(main.node.clone())
                    .or_insert_with(|| e.to_string());
                return;
            }
        };
        // The orbit starts at the scene's own camera, read from the scene this render loaded.
        if self.orbit.is_none() {
            let path = self
                .session
                .scene
                .clone()
                .or_else(|| self.doc.loaded.scene_path());
            if let Some((camera, bounds)) = path.and_then(|p| self.renderer.scene_camera(&p)) {
                self.orbit = Some(Orbit::from_camera(&camera, bounds));
            }
        }
        for w in std::mem::take(&mut self.renderer.warnings) {
            self.log(LogLevel::Warning, w);
        }
        self.draw_displays(&plan, &main);
        self.plan = Some(plan);
        self.stats = Some(stats);
        self.probe = None;
    }

    fn draw_displays(&mut self, plan: &Plan, main: &SocketRef) {
        let device = self.renderer.ctx.device.clone();
        let mut encoder = device.create_command_encoder(&Default::default());
        let mut egui_renderer = self.egui_renderer.write();
        let (w, h) = self.size;
        let thumb = (THUMBNAIL_WIDTH, (THUMBNAIL_WIDTH * h / w.max(1)).max(1));
        let mut seen = Vec::new();
        for out in &plan.outputs {
            let res = &plan.resources[out.resource];
            let Some(texture) = self.renderer.executor.pool.get(res.slot) else {
                continue;
            };
            let asked = SocketRef::parse(&out.socket).ok();
            if asked.as_ref() == Some(main) {
                self.viewer_gpu.draw(
                    &device,
                    &mut egui_renderer,
                    &mut encoder,
                    &texture.view,
                    res.format,
                    &mut self.main_display,
                    (w, h),
                    &self.view,
                );
            }
            if let Some(a) = asked {
                let mut display = self.thumbs.remove(&a.node);
                self.viewer_gpu.draw(
                    &device,
                    &mut egui_renderer,
                    &mut encoder,
                    &texture.view,
                    res.format,
                    &mut display,
                    thumb,
                    &ViewSettings::default(),
                );
                if let Some(d) = display {
                    self.thumbs.insert(a.node.clone(), d);
                }
                seen.push(a.node);
            }
        }
        // Thumbnails of nodes that are gone or did not run this time.
        let stale: Vec<String> = self
            .thumbs
            .keys()
            .filter(|k| !self.doc.graph().nodes.contains_key(*k))
            .cloned()
            .collect();
        for k in stale {
            if let Some(d) = self.thumbs.remove(&k) {
                egui_renderer.free_texture(&d.id);
            }
        }
        drop(egui_renderer);
        self.renderer.ctx.queue.submit([encoder.finish()]);
    }

    /// The viewed target's texture and format in the last plan.
    fn viewed_texture(&self) -> Option<(wgpu::Texture, TargetFormat)> {
        let plan = self.plan.as_ref()?;
        let main = self.viewed.clone().or_else(|| self.graph_output())?;
        let out = plan
            .outputs
            .iter()
            .find(|o| SocketRef::parse(&o.socket).ok().as_ref() == Some(&main))?;
        let res = &plan.resources[out.resource];
        let t = self.renderer.executor.pool.get(res.slot)?;
        Some((t.texture.clone(), res.format))
    }

    /// The value of the viewed target at a pixel of the viewport image.
    pub fn probe_at(&mut self, x: u32, y: u32) {
        if self.probe.is_some_and(|(px, py, _)| (px, py) == (x, y)) {
            return;
        }
        let Some((texture, format)) = self.viewed_texture() else {
            return;
        };
        // Targets of a tier's lower resolution: map the pixel.
        let (tw, th) = (texture.width(), texture.height());
        let tx = (x * tw / self.size.0.max(1)).min(tw.saturating_sub(1));
        let ty = (y * th / self.size.1.max(1)).min(th.saturating_sub(1));
        match viewer::read_texel(&self.renderer.ctx, &texture, format, tx, ty) {
            Ok(v) => self.probe = Some((x, y, v)),
            Err(e) => self.log(LogLevel::Warning, e.to_string()),
        }
    }

    /// Renders one target as the viewport would (same scene, art direction, camera and time)
    /// and reads it back: for tests and scripts that check values, not display pixels.
    pub fn render_target(&mut self, target: SocketRef) -> Result<crate::gpu::TargetImage, String> {
        let request = RenderRequest {
            target: Some(target),
            ..self.request()
        };
        Ok(self.render_aside(&request)?.image)
    }

    /// A render beside the viewport's (a thumbnail, a target for a script), of the document as
    /// it is, art direction included.
    fn render_aside(&mut self, request: &RenderRequest) -> Result<crate::render::Rendered, String> {
        self.push_art();
        let rendered = self
            .renderer
            .render(&self.session.project, &self.doc.loaded, request)
            .map_err(|e| e.to_string())?;
        // The viewport's targets shared the pool with this render.
        self.needs_render = true;
        Ok(rendered)
    }

    /// The viewport picture as RGBA8 (tests, screenshots).
    pub fn viewport_image(&self) -> Option<image::RgbaImage> {
        let d = self.main_display.as_ref()?;
        viewer::read_display(&self.renderer.ctx, d).ok()
    }

    // ---------------------------------------------------------------- files and reload

    fn poll_reload(&mut self) {
        let changed = match self.session.wait(Duration::ZERO) {
            Ok(c) => c,
            Err(e) => {
                self.log(LogLevel::Error, e);
                return;
            }
        };
        if changed.is_empty() {
            return;
        }
        self.session.graph = self.doc.loaded.clone();
        self.session.unsaved_edits = self.doc.is_dirty();
        let report = self.session.apply(&changed, &mut self.renderer);
        let root = self.session.project.root.clone();
        for k in &report.kinds {
            self.kind_errors.remove(k);
        }
        for e in &report.errors {
            self.log(LogLevel::Error, e.clone());
            for (name, kind) in &self.session.project.registry.kinds {
                let shader = kind.shader.as_ref().map(|s| &s.file);
                let files = [Some(&kind.file), Some(&kind.source), shader];
                if files.iter().flatten().any(|f| {
                    f.file_name()
                        .is_some_and(|n| e.contains(n.to_string_lossy().as_ref()))
                }) {
                    self.kind_errors.insert(name.clone(), e.clone());
                }
            }
        }
        if report.graph {
            self.doc.replace_from_disk(self.session.graph.graph.clone());
        }
        if report.graph_conflict {
            self.log(
                LogLevel::Warning,
                format!(
                    "{} changed on disk while it has unsaved edits; kept your edits (save to overwrite, or reopen)",
                    self.doc.path().display()
                ),
            );
        }
        if !report.kinds.is_empty() {
            self.canvas.invalidate();
        }
        self.log(LogLevel::Info, format!("reload: {}", report.summary(&root)));
        if report.needs_render() || !report.errors.is_empty() {
            self.changed();
        }
    }

    fn autosave(&mut self) {
        if self.last_autosave.elapsed() >= self.autosave_every {
            self.autosave_now();
        }
    }

    /// Writes unsaved edits to the recovery file (atomically); removes it when there are none.
    pub fn autosave_now(&mut self) {
        self.last_autosave = Instant::now();
        let Some(dir) = &self.recovery_dir else {
            return;
        };
        let path = recovery::file_for(dir, self.doc.path());
        let art_path = recovery::art_file_for(dir, self.doc.path());
        let mut problems = Vec::new();
        if self.doc.graph_dirty() {
            problems.extend(recovery::write(&path, self.doc.graph()).err());
        } else {
            let _ = std::fs::remove_file(&path);
        }
        if self.doc.art_dirty() {
            problems.extend(recovery::write_art(&art_path, &self.doc.art).err());
        } else {
            let _ = std::fs::remove_file(&art_path);
        }
        for e in problems {
            self.log(LogLevel::Warning, e);
        }
    }

    // ---------------------------------------------------------------- the frame

    fn shortcuts(&mut self, ctx: &egui::Context) {
        let typing = ctx.egui_wants_keyboard_input();
        let (undo, redo, save, delete, add, events) = ctx.input(|i| {
            let cmd = i.modifiers.command;
            (
                cmd && !i.modifiers.shift && i.key_pressed(egui::Key::Z),
                cmd && (i.key_pressed(egui::Key::Y)
                    || (i.modifiers.shift && i.key_pressed(egui::Key::Z))),
                cmd && i.key_pressed(egui::Key::S),
                i.key_pressed(egui::Key::Delete) || i.key_pressed(egui::Key::Backspace),
                i.modifiers.shift && i.key_pressed(egui::Key::A),
                i.events.clone(),
            )
        });
        if save {
            self.save();
        }
        if typing {
            return;
        }
        if undo {
            self.undo();
        }
        if redo {
            self.redo();
        }
        let selected = self.canvas.selected(ctx);
        if delete && !selected.is_empty() {
            self.remove_nodes(&selected);
        }
        if add {
            self.palette_open = true;
        }
        if ctx.input(|i| i.key_pressed(egui::Key::Home)) {
            self.canvas.fit(self.doc.graph());
        }
        for e in events {
            match e {
                egui::Event::Copy | egui::Event::Cut => {
                    if let Some(text) = self.copy(&selected) {
                        ctx.copy_text(text);
                        if matches!(e, egui::Event::Cut) {
                            self.remove_nodes(&selected);
                        }
                    }
                }
                egui::Event::Paste(text) => {
                    self.paste(&text);
                }
                _ => {}
            }
        }
    }

    /// One frame of the whole editor.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let ctx = &ui.ctx().clone();
        let started = Instant::now();
        self.poll_reload();
        self.shelf.refresh(ctx);
        self.shortcuts(ctx);
        self.top_bar(ui);
        self.status_bar(ui);
        egui::Panel::left("inspector")
            .default_size(290.0)
            .resizable(true)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.inspector_ui(ui));
            });
        egui::Panel::right("viewer")
            .default_size(560.0)
            .resizable(true)
            .show(ui, |ui| {
                self.viewport_ui(ui);
                ui.separator();
                self.art_ui(ui);
                ui.separator();
                self.breakdown_ui(ui);
            });
        egui::CentralPanel::default().show(ui, |ui| {
            let decor = NodeDecor {
                thumbnails: self.thumbs.iter().map(|(k, d)| (k.clone(), d.id)).collect(),
                errors: self.node_errors.clone(),
                viewed: self.viewed.clone().or_else(|| self.graph_output()),
                thumbnail_size: {
                    let (w, h) = self.size;
                    egui::vec2(
                        THUMBNAIL_WIDTH as f32,
                        (THUMBNAIL_WIDTH * h / w.max(1)) as f32,
                    )
                },
            };
            let actions = self.canvas.show(
                ui,
                &self.doc.loaded.graph,
                &self.session.project.registry,
                self.doc.revision,
                &decor,
            );
            self.apply_canvas(actions);
        });
        self.palette_window(ctx);
        self.recovery_window(ctx);
        // A drag's last change arrives with the release; the gesture ends after it.
        if ctx.input(|i| !i.pointer.any_down()) {
            self.doc.end_gesture();
        }
        let duration = self.scene_duration();
        if self.timeline.tick(duration) {
            self.needs_render = true;
        }
        if self.timeline.playing {
            ctx.request_repaint();
        }
        if self.needs_render {
            self.render();
            ctx.request_repaint();
        }
        self.autosave();
        self.frame_times.push(started.elapsed().as_secs_f32());
        if self.frame_times.len() > 240 {
            self.frame_times.remove(0);
        }
    }

    fn top_bar(&mut self, ui: &mut egui::Ui) {
        let ctx = &ui.ctx().clone();
        egui::Panel::top("toolbar").show(ui, |ui| {
            ui.horizontal_wrapped(|ui| {
                let name = self
                    .doc
                    .path()
                    .file_name()
                    .map(|n| n.to_string_lossy().to_string())
                    .unwrap_or_default();
                let dirty = if self.doc.is_dirty() { " •" } else { "" };
                ui.strong(format!("{name}{dirty}"));
                ui.separator();
                if ui.button("Save").on_hover_text("Ctrl+S, atomic").clicked() {
                    self.save();
                }
                ui.menu_button("Open…", |ui| {
                    ui.label("graph file (relative to the project)");
                    ui.text_edit_singleline(&mut self.open_path);
                    if ui.button("Open").clicked() {
                        let p = self.session.project.root.join(&self.open_path);
                        self.open(&p);
                        ui.close();
                    }
                });
                if ui
                    .add_enabled(self.doc.can_undo(), egui::Button::new("Undo"))
                    .on_hover_text("Ctrl+Z")
                    .clicked()
                {
                    self.undo();
                }
                if ui
                    .add_enabled(self.doc.can_redo(), egui::Button::new("Redo"))
                    .on_hover_text("Ctrl+Shift+Z or Ctrl+Y")
                    .clicked()
                {
                    self.redo();
                }
                ui.separator();
                if ui
                    .button("Add node…")
                    .on_hover_text("Shift+A; right-click the canvas, or drop a wire on it")
                    .clicked()
                {
                    self.palette_open = true;
                }
                if ui
                    .button("Fit")
                    .on_hover_text("show the whole graph (Home)")
                    .clicked()
                {
                    self.canvas.fit(self.doc.graph());
                }
                if ui
                    .button("Arrange")
                    .on_hover_text("lay the nodes out in columns, sources on the left")
                    .clicked()
                {
                    self.layout(None, edit::arrange);
                }
                let selected = self.canvas.selected(ctx);
                if ui
                    .button("Frame")
                    .on_hover_text("a named backdrop around the selected nodes")
                    .clicked()
                {
                    let n = self.doc.graph().frames.len() + 1;
                    let at = self
                        .doc
                        .graph()
                        .nodes
                        .values()
                        .map(|n| n.pos)
                        .next()
                        .unwrap_or((0.0, 0.0));
                    self.apply(None, |g, _| {
                        Ok(edit::add_frame(g, &format!("frame {n}"), &selected, at))
                    });
                }
                if ui.button("Copy").clicked()
                    && let Some(text) = self.copy(&selected)
                {
                    ctx.copy_text(text);
                }
                if ui.button("Paste").clicked()
                    && let Some(text) = self.clipboard.clone()
                {
                    self.paste(&text);
                }
                ui.separator();
                let before = (self.tier, self.thumbnails);
                egui::ComboBox::from_id_salt("tier")
                    .selected_text(self.tier.name())
                    .show_ui(ui, |ui| {
                        for t in Tier::ALL {
                            ui.selectable_value(&mut self.tier, t, t.name());
                        }
                    });
                ui.checkbox(&mut self.thumbnails, "thumbnails");
                if before != (self.tier, self.thumbnails) {
                    self.changed();
                }
            });
        });
    }

    fn status_bar(&mut self, ui: &mut egui::Ui) {
        egui::Panel::bottom("log")
            .resizable(true)
            .default_size(110.0)
            .show(ui, |ui| {
                ui.horizontal(|ui| {
                    if let Some(why) = &self.refusal {
                        ui.colored_label(
                            egui::Color32::from_rgb(240, 160, 60),
                            format!("refused: {why}"),
                        );
                    } else if let Some((x, y, v)) = self.probe {
                        ui.monospace(format!(
                            "({x}, {y}) = {:.4} {:.4} {:.4} {:.4}",
                            v[0], v[1], v[2], v[3]
                        ));
                    } else {
                        ui.label("");
                    }
                });
                ui.separator();
                egui::ScrollArea::vertical()
                    .stick_to_bottom(true)
                    .show(ui, |ui| {
                        for (level, message) in &self.log {
                            let color = match level {
                                LogLevel::Info => ui.visuals().weak_text_color(),
                                LogLevel::Warning => egui::Color32::from_rgb(230, 170, 60),
                                LogLevel::Error => egui::Color32::from_rgb(240, 90, 70),
                            };
                            ui.colored_label(color, message);
                        }
                    });
            });
    }

    fn inspector_ui(&mut self, ui: &mut egui::Ui) {
        let selected = self.canvas.selected(ui.ctx());
        let focus = if selected.len() == 1 {
            selected.first().cloned()
        } else {
            self.focus.clone()
        };
        // Presets first: the quickest way to a look (thesis 6.1.1).
        let graph_path = self.doc.path().to_path_buf();
        let actions = egui::CollapsingHeader::new("Style presets")
            .default_open(true)
            .show(ui, |ui| self.shelf.show(ui, &graph_path))
            .body_returned
            .unwrap_or_default();
        for a in actions {
            self.shelf_action(a);
        }
        ui.separator();
        let mut changes = Vec::new();
        ui.heading("Inspector");
        let in_use = self
            .plan
            .as_ref()
            .map(|p| p.scene_relative.as_slice())
            .unwrap_or_default();
        match &focus {
            Some(id) => changes.extend(inspector::node_params(
                ui,
                self.doc.graph(),
                &self.session.project.registry,
                id,
                in_use,
            )),
            None => {
                ui.label("select a node to edit its parameters");
            }
        }
        ui.separator();
        ui.heading("Style parameters");
        if self.doc.graph().exposed.is_empty() {
            ui.label("the graph exposes none");
        }
        changes.extend(inspector::exposed_params(
            ui,
            self.doc.graph(),
            &self.session.project.registry,
            in_use,
        ));
        for c in changes {
            self.apply_change(c);
        }
        if !self.doc.graph().frames.is_empty() {
            ui.separator();
            ui.heading("Frames");
            let mut remove = None;
            let mut rename = None;
            for (i, f) in self.doc.graph().frames.iter().enumerate() {
                ui.horizontal(|ui| {
                    let mut name = f.name.clone();
                    if ui.text_edit_singleline(&mut name).changed() {
                        rename = Some((i, name));
                    }
                    if ui
                        .small_button("✖")
                        .on_hover_text("remove the frame")
                        .clicked()
                    {
                        remove = Some(i);
                    }
                });
            }
            if let Some((i, name)) = rename {
                self.apply(Some(&format!("frame:{i}")), |g, _| {
                    g.frames[i].name = name;
                    Ok(())
                });
            }
            if let Some(i) = remove {
                self.apply(None, |g, _| {
                    g.frames.remove(i);
                    Ok(())
                });
            }
        }
    }

    fn viewport_ui(&mut self, ui: &mut egui::Ui) {
        let before = self.view;
        ui.horizontal_wrapped(|ui| {
            let target = self
                .viewed
                .clone()
                .or_else(|| self.graph_output())
                .map(|r| r.to_string())
                .unwrap_or_else(|| "nothing".to_string());
            ui.strong(format!("Viewer: {target}"));
            if self.viewed.is_some() && ui.small_button("show output").clicked() {
                self.viewed = None;
                self.changed();
            }
        });
        ui.horizontal_wrapped(|ui| {
            for c in Channel::ALL {
                ui.selectable_value(&mut self.view.channel, c, c.label());
            }
            ui.separator();
            ui.selectable_value(&mut self.view.srgb, true, "sRGB");
            ui.selectable_value(&mut self.view.srgb, false, "linear");
            ui.checkbox(&mut self.view.invert, "invert")
                .on_hover_text("show negative values (signed control maps)");
            ui.add(egui::Slider::new(&mut self.view.exposure, -10.0..=10.0).text("exposure"));
        });
        if before != self.view {
            self.changed();
        }
        let duration = self.scene_duration();
        if duration > 0.0 && self.timeline.ui(ui, duration) {
            self.needs_render = true;
        }
        let Some(display) = &self.main_display else {
            ui.label("no picture yet");
            return;
        };
        let (w, h) = display.size;
        let avail = ui.available_width().max(64.0);
        let scale = (avail / w as f32).min(1.5);
        let size = egui::vec2(w as f32 * scale, h as f32 * scale);
        let response =
            ui.add(egui::Image::new((display.id, size)).sense(egui::Sense::click_and_drag()));
        self.viewport_rect = Some(response.rect);
        if let Some(pos) = response.hover_pos() {
            let local = (pos - response.rect.min) / scale;
            if local.x >= 0.0 && local.y >= 0.0 {
                self.probe_at(local.x as u32, local.y as u32);
            }
        }
        let tool = self.art_panel.tool;
        if tool == super::art::Tool::Paint {
            // The brush outline under the cursor, at its size in the picture.
            if let Some(pos) = response.hover_pos() {
                let color = if self.art_panel.brush.negative {
                    egui::Color32::from_rgb(90, 160, 255)
                } else {
                    egui::Color32::from_rgb(255, 170, 60)
                };
                ui.painter_at(response.rect).circle_stroke(
                    pos,
                    self.art_panel.brush.radius * scale,
                    egui::Stroke::new(1.5, color),
                );
            }
            if let Some(pos) = response.interact_pointer_pos()
                && (response.dragged_by(egui::PointerButton::Primary)
                    || response.clicked()
                    || response.drag_started())
            {
                let local = ((pos - response.rect.min) / scale).to_pos2();
                let first = response.drag_started() || response.clicked();
                // Dabs every half radius along the pointer's path, however few frames the
                // renderer manages while the brush moves.
                let from = if first { None } else { self.last_dab };
                // A drag is recognised only once the pointer has moved: the stroke starts
                // where the button went down.
                let from = match (from, response.drag_started()) {
                    (None, true) => ui
                        .input(|i| i.pointer.press_origin())
                        .map(|o| ((o - response.rect.min) / scale).to_pos2())
                        .inspect(|o| {
                            self.paint_at(o.x, o.y, true);
                        }),
                    (f, _) => f,
                };
                let spacing = (self.art_panel.brush.radius * 0.5).max(1.0);
                match from {
                    Some(start) => {
                        let steps = ((local - start).length() / spacing).floor() as u32;
                        for k in 1..=steps.min(256) {
                            let p = start
                                + (local - start) * (k as f32 * spacing / (local - start).length());
                            self.paint_at(p.x, p.y, false);
                            self.last_dab = Some(p);
                        }
                    }
                    None => {
                        self.paint_at(local.x, local.y, first);
                        self.last_dab = Some(local);
                    }
                }
            }
            if !response.dragged() {
                self.last_dab = None;
            }
            return;
        }
        if tool == super::art::Tool::MoveProxy {
            self.move_proxy(&response, size.y);
            return;
        }
        // A click (no drag) selects the object under the cursor for the art panel.
        if response.clicked()
            && let Some(pos) = response.interact_pointer_pos()
        {
            let local = (pos - response.rect.min) / scale;
            self.art_panel.mesh = self.pick_at(local.x, local.y);
        }
        // Orbit (drag), pan (right or middle drag, or Shift+drag), zoom (scroll).
        if let Some(orbit) = &mut self.orbit {
            let before = *orbit;
            let shift = ui.input(|i| i.modifiers.shift);
            if response.dragged_by(egui::PointerButton::Primary) && !shift {
                orbit.rotate(response.drag_delta(), size.y);
            } else if response.dragged_by(egui::PointerButton::Secondary)
                || response.dragged_by(egui::PointerButton::Middle)
                || (shift && response.dragged_by(egui::PointerButton::Primary))
            {
                orbit.pan(response.drag_delta(), size.y);
            }
            if response.hovered() {
                let scroll = ui.input(|i| i.smooth_scroll_delta.y);
                if scroll != 0.0 {
                    orbit.zoom(scroll);
                }
            }
            if *orbit != before {
                self.needs_render = true;
            }
        }
    }

    /// Art direction of the scene (thesis 6.1: material, mapped and proxy control).
    fn art_ui(&mut self, ui: &mut egui::Ui) {
        // Art direction of the scene (thesis 6.1: material, mapped and proxy control).
        let scene = self.scene_path();
        let disabled = match (&scene, self.doc.art_path()) {
            (None, _) => Some("the graph renders no scene".to_string()),
            (Some(_), None) => {
                Some("the scene's art-direction file could not be read (see the log)".to_string())
            }
            _ => None,
        };
        let root = self.session.project.root.clone();
        let view = super::art::ArtView {
            scene: scene.as_deref().and_then(|p| self.renderer.scene(p)),
            art: &self.doc.art,
            project_root: &root,
            disabled,
        };
        let panel = &mut self.art_panel;
        let max_height = (ui.available_height() * 0.6).max(120.0);
        let art_actions = egui::CollapsingHeader::new("Art direction")
            .default_open(true)
            .show(ui, |ui| {
                egui::ScrollArea::vertical()
                    .id_salt("art direction")
                    .max_height(max_height)
                    .show(ui, |ui| panel.show(ui, &view))
                    .inner
            })
            .body_returned
            .unwrap_or_default();
        for a in art_actions {
            self.art_action(a);
        }
    }

    fn breakdown_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("Operation breakdown");
        let Some(plan) = &self.plan else {
            ui.label("not rendered yet");
            return;
        };
        let stats = self.stats.clone().unwrap_or_default();
        let total = if self.stable_text {
            "–".to_string()
        } else {
            format!("{:.1}", stats.total_ms)
        };
        ui.label(format!(
            "{} passes · {}x{} {} · {total} ms · targets {:.1} MiB ({:.1} MiB without reuse)",
            plan.passes.len(),
            plan.width,
            plan.height,
            plan.tier.name(),
            plan.memory_bytes as f64 / (1024.0 * 1024.0),
            plan.memory_bytes_without_reuse as f64 / (1024.0 * 1024.0),
        ));
        let timing = if self.renderer.ctx.timestamps {
            "GPU timestamps"
        } else {
            "CPU wall clock per pass (the adapter has no timestamps)"
        };
        ui.label(egui::RichText::new(timing).weak().small());
        // One row per pass, then the muted nodes; only the rows in view are laid out, so a
        // plan of a thousand passes costs what a screenful does.
        let muted: Vec<&str> = plan
            .elided
            .iter()
            .filter(|e| e.reason == "muted")
            .map(|e| e.node.as_str())
            .collect();
        let rows = plan.passes.len() + muted.len();
        let row_height = ui.spacing().interact_size.y;
        let mut toggles = Vec::new();
        egui::ScrollArea::vertical()
            .id_salt("breakdown")
            .auto_shrink([false, true])
            .show_rows(ui, row_height, rows, |ui, range| {
                for i in range {
                    ui.horizontal(|ui| {
                        if let Some(pass) = plan.passes.get(i) {
                            let mut on = true;
                            if ui
                                .checkbox(&mut on, "")
                                .on_hover_text(format!("disable `{}` (mutes the node)", pass.node))
                                .changed()
                            {
                                toggles.push((pass.node.clone(), true));
                            }
                            let t = stats
                                .passes
                                .get(i)
                                .and_then(|t| t.gpu_ms.or(t.cpu_ms))
                                .filter(|_| !self.stable_text);
                            let ms = t
                                .map(|t| format!("{t:7.2}"))
                                .unwrap_or_else(|| "      –".to_string());
                            ui.monospace(ms);
                            ui.label(pass.label());
                        } else if let Some(node) = muted.get(i - plan.passes.len()) {
                            let mut on = false;
                            if ui
                                .checkbox(&mut on, "")
                                .on_hover_text("enable (unmute)")
                                .changed()
                            {
                                toggles.push((node.to_string(), false));
                            }
                            ui.monospace("      –");
                            ui.label(egui::RichText::new(format!("{node} (muted)")).weak());
                        }
                    });
                }
            });
        for (node, mute) in toggles {
            self.set_muted(&node, mute);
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
                            let _ = std::fs::remove_file(t);
                        }
                        self.log(LogLevel::Info, format!("deleted preset {}", file.display()));
                    }
                    Err(e) => self.log(
                        LogLevel::Error,
                        format!("{}: cannot delete the preset: {e}", file.display()),
                    ),
                }
                self.shelf.invalidate();
            }
            ShelfAction::Save(name) => {
                if let Err(e) = self.save_preset(&name) {
                    self.log(LogLevel::Error, format!("preset `{name}` not saved: {e}"));
                }
                self.shelf.invalidate();
            }
        }
    }

    /// Sets the style parameters a preset names (one undo step), opening its graph first when
    /// it is another one. Values for parameters the graph does not expose are reported.
    pub fn apply_preset(&mut self, file: &Path) {
        let preset = match crate::preset::load(file) {
            Ok(p) => p,
            Err(e) => return self.log(LogLevel::Error, e),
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
        self.apply(None, |g, _| {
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
        let folder = self.shelf.folder().to_path_buf();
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
        crate::graph::write_atomically(&file, format!("{text}\n").as_bytes())
            .map_err(|e| format!("{}: {e}", file.display()))?;
        self.log(LogLevel::Info, format!("saved preset {}", file.display()));
        Ok(file)
    }

    fn palette_window(&mut self, ctx: &egui::Context) {
        if !self.palette_open {
            return;
        }
        let mut open = true;
        let mut picked = None;
        egui::Window::new("Add node")
            .open(&mut open)
            .collapsible(false)
            .resizable(false)
            .show(ctx, |ui| {
                picked = palette::show(
                    ui,
                    &self.session.project.registry,
                    &mut self.palette_search,
                    None,
                );
            });
        if let Some(kind) = picked {
            // Beside the right-most node, so the new one is in reach.
            let g = self.doc.graph();
            let x = g.nodes.values().map(|n| n.pos.0).fold(0.0, f32::max) + 260.0;
            let y = g.nodes.values().map(|n| n.pos.1).next().unwrap_or(0.0);
            self.add_node(&kind, (x, y));
            self.palette_search.clear();
            open = false;
        }
        self.palette_open = open;
    }

    fn recovery_window(&mut self, ctx: &egui::Context) {
        let Some(offer) = &self.recovery_offer else {
            return;
        };
        let path = offer.path.display().to_string();
        let mut accept = false;
        let mut discard = false;
        egui::Window::new("Recover unsaved edits?")
            .collapsible(false)
            .show(ctx, |ui| {
                ui.label(format!(
                    "Atelier did not close cleanly last time: {path} holds edits of this graph that were never saved."
                ));
                ui.horizontal(|ui| {
                    accept = ui.button("Recover").clicked();
                    discard = ui.button("Discard").clicked();
                });
            });
        if accept {
            self.accept_recovery();
        } else if discard {
            self.discard_recovery();
        }
    }

    /// A close request: unsaved edits stay in the recovery file, so nothing is lost.
    pub fn on_close(&mut self) {
        if !self.close_requested {
            self.close_requested = true;
            self.autosave_now();
        }
    }
}

impl eframe::App for EditorApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        if ui.ctx().input(|i| i.viewport().close_requested()) {
            self.on_close();
        }
        EditorApp::ui(self, ui);
        // Keep polling the file watcher for hot reload.
        ui.ctx().request_repaint_after(Duration::from_millis(300));
    }

    fn on_exit(&mut self) {
        self.on_close();
    }
}

/// A parameter value for tests and scripts: what the graph holds for `node.param`, else the
/// descriptor default.
pub fn param_value(app: &EditorApp, node: &str, param: &str) -> Option<ParamValue> {
    let n = app.doc.graph().nodes.get(node)?;
    n.params.get(param).cloned().or_else(|| {
        app.session
            .project
            .registry
            .get(&n.kind)?
            .desc
            .param(param)
            .map(|p| p.default.clone())
    })
}
