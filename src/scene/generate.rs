//! The project's own scene generator, so that the shipped scenes are reproducible from code
//! (`cargo run --example generate_assets`): `assets/scenes/still_life.gltf` (a small still
//! life with painted control attributes, and its animated version), `sphere_study.gltf`, and
//! `teapot.gltf` (Newell's Utah teapot tessellated from its Bézier patches) with its
//! art-direction sidecar `teapot.art.json`.

mod teapot;

pub use teapot::{
    BezierPatch, NEWELL_TEAPOT, TEAPOT_SEGMENTS, TeapotError, parse_patch_table, teapot_art,
    teapot_art_json, teapot_gltf, teapot_meshes,
};

use super::CONTROL_ATTRIBUTES;
use glam::{Quat, Vec3};
use serde_json::{Value, json};
use std::f32::consts::PI;

/// Positions, normals, UVs and triangle indices of one shape.
pub(crate) type Geometry = (Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<[f32; 2]>, Vec<u32>);

struct Shape {
    name: &'static str,
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    uvs: Vec<[f32; 2]>,
    indices: Vec<u32>,
    /// Per control map (pigment, substrate, edge, abstraction), `None` when not painted.
    controls: [Option<Vec<[f32; 4]>>; 4],
    material: usize,
    translation: Vec3,
    rotation: Quat,
    /// Some(feather): a proxy that writes only the control maps.
    proxy: Option<f32>,
}

pub(crate) fn uv_sphere(radius: f32, rings: u32, segments: u32) -> Geometry {
    let (mut p, mut n, mut t, mut idx) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for r in 0..=rings {
        let v = r as f32 / rings as f32;
        let theta = v * PI;
        for s in 0..=segments {
            let u = s as f32 / segments as f32;
            let phi = u * 2.0 * PI;
            let dir = Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            );
            p.push((dir * radius).to_array());
            n.push(dir.to_array());
            t.push([u, v]);
        }
    }
    let row = segments + 1;
    for r in 0..rings {
        for s in 0..segments {
            let a = r * row + s;
            let b = a + row;
            idx.extend([a, a + 1, b, a + 1, b + 1, b]);
        }
    }
    (p, n, t, idx)
}

pub(crate) fn cuboid(size: Vec3) -> Geometry {
    let h = size * 0.5;
    let faces = [
        (Vec3::X, Vec3::Z, Vec3::Y),
        (Vec3::NEG_X, Vec3::NEG_Z, Vec3::Y),
        (Vec3::Y, Vec3::X, Vec3::Z),
        (Vec3::NEG_Y, Vec3::X, Vec3::NEG_Z),
        (Vec3::Z, Vec3::NEG_X, Vec3::Y),
        (Vec3::NEG_Z, Vec3::X, Vec3::Y),
    ];
    let (mut p, mut n, mut t, mut idx) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (normal, u, v) in faces {
        let base = p.len() as u32;
        for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            let q = normal * h + u * a * h + v * b * h;
            p.push(q.to_array());
            n.push(normal.to_array());
            t.push([(a + 1.0) * 0.5, (1.0 - b) * 0.5]);
        }
        // Counter-clockwise seen from outside: u × v = normal for every face above.
        let ccw = u.cross(v).dot(normal) > 0.0;
        if ccw {
            idx.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
        } else {
            idx.extend([base, base + 2, base + 1, base, base + 3, base + 2]);
        }
    }
    (p, n, t, idx)
}

fn cylinder(radius: f32, height: f32, segments: u32) -> Geometry {
    let (mut p, mut n, mut t, mut idx) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for s in 0..=segments {
        let u = s as f32 / segments as f32;
        let a = u * 2.0 * PI;
        let dir = Vec3::new(a.cos(), 0.0, a.sin());
        for (y, v) in [(-height * 0.5, 1.0), (height * 0.5, 0.0)] {
            p.push([dir.x * radius, y, dir.z * radius]);
            n.push(dir.to_array());
            t.push([u, v]);
        }
    }
    for s in 0..segments {
        let a = s * 2;
        idx.extend([a, a + 1, a + 2, a + 1, a + 3, a + 2]);
    }
    // Top cap.
    let center = p.len() as u32;
    p.push([0.0, height * 0.5, 0.0]);
    n.push([0.0, 1.0, 0.0]);
    t.push([0.5, 0.5]);
    for s in 0..=segments {
        let a = s as f32 / segments as f32 * 2.0 * PI;
        p.push([a.cos() * radius, height * 0.5, a.sin() * radius]);
        n.push([0.0, 1.0, 0.0]);
        t.push([0.5 + 0.5 * a.cos(), 0.5 + 0.5 * a.sin()]);
    }
    for s in 0..segments {
        idx.extend([center, center + 2 + s, center + 1 + s]);
    }
    (p, n, t, idx)
}

