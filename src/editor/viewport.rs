//! The viewport panel: which target it shows and how, the timeline, the picture, and what the
//! pointer does on it with each art tool (probe, paint strokes, proxy moves, object picks,
//! orbit). Like the other panels it returns [`Action`]s.

use super::art::Tool;
use super::commands::Action;
use super::state::EditorApp;
use super::viewer::Channel;

/// What the pointer did on the viewport picture this frame.
struct Pointer<'a> {
    response: &'a egui::Response,
    /// Screen points per picture pixel.
    scale: f32,
    /// The picture's size on screen (points).
    size: egui::Vec2,
}

impl Pointer<'_> {
    /// A screen position in picture pixels.
    fn local(&self, pos: egui::Pos2) -> egui::Pos2 {
        ((pos - self.response.rect.min) / self.scale).to_pos2()
    }
}

impl EditorApp {
    pub(super) fn viewport_ui(&mut self, ui: &mut egui::Ui) -> Vec<Action> {
        let mut actions = self.view_controls(ui);
        let duration = self.scene_duration();
        if duration > 0.0 && self.panels.timeline.ui(ui, duration) {
            actions.push(Action::Rerender);
        }
        let Some(display) = &self.preview.main_display else {
            ui.label("no picture yet");
            return actions;
        };
        let (w, h) = display.size;
        let avail = ui.available_width().max(64.0);
        let scale = (avail / w as f32).min(1.5);
        let size = egui::vec2(w as f32 * scale, h as f32 * scale);
        let response =
            ui.add(egui::Image::new((display.id, size)).sense(egui::Sense::click_and_drag()));
        self.panels.viewport_rect = Some(response.rect);
        let pointer = Pointer {
            response: &response,
            scale,
            size,
        };
        if let Some(pos) = response.hover_pos() {
            let local = pointer.local(pos);
            if local.x >= 0.0 && local.y >= 0.0 {
                actions.push(Action::Probe(local.x as u32, local.y as u32));
            }
        }
        match self.panels.art.tool {
            Tool::Paint => actions.extend(self.paint_stroke(ui, &pointer)),
            Tool::MoveProxy => actions.extend(proxy_move(ui, &pointer)),
            _ => actions.extend(self.pick_or_orbit(ui, &pointer)),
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
        });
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
            ui.add(egui::Slider::new(&mut view.exposure, -10.0..=10.0).text("exposure"));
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
        if response.clicked()
            && let Some(pos) = response.interact_pointer_pos()
        {
            let local = pointer.local(pos);
            actions.push(Action::Pick {
                x: local.x,
                y: local.y,
            });
        }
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
