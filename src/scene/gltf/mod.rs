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

thread_local! {
    /// Set while [`parse_guarded`] runs: its panics are reported as errors, not printed.
    static QUIET_PANICS: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs `f`, turning a panic inside it into `Err` with the panic's message. The panic hook
/// stays quiet for this thread while it runs, so the user sees the error, not a crash report.
fn guarded<T>(f: impl FnOnce() -> T + std::panic::UnwindSafe) -> Result<T, String> {
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !QUIET_PANICS.with(std::cell::Cell::get) {
                previous(info);
            }
        }));
    });
    let was_quiet = QUIET_PANICS.with(|q| q.replace(true));
    let result = std::panic::catch_unwind(f);
    QUIET_PANICS.with(|q| q.set(was_quiet));
    result.map_err(|payload| {
        payload
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| payload.downcast_ref::<&str>().map(|s| (*s).to_string()))
            .unwrap_or_else(|| "no message".to_string())
    })
}

/// `gltf::Gltf::from_slice`, whose validator indexes arrays with indices it has not checked
/// yet (a fuzzed file found one beyond [`check_position_accessors`]).
fn parse_guarded(bytes: &[u8]) -> Result<gltf::Gltf, String> {
    match guarded(|| gltf::Gltf::from_slice(bytes)) {
        Ok(parsed) => parsed.map_err(|e| e.to_string()),
        Err(why) => Err(format!(
            "the file refers to something it does not have (the glTF validator stopped: {why})"
        )),
    }
}

/// The `gltf` crate's validator indexes `accessors` with a primitive's POSITION before it
/// checks that index (and panics on a file whose index is past the end): check those first.
/// Anything else wrong with the JSON is left for the crate to report.
fn check_position_accessors(bytes: &[u8], file: &str) -> Result<(), SceneError> {
    let json: std::borrow::Cow<[u8]> = if bytes.starts_with(b"glTF") {
        match gltf::Glb::from_slice(bytes) {
            Ok(glb) => glb.json,
            Err(_) => return Ok(()),
        }
    } else {
        std::borrow::Cow::Borrowed(bytes)
    };
    let Ok(root) = serde_json::from_slice::<serde_json::Value>(&json) else {
        return Ok(());
    };
    let accessors = root["accessors"].as_array().map_or(0, Vec::len);
    let meshes = root["meshes"]
        .as_array()
        .map(Vec::as_slice)
        .unwrap_or_default();
    for (m, mesh) in meshes.iter().enumerate() {
        let primitives = mesh["primitives"]
            .as_array()
            .map(Vec::as_slice)
            .unwrap_or_default();
        for (p, primitive) in primitives.iter().enumerate() {
            if let Some(index) = primitive["attributes"]["POSITION"].as_u64()
                && index >= accessors as u64
            {
                return Err(err(
                    file,
                    format!(
                        "mesh {m} primitive {p}: POSITION names accessor {index}, but the file has {accessors} accessor(s)"
                    ),
                ));
            }
        }
    }
    Ok(())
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
///
/// The `gltf` crate unwraps some values a malformed file leaves invalid (it validates less
/// than it reads); the importer checks every such case it knows of first, and a panic from one
/// it does not is reported as an error naming the file, not as a crash.
pub fn load_from_bytes(bytes: &[u8], folder: &Path, file: &str) -> Result<Scene, SceneError> {
    match guarded(|| import_bytes(bytes, folder, file)) {
        Ok(result) => result,
        Err(why) => Err(err(
            file,
            format!("the importer stopped on something malformed it does not check yet ({why})"),
        )),
    }
}

fn import_bytes(bytes: &[u8], folder: &Path, file: &str) -> Result<Scene, SceneError> {
    let container = if buffers::check_glb(bytes, file)? {
        "the GLB's JSON chunk is not valid glTF 2.0"
    } else {
        "not a valid glTF 2.0 file"
    };
    check_position_accessors(bytes, file)?;
    let gltf = parse_guarded(bytes).map_err(|e| err(file, format!("{container}: {e}")))?;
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
    if placed.meshes.is_empty() {
        return Err(err(
            file,
            "the scene is empty: none of its nodes places a triangle mesh",
        ));
    }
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
        clip: 0,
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

/// Bounds of the drawn meshes over every clip of the animation (the shadow map and the
/// framing camera cover every frame of whichever clip plays), each sampled at its keys' span
/// in 32 steps.
fn bounds(rig: &Rig, meshes: &[Mesh], file: &str) -> Result<(Vec3, Vec3), SceneError> {
    let mut poses = Vec::new();
    for clip in 0..rig.animations.len().max(1) {
        let rig = Rig {
            clip,
            ..rig.clone()
        };
        let times: Vec<f32> = if rig.is_animated() {
            let duration = rig.duration();
            (0..=32).map(|k| duration * k as f32 / 32.0).collect()
        } else {
            vec![0.0]
        };
        poses.extend(times.into_iter().map(|t| rig.mesh_worlds(meshes, t)));
    }
    let mut min = Vec3::splat(f32::INFINITY);
    let mut max = Vec3::splat(f32::NEG_INFINITY);
    for worlds in poses {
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
