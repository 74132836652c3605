//! The editor's frame and its panels: toolbar, log, inspector, art direction, operation
//! breakdown, the palette and recovery windows, and the keyboard shortcuts. Each panel draws
//! from the app, changes only its own widget state and returns [`Action`]s; the frame applies
//! them ([`EditorApp::act`]) right after the panel that asked, so the rest of the frame sees
//! the result as before.

use super::art::ArtPanel;
use super::canvas::{CanvasAction, NodeDecor};
use super::commands::Action;
use super::inspector;
use super::palette;
use super::presets::Shelf;
use super::settings::PanelLayout;
use super::state::{EditorApp, LogLevel};
use super::timeline::Timeline;
use crate::compile::Tier;
use crate::graph::GroupScope;
use crate::graph::group::Kinds;
use std::path::Path;
use std::time::Instant;

/// The panels' ids (their sizes are remembered under these).
const INSPECTOR: &str = "inspector";
const VIEWER: &str = "viewer";
const LOG: &str = "log";

/// The colour of a log line.
fn log_color(ui: &egui::Ui, level: LogLevel) -> egui::Color32 {
    match level {
        LogLevel::Info => ui.visuals().weak_text_color(),
        LogLevel::Warning => egui::Color32::from_rgb(230, 170, 60),
        LogLevel::Error => egui::Color32::from_rgb(240, 90, 70),
    }
}

/// How many frame times the editor keeps.
const FRAME_TIMES: usize = 240;

/// The state of the panels' own widgets.
pub(super) struct Panels {
    pub(super) palette_open: bool,
    palette_search: String,
    /// Find node (Ctrl+F).
    pub(super) find_open: bool,
    find_search: String,
    /// The inspector's parameter filter.
    pub(super) param_filter: String,
    /// The breakdown's rows as last shown, so a muted pass keeps its place.
    breakdown_rows: Vec<super::breakdown::Row>,
    /// The style preset shelf.
    pub(super) shelf: Shelf,
    /// Playback of the scene's glTF animation.
    pub(super) timeline: Timeline,
    /// PaintFX, proxies, material and NoiseFX of the scene.
    pub(super) art: ArtPanel,
    /// Hides what changes from run to run (pass times), for snapshot tests and screenshots.
    pub(super) stable_text: bool,
    /// Where the viewport picture was drawn last frame (screen points).
    pub(super) viewport_rect: Option<egui::Rect>,
    /// The last brush dab of the stroke in progress (picture pixels).
    pub(super) last_dab: Option<egui::Pos2>,
    /// The viewer shows in a window of its own.
    pub(super) viewer_popped: bool,
    /// The "New kind…" form.
    pub(super) new_kind: super::new_kind::NewKindForm,
    /// Which graphs of the project read each control channel.
    pub(super) art_scope: super::art_scope::ArtScope,
    /// The palette was opened with Shift+A: its pick follows the pointer.
    pub(super) place_at_pointer: bool,
    /// The new node following the pointer until a click puts it down.
    pub(super) placing: Option<String>,
    /// Tab entered or left a group: egui moved the keyboard focus on the same key, and the
    /// focused widget would swallow the next shortcuts; it is taken back at the frame's end.
    pub(super) drop_focus: bool,
}

impl Panels {
    pub(super) fn new(project_root: &Path) -> Panels {
        Panels {
            palette_open: false,
            palette_search: String::new(),
            find_open: false,
            find_search: String::new(),
            param_filter: String::new(),
            breakdown_rows: Vec::new(),
            shelf: Shelf::new(project_root),
            timeline: Timeline::default(),
            art: ArtPanel::default(),
            stable_text: false,
            viewport_rect: None,
            last_dab: None,
            viewer_popped: false,
            art_scope: Default::default(),
            new_kind: Default::default(),
            place_at_pointer: false,
            placing: None,
            drop_focus: false,
        }
    }
}

