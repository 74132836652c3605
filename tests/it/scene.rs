//! The scene: the shipped asset is the generator's output, the importer refuses broken files
//! with a message, and the scene pass fills depth, normals and the control maps.

use crate::common;

use atelier::graph::SocketRef;
use atelier::render::{RenderRequest, Renderer};
use atelier::scene::{generate, load_from_bytes};
use serde_json::Value;
use std::path::Path;

fn generated() -> Value {
    serde_json::from_str(&generate::still_life_gltf()).unwrap()
}

fn import_error(doc: &Value) -> String {
    let bytes = serde_json::to_vec(doc).unwrap();
    match load_from_bytes(&bytes, Path::new("/nonexistent"), "broken.gltf") {
        Ok(_) => panic!("a broken file loaded"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn shipped_scene_is_the_generators_output() {
    let shipped =
        std::fs::read_to_string(common::root().join("assets/scenes/still_life.gltf")).unwrap();
    assert!(
        shipped == generate::still_life_gltf(),
        "assets/scenes/still_life.gltf is stale: run `cargo run --example generate_assets`"
    );
    let shipped =
        std::fs::read_to_string(common::root().join("assets/scenes/sphere_study.gltf")).unwrap();
    assert!(
        shipped == generate::sphere_study_asset(),
        "assets/scenes/sphere_study.gltf is stale: run `cargo run --example generate_assets`"
    );
}

#[test]
fn generated_scene_imports_with_controls_and_camera() {
    let bytes = generate::still_life_gltf();
    let scene = load_from_bytes(bytes.as_bytes(), Path::new("."), "still_life.gltf").unwrap();
    assert_eq!(scene.meshes.len(), 5);
    let proxies: Vec<&str> = scene
        .meshes
        .iter()
        .filter(|m| m.proxy.is_some())
        .map(|m| m.name.as_str())
        .collect();
    assert_eq!(proxies, ["bleed_proxy"]);
    assert!(scene.camera_from_file);
    let sphere = scene.meshes.iter().find(|m| m.name == "sphere").unwrap();
    assert!(
        sphere.vertices.iter().any(|v| v.control[2][0] > 0.5),
        "edge control painted"
    );
    let table = scene.meshes.iter().find(|m| m.name == "table").unwrap();
    assert!(
        table.vertices.iter().any(|v| v.control[0][1] > 0.5),
        "granulation painted on the table"
    );
    // The vase paints pigment and edge maps only: its substrate and abstraction maps are zero.
    let vase = scene.meshes.iter().find(|m| m.name == "vase").unwrap();
    assert!(
        vase.vertices
            .iter()
            .all(|v| v.control[1] == [0.0; 4] && v.control[3] == [0.0; 4]),
        "absent controls are zero"
    );
}

#[test]
fn missing_normals_are_computed() {
    let mut doc = generated();
    doc["meshes"][1]["primitives"][0]["attributes"]
        .as_object_mut()
        .unwrap()
        .remove("NORMAL");
    let bytes = serde_json::to_vec(&doc).unwrap();
    let scene = load_from_bytes(&bytes, Path::new("."), "n.gltf").unwrap();
    let sphere = scene.meshes.iter().find(|m| m.name == "sphere").unwrap();
    for v in &sphere.vertices {
        let n = glam::Vec3::from(v.normal);
        assert!((n.length() - 1.0).abs() < 1e-3, "normal {n:?}");
    }
    // On a sphere at the origin the computed normal points along the position.
    let v = &sphere.vertices[sphere.vertices.len() / 2];
    let dot = glam::Vec3::from(v.normal).dot(glam::Vec3::from(v.position).normalize());
    assert!(dot > 0.95, "dot {dot}");
}

#[test]
fn broken_files_are_refused_with_a_message() {
    assert!(
        load_from_bytes(
            b"{\"asset\": {\"version\": \"2.0\"",
            Path::new("."),
            "cut.gltf"
        )
        .unwrap_err()
        .to_string()
        .starts_with("cut.gltf: not a valid glTF 2.0 file")
    );

    let mut doc = generated();
    let count = doc["accessors"][0]["count"].as_u64().unwrap();
    doc["accessors"][0]["count"] = Value::from(count * 100);
    let e = import_error(&doc);
    assert!(e.contains("runs past buffer view"), "{e}");

    let mut doc = generated();
    doc["accessors"][0]["count"] = Value::from(1u64 << 40);
    assert!(
        import_error(&doc).contains("absurd"),
        "{}",
        import_error(&doc)
    );

    let mut doc = generated();
    doc["buffers"][0]["uri"] = Value::from("missing.bin");
    let e = import_error(&doc);
    assert!(e.starts_with("broken.gltf: buffer 0: cannot read"), "{e}");

    let mut doc = generated();
    doc["buffers"][0]["uri"] = Value::from("../../../etc/passwd");
    let e = import_error(&doc);
    assert!(e.contains("escapes"), "{e}");

    let mut doc = generated();
    doc["buffers"][0]["byteLength"] = Value::from(10_000_000u64);
    let e = import_error(&doc);
    assert!(e.contains("declares 10000000 bytes"), "{e}");
}

#[test]
fn out_of_range_indices_are_refused() {
    // Rewrite the first index of the table to point past its vertices.
    let mut doc = generated();
    let acc = doc["meshes"][0]["primitives"][0]["indices"]
        .as_u64()
        .unwrap() as usize;
    let view = doc["accessors"][acc]["bufferView"].as_u64().unwrap() as usize;
    let offset = doc["bufferViews"][view]["byteOffset"].as_u64().unwrap() as usize;
    use base64::Engine;
    let uri = doc["buffers"][0]["uri"].as_str().unwrap().to_string();
    let (head, payload) = uri.split_once(";base64,").unwrap();
    let mut bin = base64::engine::general_purpose::STANDARD
        .decode(payload)
        .unwrap();
    bin[offset..offset + 2].copy_from_slice(&60000u16.to_le_bytes());
    doc["buffers"][0]["uri"] = Value::from(format!(
        "{head};base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    ));
    let e = import_error(&doc);
    assert!(
        e.contains("index 60000 is out of range (24 vertices)"),
        "{e}"
    );
}

#[test]
fn scene_pass_fills_depth_normals_and_control_maps() {
    let project = common::project();
    let graph = project.load_graph("graphs/framework.ron").unwrap();
    let mut renderer = Renderer::new_headless().unwrap();
    let mut at = |target: &str| {
        let request = RenderRequest {
            width: 128,
            height: 96,
            target: Some(SocketRef::parse(target).unwrap()),
            ..Default::default()
        };
        let r = renderer.render(&project, &graph, &request).unwrap();
        assert_eq!(r.image.non_finite_count(), 0, "{target}");
        r.image
    };
    let mask = at("scene.specular");
    let depth = at("scene.depth");
    let normals = at("scene.normals");
    let edge = at("scene.edge_ctrl");
    let covered: Vec<(u32, u32)> = (0..96)
        .flat_map(|y| (0..128).map(move |x| (x, y)))
        .filter(|&(x, y)| mask.pixel(x, y)[3] > 0.5)
        .collect();
    assert!(covered.len() > 128 * 96 / 4, "objects cover the frame");
    let far = depth.pixel(0, 0)[0];
    for &(x, y) in &covered {
        let d = depth.pixel(x, y)[0];
        assert!(
            d > 0.0 && d < far,
            "depth {d} at ({x},{y}) must be in front of far {far}"
        );
        let n = normals.pixel(x, y);
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        assert!((len - 1.0).abs() < 0.01, "normal length {len}");
    }
    // Background: zero controls.
    assert_eq!(edge.pixel(0, 0), [0.0, 0.0, 0.0, 0.0]);
    // The sphere's edge intensity (painted as its height, -1 to 1) reaches high values and
    // stays signed below its equator: control maps are signed targets.
    let max = edge.data.chunks(4).map(|p| p[0]).fold(f32::MIN, f32::max);
    let min = edge.data.chunks(4).map(|p| p[0]).fold(f32::MAX, f32::min);
    assert!(max > 0.7, "max edge intensity {max}");
    assert!(min < -0.3, "min edge intensity {min}");
}

/// The generated still life, imported.
fn still_life() -> atelier::scene::Scene {
    load_from_bytes(
        generate::still_life_gltf().as_bytes(),
        Path::new("."),
        "still_life.gltf",
    )
    .unwrap()
}

#[test]
fn scenes_compile_only_the_material_features_they_use() {
    use atelier::scene::variant::SceneFeatures;
    let still_life = still_life();
    assert_eq!(
        SceneFeatures::of(&still_life).key(),
        "specular+ward+noise+proxy"
    );
    // A plain glTF (rough, no maps, no extras): nothing beyond Lambert and the painterly wraps.
    let plain_text = generate::sphere_study_gltf(&serde_json::json!({}), [0.5, 0.5, 0.5, 1.0]);
    let plain = load_from_bytes(plain_text.as_bytes(), Path::new("."), "plain.gltf").unwrap();
    let features = SceneFeatures::of(&plain);
    assert_eq!(features.key(), "plain");

    let project = common::project();
    let shader = project
        .registry
        .get("scene")
        .and_then(|k| k.shader.clone())
        .unwrap();
    let names = |m: &naga::Module| -> Vec<String> {
        m.functions
            .iter()
            .filter_map(|(_, f)| f.name.clone())
            .chain(m.entry_points.iter().map(|e| e.name.clone()))
            .collect()
    };
    let full = names(&shader.composed.module);
    // The variant the registry composes for the plain scene.
    let lean = shader.variants.as_ref().unwrap().module(features).unwrap();
    let lean = names(&lean);
    assert!(
        full.iter().any(|n| n == "fs_proxy"),
        "the full shader has fs_proxy"
    );
    assert!(
        !lean.iter().any(|n| n == "fs_proxy"),
        "the plain variant still has fs_proxy"
    );
    // The Ward and noise code is not called (naga_oil keeps only what is used).
    for gone in ["ward", "simplex3"] {
        assert!(
            full.iter().any(|n| n.contains(gone)),
            "the full shader uses {gone}: {full:?}"
        );
        assert!(
            !lean.iter().any(|n| n.contains(gone)),
            "the plain variant still has {gone}: {lean:?}"
        );
    }
}

#[test]
fn shipped_animated_scene_is_the_generators_output() {
    let shipped =
        std::fs::read_to_string(common::root().join("assets/scenes/still_life_animated.gltf"))
            .unwrap();
    assert!(
        shipped == generate::still_life_animated_gltf(),
        "assets/scenes/still_life_animated.gltf is stale: run `cargo run --example generate_assets`"
    );
}

fn animated() -> atelier::scene::Scene {
    atelier::scene::load_from_bytes(
        generate::still_life_animated_gltf().as_bytes(),
        std::path::Path::new("."),
        "still_life_animated.gltf",
    )
    .unwrap()
}

/// The world position of a mesh's origin at a time.
fn origin_at(scene: &atelier::scene::Scene, mesh: &str, t: f32) -> glam::DVec3 {
    let m = scene.meshes.iter().find(|m| m.name == mesh).unwrap();
    let pose = scene.rig.pose(t);
    pose[m.node.unwrap()]
        .transform_point3(glam::Vec3::ZERO)
        .as_dvec3()
}

#[test]
fn animation_keys_interpolate_as_gltf_specifies() {
    use std::f64::consts::PI;
    let scene = animated();
    assert!(scene.rig.is_animated());
    assert_eq!(scene.rig.duration(), 2.0);
    // LINEAR translation: the sphere's lift is |sin(πt)|·0.8 at the keys (every 0.25 s), lerped
    // between them (f64 reference).
    let rest = origin_at(&scene, "sphere", 0.0);
    let lift = |t: f64| (t * PI).sin().abs() * 0.8;
    for t in [0.0f64, 0.25, 0.6, 1.1, 1.9, 2.0, 5.0] {
        let k = ((t / 0.25).floor() as usize).min(7);
        let (t0, t1) = (k as f64 * 0.25, (k + 1) as f64 * 0.25);
        let s = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
        let expected = lift(t0) + (lift(t1) - lift(t0)) * s;
        let y = origin_at(&scene, "sphere", t as f32).y - rest.y;
        assert!(
            (y - expected).abs() < 1e-5,
            "t = {t}: lift {y}, expected {expected}"
        );
    }
    // LINEAR rotation is slerped: the box turns at a constant rate, π/4 per second about +Y.
    let box_mesh = scene.meshes.iter().find(|m| m.name == "box").unwrap();
    let heading = |t: f32| {
        let pose = scene.rig.pose(t);
        let x = pose[box_mesh.node.unwrap()].transform_vector3(glam::Vec3::X);
        f64::from(x.z).atan2(f64::from(x.x))
    };
    for t in [0.3f32, 0.5, 1.25, 1.75] {
        let turned = heading(0.0) - heading(t);
        let expected = f64::from(t) * PI / 4.0;
        assert!(
            (turned - expected).abs() < 1e-5,
            "t = {t}: turned {turned}, expected {expected}"
        );
    }
    // CUBICSPLINE with zero tangents: the camera dollies 2.5 units with the Hermite ease
    // 3s² − 2s³.
    let camera = scene.camera_node.expect("the camera comes from the file");
    let eye = |t: f32| {
        scene.rig.pose(t)[camera]
            .transform_point3(glam::Vec3::ZERO)
            .as_dvec3()
    };
    for t in [0.5f64, 1.0, 1.7] {
        let s = t / 2.0;
        let expected = 2.5 * (3.0 * s * s - 2.0 * s * s * s);
        let moved = (eye(t as f32) - eye(0.0)).length();
        assert!(
            (moved - expected).abs() < 1e-4,
            "t = {t}: dolly {moved}, expected {expected}"
        );
    }
}

#[test]
fn broken_animations_are_refused_with_the_channel_named() {
    let base: serde_json::Value =
        serde_json::from_str(&generate::still_life_animated_gltf()).unwrap();
    let load = |doc: &serde_json::Value| {
        atelier::scene::load_from_bytes(
            doc.to_string().as_bytes(),
            std::path::Path::new("."),
            "broken.gltf",
        )
        .map(|_| ())
        .unwrap_err()
        .to_string()
    };
    // Cubic-spline output read as LINEAR: 2 keys, 6 values.
    let mut doc = base.clone();
    doc["animations"][0]["samplers"][2]["interpolation"] = serde_json::json!("LINEAR");
    let e = load(&doc);
    assert!(
        e.contains("broken.gltf")
            && e.contains("channel 2")
            && e.contains("2 key(s) need 2 value(s), the output accessor holds 6"),
        "{e}"
    );
    // Rotation keys given to a translation channel.
    let mut doc = base.clone();
    doc["animations"][0]["samplers"][0]["output"] =
        doc["animations"][0]["samplers"][1]["output"].clone();
    let e = load(&doc);
    assert!(e.contains("has type Vec4; expected one of [Vec3]"), "{e}");
    // Morph weights given vectors, and a control morph target of the wrong length.
    let mut doc = base.clone();
    doc["animations"][0]["samplers"][3]["output"] =
        doc["animations"][0]["samplers"][0]["output"].clone();
    let e = load(&doc);
    assert!(
        e.contains("channel 3") && e.contains("expected one of [Scalar]"),
        "{e}"
    );
    let mut doc = base.clone();
    let vase = doc["meshes"]
        .as_array()
        .unwrap()
        .iter()
        .position(|m| m["name"] == "vase")
        .unwrap();
    doc["meshes"][vase]["primitives"][0]["targets"][0]["_CTRL_PIGMENT"] =
        doc["animations"][0]["samplers"][0]["output"].clone();
    let e = load(&doc);
    assert!(
        e.contains("`vase` primitive 0: morph target 0: _CTRL_PIGMENT has 9 elements"),
        "{e}"
    );
    // Key times taken from a value accessor: not a scalar.
    let mut doc = base;
    doc["animations"][0]["samplers"][0]["input"] =
        doc["animations"][0]["samplers"][0]["output"].clone();
    let e = load(&doc);
    assert!(e.contains("expected one of [Scalar]"), "{e}");
}

#[test]
fn keyframed_control_values_come_from_morph_targets_and_reach_the_control_map() {
    // On the CPU: the vase's morph target adds 1 to pigment density, weighted 0 → 1 over 2 s.
    let scene = animated();
    let vase = scene.meshes.iter().find(|m| m.name == "vase").unwrap();
    let morph = vase.morph.as_ref().expect("the vase's control morph");
    assert_eq!(morph.targets.len(), 1);
    assert_eq!(morph.default_weights, [0.0]);
    let node = scene.rig.nodes[vase.node.unwrap()].gltf_index;
    for (t, w) in [
        (0.0f32, 0.0f32),
        (0.5, 0.25),
        (1.0, 0.5),
        (2.0, 1.0),
        (3.0, 1.0),
    ] {
        let weights = scene.rig.weights(t);
        assert!(
            (weights[&node][0] - w).abs() < 1e-6,
            "t = {t}: {:?}",
            weights[&node]
        );
        let morphed = morph.apply(&vase.vertices, &weights[&node]);
        let d = morphed[7].control[0][2] - vase.vertices[7].control[0][2];
        assert!(
            (d - w).abs() < 1e-6,
            "t = {t}: density offset {d}, expected {w}"
        );
        assert_eq!(
            morphed[7].control[1], vase.vertices[7].control[1],
            "another map moved"
        );
    }
    // On the GPU, through the camera at rest: the vase's density rises by the weight and
    // nothing else does by that much.
    let project = common::project();
    let loaded = atelier::project::LoadedGraph {
        graph: common::graph(
            r#"Graph(format: 1, scene: "../assets/scenes/still_life_animated.gltf", nodes: {"scene": (kind: "scene"), "out": (kind: "output")}, links: [("scene.color", "out.color")])"#,
        ),
        path: common::root().join("graphs/keyframed.ron"),
    };
    let mut renderer = Renderer::new_headless().unwrap();
    let read = |renderer: &mut Renderer, target: &str, time: f32, channel: usize| -> Vec<f32> {
        let request = RenderRequest {
            width: 96,
            height: 54,
            target: Some(SocketRef::parse(target).unwrap()),
            camera: Some(scene.camera),
            time,
            ..Default::default()
        };
        let r = renderer.render(&project, &loaded, &request).unwrap();
        let n = r.image.data.len() / (96 * 54);
        r.image
            .data
            .chunks_exact(n)
            .map(|p| p[channel.min(n - 1)])
            .collect()
    };
    let (d0, d1, d2) = (
        read(&mut renderer, "scene.pigment_ctrl", 0.0, 2),
        read(&mut renderer, "scene.pigment_ctrl", 1.0, 2),
        read(&mut renderer, "scene.pigment_ctrl", 2.0, 2),
    );
    // Only pixels that see the same surface at all three times (the turning box passes in
    // front of the vase half-way).
    let (z0, z1, z2) = (
        read(&mut renderer, "scene.depth", 0.0, 0),
        read(&mut renderer, "scene.depth", 1.0, 0),
        read(&mut renderer, "scene.depth", 2.0, 0),
    );
    let vase_pixels: Vec<usize> = (0..d0.len())
        .filter(|&i| z0[i] == z1[i] && z1[i] == z2[i])
        .filter(|&i| (d2[i] - d0[i] - 1.0).abs() < 1e-3)
        .collect();
    assert!(
        vase_pixels.len() > 30,
        "{} pixels gained the keyed density",
        vase_pixels.len()
    );
    for &i in &vase_pixels {
        assert!(
            (d1[i] - d0[i] - 0.5).abs() < 1e-3,
            "pixel {i}: half-way the density rose by {}, not 0.5",
            d1[i] - d0[i]
        );
    }
}

// ---- The Utah teapot -------------------------------------------------------------------

/// Newell's table read here without the generator: (patches of 16 point indices, points).
fn newell_table() -> Vec<[[glam::DVec3; 4]; 4]> {
    let text =
        std::fs::read_to_string(common::root().join("assets/scenes/newell_teapot.txt")).unwrap();
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    let patches: usize = lines[0].trim().parse().unwrap();
    let points: usize = lines[1 + patches].trim().parse().unwrap();
    let point = |k: usize| {
        let c: Vec<f64> = lines[2 + patches + k]
            .split(',')
            .map(|c| c.trim().parse().unwrap())
            .collect();
        glam::DVec3::new(c[0], c[1], c[2])
    };
    assert_eq!((patches, points), (32, 306));
    (0..patches)
        .map(|k| {
            let idx: Vec<usize> = lines[1 + k]
                .split(',')
                .map(|i| i.trim().parse().unwrap())
                .collect();
            let mut p = [[glam::DVec3::ZERO; 4]; 4];
            for (slot, i) in idx.iter().enumerate() {
                p[slot / 4][slot % 4] = point(i - 1);
            }
            p
        })
        .collect()
}

/// A point of a bicubic Bézier patch by de Casteljau's construction (u over the rows, v along
/// them): a reference independent of the generator's Bernstein sums.
fn bezier(p: &[[glam::DVec3; 4]; 4], u: f64, v: f64) -> glam::DVec3 {
    let curve = |c: [glam::DVec3; 4], t: f64| {
        let l1 = [0, 1, 2].map(|i| c[i].lerp(c[i + 1], t));
        let l2 = [0, 1].map(|i| l1[i].lerp(l1[i + 1], t));
        l2[0].lerp(l2[1], t)
    };
    curve(p.map(|row| curve(row, v)), u)
}

/// The patch's unit normal by central finite differences (one-sided at its borders), in the
/// table's orientation ∂S/∂v × ∂S/∂u; where a row collapses to a point, the normal of the
/// neighbouring row 10⁻⁴ away.
fn finite_difference_normal(p: &[[glam::DVec3; 4]; 4], u: f64, v: f64) -> glam::DVec3 {
    let h = 1e-5;
    let d = |t: f64| ((t - h).max(0.0), (t + h).min(1.0));
    let ((u0, u1), (v0, v1)) = (d(u), d(v));
    let su = (bezier(p, u1, v) - bezier(p, u0, v)) / (u1 - u0);
    let sv = (bezier(p, u, v1) - bezier(p, u, v0)) / (v1 - v0);
    if sv.length() < 1e-6 {
        return finite_difference_normal(p, if u < 0.5 { 1e-4 } else { 1.0 - 1e-4 }, v);
    }
    sv.cross(su).normalize()
}

/// Patches of each teapot mesh (rim, body and bottom; lid; handle; spout).
fn teapot_patches_of(mesh: &str) -> Vec<usize> {
    match mesh {
        "teapot_body" => (0..12).chain(28..32).collect(),
        "teapot_lid" => (20..28).collect(),
        "teapot_handle" => (12..16).collect(),
        "teapot_spout" => (16..20).collect(),
        _ => panic!("not a teapot part: {mesh}"),
    }
}

const TEAPOT_PARTS: [&str; 4] = ["teapot_body", "teapot_lid", "teapot_handle", "teapot_spout"];

fn teapot() -> atelier::scene::Scene {
    let text = generate::teapot_gltf().unwrap();
    load_from_bytes(text.as_bytes(), Path::new("."), "teapot.gltf").unwrap()
}

#[test]
fn shipped_teapot_is_the_generators_output() {
    let scenes = common::root().join("assets/scenes");
    let shipped = std::fs::read_to_string(scenes.join("teapot.gltf")).unwrap();
    assert!(
        shipped == generate::teapot_gltf().unwrap(),
        "assets/scenes/teapot.gltf is stale: run `cargo run --example generate_assets -- scenes`"
    );
    let shipped = std::fs::read_to_string(scenes.join("teapot.art.json")).unwrap();
    assert!(
        shipped == generate::teapot_art_json(),
        "assets/scenes/teapot.art.json is stale: run `cargo run --example generate_assets -- scenes`"
    );
    let notice = std::fs::read_to_string(scenes.join("TEAPOT-NOTICE.txt")).unwrap();
    assert!(notice.contains("Martin Newell") && notice.contains("public domain"));
}

#[test]
fn teapot_loads_with_its_parts_triangles_and_camera() {
    let scene = teapot();
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    assert!(scene.camera_from_file);
    assert!(scene.lights.is_empty(), "lit by the default key light");
    let names: Vec<&str> = scene.meshes.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "table",
            "teapot_body",
            "teapot_lid",
            "teapot_handle",
            "teapot_spout"
        ]
    );
    // 16 × 16 quads per patch, two triangles each, less one per quad of the eight patches that
    // collapse a row into a point (four at the lid's apex, four at the bottom's centre).
    let n = generate::TEAPOT_SEGMENTS as usize;
    assert_eq!(n, 16);
    let triangles = |name: &str| {
        scene
            .meshes
            .iter()
            .find(|m| m.name == name)
            .unwrap()
            .indices
            .len()
            / 3
    };
    assert_eq!(triangles("teapot_body"), 16 * 2 * n * n - 4 * n);
    assert_eq!(triangles("teapot_lid"), 8 * 2 * n * n - 4 * n);
    assert_eq!(triangles("teapot_handle"), 4 * 2 * n * n);
    assert_eq!(triangles("teapot_spout"), 4 * 2 * n * n);
    let total: usize = TEAPOT_PARTS.iter().map(|p| triangles(p)).sum();
    assert_eq!(total, 16256);
    let glaze = scene
        .materials
        .iter()
        .position(|m| m.name == "glaze")
        .unwrap();
    for part in TEAPOT_PARTS {
        let mesh = scene.meshes.iter().find(|m| m.name == part).unwrap();
        assert_eq!(mesh.material, Some(glaze), "{part}");
        // No zero-area triangle, and every triangle winds counter-clockwise around the
        // normals of its corners (front faces outside).
        for tri in mesh.indices.chunks(3) {
            let [a, b, c] = [0, 1, 2].map(|k| &mesh.vertices[tri[k] as usize]);
            let [pa, pb, pc] = [a, b, c].map(|v| glam::Vec3::from(v.position));
            let face = (pb - pa).cross(pc - pa);
            assert!(face.length() > 1e-9, "{part}: degenerate triangle {tri:?}");
            for v in [a, b, c] {
                assert!(
                    face.normalize().dot(glam::Vec3::from(v.normal)) > 0.5,
                    "{part}: triangle {tri:?} winds against its normals"
                );
            }
        }
    }
}

#[test]
fn teapot_normals_agree_with_finite_differences_of_the_patches() {
    use std::collections::HashMap;
    let patches = newell_table();
    let scene = teapot();
    // Samples by cell of 10⁻³; a vertex matches the samples within 10⁻⁵ of it (f32 rounding),
    // looked up in its cell and the neighbouring ones.
    let cell = |p: glam::DVec3| (p * 1e3).floor().as_i64vec3();
    let near = |reference: &HashMap<[i64; 3], Vec<(glam::DVec3, glam::DVec3)>>, p: glam::DVec3| {
        let c = cell(p);
        let mut found = Vec::new();
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let k = (c + glam::I64Vec3::new(dx, dy, dz)).to_array();
                    for (q, n) in reference.get(&k).into_iter().flatten() {
                        if q.distance(p) < 1e-5 {
                            found.push(*n);
                        }
                    }
                }
            }
        }
        found
    };
    let n = generate::TEAPOT_SEGMENTS as usize;
    for part in TEAPOT_PARTS {
        let mesh = scene.meshes.iter().find(|m| m.name == part).unwrap();
        // Every parameter sample of the part's patches, by position in the table's space.
        let mut reference: HashMap<[i64; 3], Vec<(glam::DVec3, glam::DVec3)>> = HashMap::new();
        for &k in &teapot_patches_of(part) {
            for i in 0..=n {
                for j in 0..=n {
                    let (u, v) = (i as f64 / n as f64, j as f64 / n as f64);
                    let normal = finite_difference_normal(&patches[k], u, v);
                    let at = bezier(&patches[k], u, v);
                    reference
                        .entry(cell(at).to_array())
                        .or_default()
                        .push((at, normal));
                }
            }
        }
        let mut worst = 0.0f64;
        for (i, v) in mesh.vertices.iter().enumerate() {
            let p = glam::Vec3::from(v.position).as_dvec3();
            let normal = glam::Vec3::from(v.normal).as_dvec3();
            assert!(
                (normal.length() - 1.0).abs() < 1e-5,
                "{part} vertex {i}: normal {normal}"
            );
            let candidates = near(&reference, p);
            assert!(
                !candidates.is_empty(),
                "{part} vertex {i} at {p} is no sample of its patches"
            );
            let angle = candidates
                .iter()
                .map(|r| r.dot(normal).clamp(-1.0, 1.0).acos())
                .fold(f64::MAX, f64::min);
            worst = worst.max(angle);
        }
        assert!(
            worst < 1e-3,
            "{part}: a normal is {worst} rad off the surface's"
        );
        // And every sample of the surface is in the mesh (nothing left out, no cracks).
        let mut vertices: HashMap<[i64; 3], Vec<(glam::DVec3, glam::DVec3)>> = HashMap::new();
        for v in &mesh.vertices {
            let p = glam::Vec3::from(v.position).as_dvec3();
            vertices.entry(cell(p).to_array()).or_default().push((p, p));
        }
        for (at, _) in reference.values().flatten() {
            assert!(
                !near(&vertices, *at).is_empty(),
                "{part}: no vertex at {at}"
            );
        }
    }
}

