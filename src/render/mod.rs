//! The library's front door for rendering: compile a graph for a request, load what the plan
//! needs (scene, images), execute it and read the result back. The CLI, tests and the editor
//! all go through here, so they render the same thing.

use crate::compile::{self, CompileErrors, PassOp, Plan, Request, Tier};
use crate::gpu::{Context, Executor, FrameInputs, FrameStats, GpuError, TargetImage, Timing};
use crate::graph::SocketRef;
use crate::project::{LoadedGraph, Project};
use crate::registry::SocketType;
use crate::scene::{
    self,
    gpu::{SceneFrame, SceneGpu, ScenePipelines},
};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

mod scenes;

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error("{graph}: {errors}")]
    Compile {
        graph: String,
        errors: CompileErrors,
    },
    #[error(transparent)]
    Scene(#[from] scene::SceneError),
    #[error(transparent)]
    Gpu(#[from] GpuError),
    /// The compiled plan has no output to read back.
    #[error("the plan produces no output")]
    NoOutput,
    #[error("{scene}: the GPU refused the scene's buffers or textures: {why}")]
    SceneRefused { scene: String, why: String },
    #[error(
        "{graph}: the graph renders a scene but names none; set `scene` in the graph or pass --scene"
    )]
    NoScene { graph: String },
    #[error("{graph}: node `{node}`: parameter `path` names no image file")]
    NoImagePath { graph: String, node: String },
    #[error("{graph}: node `{node}`: image path {source}")]
    ImagePath {
        graph: String,
        node: String,
        source: Box<crate::files::PathError>,
    },
    #[error("node `{node}`: {source}")]
    Image {
        node: String,
        source: Box<crate::image_io::ImageError>,
    },
    #[error("{graph}: node `{node}`: parameter `{param}`: {source}")]
    FileTexturePath {
        graph: String,
        node: String,
        param: String,
        source: Box<crate::files::PathError>,
    },
    #[error("{graph}: node `{node}`: parameter `{param}`: {source}")]
    FileTexture {
        graph: String,
        node: String,
        param: String,
        source: Box<crate::image_io::ImageError>,
    },
}

/// What to render, beyond the graph itself.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderRequest {
    pub width: u32,
    pub height: u32,
    pub tier: Tier,
    /// Any socket of any node; `None`: the graph's output.
    pub target: Option<SocketRef>,
    /// Overrides the graph's own scene.
    pub scene: Option<PathBuf>,
    pub exposed: std::collections::BTreeMap<String, crate::graph::ParamValue>,
    pub timing: Timing,
    /// Replaces the scene's camera (the editor's orbit camera); `None`: the file's camera.
    pub camera: Option<scene::Camera>,
    /// Scene time in seconds: the pose of a glTF animation (`frame / fps` for a sequence).
    pub time: f32,
    /// Seconds between frames (`1 / fps`): the scene's `motion` target is the motion from
    /// `time - frame_interval` to `time`.
    pub frame_interval: f32,
}

/// One frame at 24 fps, the frame rate `render --frames` defaults to.
pub const DEFAULT_FRAME_INTERVAL: f32 = 1.0 / 24.0;

impl Default for RenderRequest {
    fn default() -> Self {
        RenderRequest {
            width: 1280,
            height: 720,
            tier: Tier::Final,
            target: None,
            scene: None,
            exposed: Default::default(),
            timing: Timing::Off,
            camera: None,
            time: 0.0,
            frame_interval: DEFAULT_FRAME_INTERVAL,
        }
    }
}

impl RenderRequest {
    pub fn compile_request(&self) -> Request {
        Request {
            outputs: self.target.iter().cloned().collect(),
            tier: self.tier,
            width: self.width,
            height: self.height,
            exposed: self.exposed.clone(),
        }
    }
}

/// A rendered target.
#[derive(Debug, Clone)]
pub struct Rendered {
    pub image: TargetImage,
    pub socket_type: SocketType,
    pub plan: Plan,
    pub stats: FrameStats,
}

