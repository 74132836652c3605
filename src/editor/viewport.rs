//! The viewport panel: which target it shows and how, the timeline, the picture with its 2D
//! zoom and pan (nearest-neighbour texels, a pixel grid when close) and A/B wipe, and what the
//! pointer does on it with each art tool (view, probe, paint strokes, proxy moves, object
//! picks, orbit). Like the other panels it returns [`Action`]s. The viewer can also pop out
//! into a window of its own.

use super::art::Tool;
use super::commands::Action;
use super::state::EditorApp;
use super::viewer::{Channel, ViewMode};

/// The most the picture is magnified (times its fitted size).
pub const MAX_ZOOM: f32 = 64.0;

/// From this many screen points per texel on, the viewer draws the texel grid.
pub const GRID_FROM: f32 = 8.0;

/// The picture's 2D view: magnification over the fitted picture and the picture point (0..1
/// across each side) at the middle of the viewer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PictureView {
    pub zoom: f32,
    pub center: egui::Vec2,
}

impl Default for PictureView {
    fn default() -> Self {
        PictureView {
            zoom: 1.0,
            center: egui::vec2(0.5, 0.5),
        }
    }
}

impl PictureView {
    /// The part of the picture in view (texture coordinates), kept inside the picture.
    pub fn uv_rect(&self) -> egui::Rect {
        let zoom = if self.zoom.is_finite() {
            self.zoom.clamp(1.0, MAX_ZOOM)
        } else {
            1.0
        };
        let half = 0.5 / zoom;
        let c = egui::vec2(
            self.center.x.clamp(half, 1.0 - half),
            self.center.y.clamp(half, 1.0 - half),
        );
        egui::Rect::from_center_size(c.to_pos2(), egui::vec2(2.0 * half, 2.0 * half))
    }

    /// Zooms by `factor` keeping the picture point under `at` (0..1 across the viewer) still.
    pub fn zoom_at(&mut self, factor: f32, at: egui::Vec2) {
        let uv = self.uv_rect();
        let fixed = uv.min.to_vec2() + at * uv.width();
        self.zoom = (self.zoom * factor).clamp(1.0, MAX_ZOOM);
        let span = 1.0 / self.zoom;
        self.center = fixed - at * span + egui::vec2(0.5 * span, 0.5 * span);
        self.center = self.uv_rect().center().to_vec2();
    }

    /// Moves the view by a drag of `delta` on a viewer `size` (points) large.
    pub fn pan(&mut self, delta: egui::Vec2, size: egui::Vec2) {
        let span = self.uv_rect().width();
        self.center -= egui::vec2(delta.x / size.x, delta.y / size.y) * span;
        self.center = self.uv_rect().center().to_vec2();
    }
}

/// What the viewer's controls and picture ask for.
#[derive(Debug, Clone)]
pub(super) enum ViewerAction {
    /// The 2D zoom and pan.
    PictureView(PictureView),
    /// Pins the viewer's picture as B of an A/B wipe.
    PinSnapshot,
    /// Compares the viewed target with this one (rendered live).
    CompareWith(crate::graph::SocketRef),
    EndCompare,
    /// Moves the A/B wipe line (0..1 across the picture).
    Split(f32),
    /// Shows the viewer in a window of its own (true) or back in the panel.
    PopViewer(bool),
}

/// What the pointer did on the viewport picture this frame.
struct Pointer<'a> {
    response: &'a egui::Response,
    /// Screen points per picture pixel.
    scale: f32,
    /// The picture's size on screen (points).
    size: egui::Vec2,
    /// The first picture pixel in view (the 2D pan).
    origin: egui::Vec2,
}

impl Pointer<'_> {
    /// A screen position in picture pixels.
    fn local(&self, pos: egui::Pos2) -> egui::Pos2 {
        ((pos - self.response.rect.min) / self.scale + self.origin).to_pos2()
    }
}