#[test]
fn teapot_normals_point_out_of_the_pot() {
    let patches = newell_table();
    let scene = teapot();
    let mesh = |name: &str| scene.meshes.iter().find(|m| m.name == name).unwrap();
    // Body and lid are each closed but for one flat disc at z = 2.4 (the opening, the lid's
    // rim): the signed volume of the outward-wound surface about a point of that disc is the
    // volume it bounds, positive.
    for (part, at_least) in [("teapot_body", 20.0), ("teapot_lid", 0.5)] {
        let m = mesh(part);
        let origin = glam::DVec3::new(0.0, 0.0, 2.4);
        let volume: f64 = m
            .indices
            .chunks(3)
            .map(|t| {
                let [a, b, c] = [0, 1, 2].map(|k| {
                    glam::Vec3::from(m.vertices[t[k] as usize].position).as_dvec3() - origin
                });
                a.dot(b.cross(c)) / 6.0
            })
            .sum();
        assert!(volume > at_least, "{part}: signed volume {volume}");
    }
    // Handle and spout tube: normals point away from the centre of their cross-section (the
    // two half-tube patches at the same u), except the spout's flared lip (its last section).
    for (part, first) in [("teapot_handle", 12), ("teapot_spout", 16)] {
        let sections = if part == "teapot_spout" { 1 } else { 2 };
        for s in 0..sections {
            let halves = [&patches[first + 2 * s], &patches[first + 2 * s + 1]];
            for i in 1..8 {
                let u = i as f64 / 8.0;
                let ring: Vec<glam::DVec3> = halves
                    .iter()
                    .flat_map(|p| (0..8).map(move |j| bezier(p, u, j as f64 / 8.0)))
                    .collect();
                let centre = ring.iter().sum::<glam::DVec3>() / ring.len() as f64;
                for p in halves {
                    for j in 1..8 {
                        let v = j as f64 / 8.0;
                        let n = finite_difference_normal(p, u, v);
                        assert!(
                            n.dot(bezier(p, u, v) - centre) > 0.0,
                            "{part} at ({u}, {v})"
                        );
                    }
                }
            }
        }
    }
    // The mesh's normals at the lid's apex and the bottom's centre, where a patch row
    // collapses: straight up and straight down.
    let at = |name: &str, z: f32| {
        mesh(name)
            .vertices
            .iter()
            .filter(|v| glam::Vec3::from(v.position).distance(glam::Vec3::new(0.0, 0.0, z)) < 1e-5)
            .map(|v| v.normal[2])
            .collect::<Vec<f32>>()
    };
    let apex = at("teapot_lid", 3.15);
    assert!(
        !apex.is_empty() && apex.iter().all(|z| *z > 0.9999),
        "{apex:?}"
    );
    let bottom = at("teapot_body", 0.0);
    assert!(
        !bottom.is_empty() && bottom.iter().all(|z| *z < -0.9999),
        "{bottom:?}"
    );
}

