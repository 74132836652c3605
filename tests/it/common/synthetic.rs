//! Synthetic inputs for node tests: EXR files fed through `image` and `as_data` nodes, and
//! the values the GPU sees after the f16 upload.

use super::graph;
use atelier::gpu::TargetImage;
use atelier::graph::SocketRef;
use atelier::project::LoadedGraph;
use atelier::render::{RenderRequest, Renderer};
use std::path::Path;

/// Values as the GPU sees them after the f16 upload.
pub fn f16(v: f64) -> f64 {
    f64::from(half::f16::from_f64(v).to_f32())
}

pub fn luma(c: [f64; 3]) -> f64 {
    0.241 * c[0] + 0.691 * c[1] + 0.068 * c[2]
}

/// Writes a float EXR of `w` x `h` whose pixels come from `f`.
pub fn exr(dir: &Path, name: &str, w: u32, h: u32, f: impl Fn(u32, u32) -> [f32; 4]) {
    let img = image::Rgba32FImage::from_fn(w, h, |x, y| image::Rgba(f(x, y)));
    image::DynamicImage::ImageRgba32F(img)
        .save(dir.join(format!("{name}.exr")))
        .expect("write exr");
}

/// Reads `f(x, y)` back as the GPU received it (f16).
pub fn input(f: &impl Fn(u32, u32) -> [f32; 4], x: u32, y: u32) -> [f64; 4] {
    let v = f(x, y);
    [
        f16(f64::from(v[0])),
        f16(f64::from(v[1])),
        f16(f64::from(v[2])),
        f16(f64::from(v[3])),
    ]
}

/// Renders `target` of a graph whose body (`nodes` and `links` entries) is given; `inputs`
/// names EXR files in `dir` that become `image` nodes of the same name plus `NAME_data`
/// (`as_data`) nodes for typed inputs.
pub fn render(
    dir: &Path,
    inputs: &[&str],
    nodes: &str,
    links: &str,
    target: &str,
    size: (u32, u32),
) -> TargetImage {
    let mut node_text = String::new();
    for name in inputs {
        node_text.push_str(&format!(
            r#""{name}": (kind: "image", params: {{"path": "{name}.exr"}}), "{name}_data": (kind: "as_data"), "#
        ));
    }
    let mut link_text = String::new();
    for name in inputs {
        link_text.push_str(&format!(r#"("{name}.color", "{name}_data.color"), "#));
    }
    let text = format!(
        r#"Graph(format: 1, nodes: {{ {node_text} {nodes} }}, links: [ {link_text} {links} ])"#
    );
    let project = super::project();
    let loaded = LoadedGraph {
        graph: graph(&text),
        path: dir.join("test.ron"),
    };
    let (node, socket) = target.split_once('.').expect("target is NODE.SOCKET");
    let request = RenderRequest {
        width: size.0,
        height: size.1,
        target: Some(SocketRef::new(node, socket)),
        ..Default::default()
    };
    let mut renderer = Renderer::new_headless().expect("a Vulkan adapter (lavapipe)");
    let r = renderer
        .render(&project, &loaded, &request)
        .unwrap_or_else(|e| panic!("render {target}: {e}"));
    assert_eq!(r.image.non_finite_count(), 0, "{target} holds NaN or Inf");
    r.image
}

pub fn close(gpu: f32, cpu: f64, what: &str) {
    let tol = 3e-3 + 3e-3 * cpu.abs();
    assert!(
        (f64::from(gpu) - cpu).abs() <= tol,
        "{what}: GPU {gpu} vs f64 reference {cpu}"
    );
}
