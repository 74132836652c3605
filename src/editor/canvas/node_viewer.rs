//! The egui-snarl viewer of the canvas: how each node, pin, menu and frame is drawn, and what
//! the user does in the widget, collected as [`CanvasAction`]s.

use super::{
    CanvasAction, DroppedWire, FAR_ZOOM, NodeDecor, OUTPUT_PIN_ROOM, PinRects, socket_color,
};
use crate::editor::palette;
use crate::graph::group::Kinds;
use crate::graph::{Frame, Graph, SocketRef};
use crate::registry::SocketType;
use egui::{Color32, Pos2, Rect, Stroke, Ui, emath::TSTransform};
use egui_snarl::ui::{AnyPins, PinInfo, SnarlPin, SnarlStyle, SnarlViewer};
use egui_snarl::{InPin, InPinId, NodeId, OutPin, OutPinId, Snarl};

/// A pin that remembers where it was drawn, so tests (and tooltips) can find a socket on
/// screen.
struct SocketPin {
    info: PinInfo,
    key: Option<(SocketRef, bool)>,
    sink: PinRects,
}

impl SnarlPin for SocketPin {
    fn draw(
        self,
        snarl_style: &SnarlStyle,
        style: &egui::Style,
        rect: Rect,
        painter: &egui::Painter,
    ) -> egui_snarl::ui::PinWireInfo {
        if let (Some(key), Ok(mut rects)) = (self.key, self.sink.lock()) {
            rects.insert(key, rect);
        }
        SnarlPin::draw(self.info, snarl_style, style, rect, painter)
    }
}

pub(super) struct Viewer<'a> {
    pub(super) requested_view: Option<TSTransform>,
    pub(super) pins: PinRects,
    pub(super) graph: &'a Graph,
    pub(super) registry: Kinds<'a>,
    pub(super) decor: &'a NodeDecor,
    pub(super) search: &'a mut String,
    pub(super) actions: Vec<CanvasAction>,
    pub(super) to_global: TSTransform,
    pub(super) frames: &'a [Frame],
    /// The right edge of the node's first output row (see `show_output`).
    pub(super) first_output_right: f32,
}

impl Viewer<'_> {
    /// The graph's id of a canvas node, and whether the node is muted.
    fn node_and_mute(&self, snarl: &Snarl<String>, node: NodeId) -> Option<(String, bool)> {
        let id = snarl.get_node(node)?.clone();
        let muted = self.graph.nodes.get(&id).is_some_and(|n| n.muted);
        Some((id, muted))
    }

    fn far(&self) -> bool {
        self.to_global.scaling < FAR_ZOOM
    }

    /// Keeps text at least [`MIN_TEXT_PX`] high on screen: below 1:1 the node's text grows
    /// in graph units as the zoom shrinks (at most by `MIN_TEXT_PX / (FAR_ZOOM · 14)`, where
    /// the canvas switches to titles only).
    fn readable(&self, ui: &mut Ui) {
        let zoom = self.to_global.scaling.max(1e-3);
        for (style, font) in ui.style_mut().text_styles.iter_mut() {
            let least = match style {
                egui::TextStyle::Heading => MIN_TEXT_PX * 1.3,
                _ => MIN_TEXT_PX,
            } / zoom;
            font.size = font.size.max(least);
        }
    }

    fn pin(&self, info: PinInfo, socket: Option<SocketRef>, output: bool) -> SocketPin {
        SocketPin {
            info,
            key: socket.map(|s| (s, output)),
            sink: self.pins.clone(),
        }
    }

    fn sockets(&self, id: &str, output: bool) -> Vec<(String, SocketType, bool)> {
        self.graph
            .nodes
            .get(id)
            .and_then(|n| self.registry.get(&n.kind))
            .map(|k| {
                let list = if output {
                    &k.desc.outputs
                } else {
                    &k.desc.inputs
                };
                list.iter()
                    .map(|s| (s.name.clone(), s.ty, s.optional))
                    .collect()
            })
            .unwrap_or_default()
    }

    fn out_ref(&self, snarl: &Snarl<String>, pin: OutPinId) -> Option<(SocketRef, SocketType)> {
        let id = snarl.get_node(pin.node)?;
        let (name, ty, _) = self.sockets(id, true).into_iter().nth(pin.output)?;
        Some((SocketRef::new(id.clone(), name), ty))
    }

    fn in_ref(&self, snarl: &Snarl<String>, pin: InPinId) -> Option<(SocketRef, SocketType)> {
        let id = snarl.get_node(pin.node)?;
        let (name, ty, _) = self.sockets(id, false).into_iter().nth(pin.input)?;
        Some((SocketRef::new(id.clone(), name), ty))
    }
}