impl EditorApp {
    pub(super) fn viewer_action(&mut self, action: ViewerAction) {
        match action {
            ViewerAction::PictureView(v) => {
                self.preview.picture = v;
                self.preview.picture.center = v.uv_rect().center().to_vec2();
            }
            ViewerAction::PinSnapshot => self.pin_snapshot(),
            ViewerAction::CompareWith(t) => self.compare_with(t),
            ViewerAction::EndCompare => self.set_compare(None),
            ViewerAction::Split(x) => self.set_split(x),
            ViewerAction::PopViewer(on) => self.panels.viewer_popped = on,
        }
    }

    /// The right panel: the viewport (unless it is popped out), art direction, breakdown.
    pub(super) fn viewer_panel(&mut self, ui: &mut egui::Ui) -> Vec<Action> {
        let mut actions = Vec::new();
        if !self.panels.viewer_popped {
            actions.extend(self.viewport_ui(ui));
            ui.separator();
        }
        // Art direction and the breakdown scroll below the picture, which stays in view.
        egui::ScrollArea::vertical()
            .id_salt("atelier.viewer_panel")
            .auto_shrink([false, false])
            .show(ui, |ui| {
                actions.extend(self.art_ui(ui));
                ui.separator();
                actions.extend(self.breakdown_ui(ui));
            });
        actions
    }

