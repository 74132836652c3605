//! The uniform blocks of the scene shader (`shaders/scene/scene.wgsl`), laid out as WGSL
//! reads them, and the values that fill them.

use crate::graph::ParamValue;
use crate::scene::{LightKind, MAX_LIGHTS, Material, Mesh};
use glam::{Mat4, Vec3};
use std::collections::BTreeMap;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct FrameUniform {
    pub(super) clip_from_world: [[f32; 4]; 4],
    pub(super) view_from_world: [[f32; 4]; 4],
    pub(super) light_dir_view: [f32; 4],
    pub(super) light_color: [f32; 4],
    pub(super) ambient: [f32; 4],
    pub(super) background: [f32; 4],
    /// x: far plane (background depth)
    pub(super) depth: [f32; 4],
    pub(super) lights: [GpuLight; MAX_LIGHTS],
    /// x: number of lights in use
    pub(super) light_count: [u32; 4],
    /// World → the key light's clip space (the shadow pass).
    pub(super) light_clip_from_world: [[f32; 4]; 4],
    /// View → the key light's clip space (shadow lookups).
    pub(super) shadow_from_view: [[f32; 4]; 4],
    /// x: shadows on, y: depth bias, z: shadow-map texel size
    pub(super) shadow: [f32; 4],
    /// The style's material overrides (`material::MaterialOverrides`): rgb tint, a its mix.
    pub(super) override_tint: [f32; 4],
    /// rgb: C_s; a: its mix.
    pub(super) override_shade_color: [f32; 4],
    /// d_f, s_w, c, d.
    pub(super) override_terms: [f32; 4],
    /// The mixes of `override_terms`.
    pub(super) override_mixes: [f32; 4],
    /// x: specular transparency, y: its mix.
    pub(super) override_specular: [f32; 4],
    /// The camera one frame earlier (the motion target).
    pub(super) prev_clip_from_world: [[f32; 4]; 4],
    /// xy: the pass's size in pixels.
    pub(super) viewport: [f32; 4],
}

/// Side of the key light's shadow map for a scene pass of `size` at `tier`, within the
/// adapter's `limit`. The map follows the picture: about one texel per output pixel along the
/// long side at `final` (so a shadow's edge is as sharp at 4k as at 1080p, and a thumbnail
/// does not fill a 2048² map), half that at `draft`, three quarters at `preview` and two at
/// `reference`; rounded up to a multiple of 256, at least 1024 (a small picture's shadows keep
/// their shape) and at most 8192.
pub fn shadow_size(size: (u32, u32), tier: crate::registry::Tier, limit: u32) -> u32 {
    use crate::registry::Tier;
    let texels_per_pixel = match tier {
        Tier::Draft => 0.5,
        Tier::Preview => 0.75,
        Tier::Final => 1.0,
        Tier::Reference => 2.0,
    };
    let long = f64::from(size.0.max(size.1));
    let wanted = (long * texels_per_pixel / 256.0).ceil() as u32 * 256;
    wanted.clamp(1024, 8192).min(limit.max(1))
}

/// A light in view space (`Light` in scene.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct GpuLight {
    /// xyz: position; w: 0 directional, 1 point, 2 spot
    pub(super) position: [f32; 4],
    /// xyz: the direction the light points; w: range (0: unlimited)
    pub(super) direction: [f32; 4],
    /// rgb: colour × intensity
    pub(super) color: [f32; 4],
    /// x: cos inner cone, y: cos outer cone
    pub(super) cone: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct ObjectUniform {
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
    /// The mesh's placement one frame earlier (the motion target).
    prev_world_from_mesh: [[f32; 4]; 4],
}

/// Where in the object uniform the previous placement lies (the pose rewrites it).
pub(super) const PREV_WORLD_OFFSET: u64 =
    std::mem::offset_of!(ObjectUniform, prev_world_from_mesh) as u64;

pub(super) fn param_f32(params: &BTreeMap<String, ParamValue>, name: &str, default: f32) -> f32 {
    params
        .get(name)
        .and_then(ParamValue::as_f64)
        .map(|v| v as f32)
        .unwrap_or(default)
}

