//! The node canvas: the adapter between our [`Graph`] and the egui-snarl widget. The graph owns
//! identity and data; the widget's `Snarl<String>` (a node id per widget node) is derived from
//! it whenever the document changes, and what the user does in the widget comes back as
//! [`CanvasAction`]s that the app applies to the document. Saved files never see the widget,
//! so it can be replaced by touching this module only.

mod node_viewer;

use crate::graph::group::Kinds;
use crate::graph::{Frame, Graph, SocketRef};
use crate::registry::SocketType;
use egui::{Color32, Pos2, Rect, Stroke, Ui, emath::TSTransform};
use egui_snarl::ui::{SnarlStyle, SnarlWidget};
use egui_snarl::{InPinId, NodeId, OutPinId, Snarl};
use node_viewer::Viewer;
use std::collections::{BTreeMap, BTreeSet};
use std::sync::{Arc, Mutex};

/// Where each socket's pin was drawn in the last frame (screen points): `(socket, is_output)`.
pub type PinRects = Arc<Mutex<BTreeMap<(SocketRef, bool), Rect>>>;

/// What the user asked for in the canvas; applied to the document after the frame.
#[derive(Debug, Clone, PartialEq)]
pub enum CanvasAction {
    Connect(SocketRef, SocketRef),
    Disconnect(SocketRef, SocketRef),
    DropInput(SocketRef),
    DropOutput(SocketRef),
    /// A new node of `kind` at `pos`, optionally linked to the wire dropped there.
    AddNode {
        kind: String,
        pos: (f32, f32),
        link: Option<DroppedWire>,
    },
    Move(Vec<(String, (f32, f32))>),
    /// A drag of this one node ended with the pointer here (screen points): dropped on a
    /// wire, it is inserted into it.
    Dropped(String, Pos2),
    /// A frame dragged by its title bar by (dx, dy) graph points; its nodes come along.
    MoveFrame(usize, (f32, f32)),
    View(SocketRef),
    Focus(String),
    Mute(String, bool),
    /// Shows (true) or hides a node's thumbnail (editor state, not saved in the graph).
    Thumbnail(String, bool),
    Remove(Vec<String>),
}

/// The wire a new node attaches to: from an output (the new node's first input of its type)
/// or into an input (the new node's first output of its type).
#[derive(Debug, Clone, PartialEq)]
pub enum DroppedWire {
    FromOutput(SocketRef, SocketType),
    IntoInput(SocketRef, SocketType),
}

/// Colour of a socket type, shared by pins, wires and the inspector.
pub fn socket_color(t: SocketType) -> Color32 {
    match t {
        SocketType::Color => Color32::from_rgb(230, 190, 60),
        SocketType::Depth => Color32::from_rgb(150, 150, 150),
        SocketType::Control => Color32::from_rgb(220, 90, 200),
        SocketType::Mask => Color32::from_rgb(230, 230, 230),
        SocketType::Vector => Color32::from_rgb(100, 120, 240),
        SocketType::Tensor => Color32::from_rgb(60, 200, 200),
        SocketType::Substrate => Color32::from_rgb(170, 120, 70),
        SocketType::Edges => Color32::from_rgb(90, 200, 90),
    }
}

/// What the canvas shows on a node besides its sockets.
#[derive(Default)]
pub struct NodeDecor {
    /// Thumbnails of the node's main output.
    pub thumbnails: BTreeMap<String, egui::TextureId>,
    /// Error badges: node → message.
    pub errors: BTreeMap<String, String>,
    /// Nodes that cannot run yet (a required input unconnected): node → why, drawn quietly.
    pub incomplete: BTreeMap<String, String>,
    /// The node find or the error count jumped to, outlined.
    pub focused: Option<String>,
    /// Nodes whose thumbnail is switched off.
    pub hidden_thumbnails: BTreeSet<String>,
    /// The socket in the viewport.
    pub viewed: Option<SocketRef>,
    pub thumbnail_size: egui::Vec2,
}