#[test]
fn teapot_bounds_stand_it_on_the_table_in_the_frame() {
    let patches = newell_table();
    // The surface's extent in the table's space (Z up), sampled finely.
    let (mut lo, mut hi) = (glam::DVec3::splat(f64::MAX), glam::DVec3::splat(f64::MIN));
    for p in &patches {
        for i in 0..=64 {
            for j in 0..=64 {
                let q = bezier(p, i as f64 / 64.0, j as f64 / 64.0);
                lo = lo.min(q);
                hi = hi.max(q);
            }
        }
    }
    assert!(
        (lo.z, hi.z) == (0.0, 3.15) || (hi.z - 3.15).abs() < 1e-9,
        "{lo} {hi}"
    );
    // Stood up in glTF's Y-up world: (x, y, z) → (x, z, −y), 0.005 above the table top.
    let expected_min = glam::DVec3::new(lo.x, lo.z + 0.005, -hi.y);
    let expected_max = glam::DVec3::new(hi.x, hi.z + 0.005, -lo.y);
    let scene = teapot();
    let (mut min, mut max) = (glam::Vec3::splat(f32::MAX), glam::Vec3::splat(f32::MIN));
    for m in scene
        .meshes
        .iter()
        .filter(|m| m.name.starts_with("teapot_"))
    {
        for v in &m.vertices {
            let w = m
                .world_from_mesh
                .transform_point3(glam::Vec3::from(v.position));
            min = min.min(w);
            max = max.max(w);
        }
    }
    let (min, max) = (min.as_dvec3(), max.as_dvec3());
    assert!(
        (min - expected_min).abs().max_element() < 5e-3
            && (max - expected_max).abs().max_element() < 5e-3,
        "teapot bounds {min}..{max}, expected {expected_min}..{expected_max}"
    );
    // The table top lies at y = 0 under the whole pot, and the scene's bounds hold both.
    let table = scene.meshes.iter().find(|m| m.name == "table").unwrap();
    let top = table
        .vertices
        .iter()
        .map(|v| {
            table
                .world_from_mesh
                .transform_point3(glam::Vec3::from(v.position))
        })
        .fold(glam::Vec3::splat(f32::MIN), glam::Vec3::max);
    let bottom_corner = table
        .vertices
        .iter()
        .map(|v| {
            table
                .world_from_mesh
                .transform_point3(glam::Vec3::from(v.position))
        })
        .fold(glam::Vec3::splat(f32::MAX), glam::Vec3::min);
    assert!(top.y.abs() < 1e-6, "table top at {}", top.y);
    assert!(bottom_corner.x < min.x as f32 && top.x > max.x as f32);
    assert!(bottom_corner.z < min.z as f32 && top.z > max.z as f32);
    let (smin, smax) = scene.bounds;
    assert!(smin.cmple(min.as_vec3()).all() && smax.cmpge(max.as_vec3()).all());
    // The camera frames the pot: every corner of its box projects inside a 16:9 frame, and
    // the pot spans more than half the frame's width.
    let clip = scene.camera.projection(16.0 / 9.0) * scene.camera.view();
    let (mut left, mut right) = (f32::MAX, f32::MIN);
    for k in 0..8 {
        let pick = |bit: usize, a: f64, b: f64| if k >> bit & 1 == 0 { a } else { b };
        let corner = glam::Vec3::new(
            pick(0, min.x, max.x) as f32,
            pick(1, min.y, max.y) as f32,
            pick(2, min.z, max.z) as f32,
        );
        let ndc = clip.project_point3(corner);
        assert!(
            ndc.x.abs() < 1.0 && ndc.y.abs() < 1.0,
            "corner {corner} at {ndc}"
        );
        left = left.min(ndc.x);
        right = right.max(ndc.x);
    }
    assert!(
        right - left > 0.8,
        "the pot spans {} of the frame's width",
        (right - left) / 2.0
    );
}

