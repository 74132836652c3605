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