/// A table top: a slab of `size` whose top face lies at y = 0, with the `tablecloth` material
/// (material 0 of both generated scenes). Granulation (impasto in oil) grows from its back edge
/// to its front edge; its edges are painted lighter and narrower, so that the table is a quiet
/// ground under the objects in every style instead of a field of edges.
fn table(size: Vec3, translation: Vec3) -> Shape {
    let (p, n, t, i) = cuboid(size);
    let pigment = p
        .iter()
        .map(|q| [0.0, (0.5 + q[2] / size.z).clamp(0.0, 1.0) * 0.6, 0.0, 0.0])
        .collect();
    let edge = p.iter().map(|_| [-0.5, -0.4, 0.0, 0.0]).collect();
    Shape {
        name: "table",
        positions: p,
        normals: n,
        // One tile of the cloth's texture over each face: its variation stays broad.
        uvs: t,
        indices: i,
        controls: [Some(pigment), None, Some(edge), None],
        material: 0,
        translation: translation + Vec3::new(0.0, -size.y * 0.5, 0.0),
        rotation: Quat::IDENTITY,
        proxy: None,
    }
}

fn still_life_shapes() -> Vec<Shape> {
    let mut shapes = vec![table(Vec3::new(7.0, 0.2, 5.5), Vec3::ZERO)];
    // Sphere: edge intensity grows towards the top, pigment density varies in bands, its
    // outline overlaps what lies behind it.
    let (p, n, t, i) = uv_sphere(1.0, 24, 48);
    let edge = p
        .iter()
        .map(|q| [q[1].clamp(-1.0, 1.0), 0.5 * q[1], 0.8, 0.0])
        .collect();
    let pigment = p
        .iter()
        .map(|q| [0.0, 0.0, 0.6 * (q[0] * 3.0).sin(), 0.0])
        .collect();
    shapes.push(Shape {
        name: "sphere",
        positions: p,
        normals: n,
        uvs: t,
        indices: i,
        controls: [Some(pigment), None, Some(edge), None],
        material: 1,
        translation: Vec3::new(-1.3, 1.0, 0.3),
        rotation: Quat::IDENTITY,
        proxy: None,
    });
    // Box: substrate distortion on the left half, colour bleeding on its top face, gaps
    // along its edges.
    let (p, n, t, i) = cuboid(Vec3::splat(1.5));
    let edge = p.iter().map(|_| [0.0, 0.0, -1.0, 0.0]).collect();
    let substrate = p
        .iter()
        .map(|q| [if q[0] < 0.0 { 0.8 } else { 0.0 }, 0.0, 0.0, 0.0])
        .collect();
    let abstraction = n
        .iter()
        .map(|q| [0.0, 0.0, if q[1] > 0.5 { 1.0 } else { 0.0 }, 0.0])
        .collect();
    shapes.push(Shape {
        name: "box",
        positions: p,
        normals: n,
        uvs: t,
        indices: i,
        controls: [None, Some(substrate), Some(edge), Some(abstraction)],
        material: 2,
        translation: Vec3::new(1.4, 0.75, -0.6),
        rotation: Quat::from_rotation_y(0.6),
        proxy: None,
    });
    // Cylinder: diluted pigment (negative density) and thinner edges.
    let (p, n, t, i) = cylinder(0.55, 2.2, 40);
    let pigment = p.iter().map(|_| [0.0, -0.5, -0.7, 0.0]).collect();
    let edge = p.iter().map(|_| [-0.4, -0.6, 0.0, 0.0]).collect();
    shapes.push(Shape {
        name: "vase",
        positions: p,
        normals: n,
        uvs: t,
        indices: i,
        controls: [Some(pigment), None, Some(edge), None],
        material: 3,
        translation: Vec3::new(0.3, 1.1, -2.0),
        rotation: Quat::IDENTITY,
        proxy: None,
    });
    // Proxy: a soft sphere between the box and the vase that makes colours bleed and edges
    // darken where it overlaps them (it renders only into the control maps).
    let (p, n, t, i) = uv_sphere(0.9, 16, 32);
    let abstraction = p.iter().map(|_| [0.0, 0.0, 0.8, 0.0]).collect();
    let edge = p.iter().map(|_| [0.5, 0.0, 0.0, 0.0]).collect();
    shapes.push(Shape {
        name: "bleed_proxy",
        positions: p,
        normals: n,
        uvs: t,
        indices: i,
        controls: [None, None, Some(edge), Some(abstraction)],
        material: 4,
        translation: Vec3::new(1.0, 1.2, -1.3),
        rotation: Quat::IDENTITY,
        proxy: Some(0.5),
    });
    shapes
}

