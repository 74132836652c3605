//! glTF 2.0 import with every index, offset and count checked before it is used: a broken file
//! is an error naming the file and the element, never a panic or an out-of-bounds read.

use super::material::Painterly;
use super::{CONTROL_ATTRIBUTES, Camera, Light, LightKind, Material, Mesh, Scene, Texture, Vertex};
use glam::{Mat4, Vec3};
use std::path::{Path, PathBuf};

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
    let bytes = crate::input_file::read(path, crate::input_file::MAX_BINARY_BYTES)
        .map_err(|e| err(&shown, format!("cannot read scene: {e}")))?;
    let folder = path.parent().map(Path::to_path_buf).unwrap_or_default();
    load_from_bytes(&bytes, &folder, &shown)
}

/// Resolves a URI relative to the scene's folder, refusing paths that leave it.
fn external(folder: &Path, uri: &str, file: &str) -> Result<PathBuf, SceneError> {
    if uri.contains("://") {
        return Err(err(
            file,
            format!("`{uri}`: only data URIs and relative files are supported"),
        ));
    }
    let decoded = uri.replace("%20", " ");
    crate::registry::contained_path(folder, &decoded)
        .map_err(|e| err(file, format!("file reference {e}")))
}

fn data_uri(uri: &str) -> Option<Result<Vec<u8>, String>> {
    use base64::Engine;
    let rest = uri.strip_prefix("data:")?;
    let (_, payload) = rest.split_once(";base64,")?;
    Some(
        base64::engine::general_purpose::STANDARD
            .decode(payload)
            .map_err(|e| e.to_string()),
    )
}

struct Buffers {
    data: Vec<Vec<u8>>,
}

impl Buffers {
    /// The bytes of an accessor, checked against its view and buffer: (bytes, stride, count).
    fn accessor<'a>(
        &'a self,
        a: &gltf::Accessor,
        file: &str,
    ) -> Result<(&'a [u8], usize, usize), SceneError> {
        let what = format!("accessor {}", a.index());
        if a.sparse().is_some() {
            return Err(err(
                file,
                format!("{what}: sparse accessors are not supported"),
            ));
        }
        let view = a
            .view()
            .ok_or_else(|| err(file, format!("{what} has no buffer view")))?;
        let buffer = self.data.get(view.buffer().index()).ok_or_else(|| {
            err(
                file,
                format!("{what}: buffer {} is missing", view.buffer().index()),
            )
        })?;
        let count = a.count();
        if count > MAX_ELEMENTS {
            return Err(err(
                file,
                format!("{what}: count {count} is absurd (limit {MAX_ELEMENTS})"),
            ));
        }
        let elem = a.size();
        let stride = view.stride().unwrap_or(elem);
        if stride < elem {
            return Err(err(
                file,
                format!("{what}: stride {stride} is smaller than its element ({elem} bytes)"),
            ));
        }
        let needed = if count == 0 {
            0
        } else {
            stride * (count - 1) + elem
        };
        let view_end = view.offset().checked_add(view.length());
        if view_end.is_none_or(|end| end > buffer.len()) {
            return Err(err(
                file,
                format!(
                    "buffer view {} (offset {}, length {}) runs past the end of buffer {} ({} bytes)",
                    view.index(),
                    view.offset(),
                    view.length(),
                    view.buffer().index(),
                    buffer.len()
                ),
            ));
        }
        if a.offset()
            .checked_add(needed)
            .is_none_or(|end| end > view.length())
        {
            return Err(err(
                file,
                format!(
                    "{what} ({count} elements of {elem} bytes at offset {}) runs past buffer view {} ({} bytes)",
                    a.offset(),
                    view.index(),
                    view.length()
                ),
            ));
        }
        let start = view.offset() + a.offset();
        Ok((&buffer[start..start + needed], stride, count))
    }

    fn floats(
        &self,
        a: &gltf::Accessor,
        file: &str,
        dims: &[gltf::accessor::Dimensions],
    ) -> Result<Vec<[f32; 4]>, SceneError> {
        if a.data_type() != gltf::accessor::DataType::F32 {
            return Err(err(
                file,
                format!(
                    "accessor {} must hold 32-bit floats (found {:?})",
                    a.index(),
                    a.data_type()
                ),
            ));
        }
        if !dims.contains(&a.dimensions()) {
            return Err(err(
                file,
                format!(
                    "accessor {} has type {:?}; expected one of {dims:?}",
                    a.index(),
                    a.dimensions()
                ),
            ));
        }
        let n = a.dimensions().multiplicity();
        let (bytes, stride, count) = self.accessor(a, file)?;
        let mut out = Vec::with_capacity(count);
        for i in 0..count {
            let mut v = [0.0f32; 4];
            for (k, slot) in v.iter_mut().enumerate().take(n) {
                let at = i * stride + k * 4;
                *slot =
                    f32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]]);
            }
            out.push(v);
        }
        Ok(out)
    }

    fn indices(&self, a: &gltf::Accessor, file: &str) -> Result<Vec<u32>, SceneError> {
        use gltf::accessor::DataType;
        if a.dimensions() != gltf::accessor::Dimensions::Scalar {
            return Err(err(
                file,
                format!("index accessor {} must be SCALAR", a.index()),
            ));
        }
        let (bytes, stride, count) = self.accessor(a, file)?;
        let mut out = Vec::with_capacity(count);
        for i in 0..count {
            let at = i * stride;
            out.push(match a.data_type() {
                DataType::U8 => u32::from(bytes[at]),
                DataType::U16 => u32::from(u16::from_le_bytes([bytes[at], bytes[at + 1]])),
                DataType::U32 => {
                    u32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]])
                }
                other => {
                    return Err(err(
                        file,
                        format!("index accessor {} has component type {other:?}", a.index()),
                    ));
                }
            });
        }
        Ok(out)
    }
}