struct CachedScene {
    /// Modification times of the glTF file and of its art-direction sidecar.
    modified: (Option<SystemTime>, Option<SystemTime>),
    /// The file as imported, before art direction, and the scene as uploaded (with it).
    base: scene::Scene,
    applied: scene::Scene,
    art: scene::art::SceneArt,
    /// The override generation `art` came from (`None`: the sidecar file).
    art_generation: Option<u64>,
    gpu: SceneGpu,
    /// The camera the scene file gave (or that frames it), restored when a request has none.
    camera: scene::Camera,
    /// The visible depth last computed, with the view it was computed for.
    visible: Option<(ViewKey, Result<scene::view::VisibleDepth, String>)>,
}

/// What the visible depth of an uploaded scene depends on besides the scene itself: the
/// camera, the picture's aspect and the scene time.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ViewKey {
    camera: scene::Camera,
    aspect: f32,
    time: f32,
}

impl CachedScene {
    /// The eye depths of the surfaces the current camera sees at `time` (cached per view: the
    /// editor asks every frame).
    fn visible_depth(
        &mut self,
        time: f32,
        aspect: f32,
    ) -> Result<scene::view::VisibleDepth, String> {
        let key = ViewKey {
            camera: self.gpu.camera,
            aspect,
            time,
        };
        if let Some((k, d)) = &self.visible
            && *k == key
        {
            return d.clone();
        }
        let d = visible_depth_of(&self.applied, &key.camera, time, aspect);
        self.visible = Some((key, d.clone()));
        d
    }
}

/// The eye depths of what `camera` sees of `scene` at `time`, or why there are none.
fn visible_depth_of(
    scene: &scene::Scene,
    camera: &scene::Camera,
    time: f32,
    aspect: f32,
) -> Result<scene::view::VisibleDepth, String> {
    let worlds = scene.rig.mesh_worlds(&scene.meshes, time);
    scene::view::visible_depth(scene, &worlds, camera, aspect)
        .ok_or_else(|| "no surface of the scene is in view".to_string())
}

/// Resolves a plan's scene-relative parameters without a GPU: for the graph's scene (or
/// `scene`) seen by its own camera at `time`, as a render without an editor camera sees it.
/// What `atelier check --plan` prints; a scene that does not load leaves the nodes' values
/// and says why.
pub fn resolve_scene_on_cpu(graph: &LoadedGraph, scene: Option<&Path>, time: f32, plan: &mut Plan) {
    if !plan.needs_visible_depth() {
        return;
    }
    let renders_scene = plan
        .passes
        .iter()
        .any(|p| matches!(p.op, PassOp::Scene { .. }));
    let path = scene.map(Path::to_path_buf).or_else(|| graph.scene_path());
    let depth = match (renders_scene, path) {
        (false, _) => Err("the plan renders no scene".to_string()),
        (true, None) => Err("the graph names no scene".to_string()),
        (true, Some(path)) => match scene::load(&path) {
            Ok(s) => {
                let aspect = plan.width as f32 / plan.height.max(1) as f32;
                visible_depth_of(&s, &scene::view::camera_at(&s, time), time, aspect)
            }
            Err(e) => Err(format!("the scene does not load ({e})")),
        },
    };
    plan.resolve_scene(depth);
}

/// A GPU context with its caches (pipelines, textures, uploaded scenes), reused across frames.
pub struct Renderer {
    pub(crate) ctx: Context,
    /// Device losses this renderer recovered from (each: why), for front ends to show.
    pub recoveries: Vec<String>,
    /// Warnings of the scenes loaded so far (unknown material keys, …), for front ends to show.
    pub warnings: Vec<String>,
    pub(crate) executor: Executor,
    /// The scene pass's pipelines, shared by every scene this renderer uploads.
    scene_pipelines: ScenePipelines,
    /// Scenes uploaded so far (each is buffers, textures and bind groups).
    scene_uploads: u64,
    scenes: HashMap<PathBuf, CachedScene>,
    /// Art direction that replaces a scene's sidecar (the editor's unsaved edits), with the
    /// generation it was set at, so a render compares a number, not the paint.
    art_overrides: HashMap<PathBuf, (u64, scene::art::SceneArt)>,
    art_generation: u64,
    images: HashMap<ImageKey, (Option<SystemTime>, TargetImage)>,
    /// The pass cache's memory budget in bytes (`None`: no pass cache).
    pass_cache: Option<u64>,
    /// The glTF animation that plays, by index or name (`None`: the first).
    animation: Option<String>,
}