pub struct Canvas {
    snarl: Snarl<String>,
    ids: BTreeMap<String, NodeId>,
    synced: Option<u64>,
    /// Search text of the add-node palette in the canvas menus.
    search: String,
    /// Positions the widget had after the last frame, to see drags.
    positions: BTreeMap<String, (f32, f32)>,
    pins: PinRects,
    /// Graph → screen transform of the last frame (pins are drawn in graph space).
    to_global: TSTransform,
    /// Screen rectangle of the canvas in the last frame.
    screen: Option<Rect>,
    /// The nodes the widget holds: those in view and their direct neighbours (view culling).
    present: BTreeSet<String>,
    /// A view the app asked for (fit, or a benchmark's fixed view), applied next frame.
    requested_view: Option<TSTransform>,
    /// The nodes the drag in progress has moved.
    dragging: BTreeSet<String>,
    /// How many times the widget state was rebuilt (diagnostics and benchmarks).
    pub rebuilds: u64,
    /// The graph is fitted into view once the canvas has kept its size for a frame (the
    /// first frames lay the side panels out).
    fit_pending: bool,
}

pub fn widget_id() -> egui::Id {
    egui::Id::new("atelier.canvas")
}

impl Default for Canvas {
    fn default() -> Self {
        Canvas {
            snarl: Snarl::new(),
            ids: BTreeMap::new(),
            synced: None,
            search: String::new(),
            positions: BTreeMap::new(),
            pins: PinRects::default(),
            to_global: TSTransform::IDENTITY,
            screen: None,
            present: BTreeSet::new(),
            requested_view: None,
            dragging: BTreeSet::new(),
            rebuilds: 0,
            fit_pending: true,
        }
    }
}

impl Canvas {
    /// Where a socket's pin was drawn in the last frame (screen points).
    pub fn pin_rect(&self, socket: &SocketRef, output: bool) -> Option<Rect> {
        self.pins
            .lock()
            .ok()?
            .get(&(socket.clone(), output))
            .map(|r| self.to_global * *r)
    }

    /// A graph-space point on screen (as of the last frame).
    pub fn to_screen(&self, p: Pos2) -> Pos2 {
        self.to_global * p
    }

    /// Where the canvas is on screen (as of the last frame).
    pub fn screen_rect(&self) -> Option<Rect> {
        self.screen
    }

    /// The graph point at a screen point (as of the last frame).
    pub fn to_graph(&self, p: Pos2) -> Pos2 {
        self.to_global.inverse() * p
    }

    /// The graph point at the middle of the canvas (as of the last frame): where a node added
    /// from the palette goes, so it lands in view.
    pub fn view_center(&self) -> Pos2 {
        let screen = self
            .screen
            .unwrap_or(Rect::from_min_size(Pos2::ZERO, egui::vec2(800.0, 600.0)));
        self.to_global.inverse() * screen.center()
    }

    /// Width / height of the canvas on screen (as of the last frame).
    pub fn aspect(&self) -> f32 {
        self.screen
            .map_or(4.0 / 3.0, |r| r.width() / r.height().max(1.0))
    }

    /// The current zoom (graph → screen scale).
    pub fn zoom(&self) -> f32 {
        self.to_global.scaling
    }

    /// Brings `node` (at graph position `pos`) to the middle of the canvas, zooming in to a
    /// readable scale when the view is further out (find node, the error count).
    pub fn jump_to(&mut self, pos: (f32, f32)) {
        let center = Pos2::new(pos.0, pos.1) + NODE_EXTENT / 2.0;
        self.look_at(center, self.zoom().max(OPEN_ZOOM));
    }

    /// Forces a rebuild of the widget state on the next frame (kinds reloaded).
    pub fn invalidate(&mut self) {
        self.synced = None;
    }

    /// Sets the view: graph point `center` at the canvas centre, at `scale`.
    pub fn look_at(&mut self, center: Pos2, scale: f32) {
        let screen = self
            .screen
            .unwrap_or(Rect::from_min_size(Pos2::ZERO, egui::vec2(800.0, 600.0)));
        let scale = scale.clamp(0.05, 4.0);
        self.requested_view = Some(TSTransform::new(
            screen.center().to_vec2() - center.to_vec2() * scale,
            scale,
        ));
    }

