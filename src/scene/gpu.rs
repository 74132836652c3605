//! The scene pass on the GPU: meshes uploaded once, drawn into the G-buffer (surface entry)
//! or the control maps (control entry), with only the attachments the plan needs.

use super::{Scene, Vertex};
use crate::gpu::{Context, GpuError, scoped, texture_format};
use crate::graph::ParamValue;
use crate::registry::{KindShader, TargetFormat};
use glam::{Mat4, Vec3};
use std::collections::{BTreeMap, HashMap};
use wgpu::util::DeviceExt;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct FrameUniform {
    clip_from_world: [[f32; 4]; 4],
    view_from_world: [[f32; 4]; 4],
    light_dir_view: [f32; 4],
    light_color: [f32; 4],
    ambient: [f32; 4],
    background: [f32; 4],
    /// x: far plane (background depth)
    depth: [f32; 4],
    lights: [GpuLight; super::MAX_LIGHTS],
    /// x: number of lights in use
    light_count: [u32; 4],
    /// World → the key light's clip space (the shadow pass).
    light_clip_from_world: [[f32; 4]; 4],
    /// View → the key light's clip space (shadow lookups).
    shadow_from_view: [[f32; 4]; 4],
    /// x: shadows on, y: depth bias, z: shadow-map texel size
    shadow: [f32; 4],
    /// The style's material overrides (`material::MaterialOverrides`): rgb tint, a its mix.
    override_tint: [f32; 4],
    /// rgb: C_s; a: its mix.
    override_shade_color: [f32; 4],
    /// d_f, s_w, c, d.
    override_terms: [f32; 4],
    /// The mixes of `override_terms`.
    override_mixes: [f32; 4],
    /// x: specular transparency, y: its mix.
    override_specular: [f32; 4],
}

/// Side of the key light's shadow map.
const SHADOW_SIZE: u32 = 2048;

/// A light in view space (`Light` in scene.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Default, bytemuck::Pod, bytemuck::Zeroable)]
struct GpuLight {
    /// xyz: position; w: 0 directional, 1 point, 2 spot
    position: [f32; 4],
    /// xyz: the direction the light points; w: range (0: unlimited)
    direction: [f32; 4],
    /// rgb: colour × intensity
    color: [f32; 4],
    /// x: cos inner cone, y: cos outer cone
    cone: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct ObjectUniform {
    world_from_mesh: [[f32; 4]; 4],
    normal_from_mesh: [[f32; 4]; 4],
    base_color: [f32; 4],
    /// x: has base colour texture, y: shade override, z: specular model (0 none, 1 Blinn, 2 Ward)
    flags: [u32; 4],
    /// rgb: C_s
    shade_color: [f32; 4],
    /// rgb: C_p
    paper_color: [f32; 4],
    /// d_f, s_w, c, c_w
    light_terms: [f32; 4],
    /// d, d_w, specular roll-off, specular diffusion
    dilute_terms: [f32; 4],
    /// specular transparency, Ward roll-off u, v, proxy feather
    specular_terms: [f32; 4],
    /// Per control channel: intensity / 100 (0 when off), scale, offset, mode (1 2D, 2 3D).
    noise: [[f32; 4]; 12],
    /// x: has normal map, y: normal strength (glTF scale × bump depth), z/w: invert U/V
    normal_map: [f32; 4],
    /// x: alpha cut-off (negative: opaque)
    alpha: [f32; 4],
}

struct GpuMorph {
    morph: super::ControlMorph,
    /// The vertices before morphing.
    base: Vec<Vertex>,
    /// The glTF node whose weights channel drives the targets.
    gltf_node: Option<usize>,
}

impl GpuMorph {
    fn blended(&self, weights: Option<&Vec<f32>>) -> Vec<Vertex> {
        let w = weights.unwrap_or(&self.morph.default_weights);
        self.morph.apply(&self.base, w)
    }
}

struct GpuMesh {
    proxy: bool,
    /// The object uniform; its first two matrices are rewritten per frame when animated.
    uniform: wgpu::Buffer,
    /// The rig instance that places the mesh.
    node: Option<usize>,
    /// Keyframed control values: the vertices are re-blended and rewritten per frame.
    morph: Option<GpuMorph>,
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
    bind_group: wgpu::BindGroup,
}

/// A scene uploaded to the GPU with its pass pipelines.
pub struct SceneGpu {
    meshes: Vec<GpuMesh>,
    frame_layout: wgpu::BindGroupLayout,
    /// The frame uniform alone, for the shadow pass (which writes the shadow map the other
    /// passes sample).
    shadow_layout: wgpu::BindGroupLayout,
    object_layout: wgpu::BindGroupLayout,
    shadow_map: wgpu::TextureView,
    shadow_sampler: wgpu::Sampler,
    bounds: (Vec3, Vec3),
    pipelines: HashMap<(u64, String, Vec<Option<TargetFormat>>), wgpu::RenderPipeline>,
    pub camera: super::Camera,
    lights: Vec<super::Light>,
    rig: super::animation::Rig,
    camera_node: Option<usize>,
    /// The time the object uniforms hold the pose of (`None`: the rest pose).
    posed_at: Option<f32>,
    /// The material features the scene uses: its shader variant.
    pub features: super::variant::SceneFeatures,
}

fn param_f32(params: &BTreeMap<String, ParamValue>, name: &str, default: f32) -> f32 {
    params
        .get(name)
        .and_then(ParamValue::as_f64)
        .map(|v| v as f32)
        .unwrap_or(default)
}

fn param_color(params: &BTreeMap<String, ParamValue>, name: &str, default: [f32; 3]) -> [f32; 3] {
    match params.get(name) {
        Some(ParamValue::Vector(v)) if v.len() >= 3 => [v[0] as f32, v[1] as f32, v[2] as f32],
        _ => default,
    }
}

impl SceneGpu {
    /// World-space bounds of the scene (min, max).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.bounds
    }

