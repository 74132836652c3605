//! What the user asks for, as [`Action`]s the panels return, and the one place that applies
//! them ([`EditorApp::act`]): edits of the graph through the document (one undo step each,
//! refusals reported), edits of the scene's art direction, and the commands of the toolbar.

use super::art::{self, ArtAction};
use super::canvas::{CanvasAction, DroppedWire};
use super::inspector::Change;
use super::presets::ShelfAction;
use super::state::{EditorApp, LogLevel};
use crate::graph::GroupScope;
use crate::graph::group::Kinds;
use crate::graph::{Graph, SocketRef, edit};
use std::path::PathBuf;

/// The undo gesture of placing a new node (its add and the moves until the click).
const PLACING: &str = "placing";

/// Where the pointer holds a node being placed, from its top-left corner (graph points).
const PLACING_GRIP: egui::Vec2 = egui::vec2(90.0, 14.0);

/// What a panel, a window or a shortcut asks for. Panels draw from the app and change only
/// their own widget state; everything else comes back as one of these.
#[derive(Debug, Clone)]
pub(super) enum Action {
    Canvas(CanvasAction),
    Change(Change),
    Shelf(ShelfAction),
    Art(ArtAction),
    Save,
    Open(PathBuf),
    /// Quit (Ctrl+Q), after asking about unsaved edits.
    Quit,
    /// The graph's file from disk, after asking about unsaved edits.
    ReloadFromDisk,
    Undo,
    Redo,
    OpenPalette,
    /// Shift+A: the palette at the pointer; the new node then follows the pointer until a
    /// click puts it down (Escape takes it back).
    OpenPaletteAtPointer,
    /// The node being placed goes down where it is (a click).
    PlaceNode,
    /// The node being placed is taken back (Escape).
    CancelPlacing,
    /// Find node (Ctrl+F).
    OpenFind,
    /// Brings a node to the middle of the canvas and into the inspector.
    JumpTo(String),
    /// A kind picked in the palette window, placed in the middle of the view.
    AddFromPalette(String),
    Fit,
    Arrange,
    /// A named backdrop around these nodes.
    AddFrame(Vec<String>),
    RenameFrame(usize, String),
    RemoveFrame(usize),
    /// These nodes to the system clipboard; `cut` also removes them.
    Copy {
        nodes: Vec<String>,
        cut: bool,
    },
    Paste(String),
    /// Back to what the graph's output shows.
    ShowOutput,
    /// Range the viewed target's values into the picture (the viewer's "auto").
    AutoRange,
    /// Something the render depends on changed (tier, thumbnails, view, the orbit, time).
    Rerender,
    AcceptRecovery,
    DiscardRecovery,
    /// The value of the viewed target under the cursor (picture pixels).
    Probe(u32, u32),
    /// One brush dab at a picture pixel; the first of a stroke selects the object too.
    Paint {
        x: f32,
        y: f32,
        first: bool,
    },
    /// A click in the viewport selects the object under it.
    Pick {
        x: f32,
        y: f32,
    },
    /// The selected proxy dragged in the view plane (points) and scaled by the wheel, on a
    /// picture `view_height` points high.
    MoveProxy {
        drag: Option<egui::Vec2>,
        scroll: f32,
        view_height: f32,
    },
    /// Zoom, pan, A/B compare and the pop-out of the viewer.
    Viewer(super::viewport::ViewerAction),
    /// Opens the "New kind…" form.
    OpenNewKind,
    /// Writes, loads and places a new node kind.
    CreateKind(crate::registry::template::KindSpec),
    /// Opens the file dialog for Open or Save As.
    FileDialog(super::dialog::Purpose),
    SaveAs(PathBuf),
    /// Frames the selected nodes (F), or all of them when none is selected.
    FrameSelected(Vec<String>),
    /// Ctrl+G: an inline group of these nodes.
    Group(Vec<String>),
    /// Ctrl+Alt+G: these group nodes replaced by their nodes.
    Ungroup(Vec<String>),
    /// Tab on a group node: the canvas shows the group's nodes.
    EnterGroup(String),
    /// Back out of entered groups until this many remain (Tab: one less).
    LeaveGroup(usize),
    /// The orbit camera turned or panned by a drag (points) and zoomed by the wheel.
    Orbit {
        rotate: Option<egui::Vec2>,
        pan: Option<egui::Vec2>,
        zoom: f32,
        view_height: f32,
    },
}