    /// Fits the whole graph (and its frames) into the canvas.
    /// Fits the graph into view (Fit, Home).
    pub fn fit(&mut self, graph: &Graph) {
        if let Some((center, scale)) = self.fitting(graph) {
            self.look_at(center, scale);
        }
    }

    /// The view a graph opens with: fitted, but never so far out that socket names are
    /// dropped (a long pipeline then opens on its middle; Home shows all of it).
    pub fn fit_readable(&mut self, graph: &Graph) {
        if let Some((center, scale)) = self.fitting(graph) {
            self.look_at(center, scale.max(OPEN_ZOOM));
        }
    }

    /// Frames `nodes` (zoom to selection, F); with none, the whole graph. Never closer than
    /// 1:1.
    pub fn frame_nodes(&mut self, graph: &Graph, nodes: &[String]) {
        if nodes.is_empty() {
            return self.fit(graph);
        }
        let mut bounds = Rect::NOTHING;
        for n in nodes.iter().filter_map(|id| graph.nodes.get(id)) {
            bounds = bounds.union(Rect::from_min_size(
                Pos2::new(n.pos.0, n.pos.1),
                NODE_EXTENT,
            ));
        }
        if let Some((center, scale)) = self.fitting_bounds(bounds) {
            self.look_at(center, scale);
        }
    }

    fn fitting(&self, graph: &Graph) -> Option<(Pos2, f32)> {
        let mut bounds = Rect::NOTHING;
        for n in graph.nodes.values() {
            bounds = bounds.union(Rect::from_min_size(
                Pos2::new(n.pos.0, n.pos.1),
                NODE_EXTENT,
            ));
        }
        for f in &graph.frames {
            bounds = bounds.union(Rect::from_min_size(
                Pos2::new(f.pos.0, f.pos.1),
                egui::vec2(f.size.0, f.size.1),
            ));
        }
        self.fitting_bounds(bounds)
    }

    /// The view that shows `bounds` (graph points) whole, at most at 1:1.
    fn fitting_bounds(&self, bounds: Rect) -> Option<(Pos2, f32)> {
        if !bounds.is_positive() {
            return None;
        }
        let screen = self
            .screen
            .unwrap_or(Rect::from_min_size(Pos2::ZERO, egui::vec2(800.0, 600.0)));
        let scale = (screen.width() / bounds.width())
            .min(screen.height() / bounds.height())
            .min(1.0)
            * 0.95;
        Some((bounds.center(), scale))
    }

    /// How many nodes the widget holds this frame (the rest are culled).
    pub fn present_count(&self) -> usize {
        self.present.len()
    }

    /// The nodes to hand the widget: all of them before the first frame (so the widget's own
    /// initial view fits the graph), afterwards those whose box meets the view (with a margin)
    /// and their direct neighbours, so every wire that enters the view has both ends.
    fn wanted(&self, graph: &Graph) -> BTreeSet<String> {
        let Some(screen) = self.screen.filter(|_| !self.fit_pending) else {
            return graph.nodes.keys().cloned().collect();
        };
        let transform = self.requested_view.unwrap_or(self.to_global);
        let view = (transform.inverse() * screen).expand(CULL_MARGIN);
        let mut wanted: BTreeSet<String> = graph
            .nodes
            .iter()
            .filter(|(_, n)| {
                view.intersects(Rect::from_min_size(
                    Pos2::new(n.pos.0, n.pos.1),
                    NODE_EXTENT,
                ))
            })
            .map(|(id, _)| id.clone())
            .collect();
        let neighbours: Vec<String> = graph
            .links
            .iter()
            .filter_map(|l| {
                let (a, b) = (&l.from().node, &l.to().node);
                match (wanted.contains(a), wanted.contains(b)) {
                    (true, false) => Some(b.clone()),
                    (false, true) => Some(a.clone()),
                    _ => None,
                }
            })
            .collect();
        wanted.extend(neighbours);
        wanted
    }