/// The least height of canvas text on screen (points) while details show.
pub(super) const MIN_TEXT_PX: f32 = 10.0;

/// The height of node titles on screen when zoomed far out.
const FAR_TITLE_PX: f32 = 13.0;

/// The widest a far title gets (graph points): under the layout's column spacing.
const FAR_TITLE_WIDTH: f32 = 330.0;

impl SnarlViewer<String> for Viewer<'_> {
    fn title(&mut self, node: &String) -> String {
        match self.graph.nodes.get(node) {
            Some(n) => match crate::graph::group::group_name(&n.kind) {
                Some(group) if group == node => format!("{node} (group)"),
                Some(group) => format!("{node} (group {group})"),
                None if &n.kind != node => format!("{node} ({})", n.kind),
                None => node.clone(),
            },
            None => node.clone(),
        }
    }

    fn show_header(
        &mut self,
        node: NodeId,
        _inputs: &[InPin],
        _outputs: &[OutPin],
        ui: &mut Ui,
        snarl: &mut Snarl<String>,
    ) {
        let Some((id, muted)) = self.node_and_mute(snarl, node) else {
            return;
        };
        if self.far() {
            // Zoomed far out only the title shows, large enough to read on screen and cut
            // to the node's column so neighbours do not overlap.
            let size = FAR_TITLE_PX / self.to_global.scaling.max(1e-3);
            ui.set_max_width(FAR_TITLE_WIDTH);
            let text = egui::RichText::new(&id).size(size).strong();
            let text = if muted {
                text.strikethrough().weak()
            } else {
                text
            };
            ui.add(egui::Label::new(text).truncate().selectable(false));
            return;
        }
        self.readable(ui);
        ui.horizontal(|ui| {
            let title = self.title(&id);
            let text = if muted {
                egui::RichText::new(title).strikethrough().weak()
            } else {
                egui::RichText::new(title).strong()
            };
            // Clicking the title puts the node in the inspector (egui-snarl selects with
            // Shift+click); the title senses clicks only, so dragging it still moves the node.
            if ui
                .add(
                    egui::Label::new(text)
                        .selectable(false)
                        .sense(egui::Sense::click()),
                )
                .clicked()
            {
                self.actions.push(CanvasAction::Focus(id.clone()));
            }
            let outputs = self.sockets(&id, true);
            if let Some((first, _, _)) = outputs.first() {
                let viewed = self.decor.viewed.as_ref().is_some_and(|v| v.node == id);
                if ui
                    .selectable_label(viewed, "👁")
                    .on_hover_text(format!("view `{id}.{first}` in the viewport"))
                    .clicked()
                {
                    self.actions.push(CanvasAction::View(SocketRef::new(
                        id.clone(),
                        first.clone(),
                    )));
                }
            }
            if ui
                .selectable_label(muted, "M")
                .on_hover_text("mute: pass the inputs through and run no pass")
                .clicked()
            {
                self.actions.push(CanvasAction::Mute(id.clone(), !muted));
            }
            let shown = !self.decor.hidden_thumbnails.contains(&id);
            if ui
                .selectable_label(shown, "▣")
                .on_hover_text("this node's thumbnail (off: not rendered)")
                .clicked()
            {
                self.actions
                    .push(CanvasAction::Thumbnail(id.clone(), !shown));
            }
        });
    }

    fn inputs(&mut self, node: &String) -> usize {
        self.sockets(node, false).len()
    }

    fn outputs(&mut self, node: &String) -> usize {
        self.sockets(node, true).len()
    }

    fn show_input(
        &mut self,
        pin: &InPin,
        ui: &mut Ui,
        snarl: &mut Snarl<String>,
    ) -> impl SnarlPin + 'static {
        self.readable(ui);
        let id = snarl.get_node(pin.id.node).cloned().unwrap_or_default();
        let socket = self.sockets(&id, false).into_iter().nth(pin.id.input);
        match socket {
            Some((name, ty, optional)) => {
                if self.far() {
                    ui.add_space(8.0);
                } else {
                    let label = if optional {
                        format!("{name}?")
                    } else {
                        name.clone()
                    };
                    ui.label(label).on_hover_text(format!("{ty:?} input"));
                }
                let r = SocketRef::new(id.clone(), name);
                self.pin(
                    PinInfo::circle().with_fill(socket_color(ty)),
                    Some(r),
                    false,
                )
            }
            None => self.pin(PinInfo::circle(), None, false),
        }
    }

    fn show_output(
        &mut self,
        pin: &OutPin,
        ui: &mut Ui,
        snarl: &mut Snarl<String>,
    ) -> impl SnarlPin + 'static {
        self.readable(ui);
        let id = snarl.get_node(pin.id.node).cloned().unwrap_or_default();
        let socket = self.sockets(&id, true).into_iter().nth(pin.id.output);
        match socket {
            Some((name, ty, _)) => {
                let r = SocketRef::new(id.clone(), name.clone());
                if self.far() {
                    ui.add_space(8.0);
                } else {
                    let viewed = self.decor.viewed.as_ref() == Some(&r);
                    let text = if viewed {
                        egui::RichText::new(name.as_str()).strong().underline()
                    } else {
                        egui::RichText::new(name.as_str())
                    };
                    // The name is laid out at its full width, with room for the pin on its
                    // right, and placed by hand.
                    let galley = egui::WidgetText::from(text).into_galley(
                        ui,
                        Some(egui::TextWrapMode::Extend),
                        f32::INFINITY,
                        egui::TextStyle::Body,
                    );
                    let size = egui::vec2(galley.size().x + OUTPUT_PIN_ROOM, galley.size().y);
                    // egui-snarl reserves the pin's room right of each output row, which widens
                    // the column by that room per row; every row below the first is moved back
                    // to the first one's right edge.
                    let right = ui.max_rect().right();
                    if pin.id.output == 0 {
                        self.first_output_right = right;
                    } else if right > self.first_output_right {
                        ui.add_space(right - self.first_output_right);
                    }
                    let (rect, response) = ui.allocate_exact_size(size, egui::Sense::click());
                    response.widget_info(|| {
                        egui::WidgetInfo::labeled(egui::WidgetType::Button, true, name.as_str())
                    });
                    // egui-snarl lays a click-sensing response over the whole canvas while the
                    // pointer is near a wire, on top of the nodes: a wire that leaves an output
                    // and curves back over its node (the second output of `edges`, of the
                    // watercolor filters) took the hover and the click of the name under it.
                    // The name's own rectangle decides.
                    let over = response.contains_pointer();
                    let color = if over {
                        ui.visuals().strong_text_color()
                    } else {
                        ui.visuals().text_color()
                    };
                    ui.painter().galley(rect.left_top(), galley, color);
                    let clicked =
                        response.clicked() || (over && ui.input(|i| i.pointer.primary_clicked()));
                    if over {
                        response.show_tooltip_text(format!("{ty:?} output; click to view it"));
                    }
                    if clicked {
                        self.actions.push(CanvasAction::View(r.clone()));
                    }
                }
                self.pin(PinInfo::circle().with_fill(socket_color(ty)), Some(r), true)
            }
            None => self.pin(PinInfo::circle(), None, true),
        }
    }

    // Thumbnail and error under the sockets (the footer), so socket names keep their room.
    fn has_footer(&mut self, node: &String) -> bool {
        // Errors show at any zoom; thumbnails only where they can be seen.
        self.decor.errors.contains_key(node)
            || self.decor.incomplete.contains_key(node)
            || (!self.far() && self.decor.thumbnails.contains_key(node))
    }

    fn show_footer(
        &mut self,
        node: NodeId,
        _inputs: &[InPin],
        _outputs: &[OutPin],
        ui: &mut Ui,
        snarl: &mut Snarl<String>,
    ) {
        self.readable(ui);
        let Some(id) = snarl.get_node(node).cloned() else {
            return;
        };
        ui.vertical(|ui| {
            if let Some(message) = self.decor.errors.get(&id) {
                ui.label(egui::RichText::new("⚠ error").color(Color32::from_rgb(240, 80, 60)))
                    .on_hover_text(message.clone());
                ui.add(
                    egui::Label::new(
                        egui::RichText::new(message)
                            .small()
                            .color(Color32::from_rgb(240, 140, 120)),
                    )
                    .wrap(),
                );
            }
            if let Some(why) = self
                .decor
                .incomplete
                .get(&id)
                .filter(|_| !self.decor.errors.contains_key(&id))
            {
                ui.label(egui::RichText::new("◌ incomplete").color(AMBER))
                    .on_hover_text(why.clone());
            }
            if let Some(&tex) = self.decor.thumbnails.get(&id).filter(|_| !self.far()) {
                ui.image((tex, self.decor.thumbnail_size));
            }
        });
    }

    fn node_frame(
        &mut self,
        default: egui::Frame,
        node: NodeId,
        _inputs: &[InPin],
        _outputs: &[OutPin],
        snarl: &Snarl<String>,
    ) -> egui::Frame {
        match snarl.get_node(node) {
            Some(id) if self.decor.errors.contains_key(id) => {
                default.stroke(Stroke::new(2.0, Color32::from_rgb(220, 60, 40)))
            }
            Some(id) if self.decor.focused.as_ref() == Some(id) => {
                default.stroke(Stroke::new(2.0, Color32::from_rgb(90, 170, 250)))
            }
            Some(id) if self.decor.incomplete.contains_key(id) => {
                default.stroke(Stroke::new(1.0, AMBER))
            }
            _ => default,
        }
    }

    fn connect(&mut self, from: &OutPin, to: &InPin, snarl: &mut Snarl<String>) {
        if let (Some((f, _)), Some((t, _))) =
            (self.out_ref(snarl, from.id), self.in_ref(snarl, to.id))
        {
            self.actions.push(CanvasAction::Connect(f, t));
        }
    }

    fn disconnect(&mut self, from: &OutPin, to: &InPin, snarl: &mut Snarl<String>) {
        if let (Some((f, _)), Some((t, _))) =
            (self.out_ref(snarl, from.id), self.in_ref(snarl, to.id))
        {
            self.actions.push(CanvasAction::Disconnect(f, t));
        }
    }

    fn drop_outputs(&mut self, pin: &OutPin, snarl: &mut Snarl<String>) {
        if let Some((r, _)) = self.out_ref(snarl, pin.id) {
            self.actions.push(CanvasAction::DropOutput(r));
        }
    }

    fn drop_inputs(&mut self, pin: &InPin, snarl: &mut Snarl<String>) {
        if let Some((r, _)) = self.in_ref(snarl, pin.id) {
            self.actions.push(CanvasAction::DropInput(r));
        }
    }

    fn has_graph_menu(&mut self, _pos: Pos2, _snarl: &mut Snarl<String>) -> bool {
        true
    }

    fn show_graph_menu(&mut self, pos: Pos2, ui: &mut Ui, _snarl: &mut Snarl<String>) {
        ui.label("Add node");
        if let Some(kind) = palette::show(ui, self.registry, self.search, None) {
            self.actions.push(CanvasAction::AddNode {
                kind,
                pos: (pos.x, pos.y),
                link: None,
            });
            self.search.clear();
            ui.close();
        }
    }

    fn has_dropped_wire_menu(&mut self, _src: AnyPins, _snarl: &mut Snarl<String>) -> bool {
        true
    }

    fn show_dropped_wire_menu(
        &mut self,
        pos: Pos2,
        ui: &mut Ui,
        src: AnyPins,
        snarl: &mut Snarl<String>,
    ) {
        let wire = match src {
            AnyPins::Out(pins) => pins
                .first()
                .and_then(|p| self.out_ref(snarl, *p))
                .map(|(r, t)| DroppedWire::FromOutput(r, t)),
            AnyPins::In(pins) => pins
                .first()
                .and_then(|p| self.in_ref(snarl, *p))
                .map(|(r, t)| DroppedWire::IntoInput(r, t)),
        };
        let Some(wire) = wire else {
            ui.close();
            return;
        };
        ui.label("Add a node on this wire");
        let filter = match &wire {
            DroppedWire::FromOutput(_, t) => palette::Filter::TakesInput(*t),
            DroppedWire::IntoInput(_, t) => palette::Filter::GivesOutput(*t),
        };
        if let Some(kind) = palette::show(ui, self.registry, self.search, Some(filter)) {
            self.actions.push(CanvasAction::AddNode {
                kind,
                pos: (pos.x, pos.y),
                link: Some(wire),
            });
            self.search.clear();
            ui.close();
        }
    }

    fn has_node_menu(&mut self, _node: &String) -> bool {
        true
    }

    fn show_node_menu(
        &mut self,
        node: NodeId,
        _inputs: &[InPin],
        _outputs: &[OutPin],
        ui: &mut Ui,
        snarl: &mut Snarl<String>,
    ) {
        let Some((id, muted)) = self.node_and_mute(snarl, node) else {
            return;
        };
        if ui.button(if muted { "Unmute" } else { "Mute" }).clicked() {
            self.actions.push(CanvasAction::Mute(id.clone(), !muted));
            ui.close();
        }
        if ui.button("Delete").clicked() {
            self.actions.push(CanvasAction::Remove(vec![id]));
            ui.close();
        }
    }

    fn current_transform(&mut self, to_global: &mut TSTransform, _snarl: &mut Snarl<String>) {
        if let Some(view) = self.requested_view.take() {
            *to_global = view;
        }
        self.to_global = *to_global;
    }

    fn draw_background(
        &mut self,
        background: Option<&egui_snarl::ui::BackgroundPattern>,
        viewport: &Rect,
        snarl_style: &SnarlStyle,
        style: &egui::Style,
        painter: &egui::Painter,
        _snarl: &Snarl<String>,
    ) {
        if let Some(b) = background {
            b.draw(viewport, snarl_style, style, painter);
        }
        // Frames: named coloured backdrops behind their nodes.
        for frame in self.frames {
            let rect = Rect::from_min_size(
                Pos2::new(frame.pos.0, frame.pos.1),
                egui::vec2(frame.size.0, frame.size.1),
            );
            let (r, g, b) = frame.color;
            let screen = self.to_global * rect;
            painter.rect_filled(screen, 6.0, Color32::from_rgba_unmultiplied(r, g, b, 60));
            painter.rect_stroke(
                screen,
                6.0,
                Stroke::new(1.5, Color32::from_rgb(r, g, b)),
                egui::StrokeKind::Inside,
            );
            painter.text(
                screen.min + egui::vec2(8.0, 6.0),
                egui::Align2::LEFT_TOP,
                &frame.name,
                egui::FontId::proportional(14.0 * self.to_global.scaling),
                Color32::from_rgb(r, g, b).gamma_multiply(1.6),
            );
        }
    }
}

/// The quiet colour of a node that cannot run yet (not an error).
const AMBER: Color32 = Color32::from_rgb(220, 170, 60);