impl EditorApp {
    /// Applies what the panels asked for, in order.
    pub(super) fn act(&mut self, ctx: &egui::Context, actions: Vec<Action>) {
        for action in actions {
            self.act_one(ctx, action);
        }
    }

    fn act_one(&mut self, ctx: &egui::Context, action: Action) {
        match action {
            Action::Canvas(a) => self.canvas_action(a),
            Action::Change(c) => self.apply_change(c),
            Action::Shelf(a) => self.shelf_action(a),
            Action::Art(a) => self.art_action(a),
            Action::Save => self.save(),
            Action::Open(path) => self.replace_asking(super::prompt::Replacing::Open(path)),
            Action::Quit => self.replace_asking(super::prompt::Replacing::Quit),
            Action::ReloadFromDisk => self.replace_asking(super::prompt::Replacing::Reload),
            Action::Undo => self.undo(),
            Action::Redo => self.redo(),
            Action::OpenPalette => {
                self.panels.palette_open = true;
                self.panels.place_at_pointer = false;
            }
            Action::OpenPaletteAtPointer => {
                self.panels.palette_open = true;
                self.panels.place_at_pointer = true;
            }
            Action::PlaceNode => {
                if self.panels.placing.take().is_some() {
                    self.doc.end_gesture();
                }
            }
            Action::CancelPlacing => {
                if let Some(id) = self.panels.placing.take() {
                    self.doc.end_gesture();
                    self.undo();
                    if self.focus.as_deref() == Some(id.as_str()) {
                        self.focus = None;
                    }
                }
            }
            Action::OpenFind => self.panels.find_open = true,
            Action::JumpTo(id) => {
                if let Some(node) = self.doc.graph().nodes.get(&id) {
                    self.canvas.jump_to(node.pos);
                    self.focus = Some(id);
                }
            }
            Action::AddFromPalette(kind) => {
                if std::mem::take(&mut self.panels.place_at_pointer) {
                    self.start_placing(ctx, &kind);
                } else {
                    let at = self.canvas.view_center() - super::canvas::NODE_EXTENT / 2.0;
                    self.add_node(&kind, (at.x, at.y));
                }
            }
            Action::Fit => self.canvas.fit(self.doc.graph()),
            Action::Arrange => {
                // Wrapped to fit the canvas as it is now, then shown whole.
                let aspect = self.canvas.aspect();
                self.layout(None, |g| crate::graph::layout::arrange_in(g, aspect));
                self.canvas.fit(self.doc.graph());
            }
            Action::AddFrame(nodes) => self.add_frame(&nodes),
            Action::Group(_)
            | Action::Ungroup(_)
            | Action::EnterGroup(_)
            | Action::LeaveGroup(_) => self.group_action(action),
            Action::RenameFrame(i, name) => {
                self.apply(Some(&format!("frame:{i}")), |g, _| {
                    g.frames[i].name = name;
                    Ok(())
                });
            }
            Action::RemoveFrame(i) => {
                self.apply(None, |g, _| {
                    g.frames.remove(i);
                    Ok(())
                });
            }
            Action::Copy { nodes, cut } => {
                if let Some(text) = self.copy(&nodes) {
                    ctx.copy_text(text);
                    if cut {
                        self.remove_nodes(&nodes);
                    }
                }
            }
            Action::Paste(text) => {
                self.paste(&text);
            }
            Action::ShowOutput => {
                self.set_viewed(None);
                self.changed();
            }
            Action::AutoRange => {
                self.preview.auto_range = true;
                self.changed();
            }
            Action::Rerender => self.changed(),
            Action::Viewer(a) => self.viewer_action(a),
            Action::FileDialog(purpose) => self.open_file_dialog(purpose),
            Action::OpenNewKind => self.panels.new_kind.open = true,
            Action::CreateKind(spec) => self.create_kind(spec),
            Action::SaveAs(path) => self.save_as(&path),
            Action::FrameSelected(nodes) => self.canvas.frame_nodes(self.doc.graph(), &nodes),
            Action::AcceptRecovery => self.accept_recovery(),
            Action::DiscardRecovery => self.discard_recovery(),
            Action::Probe(x, y) => self.probe_at(x, y),
            Action::Paint { x, y, first } => {
                self.paint_at(x, y, first);
            }
            Action::Pick { x, y } => self.panels.art.mesh = self.pick_at(x, y),
            Action::MoveProxy {
                drag,
                scroll,
                view_height,
            } => self.move_proxy(drag, scroll, view_height),
            Action::Orbit {
                rotate,
                pan,
                zoom,
                view_height,
            } => self.orbit(rotate, pan, zoom, view_height),
        }
    }

