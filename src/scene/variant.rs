//! Scene shader variants: the material features a scene's objects use. Each feature that no
//! object uses leaves its code out of the scene shader (a naga_oil `#ifdef` in
//! `shaders/scene/scene.wgsl`), so a plain glTF runs a plain shader. The registry composes
//! the variants (`registry::SceneVariants`); this module says which one a scene needs.

use super::Scene;
use super::material::SpecularModel;

pub use crate::registry::SceneFeatures;

impl SceneFeatures {
    /// The features the objects of `scene` use.
    pub fn of(scene: &Scene) -> Self {
        // Meshes without a material use the default one.
        let default = super::Material::default();
        let mut f = SceneFeatures {
            proxies: scene.meshes.iter().any(|m| m.proxy.is_some()),
            ..Default::default()
        };
        for mesh in &scene.meshes {
            let m = mesh
                .material
                .and_then(|i| scene.materials.get(i))
                .unwrap_or(&default);
            let p = &m.painterly;
            f.specular |= p.specular_model != SpecularModel::None;
            f.ward |= p.specular_model == SpecularModel::Ward;
            f.normal_maps |= m.normal_texture.is_some();
            f.specular_maps |= m.specular_texture.is_some();
            f.alpha |= m.alpha_cutoff.is_some();
            f.noise |= p
                .noise
                .iter()
                .any(|n| n.enabled && (n.intensity != 0.0 || n.offset != 0.0));
        }
        f
    }
}