/// The shipped sphere study (`assets/scenes/sphere_study.gltf`): MNPR's default watercolour
/// material (cangiante, dilution, a shade wrap, a soft highlight) on one sphere with density
/// noise and edge controls, and a proxy that makes the colours bleed on one side.
pub fn sphere_study_asset() -> String {
    let extras = json!({
        "diffuse_factor": 0.2, "cangiante": 0.2, "cangiante_wrap": 1.0, "dilute": 0.8, "dilute_wrap": 1.0,
        "shade_wrap": 0.3, "shade_color": [0.1, 0.05, 0.3], "specular_model": "blinn",
        "specular_roll_off": 0.3, "specular_diffusion": 0.5, "specular_transparency": 0.5,
        "noise": {"pigment.density": {"intensity": 30.0, "scale": 3.0, "mode": "3d"}}
    });
    let mut controls = [[0.0f32; 4]; 4];
    controls[2] = [0.5, 0.3, 0.0, 0.0];
    let mut proxy = [[0.0f32; 4]; 4];
    proxy[3] = [0.0, 0.0, 1.0, 0.0];
    sphere_study_gltf_with(
        &extras,
        [0.117, 0.672, 0.880, 1.0],
        Some(controls),
        Some(StudyProxy {
            center: [0.8, 0.5, 0.6],
            radius: 0.6,
            controls: proxy,
            feather: 0.6,
        }),
    )
}

/// A proxy for [`sphere_study_gltf_with`]: a sphere that writes only the control maps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StudyProxy {
    pub center: [f32; 3],
    pub radius: f32,
    /// Constant `_CTRL_*` values (pigment, substrate, edge, abstraction).
    pub controls: [[f32; 4]; 4],
    pub feather: f32,
}

/// A sphere study: one UV sphere with the given material `extras` (none when `Null`) and no
/// camera (the importer frames it). Tests use it to check the painterly equations.
pub fn sphere_study_gltf(extras: &Value, base_color: [f32; 4]) -> String {
    sphere_study_gltf_with(extras, base_color, None, None)
}

