//! Parameter-extreme sweep: every node kind in `nodes/` (new kinds are covered without
//! touching this file) rendered with each parameter at its range minimum, maximum, zero and
//! default, and with extreme inputs (all black, all white, depth at near and far, control maps
//! at ±1 and ±4). No target may hold NaN or Inf.

use crate::common;

use atelier::compile::{Request, compile};
use atelier::graph::{Graph, Node, ParamValue, SocketRef};
use atelier::project::LoadedGraph;
use atelier::registry::{Builtin, Descriptor, ParamType, SocketType};
use atelier::render::{RenderRequest, Renderer};

const SIZE: u32 = 16;

/// An extreme input: its name and the value it gives each socket type.
type InputConfig = (&'static str, fn(SocketType) -> [f64; 4]);

fn input_configs() -> Vec<InputConfig> {
    vec![
        ("black", |_| [0.0; 4]),
        ("white", |_| [1.0; 4]),
        ("depth near", |t| {
            if t == SocketType::Depth {
                [1e-4; 4]
            } else {
                [0.5; 4]
            }
        }),
        ("depth far", |t| {
            if t == SocketType::Depth {
                [1e6; 4]
            } else {
                [0.5; 4]
            }
        }),
        ("control +1", |t| {
            if t == SocketType::Control {
                [1.0; 4]
            } else {
                [0.5; 4]
            }
        }),
        ("control -1", |t| {
            if t == SocketType::Control {
                [-1.0; 4]
            } else {
                [0.5; 4]
            }
        }),
        ("control +4", |t| {
            if t == SocketType::Control {
                [4.0; 4]
            } else {
                [0.5; 4]
            }
        }),
        ("control -4", |t| {
            if t == SocketType::Control {
                [-4.0; 4]
            } else {
                [0.5; 4]
            }
        }),
    ]
}

/// Parameter settings: all defaults, then each parameter alone at its extremes.
fn param_settings(desc: &Descriptor) -> Vec<(String, Option<(String, ParamValue)>)> {
    let mut out = vec![("defaults".to_string(), None)];
    for p in &desc.params {
        let values: Vec<ParamValue> = match p.ty {
            ParamType::Text => continue,
            ParamType::Bool => vec![ParamValue::Bool(false), ParamValue::Bool(true)],
            ParamType::Enum => (0..p.options.len())
                .map(|i| ParamValue::Number(i as f64))
                .collect(),
            ParamType::Color => [0.0, 1.0, -4.0, 4.0]
                .iter()
                .map(|v| ParamValue::Vector(vec![*v; 4]))
                .collect(),
            ParamType::Vec2 => [0.0, 1.0, -1e6, 1e6]
                .iter()
                .map(|v| ParamValue::Vector(vec![*v; 2]))
                .collect(),
            ParamType::Float | ParamType::Int => {
                let d = p.default.as_f64().unwrap_or(0.0);
                // Values outside a declared range are refused (`out_of_range_values_are_refused`).
                let mut v = match p.range {
                    Some((lo, hi)) if (lo..=hi).contains(&0.0) => vec![lo, hi, 0.0, d],
                    Some((lo, hi)) => vec![lo, hi, d],
                    None => vec![-1e6, 1e6, 0.0, d],
                };
                v.dedup();
                v.into_iter().map(ParamValue::Number).collect()
            }
        };
        for v in values {
            out.push((format!("{} = {v}", p.name), Some((p.name.clone(), v))));
        }
    }
    out
}

#[test]
fn every_kind_stays_finite_at_the_extremes() {
    let project = common::project();
    let mut renderer = Renderer::new_headless().unwrap();
    let mut renders = 0;
    let mut kinds = 0;
    for (name, kind) in &project.registry.kinds {
        let desc = &kind.desc;
        if matches!(desc.builtin, Some(Builtin::Output | Builtin::Image)) {
            continue; // no pass of their own (image is covered by the bad-input corpus)
        }
        kinds += 1;
        let configs = if desc.inputs.is_empty() {
            input_configs()[..1].to_vec()
        } else {
            input_configs()
        };
        for (config, value_of) in &configs {
            for (setting, param) in param_settings(desc) {
                let mut g = Graph::new("sweep");
                g.scene = "../assets/scenes/still_life.gltf".to_string();
                let mut node = Node::new(name.clone());
                if let Some((p, v)) = &param {
                    node.params.insert(p.clone(), v.clone());
                }
                g.nodes.insert("k".into(), node);
                for input in &desc.inputs {
                    let id = format!("in_{}", input.name);
                    let mut c = Node::new("constant");
                    c.params.insert(
                        "value".into(),
                        ParamValue::Vector(value_of(input.ty).to_vec()),
                    );
                    g.nodes.insert(id.clone(), c);
                    let out = match input.ty {
                        SocketType::Color => "color",
                        SocketType::Depth => "depth",
                        SocketType::Control => "control",
                        SocketType::Mask => "mask",
                        SocketType::Vector => "vector",
                        SocketType::Tensor => "tensor",
                        SocketType::Substrate => "substrate",
                        SocketType::Edges => "edges",
                    };
                    g.connect(
                        SocketRef::new(id, out),
                        SocketRef::new("k", input.name.clone()),
                    );
                }
                let request = Request {
                    outputs: desc
                        .outputs
                        .iter()
                        .map(|o| SocketRef::new("k", o.name.clone()))
                        .collect(),
                    width: SIZE,
                    height: SIZE,
                    ..Request::default()
                };
                let what = format!("kind `{name}`, inputs {config}, {setting}");
                let plan = compile(&g, &project.registry, &request)
                    .unwrap_or_else(|e| panic!("{what}: {e}"));
                let loaded = LoadedGraph {
                    graph: g,
                    path: common::root().join("graphs/sweep.ron"),
                };
                let render_request = RenderRequest {
                    width: SIZE,
                    height: SIZE,
                    ..Default::default()
                };
                renderer
                    .execute(&project, &loaded, &render_request, &plan)
                    .unwrap_or_else(|e| panic!("{what}: {e}"));
                for out in &plan.outputs {
                    let img = renderer.read_resource(&plan, out.resource).unwrap();
                    let bad = img.non_finite_count();
                    assert_eq!(bad, 0, "{what}: {} has {bad} NaN/Inf values", out.socket);
                }
                renders += 1;
            }
        }
    }
    assert!(kinds >= 5, "the sweep covered {kinds} kinds");
    eprintln!("stability sweep: {renders} renders over {kinds} kinds");
}

/// Every ranged parameter of every kind refuses values just outside its range, naming the node,
/// the parameter, the value and the range (the range is what the kind's shader is written for).
#[test]
fn out_of_range_values_are_refused() {
    let project = common::project();
    let mut checked = 0;
    for (name, kind) in &project.registry.kinds {
        for p in &kind.desc.params {
            let Some((lo, hi)) = p.range else { continue };
            if !matches!(p.ty, ParamType::Float | ParamType::Int) {
                continue;
            }
            let step = ((hi - lo) * 0.5).max(1.0);
            for v in [lo - step, hi + step] {
                let mut g = Graph::new("range");
                let mut node = Node::new(name.clone());
                node.params.insert(p.name.clone(), ParamValue::Number(v));
                g.nodes.insert("k".into(), node);
                let e = compile(&g, &project.registry, &Request::default())
                    .err()
                    .map(|e| e.to_string())
                    .unwrap_or_default();
                let expected = format!(
                    "node `k`: parameter `{}`: value {} is outside its range ({lo}, {hi})",
                    p.name,
                    ParamValue::Number(v)
                );
                assert!(e.contains(&expected), "kind `{name}`: {v}: {e}");
                checked += 1;
            }
        }
    }
    assert!(checked >= 40, "{checked} values checked");
}

/// A subnormal f32 parameter is flushed to zero before the identity test: `sigma = 1e-40` is
/// zero on the GPU, so the blur must be bypassed as at `sigma = 0`, not run with a kernel the
/// shader would divide by. A tiny normal value still runs both passes.
#[test]
fn subnormal_parameters_are_flushed_to_zero() {
    let project = common::project();
    let blur_passes = |sigma: &str| {
        let g = common::graph(&format!(
            r#"Graph(format: 1, scene: "../assets/scenes/still_life.gltf", nodes: {{"scene": (kind: "scene"), "b": (kind: "gaussian_blur", params: {{"sigma": {sigma}}}), "out": (kind: "output")}}, links: [("scene.color", "b.color"), ("b.color", "out.color")])"#
        ));
        let plan = compile(&g, &project.registry, &Request::default())
            .unwrap_or_else(|e| panic!("sigma {sigma}: {e}"));
        plan.passes.iter().filter(|p| p.node == "b").count()
    };
    assert_eq!(blur_passes("1e-3"), 2, "a normal sigma runs both passes");
    assert_eq!(blur_passes("1e-40"), 0, "f32 subnormal: bypassed like 0");
    assert_eq!(blur_passes("1e-300"), 0, "f32 underflow: bypassed like 0");
}

/// An EXR of ±3e38 (finite f32) read at another size: the resize must not overflow (a span
/// of 6e38 is infinite in f32), and texels are clamped to the half-float range the image is
/// staged in (±65504), at its own size too.
#[test]
fn extreme_exr_values_resize_to_finite_half_floats() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("extreme.exr");
    let mut img = image::Rgba32FImage::new(8, 8);
    for (x, _, p) in img.enumerate_pixels_mut() {
        let v = if x < 4 { 3e38 } else { -3e38 };
        *p = image::Rgba([v, 0.5, v, 1.0]);
    }
    image::DynamicImage::ImageRgba32F(img).save(&path).unwrap();
    for (w, h) in [(4, 4), (8, 8), (16, 3)] {
        let read = atelier::image_io::read_linear(&path, w, h).unwrap();
        assert_eq!(read.non_finite_count(), 0, "{w}x{h}");
        // The first and last columns see only one half of the source.
        let (left, right) = (read.pixel(0, 0), read.pixel(w - 1, h - 1));
        assert_eq!((left[0], left[2]), (65504.0, 65504.0), "{w}x{h}: {left:?}");
        assert_eq!(
            (right[0], right[2]),
            (-65504.0, -65504.0),
            "{w}x{h}: {right:?}"
        );
        assert!((left[1] - 0.5).abs() < 1e-6 && left[3] == 1.0, "{left:?}");
    }
}

