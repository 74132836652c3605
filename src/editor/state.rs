//! What the editor holds and how it starts. One type, [`EditorApp`], serves the real window
//! (eframe) and the tests (egui_kittest), so both run the same code on the same device.
//!
//! The document owns the graph; the session is the watched project without a graph of its
//! own. What the user does arrives as [`super::commands::Action`]s from the panels; edits are
//! in `commands`, rendering in `preview`, files and reload in `files`, drawing in `panels` and
//! `viewport`.

use super::canvas::Canvas;
use super::document::Document;
use super::files::{Files, RecoveryOffer};
use super::panels::Panels;
use super::preview::Preview;
use super::viewer::ViewSettings;
use crate::compile::{Plan, Tier};
use crate::gpu::Context;
use crate::graph::group::Kinds;
use crate::graph::{GroupScope, ParamValue};
use crate::project::Project;
use crate::reload::LiveProject;
use crate::render::Renderer;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Duration;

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
    /// Where the panel layout and recent files are remembered (None: nothing is).
    pub settings: Option<PathBuf>,
}

impl EditorOptions {
    pub fn new(project_root: impl Into<PathBuf>, graph: impl Into<PathBuf>) -> EditorOptions {
        let project_root = project_root.into();
        EditorOptions {
            recovery_dir: Some(project_root.join(".atelier").join("recovery")),
            settings: Some(project_root.join(".atelier").join("editor.ron")),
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

/// How many lines the log panel keeps.
const LOG_LINES: usize = 500;

pub struct EditorApp {
    /// The watched project (kinds, scene override); the graph is the document's.
    pub(super) session: LiveProject,
    pub(super) doc: Document,
    pub(super) canvas: Canvas,
    pub(super) renderer: Renderer,
    pub(super) preview: Preview,
    pub(super) files: Files,
    pub(super) panels: Panels,
    /// The last refused edit (an incompatible link …), shown in the status bar.
    pub(super) refusal: Option<String>,
    /// The node in the inspector when the canvas selects none or several.
    pub(super) focus: Option<String>,
    /// Nodes copied in this window, for the Paste button.
    pub(super) clipboard: Option<String>,
    pub(super) log: Vec<(LogLevel, String)>,
    /// Frame times of the UI (seconds), newest last, for the status bar and benchmarks.
    pub(super) frame_times: Vec<f32>,
    /// Panel layout and recent files, remembered between sessions.
    pub(super) settings: super::settings::Settings,
    /// The Open and Save As dialog.
    pub(super) dialogs: super::dialog::Dialogs,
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
        let (session, loaded) =
            LiveProject::open(&options.project_root, &options.graph, options.scene)
                .map_err(|e| e.to_string())?;
        let mut renderer = Renderer::with_context(ctx);
        // A slider re-runs only the passes downstream of its node.
        renderer.set_pass_cache(Some(crate::render::PASS_CACHE_BUDGET));
        let preview = Preview::new(
            render_state.renderer.clone(),
            &renderer.ctx.device,
            options.size,
            options.tier,
        );
        let (mut settings, settings_warning) = super::settings::Settings::load(options.settings);
        settings.now.remember(&options.graph);
        let mut app = EditorApp {
            settings,
            dialogs: super::dialog::Dialogs::new(),
            panels: Panels::new(&session.project.root),
            session,
            doc: Document::new(loaded),
            canvas: Canvas::default(),
            renderer,
            preview,
            files: Files::new(options.recovery_dir, options.autosave_every),
            refusal: None,
            focus: None,
            clipboard: None,
            log: Vec::new(),
            frame_times: Vec::new(),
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
        if let Some(w) = settings_warning {
            app.log(LogLevel::Warning, w);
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
        if self.log.len() > LOG_LINES {
            self.log.remove(0);
        }
    }

    /// The lines of the log panel, oldest first.
    pub fn messages(&self) -> &[(LogLevel, String)] {
        &self.log
    }

    /// The open graph, its art direction and their undo history.
    pub fn doc(&self) -> &Document {
        &self.doc
    }

    /// The document, for edits a script makes directly (call [`EditorApp::render`] after).
    pub fn doc_mut(&mut self) -> &mut Document {
        &mut self.doc
    }

    /// The project: its root and the registry of node kinds.
    pub fn project(&self) -> &Project {
        &self.session.project
    }

    pub fn renderer(&self) -> &Renderer {
        &self.renderer
    }

    pub fn canvas(&self) -> &Canvas {
        &self.canvas
    }

    /// The canvas, to move its view (benchmarks, scripts).
    pub fn canvas_mut(&mut self) -> &mut Canvas {
        &mut self.canvas
    }

    /// The plan of the last render that ran.
    pub fn plan(&self) -> Option<&Plan> {
        self.preview.plan.as_ref()
    }

    /// The timings of the last render that ran (which passes ran, which the pass cache kept).
    pub fn frame_stats(&self) -> Option<&crate::gpu::FrameStats> {
        self.preview.stats.as_ref()
    }

    /// Node → why it cannot run yet (a required input unconnected), drawn in amber.
    pub fn node_incomplete(&self) -> &BTreeMap<String, String> {
        &self.preview.node_incomplete
    }

    /// Node → message, drawn as badges.
    pub fn node_errors(&self) -> &BTreeMap<String, String> {
        &self.preview.node_errors
    }

    /// The last refused edit, shown in the status bar.
    pub fn refusal(&self) -> Option<&str> {
        self.refusal.as_deref()
    }

    /// The node the inspector shows when the canvas selects none or several.
    pub fn focus(&self) -> Option<&str> {
        self.focus.as_deref()
    }

    /// How the viewport turns its target into a picture.
    pub fn view(&self) -> &ViewSettings {
        &self.preview.view
    }

    /// The texel under the cursor: (x, y, value).
    pub fn probe(&self) -> Option<(u32, u32, [f32; 4])> {
        self.preview.probe
    }

    /// The viewport's render size in pixels.
    pub fn size(&self) -> (u32, u32) {
        self.preview.size
    }

    pub fn thumbnails(&self) -> bool {
        self.preview.thumbnails
    }

    /// Turns node thumbnails on or off from the next render on.
    pub fn set_thumbnails(&mut self, on: bool) {
        self.preview.thumbnails = on;
    }

    /// Hides what changes from run to run (pass times), for snapshot tests and screenshots.
    pub fn set_stable_text(&mut self, stable: bool) {
        self.panels.stable_text = stable;
    }

    /// Where the viewport picture was drawn last frame (screen points).
    pub fn viewport_rect(&self) -> Option<egui::Rect> {
        self.panels.viewport_rect
    }

    /// PaintFX, proxies, material and NoiseFX of the scene.
    pub fn art_panel(&self) -> &super::art::ArtPanel {
        &self.panels.art
    }

    pub fn art_panel_mut(&mut self) -> &mut super::art::ArtPanel {
        &mut self.panels.art
    }

    /// Playback of the scene's glTF animation.
    pub fn timeline(&self) -> &super::timeline::Timeline {
        &self.panels.timeline
    }

    pub fn timeline_mut(&mut self) -> &mut super::timeline::Timeline {
        &mut self.panels.timeline
    }

    /// The recovery file found at start, while the user has not answered.
    pub fn recovery_offer(&self) -> Option<&RecoveryOffer> {
        self.files.recovery_offer.as_ref()
    }

    /// The remembered panel layout and recent files.
    pub fn settings(&self) -> &super::settings::EditorSettings {
        &self.settings.now
    }

    /// The viewer's 2D zoom and pan.
    pub fn picture_view(&self) -> super::viewport::PictureView {
        self.preview.picture
    }

    pub fn set_picture_view(&mut self, view: super::viewport::PictureView) {
        self.preview.picture = view;
    }

    /// Whether the viewer shows in a window of its own.
    pub fn viewer_popped(&self) -> bool {
        self.panels.viewer_popped
    }

    /// The node following the pointer after Shift+A, until a click puts it down.
    pub fn placing(&self) -> Option<&str> {
        self.panels.placing.as_deref()
    }

    /// Whether the file dialog is showing, and for what.
    pub fn file_dialog(&self) -> Option<super::dialog::Purpose> {
        self.dialogs.showing()
    }

    /// Frame times of the UI (seconds), newest last.
    pub fn frame_times(&self) -> &[f32] {
        &self.frame_times
    }

    /// A parameter value for tests and scripts: what the graph holds for `node.param`, else
    /// the descriptor default.
    pub fn param_value(&self, node: &str, param: &str) -> Option<ParamValue> {
        let n = self.doc.graph().nodes.get(node)?;
        n.params.get(param).cloned().or_else(|| {
            self.kinds()
                .get(&n.kind)?
                .desc
                .param(param)
                .map(|p| p.default.clone())
        })
    }

    /// Node kinds as the open graph sees them: the registry's and its groups' interfaces.
    pub fn kinds(&self) -> Kinds<'_> {
        Kinds::new(
            &self.session.project.registry,
            GroupScope {
                inline: &self.doc.root().groups,
                library: &self.session.project.groups,
            },
        )
    }

    pub(super) fn changed(&mut self) {
        self.preview.needs_render = true;
    }
}

impl eframe::App for EditorApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        self.watch_close(&ctx);
        if ctx.input(|i| i.viewport().close_requested()) && !self.doc.is_dirty() {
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