    pub fn upload(ctx: &Context, scene: &Scene) -> Result<SceneGpu, GpuError> {
        let device = &ctx.device;
        let limit = ctx.max_texture_side();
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
        let shadow_map = device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some("key light shadow map"),
                size: wgpu::Extent3d {
                    width: SHADOW_SIZE,
                    height: SHADOW_SIZE,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Depth32Float,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            })
            .create_view(&Default::default());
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
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("base colour"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let mut textures = Vec::new();
        for (i, t) in scene.textures.iter().enumerate() {
            if t.width > limit || t.height > limit {
                return Err(GpuError::TooLarge {
                    width: t.width,
                    height: t.height,
                    limit,
                    adapter: ctx.adapter_name(),
                });
            }
            let label = format!("scene texture {i}");
            textures.push(upload_rgba8(
                ctx, &label, t.width, t.height, t.srgb, &t.rgba8,
            ));
        }
        let white = upload_rgba8(ctx, "white", 1, 1, true, &[255, 255, 255, 255]);
        // The flat tangent-space normal, for materials without a normal map.
        let flat_normal = upload_rgba8(ctx, "flat normal", 1, 1, false, &[128, 128, 255, 255]);
        let default_material = super::Material::default();
        let mut meshes = Vec::new();
        for mesh in &scene.meshes {
            let material = mesh
                .material
                .and_then(|m| scene.materials.get(m))
                .unwrap_or(&default_material);
            let view = material
                .base_color_texture
                .and_then(|t| textures.get(t))
                .unwrap_or(&white);
            let normal_view = material
                .normal_texture
                .and_then(|t| textures.get(t))
                .unwrap_or(&flat_normal);
            let specular_view = material
                .specular_texture
                .and_then(|t| textures.get(t))
                .unwrap_or(&white);
            let object = object_uniform(mesh, material);
            let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("scene object"),
                contents: bytemuck::bytes_of(&object),
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            });
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some(&mesh.name),
                layout: &object_layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: uniform.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::TextureView(view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: wgpu::BindingResource::Sampler(&sampler),
                    },
                    wgpu::BindGroupEntry {
                        binding: 3,
                        resource: wgpu::BindingResource::TextureView(normal_view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 4,
                        resource: wgpu::BindingResource::TextureView(specular_view),
                    },
                ],
            });
            let morph = mesh.morph.clone().map(|morph| GpuMorph {
                morph,
                base: mesh.vertices.clone(),
                gltf_node: mesh
                    .node
                    .and_then(|n| scene.rig.nodes.get(n))
                    .map(|n| n.gltf_index),
            });
            let at_rest = morph.as_ref().map(|m| m.blended(None));
            meshes.push(GpuMesh {
                proxy: mesh.proxy.is_some(),
                uniform,
                node: mesh.node,
                vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(&mesh.name),
                    contents: bytemuck::cast_slice(at_rest.as_deref().unwrap_or(&mesh.vertices)),
                    usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                }),
                indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(&mesh.name),
                    contents: bytemuck::cast_slice(&mesh.indices),
                    usage: wgpu::BufferUsages::INDEX,
                }),
                count: mesh.indices.len() as u32,
                bind_group,
                morph,
            });
        }
        Ok(SceneGpu {
            meshes,
            frame_layout,
            shadow_layout,
            object_layout,
            shadow_map,
            shadow_sampler,
            bounds: scene.bounds,
            pipelines: HashMap::new(),
            features: super::variant::SceneFeatures::of(scene),
            camera: scene.camera,
            lights: scene
                .lights
                .iter()
                .take(super::MAX_LIGHTS)
                .copied()
                .collect(),
            rig: scene.rig.clone(),
            camera_node: scene.camera_node,
            posed_at: None,
        })
    }

    /// Brings an uploaded scene from `old` to `new` in place when only vertex values (painted
    /// controls) and material parameters changed; returns false when the change needs a new
    /// upload (other meshes, textures or topology).
    pub fn update(&mut self, ctx: &Context, old: &Scene, new: &Scene) -> bool {
        if old.meshes.len() != new.meshes.len()
            || old.meshes.len() != self.meshes.len()
            // Art direction never changes textures; a different count is another scene.
            || old.textures.len() != new.textures.len()
            || old.materials.len() != new.materials.len()
        {
            return false;
        }
        let same_textures = old.materials.iter().zip(&new.materials).all(|(a, b)| {
            (a.base_color_texture, a.normal_texture, a.specular_texture)
                == (b.base_color_texture, b.normal_texture, b.specular_texture)
        });
        let same_shape = old.meshes.iter().zip(&new.meshes).all(|(a, b)| {
            a.vertices.len() == b.vertices.len()
                && a.indices == b.indices
                && a.proxy.is_some() == b.proxy.is_some()
                && a.material == b.material
                && a.node == b.node
        });
        if !same_textures || !same_shape || super::variant::SceneFeatures::of(new) != self.features
        {
            return false;
        }
        let default_material = super::Material::default();
        let material_of = |scene: &Scene, m: &super::Mesh| {
            m.material
                .and_then(|i| scene.materials.get(i))
                .cloned()
                .unwrap_or_else(|| default_material.clone())
        };
        for ((gpu, a), b) in self.meshes.iter_mut().zip(&old.meshes).zip(&new.meshes) {
            if a.vertices != b.vertices {
                match &mut gpu.morph {
                    Some(m) => {
                        m.base = b.vertices.clone();
                        ctx.queue.write_buffer(
                            &gpu.vertices,
                            0,
                            bytemuck::cast_slice(&m.blended(None)),
                        );
                        self.posed_at = None;
                    }
                    None => {
                        ctx.queue
                            .write_buffer(&gpu.vertices, 0, bytemuck::cast_slice(&b.vertices))
                    }
                }
            }
            let (ma, mb) = (material_of(old, a), material_of(new, b));
            if ma != mb || a.world_from_mesh != b.world_from_mesh || a.proxy != b.proxy {
                let object = object_uniform(b, &mb);
                ctx.queue
                    .write_buffer(&gpu.uniform, 0, bytemuck::bytes_of(&object));
                // The rest pose went back in; an animated scene poses again.
                self.posed_at = None;
            }
        }
        true
    }

    /// Whether the scene has glTF animations.
    pub fn is_animated(&self) -> bool {
        self.rig.is_animated()
    }

    /// The time of the scene's last key (seconds).
    pub fn duration(&self) -> f32 {
        self.rig.duration()
    }

    /// Poses the animated scene at `time` (seconds): rewrites the matrices of the meshes'
    /// object uniforms, and returns the file camera at that time (`rest`: the file's
    /// camera, for a camera that is not animated or not from the file).
    pub fn pose(&mut self, ctx: &Context, time: f32, rest: super::Camera) -> super::Camera {
        if !self.rig.is_animated() {
            return rest;
        }
        let world = self.rig.pose(time);
        if self.posed_at != Some(time) {
            let weights = self.rig.weights(time);
            for mesh in &self.meshes {
                let Some(m) = &mesh.morph else {
                    continue;
                };
                let w = m.gltf_node.and_then(|n| weights.get(&n));
                ctx.queue
                    .write_buffer(&mesh.vertices, 0, bytemuck::cast_slice(&m.blended(w)));
            }
            for mesh in &self.meshes {
                let Some(m) = mesh.node.and_then(|n| world.get(n)) else {
                    continue;
                };
                let matrices = [
                    m.to_cols_array_2d(),
                    m.inverse().transpose().to_cols_array_2d(),
                ];
                ctx.queue
                    .write_buffer(&mesh.uniform, 0, bytemuck::cast_slice(&matrices));
            }
            self.posed_at = Some(time);
        }
        match self.camera_node.and_then(|n| world.get(n)) {
            Some(m) => super::Camera {
                world_from_camera: *m,
                ..rest
            },
            None => rest,
        }
    }

    /// The pipeline of one scene entry point, cached by shader, entry and target formats:
    /// `vs_shadow` is the depth-only shadow pass, `fs_proxy` adds proxies into the control
    /// maps, every other entry draws the objects.
    fn pipeline(
        &mut self,
        ctx: &Context,
        shader: &KindShader,
        entry: &str,
        writes: &[Option<TargetFormat>],
    ) -> Result<&wgpu::RenderPipeline, GpuError> {
        let key = (
            shader.composed.source_hash,
            entry.to_string(),
            writes.to_vec(),
        );
        if !self.pipelines.contains_key(&key) {
            let pipeline = self.build_pipeline(ctx, shader, entry, writes)?;
            self.pipelines.insert(key.clone(), pipeline);
        }
        self.pipelines
            .get(&key)
            .ok_or_else(|| GpuError::Other("scene pipeline cache lost an entry".to_string()))
    }

    fn build_pipeline(
        &self,
        ctx: &Context,
        shader: &KindShader,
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
        let variant = super::variant::module(
            &shader.shaders_root,
            &shader.file,
            shader.composed.source_hash,
            self.features,
        )
        .map_err(GpuError::Other)?;
        let (pipeline, err) = scoped(ctx, || {
            let module = ctx
                .device
                .create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some("scene"),
                    source: wgpu::ShaderSource::Naga(std::borrow::Cow::Owned((*variant).clone())),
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

    /// Records one geometry pass. `targets[i]` is the view for output location `i`, if needed.
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        shader: &KindShader,
        entry: &str,
        targets: &[Option<(&wgpu::TextureView, TargetFormat, [f64; 4])>],
        zbuffer: &wgpu::TextureView,
        size: (u32, u32),
        params: &BTreeMap<String, ParamValue>,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) -> Result<(), GpuError> {
        let writes: Vec<Option<TargetFormat>> = targets.iter().map(|t| t.map(|t| t.1)).collect();
        let camera = self.camera;
        let aspect = size.0 as f32 / size.1.max(1) as f32;
        let view = camera.view();
        let proj = camera.projection(aspect);
        // Without KHR lights: a default key light above and to the left of the camera, so the
        // visible side is lit.
        let intensity = param_f32(params, "light_intensity", 1.0);
        let ambient = param_f32(params, "ambient", 0.25);
        let background = param_color(params, "background", [0.9, 0.88, 0.84]);
        let mut lights = [GpuLight::default(); super::MAX_LIGHTS];
        let count = if self.lights.is_empty() {
            let towards = Vec3::new(-0.45, 0.75, 0.5).normalize();
            lights[0] = GpuLight {
                position: [0.0, 0.0, 0.0, 0.0],
                direction: [-towards.x, -towards.y, -towards.z, 0.0],
                color: [intensity, intensity, intensity, 0.0],
                cone: [1.0, 0.0, 0.0, 0.0],
            };
            1
        } else {
            for (slot, l) in lights.iter_mut().zip(&self.lights) {
                let p = view.transform_point3(l.position);
                let d = view
                    .transform_vector3(l.direction)
                    .try_normalize()
                    .unwrap_or(Vec3::NEG_Z);
                let (kind, cone) = match l.kind {
                    super::LightKind::Directional => (0.0, [1.0, 0.0]),
                    super::LightKind::Point => (1.0, [1.0, 0.0]),
                    super::LightKind::Spot {
                        inner_cos,
                        outer_cos,
                    } => (2.0, [inner_cos, outer_cos]),
                };
                *slot = GpuLight {
                    position: [p.x, p.y, p.z, kind],
                    direction: [d.x, d.y, d.z, l.range.unwrap_or(0.0)],
                    color: [
                        l.color[0] * intensity,
                        l.color[1] * intensity,
                        l.color[2] * intensity,
                        0.0,
                    ],
                    cone: [cone[0], cone[1], 0.0, 0.0],
                };
            }
            self.lights.len()
        };
        let key = Vec3::new(
            -lights[0].direction[0],
            -lights[0].direction[1],
            -lights[0].direction[2],
        );
        // The key light's shadow: an orthographic view of the scene bounds for a directional
        // light, a perspective one for spots and points outside the bounds.
        let shadows_on = !matches!(params.get("shadows"), Some(ParamValue::Bool(false)));
        let world_from_view = view.inverse();
        let (key_kind, key_pos, key_dir) = match self.lights.first() {
            Some(l) => (l.kind, l.position, l.direction),
            None => (
                super::LightKind::Directional,
                Vec3::ZERO,
                world_from_view.transform_vector3(Vec3::new(
                    lights[0].direction[0],
                    lights[0].direction[1],
                    lights[0].direction[2],
                )),
            ),
        };
        let light_clip_from_world = light_matrix(key_kind, key_pos, key_dir, self.bounds);
        let shadow_matrix = light_clip_from_world.unwrap_or(Mat4::IDENTITY);
        let shadows = shadows_on && light_clip_from_world.is_some();
        let o = super::material::MaterialOverrides::from_params(params);
        let frame = FrameUniform {
            clip_from_world: (proj * view).to_cols_array_2d(),
            view_from_world: view.to_cols_array_2d(),
            light_dir_view: [key.x, key.y, key.z, 0.0],
            light_color: lights[0].color,
            ambient: [ambient, ambient, ambient, 0.0],
            background: [background[0], background[1], background[2], 1.0],
            depth: [camera.zfar, camera.znear, 0.0, 0.0],
            lights,
            light_count: [count as u32, 0, 0, 0],
            light_clip_from_world: shadow_matrix.to_cols_array_2d(),
            shadow_from_view: (shadow_matrix * world_from_view).to_cols_array_2d(),
            shadow: [
                f32::from(u8::from(shadows)),
                0.002,
                1.0 / SHADOW_SIZE as f32,
                0.0,
            ],
            override_tint: [o.tint[0], o.tint[1], o.tint[2], o.tint_mix],
            override_shade_color: [
                o.shade_color[0],
                o.shade_color[1],
                o.shade_color[2],
                o.shade_color_mix,
            ],
            override_terms: [o.diffuse_factor, o.shade_wrap, o.cangiante, o.dilute],
            override_mixes: [
                o.diffuse_factor_mix,
                o.shade_wrap_mix,
                o.cangiante_mix,
                o.dilute_mix,
            ],
            override_specular: [
                o.specular_transparency,
                o.specular_transparency_mix,
                0.0,
                0.0,
            ],
        };
        let frame_buffer = ctx
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("scene frame"),
                contents: bytemuck::bytes_of(&frame),
                usage: wgpu::BufferUsages::UNIFORM,
            });
        let frame_group = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("scene frame"),
            layout: &self.frame_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: frame_buffer.as_entire_binding(),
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
        if shadows && entry == "fs_surface" {
            let pipeline = self.pipeline(ctx, shader, "vs_shadow", &[])?.clone();
            let shadow_group = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("scene shadow frame"),
                layout: &self.shadow_layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: frame_buffer.as_entire_binding(),
                }],
            });
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("key light shadow"),
                color_attachments: &[],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.shadow_map,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &shadow_group, &[]);
            draw(&mut pass, self.meshes.iter().filter(|m| !m.proxy));
        }
        let pipeline = self.pipeline(ctx, shader, entry, &writes)?.clone();
        let control = entry == "fs_control";
        let has_proxies = self.meshes.iter().any(|m| m.proxy);
        let proxy_pipeline = if control && has_proxies {
            Some(self.pipeline(ctx, shader, "fs_proxy", &writes)?.clone())
        } else {
            None
        };
        let attachments: Vec<Option<wgpu::RenderPassColorAttachment>> = targets
            .iter()
            .map(|t| {
                t.map(|(view, _, clear)| wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: clear[0],
                            g: clear[1],
                            b: clear[2],
                            a: clear[3],
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })
            })
            .collect();
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(entry),
            color_attachments: &attachments,
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: zbuffer,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: timestamps,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &frame_group, &[]);
        // Objects first (M + N), then proxies added on top (P); proxies never reach colour
        // or depth.
        draw(&mut pass, self.meshes.iter().filter(|m| !m.proxy));
        if let Some(p) = &proxy_pipeline {
            pass.set_pipeline(p);
            draw(&mut pass, self.meshes.iter().filter(|m| m.proxy));
        }
        Ok(())
    }

    /// Clear values of the scene's outputs: the background colour, far depth, zero elsewhere.
    pub fn clear_value(&self, output: &str, params: &BTreeMap<String, ParamValue>) -> [f64; 4] {
        match output {
            "color" => {
                let b = param_color(params, "background", [0.9, 0.88, 0.84]);
                [f64::from(b[0]), f64::from(b[1]), f64::from(b[2]), 1.0]
            }
            "depth" => {
                let far = f64::from(self.camera.zfar);
                [far, far, far, far]
            }
            _ => [0.0; 4],
        }
    }
}