/// A 1×1 image fills any size with its one texel (sRGB 8-bit 128 → linear
/// ((128/255 + 0.055) / 1.055)^2.4, IEC 61966-2-1), and a 1×1 EXR with its value as stored.
#[test]
fn a_one_pixel_image_fills_any_size() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("one.png");
    image::RgbaImage::from_pixel(1, 1, image::Rgba([128, 0, 255, 51]))
        .save(&png)
        .unwrap();
    let grey = ((128.0 / 255.0 + 0.055) / 1.055f64).powf(2.4);
    let exr = dir.path().join("one.exr");
    image::DynamicImage::ImageRgba32F(image::Rgba32FImage::from_pixel(
        1,
        1,
        image::Rgba([-2.5, 7.0, 0.25, 1.0]),
    ))
    .save(&exr)
    .unwrap();
    for (w, h) in [(1, 1), (5, 3), (2, 9)] {
        let read = atelier::image_io::read_linear(&png, w, h).unwrap();
        for y in 0..h {
            for x in 0..w {
                let p = read.pixel(x, y);
                assert!(
                    (f64::from(p[0]) - grey).abs() < 1e-6,
                    "{w}x{h} ({x},{y}) {p:?}"
                );
                assert_eq!((p[1], p[2]), (0.0, 1.0), "{p:?}");
                assert!(
                    (f64::from(p[3]) - 0.2).abs() < 1e-6,
                    "alpha stays linear: {p:?}"
                );
            }
        }
        let read = atelier::image_io::read_linear(&exr, w, h).unwrap();
        assert!(
            read.data
                .chunks_exact(4)
                .all(|p| p == [-2.5, 7.0, 0.25, 1.0]),
            "{w}x{h}"
        );
    }
}

