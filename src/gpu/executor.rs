//! Executes a plan: one command encoder per frame (or per pass when timing on the CPU).

use super::context::{Context, GpuError};
use super::pipelines::{FrameUniform, PipelineCache, PipelineKey};
use super::pool::TexturePool;
use super::readback::{TargetImage, read_texture};
use crate::compile::{PassOp, Plan};
use crate::registry::{BindingKind, Registry, SamplerKind, TargetFormat};
use crate::scene::gpu::SceneGpu;
use std::collections::HashMap;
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
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct FrameStats {
    pub passes: Vec<PassTiming>,
    /// Wall-clock time of the whole frame including the final wait.
    pub total_ms: f64,
}

/// What a frame needs besides the plan: the uploaded scene and decoded images per node.
#[derive(Default)]
pub struct FrameInputs<'a> {
    pub scene: Option<&'a mut SceneGpu>,
    /// node id → linear RGBA image at the node's output size.
    pub images: HashMap<String, &'a TargetImage>,
    /// (node id, parameter) → file texture at its own size (see [`BindingKind::File`]).
    pub files: HashMap<(String, String), &'a TargetImage>,
}

fn view_of<'p>(
    pool: &'p TexturePool,
    plan: &Plan,
    resource: usize,
) -> Result<&'p wgpu::TextureView, GpuError> {
    let slot = plan.resources[resource].slot;
    pool.get(slot)
        .map(|t| &t.view)
        .ok_or_else(|| GpuError::Other(format!("no texture for slot {slot}")))
}

/// Staging key of a file texture (node ids and parameter names contain no `/`).
fn file_key(node: &str, param: &str) -> String {
    format!("{node}/{param}")
}

/// A decoded image on the GPU (an `image` node's file or a file texture), re-uploaded only when
/// its contents change.
struct Staged {
    hash: u64,
    texture: wgpu::Texture,
    view: wgpu::TextureView,
}

pub struct Executor {
    pub pipelines: PipelineCache,
    pub pool: TexturePool,
    image_staging: HashMap<String, Staged>,
}

impl Executor {
    pub fn new(ctx: &Context) -> Executor {
        Executor {
            pipelines: PipelineCache::new(ctx),
            pool: TexturePool::default(),
            image_staging: HashMap::new(),
        }
    }

    /// Runs every pass of the plan. On return the targets of `plan.outputs` hold the frame.
    pub fn run(
        &mut self,
        ctx: &Context,
        registry: &Registry,
        plan: &Plan,
        inputs: &mut FrameInputs,
        timing: Timing,
    ) -> Result<FrameStats, GpuError> {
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
        let start = Instant::now();
        let (result, scope_err) = super::pipelines::scoped(ctx, || {
            self.pool.prepare(&ctx.device, &plan.slots);
            self.record_and_submit(ctx, registry, plan, inputs, timing)
        });
        let mut stats = result?;
        if let Some(e) = scope_err {
            return Err(GpuError::Validation(e));
        }
        ctx.wait()?;
        let late = ctx.take_uncaptured();
        if !late.is_empty() {
            return Err(GpuError::Validation(late.join("; ")));
        }
        stats.total_ms = start.elapsed().as_secs_f64() * 1e3;
        Ok(stats)
    }

