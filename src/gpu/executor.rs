//! Executes a plan: one command encoder per frame (or per pass when timing on the CPU).

use super::cache::PassCache;
use super::context::{Context, GpuError};
use super::pipelines::{FrameUniform, PipelineCache};
use super::pool::TexturePool;
use super::prepare::{
    PreparedOp, PreparedPlan, Source, file_key, prepare_passes, same_shape, uniform_bytes,
};
use super::readback::{TargetImage, read_texture};
use super::record::{bind_group, read_timestamps, record_shader, resolve_timestamps};
use crate::compile::{PassOp, Plan};
use crate::registry::{KindShader, ParamValue, Registry, TargetFormat, Tier};
use std::collections::{BTreeMap, HashMap};
use std::time::Instant;
use wgpu::util::DeviceExt;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Timing {
    /// No per-pass timing (one submission per frame).
    #[default]
    Off,
    /// Submit and wait after every pass; wall-clock time per pass.
    Cpu,
    /// GPU timestamps where the adapter has them, else [`Timing::Cpu`].
    Gpu,
}

#[derive(Debug, Clone, PartialEq)]
pub struct PassTiming {
    pub label: String,
    pub cpu_ms: Option<f64>,
    pub gpu_ms: Option<f64>,
    /// Skipped by the pass cache: its targets still held what it would write.
    pub cached: bool,
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct FrameStats {
    pub passes: Vec<PassTiming>,
    /// Wall-clock time of the whole frame including the final wait.
    pub total_ms: f64,
    /// CPU time to record the frame's commands and submit them (no waiting): what a GPU
    /// faster than the CPU would wait on.
    pub encode_ms: f64,
    /// The recording part of `encode_ms`, up to the submission: what Atelier and wgpu spend
    /// per frame. The rest is the driver's submit, which on a CPU adapter shares the cores with
    /// the rasterizer threads the submission wakes.
    pub record_ms: f64,
}

/// A colour target of the scene pass: its view, format and clear value.
pub type SceneTarget<'a> = Option<(&'a wgpu::TextureView, TargetFormat, [f64; 4])>;

/// What a scene pass of a plan is, for [`ScenePass::prepare`].
pub struct ScenePassShape<'a> {
    /// The entry point (surface or control outputs).
    pub entry: &'a str,
    /// The formats of the targets it writes, by output location.
    pub writes: &'a [Option<TargetFormat>],
    /// The how-many-th scene pass of the plan it is (its frame uniform).
    pub ordinal: usize,
    /// Its targets' size.
    pub size: (u32, u32),
    pub tier: Tier,
}

/// The scene's rasterization as the executor records it. The scene layer implements it, so
/// the runtime knows nothing of meshes and materials.
pub trait ScenePass {
    /// The value an output of the scene pass is cleared to (the background, the far plane).
    fn clear_value(&self, output: &str, params: &BTreeMap<String, ParamValue>) -> [f64; 4];

    /// Builds what a scene pass of a plan needs to record (see [`ScenePassShape`]):
    /// pipelines and frame uniform.
    fn prepare(
        &mut self,
        ctx: &Context,
        shader: &KindShader,
        pass: &ScenePassShape<'_>,
    ) -> Result<(), GpuError>;

    /// A key of everything the pass `entry` at `size` draws besides its targets' formats
    /// (camera, lights, poses, materials, parameters): equal keys, equal pixels.
    fn content_key(
        &self,
        entry: &str,
        size: (u32, u32),
        params: &BTreeMap<String, ParamValue>,
    ) -> u64;

    /// Records the pass `entry` of the scene shader into `encoder`, with what `prepare` built.
    #[allow(clippy::too_many_arguments)]
    fn record(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        shader: &KindShader,
        entry: &str,
        ordinal: usize,
        targets: &[SceneTarget<'_>],
        zbuffer: &wgpu::TextureView,
        size: (u32, u32),
        params: &BTreeMap<String, ParamValue>,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) -> Result<(), GpuError>;
}

/// What a frame needs besides the plan: the uploaded scene and decoded images per node.
#[derive(Default)]
pub struct FrameInputs<'a> {
    pub scene: Option<&'a mut dyn ScenePass>,
    /// node id → linear RGBA image at the node's output size.
    pub images: HashMap<String, &'a TargetImage>,
    /// (node id, parameter) → file texture at its own size (see [`BindingKind::File`]).
    pub files: HashMap<(String, String), &'a TargetImage>,
}