/// A point light of intensity 3e38 (finite f32) and colour 10: their product overflows f32
/// and met a zero as NaN. It is clamped to the largest half float with a warning naming the
/// light, and every target stays finite (`render_study` asserts it).
#[test]
fn an_overflowing_light_is_clamped_with_a_warning() {
    let case = common::root()
        .join("tests/bad_inputs/gltf_light_intensity_overflow/assets/scenes/scene.gltf");
    let mut doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(case).unwrap()).unwrap();
    doc["extensions"]["KHR_lights_punctual"]["lights"][0] =
        serde_json::json!({"type": "point", "intensity": 3e38, "color": [10.0, 10.0, 10.0]});
    let dir = tempfile::tempdir().unwrap();
    let mut renderer = Renderer::new_headless().unwrap();
    let (images, warnings) = common::render_study(
        &mut renderer,
        dir.path(),
        &doc.to_string(),
        &[],
        32,
        &["scene.color", "scene.diffuse", "scene.specular"],
    );
    assert_eq!(images.len(), 3);
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("light 0: colour × intensity")
                && w.contains("(3.000e39, 3.000e39, 3.000e39)")
                && w.contains("clamped to [0, 65504]")),
        "{warnings:?}"
    );
}

/// A black RGB8 PNG of `w`×`h` written without holding its pixels: the zlib stream is one
/// literal zero and back-references of 258 zeros at distance 1, in fixed Huffman codes
/// (RFC 1951 §3.2.6: literal 0 = 0x30 in 8 bits, length 258 = symbol 285 = 0xC5 in 8 bits,
/// distance 1 = 0 in 5 bits, end of block = 0 in 7 bits). A 14000² file is about 3.7 MB.
fn black_png(path: &std::path::Path, w: u32, h: u32) {
    struct Bits {
        out: Vec<u8>,
        acc: u32,
        n: u32,
    }
    impl Bits {
        fn bit(&mut self, b: u32) {
            self.acc |= b << self.n;
            self.n += 1;
            if self.n == 8 {
                self.out.push(self.acc as u8);
                (self.acc, self.n) = (0, 0);
            }
        }
        /// Header fields go least significant bit first, Huffman codes most significant first.
        fn value(&mut self, v: u32, n: u32) {
            (0..n).for_each(|i| self.bit((v >> i) & 1));
        }
        fn code(&mut self, c: u32, n: u32) {
            (0..n).rev().for_each(|i| self.bit((c >> i) & 1));
        }
    }
    fn crc32(bytes: &[u8]) -> u32 {
        let mut crc = !0u32;
        for &b in bytes {
            crc ^= u32::from(b);
            for _ in 0..8 {
                crc = if crc & 1 == 1 {
                    (crc >> 1) ^ 0xEDB8_8320
                } else {
                    crc >> 1
                };
            }
        }
        !crc
    }
    // Each row: filter byte 0, then 3w zero bytes.
    let raw = u64::from(h) * (1 + 3 * u64::from(w));
    let mut bits = Bits {
        out: vec![0x78, 0x01],
        acc: 0,
        n: 0,
    };
    bits.value(1, 1); // last block
    bits.value(1, 2); // fixed Huffman codes
    bits.code(0x30, 8);
    let mut left = raw - 1;
    while left >= 258 {
        bits.code(0xC5, 8);
        bits.code(0, 5);
        left -= 258;
    }
    for _ in 0..left {
        bits.code(0x30, 8);
    }
    bits.code(0, 7);
    if bits.n > 0 {
        bits.out.push(bits.acc as u8);
    }
    // Adler-32 of zeros: a stays 1, b gains 1 per byte.
    let adler = (((raw % 65521) as u32) << 16) | 1;
    bits.out.extend(adler.to_be_bytes());
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut chunk = |kind: &[u8], data: &[u8]| {
        png.extend((data.len() as u32).to_be_bytes());
        let mut body = kind.to_vec();
        body.extend(data);
        png.extend(&body);
        png.extend(crc32(&body).to_be_bytes());
    };
    let mut ihdr = w.to_be_bytes().to_vec();
    ihdr.extend(h.to_be_bytes());
    ihdr.extend([8, 2, 0, 0, 0]); // 8-bit RGB, deflate, no filter, no interlace
    chunk(b"IHDR", &ihdr);
    chunk(b"IDAT", &bits.out);
    chunk(b"IEND", &[]);
    std::fs::write(path, png).unwrap();
}

