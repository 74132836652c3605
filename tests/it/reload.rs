//! Hot reload: exact invalidation, last good wins, saves by rename, edit storms, `atelier
//! watch`. Each test works on a temporary copy of the project's folders.

use crate::common;

use atelier::reload::{LiveSession, ReloadReport};
use atelier::render::{RenderRequest, Renderer};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn session(dir: &Path, graph: &str) -> LiveSession {
    LiveSession::open(dir, &dir.join(graph), None).unwrap()
}

/// Waits until a change to `path` is seen (plus whatever arrives with it), then applies it.
fn reload_after(session: &mut LiveSession, renderer: &mut Renderer, path: &Path) -> ReloadReport {
    let path = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
    let deadline = Instant::now() + Duration::from_secs(10);
    let mut changed: Vec<PathBuf> = Vec::new();
    while !changed.contains(&path) {
        assert!(
            Instant::now() < deadline,
            "no change of {} seen (saw {changed:?})",
            path.display()
        );
        changed.extend(session.wait(Duration::from_millis(200)).unwrap());
    }
    // Let the rest of the burst arrive.
    loop {
        let more = session.wait(Duration::from_millis(300)).unwrap();
        if more.is_empty() {
            break;
        }
        changed.extend(more);
    }
    changed.sort();
    changed.dedup();
    session.apply(&changed, renderer)
}

fn render(session: &LiveSession, renderer: &mut Renderer) -> Vec<f32> {
    let request = RenderRequest {
        width: 64,
        height: 36,
        ..Default::default()
    };
    renderer
        .render(&session.project, &session.graph, &request)
        .unwrap()
        .image
        .data
}

const SCREEN: &str = "combined = 1.0 - (1.0 - a.rgb) * (1.0 - b.rgb);";

#[test]
fn shader_change_error_and_recovery() {
    let dir = common::temp_project();
    let mut s = session(dir.path(), "graphs/soft_glow.ron");
    let mut renderer = Renderer::new_headless().unwrap();
    let before = render(&s, &mut renderer);
    let shader = dir.path().join("shaders/util/blend.wgsl");
    let original = std::fs::read_to_string(&shader).unwrap();
    assert!(original.contains(SCREEN));

    // 1. A change: the output changes.
    std::fs::write(
        &shader,
        original.replace(SCREEN, "combined = vec3<f32>(1.0, 0.0, 0.0);"),
    )
    .unwrap();
    let r = reload_after(&mut s, &mut renderer, &shader);
    assert_eq!(r.kinds, ["blend"]);
    assert!(r.errors.is_empty(), "{:?}", r.errors);
    let changed = render(&s, &mut renderer);
    assert_ne!(changed, before, "the new shader must change the render");

    // 2. A syntax error: reported with line:col, the last good version still renders.
    let broken = original.replace(SCREEN, "combined = vec3<f32>(1.0, 0.0, 0.0)");
    std::fs::write(&shader, &broken).unwrap();
    let r = reload_after(&mut s, &mut renderer, &shader);
    assert!(r.kinds.is_empty());
    assert_eq!(r.errors.len(), 1, "{:?}", r.errors);
    assert!(
        r.errors[0]
            .to_string()
            .starts_with("shaders/util/blend.wgsl:"),
        "{}",
        r.errors[0]
    );
    let message = r.errors[0].to_string();
    let loc: Vec<&str> = message.splitn(4, ':').collect();
    assert!(
        loc[1].parse::<u32>().is_ok() && loc[2].parse::<u32>().is_ok(),
        "{}",
        r.errors[0]
    );
    assert_eq!(
        render(&s, &mut renderer),
        changed,
        "the last good shader keeps rendering"
    );
    assert!(!s.project.registry.errors.is_empty());

    // 3. Fixed: recovers without a restart, and the error clears.
    std::fs::write(&shader, &original).unwrap();
    let r = reload_after(&mut s, &mut renderer, &shader);
    assert_eq!(r.kinds, ["blend"]);
    assert!(
        s.project.registry.errors.is_empty(),
        "{:?}",
        s.project.registry.errors
    );
    assert_eq!(render(&s, &mut renderer), before);
}

/// A WGSL error names the kinds its file belongs to, and only those: `bleeding_blend.wgsl` is
/// not `blend.wgsl`, though the one name ends with the other.
#[test]
fn a_shader_error_names_exactly_the_kinds_of_its_file() {
    let dir = common::temp_project();
    let mut s = session(dir.path(), "graphs/watercolor.ron");
    let mut renderer = Renderer::new_headless().unwrap();
    let shader = dir.path().join("shaders/abstraction/bleeding_blend.wgsl");
    let good = std::fs::read_to_string(&shader).unwrap();
    std::fs::write(&shader, format!("{good}\nfn broken( {{\n")).unwrap();
    let r = reload_after(&mut s, &mut renderer, &shader);
    assert!(r.kinds.is_empty(), "{r:?}");
    assert_eq!(r.errors.len(), 1, "{r:?}");
    assert_eq!(r.errors[0].kinds(), ["bleeding_blend"], "{}", r.errors[0]);
    assert!(
        r.errors[0]
            .to_string()
            .starts_with("shaders/abstraction/bleeding_blend.wgsl:"),
        "{}",
        r.errors[0]
    );
}

