//! The small WGSL kinds and the `image` kind on the GPU, checked against f64 CPU references,
//! plus per-pass timing.

use crate::common;

use atelier::gpu::{TargetImage, Timing};
use atelier::project::LoadedGraph;
use atelier::render::{RenderRequest, Renderer};
use std::path::Path;

const W: u32 = 48;
const H: u32 = 32;

/// A test picture with sharp features (so that blurs change it) in 8-bit sRGB.
fn picture(seed: u32) -> image::RgbaImage {
    image::RgbaImage::from_fn(W, H, |x, y| {
        let v = |k: u32| (((x * (3 + k + seed)) ^ (y * (5 + 2 * k))) % 256) as u8;
        let stripe = if (x / 6 + y / 4 + seed).is_multiple_of(2) {
            255
        } else {
            20
        };
        image::Rgba([v(0), stripe, v(1), 255])
    })
}

/// The sRGB EOTF (IEC 61966-2-1), written here in f64 rather than taken from the loader:
/// linear below the 0.04045 knee, a 2.4 power above it.
fn srgb_eotf(encoded: f64) -> f64 {
    if encoded <= 0.04045 {
        encoded / 12.92
    } else {
        ((encoded + 0.055) / 1.055).powf(2.4)
    }
}

fn linear(img: &image::RgbaImage, x: u32, y: u32) -> [f64; 4] {
    let p = img.get_pixel(x, y).0;
    let c = |v: u8| srgb_eotf(f64::from(v) / 255.0);
    [c(p[0]), c(p[1]), c(p[2]), f64::from(p[3]) / 255.0]
}

fn render(dir: &Path, graph: &str, timing: Timing) -> (TargetImage, atelier::render::Rendered) {
    let project = common::project();
    let loaded = LoadedGraph {
        graph: common::graph(graph),
        path: dir.join("test.ron"),
    };
    let mut renderer = Renderer::new_headless().unwrap();
    let request = RenderRequest {
        width: W,
        height: H,
        timing,
        ..Default::default()
    };
    let r = renderer.render(&project, &loaded, &request).unwrap();
    assert_eq!(r.image.non_finite_count(), 0);
    (r.image.clone(), r)
}

fn setup() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    picture(0).save(dir.path().join("a.png")).unwrap();
    picture(7).save(dir.path().join("b.png")).unwrap();
    dir
}

/// f16 storage: a relative error of 2^-11 plus rounding of small values.
fn close(a: f32, b: f64, what: &str) {
    assert!(
        (f64::from(a) - b).abs() <= 2e-3 + b.abs() * 2e-3,
        "{what}: GPU {a} vs CPU {b}"
    );
}

#[test]
fn image_node_loads_srgb_files_as_linear() {
    let dir = setup();
    let (img, _) = render(
        dir.path(),
        r#"Graph(format: 1, nodes: {"a": (kind: "image", params: {"path": "a.png"}), "out": (kind: "output")},
           links: [("a.color", "out.color")])"#,
        Timing::Off,
    );
    let a = picture(0);
    for (x, y) in [(0, 0), (5, 7), (47, 31), (20, 13)] {
        let cpu = linear(&a, x, y);
        let gpu = img.pixel(x, y);
        for c in 0..4 {
            close(gpu[c], cpu[c], &format!("pixel ({x},{y}) channel {c}"));
        }
    }
}

/// A 1x1 image is a colour: the `image` node stretches it over the whole output.
#[test]
fn a_one_pixel_image_fills_the_output_with_its_colour() {
    let dir = setup();
    image::RgbaImage::from_pixel(1, 1, image::Rgba([200, 40, 90, 255]))
        .save(dir.path().join("dot.png"))
        .unwrap();
    let (img, _) = render(
        dir.path(),
        r#"Graph(format: 1, nodes: {"a": (kind: "image", params: {"path": "dot.png"}), "out": (kind: "output")},
           links: [("a.color", "out.color")])"#,
        Timing::Off,
    );
    let want = [
        srgb_eotf(200.0 / 255.0),
        srgb_eotf(40.0 / 255.0),
        srgb_eotf(90.0 / 255.0),
        1.0,
    ];
    for (x, y) in [(0, 0), (W - 1, 0), (W / 2, H / 2), (W - 1, H - 1)] {
        let got = img.pixel(x, y);
        for c in 0..4 {
            close(got[c], want[c], &format!("pixel ({x},{y}) channel {c}"));
        }
    }
}