/// The pass cache's default budget: plans whose targets fit it each keep their own texture.
/// The style graphs at 1920x1080 take 0.37 to 0.65 GB that way (`atelier check --plan`,
/// "without reuse"); a 4k oil graph does not fit and stays pooled.
pub const PASS_CACHE_BUDGET: u64 = 1 << 30;

/// A decoded image's cache key: its path and the size it was decoded at (0x0: its own).
type ImageKey = (PathBuf, u32, u32);

/// A file texture's (node, parameter).
type FileTexture = (String, String);

fn modified(path: &Path) -> Option<SystemTime> {
    std::fs::metadata(path).and_then(|m| m.modified()).ok()
}

impl Renderer {
    /// The camera and bounds of a scene this renderer has uploaded (the file's camera, not a
    /// request's): where an orbit camera starts. `None` until a render has loaded the scene.
    pub fn scene_camera(&self, path: &Path) -> Option<(scene::Camera, (glam::Vec3, glam::Vec3))> {
        self.scenes
            .get(path)
            .map(|cached| (cached.camera, cached.gpu.bounds()))
    }

    /// Renders the scene at `path` with this art direction instead of its sidecar file (`None`:
    /// the sidecar again). Painted values and material parameters update the uploaded scene
    /// in place on the next render.
    pub fn set_scene_art(&mut self, path: &Path, art: Option<&scene::art::SceneArt>) {
        match art {
            Some(a) => {
                if self
                    .art_overrides
                    .get(path)
                    .is_none_or(|(_, held)| held != a)
                {
                    self.art_generation += 1;
                    self.art_overrides
                        .insert(path.to_path_buf(), (self.art_generation, a.clone()));
                }
            }
            None => {
                if self.art_overrides.remove(path).is_some() {
                    self.scenes.remove(path);
                }
            }
        }
    }

    /// The scene as the last render saw it (the file with its art direction), for front ends
    /// that pick on or edit it.
    pub fn scene(&self, path: &Path) -> Option<&scene::Scene> {
        self.scenes.get(path).map(|c| &c.applied)
    }

    /// The camera the last render of a scene used (the file's camera at the request's time,
    /// or the request's own).
    pub fn last_camera(&self, path: &Path) -> Option<scene::Camera> {
        self.scenes.get(path).map(|c| c.gpu.camera)
    }

    /// The scene file as imported, without art direction.
    pub fn scene_base(&self, path: &Path) -> Option<&scene::Scene> {
        self.scenes.get(path).map(|c| &c.base)
    }

    /// The length of an uploaded scene's animation in seconds (`None`: not uploaded yet;
    /// `Some(0.0)`: not animated).
    pub fn scene_duration(&self, path: &Path) -> Option<f32> {
        self.scenes.get(path).map(|cached| {
            if cached.gpu.is_animated() {
                cached.gpu.duration()
            } else {
                0.0
            }
        })
    }

    /// GPU objects created so far by the executor, the scene pipelines and scene uploads:
    /// rendering the same plan again adds none (see docs/design-notes.md, "Prepare").
    pub fn gpu_objects_created(&self) -> u64 {
        self.executor.objects_created()
            + self.scene_pipelines.objects_created()
            + self.scene_uploads
    }

    /// The device this renderer renders on.
    pub fn context(&self) -> &Context {
        &self.ctx
    }

    /// Reads a resource of the plan last executed back to the CPU (any target, not only the
    /// plan's outputs).
    pub fn read_resource(&self, plan: &Plan, resource: usize) -> Result<TargetImage, GpuError> {
        self.executor.read(&self.ctx, plan, resource)
    }

    pub fn new_headless() -> Result<Renderer, GpuError> {
        Ok(Renderer::with_context(Context::new_headless()?))
    }

    pub fn with_context(ctx: Context) -> Renderer {
        let executor = Executor::new(&ctx);
        let scene_pipelines = ScenePipelines::new(&ctx);
        Renderer {
            ctx,
            recoveries: Vec::new(),
            warnings: Vec::new(),
            executor,
            scene_pipelines,
            scene_uploads: 0,
            scenes: HashMap::new(),
            art_overrides: HashMap::new(),
            animation: None,
            art_generation: 0,
            images: HashMap::new(),
            pass_cache: None,
        }
    }

