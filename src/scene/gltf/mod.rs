//! glTF 2.0 import with every index, offset and count checked before it is used: a broken file
//! is an error naming the file and the element, never a panic or an out-of-bounds read.
//!
//! By concern: `buffers` (binary data and accessors), `materials` (materials and textures),
//! `nodes` (hierarchy, instancing limits, lights, camera), `primitives` (vertices, indices,
//! control morph targets), `animation` (keyframes).

mod animation;
mod buffers;
mod materials;
mod nodes;
mod primitives;

use crate::scene::animation::Rig;
use crate::scene::{Camera, Mesh, Scene};
use glam::Vec3;
use std::path::Path;

/// More than this many vertices or indices in one primitive is treated as a corrupt file.
const MAX_ELEMENTS: usize = 1 << 26;
/// Largest texture side accepted (the GPU limit of most adapters).
pub const MAX_TEXTURE_SIDE: u32 = 16384;

#[derive(Debug, thiserror::Error)]
#[error("{file}: {what}")]
pub struct SceneError {
    pub file: String,
    pub what: String,
}

fn err(file: &str, what: impl Into<String>) -> SceneError {
    SceneError {
        file: file.to_string(),
        what: what.into(),
    }
}

/// Imports a glTF file as it is, without its art-direction sidecar (see [`super::load`]).
pub fn load_gltf(path: &Path) -> Result<Scene, SceneError> {
    let shown = path.display().to_string();
    let bytes = crate::files::read(path, crate::files::MAX_BINARY_BYTES)
        .map_err(|e| err(&shown, format!("cannot read scene: {e}")))?;
    let folder = path.parent().map(Path::to_path_buf).unwrap_or_default();
    load_from_bytes(&bytes, &folder, &shown)
}

/// Imports a glTF or GLB file's bytes; external files resolve inside `folder`, errors and
/// warnings name `file`.
pub fn load_from_bytes(bytes: &[u8], folder: &Path, file: &str) -> Result<Scene, SceneError> {
    let gltf = gltf::Gltf::from_slice(bytes)
        .map_err(|e| err(file, format!("not a valid glTF 2.0 file: {e}")))?;
    let doc = &gltf.document;
    let raw = primitives::raw_json(doc, bytes);
    let buffers = buffers::Buffers::load(&gltf, folder, file)?;
    let mut warnings = Vec::new();
    let (materials, textures) = materials::read(doc, &buffers, folder, file, &mut warnings)?;
    let scene = doc
        .default_scene()
        .or_else(|| doc.scenes().next())
        .ok_or_else(|| err(file, "the file has no scene"))?;
    nodes::count_instances(doc, &scene, file)?;
    let walk = nodes::Walk {
        doc,
        buffers: &buffers,
        raw: &raw,
        file,
    };
    let placed = walk.scene(&scene, &mut warnings)?;
    if placed.meshes.iter().all(|m| m.proxy.is_some()) {
        return Err(err(file, "the scene has no triangle meshes (only proxies)"));
    }
    if placed.lights.len() > super::MAX_LIGHTS {
        warnings.push(format!(
            "the scene has {} lights; the scene pass evaluates the first {}",
            placed.lights.len(),
            super::MAX_LIGHTS
        ));
    }
    let rig = Rig {
        nodes: placed.rig_nodes,
        animations: animation::read_animations(doc, &buffers, file, &mut warnings)?,
    };
    let (min, max) = bounds(&rig, &placed.meshes, file)?;
    let (camera, camera_from_file) = match placed.camera {
        Some(found) => (file_camera(found, min, max), true),
        None => (Camera::framing(min, max), false),
    };
    // Base colour factors are linear already; textures stay sRGB and are decoded on the GPU.
    Ok(Scene {
        meshes: placed.meshes,
        materials,
        textures,
        camera,
        camera_from_file,
        bounds: (min, max),
        lights: placed.lights,
        rig,
        camera_node: if camera_from_file {
            placed.camera_node
        } else {
            None
        },
        warnings: warnings
            .into_iter()
            .map(|w| format!("{file}: {w}"))
            .collect(),
    })
}

/// Bounds of the drawn meshes over the whole animation (the shadow map and the framing camera
/// cover every frame), sampled at the keys' span in 32 steps.
fn bounds(rig: &Rig, meshes: &[Mesh], file: &str) -> Result<(Vec3, Vec3), SceneError> {
    let times: Vec<f32> = if rig.is_animated() {
        let duration = rig.duration();
        (0..=32).map(|k| duration * k as f32 / 32.0).collect()
    } else {
        vec![0.0]
    };
    let mut min = Vec3::splat(f32::INFINITY);
    let mut max = Vec3::splat(f32::NEG_INFINITY);
    for t in times {
        let worlds = rig.mesh_worlds(meshes, t);
        for (m, world) in meshes.iter().zip(worlds).filter(|(m, _)| m.proxy.is_none()) {
            for v in &m.vertices {
                let p = world.transform_point3(Vec3::from(v.position));
                min = min.min(p);
                max = max.max(p);
            }
        }
    }
    if !(min.is_finite() && max.is_finite()) {
        return Err(err(file, "vertex positions are not finite"));
    }
    Ok((min, max))
}

/// The file's camera; without a far plane, one beyond the scene's bounds.
fn file_camera(found: nodes::PlacedCamera, min: Vec3, max: Vec3) -> Camera {
    let (world, yfov, znear, zfar) = found;
    let radius = (max - min).length();
    let eye = world.transform_point3(Vec3::ZERO);
    let far = zfar.unwrap_or((eye - (min + max) * 0.5).length() + radius * 2.0);
    Camera {
        world_from_camera: world,
        yfov,
        znear,
        zfar: far.max(znear * 2.0),
    }
}
