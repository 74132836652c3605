//! The `atelier` binary: exit codes, error texts, outputs.

use crate::common;

use std::path::Path;
use std::process::{Command, Output};

fn atelier(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_atelier"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run atelier")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn assert_no_panic(o: &Output) {
    let e = stderr(o);
    assert!(!e.contains("panicked"), "atelier panicked:\n{e}");
}

const CYCLE: &str = r#"Graph(format: 1, nodes: {
    "a": (kind: "gaussian_blur"), "b": (kind: "gaussian_blur"), "out": (kind: "output"),
}, links: [("a.color", "b.color"), ("b.color", "a.color"), ("b.color", "out.color")])"#;

#[test]
fn render_writes_png_and_exr() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("out.png");
    let exr = dir.path().join("depth.exr");
    let root = common::root();
    let o = atelier(
        &[
            "render",
            "graphs/framework.ron",
            "--size",
            "96x64",
            "-o",
            png.to_str().unwrap(),
        ],
        &root,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (96, 64));
    let o = atelier(
        &[
            "render",
            "graphs/framework.ron",
            "--size",
            "64x48",
            "--quality",
            "draft",
            "--target",
            "scene.depth",
            "-o",
            exr.to_str().unwrap(),
        ],
        &root,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let depth = image::open(&exr).unwrap().to_rgba32f();
    // Linear eye depth: the background holds the far plane, objects are nearer.
    let far = depth.get_pixel(0, 0)[0];
    let center = depth.get_pixel(32, 30)[0];
    assert!(far > center && center > 0.0, "far {far}, centre {center}");
}

/// A PNG's header facts: bit depth, pixels per metre (pHYs) and whether it is tagged sRGB.
fn png_facts(path: &Path) -> (png::BitDepth, Option<png::PixelDimensions>, bool, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(path).expect("open"),
    ));
    let mut reader = decoder.read_info().expect("a PNG");
    let info = reader.info();
    let facts = (info.bit_depth, info.pixel_dims, info.srgb.is_some());
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    reader.next_frame(&mut buf).expect("pixels");
    (facts.0, facts.1, facts.2, buf)
}

#[test]
fn render_writes_16_bit_pngs_for_print_with_the_resolution_and_the_srgb_tag() {
    let dir = tempfile::tempdir().unwrap();
    let root = common::root();
    let render = |name: &str, extra: &[&str]| {
        let path = dir.path().join(name);
        let mut args = vec![
            "render",
            "graphs/framework.ron",
            "--size",
            "64x36",
            "-o",
            path.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = atelier(&args, &root);
        assert!(o.status.success(), "{}", stderr(&o));
        path
    };
    let eight = render("eight.png", &[]);
    let sixteen = render("sixteen.png", &["--bit-depth", "16", "--dpi", "300"]);
    let (bits, dims, srgb, samples8) = png_facts(&eight);
    assert_eq!(bits, png::BitDepth::Eight);
    assert!(
        dims.is_none() && srgb,
        "8-bit: no resolution asked, sRGB tagged"
    );
    let (bits, dims, srgb, samples16) = png_facts(&sixteen);
    assert_eq!(bits, png::BitDepth::Sixteen);
    assert!(srgb);
    let dims = dims.expect("pHYs");
    // 300 dpi = 300 / 0.0254 m = 11811 pixels per metre.
    assert_eq!(
        (dims.xppu, dims.yppu, dims.unit),
        (11811, 11811, png::Unit::Meter)
    );
    // The same picture, with 8 more bits: each 16-bit sample rounds to its 8-bit one.
    assert_eq!(samples16.len(), samples8.len() * 2);
    let worst = samples8
        .iter()
        .zip(samples16.chunks_exact(2))
        .map(|(&a, b)| {
            let v = f64::from(u16::from_be_bytes([b[0], b[1]])) / 257.0;
            (v - f64::from(a)).abs()
        })
        .fold(0.0, f64::max);
    assert!(
        worst <= 0.51,
        "a 16-bit sample is {worst} 8-bit steps from the 8-bit render"
    );
    // Data is not colour: no sRGB tag.
    let depth = render(
        "depth.png",
        &["--target", "scene.depth", "--bit-depth", "16"],
    );
    assert!(!png_facts(&depth).2, "a depth target is tagged sRGB");
    // Refusals name the flag and what it takes.
    for (args, expected) in [
        (
            vec!["--bit-depth", "12"],
            "`12` is not a PNG bit depth; use 8 or 16",
        ),
        (
            vec!["--dpi", "0"],
            "`0` is not a resolution; use dots per inch",
        ),
        (vec!["--dpi", "nan"], "`nan` is not a resolution"),
    ] {
        let mut all = vec!["render", "graphs/framework.ron", "-o", "x.png"];
        all.extend(args);
        let o = atelier(&all, dir.path());
        assert!(!o.status.success());
        assert!(stderr(&o).contains(expected), "{}", stderr(&o));
    }
    let exr = dir.path().join("x.exr");
    let o = atelier(
        &[
            "render",
            "graphs/framework.ron",
            "--dpi",
            "300",
            "-o",
            exr.to_str().unwrap(),
        ],
        &root,
    );
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("--bit-depth and --dpi are for PNG output"),
        "{}",
        stderr(&o)
    );
    assert!(!exr.exists());
}