    /// Keeps what passes wrote between renders and re-runs only the passes whose inputs,
    /// parameters, scene or size changed (`None`: every render runs every pass). A plan whose
    /// targets fit `budget` bytes gets a texture per target ([`Plan::keep_targets`]), so an
    /// edit re-runs only what is downstream of it; a larger plan stays pooled and keeps only
    /// the targets no later pass overwrote. For interactive and sequence rendering; a
    /// benchmark of whole frames leaves it off.
    pub fn set_pass_cache(&mut self, budget: Option<u64>) {
        self.pass_cache = budget;
        self.executor.set_pass_cache(budget.is_some());
    }

    /// Drops uploaded scenes and images so the next render reads them from disk again
    /// (hot reload of assets; a scene's textures are separate files its cache cannot see).
    pub fn invalidate_assets(&mut self) {
        self.scenes.clear();
        self.images.clear();
    }

    pub fn compile(
        &self,
        project: &Project,
        graph: &LoadedGraph,
        request: &RenderRequest,
    ) -> Result<Plan, RenderError> {
        compile::compile_with(
            &graph.graph,
            &project.registry,
            &project.groups,
            &request.compile_request(),
        )
        .map_err(|errors| RenderError::Compile {
            graph: graph.path.display().to_string(),
            errors,
        })
    }

    /// After a device loss, opens a new device on the first adapter and drops every cache
    /// built on the old one.
    fn recover_if_lost(&mut self) -> Result<(), RenderError> {
        if let Some(why) = self.ctx.lost() {
            let ctx = Context::new_headless()?;
            self.executor = Executor::new(&ctx);
            self.executor.set_pass_cache(self.pass_cache.is_some());
            self.scene_pipelines = ScenePipelines::new(&ctx);
            self.ctx = ctx;
            self.scenes.clear();
            self.images.clear();
            self.recoveries.push(format!(
                "the GPU device was lost ({why}); recreated it on {}",
                self.ctx.adapter_name()
            ));
        }
        Ok(())
    }

    /// Compiles, executes and reads back the first requested output.
    pub fn render(
        &mut self,
        project: &Project,
        graph: &LoadedGraph,
        request: &RenderRequest,
    ) -> Result<Rendered, RenderError> {
        self.recover_if_lost()?;
        let limit = self.ctx.max_texture_side();
        if request.width > limit || request.height > limit {
            return Err(GpuError::TooLarge {
                width: request.width,
                height: request.height,
                limit,
                adapter: self.ctx.adapter_name(),
            }
            .into());
        }
        let mut plan = self.compile(project, graph, request)?;
        let stats = self.execute_resolving(project, graph, request, &mut plan)?;
        let output = plan.outputs.first().ok_or(RenderError::NoOutput)?;
        let mut image = self.executor.read(&self.ctx, &plan, output.resource)?;
        // A target of a node that a tier runs at a lower resolution comes back at the size
        // asked for (bilinear), like the graph's output.
        if (image.width, image.height) != (request.width, request.height) {
            image = image.resized(request.width, request.height);
        }
        let socket_type = plan.resources[output.resource].socket_type;
        Ok(Rendered {
            image,
            socket_type,
            plan,
            stats,
        })
    }

    /// Every output socket of every node the request runs, read back at the request size:
    /// the layers of `render --all-targets`, from which a compositor can rebuild the style.
    /// Internal targets (the half-way result of a separable filter) are not included.
    pub fn render_all_targets(
        &mut self,
        project: &Project,
        graph: &LoadedGraph,
        request: &RenderRequest,
    ) -> Result<Vec<crate::image_io::NamedTarget>, RenderError> {
        let base = self.compile(project, graph, request)?;
        let mut outputs = Vec::new();
        let mut seen = std::collections::BTreeSet::new();
        for pass in &base.passes {
            if !seen.insert(pass.node.clone()) {
                continue;
            }
            if let Some(kind) = project.registry.get(&pass.kind) {
                for s in &kind.desc.outputs {
                    outputs.push(SocketRef::new(pass.node.clone(), s.name.clone()));
                }
            }
        }
        let asked = crate::compile::Request {
            outputs,
            ..request.compile_request()
        };
        let plan = compile::compile_with(&graph.graph, &project.registry, &project.groups, &asked)
            .map_err(|errors| RenderError::Compile {
                graph: graph.path.display().to_string(),
                errors,
            })?;
        self.execute(project, graph, request, &plan)?;
        let mut targets = Vec::new();
        for out in &plan.outputs {
            let mut image = self.executor.read(&self.ctx, &plan, out.resource)?;
            if (image.width, image.height) != (request.width, request.height) {
                image = image.resized(request.width, request.height);
            }
            targets.push(crate::image_io::NamedTarget {
                name: out.socket.clone(),
                socket_type: plan.resources[out.resource].socket_type,
                image,
            });
        }
        Ok(targets)
    }