    /// The viewer in a window of its own (a native window where the platform has them, an
    /// egui window otherwise); closing it docks the viewer back in the panel.
    pub(super) fn viewer_window(&mut self, ctx: &egui::Context) -> Vec<Action> {
        let mut actions = Vec::new();
        let mut closed = false;
        ctx.show_viewport_immediate(
            egui::ViewportId::from_hash_of("atelier.viewer"),
            egui::ViewportBuilder::default()
                .with_title("Atelier — viewer")
                .with_inner_size([760.0, 560.0]),
            |ui, _class| {
                egui::CentralPanel::default().show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| {
                        actions.extend(self.viewport_ui(ui));
                    });
                });
                if ui.ctx().input(|i| i.viewport().close_requested()) {
                    closed = true;
                }
            },
        );
        if closed {
            actions.push(Action::Viewer(ViewerAction::PopViewer(false)));
        }
        actions
    }

    pub(super) fn viewport_ui(&mut self, ui: &mut egui::Ui) -> Vec<Action> {
        let mut actions = self.view_controls(ui);
        actions.extend(self.clip_menu(ui));
        let duration = self.scene_duration();
        if duration > 0.0 && self.panels.timeline.ui(ui, duration) {
            actions.push(Action::Rerender);
        }
        let Some(display) = &self.preview.main_display else {
            ui.label("no picture yet");
            return actions;
        };
        let (w, h) = display.size;
        let id = display.id;
        // A little under the panel's width: a picture exactly as wide would let the panel
        // grow by its rounding every frame.
        let avail = (ui.available_width() - 4.0).floor().max(64.0);
        let fitted = (avail / w as f32).min(1.5);
        let size = egui::vec2(w as f32 * fitted, h as f32 * fitted);
        let picture = self.preview.picture;
        let uv = picture.uv_rect();
        let scale = fitted / uv.width();
        // Zoomed in, the viewer pass draws the part in view at screen resolution, so texels
        // stay sharp squares; at fit egui shows the picture itself.
        let (shown, shown_uv, b) = if picture.zoom > 1.0 {
            let ppp = ui.ctx().pixels_per_point();
            let pixels = ((size.x * ppp).round() as u32, (size.y * ppp).round() as u32);
            let (a, b) = self.zoomed_pictures(pixels, uv);
            let whole = egui::Rect::from_min_max(egui::Pos2::ZERO, egui::pos2(1.0, 1.0));
            (a.unwrap_or(id), if a.is_some() { whole } else { uv }, b)
        } else {
            let b = self
                .preview
                .compare
                .as_ref()
                .and_then(|c| c.display.as_ref())
                .map(|d| d.id);
            (id, uv, b)
        };
        let response = ui.add(
            egui::Image::new((shown, size))
                .uv(shown_uv)
                .sense(egui::Sense::click_and_drag()),
        );
        response.widget_info(|| {
            egui::WidgetInfo::labeled(egui::WidgetType::Other, true, "viewport picture")
        });
        self.panels.viewport_rect = Some(response.rect);
        let pointer = Pointer {
            response: &response,
            scale,
            size,
            origin: egui::vec2(uv.min.x * w as f32, uv.min.y * h as f32),
        };
        if scale >= GRID_FROM {
            texel_grid(ui, &pointer, (w, h));
        }
        if let (Some(compare), Some(b)) = (&self.preview.compare, b) {
            actions.extend(wipe(
                ui,
                &response,
                b,
                shown_uv,
                compare.split,
                &compare.label(),
            ));
        }
        if let Some(pos) = response.hover_pos() {
            let local = pointer.local(pos);
            if local.x >= 0.0 && local.y >= 0.0 {
                actions.push(Action::Probe(local.x as u32, local.y as u32));
            }
        }
        match self.panels.art.tool {
            Tool::Paint => actions.extend(self.paint_stroke(ui, &pointer)),
            Tool::MoveProxy => actions.extend(proxy_move(ui, &pointer)),
            Tool::View => actions.extend(self.view_2d(ui, &pointer)),
            Tool::Camera => actions.extend(self.pick_or_orbit(ui, &pointer)),
        }
        actions
    }

    /// The view tool: the wheel zooms the picture at the cursor, a drag pans it, a double
    /// click fits it again; with Alt the camera orbits (drag) and dollies (wheel) instead,
    /// and a click selects an object.
    fn view_2d(&mut self, ui: &egui::Ui, pointer: &Pointer) -> Vec<Action> {
        let response = pointer.response;
        if ui.input(|i| i.modifiers.alt) {
            return self.pick_or_orbit(ui, pointer);
        }
        let mut actions = Vec::new();
        actions.extend(pick(pointer));
        if response.double_clicked() {
            actions.push(Action::Viewer(ViewerAction::PictureView(
                PictureView::default(),
            )));
            return actions;
        }
        let mut view = self.preview.picture;
        let scroll = wheel(ui, response);
        if scroll != 0.0
            && let Some(pos) = response.hover_pos()
        {
            let at = (pos - response.rect.min) / response.rect.size();
            view.zoom_at((scroll * 0.004).exp(), at);
        }
        if response.dragged() {
            view.pan(response.drag_delta(), pointer.size);
        }
        if view != self.preview.picture {
            actions.push(Action::Viewer(ViewerAction::PictureView(view)));
        }
        actions
    }

    /// What the viewport shows (the viewed socket, back to the output) and how (channel,
    /// transfer, invert, exposure).
    fn view_controls(&mut self, ui: &mut egui::Ui) -> Vec<Action> {
        let mut actions = Vec::new();
        let before = self.preview.view;
        ui.horizontal_wrapped(|ui| {
            let target = self
                .shown()
                .map(|r| r.to_string())
                .unwrap_or_else(|| "nothing".to_string());
            ui.strong(format!("Viewer: {target}"));
            if self.preview.viewed.is_some() && ui.small_button("show output").clicked() {
                actions.push(Action::ShowOutput);
            }
            let popped = self.panels.viewer_popped;
            let (text, hint) = if popped {
                ("dock", "put the viewer back in the side panel")
            } else {
                ("pop out", "show the viewer in a window of its own")
            };
            if ui.small_button(text).on_hover_text(hint).clicked() {
                actions.push(Action::Viewer(ViewerAction::PopViewer(!popped)));
            }
        });
        self.zoom_and_compare_controls(ui, &mut actions);
        if let Some(why) = &self.preview.stale {
            ui.colored_label(
                egui::Color32::from_rgb(240, 90, 70),
                "⚠ the last render failed: this is the last good picture",
            )
            .on_hover_text(why.clone());
        }
        let view = &mut self.preview.view;
        ui.horizontal_wrapped(|ui| {
            for c in Channel::ALL {
                ui.selectable_value(&mut view.channel, c, c.label());
            }
            ui.separator();
            ui.selectable_value(&mut view.srgb, true, "sRGB");
            ui.selectable_value(&mut view.srgb, false, "linear");
            ui.checkbox(&mut view.invert, "invert")
                .on_hover_text("show negative values (signed control maps)");
        });
        ui.horizontal_wrapped(|ui| {
            ui.add(egui::Slider::new(&mut view.exposure, -10.0..=10.0).text("exposure"));
            egui::ComboBox::from_id_salt("atelier.view_mode")
                .selected_text(view.mode.label())
                .show_ui(ui, |ui| {
                    for m in ViewMode::ALL {
                        ui.selectable_value(&mut view.mode, m, m.label());
                    }
                })
                .response
                .on_hover_text("values, or tensors and flow fields as orientation colour wheels");
            if ui
                .small_button("auto")
                .on_hover_text("range the target's values into the picture (exposure, raw values)")
                .clicked()
            {
                actions.push(Action::AutoRange);
            }
        });
        if before != self.preview.view {
            actions.push(Action::Rerender);
        }
        actions
    }

    /// Which of the scene's animations plays, when it has more than one.
    fn clip_menu(&mut self, ui: &mut egui::Ui) -> Option<Action> {
        let (clips, playing) = self
            .scene_path()
            .and_then(|p| self.renderer.scene_clips(&p))?;
        if clips.len() < 2 {
            return None;
        }
        let name = |i: usize| match clips.get(i).map(String::as_str) {
            Some("") | None => format!("animation {i}"),
            Some(n) => n.to_string(),
        };
        let mut chosen = playing;
        egui::ComboBox::from_label("clip")
            .selected_text(name(playing))
            .show_ui(ui, |ui| {
                for i in 0..clips.len() {
                    ui.selectable_value(&mut chosen, i, name(i));
                }
            });
        (chosen != playing).then(|| {
            self.renderer.set_animation(Some(chosen.to_string()));
            Action::Rerender
        })
    }

    /// The zoom (fit, 1:1, the factor), pin a snapshot, compare with a target, end compare.
    fn zoom_and_compare_controls(&self, ui: &mut egui::Ui, actions: &mut Vec<Action>) {
        ui.horizontal_wrapped(|ui| {
            let view = self.preview.picture;
            ui.label(format!("zoom {:.0} %", view.zoom * 100.0))
                .on_hover_text("wheel over the picture: zoom at the cursor; drag: pan; double-click: fit; Alt+drag: orbit the camera");
            if ui.small_button("fit").clicked() {
                actions.push(Action::Viewer(ViewerAction::PictureView(PictureView::default())));
            }
            ui.separator();
            if ui
                .small_button("📌 pin")
                .on_hover_text("keep a snapshot of this picture as B of an A/B wipe")
                .clicked()
            {
                actions.push(Action::Viewer(ViewerAction::PinSnapshot));
            }
            let targets = self.compare_candidates();
            egui::ComboBox::from_id_salt("atelier.compare")
                .selected_text(match &self.preview.compare {
                    Some(c) => format!("B: {}", c.label()),
                    None => "compare with…".to_string(),
                })
                .show_ui(ui, |ui| {
                    for t in targets {
                        if ui.selectable_label(false, t.to_string()).clicked() {
                            actions.push(Action::Viewer(ViewerAction::CompareWith(t)));
                        }
                    }
                });
            if self.preview.compare.is_some() && ui.small_button("end A/B").clicked() {
                actions.push(Action::Viewer(ViewerAction::EndCompare));
            }
        });
    }

    /// The outputs of the graph's nodes, for B of an A/B wipe.
    fn compare_candidates(&self) -> Vec<crate::graph::SocketRef> {
        let registry = self.kinds();
        let shown = self.shown();
        self.doc
            .graph()
            .nodes
            .iter()
            .filter_map(|(id, n)| registry.get(&n.kind).map(|k| (id, k)))
            .flat_map(|(id, k)| {
                k.desc
                    .outputs
                    .iter()
                    .map(|o| crate::graph::SocketRef::new(id.clone(), o.name.clone()))
                    .collect::<Vec<_>>()
            })
            .filter(|r| Some(r) != shown.as_ref())
            .collect()
    }

    /// The brush outline under the cursor, and the dabs of a stroke: every half radius along
    /// the pointer's path, however few frames the renderer manages while the brush moves.
    fn paint_stroke(&mut self, ui: &egui::Ui, pointer: &Pointer) -> Vec<Action> {
        let response = pointer.response;
        let brush = self.panels.art.brush;
        if let Some(pos) = response.hover_pos() {
            let color = if brush.negative {
                egui::Color32::from_rgb(90, 160, 255)
            } else {
                egui::Color32::from_rgb(255, 170, 60)
            };
            ui.painter_at(response.rect).circle_stroke(
                pos,
                brush.radius * pointer.scale,
                egui::Stroke::new(1.5, color),
            );
        }
        let mut dabs = Vec::new();
        let dab = |p: egui::Pos2, first: bool| Action::Paint {
            x: p.x,
            y: p.y,
            first,
        };
        if let Some(pos) = response.interact_pointer_pos()
            && (response.dragged_by(egui::PointerButton::Primary)
                || response.clicked()
                || response.drag_started())
        {
            let local = pointer.local(pos);
            let first = response.drag_started() || response.clicked();
            let from = if first { None } else { self.panels.last_dab };
            // A drag is recognised only once the pointer has moved: the stroke starts where
            // the button went down.
            let from = match (from, response.drag_started()) {
                (None, true) => ui
                    .input(|i| i.pointer.press_origin())
                    .map(|o| pointer.local(o))
                    .inspect(|o| dabs.push(dab(*o, true))),
                (f, _) => f,
            };
            let spacing = (brush.radius * 0.5).max(1.0);
            match from {
                Some(start) => {
                    let steps = ((local - start).length() / spacing).floor() as u32;
                    for k in 1..=steps.min(256) {
                        let p = start
                            + (local - start) * (k as f32 * spacing / (local - start).length());
                        dabs.push(dab(p, false));
                        self.panels.last_dab = Some(p);
                    }
                }
                None => {
                    dabs.push(dab(local, first));
                    self.panels.last_dab = Some(local);
                }
            }
        }
        if !response.dragged() {
            self.panels.last_dab = None;
        }
        dabs
    }

    /// A click (no drag) selects the object under the cursor for the art panel; drags orbit
    /// (primary), pan (right or middle, or Shift+primary) and the wheel zooms.
    fn pick_or_orbit(&self, ui: &egui::Ui, pointer: &Pointer) -> Vec<Action> {
        let response = pointer.response;
        let mut actions = Vec::new();
        actions.extend(pick(pointer));
        let shift = ui.input(|i| i.modifiers.shift);
        let rotating = response.dragged_by(egui::PointerButton::Primary) && !shift;
        let panning = !rotating
            && (response.dragged_by(egui::PointerButton::Secondary)
                || response.dragged_by(egui::PointerButton::Middle)
                || (shift && response.dragged_by(egui::PointerButton::Primary)));
        let zoom = wheel(ui, response);
        if rotating || panning || zoom != 0.0 {
            actions.push(Action::Orbit {
                rotate: rotating.then(|| response.drag_delta()),
                pan: panning.then(|| response.drag_delta()),
                zoom,
                view_height: pointer.size.y,
            });
        }
        actions
    }
}