#[test]
fn blend_modes_match_the_cpu() {
    let dir = setup();
    let (a, b) = (picture(0), picture(7));
    type Mode = (u32, fn(f64, f64) -> f64);
    let modes: [Mode; 4] = [
        (0, |_, b| b),
        (1, |a, b| a * b),
        (2, |a, b| 1.0 - (1.0 - a) * (1.0 - b)),
        (3, |a, b| a + b),
    ];
    for (mode, f) in modes {
        let graph = format!(
            r#"Graph(format: 1, nodes: {{
                "a": (kind: "image", params: {{"path": "a.png"}}),
                "b": (kind: "image", params: {{"path": "b.png"}}),
                "mix": (kind: "blend", params: {{"mode": {mode}, "factor": 0.25}}),
                "out": (kind: "output"),
            }}, links: [("a.color", "mix.base"), ("b.color", "mix.layer"), ("mix.color", "out.color")])"#
        );
        let (img, _) = render(dir.path(), &graph, Timing::Off);
        for (x, y) in [(1, 2), (30, 17), (47, 0)] {
            let (pa, pb) = (linear(&a, x, y), linear(&b, x, y));
            let gpu = img.pixel(x, y);
            for c in 0..3 {
                let expected = pa[c] + (f(pa[c], pb[c]) - pa[c]) * 0.25;
                close(
                    gpu[c],
                    expected,
                    &format!("mode {mode} ({x},{y}) channel {c}"),
                );
            }
        }
    }
}

#[test]
fn channel_swizzle_rearranges_channels() {
    let dir = setup();
    let (img, _) = render(
        dir.path(),
        r#"Graph(format: 1, nodes: {
            "a": (kind: "image", params: {"path": "a.png"}),
            "swz": (kind: "channel_swizzle", params: {"red": 2, "green": 0, "blue": 4, "alpha": 5}),
            "out": (kind: "output"),
        }, links: [("a.color", "swz.color"), ("swz.color", "out.color")])"#,
        Timing::Off,
    );
    let a = picture(0);
    let cpu = linear(&a, 9, 9);
    let gpu = img.pixel(9, 9);
    close(gpu[0], cpu[2], "red ← blue");
    close(gpu[1], cpu[0], "green ← red");
    assert_eq!(gpu[2], 0.0);
    assert_eq!(gpu[3], 1.0);
}

/// The separable blur against an f64 2D Gaussian with clamp-to-edge, as the thesis' filters.
fn cpu_blur(img: &image::RgbaImage, x: u32, y: u32, sigma: f64, extent: f64) -> [f64; 3] {
    let r = (sigma * extent).ceil() as i64;
    let mut sum = [0.0; 3];
    let mut weight = 0.0;
    for dy in -r..=r {
        for dx in -r..=r {
            let w = (-0.5 * (dx * dx) as f64 / (sigma * sigma)).exp()
                * (-0.5 * (dy * dy) as f64 / (sigma * sigma)).exp();
            let px = (x as i64 + dx).clamp(0, W as i64 - 1) as u32;
            let py = (y as i64 + dy).clamp(0, H as i64 - 1) as u32;
            let p = linear(img, px, py);
            for c in 0..3 {
                sum[c] += w * p[c];
            }
            weight += w;
        }
    }
    sum.map(|s| s / weight)
}

#[test]
fn gaussian_blur_matches_an_f64_reference() {
    let dir = setup();
    let graph = r#"Graph(format: 1, nodes: {
        "a": (kind: "image", params: {"path": "a.png"}),
        "blur": (kind: "gaussian_blur", params: {"sigma": 2.5}),
        "out": (kind: "output"),
    }, links: [("a.color", "blur.color"), ("blur.color", "out.color")])"#;
    let (img, r) = render(dir.path(), graph, Timing::Off);
    assert_eq!(r.plan.passes.len(), 3, "image + two blur passes");
    let a = picture(0);
    for (x, y) in [(0, 0), (10, 10), (24, 16), (47, 31)] {
        let cpu = cpu_blur(&a, x, y, 2.5, 3.0);
        let gpu = img.pixel(x, y);
        for c in 0..3 {
            // The intermediate target is f16: allow its rounding on top of the output's.
            assert!(
                (f64::from(gpu[c]) - cpu[c]).abs() < 4e-3,
                "({x},{y}) c{c}: GPU {} CPU {}",
                gpu[c],
                cpu[c]
            );
        }
    }
}