pub(super) fn view_of<'p>(
    pool: &'p TexturePool,
    plan: &Plan,
    resource: usize,
) -> Result<&'p wgpu::TextureView, GpuError> {
    let slot = plan.resources[resource].slot;
    pool.get(slot)
        .map(|t| &t.view)
        .ok_or_else(|| GpuError::Other(format!("no texture for slot {slot}")))
}

/// A decoded image on the GPU (an `image` node's file or a file texture), re-uploaded only when
/// its contents change.
pub(super) struct Staged {
    pub(super) hash: u64,
    texture: wgpu::Texture,
    pub(super) view: wgpu::TextureView,
}

/// Runs plans: [`Executor::prepare`] builds what a plan needs (pipelines, uniforms, bind
/// groups, staged images), [`Executor::run`] records and submits it, creating nothing.
pub struct Executor {
    pipelines: PipelineCache,
    pool: TexturePool,
    image_staging: HashMap<String, Staged>,
    /// Counts re-uploads of staged images (bind groups that read one are rebuilt).
    staging_generation: u64,
    prepared: Option<PreparedPlan>,
    /// Uniform buffers and bind groups created so far.
    created: u64,
    /// Skips passes whose targets still hold what they would write (`None`: off).
    cache: Option<PassCache>,
}

impl Executor {
    pub fn new(ctx: &Context) -> Executor {
        Executor {
            pipelines: PipelineCache::new(ctx),
            pool: TexturePool::default(),
            image_staging: HashMap::new(),
            staging_generation: 0,
            prepared: None,
            created: 0,
            cache: None,
        }
    }

    /// The render targets of the last prepared plan.
    pub fn pool(&self) -> &TexturePool {
        &self.pool
    }

    /// Drops the pipelines of a kind whose shader changed (hot reload); the next prepare
    /// builds them again.
    pub fn forget_kind(&mut self, kind: &str) {
        self.pipelines.forget_kind(kind);
        self.prepared = None;
        self.forget_cached();
    }

    /// Turns the pass cache on or off (see `gpu::cache`): with it, rendering a prepared plan
    /// again records only the passes whose inputs, parameters, scene or size changed.
    pub fn set_pass_cache(&mut self, on: bool) {
        self.cache = on.then(PassCache::default);
    }

    fn forget_cached(&mut self) {
        if let Some(c) = self.cache.as_mut() {
            c.forget();
        }
    }

    /// How many GPU objects (textures, buffers, bind groups, pipelines) the executor has
    /// created so far; rendering a prepared plan again adds none (tests count them).
    pub fn objects_created(&self) -> u64 {
        self.created + self.pool.generation() + self.staging_generation + self.pipelines.built()
    }

    /// The prepare stage: checks the plan's sizes against the adapter, sizes the pool, stages
    /// images and file textures, builds (or reuses) pipelines, the plan's uniform buffer and
    /// bind groups, and the scene pass's pipelines. A plan that differs from the last one only
    /// in parameter values reuses everything and rewrites the uniform bytes that changed.
    pub fn prepare(
        &mut self,
        ctx: &Context,
        registry: &Registry,
        plan: &Plan,
        inputs: &mut FrameInputs,
    ) -> Result<(), GpuError> {
        let limit = ctx.max_texture_side();
        if let Some(big) = plan
            .slots
            .iter()
            .find(|s| s.width > limit || s.height > limit)
        {
            return Err(GpuError::TooLarge {
                width: big.width,
                height: big.height,
                limit,
                adapter: ctx.adapter_name(),
            });
        }
        let _ = ctx.take_uncaptured();
        let (result, scope_err) = super::pipelines::scoped(ctx, || {
            self.pool
                .prepare(&ctx.device, &plan.slots)
                .map_err(|f| GpuError::Validation(super::pool::describe_slot_failure(plan, &f)))?;
            self.prepare_inside_scope(ctx, registry, plan, inputs)
        });
        if result.is_err() {
            self.prepared = None;
            self.forget_cached();
        }
        result?;
        if let Some(e) = scope_err {
            self.prepared = None;
            self.forget_cached();
            return Err(GpuError::Validation(e));
        }
        Ok(())
    }

