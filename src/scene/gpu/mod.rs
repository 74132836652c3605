//! The scene pass on the GPU: meshes uploaded once, drawn into the G-buffer (surface entry)
//! or the control maps (control entry), with only the attachments the plan needs.
//!
//! Long-lived state ([`ScenePipelines`]: layouts, shadow map, pipelines) is kept apart from a
//! scene's data ([`SceneGpu`]: buffers, textures, pose), so that uploading another scene, or
//! the same one again, builds no pipeline.

mod frame;
mod pipelines;
mod uniforms;

pub use frame::SceneFrame;
pub use pipelines::ScenePipelines;

use super::{Scene, Vertex};
use crate::gpu::{Context, GpuError};
use crate::registry::SceneFeatures;
use glam::Vec3;
use uniforms::object_uniform;
use wgpu::util::DeviceExt;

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

/// A scene uploaded to the GPU: its meshes, materials, lights and animation.
pub struct SceneGpu {
    meshes: Vec<GpuMesh>,
    bounds: (Vec3, Vec3),
    pub camera: super::Camera,
    /// The camera one frame earlier (the motion target); the same as `camera` when it does
    /// not move.
    pub prev_camera: super::Camera,
    lights: Vec<super::Light>,
    rig: super::animation::Rig,
    camera_node: Option<usize>,
    /// The time and frame interval the object uniforms hold the pose of (`None`: the rest
    /// pose).
    posed_at: Option<(f32, f32)>,
    /// The material features the scene uses: its shader variant.
    pub features: SceneFeatures,
    /// Changes whenever what the scene pass draws changes besides the frame uniform (another
    /// upload, an in-place art-direction update, a new pose): the pass cache's scene key.
    pub(crate) generation: u64,
}

/// Gives every upload its own range of generations.
static UPLOADS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

fn first_generation() -> u64 {
    UPLOADS.fetch_add(1, std::sync::atomic::Ordering::Relaxed) << 32
}

impl SceneGpu {
    /// World-space bounds of the scene (min, max).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.bounds
    }

    /// Uploads `scene`'s meshes and textures; their bind groups use `pipelines`' layouts.
    pub fn upload(
        ctx: &Context,
        scene: &Scene,
        pipelines: &ScenePipelines,
    ) -> Result<SceneGpu, GpuError> {
        let device = &ctx.device;
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("base colour"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let textures = upload_textures(ctx, scene)?;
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
                layout: &pipelines.object_layout,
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
            bounds: scene.bounds,
            features: SceneFeatures::of(scene),
            camera: scene.camera,
            prev_camera: scene.camera,
            lights: scene
                .lights
                .iter()
                .take(super::MAX_LIGHTS)
                .copied()
                .collect(),
            rig: scene.rig.clone(),
            camera_node: scene.camera_node,
            posed_at: None,
            generation: first_generation(),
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
        if !same_textures || !same_shape || SceneFeatures::of(new) != self.features {
            return false;
        }
        let default_material = crate::scene::Material::default();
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
        self.generation += 1;
        true
    }

    /// Chooses the animation that plays (an index into the file's animations).
    pub fn set_clip(&mut self, clip: usize) {
        if self.rig.clip != clip {
            self.rig.clip = clip;
            // Posed again at the next render, even at the same time and even when the new
            // clip moves nothing (its rest pose replaces the old clip's).
            self.posed_at = Some((f32::NAN, f32::NAN));
        }
    }

    /// Whether the scene has glTF animations.
    pub fn is_animated(&self) -> bool {
        self.rig.is_animated()
    }

    /// The time of the scene's last key (seconds).
    pub fn duration(&self) -> f32 {
        self.rig.duration()
    }

    /// Poses the animated scene at `time` (seconds), and one frame earlier (`interval`
    /// seconds before: the motion target's previous frame): rewrites the matrices of the
    /// meshes' object uniforms, and returns the file camera at both times (`rest`: the
    /// file's camera, for a camera that is not animated or not from the file).
    pub fn pose(
        &mut self,
        ctx: &Context,
        time: f32,
        interval: f32,
        rest: crate::scene::Camera,
    ) -> (crate::scene::Camera, crate::scene::Camera) {
        if !self.rig.is_animated() && self.posed_at.is_none() {
            return (rest, rest);
        }
        let world = self.rig.pose(time);
        let before = self.rig.pose(time - interval);
        if self.posed_at != Some((time, interval)) {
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
                let earlier = mesh.node.and_then(|n| before.get(n)).unwrap_or(m);
                ctx.queue.write_buffer(
                    &mesh.uniform,
                    uniforms::PREV_WORLD_OFFSET,
                    bytemuck::cast_slice(&earlier.to_cols_array_2d()),
                );
            }
            // KHR lights move with their nodes: the light looks down the node's -Z.
            for light in &mut self.lights {
                if let Some(m) = light.node.and_then(|n| world.get(n)) {
                    light.position = m.transform_point3(glam::Vec3::ZERO);
                    light.direction = m
                        .transform_vector3(glam::Vec3::NEG_Z)
                        .try_normalize()
                        .unwrap_or(glam::Vec3::NEG_Z);
                }
            }
            self.posed_at = Some((time, interval));
            self.generation += 1;
        }
        let camera_at = |pose: &[glam::Mat4]| match self.camera_node.and_then(|n| pose.get(n)) {
            Some(m) => crate::scene::Camera {
                world_from_camera: *m,
                ..rest
            },
            None => rest,
        };
        (camera_at(&world), camera_at(&before))
    }
}

/// The scene's textures on the GPU, each checked against the adapter's size limit.
fn upload_textures(ctx: &Context, scene: &Scene) -> Result<Vec<wgpu::TextureView>, GpuError> {
    let limit = ctx.max_texture_side();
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
    Ok(textures)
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