/// Runs `atelier` and samples its peak resident memory (VmHWM) until it exits.
fn run_measuring_peak(args: &[&str], dir: &std::path::Path) -> (std::process::Output, u64) {
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_atelier"))
        .args(args)
        .current_dir(dir)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let status = format!("/proc/{}/status", child.id());
    let mut peak_kb = 0;
    while child.try_wait().unwrap().is_none() {
        if let Ok(s) = std::fs::read_to_string(&status)
            && let Some(kb) = s
                .lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        {
            peak_kb = peak_kb.max(kb);
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    (child.wait_with_output().unwrap(), peak_kb)
}

/// Big 8-bit PNGs through an `image` node at 64×64: 12000² (432 MB as RGB8) peaked at 5 GB
/// when the file was widened to f32 and copied before the resize, and 14000² (588 MB) was
/// refused with "Memory limit exceeded" under the documented 16384 px limit. Both render,
/// below 1.5 GB, to the file's black.
#[test]
fn big_png_images_decode_within_the_documented_limit_and_little_memory() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("big.ron"),
        r#"Graph(format: 1, nodes: {"img": (kind: "image", params: {"path": "big.png"}), "out": (kind: "output")}, links: [("img.color", "out.color")])"#,
    )
    .unwrap();
    for side in [12000, 14000] {
        black_png(&dir.path().join("big.png"), side, side);
        let out = dir.path().join(format!("out_{side}.png"));
        let (o, peak_kb) = run_measuring_peak(
            &[
                "--project",
                common::root().to_str().unwrap(),
                "render",
                "big.ron",
                "--size",
                "64x64",
                "-o",
                out.to_str().unwrap(),
            ],
            dir.path(),
        );
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{side}²: {stderr}");
        assert!(peak_kb > 0, "{side}²: no memory sample");
        assert!(peak_kb < 1_500_000, "{side}²: peak {} MB", peak_kb / 1000);
        let img = image::open(&out).unwrap().to_rgba8();
        assert!(
            img.pixels().all(|p| p.0 == [0, 0, 0, 255]),
            "{side}²: not black"
        );
        eprintln!("{side}² PNG: peak {} MB", peak_kb / 1000);
    }
}
