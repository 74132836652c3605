//! Scene shader variants: the material features a scene's objects use. Each feature that no
//! object uses leaves its code out of the scene shader (a naga_oil `#ifdef` in
//! `shaders/scene/scene.wgsl`), so a plain glTF runs a plain shader.
//!
//! ```
//! use atelier::scene::variant::SceneFeatures;
//! let plain = SceneFeatures::default();
//! assert_eq!(plain.key(), "plain");
//! assert_eq!(SceneFeatures::all().defs().len(), 7);
//! ```

use super::Scene;
use super::material::SpecularModel;
use crate::registry::ShaderLibrary;
use std::collections::HashMap;
use std::path::Path;
use std::sync::{Arc, Mutex, OnceLock};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct SceneFeatures {
    /// Some object has a highlight (Blinn or Ward).
    pub specular: bool,
    /// Some object uses Ward's anisotropic highlight.
    pub ward: bool,
    pub normal_maps: bool,
    pub specular_maps: bool,
    /// Some material cuts its surface by alpha (glTF MASK or BLEND).
    pub alpha: bool,
    /// Some material adds procedural noise to a control channel.
    pub noise: bool,
    pub proxies: bool,
}

impl SceneFeatures {
    /// Every feature: the variant the registry validates.
    pub fn all() -> Self {
        SceneFeatures {
            specular: true,
            ward: true,
            normal_maps: true,
            specular_maps: true,
            alpha: true,
            noise: true,
            proxies: true,
        }
    }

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

    /// The shader defs of this variant.
    pub fn defs(&self) -> Vec<&'static str> {
        let mut d = Vec::new();
        for (on, name) in [
            (self.specular, "SPECULAR"),
            (self.ward, "WARD"),
            (self.normal_maps, "NORMAL_MAP"),
            (self.specular_maps, "SPECULAR_MAP"),
            (self.alpha, "ALPHA"),
            (self.noise, "NOISE"),
            (self.proxies, "PROXY"),
        ] {
            if on {
                d.push(name);
            }
        }
        d
    }

    /// A readable key: the features used, joined by `+`, or `plain`.
    pub fn key(&self) -> String {
        let d = self.defs();
        if d.is_empty() {
            "plain".to_string()
        } else {
            d.iter()
                .map(|s| s.to_ascii_lowercase())
                .collect::<Vec<_>>()
                .join("+")
        }
    }
}

type VariantCache = Mutex<HashMap<(u64, SceneFeatures), Arc<naga::Module>>>;

/// The scene shader's module for a variant, composed once per (full shader, features) pair and
/// kept for the process.
pub fn module(
    shaders_root: &Path,
    file: &Path,
    full_hash: u64,
    features: SceneFeatures,
) -> Result<Arc<naga::Module>, String> {
    static CACHE: OnceLock<VariantCache> = OnceLock::new();
    let cache = CACHE.get_or_init(Default::default);
    let key = (full_hash, features);
    if let Some(m) = cache.lock().ok().and_then(|c| c.get(&key).cloned()) {
        return Ok(m);
    }
    let source = crate::input_file::read_to_string(file)
        .map_err(|e| format!("{}: cannot read the scene shader: {e}", file.display()))?;
    let mut library = ShaderLibrary::load(shaders_root).map_err(|d| {
        d.iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join("; ")
    })?;
    let composed = library
        .compose_variant(&source, file, &features.defs())
        .map_err(|d| format!("scene shader variant `{}`: {d}", features.key()))?;
    let module = Arc::new(composed.module);
    if let Ok(mut c) = cache.lock() {
        c.insert(key, module.clone());
    }
    Ok(module)
}