    /// Turns, pans and zooms the orbit camera (once a render has placed it).
    fn orbit(
        &mut self,
        rotate: Option<egui::Vec2>,
        pan: Option<egui::Vec2>,
        zoom: f32,
        view_height: f32,
    ) {
        let Some(orbit) = &mut self.preview.orbit else {
            return;
        };
        let before = *orbit;
        if let Some(d) = rotate {
            orbit.rotate(d, view_height);
        } else if let Some(d) = pan {
            orbit.pan(d, view_height);
        }
        if zoom != 0.0 {
            orbit.zoom(zoom);
        }
        if *orbit != before {
            self.preview.needs_render = true;
        }
    }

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

    pub(super) fn refuse(&mut self, why: String) {
        self.log(LogLevel::Warning, why.clone());
        self.refusal = Some(why);
    }

    /// Applies an edit through the document (one undo step), reporting a refusal.
    pub(super) fn apply<R>(
        &mut self,
        gesture: Option<&str>,
        f: impl FnOnce(&mut Graph, Kinds) -> Result<R, String>,
    ) -> Option<R> {
        // The groups are looked up in a copy: the edit changes the graph that holds them.
        let inline = self.doc.root().groups.clone();
        let kinds = Kinds::new(
            &self.session.project.registry,
            GroupScope {
                inline: &inline,
                library: &self.session.project.groups,
            },
        );
        let result = self.doc.try_edit(gesture, |g| f(g, kinds));
        self.edited(result)
    }