/// An 8-bit RGBA texture for sampling: sRGB-encoded colour, or linear data (normal maps).
fn upload_rgba8(
    ctx: &Context,
    label: &str,
    width: u32,
    height: u32,
    srgb: bool,
    rgba8: &[u8],
) -> wgpu::TextureView {
    ctx.device
        .create_texture_with_data(
            &ctx.queue,
            &wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: if srgb {
                    wgpu::TextureFormat::Rgba8UnormSrgb
                } else {
                    wgpu::TextureFormat::Rgba8Unorm
                },
                usage: wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            rgba8,
        )
        .create_view(&Default::default())
}

/// Draws meshes with their object bind groups (group 1).
fn draw<'a>(pass: &mut wgpu::RenderPass<'_>, meshes: impl Iterator<Item = &'a GpuMesh>) {
    for mesh in meshes {
        pass.set_bind_group(1, &mesh.bind_group, &[]);
        pass.set_vertex_buffer(0, mesh.vertices.slice(..));
        pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..mesh.count, 0, 0..1);
    }
}

/// The key light's view-projection for its shadow map, framing the scene bounds; `None` for a
/// point light inside the bounds (no single view sees the scene).
fn light_matrix(
    kind: super::LightKind,
    position: Vec3,
    direction: Vec3,
    bounds: (Vec3, Vec3),
) -> Option<Mat4> {
    let (min, max) = bounds;
    let center = (min + max) * 0.5;
    let radius = ((max - min).length() * 0.5).max(1e-3);
    let up_for = |d: Vec3| if d.y.abs() > 0.99 { Vec3::Z } else { Vec3::Y };
    match kind {
        super::LightKind::Directional => {
            let d = direction.try_normalize().unwrap_or(Vec3::NEG_Y);
            let eye = center - d * radius * 2.0;
            let view = Mat4::look_at_rh(eye, center, up_for(d));
            let proj = Mat4::orthographic_rh(
                -radius,
                radius,
                -radius,
                radius,
                radius * 0.01,
                radius * 4.0,
            );
            Some(proj * view)
        }
        super::LightKind::Spot { outer_cos, .. } => {
            let d = direction.try_normalize().unwrap_or(Vec3::NEG_Z);
            let fov = (2.0 * outer_cos.clamp(-1.0, 1.0).acos()).clamp(0.05, 3.0);
            let dist = (center - position).length();
            let near = (dist - radius).max(radius * 0.01);
            let view = Mat4::look_at_rh(position, position + d, up_for(d));
            Some(Mat4::perspective_rh(fov, 1.0, near, dist + radius) * view)
        }
        super::LightKind::Point => {
            let to = center - position;
            let dist = to.length();
            if dist <= radius * 1.05 {
                return None;
            }
            let d = to / dist;
            let fov = (2.0 * (radius / dist).asin() * 1.1).clamp(0.05, 3.0);
            let view = Mat4::look_at_rh(position, center, up_for(d));
            Some(Mat4::perspective_rh(fov, 1.0, dist - radius, dist + radius) * view)
        }
    }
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

/// The object uniform of a mesh drawn with a material (at its rest pose).
fn object_uniform(mesh: &super::Mesh, material: &super::Material) -> ObjectUniform {
    let p = &material.painterly;
    let model = match p.specular_model {
        super::material::SpecularModel::None => 0,
        super::material::SpecularModel::Blinn => 1,
        super::material::SpecularModel::Ward => 2,
    };
    let rgb = |c: [f32; 3]| [c[0], c[1], c[2], 0.0];
    ObjectUniform {
        world_from_mesh: mesh.world_from_mesh.to_cols_array_2d(),
        normal_from_mesh: mesh
            .world_from_mesh
            .inverse()
            .transpose()
            .to_cols_array_2d(),
        base_color: material.base_color,
        flags: [
            u32::from(material.base_color_texture.is_some()),
            u32::from(p.shade_override),
            model,
            u32::from(mesh.proxy.is_some()),
        ],
        shade_color: rgb(p.shade_color),
        paper_color: rgb(p.paper_color),
        light_terms: [
            p.diffuse_factor,
            p.shade_wrap,
            p.cangiante,
            p.cangiante_wrap,
        ],
        dilute_terms: [
            p.dilute,
            p.dilute_wrap,
            p.specular_roll_off,
            p.specular_diffusion,
        ],
        specular_terms: [
            p.specular_transparency,
            p.roll_off_u,
            p.roll_off_v,
            mesh.proxy.map(|x| x.feather).unwrap_or(0.0),
        ],
        noise: p.noise.map(|n| {
            if n.enabled {
                [
                    n.intensity / 100.0,
                    n.scale,
                    n.offset,
                    if n.three_d { 2.0 } else { 1.0 },
                ]
            } else {
                [0.0; 4]
            }
        }),
        normal_map: [
            f32::from(u8::from(material.normal_texture.is_some())),
            material.normal_scale * p.bump_depth,
            f32::from(u8::from(p.invert_u)),
            f32::from(u8::from(p.invert_v)),
        ],
        alpha: [material.alpha_cutoff.unwrap_or(-1.0), 0.0, 0.0, 0.0],
    }
}