    fn upload_scene(&mut self, path: &Path, cpu: &scene::Scene) -> Result<SceneGpu, RenderError> {
        self.scene_uploads += 1;
        let (gpu, err) = crate::gpu::scoped(&self.ctx, || {
            SceneGpu::upload(&self.ctx, cpu, &self.scene_pipelines)
        });
        let gpu = gpu?;
        if let Some(why) = err {
            return Err(RenderError::SceneRefused {
                scene: path.display().to_string(),
                why,
            });
        }
        Ok(gpu)
    }

    /// Executes a compiled plan (loading the scene and images it needs), with its
    /// scene-relative parameters resolved for this request's scene and camera.
    pub fn execute(
        &mut self,
        project: &Project,
        graph: &LoadedGraph,
        request: &RenderRequest,
        plan: &Plan,
    ) -> Result<FrameStats, RenderError> {
        // The caller reads the targets with its own plan: its textures stay as they are.
        let mut resolved = plan.clone();
        self.execute_frames(project, graph, request, &mut resolved, 1)
    }

    /// Decodes the images of `image` nodes (resolved against the graph's folder) at their
    /// output size; the cache keys of each node's image.
    fn load_images(
        &mut self,
        graph: &LoadedGraph,
        plan: &Plan,
    ) -> Result<Vec<(String, ImageKey)>, RenderError> {
        // Images of `image` nodes, resolved against the graph's folder.
        let mut image_keys = Vec::new();
        for pass in plan.passes.iter().filter(|p| matches!(p.op, PassOp::Image)) {
            let Some(w) = pass.writes.first() else {
                continue;
            };
            let res = &plan.resources[w.resource];
            let rel = match pass.params.get("path") {
                Some(crate::graph::ParamValue::Text(t)) if !t.is_empty() => t.clone(),
                _ => {
                    return Err(RenderError::NoImagePath {
                        graph: graph.path.display().to_string(),
                        node: pass.node.clone(),
                    });
                }
            };
            let path = crate::files::contained_path(graph.folder(), &rel).map_err(|source| {
                RenderError::ImagePath {
                    graph: graph.path.display().to_string(),
                    node: pass.node.clone(),
                    source: Box::new(source),
                }
            })?;
            let key = (path.clone(), res.width, res.height);
            let stamp = modified(&path);
            let fresh =
                !matches!(self.images.get(&key), Some((m, _)) if *m == stamp && stamp.is_some());
            if fresh {
                let img = crate::image_io::read_linear(&path, res.width, res.height).map_err(
                    |source| RenderError::Image {
                        node: pass.node.clone(),
                        source: Box::new(source),
                    },
                )?;
                self.images.insert(key.clone(), (stamp, img));
            }
            image_keys.push((pass.node.clone(), key));
        }
        Ok(image_keys)
    }