    /// Derives the widget state from the graph: nodes in and out, positions, wires. Runs when
    /// the document changed or the culled set did.
    fn sync(&mut self, graph: &Graph, registry: Kinds, revision: u64) {
        let wanted = self.wanted(graph);
        if self.synced == Some(revision) && wanted == self.present {
            return;
        }
        self.synced = Some(revision);
        self.present = wanted;
        self.rebuilds += 1;
        let gone: Vec<String> = self
            .ids
            .keys()
            .filter(|id| !self.present.contains(*id))
            .cloned()
            .collect();
        for id in gone {
            if let Some(n) = self.ids.remove(&id) {
                self.snarl.remove_node(n);
            }
        }
        for id in &self.present {
            let Some(node) = graph.nodes.get(id) else {
                continue;
            };
            let pos = Pos2::new(node.pos.0, node.pos.1);
            match self.ids.get(id) {
                Some(&n) => {
                    if let Some(info) = self.snarl.get_node_info_mut(n) {
                        info.pos = pos;
                    }
                }
                None => {
                    let n = self.snarl.insert_node(pos, id.clone());
                    self.ids.insert(id.clone(), n);
                }
            }
        }
        let mut wanted = BTreeSet::new();
        for link in &graph.links {
            if let Some(w) = self.pins(graph, registry, link.from(), link.to()) {
                wanted.insert(w);
            }
        }
        let have: Vec<(OutPinId, InPinId)> = self.snarl.wires().collect();
        for (o, i) in have {
            if !wanted.contains(&(o.node.0, o.output, i.node.0, i.input)) {
                self.snarl.disconnect(o, i);
            }
        }
        for (on, oi, inode, ii) in wanted {
            self.snarl.connect(
                OutPinId {
                    node: NodeId(on),
                    output: oi,
                },
                InPinId {
                    node: NodeId(inode),
                    input: ii,
                },
            );
        }
        self.positions = self
            .ids
            .keys()
            .filter_map(|id| graph.nodes.get(id).map(|n| (id.clone(), n.pos)))
            .collect();
    }

    fn pins(
        &self,
        graph: &Graph,
        registry: Kinds,
        from: &SocketRef,
        to: &SocketRef,
    ) -> Option<(usize, usize, usize, usize)> {
        let index = |r: &SocketRef, output: bool| -> Option<(usize, usize)> {
            let kind = registry.get(&graph.nodes.get(&r.node)?.kind)?;
            let list = if output {
                &kind.desc.outputs
            } else {
                &kind.desc.inputs
            };
            let i = list.iter().position(|s| s.name == r.socket)?;
            Some((self.ids.get(&r.node)?.0, i))
        };
        let (a, b) = index(from, true)?;
        let (c, d) = index(to, false)?;
        Some((a, b, c, d))
    }

    /// The selected node ids (box select, click, shift-click).
    pub fn selected(&self, ctx: &egui::Context) -> Vec<String> {
        egui_snarl::ui::get_selected_nodes(widget_id(), ctx)
            .into_iter()
            .filter_map(|n| self.snarl.get_node(n).cloned())
            .collect()
    }