    /// What an edit came to: done (a render follows) or refused (the status line says why).
    pub(super) fn edited<R>(&mut self, result: Result<R, String>) -> Option<R> {
        match result {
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

    /// [`EditorApp::apply`] of the whole graph, whichever group is entered (its exposed
    /// parameters, a preset).
    pub(super) fn apply_root<R>(
        &mut self,
        gesture: Option<&str>,
        f: impl FnOnce(&mut Graph) -> Result<R, String>,
    ) -> Option<R> {
        let result = self.doc.try_edit_root(gesture, f);
        self.edited(result)
    }

    /// An undoable edit of node positions only: nothing the renderer sees changes.
    fn layout(&mut self, gesture: Option<&str>, f: impl FnOnce(&mut Graph)) {
        self.doc.edit(gesture, f);
        self.refusal = None;
    }

    /// Adds a node of `kind` under the pointer that follows it until placed: the add and
    /// every move until the click are one undo step.
    fn start_placing(&mut self, ctx: &egui::Context, kind: &str) {
        let pointer = ctx.pointer_latest_pos().map(|p| self.canvas.to_graph(p));
        let at = pointer.unwrap_or_else(|| self.canvas.view_center()) - PLACING_GRIP;
        let id = self.apply(Some(PLACING), |g, r| {
            edit::add_node(g, r, kind, (at.x, at.y)).map_err(String::from)
        });
        if let Some(id) = id {
            self.focus = Some(id.clone());
            self.panels.placing = Some(id);
        }
    }

    /// Moves the node being placed under the pointer (each frame while placing).
    pub(super) fn follow_pointer(&mut self, ctx: &egui::Context) {
        let Some(id) = self.panels.placing.clone() else {
            return;
        };
        let Some(pointer) = ctx.pointer_latest_pos() else {
            return;
        };
        let at = self.canvas.to_graph(pointer) - PLACING_GRIP;
        if self
            .doc
            .graph()
            .nodes
            .get(&id)
            .is_some_and(|n| n.pos != (at.x, at.y))
        {
            self.layout(Some(PLACING), |g| {
                if let Some(n) = g.nodes.get_mut(&id) {
                    n.pos = (at.x, at.y);
                }
            });
        }
    }

    /// A node without links dropped on a wire goes into it: the wire's source feeds the
    /// node's first input of the wire's type and the node's first output of that type feeds
    /// the wire's destination. Part of the move's undo step; a refused link (types) undoes
    /// nothing but the insertion and says why.
    pub fn insert_on_wire(&mut self, id: &str, at: egui::Pos2) {
        let graph = self.doc.graph();
        let registry = self.kinds();
        if graph
            .links
            .iter()
            .any(|l| l.from().node == id || l.to().node == id)
        {
            return;
        }
        let Some(kind) = graph.nodes.get(id).and_then(|n| registry.get(&n.kind)) else {
            return;
        };
        let nearest = graph
            .links
            .iter()
            .filter_map(|l| {
                let a = self.canvas.pin_rect(l.from(), true)?.center();
                let b = self.canvas.pin_rect(l.to(), false)?.center();
                Some((super::canvas::wire_distance(a, b, at), l))
            })
            .filter(|(d, _)| *d <= super::canvas::WIRE_DROP_DISTANCE)
            .min_by(|x, y| x.0.total_cmp(&y.0))
            .map(|(_, l)| l.clone());
        let Some(link) = nearest else {
            return;
        };
        let (from, to) = (link.from().clone(), link.to().clone());
        let Some(ty) = graph
            .nodes
            .get(&from.node)
            .and_then(|n| registry.get(&n.kind))
            .and_then(|k| {
                k.desc
                    .outputs
                    .iter()
                    .find(|o| o.name == from.socket)
                    .map(|o| o.ty)
            })
        else {
            return;
        };
        let input = kind.desc.inputs.iter().find(|s| s.ty == ty);
        let output = kind.desc.outputs.iter().find(|s| s.ty == ty);
        let (Some(input), Some(output)) = (input, output) else {
            self.refuse(format!(
                "`{id}` was not inserted into {from} → {to}: it has no {ty:?} input and output"
            ));
            return;
        };
        let (input, output) = (
            SocketRef::new(id.to_string(), input.name.clone()),
            SocketRef::new(id.to_string(), output.name.clone()),
        );
        self.apply(Some("move"), |g, r| {
            edit::disconnect(g, &from, &to);
            edit::connect(g, r, from.clone(), input).map_err(String::from)?;
            edit::connect(g, r, output, to.clone()).map_err(String::from)?;
            Ok(())
        });
    }

    pub fn add_node(&mut self, kind: &str, pos: (f32, f32)) -> Option<String> {
        let id = self.apply(None, |g, r| {
            edit::add_node(g, r, kind, pos).map_err(String::from)
        })?;
        self.focus = Some(id.clone());
        Some(id)
    }

    pub fn connect(&mut self, from: SocketRef, to: SocketRef) -> bool {
        self.apply(None, |g, r| {
            edit::connect(g, r, from, to).map_err(String::from)
        })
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
        if self
            .preview
            .viewed
            .as_ref()
            .is_some_and(|v| ids.contains(&v.node))
        {
            self.preview.viewed = None;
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
                    edit::set_param(g, r, &node, &param, value).map_err(String::from)
                });
            }
            Change::Exposed { name, value } => {
                self.apply_root(Some(&gesture), |g| {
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

    /// A frame named `frame N` around `nodes`.
    fn add_frame(&mut self, nodes: &[String]) {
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
            Ok(edit::add_frame(g, &format!("frame {n}"), nodes, at))
        });
    }

    /// Applies what the canvas reports (tests drive the editor through this too).
    pub fn canvas_action(&mut self, action: CanvasAction) {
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
                if let Some(id) = self.add_node(&kind, pos)
                    && let Some(wire) = link
                {
                    self.attach_wire(&kind, &id, wire);
                }
            }
            CanvasAction::Move(moves) => self.layout(Some("move"), |g| {
                for (id, p) in &moves {
                    if let Some(n) = g.nodes.get_mut(id) {
                        n.pos = *p;
                    }
                }
            }),
            CanvasAction::Dropped(id, at) => self.insert_on_wire(&id, at),
            CanvasAction::MoveFrame(i, delta) => {
                self.layout(Some("move frame"), |g| edit::move_frame(g, i, delta))
            }
            CanvasAction::View(r) => {
                self.set_viewed(Some(r));
                self.changed();
            }
            CanvasAction::Focus(id) => self.focus = Some(id),
            CanvasAction::Mute(id, muted) => self.set_muted(&id, muted),
            CanvasAction::Thumbnail(id, shown) => {
                if shown {
                    self.preview.hidden_thumbnails.remove(&id);
                } else {
                    self.preview.hidden_thumbnails.insert(id);
                }
                self.changed();
            }
            CanvasAction::Remove(ids) => self.remove_nodes(&ids),
        }
    }