#[test]
fn teapot_controls_and_its_proxy_reach_the_control_maps() {
    let path = common::root().join("assets/scenes/teapot.gltf");
    // The sidecar's proxy joins the scene on load (and only then).
    assert!(
        atelier::scene::load_gltf(&path)
            .unwrap()
            .meshes
            .iter()
            .all(|m| m.proxy.is_none())
    );
    let scene = atelier::scene::load(&path).unwrap();
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    let proxy = scene
        .meshes
        .iter()
        .find(|m| m.name == "shadow_bleed")
        .unwrap();
    assert!(proxy.proxy.is_some());
    assert!(
        proxy
            .vertices
            .iter()
            .all(|v| v.control[3][2] == 0.9 && v.control[2][0] == -0.3)
    );
    // Painted on the pot: wider edges on handle and spout only; pigment density high on some
    // vertices (the shaded side) and zero on others (the lit side).
    for part in TEAPOT_PARTS {
        let m = scene.meshes.iter().find(|m| m.name == part).unwrap();
        let edged = m.vertices.iter().all(|v| v.control[2][1] == 0.3);
        assert_eq!(
            edged,
            part == "teapot_handle" || part == "teapot_spout",
            "{part}"
        );
    }
    let body = scene
        .meshes
        .iter()
        .find(|m| m.name == "teapot_body")
        .unwrap();
    assert!(body.vertices.iter().any(|v| v.control[0][2] > 0.25));
    assert!(body.vertices.iter().any(|v| v.control[0][2] == 0.0));

    // On the GPU: the abstraction map holds the proxy's blending where its footprint is and
    // nothing far from it; the pigment map is denser on the pot's side away from the key
    // light (upper left of the camera) than on its lit side.
    let project = common::project();
    let graph = project.load_graph("graphs/framework.ron").unwrap();
    let mut renderer = Renderer::new_headless().unwrap();
    let (w, h) = (192u32, 108u32);
    let mut at = |target: &str| {
        let request = RenderRequest {
            width: w,
            height: h,
            target: Some(SocketRef::parse(target).unwrap()),
            scene: Some(path.clone()),
            ..Default::default()
        };
        let r = renderer.render(&project, &graph, &request).unwrap();
        assert_eq!(r.image.non_finite_count(), 0, "{target}");
        r.image
    };
    let abstraction = at("scene.abstraction_ctrl");
    let pigment = at("scene.pigment_ctrl");
    let blended = abstraction
        .data
        .chunks(4)
        .filter(|p| (p[2] - 0.9).abs() < 1e-3)
        .count();
    let total = (w * h) as usize;
    assert!(
        blended > total / 100 && blended < total / 4,
        "{blended} pixels blended"
    );
    assert_eq!(abstraction.pixel(0, 0)[2], 0.0);
    assert_eq!(abstraction.pixel(w - 1, 0)[2], 0.0);
    let density: Vec<f32> = pigment.data.chunks(4).map(|p| p[2]).collect();
    let mean = |x0: u32, x1: u32| {
        let v: Vec<f32> = (0..h)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .map(|(x, y)| density[(y * w + x) as usize])
            .filter(|d| *d != 0.0)
            .collect();
        v.iter().sum::<f32>() / v.len().max(1) as f32
    };
    // The pot spans about 26 % to 72 % of the frame's width.
    let (left, right) = (
        mean(w * 28 / 100, w * 42 / 100),
        mean(w * 56 / 100, w * 70 / 100),
    );
    assert!(right > left + 0.1, "density left {left}, right {right}");
}