/// Largest light colour component the scene pass is given: the largest half float, the
/// format of its targets (the importer clamps colour × intensity to the same bound with a
/// warning; this keeps the `light_intensity` factor from pushing it past).
const MAX_LIGHT_RGB: f32 = 65504.0;

/// A light's colour scaled by the scene node's `light_intensity`, multiplied in f64 and
/// clamped to [0, MAX_LIGHT_RGB], so that no product is infinite (∞ × 0 is NaN on the GPU).
pub(super) fn light_rgb(color: [f32; 3], intensity: f32) -> [f32; 4] {
    let c = color.map(|v| {
        let v = f64::from(v) * f64::from(intensity);
        if v.is_nan() {
            0.0
        } else {
            v.clamp(0.0, f64::from(MAX_LIGHT_RGB)) as f32
        }
    });
    [c[0], c[1], c[2], 0.0]
}

pub(super) fn param_color(
    params: &BTreeMap<String, ParamValue>,
    name: &str,
    default: [f32; 3],
) -> [f32; 3] {
    match params.get(name) {
        Some(ParamValue::Vector(v)) if v.len() >= 3 => [v[0] as f32, v[1] as f32, v[2] as f32],
        _ => default,
    }
}

/// The key light's view-projection for its shadow map, framing the scene bounds; `None` for a
/// point light inside the bounds (no single view sees the scene).
pub(super) fn light_matrix(
    kind: LightKind,
    position: Vec3,
    direction: Vec3,
    bounds: (Vec3, Vec3),
) -> Option<Mat4> {
    let (min, max) = bounds;
    let center = (min + max) * 0.5;
    let radius = ((max - min).length() * 0.5).max(1e-3);
    let up_for = |d: Vec3| if d.y.abs() > 0.99 { Vec3::Z } else { Vec3::Y };
    match kind {
        LightKind::Directional => {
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
        LightKind::Spot { outer_cos, .. } => {
            let d = direction.try_normalize().unwrap_or(Vec3::NEG_Z);
            let fov = (2.0 * outer_cos.clamp(-1.0, 1.0).acos()).clamp(0.05, 3.0);
            let dist = (center - position).length();
            let near = (dist - radius).max(radius * 0.01);
            let view = Mat4::look_at_rh(position, position + d, up_for(d));
            Some(Mat4::perspective_rh(fov, 1.0, near, dist + radius) * view)
        }
        LightKind::Point => {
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

/// The object uniform of a mesh drawn with a material (at its rest pose).
pub(super) fn object_uniform(mesh: &Mesh, material: &Material) -> ObjectUniform {
    let p = &material.painterly;
    let model = match p.specular_model {
        crate::scene::material::SpecularModel::None => 0,
        crate::scene::material::SpecularModel::Blinn => 1,
        crate::scene::material::SpecularModel::Ward => 2,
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
        prev_world_from_mesh: mesh.world_from_mesh.to_cols_array_2d(),
    }
}

#[cfg(test)]
mod tests {
    use super::shadow_size;
    use crate::registry::Tier;

    #[test]
    fn the_shadow_map_follows_the_output_size_and_the_tier() {
        // One texel per pixel of the long side at final, rounded up to 256.
        assert_eq!(shadow_size((1920, 1080), Tier::Final, 16384), 2048);
        assert_eq!(shadow_size((3840, 2160), Tier::Final, 16384), 3840);
        assert_eq!(shadow_size((1080, 1920), Tier::Final, 16384), 2048);
        assert_eq!(shadow_size((1920, 1080), Tier::Draft, 16384), 1024);
        assert_eq!(shadow_size((1920, 1080), Tier::Preview, 16384), 1536);
        assert_eq!(shadow_size((1920, 1080), Tier::Reference, 16384), 3840);
        // Small pictures keep a 1024 map, huge ones stop at 8192 or the adapter's limit.
        assert_eq!(shadow_size((16, 16), Tier::Final, 16384), 1024);
        assert_eq!(shadow_size((16384, 9216), Tier::Reference, 16384), 8192);
        assert_eq!(shadow_size((7680, 4320), Tier::Final, 4096), 4096);
    }
}
