//! Scenes: glTF 2.0 import ([`load`]), the project's own scene generator ([`generate`]) and the
//! scene pass that fills the G-buffer and control maps ([`gpu`]).

pub mod animation;
pub mod art;
pub mod generate;
mod gltf;
pub(crate) mod gpu;
pub mod material;
pub mod variant;
pub mod view;

pub use self::gltf::{SceneError, load_from_bytes, load_gltf};

/// Imports a glTF file and applies its art-direction sidecar ([`art::path_for`]), when there
/// is one: what every render of the scene sees.
pub fn load(path: &std::path::Path) -> Result<Scene, SceneError> {
    let mut scene = load_gltf(path)?;
    let direction = art::SceneArt::of_scene(path)?;
    let warnings = direction.apply(&mut scene, &art::path_for(path).display().to_string());
    scene.warnings.extend(warnings);
    Ok(scene)
}

use glam::{Mat4, Vec3};

/// The four signed control maps of thesis Table 6.1, in G-buffer order.
pub const CONTROL_ATTRIBUTES: [&str; 4] = [
    "_CTRL_PIGMENT",
    "_CTRL_SUBSTRATE",
    "_CTRL_EDGE",
    "_CTRL_ABSTRACTION",
];

/// Vertex layout of the scene pass (96 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub uv: [f32; 2],
    /// pigment, substrate, edge, abstraction control values (rgba each).
    pub control: [[f32; 4]; 4],
}

#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    pub name: String,
    /// A proxy renders only into the control maps (thesis 6.1, P in M_fx = N + M + P).
    pub proxy: Option<Proxy>,
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
    pub material: Option<usize>,
    /// The rest pose (frame 0 of no animation).
    pub world_from_mesh: Mat4,
    /// The instance in [`Scene::rig`] that places the mesh (`None`: fixed at
    /// `world_from_mesh`).
    pub node: Option<usize>,
    /// Morph targets of the control attributes (keyframed control values), with the weights
    /// the mesh (or its node) gives; `None`: the controls are constant.
    pub morph: Option<ControlMorph>,
}

/// glTF morph targets (glTF 2.0 §3.7.2.2): each target holds per-vertex offsets of the
/// `_CTRL_*` attributes (keyframed control values), of `POSITION` and of `NORMAL`; a vertex is
/// its own value plus the sum of weight × offset over the targets, its normal renormalized.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlMorph {
    /// Per target, per control map, one offset per vertex (`None`: the target leaves it).
    pub targets: Vec<[Option<Vec<[f32; 4]>>; 4]>,
    /// Per target, position offsets (mesh space), one per vertex, if the target moves them.
    pub positions: Vec<Option<Vec<[f32; 4]>>>,
    /// Per target, normal offsets, one per vertex, if the target turns them.
    pub normals: Vec<Option<Vec<[f32; 4]>>>,
    /// The weights when no animation drives them.
    pub default_weights: Vec<f32>,
}

impl ControlMorph {
    /// The vertices morphed by `weights` (missing weights: 0).
    pub fn apply(&self, vertices: &[Vertex], weights: &[f32]) -> Vec<Vertex> {
        let mut out = vertices.to_vec();
        let mut turned = false;
        for (t, target) in self.targets.iter().enumerate() {
            let w = weights.get(t).copied().unwrap_or(0.0);
            if w == 0.0 || !w.is_finite() {
                continue;
            }
            for (map, offsets) in target.iter().enumerate() {
                let Some(offsets) = offsets else {
                    continue;
                };
                for (v, d) in out.iter_mut().zip(offsets) {
                    for (value, offset) in v.control[map].iter_mut().zip(d) {
                        *value += w * offset;
                    }
                }
            }
            if let Some(Some(offsets)) = self.positions.get(t) {
                for (v, d) in out.iter_mut().zip(offsets) {
                    for (p, o) in v.position.iter_mut().zip(d) {
                        *p += w * o;
                    }
                }
            }
            if let Some(Some(offsets)) = self.normals.get(t) {
                turned = true;
                for (v, d) in out.iter_mut().zip(offsets) {
                    for (n, o) in v.normal.iter_mut().zip(d) {
                        *n += w * o;
                    }
                }
            }
        }
        if turned {
            for v in &mut out {
                let n = glam::Vec3::from(v.normal);
                v.normal = n.try_normalize().unwrap_or(glam::Vec3::Y).to_array();
            }
        }
        out
    }
}