#[test]
fn the_still_life_tablecloth_is_no_edge_field() {
    // A painter lays the table in as one wash: its texture varies slowly and faintly, so
    // neither edge detection nor impasto finds structure in it.
    let scene = still_life();
    let table = scene.meshes.iter().find(|m| m.name == "table").unwrap();
    let material = &scene.materials[table.material.unwrap()];
    let texture = &scene.textures[material.base_color_texture.unwrap()];
    let (tw, th) = (texture.width as usize, texture.height as usize);
    let luma = |x: usize, y: usize| {
        let p = &texture.rgba8[(y % th * tw + x % tw) * 4..][..3];
        0.2126 * f32::from(p[0]) + 0.7152 * f32::from(p[1]) + 0.0722 * f32::from(p[2])
    };
    let (mut lo, mut hi, mut step) = (f32::MAX, f32::MIN, 0.0f32);
    for y in 0..th {
        for x in 0..tw {
            let l = luma(x, y);
            lo = lo.min(l);
            hi = hi.max(l);
            // Seamless, and no texel-to-texel step (the old linen's weave stepped by 50).
            step = step
                .max((luma(x + 1, y) - l).abs())
                .max((luma(x, y + 1) - l).abs());
        }
    }
    assert!(hi - lo < 24.0, "luma range {lo}..{hi} of 255");
    assert!(step <= 2.0, "neighbouring texels differ by {step} of 255");
    // One tile over the table top (no repeats that shrink it).
    let uv_span = table
        .vertices
        .iter()
        .map(|v| v.uv[0].abs().max(v.uv[1].abs()))
        .fold(0.0f32, f32::max);
    assert!(uv_span <= 1.0);
    // Lighter, narrower edges painted on it.
    assert!(
        table
            .vertices
            .iter()
            .all(|v| v.control[2][0] < 0.0 && v.control[2][1] < 0.0)
    );
}

// ---- Distances that follow the scene ---------------------------------------------------

/// A third-party model far from the origin and from its camera: the glTF sample BoxTextured
/// (1 unit) scaled to 150 units, moved to (1000, 200, −500), and a file camera 650 units away
/// looking at it. Returns the file and the camera's unit direction from the box.
fn far_box(dir: &Path) -> (std::path::PathBuf, glam::Vec3) {
    let text =
        std::fs::read_to_string(common::root().join("tests/data/gltf/BoxTextured.gltf")).unwrap();
    let mut doc: Value = serde_json::from_str(&text).unwrap();
    let center = glam::Vec3::new(1000.0, 200.0, -500.0);
    let to_camera = glam::Vec3::new(0.55, 0.45, 0.7).normalize();
    let eye = center + to_camera * 650.0;
    // The root node's Z-up → Y-up matrix, scaled and moved.
    let root: Vec<f32> = doc["nodes"][0]["matrix"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap() as f32)
        .collect();
    let placed = glam::Mat4::from_translation(center)
        * glam::Mat4::from_scale(glam::Vec3::splat(150.0))
        * glam::Mat4::from_cols_slice(&root);
    doc["nodes"][0]["matrix"] = serde_json::json!(placed.to_cols_array());
    let (_, rotation, _) = glam::Mat4::look_at_rh(eye, center, glam::Vec3::Y)
        .inverse()
        .to_scale_rotation_translation();
    doc["cameras"] = serde_json::json!([{"type": "perspective",
        "perspective": {"yfov": 0.5, "znear": 1.0, "zfar": 5000.0}}]);
    let nodes = doc["nodes"].as_array_mut().unwrap();
    nodes.push(
        serde_json::json!({"camera": 0, "translation": eye.to_array(),
        "rotation": rotation.to_array()}),
    );
    let camera_node = nodes.len() - 1;
    doc["scenes"][0]["nodes"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!(camera_node));
    let path = dir.join("far_box.gltf");
    std::fs::write(&path, serde_json::to_string(&doc).unwrap()).unwrap();
    (path, to_camera)
}