/// `Timing::Cpu` times every pass on the wall clock; `Timing::Gpu` uses timestamp queries where
/// the adapter has them (render passes get a GPU time, the `image` copy none) and otherwise
/// falls back to the wall clock. Which path ran is printed (`--nocapture`).
#[test]
fn passes_are_timed_on_the_cpu_or_with_gpu_timestamps() {
    let dir = setup();
    let graph = r#"Graph(format: 1, nodes: {
        "a": (kind: "image", params: {"path": "a.png"}),
        "blur": (kind: "gaussian_blur"),
        "out": (kind: "output"),
    }, links: [("a.color", "blur.color"), ("blur.color", "out.color")])"#;
    let (_, cpu) = render(dir.path(), graph, Timing::Cpu);
    assert_eq!(cpu.stats.passes.len(), 3);
    for p in &cpu.stats.passes {
        // Each pass is submitted and waited for: a real, non-zero span of time.
        assert!(
            p.cpu_ms.is_some_and(|t| t > 0.0 && t.is_finite()),
            "{}: CPU time {:?}",
            p.label,
            p.cpu_ms
        );
        assert_eq!(p.gpu_ms, None, "{}: a GPU time without asking", p.label);
    }
    let timestamps = Renderer::new_headless().unwrap().context().timestamps;
    let (_, gpu) = render(dir.path(), graph, Timing::Gpu);
    let labels: Vec<&str> = gpu.stats.passes.iter().map(|p| p.label.as_str()).collect();
    assert_eq!(labels, ["a/load", "blur/horizontal", "blur/vertical"]);
    if timestamps {
        eprintln!("timing: the adapter has timestamps, GPU path asserted");
        // The image copy is no render pass: it has no timestamps of its own.
        assert_eq!(gpu.stats.passes[0].gpu_ms, None, "a/load");
        for p in &gpu.stats.passes[1..] {
            assert!(
                p.gpu_ms.is_some_and(|t| t > 0.0 && t.is_finite()),
                "{}: GPU time {:?} although the adapter has timestamps",
                p.label,
                p.gpu_ms
            );
            assert_eq!(p.cpu_ms, None, "{}: timed on the CPU as well", p.label);
        }
    } else {
        eprintln!("timing: the adapter has no timestamps, CPU fallback asserted");
        for p in &gpu.stats.passes {
            assert!(
                p.cpu_ms.is_some_and(|t| t > 0.0) && p.gpu_ms.is_none(),
                "{}: CPU {:?}, GPU {:?} without timestamps",
                p.label,
                p.cpu_ms,
                p.gpu_ms
            );
        }
    }
}

/// `atelier new-kind` in a temporary project.
fn new_kind(project: &Path, args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_atelier"))
        .arg("new-kind")
        .args(args)
        .current_dir(project)
        .output()
        .expect("atelier runs")
}

#[test]
fn a_new_kind_from_the_template_passes_check_and_renders_its_inputs_through() {
    let project = common::temp_project();
    let dir = project.path();
    let o = new_kind(
        dir,
        &[
            "ink_wash",
            "--input",
            "color:Color",
            "--input",
            "depth:Depth",
            "--param",
            "amount:Float",
            "--param",
            "tint:Color",
            "--param",
            "mode:Enum",
            "--param",
            "on:Bool",
            "--param",
            "steps:Int",
            "--param",
            "dir:Vec2",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = new_kind(
        dir,
        &[
            "split_tensor",
            "--category",
            "oil",
            "--input",
            "t:Tensor",
            "--output",
            "a:Mask",
            "--output",
            "b:Vector",
            "--output",
            "c:Tensor",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::write(
        dir.join("graphs/new_kinds.ron"),
        r#"Graph(
    format: 1,
    scene: "../assets/scenes/still_life.gltf",
    nodes: {
        "scene": (kind: "scene", pos: (0.0, 0.0)),
        "wash": (kind: "ink_wash", params: {"amount": 0.25}, pos: (300.0, 0.0)),
        "lab": (kind: "rgb_to_lab", pos: (300.0, 300.0)),
        "tensor": (kind: "structure_tensor", pos: (600.0, 300.0)),
        "split": (kind: "split_tensor", pos: (900.0, 300.0)),
        "out": (kind: "output", pos: (600.0, 0.0)),
    },
    links: [
        ("lab.lab", "tensor.lab"),
        ("scene.color", "lab.color"),
        ("scene.color", "wash.color"),
        ("scene.depth", "wash.depth"),
        ("tensor.tensor", "split.t"),
        ("wash.color", "out.color"),
    ],
)
"#,
    )
    .expect("graph");
    let atelier = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_atelier"))
            .args(args)
            .current_dir(dir)
            .output()
            .expect("atelier runs")
    };
    let o = atelier(&["check", "graphs/new_kinds.ron"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for (target, file) in [
        ("wash.color", "wash.exr"),
        ("scene.color", "scene.exr"),
        ("split.c", "split.exr"),
        ("tensor.tensor", "tensor.exr"),
        ("split.a", "mask.exr"),
    ] {
        let o = atelier(&[
            "render",
            "graphs/new_kinds.ron",
            "--size",
            "64x36",
            "--target",
            target,
            "-o",
            file,
        ]);
        assert!(
            o.status.success(),
            "{target}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let read = |f: &str| image::open(dir.join(f)).expect("exr").to_rgba32f();
    // The template passes its first input of each output's type through, else zero.
    assert_eq!(read("wash.exr"), read("scene.exr"));
    assert_eq!(read("split.exr"), read("tensor.exr"));
    assert!(read("mask.exr").pixels().all(|p| p[0] == 0.0));
    // A name taken, or a kind that could not be written, leaves the project as it was.
    let o = new_kind(dir, &["ink_wash"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("exists already"));
    let o = new_kind(dir, &["Bad Name"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("lower_snake_case"));
    assert!(!dir.join("nodes/custom/Bad Name.ron").exists());
}