    /// Decodes the file textures of shader kinds; the cache keys by (node, parameter).
    fn load_file_textures(
        &mut self,
        project: &Project,
        graph: &LoadedGraph,
        plan: &Plan,
    ) -> Result<Vec<(FileTexture, ImageKey)>, RenderError> {
        // File textures of shader kinds (`Text` parameters bound as textures), at their own
        // size; an empty path binds nothing and the shader sees a 1x1 zero texture.
        let mut file_keys = Vec::new();
        for pass in &plan.passes {
            let PassOp::Shader { pass_index, .. } = &pass.op else {
                continue;
            };
            let Some(reflected) = project
                .registry
                .get(&pass.kind)
                .and_then(|k| k.shader.as_ref())
                .and_then(|s| s.reflection.passes.get(*pass_index))
            else {
                continue;
            };
            for b in &reflected.bindings {
                let crate::registry::BindingKind::File(param) = &b.kind else {
                    continue;
                };
                let rel = match pass.params.get(param) {
                    Some(crate::graph::ParamValue::Text(t)) if !t.is_empty() => t.clone(),
                    _ => continue,
                };
                let path = crate::files::path_beside(graph.folder(), &rel, &project.root).map_err(
                    |source| RenderError::FileTexturePath {
                        graph: graph.path.display().to_string(),
                        node: pass.node.clone(),
                        param: param.clone(),
                        source: Box::new(source),
                    },
                )?;
                let key = (path.clone(), 0, 0);
                let stamp = modified(&path);
                let fresh = !matches!(self.images.get(&key), Some((m, _)) if *m == stamp && stamp.is_some());
                if fresh {
                    let img = crate::image_io::read_data(&path).map_err(|source| {
                        RenderError::FileTexture {
                            graph: graph.path.display().to_string(),
                            node: pass.node.clone(),
                            param: param.clone(),
                            source: Box::new(source),
                        }
                    })?;
                    self.images.insert(key.clone(), (stamp, img));
                }
                file_keys.push(((pass.node.clone(), param.clone()), key));
            }
        }
        Ok(file_keys)
    }

    /// [`Renderer::execute`], leaving in `plan` the scene-relative values it used (for front
    /// ends that show them).
    pub fn execute_resolving(
        &mut self,
        project: &Project,
        graph: &LoadedGraph,
        request: &RenderRequest,
        plan: &mut Plan,
    ) -> Result<FrameStats, RenderError> {
        if let Some(budget) = self.pass_cache
            && !plan.targets_kept
            && plan.memory_bytes_without_reuse <= budget
        {
            plan.keep_targets();
        }
        self.execute_frames(project, graph, request, plan, 1)
    }

    /// Throughput: `frames` frames of the plan recorded and submitted back to back, with one
    /// wait at the end, so the GPU always has work queued. The stats' `total_ms` is the wall
    /// time of all of them (frames per second = frames / total); their `encode_ms` the CPU
    /// time of the last one's recording.
    pub fn execute_in_flight(
        &mut self,
        project: &Project,
        graph: &LoadedGraph,
        request: &RenderRequest,
        plan: &Plan,
        frames: usize,
    ) -> Result<FrameStats, RenderError> {
        let mut resolved = plan.clone();
        self.execute_frames(project, graph, request, &mut resolved, frames.max(1))
    }

    fn execute_frames(
        &mut self,
        project: &Project,
        graph: &LoadedGraph,
        request: &RenderRequest,
        plan: &mut Plan,
        frames: usize,
    ) -> Result<FrameStats, RenderError> {
        self.recover_if_lost()?;
        let scene_key = self.load_scene_of(graph, request, plan)?;
        if plan.needs_visible_depth() {
            let aspect = plan.width as f32 / plan.height.max(1) as f32;
            let depth = match scene_key.as_ref().and_then(|k| self.scenes.get_mut(k)) {
                Some(cached) => cached.visible_depth(request.time, aspect),
                None => Err("the plan renders no scene".to_string()),
            };
            plan.resolve_scene(depth);
        }
        let plan: &Plan = plan;
        let image_keys = self.load_images(graph, plan)?;
        let file_keys = self.load_file_textures(project, graph, plan)?;
        let mut frame = match &scene_key {
            Some(k) => self.scenes.get_mut(k).map(|c| SceneFrame {
                pipelines: &mut self.scene_pipelines,
                scene: &mut c.gpu,
            }),
            None => None,
        };
        let mut inputs = FrameInputs {
            scene: frame.as_mut().map(|f| f as &mut dyn crate::gpu::ScenePass),
            images: HashMap::new(),
            files: HashMap::new(),
        };
        for (id, key) in &file_keys {
            if let Some((_, img)) = self.images.get(key) {
                inputs.files.insert(id.clone(), img);
            }
        }
        for (node, key) in &image_keys {
            if let Some((_, img)) = self.images.get(key) {
                inputs.images.insert(node.clone(), img);
            }
        }
        self.executor
            .prepare(&self.ctx, &project.registry, plan, &mut inputs)?;
        let stats = if frames > 1 {
            self.executor
                .run_in_flight(&self.ctx, plan, &mut inputs, frames)?
        } else {
            self.executor
                .run(&self.ctx, plan, &mut inputs, request.timing)?
        };
        Ok(stats)
    }
}
