//! The scene pass's long-lived GPU state: bind group layouts, the key light's shadow map and
//! sampler, the pipelines of every (shader variant, entry point, target formats) used so far,
//! and one frame uniform per scene pass of a plan. One per device: scenes are uploaded and
//! replaced under it without rebuilding any of this.

use super::uniforms::FrameUniform;
use crate::gpu::{Context, GpuError, scoped, texture_format};
use crate::registry::{KindShader, SceneFeatures, TargetFormat};
use crate::scene::Vertex;
use std::collections::HashMap;

/// The frame uniform of one scene pass and the bind groups that read it.
pub(super) struct FrameBinding {
    pub(super) buffer: wgpu::Buffer,
    /// The bytes last written to `buffer`: an unchanged frame writes nothing.
    pub(super) written: Option<FrameUniform>,
    pub(super) frame_group: wgpu::BindGroup,
    pub(super) shadow_group: wgpu::BindGroup,
}

/// The shadow map's side before a plan asks for one.
const INITIAL_SHADOW_SIZE: u32 = 1024;

fn shadow_map(device: &wgpu::Device, side: u32) -> wgpu::TextureView {
    device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some("key light shadow map"),
            size: wgpu::Extent3d {
                width: side,
                height: side,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Depth32Float,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        })
        .create_view(&Default::default())
}

/// (shader hash, variant, entry point, target formats).
type PipelineKey = (u64, SceneFeatures, String, Vec<Option<TargetFormat>>);

pub struct ScenePipelines {
    pub(super) frame_layout: wgpu::BindGroupLayout,
    /// The frame uniform alone, for the shadow pass (which writes the shadow map the other
    /// passes sample).
    shadow_layout: wgpu::BindGroupLayout,
    pub(super) object_layout: wgpu::BindGroupLayout,
    pub(super) shadow_map: wgpu::TextureView,
    /// Side of `shadow_map` (see [`super::uniforms::shadow_size`]).
    pub(super) shadow_size: u32,
    shadow_sampler: wgpu::Sampler,
    pipelines: HashMap<PipelineKey, wgpu::RenderPipeline>,
    /// By the scene pass's ordinal among the scene passes of the plan being drawn.
    pub(super) frames: Vec<FrameBinding>,
    /// Pipelines and frame uniforms (buffer and two bind groups) built so far.
    created: u64,
}