#[test]
fn save_by_rename_triggers_a_reload() {
    let dir = common::temp_project();
    let mut s = session(dir.path(), "graphs/soft_glow.ron");
    let mut renderer = Renderer::new_headless().unwrap();
    let shader = dir.path().join("shaders/util/blend.wgsl");
    let original = std::fs::read_to_string(&shader).unwrap();
    // What vim (backupcopy=no), JetBrains and Sublime do: write beside, rename over.
    let tmp = dir.path().join("shaders/util/blend.wgsl.swp-like-tmp");
    std::fs::write(&tmp, original.replace(SCREEN, "combined = a.rgb * 0.5;")).unwrap();
    std::fs::rename(&tmp, &shader).unwrap();
    let r = reload_after(&mut s, &mut renderer, &shader);
    assert_eq!(r.kinds, ["blend"], "{r:?}");
}

#[test]
fn library_change_reloads_exactly_the_importers() {
    let dir = common::temp_project();
    let mut s = session(dir.path(), "graphs/soft_glow.ron");
    let mut renderer = Renderer::new_headless().unwrap();
    // The expected importers come from a plain text scan of the project's files, independent
    // of the registry's naga_oil composition.
    for module in ["frame", "sampling", "color"] {
        let lib = dir.path().join(format!("shaders/lib/{module}.wgsl"));
        let text = std::fs::read_to_string(&lib).unwrap();
        std::fs::write(&lib, format!("{text}\n// touched\n")).unwrap();
        let r = reload_after(&mut s, &mut renderer, &lib);
        let expected = importers(dir.path(), module);
        assert!(!expected.is_empty(), "some kind imports atelier::{module}");
        assert_eq!(r.kinds, expected, "touching atelier::{module}");
    }
}

/// `atelier::NAME` modules a WGSL file imports directly.
fn imports_of(text: &str) -> Vec<String> {
    text.lines()
        .filter_map(|l| l.trim().strip_prefix("#import atelier::"))
        .map(|rest| rest.split("::").next().unwrap_or("").trim().to_string())
        .collect()
}

/// Kinds whose shader imports `module`, directly or through other library modules, sorted.
fn importers(root: &std::path::Path, module: &str) -> Vec<String> {
    let reaches = |start: &str| {
        let mut todo = imports_of(start);
        let mut seen = std::collections::BTreeSet::new();
        while let Some(m) = todo.pop() {
            if seen.insert(m.clone()) {
                let lib = std::fs::read_to_string(root.join(format!("shaders/lib/{m}.wgsl")))
                    .unwrap_or_default();
                todo.extend(imports_of(&lib));
            }
        }
        seen.contains(module)
    };
    let mut kinds = Vec::new();
    let mut files = Vec::new();
    atelier::files::collect_files(&root.join("nodes"), "ron", &mut files);
    for file in files {
        let desc = std::fs::read_to_string(&file).unwrap();
        let field = |key: &str| {
            desc.split(key)
                .nth(1)
                .and_then(|rest| rest.split('"').nth(1))
                .map(str::to_string)
        };
        let (Some(name), Some(shader)) = (field("name:"), field("shader:")) else {
            continue;
        };
        let wgsl = std::fs::read_to_string(root.join("shaders").join(shader)).unwrap();
        if reaches(&wgsl) {
            kinds.push(name);
        }
    }
    kinds.sort();
    kinds
}

#[test]
fn descriptor_graph_and_asset_changes() {
    let dir = common::temp_project();
    let mut s = session(dir.path(), "graphs/soft_glow.ron");
    let mut renderer = Renderer::new_headless().unwrap();
    // A descriptor: the kind reloads with its new default.
    let desc = dir.path().join("nodes/util/gaussian_blur.ron");
    let text = std::fs::read_to_string(&desc).unwrap();
    std::fs::write(
        &desc,
        text.replace(
            "default: 2.0, range: (0.0, 32.0)",
            "default: 3.0, range: (0.0, 32.0)",
        ),
    )
    .unwrap();
    let r = reload_after(&mut s, &mut renderer, &desc);
    assert_eq!(r.kinds, ["gaussian_blur"]);
    let sigma = &s.project.registry.get("gaussian_blur").unwrap().desc.params[0].default;
    assert_eq!(*sigma, atelier::graph::ParamValue::Number(3.0));

    // The graph: reloaded; with unsaved edits, a conflict instead; a cycle keeps the last good.
    let graph = dir.path().join("graphs/soft_glow.ron");
    let text = std::fs::read_to_string(&graph).unwrap();
    std::fs::write(&graph, text.replace("\"mode\": 2", "\"mode\": 1")).unwrap();
    let r = reload_after(&mut s, &mut renderer, &graph);
    assert!(r.graph, "{r:?}");
    s.unsaved_edits = true;
    std::fs::write(&graph, &text).unwrap();
    let r = reload_after(&mut s, &mut renderer, &graph);
    assert!(r.graph_conflict && !r.graph, "{r:?}");
    s.unsaved_edits = false;
    let cyclic = text.replace(
        "(\"scene.color\", \"blur.color\"),",
        "(\"glow.color\", \"blur.color\"),",
    );
    std::fs::write(&graph, cyclic).unwrap();
    let r = reload_after(&mut s, &mut renderer, &graph);
    assert!(!r.graph);
    assert!(
        r.errors[0]
            .to_string()
            .contains("cycle in the graph: blur → glow → blur"),
        "{:?}",
        r.errors
    );

    // An asset: listed, and the scene re-uploads on the next render.
    let scene = dir.path().join("assets/scenes/still_life.gltf");
    let text = std::fs::read_to_string(&scene).unwrap();
    std::fs::write(&scene, text.replace("[0.85,\n", "[0.2,\n")).unwrap();
    let r = reload_after(&mut s, &mut renderer, &scene);
    assert!(
        r.assets.iter().any(|p| p.ends_with("still_life.gltf")),
        "{r:?}"
    );
}