    /// Shows the canvas and returns what the user did.
    pub fn show(
        &mut self,
        ui: &mut Ui,
        graph: &Graph,
        registry: Kinds,
        revision: u64,
        decor: &NodeDecor,
    ) -> Vec<CanvasAction> {
        let screen = ui.available_rect_before_wrap();
        if self.fit_pending && self.screen == Some(screen) {
            self.fit_readable(graph);
            self.fit_pending = false;
        }
        self.screen = Some(screen);
        self.sync(graph, registry, revision);
        if let Ok(mut p) = self.pins.lock() {
            p.clear();
        }
        let mut viewer = Viewer {
            requested_view: self.requested_view.take(),
            pins: self.pins.clone(),
            graph,
            registry,
            decor,
            search: &mut self.search,
            actions: Vec::new(),
            to_global: TSTransform::IDENTITY,
            frames: &graph.frames,
            first_output_right: 0.0,
        };
        let style = SnarlStyle {
            node_layout: Some(egui_snarl::ui::NodeLayout::coil()),
            collapsible: Some(false),
            bg_pattern: Some(egui_snarl::ui::BackgroundPattern::grid(
                egui::vec2(40.0, 40.0),
                0.0,
            )),
            ..SnarlStyle::new()
        };
        SnarlWidget::new()
            .id(widget_id())
            .style(style)
            .show(&mut self.snarl, &mut viewer, ui);
        self.to_global = viewer.to_global;
        let mut actions = viewer.actions;
        // Frames are painted behind the nodes; their title bars take drags. They are sensed
        // in the widget's own (graph-space) layer, on top of what it drew there.
        let layer = egui::LayerId::new(ui.layer_id().order, widget_id());
        let mut frames_ui = ui.new_child(
            egui::UiBuilder::new()
                .layer_id(layer)
                .max_rect(Rect::EVERYTHING),
        );
        frames_ui.set_clip_rect(self.to_global.inverse() * ui.clip_rect());
        for (i, f) in graph.frames.iter().enumerate() {
            let title = Rect::from_min_size(
                Pos2::new(f.pos.0, f.pos.1),
                egui::vec2(f.size.0, FRAME_TITLE_HEIGHT),
            );
            let r = frames_ui.interact(
                title,
                egui::Id::new(("atelier.frame", i)),
                egui::Sense::drag(),
            );
            if r.hovered() || r.dragged() {
                ui.ctx().set_cursor_icon(egui::CursorIcon::Grab);
            }
            let d = r.drag_delta();
            if r.dragged() && d != egui::Vec2::ZERO {
                actions.push(CanvasAction::MoveFrame(i, (d.x, d.y)));
            }
        }
        // Drags: the widget moved nodes; the graph follows (one undo step per drag).
        let mut moved = Vec::new();
        for (id, &n) in &self.ids {
            if let Some(info) = self.snarl.get_node_info(n) {
                let p = (info.pos.x, info.pos.y);
                if self.positions.get(id) != Some(&p) {
                    moved.push((id.clone(), p));
                }
            }
        }
        if !moved.is_empty() {
            for (id, p) in &moved {
                self.positions.insert(id.clone(), *p);
                self.dragging.insert(id.clone());
            }
            actions.push(CanvasAction::Move(moved));
        }
        if ui.input(|i| !i.pointer.any_down()) && !self.dragging.is_empty() {
            let dragged = std::mem::take(&mut self.dragging);
            if let (1, Some(at)) = (dragged.len(), ui.ctx().pointer_latest_pos())
                && let Some(id) = dragged.into_iter().next()
            {
                actions.push(CanvasAction::Dropped(id, at));
            }
        }
        self.minimap(ui, graph, screen, decor);
        actions
    }

    /// The whole graph small in the canvas's corner, with the part in view outlined; a click
    /// or drag there moves the view.
    fn minimap(&mut self, ui: &Ui, graph: &Graph, screen: Rect, decor: &NodeDecor) {
        let mut bounds = Rect::NOTHING;
        for n in graph.nodes.values() {
            bounds = bounds.union(Rect::from_min_size(
                Pos2::new(n.pos.0, n.pos.1),
                NODE_EXTENT,
            ));
        }
        if graph.nodes.len() < 2 || !bounds.is_positive() {
            return;
        }
        let view = self.to_global.inverse() * screen;
        let shown = bounds.union(view);
        let size = MINIMAP_SIZE;
        let scale = (size.x / shown.width()).min(size.y / shown.height());
        let map_size = shown.size() * scale;
        let corner = screen.right_bottom() - map_size - egui::vec2(8.0, 8.0);
        let map = Rect::from_min_size(corner, map_size);
        let to_map = |p: Pos2| corner + (p - shown.min) * scale;
        let to_graph = |p: Pos2| shown.min + (p - corner) / scale;
        let mut jump = None;
        egui::Area::new(egui::Id::new("atelier.minimap"))
            .order(egui::Order::Foreground)
            .fixed_pos(corner)
            .show(ui.ctx(), |ui| {
                let (rect, response) =
                    ui.allocate_exact_size(map.size(), egui::Sense::click_and_drag());
                response.widget_info(|| {
                    egui::WidgetInfo::labeled(egui::WidgetType::Other, true, "minimap")
                });
                let painter = ui.painter_at(rect.expand(1.0));
                painter.rect_filled(rect, 2.0, Color32::from_black_alpha(170));
                for (id, n) in &graph.nodes {
                    let r = Rect::from_min_size(Pos2::new(n.pos.0, n.pos.1), NODE_EXTENT);
                    let color = if decor.errors.contains_key(id) {
                        Color32::from_rgb(220, 60, 40)
                    } else if decor.focused.as_ref() == Some(id) {
                        Color32::from_rgb(90, 170, 250)
                    } else {
                        Color32::from_gray(150)
                    };
                    painter.rect_filled(
                        Rect::from_min_max(to_map(r.min), to_map(r.max)),
                        1.0,
                        color,
                    );
                }
                painter.rect_stroke(
                    Rect::from_min_max(to_map(view.min), to_map(view.max)),
                    1.0,
                    Stroke::new(1.0, Color32::WHITE),
                    egui::StrokeKind::Inside,
                );
                if (response.clicked() || response.dragged())
                    && let Some(p) = response.interact_pointer_pos()
                {
                    jump = Some(to_graph(p));
                }
                response.on_hover_text("the whole graph; click or drag to move the view");
            });
        if let Some(center) = jump {
            let zoom = self.zoom();
            self.look_at(center, zoom);
        }
    }
}

