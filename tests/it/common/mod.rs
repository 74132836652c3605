#![allow(dead_code)]
//! Shared helpers for the integration tests.

pub mod synthetic;

use atelier::graph::{self, Graph};
use atelier::project::Project;
use std::path::{Path, PathBuf};

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn project() -> Project {
    let p = Project::open(root()).expect("the repository is a project");
    assert!(
        p.registry.errors.is_empty(),
        "shipped node kinds must load: {:?}",
        p.registry.errors
    );
    p
}

pub fn graph(text: &str) -> Graph {
    graph::from_ron_str(text, "test.ron").expect("test graph parses")
}

/// Copies the project's `nodes/` and `shaders/` (and graphs/assets) into a temp folder that a
/// test may break.
pub fn temp_project() -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("temp dir");
    for sub in ["nodes", "shaders", "groups", "graphs", "assets"] {
        copy_dir(&root().join(sub), &dir.path().join(sub));
    }
    dir
}

pub fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("create dir");
    for entry in std::fs::read_dir(from).expect("read dir").flatten() {
        let path = entry.path();
        let dest = to.join(entry.file_name());
        if path.is_dir() {
            copy_dir(&path, &dest);
        } else {
            std::fs::copy(&path, &dest).expect("copy file");
        }
    }
}

/// Renders a glTF scene text through `scene → output` at `size`², with `scene_params` set on
/// the scene node, and reads back each target (asserting it finite). Returns the targets'
/// RGBA data and the warnings the scene produced.
pub fn render_study(
    renderer: &mut atelier::render::Renderer,
    dir: &Path,
    gltf: &str,
    scene_params: &[(&str, graph::ParamValue)],
    size: u32,
    targets: &[&str],
) -> (Vec<Vec<f32>>, Vec<String>) {
    std::fs::write(dir.join("study.gltf"), gltf).expect("write study scene");
    let project = project();
    let mut g = self::graph(
        r#"Graph(format: 1, scene: "study.gltf", nodes: {"scene": (kind: "scene"), "out": (kind: "output")}, links: [("scene.color", "out.color")])"#,
    );
    if let Some(scene) = g.nodes.get_mut("scene") {
        for (k, v) in scene_params {
            scene.params.insert((*k).to_string(), v.clone());
        }
    }
    let loaded = atelier::project::LoadedGraph {
        graph: g,
        path: dir.join("study.ron"),
    };
    renderer.invalidate_assets();
    let images = targets
        .iter()
        .map(|target| {
            let request = atelier::render::RenderRequest {
                width: size,
                height: size,
                target: Some(graph::SocketRef::parse(target).expect("target")),
                ..Default::default()
            };
            let r = renderer
                .render(&project, &loaded, &request)
                .expect("render");
            assert_eq!(r.image.non_finite_count(), 0, "{target}");
            r.image.data
        })
        .collect();
    (images, std::mem::take(&mut renderer.warnings))
}

/// The animated still life with a second clip, `only_bounce` (the first clip's first channel
/// alone), written into `dir`: a scene whose clips pose it differently.
pub fn two_clip_scene(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(root().join("assets/scenes/still_life_animated.gltf"))
        .expect("scene");
    let mut json: serde_json::Value = serde_json::from_str(&text).expect("json");
    let first = json["animations"][0].clone();
    let channel = first["channels"][0].clone();
    let sampler = first["samplers"][channel["sampler"].as_u64().expect("sampler") as usize].clone();
    json["animations"]
        .as_array_mut()
        .expect("animations")
        .push(serde_json::json!({
            "name": "only_bounce",
            "channels": [{"sampler": 0, "target": channel["target"].clone()}],
            "samplers": [sampler],
        }));
    let path = dir.join("two_clips.gltf");
    std::fs::write(&path, json.to_string()).expect("written");
    path
}

/// The scene's colour straight to the output (a graph file in the project's `graphs/`), for
/// tests of what a scene file imports.
pub fn scene_colour_graph() -> atelier::project::LoadedGraph {
    atelier::project::LoadedGraph {
        graph: graph(
            r#"Graph(format: 1, nodes: {"scene": (kind: "scene", pos: (0.0, 0.0)), "out": (kind: "output", pos: (300.0, 0.0))}, links: [("scene.color", "out.color")])"#,
        ),
        path: root().join("graphs/test.ron"),
    }
}