/// A click (no drag) on the picture selects the object under it.
fn pick(pointer: &Pointer) -> Option<Action> {
    let response = pointer.response;
    let pos = response
        .interact_pointer_pos()
        .filter(|_| response.clicked())?;
    let local = pointer.local(pos);
    Some(Action::Pick {
        x: local.x,
        y: local.y,
    })
}

/// The wheel over the picture (0 when the pointer is elsewhere).
fn wheel(ui: &egui::Ui, response: &egui::Response) -> f32 {
    if response.hovered() {
        ui.input(|i| i.smooth_scroll_delta.y)
    } else {
        0.0
    }
}

/// A primary drag of the selected proxy and the wheel over it, when there is either.
fn proxy_move(ui: &egui::Ui, pointer: &Pointer) -> Option<Action> {
    let response = pointer.response;
    let drag = response
        .dragged_by(egui::PointerButton::Primary)
        .then(|| response.drag_delta());
    let scroll = wheel(ui, response);
    (drag.is_some() || scroll != 0.0).then_some(Action::MoveProxy {
        drag,
        scroll,
        view_height: pointer.size.y,
    })
}

/// Lines between texels, when they are large enough to see one by one.
fn texel_grid(ui: &egui::Ui, pointer: &Pointer, (w, h): (u32, u32)) {
    let rect = pointer.response.rect;
    let painter = ui.painter_at(rect);
    let stroke = egui::Stroke::new(1.0, egui::Color32::from_black_alpha(110));
    let first = pointer.origin;
    let (x0, y0) = (first.x.floor(), first.y.floor());
    let columns = (rect.width() / pointer.scale).ceil() as u32 + 1;
    let rows = (rect.height() / pointer.scale).ceil() as u32 + 1;
    for i in 0..=columns {
        let x = x0 + i as f32;
        if x > w as f32 {
            break;
        }
        let sx = rect.min.x + (x - first.x) * pointer.scale;
        painter.vline(sx, rect.y_range(), stroke);
    }
    for j in 0..=rows {
        let y = y0 + j as f32;
        if y > h as f32 {
            break;
        }
        let sy = rect.min.y + (y - first.y) * pointer.scale;
        painter.hline(rect.x_range(), sy, stroke);
    }
}