fn decode_image(bytes: &[u8], file: &str, what: &str) -> Result<Texture, SceneError> {
    let reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| err(file, format!("{what}: {e}")))?;
    let (w, h) = reader
        .into_dimensions()
        .map_err(|e| err(file, format!("{what}: cannot read the image header: {e}")))?;
    if w == 0 || h == 0 || w > MAX_TEXTURE_SIDE || h > MAX_TEXTURE_SIDE {
        return Err(err(
            file,
            format!("{what} is {w}x{h} px; textures must be 1..={MAX_TEXTURE_SIDE} px per side"),
        ));
    }
    let reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| err(file, format!("{what}: {e}")))?;
    let img = reader
        .decode()
        .map_err(|e| err(file, format!("{what}: cannot decode: {e}")))?;
    let rgba = img.to_rgba8();
    Ok(Texture {
        width: rgba.width(),
        height: rgba.height(),
        rgba8: rgba.into_raw(),
        srgb: true,
    })
}

pub fn load_from_bytes(bytes: &[u8], folder: &Path, file: &str) -> Result<Scene, SceneError> {
    let gltf = gltf::Gltf::from_slice(bytes)
        .map_err(|e| err(file, format!("not a valid glTF 2.0 file: {e}")))?;
    let doc = &gltf.document;
    // The JSON as written: the `gltf` crate models only POSITION, NORMAL and TANGENT in morph
    // targets, and the control attributes' targets are read from here. Parsed a second time
    // only when some primitive has morph targets.
    let has_targets = doc
        .meshes()
        .any(|m| m.primitives().any(|p| p.morph_targets().len() > 0));
    let raw: serde_json::Value = if !has_targets {
        serde_json::Value::Null
    } else {
        let json: std::borrow::Cow<[u8]> = if bytes.starts_with(b"glTF") {
            gltf::Glb::from_slice(bytes)
                .map(|g| g.json)
                .unwrap_or(std::borrow::Cow::Borrowed(bytes))
        } else {
            std::borrow::Cow::Borrowed(bytes)
        };
        serde_json::from_slice(&json).unwrap_or(serde_json::Value::Null)
    };
    let mut buffers = Buffers { data: Vec::new() };
    for b in doc.buffers() {
        let data = match b.source() {
            gltf::buffer::Source::Bin => gltf.blob.clone().ok_or_else(|| {
                err(
                    file,
                    format!("buffer {} refers to a GLB chunk that is missing", b.index()),
                )
            })?,
            gltf::buffer::Source::Uri(uri) => match data_uri(uri) {
                Some(r) => {
                    r.map_err(|e| err(file, format!("buffer {}: bad base64 data: {e}", b.index())))?
                }
                None => {
                    let path = external(folder, uri, file)?;
                    let declared = b.length() as u64;
                    if declared > crate::input_file::MAX_BINARY_BYTES {
                        return Err(err(
                            file,
                            format!(
                                "buffer {} declares {declared} bytes; the limit is {}",
                                b.index(),
                                crate::input_file::MAX_BINARY_BYTES
                            ),
                        ));
                    }
                    // Only the declared bytes are read: a larger file (or one that keeps
                    // growing) is never read past what the accessors can use.
                    crate::input_file::read_prefix(&path, declared).map_err(|e| {
                        err(
                            file,
                            format!("buffer {}: cannot read {}: {e}", b.index(), path.display()),
                        )
                    })?
                }
            },
        };
        if data.len() < b.length() {
            return Err(err(
                file,
                format!(
                    "buffer {} declares {} bytes but holds {}",
                    b.index(),
                    b.length(),
                    data.len()
                ),
            ));
        }
        buffers.data.push(data);
    }

    let mut textures = Vec::new();
    let mut texture_of_image = vec![[None, None]; doc.images().len()];
    // One copy per image and colour space (a file could serve as colour and as data).
    let mut load_texture = |image: gltf::image::Image, srgb: bool| -> Result<usize, SceneError> {
        if let Some(t) = texture_of_image[image.index()][usize::from(srgb)] {
            return Ok(t);
        }
        let what = format!("image {}", image.index());
        let encoded: Vec<u8> = match image.source() {
            gltf::image::Source::View { view, .. } => {
                let buffer = buffers
                    .data
                    .get(view.buffer().index())
                    .ok_or_else(|| err(file, format!("{what}: buffer is missing")))?;
                let end = view.offset() + view.length();
                if end > buffer.len() {
                    return Err(err(
                        file,
                        format!("{what}: buffer view {} runs past its buffer", view.index()),
                    ));
                }
                buffer[view.offset()..end].to_vec()
            }
            gltf::image::Source::Uri { uri, .. } => match data_uri(uri) {
                Some(r) => r.map_err(|e| err(file, format!("{what}: bad base64 data: {e}")))?,
                None => {
                    let path = external(folder, uri, file)?;
                    crate::input_file::read(&path, crate::input_file::MAX_BINARY_BYTES).map_err(
                        |e| err(file, format!("{what}: cannot read {}: {e}", path.display())),
                    )?
                }
            },
        };
        let mut texture = decode_image(&encoded, file, &what)?;
        texture.srgb = srgb;
        textures.push(texture);
        texture_of_image[image.index()][usize::from(srgb)] = Some(textures.len() - 1);
        Ok(textures.len() - 1)
    };

    let mut materials = Vec::new();
    let mut warnings = Vec::new();
    for m in doc.materials() {
        let pbr = m.pbr_metallic_roughness();
        let base_color_texture = match pbr.base_color_texture() {
            Some(info) => Some(load_texture(info.texture().source(), true)?),
            None => None,
        };
        let (normal_texture, normal_scale) = match m.normal_texture() {
            Some(info) => (
                Some(load_texture(info.texture().source(), false)?),
                info.scale(),
            ),
            None => (None, 1.0),
        };
        let alpha_cutoff = match m.alpha_mode() {
            gltf::material::AlphaMode::Opaque => None,
            gltf::material::AlphaMode::Mask => Some(m.alpha_cutoff().unwrap_or(0.5)),
            gltf::material::AlphaMode::Blend => Some(0.5),
        };
        let name = m.name().unwrap_or("material").to_string();
        let mut painterly = Painterly::from_pbr(pbr.roughness_factor(), pbr.metallic_factor());
        if let Some(raw) = m.extras() {
            match serde_json::from_str::<serde_json::Value>(raw.get()) {
                Ok(v) => warnings.extend(painterly.apply_extras(&v, &name)),
                Err(e) => warnings.push(format!(
                    "material `{name}`: extras are not JSON ({e}); ignored"
                )),
            }
        }
        let specular_texture = match painterly.specular_map {
            Some(i) => match doc.textures().nth(i) {
                Some(t) => Some(load_texture(t.source(), false)?),
                None => {
                    warnings.push(format!(
                        "material `{name}`: extras key `specular_map` names texture {i}, but the file has {} texture(s); ignored",
                        doc.textures().len()
                    ));
                    None
                }
            },
            None => None,
        };
        materials.push(Material {
            name,
            base_color: pbr.base_color_factor(),
            base_color_texture,
            normal_texture,
            specular_texture,
            normal_scale: if normal_scale.is_finite() {
                normal_scale
            } else {
                1.0
            },
            alpha_cutoff,
            painterly,
        });
    }

    let mut meshes = Vec::new();
    let mut lights = Vec::new();
    let mut camera = None;
    let scene = doc
        .default_scene()
        .or_else(|| doc.scenes().next())
        .ok_or_else(|| err(file, "the file has no scene"))?;
    count_instances(doc, &scene, file)?;
    // Depth-first in file order (the stack holds siblings reversed). Every visit is one
    // instance in the rig, so a node reached twice is animated in both places.
    let mut rig_nodes: Vec<super::animation::Node> = Vec::new();
    let mut camera_node = None;
    let mut stack: Vec<(gltf::Node, Mat4, usize, Option<usize>)> = scene
        .nodes()
        .map(|n| (n, Mat4::IDENTITY, 0, None))
        .collect();
    stack.reverse();
    let mut visited = 0usize;
    while let Some((node, parent, depth, parent_instance)) = stack.pop() {
        visited += 1;
        if depth > 256 || visited > 1_000_000 {
            return Err(err(file, "the node hierarchy is too deep or cyclic"));
        }
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        let world = parent * local;
        let (translation, rotation, scale) = node.transform().decomposed();
        let instance = rig_nodes.len();
        rig_nodes.push(super::animation::Node {
            gltf_index: node.index(),
            parent: parent_instance,
            rest: local,
            translation: Vec3::from(translation),
            rotation: glam::Quat::from_array(rotation),
            scale: Vec3::from(scale),
        });
        if camera.is_none()
            && let Some(cam) = node.camera()
            && let gltf::camera::Projection::Perspective(p) = cam.projection()
        {
            let yfov = p.yfov();
            let znear = p.znear();
            if !(yfov.is_finite() && yfov > 0.0 && yfov < std::f32::consts::PI && znear > 0.0) {
                return Err(err(
                    file,
                    format!(
                        "camera {}: invalid perspective (yfov {yfov}, znear {znear})",
                        cam.index()
                    ),
                ));
            }
            camera = Some((world, yfov, znear, p.zfar()));
            camera_node = Some(instance);
        }
        if let Some(light) = node.light() {
            use gltf::khr_lights_punctual::Kind;
            let kind = match light.kind() {
                Kind::Directional => LightKind::Directional,
                Kind::Point => LightKind::Point,
                Kind::Spot {
                    inner_cone_angle,
                    outer_cone_angle,
                } => {
                    let outer = outer_cone_angle.clamp(1e-3, std::f32::consts::FRAC_PI_2);
                    let inner = inner_cone_angle.clamp(0.0, outer - 1e-4);
                    LightKind::Spot {
                        inner_cos: inner.cos(),
                        outer_cos: outer.cos(),
                    }
                }
            };
            let c = light.color();
            let intensity = light.intensity();
            if !(intensity.is_finite() && c.iter().all(|v| v.is_finite())) {
                return Err(err(
                    file,
                    format!(
                        "light {}: colour and intensity must be finite",
                        light.index()
                    ),
                ));
            }
            let position = world.transform_point3(Vec3::ZERO);
            let direction = world
                .transform_vector3(Vec3::NEG_Z)
                .try_normalize()
                .unwrap_or(Vec3::NEG_Z);
            lights.push(Light {
                kind,
                color: [c[0] * intensity, c[1] * intensity, c[2] * intensity],
                range: light.range().filter(|r| r.is_finite() && *r > 0.0),
                position,
                direction,
            });
        }
        let mut proxy = None;
        if let Some(raw) = node.extras() {
            match serde_json::from_str::<serde_json::Value>(raw.get()) {
                Ok(v) => {
                    if v.get("proxy").and_then(serde_json::Value::as_bool) == Some(true) {
                        let feather = v
                            .get("feather")
                            .and_then(serde_json::Value::as_f64)
                            .filter(|f| f.is_finite())
                            .unwrap_or(0.0);
                        proxy = Some(super::Proxy {
                            feather: (feather as f32).clamp(0.0, 1.0),
                        });
                    }
                }
                Err(e) => warnings.push(format!(
                    "node {}: extras are not JSON ({e}); ignored",
                    node.index()
                )),
            }
        }
        if let Some(mesh) = node.mesh() {
            for prim in mesh.primitives() {
                let mut m = read_primitive(&buffers, &mesh, &prim, world, file)?;
                m.proxy = proxy;
                m.node = Some(instance);
                let targets = &raw["meshes"][mesh.index()]["primitives"][prim.index()]["targets"];
                let weights = node.weights().or(mesh.weights()).unwrap_or(&[]);
                m.morph = read_control_morph(
                    doc,
                    &buffers,
                    targets,
                    weights,
                    m.vertices.len(),
                    file,
                    &format!(
                        "mesh {} `{}` primitive {}",
                        mesh.index(),
                        m.name,
                        prim.index()
                    ),
                    &mut warnings,
                )?;
                meshes.push(m);
            }
        }
        let children: Vec<gltf::Node> = node.children().collect();
        for child in children.into_iter().rev() {
            stack.push((child, world, depth + 1, Some(instance)));
        }
    }
    if meshes.iter().all(|m| m.proxy.is_some()) {
        return Err(err(file, "the scene has no triangle meshes (only proxies)"));
    }
    if lights.len() > super::MAX_LIGHTS {
        warnings.push(format!(
            "the scene has {} lights; the scene pass evaluates the first {}",
            lights.len(),
            super::MAX_LIGHTS
        ));
    }
    let rig = super::animation::Rig {
        nodes: rig_nodes,
        animations: read_animations(doc, &buffers, file, &mut warnings)?,
    };
    // Bounds over the whole animation (the shadow map and the framing camera cover every
    // frame), sampled at the keys' span in 32 steps.
    let times: Vec<f32> = if rig.is_animated() {
        let duration = rig.duration();
        (0..=32).map(|k| duration * k as f32 / 32.0).collect()
    } else {
        vec![0.0]
    };
    let mut min = Vec3::splat(f32::INFINITY);
    let mut max = Vec3::splat(f32::NEG_INFINITY);
    for t in times {
        let worlds = rig.mesh_worlds(&meshes, t);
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
    let framing = Camera::framing(min, max);
    let (camera, camera_from_file) = match camera {
        Some((world, yfov, znear, zfar)) => {
            let radius = (max - min).length();
            let eye = world.transform_point3(Vec3::ZERO);
            let far = zfar.unwrap_or((eye - (min + max) * 0.5).length() + radius * 2.0);
            (
                Camera {
                    world_from_camera: world,
                    yfov,
                    znear,
                    zfar: far.max(znear * 2.0),
                },
                true,
            )
        }
        None => (framing, false),
    };
    // Base colour factors are linear already; textures stay sRGB and are decoded on the GPU.
    Ok(Scene {
        meshes,
        materials,
        textures,
        camera,
        camera_from_file,
        bounds: (min, max),
        lights,
        rig,
        camera_node: if camera_from_file { camera_node } else { None },
        warnings: warnings
            .into_iter()
            .map(|w| format!("{file}: {w}"))
            .collect(),
    })
}

/// More instances than this (node visits, a child listed twice counting twice) is refused.
const MAX_INSTANCES: u64 = 100_000;
/// Deepest node hierarchy accepted.
const MAX_DEPTH: usize = 256;

/// What expanding a node costs: its instances and the vertices they read.
#[derive(Clone, Copy, Default)]
struct Expansion {
    instances: u64,
    vertices: u64,
}

/// Counts the instances and vertices the scene expands to before anything is expanded: a node
/// that lists the same child twice doubles its subtree, so a few dozen nodes can describe
/// billions of instances. Each node is counted once (memoized), so counting is linear in the
/// file.
fn count_instances(
    doc: &gltf::Document,
    scene: &gltf::Scene,
    file: &str,
) -> Result<(), SceneError> {
    let nodes: Vec<gltf::Node> = doc.nodes().collect();
    let mut memo: Vec<Option<Expansion>> = vec![None; nodes.len()];
    let mut on_path = vec![false; nodes.len()];
    let mut total = Expansion::default();
    for root in scene.nodes() {
        let e = expansion(&nodes, root.index(), 0, &mut memo, &mut on_path, file)?;
        total.instances = total.instances.saturating_add(e.instances);
        total.vertices = total.vertices.saturating_add(e.vertices);
    }
    check_expansion(total, &format!("scene {}", scene.index()), file)
}

fn check_expansion(e: Expansion, what: &str, file: &str) -> Result<(), SceneError> {
    if e.instances > MAX_INSTANCES {
        return Err(err(
            file,
            format!(
                "{what} expands to {} node instances (a child listed n times is instanced n \
                 times); the limit is {MAX_INSTANCES}",
                e.instances
            ),
        ));
    }
    if e.vertices > MAX_ELEMENTS as u64 {
        return Err(err(
            file,
            format!(
                "{what} expands to {} vertices over its instances; the limit is {MAX_ELEMENTS}",
                e.vertices
            ),
        ));
    }
    Ok(())
}

fn expansion(
    nodes: &[gltf::Node],
    index: usize,
    depth: usize,
    memo: &mut [Option<Expansion>],
    on_path: &mut [bool],
    file: &str,
) -> Result<Expansion, SceneError> {
    if let Some(e) = memo[index] {
        return Ok(e);
    }
    let node = &nodes[index];
    let shown = match node.name() {
        Some(name) => format!("node {index} `{name}`"),
        None => format!("node {index}"),
    };
    if on_path[index] {
        return Err(err(
            file,
            format!("the node hierarchy is cyclic ({shown} is its own descendant)"),
        ));
    }
    if depth > MAX_DEPTH {
        return Err(err(
            file,
            format!("the node hierarchy is too deep ({shown} is below {MAX_DEPTH} levels)"),
        ));
    }
    on_path[index] = true;
    let own_vertices: u64 = node.mesh().map_or(0, |mesh| {
        mesh.primitives()
            .filter_map(|p| p.get(&gltf::Semantic::Positions))
            // An absurd count is refused with its accessor named when the primitive is read.
            .map(|a| a.count())
            .filter(|count| *count <= MAX_ELEMENTS)
            .map(|count| count as u64)
            .sum()
    });
    let mut e = Expansion {
        instances: 1,
        vertices: own_vertices,
    };
    for child in node.children() {
        let c = expansion(nodes, child.index(), depth + 1, memo, on_path, file)?;
        e.instances = e.instances.saturating_add(c.instances);
        e.vertices = e.vertices.saturating_add(c.vertices);
        // Named at the first (deepest) node over the limit: that is where the doubling shows.
        check_expansion(e, &shown, file)?;
    }
    on_path[index] = false;
    memo[index] = Some(e);
    Ok(e)
}

fn read_primitive(
    buffers: &Buffers,
    mesh: &gltf::Mesh,
    prim: &gltf::Primitive,
    world: Mat4,
    file: &str,
) -> Result<Mesh, SceneError> {
    use gltf::accessor::Dimensions::{Vec2, Vec3 as D3, Vec4};
    let name = mesh.name().unwrap_or("mesh").to_string();
    let at = |what: &str| {
        format!(
            "mesh {} `{name}` primitive {}: {what}",
            mesh.index(),
            prim.index()
        )
    };
    if prim.mode() != gltf::mesh::Mode::Triangles {
        return Err(err(
            file,
            at(&format!(
                "mode {:?} is not supported; use triangles",
                prim.mode()
            )),
        ));
    }
    let positions = prim
        .get(&gltf::Semantic::Positions)
        .ok_or_else(|| err(file, at("has no POSITION attribute")))?;
    let positions = buffers.floats(&positions, file, &[D3])?;
    let n = positions.len();
    let check_len = |v: &Vec<[f32; 4]>, what: &str| {
        if v.len() == n {
            Ok(())
        } else {
            Err(err(
                file,
                at(&format!(
                    "{what} has {} elements but POSITION has {n}",
                    v.len()
                )),
            ))
        }
    };
    let normals = match prim.get(&gltf::Semantic::Normals) {
        Some(a) => {
            let v = buffers.floats(&a, file, &[D3])?;
            check_len(&v, "NORMAL")?;
            Some(v)
        }
        None => None,
    };
    let uvs = match prim.get(&gltf::Semantic::TexCoords(0)) {
        Some(a) => {
            let v = buffers.floats(&a, file, &[Vec2])?;
            check_len(&v, "TEXCOORD_0")?;
            Some(v)
        }
        None => None,
    };
    let mut controls: Vec<Option<Vec<[f32; 4]>>> = Vec::new();
    for attr in CONTROL_ATTRIBUTES {
        let semantic = gltf::Semantic::Extras(attr.trim_start_matches('_').to_string());
        controls.push(match prim.get(&semantic) {
            Some(a) => {
                let v = buffers.floats(&a, file, &[D3, Vec4])?;
                check_len(&v, attr)?;
                Some(v)
            }
            None => None,
        });
    }
    let indices = match prim.indices() {
        Some(a) => buffers.indices(&a, file)?,
        None => (0..n as u32).collect(),
    };
    if indices.len() % 3 != 0 {
        return Err(err(
            file,
            at(&format!(
                "{} indices is not a whole number of triangles",
                indices.len()
            )),
        ));
    }
    if let Some(bad) = indices.iter().find(|&&i| i as usize >= n) {
        return Err(err(
            file,
            at(&format!("index {bad} is out of range ({n} vertices)")),
        ));
    }
    let normals = match normals {
        Some(v) => v.into_iter().map(|p| [p[0], p[1], p[2]]).collect(),
        None => smooth_normals(&positions, &indices),
    };
    let vertices = (0..n)
        .map(|i| {
            let mut control = [[0.0f32; 4]; 4];
            for (k, c) in controls.iter().enumerate() {
                if let Some(values) = c {
                    control[k] = values[i];
                }
            }
            Vertex {
                position: [positions[i][0], positions[i][1], positions[i][2]],
                normal: normals[i],
                uv: uvs
                    .as_ref()
                    .map(|u| [u[i][0], u[i][1]])
                    .unwrap_or([0.0, 0.0]),
                control,
            }
        })
        .collect();
    Ok(Mesh {
        name,
        proxy: None,
        vertices,
        indices,
        material: prim.material().index(),
        world_from_mesh: world,
        node: None,
        morph: None,
    })
}

/// The morph targets of a primitive's control attributes (keyframed control values). Targets
/// of positions or normals are not applied (a warning says so): the scene pass draws rigid
/// meshes.
#[allow(clippy::too_many_arguments)]
fn read_control_morph(
    doc: &gltf::Document,
    buffers: &Buffers,
    targets: &serde_json::Value,
    weights: &[f32],
    vertices: usize,
    file: &str,
    what: &str,
    warnings: &mut Vec<String>,
) -> Result<Option<super::ControlMorph>, SceneError> {
    use gltf::accessor::Dimensions::{Vec3, Vec4};
    let Some(list) = targets.as_array() else {
        return Ok(None);
    };
    let mut out = Vec::new();
    let mut any_control = false;
    let mut geometry = false;
    for (t, target) in list.iter().enumerate() {
        let mut maps: [Option<Vec<[f32; 4]>>; 4] = Default::default();
        for (k, attr) in CONTROL_ATTRIBUTES.iter().enumerate() {
            let Some(index) = target.get(*attr) else {
                continue;
            };
            let accessor = index
                .as_u64()
                .and_then(|i| doc.accessors().nth(i as usize))
                .ok_or_else(|| {
                    err(
                        file,
                        format!("{what}: morph target {t}: {attr} names accessor {index}, which does not exist"),
                    )
                })?;
            let values = buffers
                .floats(&accessor, file, &[Vec3, Vec4])
                .map_err(|e| {
                    err(
                        file,
                        format!("{what}: morph target {t}: {attr}: {}", e.what),
                    )
                })?;
            if values.len() != vertices {
                return Err(err(
                    file,
                    format!(
                        "{what}: morph target {t}: {attr} has {} elements but POSITION has {vertices}",
                        values.len()
                    ),
                ));
            }
            if values.iter().flatten().any(|v| !v.is_finite()) {
                return Err(err(
                    file,
                    format!("{what}: morph target {t}: {attr} values must be finite"),
                ));
            }
            maps[k] = Some(values);
            any_control = true;
        }
        geometry |= ["POSITION", "NORMAL", "TANGENT"]
            .iter()
            .any(|a| target.get(*a).is_some());
        out.push(maps);
    }
    if geometry {
        warnings.push(format!(
            "{what}: morph targets of POSITION / NORMAL / TANGENT are not applied (the mesh is drawn undeformed)"
        ));
    }
    if !any_control {
        return Ok(None);
    }
    let mut default_weights: Vec<f32> = weights
        .iter()
        .map(|w| if w.is_finite() { *w } else { 0.0 })
        .collect();
    default_weights.resize(out.len(), 0.0);
    Ok(Some(super::ControlMorph {
        targets: out,
        default_weights,
    }))
}

/// Area-weighted vertex normals for meshes that ship none.
fn smooth_normals(positions: &[[f32; 4]], indices: &[u32]) -> Vec<[f32; 3]> {
    let mut acc = vec![Vec3::ZERO; positions.len()];
    for t in indices.chunks_exact(3) {
        let p = |i: u32| {
            Vec3::new(
                positions[i as usize][0],
                positions[i as usize][1],
                positions[i as usize][2],
            )
        };
        let n = (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0]));
        for &i in t {
            acc[i as usize] += n;
        }
    }
    acc.into_iter()
        .map(|n| n.try_normalize().unwrap_or(Vec3::Y).to_array())
        .collect()
}