    fn prepare_inside_scope(
        &mut self,
        ctx: &Context,
        registry: &Registry,
        plan: &Plan,
        inputs: &mut FrameInputs,
    ) -> Result<(), GpuError> {
        for pass in &plan.passes {
            if pass.op == PassOp::Image {
                let image = inputs.images.get(&pass.node).ok_or_else(|| {
                    GpuError::Other(format!("node `{}`: its image was not loaded", pass.node))
                })?;
                self.staging_for(ctx, &pass.node, image)?;
            }
        }
        let files: Vec<(String, &TargetImage)> = inputs
            .files
            .iter()
            .map(|((node, param), image)| (file_key(node, param), *image))
            .collect();
        for (key, image) in files {
            self.staging_for(ctx, &key, image)?;
        }
        let hashes = shader_hashes(registry, plan);
        let reuse = self
            .prepared
            .as_ref()
            .is_some_and(|p| p.shader_hashes == hashes && same_shape(&p.plan, plan));
        if !reuse {
            self.prepared = None;
            let (passes, size) = prepare_passes(ctx, &mut self.pipelines, registry, plan)?;
            self.created += u64::from(size > 0);
            let uniform = (size > 0).then(|| {
                ctx.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("plan uniforms"),
                    size,
                    usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            });
            self.prepared = Some(PreparedPlan {
                plan: plan.clone(),
                passes,
                uniform,
                uniform_bytes: Vec::new(),
                bound_at: None,
                shader_hashes: hashes,
            });
        }
        let Some(prepared) = self.prepared.as_mut() else {
            return Err(GpuError::Other("the plan was not prepared".to_string()));
        };
        if let Some(buffer) = &prepared.uniform {
            let bytes = uniform_bytes(plan, &prepared.passes, buffer.size());
            if bytes != prepared.uniform_bytes {
                ctx.queue.write_buffer(buffer, 0, &bytes);
                prepared.uniform_bytes = bytes;
            }
        }
        self.prepare_scene(ctx, plan, inputs)?;
        self.bind(ctx, plan, inputs)
    }

    /// The scene passes' pipelines and frame uniforms.
    fn prepare_scene(
        &mut self,
        ctx: &Context,
        plan: &Plan,
        inputs: &mut FrameInputs,
    ) -> Result<(), GpuError> {
        let Some(prepared) = self.prepared.as_ref() else {
            return Ok(());
        };
        for (pass, prepared) in plan.passes.iter().zip(&prepared.passes) {
            let PreparedOp::Scene {
                shader,
                entry,
                ordinal,
                locations,
                zbuffer,
            } = &prepared.op
            else {
                continue;
            };
            let scene = inputs.scene.as_deref_mut().ok_or_else(|| {
                GpuError::Other(format!(
                    "node `{}` renders the scene but no scene is loaded (give the graph a `scene` or pass --scene)",
                    pass.node
                ))
            })?;
            let mut writes = vec![None; *locations];
            for w in &pass.writes {
                if let Some(t) = writes.get_mut(w.location as usize) {
                    *t = Some(plan.resources[w.resource].format);
                }
            }
            let z = &plan.resources[*zbuffer];
            scene.prepare(
                ctx,
                shader,
                &ScenePassShape {
                    entry,
                    writes: &writes,
                    ordinal: *ordinal,
                    size: (z.width, z.height),
                    tier: plan.tier,
                },
            )?;
        }
        Ok(())
    }

