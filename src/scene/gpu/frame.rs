//! The scene pass as the executor records it: a scene's data ([`SceneGpu`]) drawn with the
//! long-lived pipelines ([`ScenePipelines`]). Preparing builds every pipeline and frame uniform
//! a plan's scene passes need; recording only writes the frame uniforms and encodes.

use super::pipelines::ScenePipelines;
use super::uniforms::{FrameUniform, GpuLight, light_matrix, light_rgb, param_color, param_f32};
use super::{SceneGpu, draw};
use crate::gpu::{Context, GpuError, ScenePass, ScenePassShape, SceneTarget};
use crate::graph::ParamValue;
use crate::registry::{KindShader, TargetFormat};
use crate::scene::material::MaterialOverrides;
use crate::scene::{LightKind, MAX_LIGHTS};
use glam::{Mat4, Vec3};
use std::collections::BTreeMap;

/// One uploaded scene and the device's scene pipelines, for one frame.
pub struct SceneFrame<'a> {
    pub pipelines: &'a mut ScenePipelines,
    pub scene: &'a mut SceneGpu,
}

/// The frame uniform of a scene pass at `size`, and whether the key light casts a shadow.
fn frame_uniform(
    scene: &SceneGpu,
    params: &BTreeMap<String, ParamValue>,
    size: (u32, u32),
    shadow_side: u32,
) -> (FrameUniform, bool) {
    let camera = scene.camera;
    let aspect = size.0 as f32 / size.1.max(1) as f32;
    let view = camera.view();
    let proj = camera.projection(aspect);
    let before = scene.prev_camera;
    let prev_clip_from_world = before.projection(aspect) * before.view();
    // Without KHR lights: a default key light above and to the left of the camera, so the
    // visible side is lit.
    let intensity = param_f32(params, "light_intensity", 1.0);
    let ambient = param_f32(params, "ambient", 0.25);
    let background = param_color(params, "background", [0.9, 0.88, 0.84]);
    let mut lights = [GpuLight::default(); MAX_LIGHTS];
    let count = if scene.lights.is_empty() {
        let towards = Vec3::new(-0.45, 0.75, 0.5).normalize();
        lights[0] = GpuLight {
            position: [0.0, 0.0, 0.0, 0.0],
            direction: [-towards.x, -towards.y, -towards.z, 0.0],
            color: light_rgb([1.0; 3], intensity),
            cone: [1.0, 0.0, 0.0, 0.0],
        };
        1
    } else {
        for (slot, l) in lights.iter_mut().zip(&scene.lights) {
            let p = view.transform_point3(l.position);
            let d = view
                .transform_vector3(l.direction)
                .try_normalize()
                .unwrap_or(Vec3::NEG_Z);
            let (kind, cone) = match l.kind {
                LightKind::Directional => (0.0, [1.0, 0.0]),
                LightKind::Point => (1.0, [1.0, 0.0]),
                LightKind::Spot {
                    inner_cos,
                    outer_cos,
                } => (2.0, [inner_cos, outer_cos]),
            };
            *slot = GpuLight {
                position: [p.x, p.y, p.z, kind],
                direction: [d.x, d.y, d.z, l.range.unwrap_or(0.0)],
                color: light_rgb(l.color, intensity),
                cone: [cone[0], cone[1], 0.0, 0.0],
            };
        }
        scene.lights.len()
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
    let (key_kind, key_pos, key_dir) = match scene.lights.first() {
        Some(l) => (l.kind, l.position, l.direction),
        None => (
            LightKind::Directional,
            Vec3::ZERO,
            world_from_view.transform_vector3(Vec3::new(
                lights[0].direction[0],
                lights[0].direction[1],
                lights[0].direction[2],
            )),
        ),
    };
    let light_clip_from_world = light_matrix(key_kind, key_pos, key_dir, scene.bounds);
    let shadow_matrix = light_clip_from_world.unwrap_or(Mat4::IDENTITY);
    let shadows = shadows_on && light_clip_from_world.is_some();
    let o = MaterialOverrides::from_params(params);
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
            1.0 / shadow_side as f32,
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
        prev_clip_from_world: prev_clip_from_world.to_cols_array_2d(),
        viewport: [size.0 as f32, size.1 as f32, 0.0, 0.0],
    };
    (frame, shadows)
}