/// The node-transform channels of every animation; morph-target weights are skipped with a
/// warning (the scene pass has no morph targets).
fn read_animations(
    doc: &gltf::Document,
    buffers: &Buffers,
    file: &str,
    warnings: &mut Vec<String>,
) -> Result<Vec<super::animation::Animation>, SceneError> {
    use super::animation::{Animation, Channel, Interpolation, Property};
    use gltf::accessor::Dimensions;
    let mut animations = Vec::new();
    for anim in doc.animations() {
        let name = anim
            .name()
            .map(str::to_string)
            .unwrap_or_else(|| format!("animation {}", anim.index()));
        let mut channels = Vec::new();
        let mut weights = Vec::new();
        // The `gltf` crate validates a channel's sampler index but not its target node, and
        // `Target::node` unwraps: the index is checked against the document's JSON first.
        let node_count = doc.as_json().nodes.len();
        let raw_channels = doc
            .as_json()
            .animations
            .get(anim.index())
            .map(|a| a.channels.as_slice())
            .unwrap_or_default();
        for (c, channel) in anim.channels().enumerate() {
            let at = |what: &str| format!("animation `{name}` channel {c}: {what}");
            if let Some(raw) = raw_channels.get(c)
                && raw.target.node.value() >= node_count
            {
                return Err(err(
                    file,
                    at(&format!(
                        "target node {} does not exist (the file has {node_count} node(s))",
                        raw.target.node.value()
                    )),
                ));
            }
            let property = match channel.target().property() {
                gltf::animation::Property::Translation => Property::Translation,
                gltf::animation::Property::Rotation => Property::Rotation,
                gltf::animation::Property::Scale => Property::Scale,
                gltf::animation::Property::MorphTargetWeights => {
                    if let Some(w) = read_weight_channel(&channel, buffers, file, &at)? {
                        weights.push(w);
                    } else {
                        warnings.push(at("the node's mesh has no morph targets; ignored"));
                    }
                    continue;
                }
            };
            let sampler = channel.sampler();
            let interpolation = interpolation_of(&sampler);
            let times = key_times(&sampler, buffers, file, &at)?;
            let dims: &[Dimensions] = match property {
                Property::Rotation => &[Dimensions::Vec4],
                _ => &[Dimensions::Vec3],
            };
            let output = sampler.output();
            if property == Property::Rotation && output.data_type() != gltf::accessor::DataType::F32
            {
                warnings.push(at(
                    "rotations stored as normalized integers are not supported; ignored",
                ));
                continue;
            }
            let values: Vec<glam::Vec4> = buffers
                .floats(&output, file, dims)
                .map_err(|e| err(file, at(&e.what)))?
                .into_iter()
                .map(glam::Vec4::from)
                .collect();
            let per_key = if interpolation == Interpolation::CubicSpline {
                3
            } else {
                1
            };
            if values.len() != times.len() * per_key {
                return Err(err(
                    file,
                    at(&format!(
                        "{} key(s) need {} value(s), the output accessor holds {}",
                        times.len(),
                        times.len() * per_key,
                        values.len()
                    )),
                ));
            }
            if values.iter().any(|v| !v.is_finite()) {
                return Err(err(file, at("keyframe values must be finite")));
            }
            channels.push(Channel {
                gltf_node: channel.target().node().index(),
                property,
                interpolation,
                times,
                values,
            });
        }
        animations.push(Animation {
            name,
            channels,
            weights,
        });
    }
    Ok(animations)
}