#[test]
fn truncated_graph_fails_with_location_and_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(common::root().join("graphs/framework.ron")).unwrap();
    let cut = dir.path().join("cut.ron");
    std::fs::write(&cut, &text[..text.len() / 2]).unwrap();
    let out = dir.path().join("out.png");
    let project = common::root();
    let args = [
        "render",
        cut.to_str().unwrap(),
        "--project",
        project.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ];
    let o = atelier(&args, dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert_no_panic(&o);
    let e = stderr(&o);
    assert!(e.contains(&format!("error: {}:", cut.display())), "{e}");
    assert!(e.contains("malformed graph file"), "{e}");
    assert!(!out.exists(), "no output file may be left behind");
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "no temporary files either"
    );

    let o = atelier(
        &[
            "check",
            cut.to_str().unwrap(),
            "--project",
            project.to_str().unwrap(),
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("malformed graph file"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn cyclic_graph_fails_naming_the_cycle() {
    let dir = tempfile::tempdir().unwrap();
    let g = dir.path().join("cycle.ron");
    std::fs::write(&g, CYCLE).unwrap();
    let out = dir.path().join("out.png");
    let project = common::root();
    for args in [
        vec![
            "render",
            g.to_str().unwrap(),
            "--project",
            project.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ],
        vec![
            "check",
            g.to_str().unwrap(),
            "--project",
            project.to_str().unwrap(),
        ],
    ] {
        let o = atelier(&args, dir.path());
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        assert_no_panic(&o);
        let e = stderr(&o);
        assert!(
            e.contains(&format!(
                "error: {}: cycle in the graph: a → b → a",
                g.display()
            )),
            "{args:?}: {e}"
        );
    }
    assert!(!out.exists());
}

#[test]
fn check_prints_plan_and_json() {
    let root = common::root();
    let o = atelier(&["check", "graphs/framework.ron", "--plan"], &root);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("scene/surface"), "{text}");
    assert!(text.contains("culled: none"), "{text}");
    let o = atelier(&["check", "graphs/framework.ron", "--json"], &root);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in [
        "passes",
        "culled",
        "memory_bytes",
        "memory_bytes_without_reuse",
    ] {
        assert!(v.get(key).is_some(), "missing `{key}` in {v}");
    }
    assert_eq!(v["passes"].as_array().unwrap().len(), 1);
}

#[test]
fn bad_arguments_are_refused_with_reasons() {
    let root = common::root();
    let cases: [(&[&str], &str); 5] = [
        (
            &[
                "render",
                "graphs/framework.ron",
                "--size",
                "0x10",
                "-o",
                "x.png",
            ],
            "each side must be 1..=16384",
        ),
        (
            &[
                "render",
                "graphs/framework.ron",
                "--size",
                "big",
                "-o",
                "x.png",
            ],
            "is not a size",
        ),
        (
            &[
                "render",
                "graphs/framework.ron",
                "--quality",
                "ultra",
                "-o",
                "x.png",
            ],
            "unknown quality tier `ultra`",
        ),
        (
            &[
                "render",
                "graphs/framework.ron",
                "--target",
                "scene.nope",
                "-o",
                "/tmp/atelier-never.png",
            ],
            "target `scene.nope`: kind `scene` has outputs",
        ),
        (
            &[
                "render",
                "graphs/missing.ron",
                "-o",
                "/tmp/atelier-never.png",
            ],
            "graphs/missing.ron: graph file does not exist",
        ),
    ];
    for (args, expected) in cases {
        let o = atelier(args, &root);
        assert!(!o.status.success(), "{args:?} should fail");
        assert_no_panic(&o);
        assert!(stderr(&o).contains(expected), "{args:?}: {}", stderr(&o));
    }
    let o = atelier(
        &[
            "render",
            "graphs/framework.ron",
            "-o",
            "/tmp/atelier-out.bmp",
        ],
        &root,
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("unsupported output format"),
        "{}",
        stderr(&o)
    );
    assert!(!Path::new("/tmp/atelier-out.bmp").exists());
}

#[test]
fn check_plan_shows_the_scene_shader_variant() {
    let o = atelier(
        &["check", "graphs/watercolor.ron", "--plan"],
        &common::root(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("scene variant: specular+ward+noise+proxy"),
        "{out}"
    );
    let o = atelier(
        &["check", "graphs/watercolor.ron", "--json"],
        &common::root(),
    );
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["scene_variant"], "specular+ward+noise+proxy");
}

/// A copy of the project with a kind, `posterize`, whose WGSL returns three channels from a
/// four-channel function, and a graph that uses it.
fn project_with_a_broken_kind() -> tempfile::TempDir {
    let dir = common::temp_project();
    let write = |rel: &str, text: &str| {
        let path = dir.path().join(rel);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, text).unwrap();
    };
    write(
        "nodes/studio/posterize.ron",
        r#"NodeKind(name: "posterize", category: Util, shader: "studio/posterize.wgsl",
    inputs: [(name: "color", type: Color)], outputs: [(name: "color", type: Color)],
    params: [(name: "levels", type: Float, default: 4.0)])"#,
    );
    write(
        "shaders/studio/posterize.wgsl",
        "#import atelier::sampling::sample_bilinear\nstruct Params { levels: f32, };\n@group(0) @binding(0) var<uniform> params: Params;\n@group(0) @binding(1) var color: texture_2d<f32>;\n@fragment\nfn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {\n    let c = sample_bilinear(color, uv);\n    return floor(c.rgb * params.levels) / params.levels;\n}\n",
    );
    write(
        "graphs/posterized.ron",
        r#"Graph(format: 1, nodes: {"c": (kind: "constant"), "p": (kind: "posterize"), "out": (kind: "output")}, links: [("c.color", "p.color"), ("p.color", "out.color")])"#,
    );
    dir
}