    /// Links a node just added on a dropped wire: its first socket of the wire's type.
    fn attach_wire(&mut self, kind: &str, id: &str, wire: DroppedWire) {
        let Some(desc) = self
            .session
            .project
            .registry
            .get(kind)
            .map(|k| k.desc.clone())
        else {
            return;
        };
        let made = match wire {
            DroppedWire::FromOutput(from, t) => desc
                .inputs
                .iter()
                .find(|s| s.ty == t)
                .map(|s| (from, SocketRef::new(id, s.name.clone()))),
            DroppedWire::IntoInput(to, t) => desc
                .outputs
                .iter()
                .find(|s| s.ty == t)
                .map(|s| (SocketRef::new(id, s.name.clone()), to)),
        };
        if let Some((from, to)) = made {
            // Joins the add's undo step: one Ctrl+Z removes the node and its link.
            self.doc.end_gesture();
            self.connect(from, to);
        }
    }

    /// Applies an art-direction edit as one undo step (a gesture joins a stroke or a drag).
    pub fn art_action(&mut self, action: ArtAction) {
        let Some(scene) = self.scene_path() else {
            return;
        };
        let channel = self.panels.art.brush.channel;
        match action {
            ArtAction::Flood => {
                let Some(mesh) = self.panels.art.mesh else {
                    return;
                };
                let brush = self.panels.art.brush;
                let value = if brush.negative {
                    -brush.strength
                } else {
                    brush.strength
                };
                if let Some(base) = self.renderer.scene_base(&scene) {
                    self.doc
                        .edit_art(None, |a| art::flood(a, base, mesh, channel, value));
                }
            }
            ArtAction::Reset => {
                let mesh = self.panels.art.mesh;
                self.doc.edit_art(None, |a| art::reset(a, mesh, channel));
            }
            ArtAction::AddProxy(primitive) => {
                let bounds = self
                    .renderer
                    .scene_camera(&scene)
                    .map(|(_, b)| b)
                    .unwrap_or((glam::Vec3::splat(-1.0), glam::Vec3::ONE));
                let index = self.doc.edit_art(None, |a| {
                    let p = art::new_proxy(a, primitive, bounds, channel);
                    a.proxies.push(p);
                    a.proxies.len() - 1
                });
                self.panels.art.proxy = Some(index);
            }
            ArtAction::RemoveProxy(i) => {
                self.doc.edit_art(None, |a| {
                    if i < a.proxies.len() {
                        a.proxies.remove(i);
                    }
                });
            }
            ArtAction::EditProxy(i, shape) => {
                self.doc.edit_art(Some(&format!("proxy {i}")), |a| {
                    if let Some(p) = a.proxies.get_mut(i) {
                        *p = shape;
                    }
                });
            }
            ArtAction::Material {
                material,
                key,
                value,
            } => self.set_material_key(material, key, value),
            ArtAction::SaveMaterialPreset(_)
            | ArtAction::ApplyMaterialPreset(_)
            | ArtAction::DeleteMaterialPreset(_) => {
                if !self.material_preset_action(&scene, action) {
                    return;
                }
            }
        }
        self.preview.needs_render = true;
    }

    /// One key of a material's painterly settings (`noise.*` keys go into its `noise` map).
    fn set_material_key(&mut self, material: String, key: String, value: serde_json::Value) {
        let gesture = format!("material {material} {key}");
        self.doc.edit_art(Some(&gesture), |a| {
            let keys = a.materials.entry(material).or_default();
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

    /// Drags the selected proxy in the view plane by `drag` points; `scroll` scales it.
    fn move_proxy(&mut self, drag: Option<egui::Vec2>, scroll: f32, view_height: f32) {
        let (Some(i), Some(camera)) = (self.panels.art.proxy, self.view_camera()) else {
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
        if let Some(d) = drag {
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
        if scroll != 0.0 {
            let k = (scroll * 0.005).exp();
            for s in &mut shape.size {
                *s = (*s * k).clamp(1e-3, 1e4);
            }
        }
        if shape != before {
            self.art_action(ArtAction::EditProxy(i, shape));
        }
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
            self.panels.art.mesh = Some(mesh);
        }
        let eye = camera.world_from_camera.transform_point3(glam::Vec3::ZERO);
        let distance = eye.distance(point);
        let radius = self.panels.art.brush.radius / self.preview.size.1.max(1) as f32
            * 2.0
            * distance
            * (camera.yfov * 0.5).tan();
        let brush = self.panels.art.brush;
        let touched = self.doc.edit_art(Some("paint stroke"), |a| {
            art::dab(a, base, &worlds, eye, point, radius, &brush)
        });
        self.preview.needs_render = true;
        touched > 0
    }
}