/// The key times of a sampler: finite, ≥ 0 and increasing.
fn key_times(
    sampler: &gltf::animation::Sampler,
    buffers: &Buffers,
    file: &str,
    at: &dyn Fn(&str) -> String,
) -> Result<Vec<f32>, SceneError> {
    let times = scalars(buffers, &sampler.input(), file, at)?;
    if times.is_empty() {
        return Err(err(file, at("the sampler has no keys")));
    }
    if let Some(k) = times.iter().position(|t| !t.is_finite() || *t < 0.0) {
        return Err(err(
            file,
            at(&format!(
                "key {k} has time {}; times must be finite and ≥ 0",
                times[k]
            )),
        ));
    }
    if let Some(k) = times.windows(2).position(|w| w[1] <= w[0]) {
        return Err(err(
            file,
            at(&format!(
                "key times must increase (key {} at {} s follows {} s)",
                k + 1,
                times[k + 1],
                times[k]
            )),
        ));
    }
    Ok(times)
}

/// A morph-target weights channel; `None` when the node's mesh has no morph targets.
fn read_weight_channel(
    channel: &gltf::animation::Channel,
    buffers: &Buffers,
    file: &str,
    at: &dyn Fn(&str) -> String,
) -> Result<Option<super::animation::WeightChannel>, SceneError> {
    use super::animation::Interpolation;
    let node = channel.target().node();
    let targets = node
        .mesh()
        .and_then(|m| m.primitives().map(|p| p.morph_targets().len()).max())
        .unwrap_or(0);
    if targets == 0 {
        return Ok(None);
    }
    let sampler = channel.sampler();
    let interpolation = interpolation_of(&sampler);
    let times = key_times(&sampler, buffers, file, at)?;
    let values = scalars(buffers, &sampler.output(), file, at)?;
    let per_key = if interpolation == Interpolation::CubicSpline {
        3
    } else {
        1
    };
    let expected = times.len() * targets * per_key;
    if values.len() != expected {
        return Err(err(
            file,
            at(&format!(
                "{} key(s) of {targets} morph weight(s) need {expected} value(s), the output accessor holds {}",
                times.len(),
                values.len()
            )),
        ));
    }
    if values.iter().any(|v| !v.is_finite()) {
        return Err(err(file, at("morph weights must be finite")));
    }
    Ok(Some(super::animation::WeightChannel {
        gltf_node: node.index(),
        interpolation,
        times,
        values,
        targets,
    }))
}

fn interpolation_of(sampler: &gltf::animation::Sampler) -> super::animation::Interpolation {
    use super::animation::Interpolation;
    match sampler.interpolation() {
        gltf::animation::Interpolation::Step => Interpolation::Step,
        gltf::animation::Interpolation::Linear => Interpolation::Linear,
        gltf::animation::Interpolation::CubicSpline => Interpolation::CubicSpline,
    }
}

/// The values of a SCALAR float accessor of an animation channel.
fn scalars(
    buffers: &Buffers,
    accessor: &gltf::Accessor,
    file: &str,
    at: &dyn Fn(&str) -> String,
) -> Result<Vec<f32>, SceneError> {
    Ok(buffers
        .floats(accessor, file, &[gltf::accessor::Dimensions::Scalar])
        .map_err(|e| err(file, at(&e.what)))?
        .into_iter()
        .map(|v| v[0])
        .collect())
}
