//! Pipeline cache keyed by shader source hash + the formats bound and written. Shaders were
//! validated by naga when the registry loaded; wgpu-side creation still runs in error scopes so
//! that anything it refuses is an error value.

use super::context::{Context, GpuError, texture_format};
use crate::registry::{BindingKind, KindShader, SamplerKind, TargetFormat};
use std::collections::HashMap;
use std::sync::Arc;

/// The full-screen triangle every node pass draws. Fragment entries may read
/// `@builtin(position)` and `@location(0) uv`.
const FULLSCREEN_VS: &str = r#"
struct FullscreenOut {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vs_fullscreen(@builtin(vertex_index) index: u32) -> FullscreenOut {
    let uv = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    var out: FullscreenOut;
    out.position = vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0);
    out.uv = uv;
    return out;
}
"#;

#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct PipelineKey {
    pub kind: String,
    pub pass_index: usize,
    pub source_hash: u64,
    /// Format bound to each texture binding (filterability depends on it).
    pub reads: Vec<(u32, TargetFormat)>,
    /// Format per output location; `None` leaves the location out.
    pub writes: Vec<Option<TargetFormat>>,
}

pub struct CachedPipeline {
    pub pipeline: wgpu::RenderPipeline,
    pub layout: wgpu::BindGroupLayout,
    /// Whether group 1 (the frame uniform) must be bound.
    pub uses_frame: bool,
}

/// `atelier::frame::Frame` (shaders/lib/frame.wgsl), 32 bytes.
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FrameUniform {
    pub target_size: [f32; 2],
    pub render_size: [f32; 2],
    pub texel: [f32; 2],
    pub scale: f32,
    pub tier: u32,
}

pub struct PipelineCache {
    vertex: wgpu::ShaderModule,
    modules: HashMap<(String, u64), Arc<wgpu::ShaderModule>>,
    pipelines: HashMap<PipelineKey, Arc<CachedPipeline>>,
    /// Shader modules, pipelines and bind group layouts built so far.
    built: u64,
    pub linear_sampler: wgpu::Sampler,
    pub point_sampler: wgpu::Sampler,
    pub frame_layout: wgpu::BindGroupLayout,
}

/// Runs `f` inside validation and out-of-memory error scopes.
pub fn scoped<T>(ctx: &Context, f: impl FnOnce() -> T) -> (T, Option<String>) {
    let oom = ctx.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let validation = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
    let value = f();
    let v = pollster::block_on(validation.pop());
    let o = pollster::block_on(oom.pop());
    (value, v.or(o).map(|e| e.to_string()))
}