/// Of the object pixels (scene surface mask), the fraction whose 8-bit sRGB colour differs
/// from the paper (the median background colour) by more than 0.1 in some channel, and the
/// mean of that largest difference.
fn object_contrast(
    out: &atelier::render::Rendered,
    mask: &atelier::render::Rendered,
) -> (f64, f64) {
    let rgba = atelier::image_io::to_rgba8(&out.image, out.socket_type);
    let on: Vec<bool> = mask
        .image
        .data
        .chunks_exact(4)
        .map(|p| p[3] > 0.5)
        .collect();
    let paper: Vec<f64> = (0..3)
        .map(|c| {
            let mut v: Vec<u8> = rgba
                .chunks_exact(4)
                .zip(&on)
                .filter(|(_, o)| !**o)
                .map(|(p, _)| p[c])
                .collect();
            v.sort_unstable();
            f64::from(v[v.len() / 2]) / 255.0
        })
        .collect();
    let diffs: Vec<f64> = rgba
        .chunks_exact(4)
        .zip(&on)
        .filter(|(_, o)| **o)
        .map(|(p, _)| {
            (0..3)
                .map(|c| (f64::from(p[c]) / 255.0 - paper[c]).abs())
                .fold(0.0, f64::max)
        })
        .collect();
    assert!(
        diffs.len() > on.len() / 10,
        "the box covers {} of {} pixels",
        diffs.len(),
        on.len()
    );
    let clear = diffs.iter().filter(|d| **d > 0.1).count() as f64 / diffs.len() as f64;
    (clear, diffs.iter().sum::<f64>() / diffs.len() as f64)
}

#[test]
fn a_third_party_scene_far_from_its_camera_shows_its_objects_in_every_style() {
    let dir = tempfile::tempdir().unwrap();
    let (scene, to_camera) = far_box(dir.path());
    let project = common::project();
    let mut renderer = Renderer::new_headless().unwrap();
    let request = |target: Option<&str>| RenderRequest {
        width: 192,
        height: 108,
        scene: Some(scene.clone()),
        target: target.map(|t| SocketRef::parse(t).unwrap()),
        ..Default::default()
    };
    // The visible depths by hand: the box's corners lie 75 · (|x| + |y| + |z|) of the view
    // direction nearer and farther than its centre, 650 units away (all of it is in view).
    let reach = 75.0 * (to_camera.x.abs() + to_camera.y.abs() + to_camera.z.abs());
    let (near, far) = (f64::from(650.0 - reach), f64::from(650.0 + reach));
    for style in ["watercolor", "oil", "charcoal"] {
        let graph = project.load_graph(format!("graphs/{style}.ron")).unwrap();
        let mask = renderer
            .render(&project, &graph, &request(Some("scene.specular")))
            .unwrap();
        let out = renderer.render(&project, &graph, &request(None)).unwrap();
        let (clear, mean) = object_contrast(&out, &mask);
        assert!(
            clear >= 0.5 && mean >= 0.1,
            "{style}: the box reads as paper: {:.0} % of its pixels differ from the paper by > 0.1, mean difference {mean:.3}",
            clear * 100.0
        );
        // The plan shows the depth range in use: from the nearest surface in view to 3.3 ×
        // the farthest (docs/material.md).
        let depth = out
            .plan
            .scene_relative
            .iter()
            .find(|r| r.param == "depth_range")
            .unwrap();
        assert_eq!(depth.mode, "auto", "{style}");
        let atelier::graph::ParamValue::Vector(v) = &depth.value else {
            panic!("{style}: {:?}", depth.value);
        };
        assert!(
            (v[0] - near).abs() < 1e-3 * near && (v[1] - 3.3 * far).abs() < 1e-3 * far,
            "{style}: depth range in use {v:?}, expected ({near:.2}, {:.2})",
            3.3 * far
        );
    }
    // MNPR's absolute ranges (depth 8–50, fade 25–300 scene units) erase the same box into the
    // paper: what `auto` is for.
    let graph = project.load_graph("graphs/watercolor.ron").unwrap();
    let absolute = RenderRequest {
        exposed: [
            ("depth_range_mode", atelier::graph::ParamValue::Number(1.0)),
            (
                "atmosphere_range_mode",
                atelier::graph::ParamValue::Number(1.0),
            ),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect(),
        ..request(None)
    };
    let mask = renderer
        .render(&project, &graph, &request(Some("scene.specular")))
        .unwrap();
    let out = renderer.render(&project, &graph, &absolute).unwrap();
    let (clear, _) = object_contrast(&out, &mask);
    assert!(clear < 0.1, "absolute MNPR ranges: {clear}");
    let depth = &out.plan.scene_relative[0];
    assert_eq!(
        (depth.mode.as_str(), &depth.value),
        (
            "absolute",
            &atelier::graph::ParamValue::Vector(vec![8.0, 50.0])
        )
    );
}

#[test]
fn check_plan_prints_the_distances_in_use() {
    let run = |args: &[&str]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_atelier"))
            .args(args)
            .current_dir(common::root())
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    let text = run(&[
        "check",
        "graphs/watercolor.ron",
        "--plan",
        "--size",
        "480x270",
    ]);
    let line = |param: &str| {
        text.lines()
            .find(|l| l.starts_with(&format!("in use: prep.{param} = (")))
            .unwrap_or_else(|| panic!("no `{param}` line in:\n{text}"))
            .to_string()
    };
    assert!(line("depth_range").contains("(auto: "), "{text}");
    assert!(line("atmosphere_range").contains("(auto: "), "{text}");
    // The JSON has the same values, and they follow the still life's visible depths: the
    // range starts at the nearest surface and contains the farthest below 1.
    let json: Value = serde_json::from_str(
        run(&[
            "check",
            "graphs/watercolor.ron",
            "--json",
            "--size",
            "480x270",
        ])
        .trim(),
    )
    .unwrap();
    let depth = json["scene_relative"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["param"] == "depth_range")
        .unwrap();
    assert_eq!(depth["mode"], "auto");
    let v: Vec<f64> = depth["value"]
        .as_array()
        .map(|a| a.iter().map(|x| x.as_f64().unwrap()).collect())
        .unwrap_or_default();
    assert_eq!(v.len(), 2, "{depth}");
    assert!(v[0] > 0.5 && v[1] > 3.0 * v[0], "{depth}");
}

/// Appends a chain of `levels` nodes to the still life, each the only child of the one before
/// and translated by 0.01 along x, its last one (or, with `cycle`, the first again) closing it.
fn with_chain(levels: usize, cycle: bool) -> Value {
    let mut doc = generated();
    let first = doc["nodes"].as_array().unwrap().len();
    let mesh_node = doc["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .position(|n| n.get("mesh").is_some())
        .unwrap();
    let mesh = doc["nodes"][mesh_node]["mesh"].clone();
    let nodes = doc["nodes"].as_array_mut().unwrap();
    for k in 0..levels {
        let mut node =
            serde_json::json!({"name": format!("level{k}"), "translation": [0.01, 0, 0]});
        if k + 1 < levels {
            node["children"] = serde_json::json!([first + k + 1]);
        } else if cycle {
            node["children"] = serde_json::json!([first]);
        } else {
            node["mesh"] = mesh.clone();
        }
        nodes.push(node);
    }
    let scene = doc["scene"].as_u64().unwrap_or(0) as usize;
    doc["scenes"][scene]["nodes"]
        .as_array_mut()
        .unwrap()
        .push(Value::from(first));
    doc
}

/// Runs `f` on a thread with a small stack: an importer that recursed once per level would
/// overflow it on the hierarchies below (and abort the test binary) instead of refusing them.
fn on_small_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .stack_size(1024 * 1024)
        .spawn(f)
        .unwrap()
        .join()
        .unwrap()
}

#[test]
fn a_hierarchy_100000_levels_deep_is_refused_at_its_depth_limit() {
    let doc = with_chain(100_000, false);
    let message = on_small_stack(move || import_error(&doc));
    let first = generated()["nodes"].as_array().unwrap().len();
    // The chain's root is at depth 0, so `level257` is the first node below 256 levels.
    assert!(
        message.contains(&format!(
            "node {} `level257` is below 256 levels",
            first + 257
        )),
        "{message}"
    );
    assert!(message.len() < 300, "{} bytes: {message}", message.len());
}

#[test]
fn a_cycle_of_100000_nodes_is_refused_with_a_short_message() {
    let doc = with_chain(100_000, true);
    let message = on_small_stack(move || import_error(&doc));
    assert!(
        message.starts_with("broken.gltf: the node hierarchy is"),
        "{message}"
    );
    assert!(message.len() < 300, "{} bytes: {message}", message.len());
    // A short cycle is found as a cycle, naming the node that is its own descendant.
    let doc = with_chain(3, true);
    let first = generated()["nodes"].as_array().unwrap().len();
    let message = import_error(&doc);
    assert!(
        message.contains(&format!(
            "cyclic (node {first} `level0` is its own descendant)"
        )),
        "{message}"
    );
}

#[test]
fn a_hierarchy_within_the_depth_limit_places_its_leaf_through_every_level() {
    let levels = 200;
    let doc = with_chain(levels, false);
    let bytes = serde_json::to_vec(&doc).unwrap();
    let plain = load_from_bytes(
        generate::still_life_gltf().as_bytes(),
        Path::new("."),
        "still_life.gltf",
    )
    .unwrap();
    let deep = on_small_stack(move || {
        load_from_bytes(&bytes, Path::new("."), "deep.gltf").map_err(|e| e.to_string())
    })
    .unwrap();
    assert_eq!(deep.meshes.len(), plain.meshes.len() + 1);
    // The leaf's world translation is the sum of its ancestors' along x: 200 × 0.01.
    let leaf = deep.meshes.last().unwrap();
    let world = deep.rig.mesh_worlds(&deep.meshes, 0.0)[deep.meshes.len() - 1];
    let offset = world.transform_point3(glam::Vec3::ZERO);
    assert!(
        (offset.x - levels as f32 * 0.01).abs() < 1e-4 && offset.y.abs() < 1e-6,
        "leaf `{}` at {offset}",
        leaf.name
    );
}

/// glTF 2.0 sparse accessors: the Khronos sample SimpleSparseAccessor replaces three of its
/// fourteen base positions (indices 8, 10, 12) with sparse values; the expected positions are
/// the base grid with those three raised, worked out from the file's buffer by hand.
#[test]
fn a_sparse_accessor_gives_its_base_with_the_sparse_values_substituted() {
    let path = common::root().join("tests/data/gltf/SimpleSparseAccessor.gltf");
    let scene = atelier::scene::load_gltf(&path).expect("a sparse accessor loads");
    let mesh = &scene.meshes[0];
    let mut expected: Vec<[f32; 3]> = (0..7)
        .map(|x| [x as f32, 0.0, 0.0])
        .chain((0..7).map(|x| [x as f32, 1.0, 0.0]))
        .collect();
    expected[8] = [1.0, 2.0, 0.0];
    expected[10] = [3.0, 3.0, 0.0];
    expected[12] = [5.0, 4.0, 0.0];
    let positions: Vec<[f32; 3]> = mesh.vertices.iter().map(|v| v.position).collect();
    assert_eq!(positions, expected);
    assert_eq!(mesh.indices.len(), 36);
    // It renders in a style like any scene.
    let mut renderer = atelier::render::Renderer::new_headless().expect("renderer");
    let project = common::project();
    let loaded = common::scene_colour_graph();
    let request = atelier::render::RenderRequest {
        width: 64,
        height: 48,
        scene: Some(path),
        ..Default::default()
    };
    let r = renderer
        .render(&project, &loaded, &request)
        .expect("renders");
    assert_eq!(r.image.non_finite_count(), 0);
}

/// A sparse accessor whose indices are out of order, or past the count, is refused by name.
#[test]
fn a_broken_sparse_accessor_is_refused_naming_the_accessor() {
    let text =
        std::fs::read_to_string(common::root().join("tests/data/gltf/SimpleSparseAccessor.gltf"))
            .expect("sample");
    let mut json: serde_json::Value = serde_json::from_str(&text).expect("json");
    // Indices 8, 10, 12 become 8, 10, 10 (u16 at byte 240 of the buffer): not increasing.
    let uri = json["buffers"][0]["uri"].as_str().expect("uri").to_string();
    let (head, data) = uri.split_once(',').expect("data uri");
    use base64::Engine as _;
    let mut bytes = base64::engine::general_purpose::STANDARD
        .decode(data)
        .expect("base64");
    bytes[244..246].copy_from_slice(&10u16.to_le_bytes());
    json["buffers"][0]["uri"] = serde_json::Value::String(format!(
        "{head},{}",
        base64::engine::general_purpose::STANDARD.encode(&bytes)
    ));
    let e = atelier::scene::load_from_bytes(
        json.to_string().as_bytes(),
        std::path::Path::new("."),
        "sparse.gltf",
    )
    .expect_err("refused");
    let e = e.to_string();
    assert!(
        e.contains("sparse.gltf")
            && e.contains("accessor 1")
            && e.contains("sparse index 10 (entry 2)"),
        "{e}"
    );
}

/// A scene with two clips: the still life's motion, and `only_bounce` (its first channel
/// alone). The clip that plays is chosen by index or name; the first plays by default.
#[test]
fn the_animation_that_plays_is_chosen_by_index_or_name_and_defaults_to_the_first() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = common::two_clip_scene(dir.path());
    let project = common::project();
    let loaded = common::scene_colour_graph();
    let request = atelier::render::RenderRequest {
        width: 64,
        height: 48,
        scene: Some(path.clone()),
        time: 0.75,
        ..Default::default()
    };
    let mut renderer = atelier::render::Renderer::new_headless().expect("renderer");
    let mut picture = |clip: Option<&str>| {
        renderer.set_animation(clip.map(str::to_string));
        renderer
            .render(&project, &loaded, &request)
            .map(|r| r.image.data.clone())
    };
    let default = picture(None).expect("renders");
    let motion = picture(Some("still_life_motion")).expect("by name");
    let bounce = picture(Some("only_bounce")).expect("by name");
    let second = picture(Some("1")).expect("by index");
    assert_eq!(default, motion, "the first clip plays by default");
    assert_eq!(bounce, second, "index 1 is `only_bounce`");
    assert_ne!(motion, bounce, "the clips pose the scene differently");
    let e = picture(Some("walk")).expect_err("no such clip").to_string();
    assert!(
        e.contains("two_clips.gltf")
            && e.contains(
                "no animation `walk`; the scene has 0 `still_life_motion`, 1 `only_bounce`"
            ),
        "{e}"
    );
    // Back to the first: the pose of the other clip does not linger.
    assert_eq!(picture(Some("0")).expect("by index"), motion);
}