impl ScenePipelines {
    pub fn new(ctx: &Context) -> ScenePipelines {
        let device = &ctx.device;
        let uniform_entry = wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let shadow_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("scene shadow frame"),
            entries: &[uniform_entry],
        });
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("scene frame"),
            entries: &[
                uniform_entry,
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Depth,
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                    count: None,
                },
            ],
        });
        let shadow_size = INITIAL_SHADOW_SIZE;
        let shadow_map = shadow_map(device, shadow_size);
        let shadow_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shadow comparison"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let object_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("scene object"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                material_texture_entry(1),
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
                material_texture_entry(3),
                material_texture_entry(4),
            ],
        });
        ScenePipelines {
            frame_layout,
            shadow_layout,
            object_layout,
            shadow_map,
            shadow_size,
            shadow_sampler,
            pipelines: HashMap::new(),
            frames: Vec::new(),
            created: 0,
        }
    }

    /// GPU objects built so far (tests: a steady state builds none).
    pub fn objects_created(&self) -> u64 {
        self.created
    }

    /// Builds what scene pass `ordinal` of a plan draws with: the pipeline of `entry`, of the
    /// shadow pass before a surface pass, of the proxies after a control pass, and the
    /// pass's frame uniform. Nothing is built twice.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn prepare(
        &mut self,
        ctx: &Context,
        shader: &KindShader,
        features: SceneFeatures,
        entry: &str,
        writes: &[Option<TargetFormat>],
        ordinal: usize,
        shadow_side: u32,
    ) -> Result<(), GpuError> {
        let mut wanted = vec![(entry, writes.to_vec())];
        if entry == "fs_surface" {
            wanted.push(("vs_shadow", Vec::new()));
        }
        if entry == "fs_control" && features.proxies {
            wanted.push(("fs_proxy", writes.to_vec()));
        }
        for (entry, writes) in wanted {
            let key = pipeline_key(shader, features, entry, &writes);
            if self.pipelines.contains_key(&key) {
                continue;
            }
            let variants = shader.variants.as_ref().ok_or_else(|| {
                GpuError::Other(format!(
                    "{}: the scene kind's shader has no material variants",
                    shader.file.display()
                ))
            })?;
            let variant = variants
                .module(features)
                .map_err(|d| GpuError::Other(d.to_string()))?;
            let pipeline = self.build_pipeline(ctx, shader, &variant, entry, &writes)?;
            self.pipelines.insert(key, pipeline);
            self.created += 1;
        }
        if shadow_side != self.shadow_size {
            // The frame bind groups sample the map: they are rebuilt with it.
            self.shadow_map = shadow_map(&ctx.device, shadow_side);
            self.shadow_size = shadow_side;
            self.created += 1;
            let count = self.frames.len();
            self.frames.clear();
            for _ in 0..count {
                self.frames.push(self.frame_binding(ctx));
                self.created += 3;
            }
        }
        while self.frames.len() <= ordinal {
            self.frames.push(self.frame_binding(ctx));
            self.created += 3;
        }
        Ok(())
    }

    /// A pipeline [`ScenePipelines::prepare`] built.
    pub(super) fn get(
        &self,
        shader: &KindShader,
        features: SceneFeatures,
        entry: &str,
        writes: &[Option<TargetFormat>],
    ) -> Result<&wgpu::RenderPipeline, GpuError> {
        self.pipelines
            .get(&pipeline_key(shader, features, entry, writes))
            .ok_or_else(|| {
                GpuError::Other(format!(
                    "the scene pipeline of `{entry}` was not prepared before recording"
                ))
            })
    }

    fn frame_binding(&self, ctx: &Context) -> FrameBinding {
        let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("scene frame"),
            size: std::mem::size_of::<FrameUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let frame_group = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("scene frame"),
            layout: &self.frame_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&self.shadow_map),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&self.shadow_sampler),
                },
            ],
        });
        let shadow_group = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("scene shadow frame"),
            layout: &self.shadow_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: buffer.as_entire_binding(),
            }],
        });
        FrameBinding {
            buffer,
            written: None,
            frame_group,
            shadow_group,
        }
    }

    fn build_pipeline(
        &self,
        ctx: &Context,
        shader: &KindShader,
        variant: &naga::Module,
        entry: &str,
        writes: &[Option<TargetFormat>],
    ) -> Result<wgpu::RenderPipeline, GpuError> {
        let shadow = entry == "vs_shadow";
        // Proxies add into the control maps, without depth, one side of the mesh only so a
        // closed proxy adds once per pixel.
        let proxy = entry == "fs_proxy";
        let attributes = wgpu::vertex_attr_array![
            0 => Float32x3, 1 => Float32x3, 2 => Float32x2,
            3 => Float32x4, 4 => Float32x4, 5 => Float32x4, 6 => Float32x4
        ];
        let add = wgpu::BlendComponent {
            src_factor: wgpu::BlendFactor::One,
            dst_factor: wgpu::BlendFactor::One,
            operation: wgpu::BlendOperation::Add,
        };
        let targets: Vec<Option<wgpu::ColorTargetState>> = writes
            .iter()
            .map(|w| {
                w.map(|f| wgpu::ColorTargetState {
                    format: texture_format(f),
                    blend: proxy.then_some(wgpu::BlendState {
                        color: add,
                        alpha: add,
                    }),
                    write_mask: wgpu::ColorWrites::ALL,
                })
            })
            .collect();
        let frame_layout = if shadow {
            &self.shadow_layout
        } else {
            &self.frame_layout
        };
        let (pipeline, err) = scoped(ctx, || {
            let module = ctx
                .device
                .create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some("scene"),
                    source: wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(variant.clone())),
                });
            let layout = ctx
                .device
                .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some("scene"),
                    bind_group_layouts: &[Some(frame_layout), Some(&self.object_layout)],
                    immediate_size: 0,
                });
            ctx.device
                .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some(entry),
                    layout: Some(&layout),
                    vertex: wgpu::VertexState {
                        module: &module,
                        entry_point: Some(if shadow { "vs_shadow" } else { "vs_main" }),
                        compilation_options: Default::default(),
                        buffers: &[Some(wgpu::VertexBufferLayout {
                            array_stride: std::mem::size_of::<Vertex>() as u64,
                            step_mode: wgpu::VertexStepMode::Vertex,
                            attributes: &attributes,
                        })],
                    },
                    // Imported meshes are often open or single-sided: objects draw both faces and
                    // the shader flips the normal of back faces.
                    primitive: wgpu::PrimitiveState {
                        cull_mode: proxy.then_some(wgpu::Face::Back),
                        ..Default::default()
                    },
                    depth_stencil: Some(wgpu::DepthStencilState {
                        format: wgpu::TextureFormat::Depth32Float,
                        depth_write_enabled: Some(!proxy),
                        depth_compare: Some(if proxy {
                            wgpu::CompareFunction::Always
                        } else {
                            wgpu::CompareFunction::Less
                        }),
                        stencil: Default::default(),
                        // Slope-scaled bias against shadow acne.
                        bias: if shadow {
                            wgpu::DepthBiasState {
                                constant: 2,
                                slope_scale: 2.0,
                                clamp: 0.0,
                            }
                        } else {
                            Default::default()
                        },
                    }),
                    multisample: Default::default(),
                    fragment: (!shadow).then_some(wgpu::FragmentState {
                        module: &module,
                        entry_point: Some(entry),
                        compilation_options: Default::default(),
                        targets: &targets,
                    }),
                    multiview_mask: None,
                    cache: None,
                })
        });
        match err {
            Some(why) => Err(GpuError::Pipeline {
                kind: "scene".to_string(),
                file: shader.file.display().to_string(),
                pass: entry.to_string(),
                why,
            }),
            None => Ok(pipeline),
        }
    }
}

fn pipeline_key(
    shader: &KindShader,
    features: SceneFeatures,
    entry: &str,
    writes: &[Option<TargetFormat>],
) -> PipelineKey {
    (
        shader.composed.source_hash,
        features,
        entry.to_string(),
        writes.to_vec(),
    )
}

/// A filterable 2D texture of an object's material (base colour, normal and specular maps).
fn material_texture_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: true },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}