    fn record_and_submit(
        &mut self,
        ctx: &Context,
        registry: &Registry,
        plan: &Plan,
        inputs: &mut FrameInputs,
        timing: Timing,
    ) -> Result<FrameStats, GpuError> {
        let gpu_timing = timing == Timing::Gpu && ctx.timestamps && !plan.passes.is_empty();
        let cpu_timing = timing == Timing::Cpu || (timing == Timing::Gpu && !gpu_timing);
        let query = if gpu_timing {
            Some(ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("pass timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: (plan.passes.len() * 2) as u32,
            }))
        } else {
            None
        };
        let mut stats = FrameStats::default();
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        for (index, pass) in plan.passes.iter().enumerate() {
            let t0 = Instant::now();
            let ts = query.as_ref().map(|q| wgpu::RenderPassTimestampWrites {
                query_set: q,
                beginning_of_pass_write_index: Some(2 * index as u32),
                end_of_pass_write_index: Some(2 * index as u32 + 1),
            });
            let kind = registry.get(&pass.kind).ok_or_else(|| {
                GpuError::Other(format!(
                    "plan names kind `{}` that the registry no longer has",
                    pass.kind
                ))
            })?;
            match &pass.op {
                PassOp::Shader { pass_index, .. } => {
                    let shader = kind.shader.as_ref().ok_or_else(|| {
                        GpuError::Other(format!("kind `{}` has no shader", pass.kind))
                    })?;
                    let reflected = shader.reflection.passes.get(*pass_index).ok_or_else(|| {
                        GpuError::Other(format!("kind `{}` has no pass {pass_index}", pass.kind))
                    })?;
                    let read_format = |name: &str| -> TargetFormat {
                        pass.reads
                            .iter()
                            .find(|r| r.name == name)
                            .and_then(|r| r.resource)
                            .map(|r| plan.resources[r].format)
                            .unwrap_or_else(|| {
                                kind.desc
                                    .target(name)
                                    .map(|s| s.ty.format(Default::default()))
                                    .unwrap_or(TargetFormat::Rgba16Float)
                            })
                    };
                    let mut writes: Vec<Option<TargetFormat>> = vec![None; reflected.outputs.len()];
                    for w in &pass.writes {
                        if let Some(slot) = writes.get_mut(w.location as usize) {
                            *slot = Some(plan.resources[w.resource].format);
                        }
                    }
                    let key = PipelineKey {
                        kind: pass.kind.clone(),
                        pass_index: *pass_index,
                        source_hash: shader.composed.source_hash,
                        reads: reflected
                            .bindings
                            .iter()
                            .filter_map(|b| match &b.kind {
                                BindingKind::Texture(name) => Some((b.binding, read_format(name))),
                                BindingKind::File(_) => {
                                    Some((b.binding, TargetFormat::Rgba16Float))
                                }
                                _ => None,
                            })
                            .collect(),
                        writes: writes.clone(),
                    };
                    let pipeline = self.pipelines.fullscreen(ctx, &key, shader)?;
                    let uniform = if pass.uniform.is_empty() {
                        None
                    } else {
                        Some(
                            ctx.device
                                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                                    label: Some("node params"),
                                    contents: &pass.uniform,
                                    usage: wgpu::BufferUsages::UNIFORM,
                                }),
                        )
                    };
                    // Zero textures for unconnected optional inputs are created before the
                    // borrows of the bind group below.
                    for b in &reflected.bindings {
                        if let BindingKind::Texture(name) = &b.kind {
                            let bound = pass
                                .reads
                                .iter()
                                .find(|r| &r.name == name)
                                .and_then(|r| r.resource);
                            if bound.is_none() {
                                self.pool
                                    .zero_view(&ctx.device, &ctx.queue, read_format(name));
                            }
                        }
                    }
                    for b in &reflected.bindings {
                        if let BindingKind::File(param) = &b.kind {
                            match inputs.files.get(&(pass.node.clone(), param.clone())) {
                                Some(image) => {
                                    self.staging_for(ctx, &file_key(&pass.node, param), image)?
                                }
                                None => {
                                    self.pool.zero_view(
                                        &ctx.device,
                                        &ctx.queue,
                                        TargetFormat::Rgba16Float,
                                    );
                                }
                            }
                        }
                    }
                    let mut entries = Vec::new();
                    for b in &reflected.bindings {
                        let resource = match &b.kind {
                            BindingKind::Frame => continue,
                            BindingKind::Params => match &uniform {
                                Some(buf) => buf.as_entire_binding(),
                                None => {
                                    return Err(GpuError::Other(format!(
                                        "{}: shader reads params but the plan has none",
                                        pass.label()
                                    )));
                                }
                            },
                            BindingKind::Texture(name) => {
                                let bound = pass
                                    .reads
                                    .iter()
                                    .find(|r| &r.name == name)
                                    .and_then(|r| r.resource);
                                match bound {
                                    Some(r) => wgpu::BindingResource::TextureView(view_of(
                                        &self.pool, plan, r,
                                    )?),
                                    None => wgpu::BindingResource::TextureView(
                                        self.pool.zero_view_cached(read_format(name)).ok_or_else(
                                            || GpuError::Other("zero texture missing".to_string()),
                                        )?,
                                    ),
                                }
                            }
                            BindingKind::File(param) => match inputs
                                .files
                                .contains_key(&(pass.node.clone(), param.clone()))
                                .then(|| self.image_staging.get(&file_key(&pass.node, param)))
                                .flatten()
                            {
                                Some(staged) => wgpu::BindingResource::TextureView(&staged.view),
                                None => wgpu::BindingResource::TextureView(
                                    self.pool
                                        .zero_view_cached(TargetFormat::Rgba16Float)
                                        .ok_or_else(|| {
                                            GpuError::Other("zero texture missing".to_string())
                                        })?,
                                ),
                            },
                            BindingKind::Sampler(SamplerKind::Linear) => {
                                wgpu::BindingResource::Sampler(&self.pipelines.linear_sampler)
                            }
                            BindingKind::Sampler(SamplerKind::Point) => {
                                wgpu::BindingResource::Sampler(&self.pipelines.point_sampler)
                            }
                        };
                        entries.push(wgpu::BindGroupEntry {
                            binding: b.binding,
                            resource,
                        });
                    }
                    let bind_group = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some(&pass.label()),
                        layout: &pipeline.layout,
                        entries: &entries,
                    });
                    let frame_group = if pipeline.uses_frame {
                        let (w, h) = pass
                            .writes
                            .first()
                            .map(|w| {
                                (
                                    plan.resources[w.resource].width,
                                    plan.resources[w.resource].height,
                                )
                            })
                            .unwrap_or((plan.width, plan.height));
                        let frame = FrameUniform {
                            target_size: [w as f32, h as f32],
                            render_size: [plan.width as f32, plan.height as f32],
                            texel: [1.0 / w as f32, 1.0 / h as f32],
                            scale: w as f32 / plan.width as f32,
                            tier: plan.tier as u32,
                        };
                        let buffer =
                            ctx.device
                                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                                    label: Some("frame"),
                                    contents: bytemuck::bytes_of(&frame),
                                    usage: wgpu::BufferUsages::UNIFORM,
                                });
                        Some(ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
                            label: Some("frame"),
                            layout: &self.pipelines.frame_layout,
                            entries: &[wgpu::BindGroupEntry {
                                binding: 0,
                                resource: buffer.as_entire_binding(),
                            }],
                        }))
                    } else {
                        None
                    };
                    let mut attachments: Vec<Option<wgpu::RenderPassColorAttachment>> =
                        vec![None; reflected.outputs.len()];
                    for w in &pass.writes {
                        if let Some(a) = attachments.get_mut(w.location as usize) {
                            *a = Some(wgpu::RenderPassColorAttachment {
                                view: view_of(&self.pool, plan, w.resource)?,
                                depth_slice: None,
                                resolve_target: None,
                                ops: wgpu::Operations {
                                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                                    store: wgpu::StoreOp::Store,
                                },
                            });
                        }
                    }
                    let mut rp = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                        label: Some(&pass.label()),
                        color_attachments: &attachments,
                        depth_stencil_attachment: None,
                        timestamp_writes: ts,
                        occlusion_query_set: None,
                        multiview_mask: None,
                    });
                    rp.set_pipeline(&pipeline.pipeline);
                    rp.set_bind_group(0, &bind_group, &[]);
                    if let Some(g) = &frame_group {
                        rp.set_bind_group(1, g, &[]);
                    }
                    rp.draw(0..3, 0..1);
                }
                PassOp::Scene { entry, zbuffer } => {
                    let shader = kind.shader.as_ref().ok_or_else(|| {
                        GpuError::Other("the scene kind has no shader".to_string())
                    })?;
                    let scene = inputs.scene.as_deref_mut().ok_or_else(|| {
                        GpuError::Other(format!(
                            "node `{}` renders the scene but no scene is loaded (give the graph a `scene` or pass --scene)",
                            pass.node
                        ))
                    })?;
                    let locations = kind
                        .desc
                        .passes
                        .iter()
                        .find(|p| p.name == pass.pass)
                        .map(|p| p.outputs.len())
                        .unwrap_or(0);
                    let mut targets = vec![None; locations];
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
                        &targets,
                        view_of(&self.pool, plan, *zbuffer)?,
                        (res.width, res.height),
                        &pass.params,
                        ts,
                    )?;
                }
                PassOp::Image => {
                    let image = inputs.images.get(&pass.node).ok_or_else(|| {
                        GpuError::Other(format!("node `{}`: its image was not loaded", pass.node))
                    })?;
                    let Some(w) = pass.writes.first() else {
                        continue;
                    };
                    let res = &plan.resources[w.resource];
                    self.staging_for(ctx, &pass.node, image)?;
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
                }
            }
            if cpu_timing {
                let finished = std::mem::replace(
                    &mut encoder,
                    ctx.device.create_command_encoder(&Default::default()),
                );
                ctx.queue.submit([finished.finish()]);
                ctx.wait()?;
                stats.passes.push(PassTiming {
                    label: pass.label(),
                    cpu_ms: Some(t0.elapsed().as_secs_f64() * 1e3),
                    gpu_ms: None,
                });
            } else {
                stats.passes.push(PassTiming {
                    label: pass.label(),
                    cpu_ms: None,
                    gpu_ms: None,
                });
            }
        }
        let mut resolve = None;
        if let Some(q) = &query {
            let n = (plan.passes.len() * 2) as u64;
            let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamps"),
                size: n * 8,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let read = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamps read"),
                size: n * 8,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            });
            encoder.resolve_query_set(q, 0..n as u32, &buffer, 0);
            encoder.copy_buffer_to_buffer(&buffer, 0, &read, 0, n * 8);
            resolve = Some(read);
        }
        ctx.queue.submit([encoder.finish()]);
        if let Some(read) = resolve {
            let (tx, rx) = std::sync::mpsc::channel();
            read.slice(..).map_async(wgpu::MapMode::Read, move |r| {
                let _ = tx.send(r);
            });
            ctx.wait()?;
            if let Ok(Ok(())) = rx.recv() {
                let period = f64::from(ctx.queue.get_timestamp_period());
                if let Ok(view) = read.slice(..).get_mapped_range() {
                    let ticks: Vec<u64> = view
                        .chunks_exact(8)
                        .map(|c| {
                            u64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]])
                        })
                        .collect();
                    for (i, p) in stats.passes.iter_mut().enumerate() {
                        let is_render = !matches!(plan.passes[i].op, PassOp::Image);
                        if is_render {
                            let (a, b) = (ticks[2 * i], ticks[2 * i + 1]);
                            p.gpu_ms = Some(b.saturating_sub(a) as f64 * period / 1e6);
                        }
                    }
                }
                read.unmap();
            }
        }
        Ok(stats)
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