/// KHR_lights_punctual lights move with their nodes: a point light on a node that the clip
/// translates (nothing else moves) lights the still life differently at two times, and a
/// light whose node does not move lights it the same.
#[test]
fn a_light_moves_with_its_animated_node() {
    let text =
        std::fs::read_to_string(common::root().join("assets/scenes/still_life_animated.gltf"))
            .expect("scene");
    let make = |animated: bool| {
        let mut json: serde_json::Value = serde_json::from_str(&text).expect("json");
        let lamp = json["nodes"].as_array().expect("nodes").len();
        json["nodes"]
            .as_array_mut()
            .expect("nodes")
            .push(serde_json::json!({
                "name": "lamp",
                "translation": [0.0, 1.5, 1.0],
                "extensions": {"KHR_lights_punctual": {"light": 0}},
            }));
        json["scenes"][0]["nodes"]
            .as_array_mut()
            .expect("roots")
            .push(serde_json::json!(lamp));
        json["extensionsUsed"] = serde_json::json!(["KHR_lights_punctual"]);
        json["extensions"] = serde_json::json!({"KHR_lights_punctual": {"lights": [
            {"type": "point", "color": [1.0, 0.9, 0.8], "intensity": 30.0}
        ]}});
        // The clip keeps one channel: the first (the bounce's translation keys), on the lamp.
        let anim = &mut json["animations"][0];
        let first = anim["channels"][0].clone();
        let mut channel = first.clone();
        channel["target"]["node"] = serde_json::json!(lamp);
        anim["channels"] = if animated {
            serde_json::json!([channel])
        } else {
            serde_json::json!([])
        };
        json.to_string()
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let project = common::project();
    let loaded = common::scene_colour_graph();
    let mut renderer = atelier::render::Renderer::new_headless().expect("renderer");
    let mut at = |name: &str, text: &str, time: f32| {
        let path = dir.path().join(name);
        std::fs::write(&path, text).expect("written");
        let request = atelier::render::RenderRequest {
            width: 64,
            height: 48,
            scene: Some(path),
            time,
            ..Default::default()
        };
        let image = renderer
            .render(&project, &loaded, &request)
            .expect("renders")
            .image;
        assert_eq!(image.non_finite_count(), 0);
        image.data
    };
    let moving = make(true);
    let still = make(false);
    let mean_difference = |a: &[f32], b: &[f32]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| f64::from((x - y).abs()))
            .sum::<f64>()
            / a.len() as f64
    };
    let (m0, m1) = (
        at("moving.gltf", &moving, 0.0),
        at("moving.gltf", &moving, 0.5),
    );
    let (s0, s1) = (at("still.gltf", &still, 0.0), at("still.gltf", &still, 0.5));
    assert_eq!(
        s0, s1,
        "a light whose node does not move lights the scene the same"
    );
    let moved = mean_difference(&m0, &m1);
    assert!(
        moved > 1e-3,
        "the animated light did not change the lighting ({moved})"
    );
}