impl EditorApp {
    /// One frame of the whole editor.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let ctx = &ui.ctx().clone();
        let started = Instant::now();
        self.poll_reload();
        self.panels.shelf.refresh(ctx);
        let actions = self.shortcuts(ctx);
        self.act(ctx, actions);
        let actions = self.top_bar(ui);
        self.act(ctx, actions);
        let mut layout = self.settings.now.layout;
        self.status_bar(ui, &mut layout.log_open);
        let actions = egui::Panel::left(INSPECTOR)
            .default_size(layout.inspector_width)
            .resizable(true)
            .show_collapsible(ui, &mut layout.inspector_open, |ui| {
                // Scrolling both ways keeps the panel as wide as the user made it: a node
                // with wide rows would otherwise widen it and shift the canvas.
                egui::ScrollArea::both()
                    .auto_shrink([false, false])
                    .show(ui, |ui| self.inspector_ui(ui))
                    .inner
            })
            .map(|r| r.inner)
            .unwrap_or_default();
        self.act(ctx, actions);
        let mut actions = egui::Panel::right(VIEWER)
            .default_size(layout.viewer_width)
            .resizable(true)
            .show_collapsible(ui, &mut layout.viewer_open, |ui| self.viewer_panel(ui))
            .map(|r| r.inner)
            .unwrap_or_default();
        if self.panels.viewer_popped {
            actions.extend(self.viewer_window(ctx));
        }
        self.act(ctx, actions);
        self.remember_layout(ctx, layout);
        let actions = egui::CentralPanel::default()
            .show(ui, |ui| self.canvas_ui(ui))
            .inner;
        self.act(ctx, actions);
        let mut actions = self.palette_window(ctx);
        actions.extend(self.find_window(ctx));
        actions.extend(self.new_kind_window(ctx));
        self.act(ctx, actions);
        let actions: Vec<Action> = self.dialogs.show(ctx).into_iter().collect();
        self.act(ctx, actions);
        let actions = self.recovery_window(ctx);
        self.act(ctx, actions);
        self.prompt_window(ctx);
        self.place_new_node(ctx);
        // A drag's last change arrives with the release; the gesture ends after it (a node
        // being placed keeps its gesture until the click).
        if ctx.input(|i| !i.pointer.any_down()) && self.panels.placing.is_none() {
            self.doc.end_gesture();
        }
        let duration = self.scene_duration();
        if self.panels.timeline.tick(duration) {
            self.preview.needs_render = true;
        }
        if self.panels.timeline.playing {
            ctx.request_repaint();
        }
        if self.preview.needs_render {
            self.render();
            ctx.request_repaint();
        }
        if std::mem::take(&mut self.panels.drop_focus)
            && let Some(focused) = ctx.memory(|m| m.focused())
        {
            ctx.memory_mut(|m| m.surrender_focus(focused));
        }
        self.autosave();
        self.frame_times.push(started.elapsed().as_secs_f32());
        if self.frame_times.len() > FRAME_TIMES {
            self.frame_times.remove(0);
        }
    }

    /// A node being placed follows the pointer; a press puts it down, Escape takes it back.
    fn place_new_node(&mut self, ctx: &egui::Context) {
        if self.panels.placing.is_none() || self.panels.palette_open {
            return;
        }
        if ctx.input(|i| i.key_pressed(egui::Key::Escape)) {
            self.act(ctx, vec![Action::CancelPlacing]);
        } else if ctx.input(|i| i.pointer.any_pressed()) {
            self.act(ctx, vec![Action::PlaceNode]);
        } else {
            self.follow_pointer(ctx);
        }
    }

    fn top_bar(&mut self, ui: &mut egui::Ui) -> Vec<Action> {
        let ctx = &ui.ctx().clone();
        let mut actions = Vec::new();
        egui::Panel::top("toolbar").show(ui, |ui| {
            ui.horizontal_wrapped(|ui| {
                self.file_buttons(ui, &mut actions);
                ui.separator();
                self.panel_toggles(ui);
                ui.separator();
                self.graph_buttons(ui, ctx, &mut actions);
                ui.separator();
                let preview = &mut self.preview;
                let before = (preview.tier, preview.thumbnails);
                egui::ComboBox::from_id_salt("tier")
                    .selected_text(preview.tier.name())
                    .show_ui(ui, |ui| {
                        for t in Tier::ALL {
                            ui.selectable_value(&mut preview.tier, t, t.name());
                        }
                    });
                ui.checkbox(&mut preview.thumbnails, "thumbnails");
                if before != (preview.tier, preview.thumbnails) {
                    actions.push(Action::Rerender);
                }
                self.problem_counts(ui, &mut actions);
            });
        });
        actions
    }

    /// "⚠ N errors" and "◌ N incomplete": each click jumps to the next such node.
    fn problem_counts(&mut self, ui: &mut egui::Ui, actions: &mut Vec<Action>) {
        let red = egui::Color32::from_rgb(240, 90, 70);
        let amber = egui::Color32::from_rgb(220, 170, 60);
        for (nodes, what, color) in [
            (&self.preview.node_errors, "error", red),
            (&self.preview.node_incomplete, "incomplete", amber),
        ] {
            if nodes.is_empty() {
                continue;
            }
            let n = nodes.len();
            let text = match what {
                "error" if n == 1 => "⚠ 1 error".to_string(),
                "error" => format!("⚠ {n} errors"),
                _ => format!("◌ {n} incomplete"),
            };
            // The node after the focused one, so repeated clicks visit each in turn.
            let next = nodes
                .keys()
                .find(|id| self.focus.as_ref().is_some_and(|f| *id > f))
                .or_else(|| nodes.keys().next())
                .cloned();
            let list: Vec<String> = nodes.iter().map(|(id, m)| format!("{id}: {m}")).collect();
            if ui
                .button(egui::RichText::new(text).color(color))
                .on_hover_text(list.join("\n"))
                .clicked()
                && let Some(id) = next
            {
                actions.push(Action::JumpTo(id));
            }
        }
    }

    /// The status line (a refusal, or the texel under the cursor) and, above it, the log.
    fn status_bar(&self, ui: &mut egui::Ui, log_open: &mut bool) {
        egui::Panel::bottom("status").show(ui, |ui| {
            ui.horizontal(|ui| {
                ui.toggle_value(log_open, "log")
                    .on_hover_text("show or hide the log");
                if let Some(why) = &self.refusal {
                    ui.colored_label(
                        egui::Color32::from_rgb(240, 160, 60),
                        format!("refused: {why}"),
                    );
                } else if let Some((x, y, v)) = self.preview.probe {
                    ui.monospace(format!(
                        "({x}, {y}) = {:.4} {:.4} {:.4} {:.4}",
                        v[0], v[1], v[2], v[3]
                    ));
                } else if let Some((level, last)) = self.log.last().filter(|_| !*log_open) {
                    ui.colored_label(log_color(ui, *level), last);
                }
            });
        });
        let height = self.settings.now.layout.log_height;
        egui::Panel::bottom(LOG)
            .resizable(true)
            .default_size(height)
            .show_collapsible(ui, log_open, |ui| {
                egui::ScrollArea::vertical()
                    .stick_to_bottom(true)
                    .auto_shrink([false, false])
                    .show(ui, |ui| {
                        for (level, message) in &self.log {
                            ui.colored_label(log_color(ui, *level), message);
                        }
                    });
            });
    }

    /// Keeps the panels' sizes and visibility for the next session.
    fn remember_layout(&mut self, ctx: &egui::Context, mut layout: PanelLayout) {
        let size = |id: &str| {
            egui::containers::panel::PanelState::load(ctx, egui::Id::new(id)).map(|s| s.size())
        };
        if layout.inspector_open
            && let Some(s) = size(INSPECTOR)
        {
            layout.inspector_width = s.x;
        }
        if layout.viewer_open
            && !self.panels.viewer_popped
            && let Some(s) = size(VIEWER)
        {
            layout.viewer_width = s.x;
        }
        if layout.log_open
            && let Some(s) = size(LOG)
        {
            layout.log_height = s.y;
        }
        self.settings.now.layout = layout;
        if let Err(e) = self.settings.flush(false) {
            self.log(LogLevel::Warning, e);
        }
    }

    /// Style presets, the focused node's parameters, the style parameters and the frames.
    fn inspector_ui(&mut self, ui: &mut egui::Ui) -> Vec<Action> {
        let selected = self.canvas.selected(ui.ctx());
        let focus = if selected.len() == 1 {
            selected.first().cloned()
        } else {
            self.focus.clone()
        };
        // Presets first: the quickest way to a look (thesis 6.1.1).
        let graph_path = self.doc.path().to_path_buf();
        let shelf = &mut self.panels.shelf;
        let mut actions: Vec<Action> = egui::CollapsingHeader::new("Style presets")
            .default_open(true)
            .show(ui, |ui| shelf.show(ui, &graph_path))
            .body_returned
            .unwrap_or_default()
            .into_iter()
            .map(Action::Shelf)
            .collect();
        ui.separator();
        ui.horizontal(|ui| {
            ui.heading("Inspector");
            let label = ui.label("filter");
            ui.add(
                egui::TextEdit::singleline(&mut self.panels.param_filter)
                    .hint_text("parameter name")
                    .desired_width(120.0)
                    .id(egui::Id::new("atelier.inspector.filter")),
            )
            .labelled_by(label.id);
        });
        let filter = self.panels.param_filter.clone();
        let in_use = self
            .preview
            .plan
            .as_ref()
            .map(|p| p.scene_relative.as_slice())
            .unwrap_or_default();
        let (graph, registry) = (self.doc.graph(), self.kinds());
        if let Some(id) = &focus {
            if let Some(message) = self.preview.node_errors.get(id) {
                ui.colored_label(egui::Color32::from_rgb(240, 90, 70), format!("⚠ {message}"));
            } else if let Some(why) = self.preview.node_incomplete.get(id) {
                ui.colored_label(egui::Color32::from_rgb(220, 170, 60), format!("◌ {why}"));
            }
        }
        match &focus {
            Some(id) => actions.extend(
                inspector::node_params(ui, graph, registry, id, in_use, &filter)
                    .into_iter()
                    .map(Action::Change),
            ),
            None => {
                ui.label("select a node to edit its parameters");
            }
        }
        ui.separator();
        ui.heading("Style parameters");
        if self.doc.root().exposed.is_empty() {
            ui.label("the graph exposes none");
        }
        actions.extend(
            inspector::exposed_params(ui, self.doc.root(), registry, in_use, &filter)
                .into_iter()
                .map(Action::Change),
        );
        actions.extend(self.frames_ui(ui));
        actions
    }

    /// The graph's frames: rename or remove each.
    fn frames_ui(&self, ui: &mut egui::Ui) -> Vec<Action> {
        let mut actions = Vec::new();
        if self.doc.graph().frames.is_empty() {
            return actions;
        }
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
            actions.push(Action::RenameFrame(i, name));
        }
        if let Some(i) = remove {
            actions.push(Action::RemoveFrame(i));
        }
        actions
    }

    /// Art direction of the scene (thesis 6.1: material, mapped and proxy control).
    pub(super) fn art_ui(&mut self, ui: &mut egui::Ui) -> Vec<Action> {
        let scene = self.scene_path();
        let disabled = match (&scene, self.doc.art_path()) {
            (None, _) => Some("the graph renders no scene".to_string()),
            (Some(_), None) => {
                Some("the scene's art-direction file could not be read (see the log)".to_string())
            }
            _ => None,
        };
        self.panels.art_scope.refresh(&self.session.project.root);
        let scope = &self.panels.art_scope;
        let channels = 0..crate::scene::material::CHANNELS.len();
        let view = super::art::ArtView {
            scene: scene.as_deref().and_then(|p| self.renderer.scene(p)),
            art: &self.doc.art,
            project_root: &self.session.project.root,
            disabled,
            sidecar: self.doc.art_path(),
            channel_labels: channels
                .clone()
                .map(|c| super::art_scope::channel_label(c, &scope.graphs_reading(c)))
                .collect(),
            channel_use: channels
                .map(|c| super::art_scope::open_graph_use(self.doc.root(), c))
                .collect(),
        };
        let panel = &mut self.panels.art;
        let max_height = (ui.available_height() * 0.6).max(120.0);
        egui::CollapsingHeader::new("Art direction")
            .default_open(true)
            .show(ui, |ui| {
                egui::ScrollArea::vertical()
                    .id_salt("art direction")
                    .max_height(max_height)
                    .show(ui, |ui| panel.show(ui, &view))
                    .inner
            })
            .body_returned
            .unwrap_or_default()
            .into_iter()
            .map(Action::Art)
            .collect()
    }

    pub(super) fn breakdown_ui(&mut self, ui: &mut egui::Ui) -> Vec<Action> {
        ui.heading("Operation breakdown");
        let Some(plan) = &self.preview.plan else {
            ui.label("not rendered yet");
            return Vec::new();
        };
        let stable = self.panels.stable_text;
        let stats = self.preview.stats.clone().unwrap_or_default();
        let total = if stable {
            "–".to_string()
        } else {
            format!("{:.1}", stats.total_ms)
        };
        let kept = stats.passes.iter().filter(|p| p.cached).count();
        let reran = if kept > 0 {
            format!(" ({} re-run, {kept} kept)", stats.passes.len() - kept)
        } else {
            String::new()
        };
        let pooling = if plan.targets_kept {
            "one per target, kept for the pass cache"
        } else {
            "pooled"
        };
        ui.label(format!(
            "{} passes{reran} · {}x{} {} · {total} ms",
            plan.passes.len(),
            plan.width,
            plan.height,
            plan.tier.name(),
        ));
        ui.label(format!(
            "targets {:.1} MiB, {pooling}",
            plan.memory_bytes as f64 / (1024.0 * 1024.0),
        ));
        let timing = if self.renderer.ctx.timestamps {
            "GPU timestamps"
        } else {
            "CPU wall clock per pass (the adapter has no timestamps)"
        };
        ui.label(egui::RichText::new(timing).weak().small());
        // One row per pass, a muted node's rows where its passes were; only the rows in view
        // are laid out, so a plan of a thousand passes costs what a screenful does.
        let rows = super::breakdown::rows(&self.panels.breakdown_rows, plan);
        let row_height = ui.spacing().interact_size.y;
        let mut toggles = Vec::new();
        let mut jump = None;
        egui::ScrollArea::vertical()
            .id_salt("breakdown")
            .auto_shrink([false, true])
            .show_rows(ui, row_height, rows.len(), |ui, range| {
                for row in &rows[range] {
                    ui.horizontal(|ui| {
                        let Some(i) = row.pass else {
                            let mut on = false;
                            if ui
                                .checkbox(&mut on, "")
                                .on_hover_text("enable (unmute)")
                                .changed()
                            {
                                toggles.push((row.node.clone(), false));
                            }
                            ui.monospace("      –");
                            ui.label(egui::RichText::new(format!("{} (muted)", row.label)).weak());
                            return;
                        };
                        let mut on = true;
                        if ui
                            .checkbox(&mut on, "")
                            .on_hover_text(format!("disable `{}` (mutes the node)", row.node))
                            .changed()
                        {
                            toggles.push((row.node.clone(), true));
                        }
                        let t = stats
                            .passes
                            .get(i)
                            .and_then(|t| t.gpu_ms.or(t.cpu_ms))
                            .filter(|_| !stable);
                        let kept = stats.passes.get(i).is_some_and(|t| t.cached);
                        let ms = match t {
                            Some(t) => format!("{t:7.2}"),
                            // Its inputs did not change: the pass cache kept its targets.
                            None if kept => "   kept".to_string(),
                            None => "      –".to_string(),
                        };
                        ui.monospace(ms);
                        if ui
                            .link(&row.label)
                            .on_hover_text("select the node and bring it into view")
                            .clicked()
                        {
                            jump = Some(row.node.clone());
                        }
                    });
                }
            });
        self.panels.breakdown_rows = rows;
        let mut actions: Vec<Action> = jump.into_iter().map(Action::JumpTo).collect();
        actions.extend(
            toggles
                .into_iter()
                .map(|(node, mute)| Action::Canvas(CanvasAction::Mute(node, mute))),
        );
        actions
    }

    /// The node canvas, with thumbnails, badges and the viewed socket drawn on its nodes.
    fn canvas_ui(&mut self, ui: &mut egui::Ui) -> Vec<Action> {
        let (w, h) = self.preview.thumbnail_size();
        let decor = NodeDecor {
            thumbnails: self
                .preview
                .thumbs
                .iter()
                .map(|(k, d)| (k.clone(), d.id))
                .collect(),
            errors: self.preview.node_errors.clone(),
            incomplete: self.preview.node_incomplete.clone(),
            focused: self.focus.clone(),
            hidden_thumbnails: self.preview.hidden_thumbnails.clone(),
            viewed: self.shown(),
            thumbnail_size: egui::vec2(w as f32, h as f32),
        };
        let kinds = Kinds::new(
            &self.session.project.registry,
            GroupScope {
                inline: &self.doc.root().groups,
                library: &self.session.project.groups,
            },
        );
        let mut actions = self.breadcrumb(ui);
        actions.extend(
            self.canvas
                .show(ui, self.doc.graph(), kinds, self.doc.revision(), &decor)
                .into_iter()
                .map(Action::Canvas),
        );
        actions
    }

    fn palette_window(&mut self, ctx: &egui::Context) -> Vec<Action> {
        if !self.panels.palette_open {
            return Vec::new();
        }
        let mut open = true;
        let mut picked = None;
        let registry = Kinds::new(
            &self.session.project.registry,
            GroupScope {
                inline: &self.doc.root().groups,
                library: &self.session.project.groups,
            },
        );
        let search = &mut self.panels.palette_search;
        // Opens where the pointer is (Shift+A over the canvas), else in the middle.
        let at = ctx
            .pointer_latest_pos()
            .unwrap_or_else(|| ctx.content_rect().center());
        egui::Window::new("Add node")
            .open(&mut open)
            .collapsible(false)
            .resizable(false)
            .default_pos(at)
            .show(ctx, |ui| {
                picked = palette::show(ui, registry, search, None);
            });
        if ctx.input(|i| i.key_pressed(egui::Key::Escape)) {
            search.clear();
            open = false;
        }
        let mut actions = Vec::new();
        if let Some(kind) = picked {
            actions.push(Action::AddFromPalette(kind));
            search.clear();
            open = false;
        }
        self.panels.palette_open = open;
        actions
    }

    fn find_window(&mut self, ctx: &egui::Context) -> Vec<Action> {
        if !self.panels.find_open {
            return Vec::new();
        }
        let mut open = true;
        let mut picked = None;
        let registry = Kinds::new(
            &self.session.project.registry,
            GroupScope {
                inline: &self.doc.root().groups,
                library: &self.session.project.groups,
            },
        );
        let graph = self.doc.graph();
        let search = &mut self.panels.find_search;
        egui::Window::new("Find node")
            .open(&mut open)
            .collapsible(false)
            .resizable(false)
            .default_pos(ctx.content_rect().center())
            .show(ctx, |ui| {
                picked = super::find::show(ui, graph, registry, search);
            });
        if ctx.input(|i| i.key_pressed(egui::Key::Escape)) {
            open = false;
        }
        let mut actions = Vec::new();
        if let Some(id) = picked {
            actions.push(Action::JumpTo(id));
            search.clear();
            open = false;
        }
        self.panels.find_open = open;
        actions
    }

    fn recovery_window(&self, ctx: &egui::Context) -> Vec<Action> {
        let Some(offer) = &self.files.recovery_offer else {
            return Vec::new();
        };
        let path = offer.path.display().to_string();
        let mut accept = false;
        let mut discard = false;
        egui::Window::new("Recover unsaved edits?")
            .collapsible(false)
            .show(ctx, |ui| {
                ui.label(format!(
                    "{path} holds edits of this graph that were never saved: Atelier stopped before they were (a crash, or the process was killed)."
                ));
                ui.horizontal(|ui| {
                    accept = ui.button("Recover").clicked();
                    discard = ui.button("Discard").clicked();
                });
            });
        if accept {
            vec![Action::AcceptRecovery]
        } else if discard {
            vec![Action::DiscardRecovery]
        } else {
            Vec::new()
        }
    }
}