    /// (Re)builds the bind groups of the prepared passes when the pool's textures or the
    /// staged images they read changed since they were built.
    fn bind(&mut self, ctx: &Context, plan: &Plan, inputs: &FrameInputs) -> Result<(), GpuError> {
        let Some(prepared) = self.prepared.as_mut() else {
            return Ok(());
        };
        // Zero textures for unconnected inputs first: creating one moves the generation.
        for p in &prepared.passes {
            if let PreparedOp::Shader(s) = &p.op {
                for (_, source) in &s.bindings {
                    match source {
                        Source::Texture {
                            resource: None,
                            format,
                        } => {
                            self.pool.zero_view(&ctx.device, &ctx.queue, *format);
                        }
                        Source::File { .. } => {
                            self.pool
                                .zero_view(&ctx.device, &ctx.queue, TargetFormat::Rgba16Float);
                        }
                        _ => {}
                    }
                }
            }
        }
        let mut files: Vec<String> = inputs
            .files
            .keys()
            .map(|(node, param)| file_key(node, param))
            .collect();
        files.sort();
        let at = (self.pool.generation(), self.staging_generation, files);
        if prepared.bound_at.as_ref() == Some(&at) {
            return Ok(());
        }
        for p in prepared.passes.iter_mut() {
            let PreparedOp::Shader(s) = &mut p.op else {
                continue;
            };
            let group = bind_group(
                ctx,
                &self.pool,
                &self.pipelines,
                &self.image_staging,
                &at.2,
                plan,
                prepared.uniform.as_ref(),
                &p.label,
                s,
            )?;
            s.bind_group = Some(group);
            self.created += 1 + u64::from(s.frame.is_some());
            s.frame_group = match (s.frame, &prepared.uniform) {
                (Some(offset), Some(buffer)) => {
                    Some(ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("frame"),
                        layout: &self.pipelines.frame_layout,
                        entries: &[wgpu::BindGroupEntry {
                            binding: 0,
                            resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                                buffer,
                                offset,
                                size: wgpu::BufferSize::new(
                                    std::mem::size_of::<FrameUniform>() as u64
                                ),
                            }),
                        }],
                    }))
                }
                _ => None,
            };
        }
        prepared.bound_at = Some(at);
        Ok(())
    }

    /// Records every pass of the prepared plan and submits it; on return the targets of
    /// `plan.outputs` hold the frame. Creates no GPU object (timing aside: timestamp queries
    /// and their read-back buffers exist only while timing).
    pub fn run(
        &mut self,
        ctx: &Context,
        plan: &Plan,
        inputs: &mut FrameInputs,
        timing: Timing,
    ) -> Result<FrameStats, GpuError> {
        let start = Instant::now();
        let (result, scope_err) =
            super::pipelines::scoped(ctx, || self.record_and_submit(ctx, plan, inputs, timing));
        // A frame that failed leaves its targets in no known state.
        if result.is_err() || scope_err.is_some() {
            self.forget_cached();
        }
        let mut stats = result?;
        if let Some(e) = scope_err {
            return Err(GpuError::Validation(e));
        }
        ctx.wait()?;
        let late = ctx.take_uncaptured();
        if !late.is_empty() {
            self.forget_cached();
            return Err(GpuError::Validation(late.join("; ")));
        }
        stats.total_ms = start.elapsed().as_secs_f64() * 1e3;
        Ok(stats)
    }

    /// `frames` frames of the prepared plan recorded and submitted back to back, then one
    /// wait: the GPU's throughput rather than one frame's latency. Returns the last frame's
    /// stats with `total_ms` the wall time of all of them.
    pub fn run_in_flight(
        &mut self,
        ctx: &Context,
        plan: &Plan,
        inputs: &mut FrameInputs,
        frames: usize,
    ) -> Result<FrameStats, GpuError> {
        let start = Instant::now();
        let (result, scope_err) = super::pipelines::scoped(ctx, || {
            let mut last = FrameStats::default();
            for _ in 0..frames {
                last = self.record_and_submit(ctx, plan, inputs, Timing::Off)?;
            }
            Ok::<FrameStats, GpuError>(last)
        });
        let mut stats = result?;
        if let Some(e) = scope_err {
            return Err(GpuError::Validation(e));
        }
        ctx.wait()?;
        stats.total_ms = start.elapsed().as_secs_f64() * 1e3;
        Ok(stats)
    }

    /// Records the prepared passes into one encoder (one per pass when timing on the CPU) and
    /// submits: the CPU cost a fast GPU waits on.
    pub fn record_and_submit(
        &mut self,
        ctx: &Context,
        plan: &Plan,
        inputs: &mut FrameInputs,
        timing: Timing,
    ) -> Result<FrameStats, GpuError> {
        let prepared = match self.prepared.as_ref() {
            Some(p) if same_shape(&p.plan, plan) && p.bound_at.is_some() => p,
            _ => {
                return Err(GpuError::Other(
                    "internal: the plan was not prepared before it was run".to_string(),
                ));
            }
        };
        let encode_start = Instant::now();
        let gpu_timing = timing == Timing::Gpu && ctx.timestamps && !plan.passes.is_empty();
        let cpu_timing = timing == Timing::Cpu || (timing == Timing::Gpu && !gpu_timing);
        let query = gpu_timing.then(|| {
            ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("pass timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: (plan.passes.len() * 2) as u32,
            })
        });
        let (skip, keys) = match self.cache.as_mut() {
            Some(cache) => {
                cache.plan_frame(plan, prepared, &self.image_staging, inputs, &self.pool)
            }
            None => (vec![false; plan.passes.len()], Vec::new()),
        };
        let mut stats = FrameStats::default();
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        for (index, (pass, p)) in plan.passes.iter().zip(&prepared.passes).enumerate() {
            if skip[index] {
                stats.passes.push(PassTiming {
                    label: p.label.clone(),
                    cpu_ms: None,
                    gpu_ms: None,
                    cached: true,
                });
                continue;
            }
            let t0 = Instant::now();
            let ts = query.as_ref().map(|q| wgpu::RenderPassTimestampWrites {
                query_set: q,
                beginning_of_pass_write_index: Some(2 * index as u32),
                end_of_pass_write_index: Some(2 * index as u32 + 1),
            });
            match &p.op {
                PreparedOp::Shader(s) => {
                    record_shader(&mut encoder, &self.pool, plan, pass, &p.label, s, ts)?
                }
                PreparedOp::Scene {
                    shader,
                    entry,
                    ordinal,
                    locations,
                    zbuffer,
                } => {
                    let scene = inputs.scene.as_deref_mut().ok_or_else(|| {
                        GpuError::Other(format!("node `{}`: no scene is loaded", pass.node))
                    })?;
                    let mut targets = vec![None; *locations];
                    for w in &pass.writes {
                        let clear = scene.clear_value(&w.name, &pass.params);
                        if let Some(t) = targets.get_mut(w.location as usize) {
                            *t = Some((
                                view_of(&self.pool, plan, w.resource)?,
                                plan.resources[w.resource].format,
                                clear,
                            ));
                        }
                    }
                    let res = &plan.resources[*zbuffer];
                    scene.record(
                        ctx,
                        &mut encoder,
                        shader,
                        entry,
                        *ordinal,
                        &targets,
                        view_of(&self.pool, plan, *zbuffer)?,
                        (res.width, res.height),
                        &pass.params,
                        ts,
                    )?;
                }
                PreparedOp::Image => self.record_image(&mut encoder, plan, pass, inputs)?,
            }
            if cpu_timing {
                let finished = std::mem::replace(
                    &mut encoder,
                    ctx.device.create_command_encoder(&Default::default()),
                );
                ctx.queue.submit([finished.finish()]);
                ctx.wait()?;
            }
            stats.passes.push(PassTiming {
                label: p.label.clone(),
                cpu_ms: cpu_timing.then(|| t0.elapsed().as_secs_f64() * 1e3),
                gpu_ms: None,
                cached: false,
            });
            if let Some(cache) = self.cache.as_mut() {
                cache.ran(plan, &self.pool, index, &keys);
            }
        }
        let resolve = query
            .as_ref()
            .map(|q| resolve_timestamps(ctx, &mut encoder, q, plan.passes.len()));
        let commands = encoder.finish();
        stats.record_ms = encode_start.elapsed().as_secs_f64() * 1e3;
        ctx.queue.submit([commands]);
        stats.encode_ms = encode_start.elapsed().as_secs_f64() * 1e3;
        if let Some(read) = resolve {
            read_timestamps(ctx, &read, plan, &mut stats)?;
        }
        Ok(stats)
    }

    /// Copies an `image` node's staged file into its target.
    fn record_image(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        plan: &Plan,
        pass: &crate::compile::PlanPass,
        inputs: &FrameInputs,
    ) -> Result<(), GpuError> {
        let image = inputs.images.get(&pass.node).ok_or_else(|| {
            GpuError::Other(format!("node `{}`: its image was not loaded", pass.node))
        })?;
        let Some(w) = pass.writes.first() else {
            return Ok(());
        };
        let res = &plan.resources[w.resource];
        let staging = self
            .image_staging
            .get(&pass.node)
            .map(|s| &s.texture)
            .ok_or_else(|| GpuError::Other("image staging lost".to_string()))?;
        let target = self
            .pool
            .get(res.slot)
            .ok_or_else(|| GpuError::Other("image target missing".to_string()))?;
        encoder.copy_texture_to_texture(
            staging.as_image_copy(),
            target.texture.as_image_copy(),
            wgpu::Extent3d {
                width: res.width.min(image.width),
                height: res.height.min(image.height),
                depth_or_array_layers: 1,
            },
        );
        Ok(())
    }

    /// A GPU copy of a node's decoded image, re-uploaded only when the image changes.
    fn staging_for(
        &mut self,
        ctx: &Context,
        node: &str,
        image: &TargetImage,
    ) -> Result<(), GpuError> {
        let hash = {
            let mut h =
                0xcbf29ce484222325u64 ^ (u64::from(image.width) << 32 | u64::from(image.height));
            for v in image.data.iter().step_by(97) {
                h ^= u64::from(v.to_bits());
                h = h.wrapping_mul(0x100000001b3);
            }
            h
        };
        let fresh = !matches!(self.image_staging.get(node), Some(s) if s.hash == hash);
        if fresh {
            let halfs: Vec<u16> = image
                .data
                .iter()
                .map(|v| half::f16::from_f32(*v).to_bits())
                .collect();
            let texture = ctx.device.create_texture_with_data(
                &ctx.queue,
                &wgpu::TextureDescriptor {
                    label: Some(node),
                    size: wgpu::Extent3d {
                        width: image.width,
                        height: image.height,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: wgpu::TextureFormat::Rgba16Float,
                    usage: wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::TEXTURE_BINDING,
                    view_formats: &[],
                },
                wgpu::util::TextureDataOrder::LayerMajor,
                bytemuck::cast_slice(&halfs),
            );
            let view = texture.create_view(&Default::default());
            self.staging_generation += 1;
            self.image_staging.insert(
                node.to_string(),
                Staged {
                    hash,
                    texture,
                    view,
                },
            );
        }
        Ok(())
    }

    /// Reads a plan resource back to the CPU.
    pub fn read(
        &self,
        ctx: &Context,
        plan: &Plan,
        resource: usize,
    ) -> Result<TargetImage, GpuError> {
        let res = plan
            .resources
            .get(resource)
            .ok_or_else(|| GpuError::Readback(format!("no resource {resource}")))?;
        let t = self
            .pool
            .get(res.slot)
            .ok_or_else(|| GpuError::Readback(format!("no texture for slot {}", res.slot)))?;
        read_texture(ctx, &t.texture, res.format)
    }
}

/// The source hash of each pass's shader: a reloaded kind makes the prepared passes stale.
fn shader_hashes(registry: &Registry, plan: &Plan) -> Vec<u64> {
    plan.passes
        .iter()
        .map(|p| {
            registry
                .get(&p.kind)
                .and_then(|k| k.shader.as_ref())
                .map_or(0, |s| s.composed.source_hash)
        })
        .collect()
}