/// POSITION morph targets (the Khronos sample SimpleMorph, CC0): the targets' offsets are the
/// file's floats, decoded here from its buffer by hand; a vertex is its base plus the
/// weighted offsets; the weights animation deforms the triangle on screen.
#[test]
fn position_morph_targets_deform_the_mesh_by_their_weights() {
    let path = common::root().join("tests/data/gltf/SimpleMorph.gltf");
    let text = std::fs::read_to_string(&path).expect("sample");
    let json: serde_json::Value = serde_json::from_str(&text).expect("json");
    use base64::Engine as _;
    let uri = json["buffers"][0]["uri"].as_str().expect("uri");
    let buffer = base64::engine::general_purpose::STANDARD
        .decode(uri.split_once(',').expect("data uri").1)
        .expect("base64");
    let vec3s = |accessor: usize| -> Vec<[f32; 3]> {
        let a = &json["accessors"][accessor];
        let view = &json["bufferViews"][a["bufferView"].as_u64().expect("view") as usize];
        let start = (view["byteOffset"].as_u64().unwrap_or(0)
            + a["byteOffset"].as_u64().unwrap_or(0)) as usize;
        let stride = view["byteStride"].as_u64().unwrap_or(12) as usize;
        (0..a["count"].as_u64().expect("count") as usize)
            .map(|i| {
                let f = |k: usize| {
                    let at = start + i * stride + 4 * k;
                    f32::from_le_bytes([buffer[at], buffer[at + 1], buffer[at + 2], buffer[at + 3]])
                };
                [f(0), f(1), f(2)]
            })
            .collect()
    };
    let base = vec3s(1);
    let (t0, t1) = (vec3s(2), vec3s(3));
    let scene = atelier::scene::load_gltf(&path).expect("loads");
    assert!(
        scene.warnings.iter().all(|w| !w.contains("morph")),
        "{:?}",
        scene.warnings
    );
    let mesh = &scene.meshes[0];
    let morph = mesh.morph.as_ref().expect("the targets are read");
    let widen = |v: &[[f32; 3]]| {
        v.iter()
            .map(|p| [p[0], p[1], p[2], 0.0])
            .collect::<Vec<_>>()
    };
    assert_eq!(morph.positions, vec![Some(widen(&t0)), Some(widen(&t1))]);
    assert_eq!(morph.default_weights, vec![0.5, 0.5]);
    let blended = morph.apply(&mesh.vertices, &[1.0, 0.25]);
    for (i, v) in blended.iter().enumerate() {
        for k in 0..3 {
            let want = f64::from(base[i][k]) + f64::from(t0[i][k]) + 0.25 * f64::from(t1[i][k]);
            assert!(
                (f64::from(v.position[k]) - want).abs() < 1e-6,
                "vertex {i}: {:?}, expected component {k} = {want}",
                v.position
            );
        }
    }
    // The weights animation moves the triangle: different pictures at two times.
    let project = common::project();
    let loaded = common::scene_colour_graph();
    let mut renderer = atelier::render::Renderer::new_headless().expect("renderer");
    let mut at = |time: f32| {
        let request = atelier::render::RenderRequest {
            width: 64,
            height: 48,
            scene: Some(path.clone()),
            time,
            ..Default::default()
        };
        renderer
            .render(&project, &loaded, &request)
            .expect("renders")
            .image
            .data
    };
    assert_ne!(
        at(0.0),
        at(2.0),
        "the morph weights did not change the picture"
    );
}

/// The scene's `motion` target at `time` (and its linear depth), rendered through the
/// framework graph on `scene` at `size`.
fn motion_and_depth(
    scene: &str,
    time: f32,
    interval: f32,
    size: (u32, u32),
) -> (Vec<f32>, Vec<f32>) {
    let project = common::project();
    let loaded = project.load_graph("graphs/framework.ron").unwrap();
    let mut renderer = Renderer::new_headless().unwrap();
    let mut read = |target: &str| {
        let request = RenderRequest {
            width: size.0,
            height: size.1,
            target: Some(SocketRef::parse(target).unwrap()),
            scene: Some(common::root().join(scene)),
            time,
            frame_interval: interval,
            ..Default::default()
        };
        let r = renderer.render(&project, &loaded, &request).unwrap();
        assert_eq!(r.image.non_finite_count(), 0, "{target}");
        r.image.data
    };
    (read("scene.motion"), read("scene.depth"))
}

#[test]
fn a_still_scene_has_no_motion() {
    let (motion, _) = motion_and_depth("assets/scenes/still_life.gltf", 0.5, 1.0 / 24.0, (96, 54));
    let covered = motion.chunks_exact(4).filter(|p| p[3] == 1.0).count();
    assert!(covered > 1000, "{covered} object pixels");
    // Both positions go through the same matrices; what is left is the GPU's rounding of two
    // products (3.5e-5 px measured on lavapipe).
    let largest = motion
        .chunks_exact(4)
        .map(|p| p[0].abs().max(p[1].abs()))
        .fold(0.0f32, f32::max);
    assert!(largest < 1e-3, "{largest} px of motion in a still scene");
}

/// The motion of every object pixel of the animated still life (the sphere bounces, the box
/// turns, the camera dollies) against an f64 reference: the pixel's surface point from its
/// depth and the camera now, moved back by its object's rigid motion and projected with the
/// camera one frame earlier.
#[test]
fn motion_is_the_rigid_and_camera_motion_to_the_previous_frame() {
    use glam::{DMat4, DVec3, DVec4};
    let (w, h) = (192u32, 108u32);
    let (time, interval) = (0.5f32, 1.0f32 / 24.0);
    let (motion, depth) = motion_and_depth(
        "assets/scenes/still_life_animated.gltf",
        time,
        interval,
        (w, h),
    );
    let scene = animated();
    let camera_node = scene.camera_node.expect("the file's camera");
    let (now, before) = (scene.rig.pose(time), scene.rig.pose(time - interval));
    let aspect = f64::from(w) / f64::from(h);
    let camera = |pose: &[glam::Mat4]| {
        let world_from_camera = pose[camera_node].as_dmat4();
        let yfov = f64::from(scene.camera.yfov);
        let proj = DMat4::perspective_rh(
            yfov,
            aspect,
            f64::from(scene.camera.znear),
            f64::from(scene.camera.zfar),
        );
        (world_from_camera, proj * world_from_camera.inverse())
    };
    let (world_from_camera, _) = camera(&now);
    let (_, clip_before) = camera(&before);
    let tan = (f64::from(scene.camera.yfov) / 2.0).tan();
    // Each object's rigid motion back one frame: static objects, the sphere and the box.
    let mut candidates = vec![("static", DMat4::IDENTITY)];
    for name in ["sphere", "box"] {
        let node = scene
            .meshes
            .iter()
            .find(|m| m.name == name)
            .unwrap()
            .node
            .unwrap();
        let back = before[node].as_dmat4() * now[node].as_dmat4().inverse();
        candidates.push((name, back));
    }
    let mut matched = std::collections::BTreeMap::<&str, usize>::new();
    let mut worst = 0.0f64;
    let depth_at = |x: u32, y: u32| f64::from(depth[((y * w + x) * 4) as usize]);
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let i = ((y * w + x) * 4) as usize;
            if motion[i + 3] != 1.0 {
                continue;
            }
            // Away from silhouettes, where a pixel's depth and motion come from one surface.
            let d = depth_at(x, y);
            let edge = [(x - 1, y), (x + 1, y), (x, y - 1), (x, y + 1)]
                .iter()
                .any(|&(a, b)| (depth_at(a, b) - d).abs() > 0.02 * d);
            if edge {
                continue;
            }
            let ndc_x = (f64::from(x) + 0.5) / f64::from(w) * 2.0 - 1.0;
            let ndc_y = 1.0 - (f64::from(y) + 0.5) / f64::from(h) * 2.0;
            let view = DVec3::new(ndc_x * d * tan * aspect, ndc_y * d * tan, -d);
            let world = world_from_camera.transform_point3(view);
            let gpu = (f64::from(motion[i]), f64::from(motion[i + 1]));
            let expected = |back: &DMat4| {
                let p = clip_before * DVec4::from((back.transform_point3(world), 1.0));
                let (px, py) = (
                    (p.x / p.w + 1.0) / 2.0 * f64::from(w),
                    (1.0 - p.y / p.w) / 2.0 * f64::from(h),
                );
                (px - (f64::from(x) + 0.5), py - (f64::from(y) + 0.5))
            };
            let (name, error) = candidates
                .iter()
                .map(|(name, back)| {
                    let e = expected(back);
                    (*name, (e.0 - gpu.0).hypot(e.1 - gpu.1))
                })
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap();
            worst = worst.max(error);
            *matched.entry(name).or_default() += 1;
        }
    }
    // Every pixel's motion is its object's to within the depth target's precision, and the
    // camera dolly moves even the static objects.
    assert!(worst < 0.05, "worst error {worst} px; matched {matched:?}");
    assert!(
        matched["static"] > 2000 && matched["sphere"] > 100 && matched["box"] > 100,
        "{matched:?}"
    );
    let largest_static = motion
        .chunks_exact(4)
        .map(|p| p[0].hypot(p[1]))
        .fold(0.0f32, f32::max);
    assert!(
        largest_static > 0.2,
        "the dolly moves the picture: {largest_static} px"
    );
}
