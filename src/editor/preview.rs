//! What the viewport and the thumbnails show: compile what is viewed, run it on the shared
//! device, draw the targets into display textures, and badge the nodes that cannot run. On
//! failure the last good pictures stay.

use super::camera::Orbit;
use super::state::{EditorApp, LogLevel};
use super::viewer::{self, Display, ViewSettings, ViewerGpu};
use crate::compile::{self, CompileErrors, Plan, Request, Tier};
use crate::gpu::{FrameStats, Timing};
use crate::graph::SocketRef;
use crate::registry::{Builtin, TargetFormat};
use crate::render::{RenderRequest, Rendered};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;

pub const THUMBNAIL_WIDTH: u32 = 128;

/// How many times the thumbnails' plan drops the nodes that fail before it gives up on them.
const THUMBNAIL_RETRIES: usize = 3;

/// The rendering side of the editor: settings, the last plan and its pictures, and badges.
pub(super) struct Preview {
    egui_renderer: Arc<egui::mutex::RwLock<egui_wgpu::Renderer>>,
    viewer_gpu: ViewerGpu,
    pub(super) view: ViewSettings,
    /// How each target was last viewed (exposure, channel, ...), by socket.
    pub(super) views: BTreeMap<String, ViewSettings>,
    /// Range the viewed target's values into the picture after the next render (a data
    /// target seen for the first time, or the viewer's "auto" button).
    pub(super) auto_range: bool,
    /// The socket in the viewport; `None`: what the graph's output shows.
    pub(super) viewed: Option<SocketRef>,
    pub(super) main_display: Option<Display>,
    pub(super) thumbs: BTreeMap<String, Display>,
    pub(super) thumbnails: bool,
    pub(super) size: (u32, u32),
    pub(super) tier: Tier,
    pub(super) needs_render: bool,
    pub(super) plan: Option<Plan>,
    pub(super) stats: Option<FrameStats>,
    /// Node → message, drawn as badges.
    pub(super) node_errors: BTreeMap<String, String>,
    /// Nodes that cannot run yet because a required input is unconnected: a quiet state
    /// (amber), not an error.
    pub(super) node_incomplete: BTreeMap<String, String>,
    /// Nodes whose thumbnail is switched off (their outputs are not rendered for it).
    pub(super) hidden_thumbnails: std::collections::BTreeSet<String>,
    /// Why the last render failed, while the viewer shows the last good picture.
    pub(super) stale: Option<String>,
    /// Kind → why its new version failed to load (the last good one keeps running).
    pub(super) kind_errors: BTreeMap<String, String>,
    pub(super) orbit: Option<Orbit>,
    /// The texel under the cursor: (x, y, value).
    pub(super) probe: Option<(u32, u32, [f32; 4])>,
    /// A/B compare of the viewer.
    pub(super) compare: Option<super::compare::Compare>,
    /// The viewer's 2D zoom and pan.
    pub(super) picture: super::viewport::PictureView,
    /// The zoomed part of the picture (and of B) at screen resolution, and what it shows:
    /// (pictures drawn, screen pixels, window).
    pub(super) zoomed: Option<Display>,
    pub(super) zoomed_b: Option<Display>,
    zoom_key: Option<(u64, (u32, u32), [u32; 4])>,
    /// Counts the redraws of the viewer's pictures (and changes of B), for `zoom_key`.
    pub(super) display_generation: u64,
}

impl Preview {
    pub(super) fn new(
        egui_renderer: Arc<egui::mutex::RwLock<egui_wgpu::Renderer>>,
        device: &wgpu::Device,
        size: (u32, u32),
        tier: Tier,
    ) -> Preview {
        Preview {
            egui_renderer,
            viewer_gpu: ViewerGpu::new(device),
            view: ViewSettings::default(),
            views: BTreeMap::new(),
            auto_range: false,
            viewed: None,
            main_display: None,
            thumbs: BTreeMap::new(),
            thumbnails: true,
            size,
            tier,
            needs_render: true,
            plan: None,
            stats: None,
            node_errors: BTreeMap::new(),
            node_incomplete: BTreeMap::new(),
            stale: None,
            hidden_thumbnails: Default::default(),
            kind_errors: BTreeMap::new(),
            orbit: None,
            probe: None,
            compare: None,
            picture: Default::default(),
            zoomed: None,
            zoomed_b: None,
            zoom_key: None,
            display_generation: 0,
        }
    }