impl PipelineCache {
    pub fn new(ctx: &Context) -> Self {
        let vertex = ctx
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("atelier fullscreen vertex"),
                source: wgpu::ShaderSource::Wgsl(FULLSCREEN_VS.into()),
            });
        let sampler = |filter: wgpu::FilterMode, label| {
            ctx.device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some(label),
                address_mode_u: wgpu::AddressMode::ClampToEdge,
                address_mode_v: wgpu::AddressMode::ClampToEdge,
                address_mode_w: wgpu::AddressMode::ClampToEdge,
                mag_filter: filter,
                min_filter: filter,
                ..Default::default()
            })
        };
        let frame_layout = ctx
            .device
            .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("atelier frame"),
                entries: &[wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                }],
            });
        PipelineCache {
            frame_layout,
            vertex,
            modules: HashMap::new(),
            pipelines: HashMap::new(),
            built: 0,
            linear_sampler: sampler(wgpu::FilterMode::Linear, "linear_sampler"),
            point_sampler: sampler(wgpu::FilterMode::Nearest, "point_sampler"),
        }
    }

    /// Drops every pipeline built from `kind` (hot reload).
    pub fn forget_kind(&mut self, kind: &str) {
        self.modules.retain(|(k, _), _| k != kind);
        self.pipelines.retain(|key, _| key.kind != kind);
    }

    /// GPU objects this cache has built (modules, pipelines, layouts), dropped ones included.
    pub fn built(&self) -> u64 {
        self.built
    }

    pub fn module(
        &mut self,
        ctx: &Context,
        kind: &str,
        shader: &KindShader,
    ) -> Result<Arc<wgpu::ShaderModule>, GpuError> {
        let key = (kind.to_string(), shader.composed.source_hash);
        if let Some(m) = self.modules.get(&key) {
            return Ok(m.clone());
        }
        let (module, err) = scoped(ctx, || {
            ctx.device
                .create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(kind),
                    source: wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(
                        shader.composed.module.clone(),
                    )),
                })
        });
        if let Some(why) = err {
            return Err(GpuError::Pipeline {
                kind: kind.to_string(),
                file: shader.file.display().to_string(),
                pass: "(module)".to_string(),
                why,
            });
        }
        let module = Arc::new(module);
        self.built += 1;
        self.modules.insert(key, module.clone());
        Ok(module)
    }

    /// The pipeline of one full-screen pass of a shader kind.
    // One descriptor (layout entries, then the pipeline), read top to bottom as wgpu reads it.
    #[allow(clippy::too_many_lines)]
    pub fn fullscreen(
        &mut self,
        ctx: &Context,
        key: &PipelineKey,
        shader: &KindShader,
    ) -> Result<Arc<CachedPipeline>, GpuError> {
        if let Some(p) = self.pipelines.get(key) {
            return Ok(p.clone());
        }
        let pass = shader
            .reflection
            .passes
            .get(key.pass_index)
            .ok_or_else(|| GpuError::Pipeline {
                kind: key.kind.clone(),
                file: shader.file.display().to_string(),
                pass: key.pass_index.to_string(),
                why: "no such pass".to_string(),
            })?;
        let module = self.module(ctx, &key.kind, shader)?;
        let uses_frame = pass.bindings.iter().any(|b| b.kind == BindingKind::Frame);
        let entries: Vec<wgpu::BindGroupLayoutEntry> = pass
            .bindings
            .iter()
            .filter(|b| b.kind != BindingKind::Frame)
            .map(|b| wgpu::BindGroupLayoutEntry {
                binding: b.binding,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: match &b.kind {
                    BindingKind::Params | BindingKind::Frame => wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    BindingKind::Texture(_) | BindingKind::File(_) => {
                        let format = key
                            .reads
                            .iter()
                            .find(|(n, _)| *n == b.binding)
                            .map(|(_, f)| *f)
                            .unwrap_or(TargetFormat::Rgba16Float);
                        wgpu::BindingType::Texture {
                            sample_type: wgpu::TextureSampleType::Float {
                                filterable: format.filterable(),
                            },
                            view_dimension: wgpu::TextureViewDimension::D2,
                            multisampled: false,
                        }
                    }
                    BindingKind::Sampler(SamplerKind::Linear) => {
                        wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering)
                    }
                    BindingKind::Sampler(SamplerKind::Point) => {
                        wgpu::BindingType::Sampler(wgpu::SamplerBindingType::NonFiltering)
                    }
                },
                count: None,
            })
            .collect();
        let targets: Vec<Option<wgpu::ColorTargetState>> = key
            .writes
            .iter()
            .map(|w| {
                w.map(|f| wgpu::ColorTargetState {
                    format: texture_format(f),
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })
            })
            .collect();
        let label = format!("{}/{}", key.kind, pass.name);
        let (result, err) = scoped(ctx, || {
            let layout = ctx
                .device
                .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some(&label),
                    entries: &entries,
                });
            let groups = [Some(&layout), uses_frame.then_some(&self.frame_layout)];
            let pipeline_layout =
                ctx.device
                    .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                        label: Some(&label),
                        bind_group_layouts: &groups[..if uses_frame { 2 } else { 1 }],
                        immediate_size: 0,
                    });
            let pipeline = ctx
                .device
                .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some(&label),
                    layout: Some(&pipeline_layout),
                    vertex: wgpu::VertexState {
                        module: &self.vertex,
                        entry_point: Some("vs_fullscreen"),
                        compilation_options: Default::default(),
                        buffers: &[],
                    },
                    primitive: wgpu::PrimitiveState::default(),
                    depth_stencil: None,
                    multisample: wgpu::MultisampleState::default(),
                    fragment: Some(wgpu::FragmentState {
                        module: &module,
                        entry_point: Some(&pass.entry),
                        compilation_options: Default::default(),
                        targets: &targets,
                    }),
                    multiview_mask: None,
                    cache: None,
                });
            CachedPipeline {
                pipeline,
                layout,
                uses_frame,
            }
        });
        if let Some(why) = err {
            return Err(GpuError::Pipeline {
                kind: key.kind.clone(),
                file: shader.file.display().to_string(),
                pass: pass.name.clone(),
                why,
            });
        }
        let cached = Arc::new(result);
        self.built += 2; // the pipeline and its bind group layout
        self.pipelines.insert(key.clone(), cached.clone());
        Ok(cached)
    }
}