#[test]
fn a_kind_that_failed_to_load_is_named_with_its_reason() {
    let dir = project_with_a_broken_kind();
    let reason = "shaders/studio/posterize.wgsl:8:5: `return` gives vec3<f32>, but `fs_main` is declared to return vec4<f32>";
    // A graph that uses it: check and render both say why the kind is missing.
    let out = dir.path().join("out.png");
    for args in [
        vec!["check", "graphs/posterized.ron"],
        vec![
            "render",
            "graphs/posterized.ron",
            "--size",
            "16x16",
            "-o",
            out.to_str().unwrap(),
        ],
    ] {
        let o = atelier(&args, dir.path());
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        let e = stderr(&o);
        assert!(
            e.contains(&format!(
                "graphs/posterized.ron: node `p`: kind `posterize` failed to load: {reason}"
            )),
            "{args:?}: {e}"
        );
        assert!(!e.contains("unknown node kind"), "{args:?}: {e}");
    }
    assert!(!out.exists());

    // A graph that does not use it: `ok`, and exit 1 with the reason and why it fails.
    let o = atelier(&["check", "graphs/framework.ron"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("ok: graphs/framework.ron"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let e = stderr(&o);
    assert!(e.contains(&format!("error: {reason}")), "{e}");
    assert!(
        e.contains("error: check: 1 of 1 graph(s) ok; the project has 1 node kind problem(s) (kinds `posterize`): `atelier check` validates every node kind and shader of the project, used by these graphs or not, and exits 1 until they load"),
        "{e}"
    );
    // Rendering that graph still works: one broken kind stops only the graphs using it.
    let o = atelier(
        &[
            "render",
            "graphs/framework.ron",
            "--size",
            "16x16",
            "-o",
            out.to_str().unwrap(),
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn adapter_problems_say_what_to_install_or_choose() {
    let root = common::root();
    let out = std::env::temp_dir().join(format!("atelier-adapter-{}.png", std::process::id()));
    let render = |env: &[(&str, &str)]| {
        Command::new(env!("CARGO_BIN_EXE_atelier"))
            .args([
                "render",
                "graphs/framework.ron",
                "--size",
                "16x16",
                "-o",
                out.to_str().unwrap(),
            ])
            .current_dir(&root)
            .envs(env.iter().copied())
            .output()
            .expect("run atelier")
    };
    // A name that matches nothing is refused, listing what there is.
    let o = render(&[("WGPU_ADAPTER_NAME", "no-such-gpu")]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("WGPU_ADAPTER_NAME=`no-such-gpu` matches no adapter"),
        "{e}"
    );
    assert!(e.contains("available: ") && e.contains("llvmpipe"), "{e}");
    // Matching ignores case and takes a part of the name.
    let o = render(&[("WGPU_ADAPTER_NAME", "LLVMPIPE")]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("on llvmpipe"), "{}", stderr(&o));
    // No Vulkan driver at all (the loader finds no ICD): what to install, not a pipeline error.
    let o = render(&[
        ("VK_DRIVER_FILES", "/nonexistent/icd.json"),
        ("VK_ICD_FILENAMES", "/nonexistent/icd.json"),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("error: no Vulkan adapter: install mesa-vulkan-drivers"),
        "{e}"
    );
    assert!(!e.contains("cannot build the pipeline"), "{e}");
    let _ = std::fs::remove_file(&out);
}

/// A project with the repository's kinds and shaders and an empty `graphs/`: quicker to make
/// than [`common::temp_project`], which copies the assets too.
fn kinds_only_project() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for sub in ["nodes", "shaders"] {
        common::copy_dir(&common::root().join(sub), &dir.path().join(sub));
    }
    std::fs::create_dir_all(dir.path().join("graphs")).unwrap();
    dir
}

const CONSTANT: &str = r#"Graph(format: 1, nodes: {"ink": (kind: "constant"), "out": (kind: "output")}, links: [("ink.color", "out.color")])"#;

/// One triangle's glTF with its buffer in the file `buffer` beside it.
fn triangle_gltf(buffer: &str) -> String {
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
        "nodes": [{{"mesh": 0}}], "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}}}]}}],
        "buffers": [{{"byteLength": 36, "uri": "{buffer}"}}],
        "bufferViews": [{{"buffer": 0, "byteLength": 36}}],
        "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
            "min": [0, 0, 0], "max": [1, 1, 0]}}]}}"#
    )
}