#[test]
fn a_burst_of_writes_ends_in_the_final_state() {
    let dir = common::temp_project();
    let mut s = session(dir.path(), "graphs/soft_glow.ron");
    let mut renderer = Renderer::new_headless().unwrap();
    let shader = dir.path().join("shaders/util/blend.wgsl");
    let original = std::fs::read_to_string(&shader).unwrap();
    for i in 0..200 {
        let version = original.replace(
            SCREEN,
            &format!("combined = a.rgb * {:.3};", i as f32 / 200.0),
        );
        if i % 3 == 0 {
            // A partial write, as an editor flushing in pieces would leave.
            std::fs::write(&shader, &version[..version.len() / 2]).unwrap();
        } else if i % 7 == 0 {
            std::fs::write(&shader, "").unwrap();
        } else if i % 11 == 0 {
            let _ = std::fs::remove_file(&shader);
        } else {
            std::fs::write(&shader, &version).unwrap();
        }
    }
    let last = original.replace(SCREEN, "combined = vec3<f32>(0.25, 0.5, 0.75);");
    std::fs::write(&shader, &last).unwrap();
    reload_after(&mut s, &mut renderer, &shader);
    assert!(
        s.project.registry.errors.is_empty(),
        "{:?}",
        s.project.registry.errors
    );
    let live = render(&s, &mut renderer);
    // The same files loaded from scratch render the same image.
    let fresh = session(dir.path(), "graphs/soft_glow.ron");
    let mut r2 = Renderer::new_headless().unwrap();
    assert_eq!(live, render(&fresh, &mut r2));
}

#[test]
fn atelier_watch_prints_one_line_per_reload() {
    let dir = common::temp_project();
    let out = dir.path().join("out.png");
    let graph = dir.path().join("graphs/soft_glow.ron");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_atelier"))
        .args([
            "watch",
            graph.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--size",
            "64x36",
            "--max-reloads",
            "2",
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(20);
    while !out.exists() {
        assert!(Instant::now() < deadline, "no first render");
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_millis(500));
    let shader = dir.path().join("shaders/util/blend.wgsl");
    let original = std::fs::read_to_string(&shader).unwrap();
    std::fs::write(&shader, original.replace(SCREEN, "combined = a.rgb")).unwrap();
    std::thread::sleep(Duration::from_millis(800));
    std::fs::write(&shader, &original).unwrap();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("atelier watch did not stop after two reloads");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let output = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(
        stdout.contains("error: shaders/util/blend.wgsl:"),
        "{stdout}"
    );
    assert!(
        stdout.contains("(keeping the last good version)"),
        "{stdout}"
    );
    assert!(
        stdout.contains("reload: shaders/util/blend.wgsl: kinds [blend]; rendered in"),
        "{stdout}"
    );
}

#[test]
fn a_reloaded_descriptor_rechecks_the_graph() {
    let dir = common::temp_project();
    let mut s = session(dir.path(), "graphs/soft_glow.ron");
    let mut renderer = Renderer::new_headless().unwrap();
    // Renaming blend's `layer` input (descriptor and shader together) breaks the graph's link.
    let desc = dir.path().join("nodes/util/blend.ron");
    let shader = dir.path().join("shaders/util/blend.wgsl");
    let d = std::fs::read_to_string(&desc).unwrap();
    let w = std::fs::read_to_string(&shader).unwrap();
    std::fs::write(
        &shader,
        w.replace("var layer:", "var top:")
            .replace("(layer, uv)", "(top, uv)"),
    )
    .unwrap();
    std::fs::write(
        &desc,
        d.replace(
            "(name: \"layer\", type: Color)",
            "(name: \"top\", type: Color)",
        ),
    )
    .unwrap();
    let r = reload_after(&mut s, &mut renderer, &desc);
    assert_eq!(r.kinds, ["blend"], "{r:?}");
    assert!(
        r.errors
            .iter()
            .map(ToString::to_string)
            .any(|e| e.contains("no longer compiles") && e.contains("`glow.layer`")),
        "{:?}",
        r.errors
    );
}