/// A proxy's settings, from its glTF node's `extras`: `{"proxy": true, "feather": 0.5}`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Proxy {
    /// Fades the proxy's controls where its surface turns away from the camera: weight =
    /// |N·V| / feather, clamped (0: no fade).
    pub feather: f32,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    pub name: String,
    /// Linear RGBA.
    pub base_color: [f32; 4],
    /// Index into [`Scene::textures`].
    pub base_color_texture: Option<usize>,
    /// Tangent-space normal map (linear) and glTF's `normalTexture.scale`.
    pub normal_texture: Option<usize>,
    pub normal_scale: f32,
    /// Specular weight map (linear; red channel), from `extras.specular_map`.
    pub specular_texture: Option<usize>,
    /// Fragments with alpha below this are not part of the surface (glTF `MASK`; `BLEND` is
    /// taken as a mask at MNPR's surface-mask cut-off, 0.5); `None`: opaque.
    pub alpha_cutoff: Option<f32>,
    pub painterly: material::Painterly,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            name: "default".to_string(),
            base_color: [0.8, 0.8, 0.8, 1.0],
            base_color_texture: None,
            normal_texture: None,
            normal_scale: 1.0,
            specular_texture: None,
            alpha_cutoff: None,
            painterly: material::Painterly::from_pbr(1.0, 0.0),
        }
    }
}

/// An 8-bit sRGB texture as stored in the file.
#[derive(Debug, Clone, PartialEq)]
pub struct Texture {
    pub width: u32,
    pub height: u32,
    pub rgba8: Vec<u8>,
    /// Colour (sRGB-encoded, decoded on sampling) or data such as normal maps (linear).
    pub srgb: bool,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    pub world_from_camera: Mat4,
    /// Vertical field of view in radians.
    pub yfov: f32,
    pub znear: f32,
    pub zfar: f32,
}

impl Camera {
    /// A camera that frames the bounds from the front, slightly above and to the right.
    pub fn framing(min: Vec3, max: Vec3) -> Camera {
        let center = (min + max) * 0.5;
        let radius = ((max - min).length() * 0.5).max(1e-3);
        let yfov = 40f32.to_radians();
        let distance = radius / (yfov * 0.5).sin() * 1.05;
        let dir = Vec3::new(0.45, 0.45, 1.0).normalize();
        let eye = center + dir * distance;
        let view = Mat4::look_at_rh(eye, center, Vec3::Y);
        Camera {
            world_from_camera: view.inverse(),
            yfov,
            znear: (distance - radius * 1.5).max(distance * 0.01),
            zfar: distance + radius * 2.0,
        }
    }

    pub fn view(&self) -> Mat4 {
        self.world_from_camera.inverse()
    }

    pub fn projection(&self, aspect: f32) -> Mat4 {
        Mat4::perspective_rh(self.yfov, aspect.max(1e-6), self.znear, self.zfar)
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LightKind {
    Directional,
    Point,
    /// Cosines of the inner and outer cone angles.
    Spot {
        inner_cos: f32,
        outer_cos: f32,
    },
}

/// A KHR_lights_punctual light placed in the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Light {
    pub kind: LightKind,
    /// Linear colour × intensity.
    pub color: [f32; 3],
    /// Distance where point and spot lights reach zero (`None`: unlimited).
    pub range: Option<f32>,
    /// World position (point, spot) and the direction the light points (directional, spot).
    pub position: Vec3,
    pub direction: Vec3,
    /// The node instance it hangs from (an index into the rig's nodes): an animation of the
    /// node moves it.
    pub node: Option<usize>,
}

/// Lights the scene pass evaluates; more are ignored with a warning.
pub const MAX_LIGHTS: usize = 4;

#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    pub meshes: Vec<Mesh>,
    pub materials: Vec<Material>,
    pub textures: Vec<Texture>,
    pub camera: Camera,
    /// Whether the camera came from the file (else it frames the bounds).
    pub camera_from_file: bool,
    pub bounds: (Vec3, Vec3),
    /// KHR_lights_punctual lights (empty: the scene pass uses its default key light).
    pub lights: Vec<Light>,
    /// Node hierarchy and glTF animations.
    pub rig: animation::Rig,
    /// The rig instance of the file's camera, when the camera came from the file.
    pub camera_node: Option<usize>,
    /// Problems that did not stop the import (unknown material keys, …).
    pub warnings: Vec<String>,
}
