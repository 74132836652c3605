//! The `atelier` binary: exit codes, error texts, outputs.

mod common;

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