/// The sphere study with constant control attributes and an optional proxy.
pub fn sphere_study_gltf_with(
    extras: &Value,
    base_color: [f32; 4],
    controls: Option<[[f32; 4]; 4]>,
    proxy: Option<StudyProxy>,
) -> String {
    use base64::Engine;
    let mut bin: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut push = |bin: &mut Vec<u8>, data: Vec<u8>, count: usize, kind: &str, component: u32| {
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        views.push(json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": data.len()}));
        bin.extend(data);
        accessors.push(json!({"bufferView": views.len() - 1, "componentType": component, "count": count, "type": kind}));
        accessors.len() - 1
    };
    let floats = |v: &[f32]| -> Vec<u8> { v.iter().flat_map(|x| x.to_le_bytes()).collect() };
    let mut meshes = Vec::new();
    let mut nodes = Vec::new();
    let mut add_sphere = |bin: &mut Vec<u8>,
                          radius: f32,
                          rings: u32,
                          controls: Option<[[f32; 4]; 4]>,
                          material: usize| {
        let (p, n, t, i) = uv_sphere(radius, rings, rings * 2);
        let count = p.len();
        let mut attributes = serde_json::Map::new();
        let ap = push(bin, floats(&p.concat()), count, "VEC3", 5126);
        attributes.insert("POSITION".into(), json!(ap));
        attributes.insert(
            "NORMAL".into(),
            json!(push(bin, floats(&n.concat()), count, "VEC3", 5126)),
        );
        attributes.insert(
            "TEXCOORD_0".into(),
            json!(push(bin, floats(&t.concat()), count, "VEC2", 5126)),
        );
        if let Some(c) = controls {
            for (k, name) in CONTROL_ATTRIBUTES.iter().enumerate() {
                if c[k] == [0.0; 4] {
                    continue; // absent attributes read as zero
                }
                let values: Vec<f32> = (0..count).flat_map(|_| c[k]).collect();
                attributes.insert(
                    (*name).into(),
                    json!(push(bin, floats(&values), count, "VEC4", 5126)),
                );
            }
        }
        let idx = push(
            bin,
            i.iter().flat_map(|x| (*x as u16).to_le_bytes()).collect(),
            i.len(),
            "SCALAR",
            5123,
        );
        meshes.push(json!({"primitives": [{"attributes": Value::Object(attributes), "indices": idx, "material": material}]}));
        (meshes.len() - 1, radius)
    };
    let (m0, _) = add_sphere(&mut bin, 1.0, 32, controls, 0);
    nodes.push(json!({"name": "sphere", "mesh": m0}));
    if let Some(px) = proxy {
        let (m1, _) = add_sphere(&mut bin, px.radius, 12, Some(px.controls), 1);
        nodes.push(json!({"name": "proxy", "mesh": m1, "translation": px.center, "extras": {"proxy": true, "feather": px.feather}}));
    }
    let mut material = json!({"name": "study", "pbrMetallicRoughness": {"baseColorFactor": base_color, "metallicFactor": 0.0}});
    if !extras.is_null() {
        material["extras"] = extras.clone();
    }
    let proxy_material =
        json!({"name": "proxy", "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0]}});
    // POSITION accessors need bounds (glTF requires min/max on positions).
    for mesh in &meshes {
        let a = mesh["primitives"][0]["attributes"]["POSITION"]
            .as_u64()
            .unwrap_or(0) as usize;
        if let Some(acc) = accessors.get_mut(a) {
            acc["min"] = json!([-1.0, -1.0, -1.0]);
            acc["max"] = json!([1.0, 1.0, 1.0]);
        }
    }
    let node_ids: Vec<usize> = (0..nodes.len()).collect();
    let doc = json!({
        "asset": {"version": "2.0", "generator": "atelier scene generator (src/scene/generate.rs)"},
        "scene": 0,
        "scenes": [{"nodes": node_ids}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": [material, proxy_material],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": bin.len(), "uri": format!("data:application/octet-stream;base64,{}", base64::engine::general_purpose::STANDARD.encode(&bin))}],
    });
    let mut text = serde_json::to_string_pretty(&doc).unwrap_or_default();
    text.push('\n');
    text
}

/// Material 0 of the generated scenes: a plain cloth whose texture varies only slowly and
/// faintly (±4 % in value, with a slight warm–cool shift, over features a quarter to a whole
/// table wide). A photographic weave would be an edge field to watercolour's edge detection and
/// speckle to oil's impasto; a painter lays in a table as one wash with gentle variation.
fn tablecloth_material() -> Value {
    json!({
        "name": "tablecloth",
        "pbrMetallicRoughness": {"baseColorFactor": [0.85, 0.78, 0.66, 1.0], "baseColorTexture": {"index": 0}, "metallicFactor": 0.0},
        "extras": {"diffuse_factor": 0.7, "shade_override": true, "shade_color": [0.2, 0.19, 0.3], "specular_model": "none"}
    })
}

/// The cloth's texture (128², seamless: every wave has a whole number of periods across it).
fn tablecloth_png() -> Vec<u8> {
    use std::f32::consts::TAU;
    const SIZE: u32 = 128;
    // (periods along x, along y, phase, amplitude).
    let waves = [
        (1.0, 0.0, 0.3, 0.45),
        (0.0, 1.0, 1.9, 0.35),
        (1.0, 1.0, 4.0, 0.3),
        (2.0, -1.0, 2.6, 0.2),
        (3.0, 1.0, 0.9, 0.12),
    ];
    let img = image::RgbaImage::from_fn(SIZE, SIZE, |x, y| {
        let (fx, fy) = (x as f32 / SIZE as f32, y as f32 / SIZE as f32);
        let wave = |k: usize| {
            let (a, b, phase, amp): (f32, f32, f32, f32) = waves[k];
            amp * (TAU * (a * fx + b * fy) + phase).sin()
        };
        let value: f32 = (0..waves.len()).map(wave).sum::<f32>() / 1.42;
        let warmth = wave(1) - wave(3);
        let v = 236.0 + 9.0 * value;
        let channel = |shift: f32| (v + shift).round().clamp(0.0, 255.0) as u8;
        image::Rgba([
            channel(2.0 * warmth),
            channel(0.0),
            channel(-3.0 * warmth),
            255,
        ])
    });
    let mut bytes = Vec::new();
    let encoder = image::codecs::png::PngEncoder::new(&mut bytes);
    let _ = image::ImageEncoder::write_image(
        encoder,
        img.as_raw(),
        SIZE,
        SIZE,
        image::ExtendedColorType::Rgba8,
    );
    bytes
}

fn float_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// The binary buffer, views, accessors, meshes and nodes of one generated glTF file (one
/// buffer, embedded as a data URI).
#[derive(Default)]
struct GltfWriter {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
    meshes: Vec<Value>,
    nodes: Vec<Value>,
}

/// glTF's buffer view targets and component types.
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_SHORT: u32 = 5123;
const UNSIGNED_INT: u32 = 5125;

impl GltfWriter {
    fn view(&mut self, data: Vec<u8>, target: u32, stride: Option<usize>) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let mut view = json!({"buffer": 0, "byteOffset": self.bin.len(), "byteLength": data.len(), "target": target});
        if let Some(s) = stride {
            view["byteStride"] = json!(s);
        }
        self.bin.extend(data);
        self.views.push(view);
        self.views.len() - 1
    }

    /// A float accessor of `count` elements of `kind` in its own view; scalars get the
    /// min/max that animation inputs need.
    fn floats(&mut self, values: &[f32], kind: &str, count: usize, stride: Option<usize>) -> usize {
        let v = self.view(float_bytes(values), ARRAY_BUFFER, stride);
        let mut a = json!({"bufferView": v, "componentType": FLOAT, "count": count, "type": kind});
        if kind == "SCALAR" {
            let lo = values.iter().copied().fold(f32::MAX, f32::min);
            let hi = values.iter().copied().fold(f32::MIN, f32::max);
            a["min"] = json!([lo]);
            a["max"] = json!([hi]);
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    /// The shape's mesh and its node; returns the node's index.
    fn shape(&mut self, shape: &Shape) -> usize {
        let mut attributes = serde_json::Map::new();
        let (mut min, mut max) = ([f32::MAX; 3], [f32::MIN; 3]);
        for p in &shape.positions {
            for c in 0..3 {
                min[c] = min[c].min(p[c]);
                max[c] = max[c].max(p[c]);
            }
        }
        let count = shape.positions.len();
        let v = self.view(
            float_bytes(&shape.positions.concat()),
            ARRAY_BUFFER,
            Some(12),
        );
        self.accessors.push(json!({"bufferView": v, "componentType": FLOAT, "count": count, "type": "VEC3", "min": min, "max": max}));
        attributes.insert("POSITION".into(), json!(self.accessors.len() - 1));
        let normals = self.floats(&shape.normals.concat(), "VEC3", count, Some(12));
        attributes.insert("NORMAL".into(), json!(normals));
        let uvs = self.floats(&shape.uvs.concat(), "VEC2", count, Some(8));
        attributes.insert("TEXCOORD_0".into(), json!(uvs));
        for (c, name) in CONTROL_ATTRIBUTES.iter().enumerate() {
            if let Some(values) = &shape.controls[c] {
                let a = self.floats(&values.concat(), "VEC4", count, Some(16));
                attributes.insert((*name).into(), json!(a));
            }
        }
        // 16-bit indices where they suffice (every generated shape but a finer teapot).
        let (idx, component): (Vec<u8>, u32) = if count <= usize::from(u16::MAX) {
            let bytes = shape.indices.iter().flat_map(|i| (*i as u16).to_le_bytes());
            (bytes.collect(), UNSIGNED_SHORT)
        } else {
            let bytes = shape.indices.iter().flat_map(|i| i.to_le_bytes());
            (bytes.collect(), UNSIGNED_INT)
        };
        let v = self.view(idx, ELEMENT_ARRAY_BUFFER, None);
        self.accessors.push(json!({"bufferView": v, "componentType": component, "count": shape.indices.len(), "type": "SCALAR"}));
        self.meshes.push(json!({
            "name": shape.name,
            "primitives": [{"attributes": Value::Object(attributes), "indices": self.accessors.len() - 1, "material": shape.material}]
        }));
        let mut node = json!({
            "name": shape.name,
            "mesh": self.meshes.len() - 1,
            "translation": shape.translation.to_array(),
            "rotation": shape.rotation.to_array(),
        });
        if let Some(feather) = shape.proxy {
            node["extras"] = json!({"proxy": true, "feather": feather});
        }
        self.nodes.push(node);
        self.nodes.len() - 1
    }

    /// A camera node at `eye` looking at `target` (camera 0); returns the node's index.
    fn camera(&mut self, eye: Vec3, target: Vec3) -> usize {
        let view = glam::Mat4::look_at_rh(eye, target, Vec3::Y);
        let (_, rot, _) = view.inverse().to_scale_rotation_translation();
        self.nodes.push(json!({"name": "camera", "camera": 0, "translation": eye.to_array(), "rotation": rot.to_array()}));
        self.nodes.len() - 1
    }

    /// The document: `roots` are the scene's nodes; `rest` adds cameras, materials, textures
    /// and whatever else the scene has.
    fn finish(self, scene: &str, roots: Vec<usize>, rest: Value) -> String {
        use base64::Engine;
        let mut doc = json!({
            "asset": {"version": "2.0", "generator": "atelier scene generator (src/scene/generate.rs)"},
            "scene": 0,
            "scenes": [{"name": scene, "nodes": roots}],
            "nodes": self.nodes,
            "meshes": self.meshes,
        });
        if let (Some(doc), Value::Object(rest)) = (doc.as_object_mut(), rest) {
            doc.extend(rest);
        }
        doc["accessors"] = Value::Array(self.accessors);
        doc["bufferViews"] = Value::Array(self.views);
        doc["buffers"] = json!([{
            "byteLength": self.bin.len(),
            "uri": format!("data:application/octet-stream;base64,{}", base64::engine::general_purpose::STANDARD.encode(&self.bin))
        }]);
        let mut text = serde_json::to_string_pretty(&doc).unwrap_or_default();
        text.push('\n');
        text
    }
}

/// The cloth's texture as the generated scenes' texture 0 (`textures`, `samplers`, `images`).
fn tablecloth_texture() -> Value {
    use base64::Engine;
    json!({
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"magFilter": 9729, "minFilter": 9729}],
        "images": [{"name": "tablecloth", "uri": format!("data:image/png;base64,{}", base64::engine::general_purpose::STANDARD.encode(tablecloth_png()))}],
    })
}

/// The glTF JSON text of the still life (one file, buffer embedded as a data URI).
pub fn still_life_gltf() -> String {
    still_life(false)
}

/// The still life with a 2-second glTF animation (`assets/scenes/still_life_animated.gltf`):
/// the sphere bounces (linear translation keys), the box turns a quarter turn (linear
/// rotation keys, slerped), the camera dollies in (cubic-spline translation keys) and the vase
/// gains pigment density (a morph target on `_CTRL_PIGMENT`, its weight keyed 0 → 1).
pub fn still_life_animated_gltf() -> String {
    still_life(true)
}

fn still_life(animated: bool) -> String {
    let shapes = still_life_shapes();
    let mut gltf = GltfWriter::default();
    let mut roots: Vec<usize> = shapes.iter().map(|s| gltf.shape(s)).collect();
    let eye = Vec3::new(4.4, 4.6, 9.6);
    let target = Vec3::new(0.0, 0.6, -0.6);
    let camera = gltf.camera(eye, target);
    roots.push(camera);
    let mut animations = Vec::new();
    if animated {
        let node_of = |name: &str| shapes.iter().position(|s| s.name == name).unwrap_or(0);
        let sphere = &shapes[node_of("sphere")];
        let bounce_times: Vec<f32> = (0..=8).map(|k| k as f32 * 0.25).collect();
        let bounce: Vec<f32> = bounce_times
            .iter()
            .flat_map(|t| {
                let lift = (t * PI).sin().abs() * 0.8;
                let p = sphere.translation + Vec3::new(0.0, lift, 0.0);
                p.to_array()
            })
            .collect();
        let box_shape = &shapes[node_of("box")];
        let turn_times = vec![0.0f32, 1.0, 2.0];
        let turn: Vec<f32> = turn_times
            .iter()
            .flat_map(|t| (Quat::from_rotation_y(t * PI / 4.0) * box_shape.rotation).to_array())
            .collect();
        let dolly_times = vec![0.0f32, 2.0];
        let toward = (target - eye).normalize();
        let end = eye + toward * 2.5;
        // CUBICSPLINE: (in-tangent, value, out-tangent) per key; zero tangents ease in and out.
        let dolly: Vec<f32> = [
            [0.0; 3],
            eye.to_array(),
            [0.0; 3],
            [0.0; 3],
            end.to_array(),
            [0.0; 3],
        ]
        .concat();
        let t0 = gltf.floats(&bounce_times, "SCALAR", bounce_times.len(), None);
        let v0 = gltf.floats(&bounce, "VEC3", bounce_times.len(), None);
        let t1 = gltf.floats(&turn_times, "SCALAR", turn_times.len(), None);
        let v1 = gltf.floats(&turn, "VEC4", turn_times.len(), None);
        let t2 = gltf.floats(&dolly_times, "SCALAR", dolly_times.len(), None);
        let v2 = gltf.floats(&dolly, "VEC3", dolly_times.len() * 3, None);
        // Keyframed control values: a morph target on the vase's `_CTRL_PIGMENT` adds 1 to
        // its pigment density, its weight keyed 0 → 1 over the shot (glTF morph targets may
        // hold application-specific attributes).
        let vase = node_of("vase");
        let count = shapes[vase].positions.len();
        let deltas: Vec<f32> = (0..count).flat_map(|_| [0.0, 0.0, 1.0, 0.0]).collect();
        let morph = gltf.floats(&deltas, "VEC4", count, None);
        gltf.meshes[vase]["primitives"][0]["targets"] = json!([{ "_CTRL_PIGMENT": morph }]);
        gltf.meshes[vase]["weights"] = json!([0.0]);
        let t3 = gltf.floats(&[0.0, 2.0], "SCALAR", 2, None);
        let v3 = gltf.floats(&[0.0, 1.0], "SCALAR", 2, None);
        animations.push(json!({
            "name": "still_life_motion",
            "samplers": [
                {"input": t0, "output": v0, "interpolation": "LINEAR"},
                {"input": t1, "output": v1, "interpolation": "LINEAR"},
                {"input": t2, "output": v2, "interpolation": "CUBICSPLINE"},
                {"input": t3, "output": v3, "interpolation": "LINEAR"}
            ],
            "channels": [
                {"sampler": 0, "target": {"node": node_of("sphere"), "path": "translation"}},
                {"sampler": 1, "target": {"node": node_of("box"), "path": "rotation"}},
                {"sampler": 2, "target": {"node": camera, "path": "translation"}},
                {"sampler": 3, "target": {"node": vase, "path": "weights"}}
            ]
        }));
    }
    let mut rest = json!({
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.62, "znear": 0.5, "zfar": 40.0, "aspectRatio": 1.7778}}],
        "materials": [
            tablecloth_material(),
            {"name": "orange", "pbrMetallicRoughness": {"baseColorFactor": [0.85, 0.32, 0.08, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.4},
             "extras": {"diffuse_factor": 0.6, "cangiante": 0.2, "cangiante_wrap": 1.0, "dilute": 0.6, "dilute_wrap": 1.0,
                        "shade_wrap": 0.4, "shade_color": [0.3, 0.06, 0.12], "specular_model": "blinn",
                        "specular_roll_off": 0.35, "specular_diffusion": 0.8, "specular_transparency": 0.7,
                        "noise": {"pigment.density": {"intensity": 25.0, "scale": 2.0, "mode": "3d"}}}},
            {"name": "blue_box", "pbrMetallicRoughness": {"baseColorFactor": [0.12, 0.25, 0.6, 1.0], "metallicFactor": 0.0},
             "extras": {"diffuse_factor": 0.5, "shade_override": true, "shade_color": [0.04, 0.06, 0.25], "dilute": 0.4, "dilute_wrap": 0.8}},
            {"name": "green_vase", "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.45, 0.25, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.5},
             "extras": {"diffuse_factor": 0.7, "dilute": 0.5, "dilute_wrap": 0.7, "specular_model": "ward",
                        "roll_off_u": 0.34, "roll_off_v": 0.05, "specular_transparency": 0.5}},
            {"name": "proxy", "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0]}}
        ],
    });
    if let (Some(rest), Value::Object(texture)) = (rest.as_object_mut(), tablecloth_texture()) {
        rest.extend(texture);
    }
    if animated {
        rest["animations"] = Value::Array(animations);
    }
    let name = if animated {
        "still_life_animated"
    } else {
        "still_life"
    };
    gltf.finish(name, roots, rest)
}