/// Symbolic links are resolved before the containment check: a link that leads out of
/// `shaders/`, the scene's folder, the graph's folder or the project is refused, and what it
/// points at is never read (a symlinked shader used to print its first line in the error).
#[cfg(unix)]
#[test]
// A table of cases, one per place a link can lead out: longer reads as one list.
#[allow(clippy::too_many_lines)]
fn symlinks_that_leave_their_folder_are_refused_without_reading_them() {
    use std::os::unix::fs::symlink;
    let outside = tempfile::tempdir().unwrap();
    let secret = outside.path().join("secret.wgsl");
    std::fs::write(&secret, "SECRET-FIRST-LINE\nfn x() {}\n").unwrap();
    let png = outside.path().join("outside.png");
    image::RgbaImage::from_pixel(4, 4, image::Rgba([255, 0, 0, 255]))
        .save(&png)
        .unwrap();
    let bin = outside.path().join("tri.bin");
    let tri: Vec<u8> = [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    std::fs::write(&bin, tri).unwrap();
    type Setup = fn(&Path, &Path) -> (Vec<&'static str>, Vec<&'static str>);
    let cases: Vec<(&str, Setup)> = vec![
        ("a kind's shader", |dir, out| {
            symlink(out.join("secret.wgsl"), dir.join("shaders/util/leak.wgsl")).unwrap();
            std::fs::write(
                dir.join("nodes/util/leak.ron"),
                r#"NodeKind(name: "leak", category: Util, shader: "util/leak.wgsl", inputs: [(name: "color", type: Color)], outputs: [(name: "color", type: Color)])"#,
            )
            .unwrap();
            (
                vec!["check", "graphs/case.ron"],
                vec![
                    "nodes/util/leak.ron: shader path `util/leak.wgsl` leads through a symbolic link to",
                    "secret.wgsl, outside",
                ],
            )
        }),
        ("a shaders/lib module", |dir, out| {
            symlink(out.join("secret.wgsl"), dir.join("shaders/lib/leak.wgsl")).unwrap();
            (
                vec!["check", "graphs/case.ron"],
                vec!["lib/leak.wgsl: is a symbolic link to", "outside shaders/"],
            )
        }),
        ("a folder in shaders/lib", |dir, out| {
            symlink(out, dir.join("shaders/lib/elsewhere")).unwrap();
            (
                vec!["check", "graphs/case.ron"],
                vec!["lib/elsewhere/secret.wgsl: is a symbolic link to"],
            )
        }),
        ("an image node's path", |dir, out| {
            symlink(out.join("outside.png"), dir.join("graphs/leak.png")).unwrap();
            std::fs::write(
                dir.join("graphs/case.ron"),
                r#"Graph(format: 1, nodes: {"img": (kind: "image", params: {"path": "leak.png"}), "out": (kind: "output")}, links: [("img.color", "out.color")])"#,
            )
            .unwrap();
            (
                vec![
                    "render",
                    "graphs/case.ron",
                    "--size",
                    "16x16",
                    "-o",
                    "out.png",
                ],
                vec!["node `img`", "`leak.png` leads through a symbolic link to"],
            )
        }),
        ("a glTF buffer", |dir, out| {
            symlink(out.join("tri.bin"), dir.join("graphs/tri.bin")).unwrap();
            std::fs::write(dir.join("graphs/s.gltf"), triangle_gltf("tri.bin")).unwrap();
            std::fs::write(
                dir.join("graphs/case.ron"),
                r#"Graph(format: 1, scene: "s.gltf", nodes: {"scene": (kind: "scene"), "out": (kind: "output")}, links: [("scene.color", "out.color")])"#,
            )
            .unwrap();
            (
                vec![
                    "render",
                    "graphs/case.ron",
                    "--size",
                    "16x16",
                    "-o",
                    "out.png",
                ],
                vec![
                    "s.gltf",
                    "file reference `tri.bin` leads through a symbolic link to",
                ],
            )
        }),
        ("a file texture", |dir, out| {
            symlink(out.join("outside.png"), dir.join("graphs/paper.png")).unwrap();
            std::fs::write(
                dir.join("graphs/case.ron"),
                r#"Graph(format: 1, nodes: {"out": (kind: "output"), "ink": (kind: "constant"), "paper": (kind: "substrate", params: {"paper": "paper.png"}), "lit": (kind: "substrate_lighting")}, links: [("ink.color", "lit.color"), ("paper.substrate", "lit.substrate"), ("lit.color", "out.color")])"#,
            )
            .unwrap();
            (
                vec![
                    "render",
                    "graphs/case.ron",
                    "--size",
                    "16x16",
                    "-o",
                    "out.png",
                ],
                vec![
                    "node `paper`: parameter `paper`: `paper.png` leads through a symbolic link to",
                ],
            )
        }),
    ];
    let mut failures = Vec::new();
    for (what, setup) in cases {
        let project = kinds_only_project();
        let dir = project.path();
        std::fs::write(dir.join("graphs/case.ron"), CONSTANT).unwrap();
        let (args, expect) = setup(dir, outside.path());
        let o = atelier(&args, dir);
        let e = stderr(&o);
        let mut problems = Vec::new();
        if o.status.code() != Some(1) {
            problems.push(format!("exited {:?}", o.status.code()));
        }
        if e.contains("panicked") || e.contains("SECRET-FIRST-LINE") {
            problems.push("panicked or showed the linked file".to_string());
        }
        problems.extend(
            expect
                .iter()
                .filter(|x| !e.contains(**x))
                .map(|x| format!("missing `{x}`")),
        );
        if dir.join("out.png").exists() {
            problems.push("wrote out.png".to_string());
        }
        if !problems.is_empty() {
            failures.push(format!(
                "{what}: {}\n    stderr: {}",
                problems.join(", "),
                e.trim()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// SIGINT while the image is written: the temporary file beside `-o` goes with the process
/// (it was left behind in 5 of 6 tries), the exit status says "interrupted" (130), and the
/// previous image at `-o` is untouched.
#[cfg(unix)]
#[test]
fn an_interrupt_while_writing_leaves_no_temporary_file() {
    let project = kinds_only_project();
    let dir = project.path();
    std::fs::write(dir.join("graphs/case.ron"), CONSTANT).unwrap();
    let out = dir.join("out.png");
    std::fs::write(&out, "the previous image").unwrap();
    // Large enough that encoding the PNG takes a while (a debug build's encoder).
    let mut child = Command::new(env!("CARGO_BIN_EXE_atelier"))
        .args([
            "render",
            "graphs/case.ron",
            "--size",
            "4096x4096",
            "-o",
            "out.png",
        ])
        .current_dir(dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let tmp = dir.join(format!(".out.png.tmp-{}", child.id()));
    let start = std::time::Instant::now();
    let mut seen = false;
    while start.elapsed() < std::time::Duration::from_secs(120) {
        if tmp.exists() {
            seen = true;
            break;
        }
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    let sent = seen
        && Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status()
            .unwrap()
            .success();
    let status = child.wait().unwrap();
    assert!(
        sent,
        "the temporary file never showed (status {status:?}): the render wrote too fast"
    );
    assert_eq!(status.code(), Some(130), "{status:?}");
    assert!(!tmp.exists(), "{} was left behind", tmp.display());
    let names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-"))
        .collect();
    assert!(names.is_empty(), "{names:?}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "the previous image");
}

/// 10^5 nested parentheses made naga's parser fail with "internal WGSL front end error" and
/// no line; the depth is checked first, at the line of the bracket that goes too deep.
#[test]
fn deeply_nested_wgsl_is_refused_at_its_line() {
    let project = kinds_only_project();
    let dir = project.path();
    std::fs::write(dir.join("graphs/case.ron"), CONSTANT).unwrap();
    let deep = format!(
        "#define_import_path atelier::deep\n\nfn deep() -> f32 {{\n    return {}1.0{};\n}}\n",
        "(".repeat(100_000),
        ")".repeat(100_000)
    );
    std::fs::write(dir.join("shaders/lib/deep.wgsl"), deep).unwrap();
    let o = atelier(&["check", "graphs/case.ron"], dir);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert_no_panic(&o);
    assert!(
        e.contains("lib/deep.wgsl:4:") && e.contains("brackets nest deeper than 64 levels"),
        "{e}"
    );
    assert!(!e.contains("internal"), "{e}");
    // The line is 200 000 characters: its start is shown, not all of it.
    assert!(e.len() < 20_000, "{} bytes of messages", e.len());
}

/// A cycle through 10^5 nodes printed a megabyte; the message names the first nodes and
/// the cycle's length.
#[test]
fn a_huge_cycle_is_named_briefly() {
    let project = kinds_only_project();
    let dir = project.path();
    let n = 100_000;
    let nodes: Vec<String> = (0..n)
        .map(|i| format!("\"b{i:06}\": (kind: \"gaussian_blur\")"))
        .collect();
    let links: Vec<String> = (0..n)
        .map(|i| format!("(\"b{i:06}.color\", \"b{:06}.color\")", (i + 1) % n))
        .collect();
    std::fs::write(
        dir.join("graphs/case.ron"),
        format!(
            "Graph(format: 1, nodes: {{{}, \"out\": (kind: \"output\")}}, links: [{}, (\"b000000.color\", \"out.color\")])",
            nodes.join(", "),
            links.join(", ")
        ),
    )
    .unwrap();
    let o = atelier(&["check", "graphs/case.ron"], dir);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{}", &e[..e.len().min(2000)]);
    assert!(
        e.contains("cycle in the graph: b000000 → b000001 → b000002 → b000003 → b000004 → b000005 → b000006 → b000007 → … → b000000 (a cycle of 100000 nodes)"),
        "{}",
        &e[..e.len().min(2000)]
    );
    assert!(e.len() < 2_000, "{} bytes of messages", e.len());
}

/// `check` opens each project once however many graphs it is given (it validated every
/// shader again per graph: 1000 graphs took 57 s). Timed against one graph: 40 graphs cost
/// far less than 40 openings.
#[test]
fn check_opens_the_project_once_for_many_graphs() {
    let project = kinds_only_project();
    let dir = project.path();
    let mut graphs = Vec::new();
    for i in 0..40 {
        let name = format!("graphs/g{i:02}.ron");
        std::fs::write(dir.join(&name), CONSTANT).unwrap();
        graphs.push(name);
    }
    let time = |args: &[&str]| {
        let start = std::time::Instant::now();
        let o = atelier(args, dir);
        assert!(o.status.success(), "{}", stderr(&o));
        start.elapsed().as_secs_f64()
    };
    let one = time(&["check", "graphs/g00.ron"]);
    let mut args = vec!["check"];
    args.extend(graphs.iter().map(String::as_str));
    let forty = time(&args);
    assert!(
        forty < 8.0 * one,
        "1 graph: {one:.2} s, 40 graphs: {forty:.2} s (reopening would be about {:.1} s)",
        40.0 * one
    );
}

/// A folder given as the graph is named as a folder, not as missing.
#[test]
fn a_folder_given_as_a_graph_is_named_as_a_folder() {
    let project = kinds_only_project();
    let o = atelier(&["check", "graphs"], project.path());
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains("graphs: graph file is not a regular file (a directory)"),
        "{e}"
    );
}

/// A malformed art-direction sidecar is named once in its message (it was printed twice:
/// the scene error's file and the sidecar error's own prefix).
#[test]
fn a_sidecar_error_names_its_file_once() {
    let project = common::temp_project();
    let dir = project.path();
    std::fs::write(dir.join("assets/scenes/still_life.art.json"), "{").unwrap();
    let o = atelier(&["check", "graphs/watercolor.ron"], dir);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains("still_life.art.json: not an art-direction file"),
        "{e}"
    );
    assert_eq!(e.matches("still_life.art.json").count(), 1, "{e}");
}