    /// Draws `source` into `display` at the viewport's size (a pinned snapshot).
    pub(super) fn draw_display(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        source: &wgpu::TextureView,
        format: TargetFormat,
        display: &mut Option<Display>,
        view: &ViewSettings,
    ) {
        let mut renderer = self.egui_renderer.write();
        self.viewer_gpu.draw(
            device,
            &mut renderer,
            encoder,
            source,
            format,
            display,
            self.size,
            view,
        );
    }

    pub(super) fn free_display(&self, display: &Display) {
        self.egui_renderer.write().free_texture(&display.id);
    }

    /// The size of a node thumbnail, the viewport's aspect at [`THUMBNAIL_WIDTH`].
    pub(super) fn thumbnail_size(&self) -> (u32, u32) {
        let (w, h) = self.size;
        (THUMBNAIL_WIDTH, THUMBNAIL_WIDTH * h / w.max(1))
    }
}

impl EditorApp {
    /// The socket the graph's first `output` node shows.
    pub fn graph_output(&self) -> Option<SocketRef> {
        // Inside a group: what its first output carries.
        if let Some(name) = self.doc.view().last() {
            let group = if self.doc.read_only().is_some() {
                self.session.project.groups.get(name).map(|g| &g.group)
            } else {
                self.doc.root().groups.get(name)
            };
            return group?.outputs.values().next().cloned();
        }
        let g = self.doc.graph();
        let registry = self.kinds();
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

    /// What the viewport shows: the viewed socket, else the graph's output.
    pub fn shown(&self) -> Option<SocketRef> {
        self.preview.viewed.clone().or_else(|| self.graph_output())
    }

    pub fn request(&self) -> RenderRequest {
        RenderRequest {
            width: self.preview.size.0,
            height: self.preview.size.1,
            tier: self.preview.tier,
            target: None,
            scene: self.session.scene.clone(),
            exposed: Default::default(),
            timing: Timing::Gpu,
            camera: self.orbit_camera(),
            time: self.panels.timeline.time,
            frame_interval: 1.0 / self.panels.timeline.fps.max(1e-3),
        }
    }

    /// The scene file the viewport renders, if the graph names one.
    pub fn scene_path(&self) -> Option<PathBuf> {
        self.session
            .scene
            .clone()
            .or_else(|| self.doc.loaded().scene_path())
    }

    /// Hands the document's art direction to the renderer (it keeps a copy only when the art
    /// changed).
    pub(super) fn push_art(&mut self) {
        if let (Some(scene), Some(_)) = (self.scene_path(), self.doc.art_path()) {
            self.renderer.set_scene_art(&scene, Some(&self.doc.art));
        }
    }

    /// The camera the viewport renders with: the orbit camera, or the scene's (animated) one.
    pub(super) fn view_camera(&self) -> Option<crate::scene::Camera> {
        self.orbit_camera().or_else(|| {
            self.scene_path()
                .and_then(|p| self.renderer.last_camera(&p))
        })
    }

    /// The orbit camera, unless the timeline looks through the scene's own.
    fn orbit_camera(&self) -> Option<crate::scene::Camera> {
        match self.panels.timeline.scene_camera {
            true => None,
            false => self.preview.orbit.map(|o| o.camera()),
        }
    }

    /// The surface under a pixel of the rendered image, on the scene as the file gives it at
    /// the timeline's pose: (scene path, camera, mesh worlds, mesh index, world point).
    #[allow(clippy::type_complexity)]
    pub(super) fn surface_at(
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
        let worlds = base
            .rig
            .mesh_worlds(&base.meshes, self.panels.timeline.time);
        let (origin, dir) = super::art::pixel_ray(&camera, self.preview.size, px, py);
        let (mesh, point) = super::art::pick(base, &worlds, origin, dir)?;
        Some((scene, camera, worlds, mesh, point))
    }

    /// The object (mesh index) under a pixel of the rendered image.
    pub fn pick_at(&self, px: f32, py: f32) -> Option<usize> {
        self.surface_at(px, py).map(|(_, _, _, mesh, _)| mesh)
    }

    /// The length of the scene's animation in seconds (0: not animated, or not loaded yet).
    pub fn scene_duration(&self) -> f32 {
        self.scene_path()
            .and_then(|p| self.renderer.scene_duration(&p))
            .unwrap_or(0.0)
    }

    /// Compiles the whole graph for sockets of what the canvas shows (inside a group, its
    /// nodes' sockets by their paths); the plan's outputs come back named as asked.
    fn compile(&self, outputs: Vec<SocketRef>) -> Result<Plan, CompileErrors> {
        let Some(prefix) = self.doc.view_prefix() else {
            return Err(CompileErrors(vec![compile::CompileError::UnknownTarget {
                target: self.doc.view().join("/"),
                why: "no node of the graph uses this group, so nothing of it runs; add a node of it to the graph to see its targets".to_string(),
            }]));
        };
        let request = Request {
            outputs: outputs
                .iter()
                .map(|r| SocketRef::new(format!("{prefix}{}", r.node), &r.socket))
                .collect(),
            tier: self.preview.tier,
            width: self.preview.size.0,
            height: self.preview.size.1,
            exposed: Default::default(),
        };
        let mut plan = compile::compile_with(
            self.doc.root(),
            &self.session.project.registry,
            &self.session.project.groups,
            &request,
        )?;
        for o in &mut plan.outputs {
            if let Some(inside) = o.socket.strip_prefix(&prefix) {
                o.socket = inside.to_string();
            }
        }
        Ok(plan)
    }

    /// The node of the canvas a node the compiler names (a path into groups) belongs to:
    /// `edges` for `edges/darken` at the top, `darken` inside group node `edges`.
    pub(super) fn node_in_view(&self, node: &str) -> Option<String> {
        let prefix = self.doc.view_prefix()?;
        let inside = node.strip_prefix(&prefix)?;
        inside.split('/').next().map(str::to_string)
    }

    /// Badges the nodes compile errors name. (A kind that failed to load says why in its
    /// error, from the registry: nothing is matched by name here.)
    fn badge_errors(&mut self, errors: &CompileErrors) {
        for e in &errors.0 {
            let Some(node) = e.node().and_then(|n| self.node_in_view(n)) else {
                continue;
            };
            let message = e.to_string();
            let badges = match e {
                crate::compile::CompileError::MissingInput { .. } => {
                    &mut self.preview.node_incomplete
                }
                _ => &mut self.preview.node_errors,
            };
            badges
                .entry(node.to_string())
                .and_modify(|m| {
                    m.push('\n');
                    m.push_str(&message)
                })
                .or_insert(message);
        }
    }

    /// Nodes of kinds whose new version failed to load: the badge says why.
    fn badge_failed_kinds(&mut self) {
        for (kind, why) in &self.preview.kind_errors {
            for (id, n) in &self.doc.graph().nodes {
                if &n.kind == kind {
                    self.preview.node_errors.insert(id.clone(), why.clone());
                }
            }
        }
    }

    /// Compiles and runs what the viewport and the thumbnails show, then draws them into their
    /// display textures. On failure the last good pictures stay and the nodes get badges.
    pub fn render(&mut self) {
        self.preview.needs_render = false;
        self.push_art();
        self.preview.node_errors.clear();
        self.preview.node_incomplete.clear();
        self.badge_failed_kinds();
        let Some(main) = self.shown() else {
            self.log(
                LogLevel::Warning,
                "nothing to show: the graph has no connected `output` node; click a socket to view it"
                    .to_string(),
            );
            return;
        };
        // B of an A/B compare renders with A; if it cannot, A still does.
        let compared = self
            .preview
            .compare
            .as_ref()
            .and_then(|c| c.live_target())
            .filter(|b| *b != main);
        let mut wanted = vec![main.clone()];
        wanted.extend(compared.clone());
        let plan = match self.compile(wanted).or_else(|e| {
            if compared.is_some() {
                self.compile(vec![main.clone()])
            } else {
                Err(e)
            }
        }) {
            Ok(p) => p,
            Err(errors) => {
                self.badge_errors(&errors);
                self.preview.stale = Some(errors.to_string());
                self.log(
                    LogLevel::Error,
                    format!("{}: {errors}", self.doc.path().display()),
                );
                return;
            }
        };
        let mut plan = if self.preview.thumbnails {
            self.thumbnail_plan(&main, compared.as_ref())
                .unwrap_or(plan)
        } else {
            plan
        };
        let request = self.request();
        let stats = match self.renderer.execute_resolving(
            &self.session.project,
            self.doc.loaded(),
            &request,
            &mut plan,
        ) {
            Ok(s) => s,
            Err(e) => {
                self.log(LogLevel::Error, e.to_string());
                self.preview.stale = Some(e.to_string());
                self.preview
                    .node_errors
                    .entry(main.node.clone())
                    .or_insert_with(|| e.to_string());
                return;
            }
        };
        self.preview.stale = None;
        // The orbit starts at the scene's own camera, read from the scene this render loaded.
        if self.preview.orbit.is_none()
            && let Some((camera, bounds)) = self
                .scene_path()
                .and_then(|p| self.renderer.scene_camera(&p))
        {
            self.preview.orbit = Some(Orbit::from_camera(&camera, bounds));
        }
        for w in std::mem::take(&mut self.renderer.warnings) {
            self.log(LogLevel::Warning, w);
        }
        if std::mem::take(&mut self.preview.auto_range) {
            self.range_view(&plan, &main);
        }
        self.draw_displays(&plan, &main);
        self.preview.plan = Some(plan);
        self.preview.stats = Some(stats);
        self.preview.probe = None;
    }

    /// A plan of `main` and every node's first output, dropping nodes that cannot run (their
    /// badges say why) so one broken branch does not blank the others.
    fn thumbnail_plan(&mut self, main: &SocketRef, compared: Option<&SocketRef>) -> Option<Plan> {
        let mut outputs = vec![main.clone()];
        outputs.extend(compared.cloned());
        for (id, n) in &self.doc.graph().nodes {
            if self.preview.hidden_thumbnails.contains(id) {
                continue;
            }
            let first = self
                .kinds()
                .get(&n.kind)
                .and_then(|k| k.desc.outputs.first().map(|s| s.name.clone()));
            if let Some(socket) = first {
                let r = SocketRef::new(id.clone(), socket);
                if r != *main && Some(&r) != compared {
                    outputs.push(r);
                }
            }
        }
        for _ in 0..THUMBNAIL_RETRIES {
            match self.compile(outputs.clone()) {
                Ok(p) => return Some(p),
                Err(errors) => {
                    self.badge_errors(&errors);
                    let bad: Vec<String> = errors
                        .0
                        .iter()
                        .filter_map(|e| e.node().and_then(|n| self.node_in_view(n)))
                        .collect();
                    let before = outputs.len();
                    outputs.retain(|o| o == main || !bad.contains(&o.node));
                    if outputs.len() == before {
                        break;
                    }
                }
            }
        }
        None
    }

    fn draw_displays(&mut self, plan: &Plan, main: &SocketRef) {
        // Thumbnails show tensors and flow as colour wheels, data raw.
        let thumb_settings: BTreeMap<SocketRef, ViewSettings> = plan
            .outputs
            .iter()
            .filter_map(|o| SocketRef::parse(&o.socket).ok())
            .filter_map(|r| {
                let t = self.socket_type(&r)?;
                Some((r.clone(), ViewSettings::for_socket(t, &r.socket)))
            })
            .collect();
        let compared = self.preview.compare.as_ref().and_then(|c| c.live_target());
        let compared_view = compared.as_ref().map(|r| {
            self.preview
                .views
                .get(&r.to_string())
                .copied()
                .or_else(|| {
                    self.socket_type(r)
                        .map(|t| ViewSettings::for_socket(t, &r.socket))
                })
                .unwrap_or_default()
        });
        let device = self.renderer.ctx.device.clone();
        let mut encoder = device.create_command_encoder(&Default::default());
        let preview = &mut self.preview;
        let mut egui_renderer = preview.egui_renderer.write();
        let (w, h) = preview.size;
        let (tw, th) = preview.thumbnail_size();
        let thumb = (tw, th.max(1));
        for out in &plan.outputs {
            let res = &plan.resources[out.resource];
            let Some(texture) = self.renderer.executor.pool().get(res.slot) else {
                continue;
            };
            let asked = SocketRef::parse(&out.socket).ok();
            if asked.as_ref() == Some(main) {
                preview.viewer_gpu.draw(
                    &device,
                    &mut egui_renderer,
                    &mut encoder,
                    &texture.view,
                    res.format,
                    &mut preview.main_display,
                    (w, h),
                    &preview.view,
                );
            }
            if asked.is_some()
                && asked == compared
                && let (Some(compare), Some(view)) = (preview.compare.as_mut(), &compared_view)
            {
                preview.viewer_gpu.draw(
                    &device,
                    &mut egui_renderer,
                    &mut encoder,
                    &texture.view,
                    res.format,
                    &mut compare.display,
                    (w, h),
                    view,
                );
            }
            if let Some(a) = asked {
                let settings = thumb_settings.get(&a).copied().unwrap_or_default();
                let mut display = preview.thumbs.remove(&a.node);
                preview.viewer_gpu.draw(
                    &device,
                    &mut egui_renderer,
                    &mut encoder,
                    &texture.view,
                    res.format,
                    &mut display,
                    thumb,
                    &settings,
                );
                if let Some(d) = display {
                    preview.thumbs.insert(a.node.clone(), d);
                }
            }
        }
        // Thumbnails of nodes that are gone.
        let graph = self.doc.graph();
        let stale: Vec<String> = preview
            .thumbs
            .keys()
            .filter(|k| !graph.nodes.contains_key(*k))
            .cloned()
            .collect();
        for k in stale {
            if let Some(d) = preview.thumbs.remove(&k) {
                egui_renderer.free_texture(&d.id);
            }
        }
        drop(egui_renderer);
        self.renderer.ctx.queue.submit([encoder.finish()]);
        self.preview.display_generation += 1;
    }

    /// Views `target` (`None`: the graph's output) with the settings it was last viewed with;
    /// a data target (depth, controls, vectors, tensors) seen for the first time is ranged
    /// into the picture after the next render, a colour target starts at the defaults.
    pub(super) fn set_viewed(&mut self, target: Option<SocketRef>) {
        if let Some(old) = self.shown() {
            self.preview
                .views
                .insert(old.to_string(), self.preview.view);
        }
        self.preview.viewed = target;
        let Some(new) = self.shown() else {
            return;
        };
        match self.preview.views.get(&new.to_string()) {
            Some(v) => self.preview.view = *v,
            None => {
                let socket_type = self.socket_type(&new);
                self.preview.view = socket_type
                    .map(|t| ViewSettings::for_socket(t, &new.socket))
                    .unwrap_or_default();
                self.preview.auto_range =
                    socket_type.is_some_and(|t| !matches!(t, crate::registry::SocketType::Color));
            }
        }
    }

    /// The type of a socket of the open graph (None: no such node, kind or output).
    pub(super) fn socket_type(&self, socket: &SocketRef) -> Option<crate::registry::SocketType> {
        let node = self.doc.graph().nodes.get(&socket.node)?;
        let kind = self.kinds().get(&node.kind)?;
        kind.desc
            .outputs
            .iter()
            .find(|o| o.name == socket.socket)
            .map(|o| o.ty)
    }

    /// Sets the exposure so that the 99th percentile of the viewed target's magnitudes shows
    /// as white, and shows data raw (no sRGB transfer); depth in scene units would otherwise
    /// show white, a control map near black.
    fn range_view(&mut self, plan: &Plan, main: &SocketRef) {
        let Some(out) = plan
            .outputs
            .iter()
            .find(|o| SocketRef::parse(&o.socket).ok().as_ref() == Some(main))
        else {
            return;
        };
        let image = match self.renderer.read_resource(plan, out.resource) {
            Ok(i) => i,
            Err(e) => {
                self.log(LogLevel::Warning, format!("auto range: {e}"));
                return;
            }
        };
        let channels: &[usize] = match self.preview.view.channel {
            viewer::Channel::Rgb => &[0, 1, 2],
            viewer::Channel::R => &[0],
            viewer::Channel::G => &[1],
            viewer::Channel::B => &[2],
            viewer::Channel::A => &[3],
        };
        let mut magnitudes: Vec<f32> = image
            .data
            .chunks_exact(4)
            .flat_map(|px| channels.iter().map(move |&c| px[c].abs()))
            .filter(|v| v.is_finite())
            .collect();
        let view = &mut self.preview.view;
        view.srgb = false;
        if magnitudes.is_empty() {
            return;
        }
        let at = (magnitudes.len() - 1) * 99 / 100;
        let (_, p99, _) = magnitudes.select_nth_unstable_by(at, f32::total_cmp);
        if *p99 > 0.0 {
            view.exposure = ((-p99.log2()) * 10.0).round() / 10.0;
            view.exposure = view.exposure.clamp(-10.0, 10.0);
        }
    }

    /// The viewed target's texture and format in the last plan.
    fn viewed_texture(&self) -> Option<(wgpu::Texture, TargetFormat)> {
        self.target_texture(&self.shown()?)
    }

    /// A target's texture and format in the last plan (when the plan rendered it).
    pub(super) fn target_texture(&self, main: &SocketRef) -> Option<(wgpu::Texture, TargetFormat)> {
        let main = main.clone();
        let plan = self.preview.plan.as_ref()?;
        let out = plan
            .outputs
            .iter()
            .find(|o| SocketRef::parse(&o.socket).ok().as_ref() == Some(&main))?;
        let res = &plan.resources[out.resource];
        let t = self.renderer.executor.pool().get(res.slot)?;
        Some((t.texture.clone(), res.format))
    }

    /// The value of the viewed target at a pixel of the viewport image.
    pub fn probe_at(&mut self, x: u32, y: u32) {
        if self
            .preview
            .probe
            .is_some_and(|(px, py, _)| (px, py) == (x, y))
        {
            return;
        }
        let Some((texture, format)) = self.viewed_texture() else {
            return;
        };
        // Targets of a tier's lower resolution: map the pixel.
        let (tw, th) = (texture.width(), texture.height());
        let (w, h) = self.preview.size;
        let tx = (x * tw / w.max(1)).min(tw.saturating_sub(1));
        let ty = (y * th / h.max(1)).min(th.saturating_sub(1));
        match viewer::read_texel(&self.renderer.ctx, &texture, format, tx, ty) {
            Ok(v) => self.preview.probe = Some((x, y, v)),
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
    pub(super) fn render_aside(&mut self, request: &RenderRequest) -> Result<Rendered, String> {
        self.push_art();
        let rendered = self
            .renderer
            .render(&self.session.project, self.doc.loaded(), request)
            .map_err(|e| e.to_string())?;
        // The viewport's targets shared the pool with this render.
        self.preview.needs_render = true;
        Ok(rendered)
    }

    /// The viewport picture as RGBA8 (tests, screenshots).
    /// The viewer's picture (and B's) zoomed to `window` (texture coordinates) at `pixels`
    /// screen pixels, drawn from the targets themselves by the viewer pass with
    /// nearest-neighbour texels and shown 1:1 by egui (whose own sampling would blend them).
    pub(super) fn zoomed_pictures(
        &mut self,
        pixels: (u32, u32),
        window: egui::Rect,
    ) -> (Option<egui::TextureId>, Option<egui::TextureId>) {
        let bits = [window.min.x, window.min.y, window.max.x, window.max.y].map(f32::to_bits);
        let key = (self.preview.display_generation, pixels, bits);
        if self.preview.zoom_key != Some(key) {
            self.preview.zoom_key = Some(key);
            let a = self
                .viewed_texture()
                .map(|(t, f)| (t, f, self.preview.view));
            let b = self
                .preview
                .compare
                .as_ref()
                .and_then(|c| match &c.against {
                    super::compare::Against::Target(r) => {
                        let (t, f) = self.target_texture(r)?;
                        let view = self.preview.views.get(&r.to_string()).copied().or_else(|| {
                            self.socket_type(r)
                                .map(|ty| ViewSettings::for_socket(ty, &r.socket))
                        });
                        Some((t, f, view.unwrap_or_default()))
                    }
                    super::compare::Against::Snapshot { .. } => c.snapshot.clone(),
                });
            let device = self.renderer.ctx.device.clone();
            let mut encoder = device.create_command_encoder(&Default::default());
            let preview = &mut self.preview;
            let mut renderer = preview.egui_renderer.write();
            for (source, target) in [(a, &mut preview.zoomed), (b, &mut preview.zoomed_b)] {
                let Some((texture, format, view)) = source else {
                    continue;
                };
                preview.viewer_gpu.draw_window(
                    &device,
                    &mut renderer,
                    &mut encoder,
                    &texture.create_view(&Default::default()),
                    format,
                    target,
                    pixels,
                    &view,
                    window,
                );
            }
            drop(renderer);
            self.renderer.ctx.queue.submit([encoder.finish()]);
        }
        let b = self
            .preview
            .compare
            .as_ref()
            .and_then(|c| c.display.as_ref())
            .and(self.preview.zoomed_b.as_ref());
        (self.preview.zoomed.as_ref().map(|d| d.id), b.map(|d| d.id))
    }

    /// A node's thumbnail as shown (RGBA8, sRGB), if it has one.
    pub fn thumbnail_image(&self, node: &str) -> Option<image::RgbaImage> {
        let d = self.preview.thumbs.get(node)?;
        viewer::read_display(&self.renderer.ctx, d).ok()
    }

    /// The zoomed viewer picture as last drawn (RGBA8, sRGB), if the viewer is zoomed in.
    pub fn zoomed_image(&self) -> Option<image::RgbaImage> {
        let d = self.preview.zoomed.as_ref()?;
        viewer::read_display(&self.renderer.ctx, d).ok()
    }

    /// B of the A/B compare as shown (RGBA8, sRGB), if there is one.
    pub fn compare_image(&self) -> Option<image::RgbaImage> {
        let d = self.preview.compare.as_ref()?.display.as_ref()?;
        viewer::read_display(&self.renderer.ctx, d).ok()
    }

    pub fn viewport_image(&self) -> Option<image::RgbaImage> {
        let d = self.preview.main_display.as_ref()?;
        viewer::read_display(&self.renderer.ctx, d).ok()
    }
}