/// How far from a wire (screen points) a dropped node still lands on it.
pub const WIRE_DROP_DISTANCE: f32 = 24.0;

/// The distance (screen points) from `p` to the wire drawn from an output pin at `a` to an
/// input pin at `b`: a curve leaving and entering horizontally, as egui-snarl draws it.
pub fn wire_distance(a: Pos2, b: Pos2, p: Pos2) -> f32 {
    let reach = ((b.x - a.x).abs() * 0.5).max(40.0);
    let (c1, c2) = (a + egui::vec2(reach, 0.0), b - egui::vec2(reach, 0.0));
    let at = |t: f32| {
        let u = 1.0 - t;
        (a.to_vec2() * (u * u * u)
            + c1.to_vec2() * (3.0 * u * u * t)
            + c2.to_vec2() * (3.0 * u * t * t)
            + b.to_vec2() * (t * t * t))
            .to_pos2()
    };
    const STEPS: usize = 32;
    (0..STEPS)
        .map(|i| {
            let (s, e) = (
                at(i as f32 / STEPS as f32),
                at((i + 1) as f32 / STEPS as f32),
            );
            let d = e - s;
            let t = ((p - s).dot(d) / d.length_sq().max(1e-6)).clamp(0.0, 1.0);
            (s + d * t).distance(p)
        })
        .fold(f32::INFINITY, f32::min)
}

/// The minimap's largest extent on screen (points).
const MINIMAP_SIZE: egui::Vec2 = egui::vec2(180.0, 130.0);

/// Below this zoom the canvas draws nodes as titles only (no socket names, buttons or
/// thumbnails): the details would need text over 1.3 times its size to stay readable.
const FAR_ZOOM: f32 = 0.55;

/// Height of a frame's title bar (graph points), where a drag moves the frame.
const FRAME_TITLE_HEIGHT: f32 = 28.0;

/// Where a frame's title bar is on screen (as of the last frame).
pub fn frame_title(canvas: &Canvas, frame: &Frame) -> Rect {
    canvas.to_global
        * Rect::from_min_size(
            Pos2::new(frame.pos.0, frame.pos.1),
            egui::vec2(frame.size.0, FRAME_TITLE_HEIGHT),
        )
}

/// The least zoom a graph opens at: above [`FAR_ZOOM`], so names and thumbnails show.
const OPEN_ZOOM: f32 = 0.65;

/// Room kept between an output's name and the node's right edge, where the pin sits.
const OUTPUT_PIN_ROOM: f32 = 22.0;

/// A generous node box (graph points) for culling and fitting; real nodes are smaller.
pub(super) const NODE_EXTENT: egui::Vec2 = egui::vec2(260.0, 290.0);

/// Nodes this far outside the view (graph points) are still handed to the widget, so a pan
/// never shows a node appearing.
const CULL_MARGIN: f32 = 200.0;