/// B over the right part of the picture, the wipe line, and its drag.
fn wipe(
    ui: &egui::Ui,
    picture: &egui::Response,
    b: egui::TextureId,
    uv: egui::Rect,
    split: f32,
    label: &str,
) -> Option<Action> {
    let rect = picture.rect;
    let x = rect.min.x + rect.width() * split;
    let right = egui::Rect::from_min_max(egui::pos2(x, rect.min.y), rect.max);
    ui.painter_at(right)
        .image(b, rect, uv, egui::Color32::WHITE);
    let handle = egui::Rect::from_center_size(
        egui::pos2(x, rect.center().y),
        egui::vec2(12.0, rect.height()),
    );
    let line = ui.interact(handle, egui::Id::new("atelier.wipe"), egui::Sense::drag());
    line.widget_info(|| egui::WidgetInfo::labeled(egui::WidgetType::Other, true, "wipe line"));
    let painter = ui.painter_at(rect);
    let color = if line.hovered() || line.dragged() {
        egui::Color32::WHITE
    } else {
        egui::Color32::from_white_alpha(180)
    };
    painter.vline(x, rect.y_range(), egui::Stroke::new(2.0, color));
    let font = egui::FontId::proportional(12.0);
    let shadow = egui::Color32::from_black_alpha(200);
    for (text, at, align) in [
        (
            "A",
            rect.left_top() + egui::vec2(4.0, 4.0),
            egui::Align2::LEFT_TOP,
        ),
        (
            label,
            rect.right_top() + egui::vec2(-4.0, 4.0),
            egui::Align2::RIGHT_TOP,
        ),
    ] {
        let galley = painter.layout_no_wrap(
            if text == "A" {
                "A".to_string()
            } else {
                format!("B: {text}")
            },
            font.clone(),
            egui::Color32::WHITE,
        );
        let r = align.anchor_size(at, galley.size());
        painter.rect_filled(r.expand(2.0), 2.0, shadow);
        painter.galley(r.min, galley, egui::Color32::WHITE);
    }
    if line.hovered() || line.dragged() {
        ui.ctx().set_cursor_icon(egui::CursorIcon::ResizeHorizontal);
    }
    let pos = line.interact_pointer_pos().filter(|_| line.dragged())?;
    Some(Action::Viewer(ViewerAction::Split(
        (pos.x - rect.min.x) / rect.width().max(1.0),
    )))
}