impl ScenePass for SceneFrame<'_> {
    /// Clear values of the scene's outputs: the background colour, far depth, zero elsewhere.
    fn clear_value(&self, output: &str, params: &BTreeMap<String, ParamValue>) -> [f64; 4] {
        match output {
            "color" => {
                let b = param_color(params, "background", [0.9, 0.88, 0.84]);
                [f64::from(b[0]), f64::from(b[1]), f64::from(b[2]), 1.0]
            }
            "depth" => {
                let far = f64::from(self.scene.camera.zfar);
                [far, far, far, far]
            }
            _ => [0.0; 4],
        }
    }

    fn prepare(
        &mut self,
        ctx: &Context,
        shader: &KindShader,
        pass: &ScenePassShape<'_>,
    ) -> Result<(), GpuError> {
        // Only the surface pass draws (and reads) the shadow.
        let shadow_side = if pass.entry == "fs_surface" {
            super::uniforms::shadow_size(pass.size, pass.tier, ctx.max_texture_side())
        } else {
            self.pipelines.shadow_size
        };
        self.pipelines.prepare(
            ctx,
            shader,
            self.scene.features,
            pass.entry,
            pass.writes,
            pass.ordinal,
            shadow_side,
        )
    }

    /// The frame uniform this pass would write (camera, lights, parameters, shadow map side)
    /// and the scene's generation (uploads, art-direction edits, poses): what the pass's
    /// pixels depend on besides its targets' formats.
    fn content_key(
        &self,
        entry: &str,
        size: (u32, u32),
        params: &BTreeMap<String, ParamValue>,
    ) -> u64 {
        use std::hash::{Hash, Hasher};
        let (frame, shadows) = frame_uniform(self.scene, params, size, self.pipelines.shadow_size);
        let mut h = std::collections::hash_map::DefaultHasher::new();
        entry.hash(&mut h);
        bytemuck::bytes_of(&frame).hash(&mut h);
        shadows.hash(&mut h);
        self.scene.generation.hash(&mut h);
        h.finish()
    }

    /// Records one geometry pass. `targets[i]` is the view for output location `i`, if needed.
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
    ) -> Result<(), GpuError> {
        let writes: Vec<Option<TargetFormat>> = targets.iter().map(|t| t.map(|t| t.1)).collect();
        let features = self.scene.features;
        let (frame, shadows) = frame_uniform(self.scene, params, size, self.pipelines.shadow_size);
        let binding = self.pipelines.frames.get_mut(ordinal).ok_or_else(|| {
            GpuError::Other(format!(
                "scene pass {ordinal} (`{entry}`) was not prepared before recording"
            ))
        })?;
        // Each write is a staging allocation and copy on the CPU: skip it when unchanged.
        if binding.written.as_ref().map(bytemuck::bytes_of) != Some(bytemuck::bytes_of(&frame)) {
            ctx.queue
                .write_buffer(&binding.buffer, 0, bytemuck::bytes_of(&frame));
            binding.written = Some(frame);
        }
        let binding = &self.pipelines.frames[ordinal];
        if shadows && entry == "fs_surface" {
            let pipeline = self.pipelines.get(shader, features, "vs_shadow", &[])?;
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("key light shadow"),
                color_attachments: &[],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.pipelines.shadow_map,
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
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &binding.shadow_group, &[]);
            draw(&mut pass, self.scene.meshes.iter().filter(|m| !m.proxy));
        }
        let pipeline = self.pipelines.get(shader, features, entry, &writes)?;
        let control = entry == "fs_control";
        let has_proxies = self.scene.meshes.iter().any(|m| m.proxy);
        let proxy_pipeline = if control && has_proxies {
            Some(self.pipelines.get(shader, features, "fs_proxy", &writes)?)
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
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &binding.frame_group, &[]);
        // Objects first (M + N), then proxies added on top (P); proxies never reach colour
        // or depth.
        draw(&mut pass, self.scene.meshes.iter().filter(|m| !m.proxy));
        if let Some(p) = &proxy_pipeline {
            pass.set_pipeline(p);
            draw(&mut pass, self.scene.meshes.iter().filter(|m| m.proxy));
        }
        Ok(())
    }
}
