//! The bad-input corpus (`tests/bad_inputs/*/`): every case fails with a message naming what
//! and where, a non-zero exit, no panic and no output left behind — through the CLI and,
//! for cases without CLI arguments, through the library.
//!
//! A case folder holds `expect.txt` (substrings the error must contain, one per line),
//! optionally `graph.ron` (copied to `graphs/case.ron` of a temporary project), `args.txt`
//! (CLI arguments, one per line, with `{graph}`, `{out}` and `{dir}` placeholders; default
//! `render {graph} --size 32x32 -o {out}`) and `nodes/`, `shaders/`, `assets/`, `graphs/`
//! folders laid over the project's own.

use crate::common;

use atelier::project::Project;
use atelier::render::{RenderRequest, Renderer};
use std::path::Path;

struct Case {
    name: String,
    expect: Vec<String>,
    args: Option<Vec<String>>,
    dir: std::path::PathBuf,
}

/// The case folders of `tests/bad_inputs/`, sorted by name.
fn case_folders() -> Vec<std::path::PathBuf> {
    let root = common::root().join("tests/bad_inputs");
    let mut dirs: Vec<_> = std::fs::read_dir(&root)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|d| d.is_dir())
        .collect();
    dirs.sort();
    dirs
}

/// Every case folder as a case. A folder without `expect.txt`, or with no line in it, fails
/// here with its name: it would otherwise be a case that checks nothing.
fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    for dir in case_folders() {
        let name = dir.file_name().unwrap().to_string_lossy().into_owned();
        let read_lines = |f: &str| {
            std::fs::read_to_string(dir.join(f)).ok().map(|t| {
                t.lines()
                    .filter(|l| !l.is_empty())
                    .map(String::from)
                    .collect::<Vec<_>>()
            })
        };
        let expect = read_lines("expect.txt").unwrap_or_default();
        assert!(
            !expect.is_empty(),
            "tests/bad_inputs/{name}: no expect.txt, or an empty one (every case names what \
             its error must say)"
        );
        out.push(Case {
            name,
            expect,
            args: read_lines("args.txt"),
            dir,
        });
    }
    out
}

/// A temporary project: the repository's folders with the case's overlays and graph.
fn project_for(case: &Case) -> tempfile::TempDir {
    let tmp = common::temp_project();
    for sub in ["nodes", "shaders", "groups", "assets", "graphs"] {
        let overlay = case.dir.join(sub);
        if overlay.is_dir() {
            common::copy_dir(&overlay, &tmp.path().join(sub));
        }
    }
    if case.dir.join("graph.ron").is_file() {
        std::fs::copy(
            case.dir.join("graph.ron"),
            tmp.path().join("graphs/case.ron"),
        )
        .unwrap();
    }
    std::fs::create_dir_all(tmp.path().join("out")).unwrap();
    tmp
}

fn files_in(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|d| {
            d.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default()
}

/// Every path under `dir` (files, folders, links; links not followed), relative to `dir`.
fn everything_under(dir: &Path) -> std::collections::BTreeSet<std::path::PathBuf> {
    let mut found = std::collections::BTreeSet::new();
    let mut pending = vec![dir.to_path_buf()];
    while let Some(folder) = pending.pop() {
        for entry in std::fs::read_dir(&folder).into_iter().flatten().flatten() {
            let path = entry.path();
            if entry.file_type().is_ok_and(|t| t.is_dir()) {
                pending.push(path.clone());
            }
            if let Ok(relative) = path.strip_prefix(dir) {
                found.insert(relative.to_path_buf());
            }
        }
    }
    found
}

/// `tests/bad_inputs/cases.txt` lists every case by name, so a case folder deleted (or added
/// without being listed) fails here rather than going unnoticed.
#[test]
fn the_corpus_holds_exactly_the_listed_cases() {
    let listed = std::fs::read_to_string(common::root().join("tests/bad_inputs/cases.txt"))
        .expect("tests/bad_inputs/cases.txt lists the cases");
    let listed: std::collections::BTreeSet<&str> =
        listed.lines().filter(|l| !l.trim().is_empty()).collect();
    let found_cases = cases();
    let found: std::collections::BTreeSet<&str> =
        found_cases.iter().map(|c| c.name.as_str()).collect();
    let missing: Vec<&&str> = listed.difference(&found).collect();
    let unlisted: Vec<&&str> = found.difference(&listed).collect();
    assert!(
        missing.is_empty() && unlisted.is_empty(),
        "listed but missing: {missing:?}; present but not in cases.txt: {unlisted:?}"
    );
}

#[test]
fn every_bad_input_fails_cleanly_through_the_cli() {
    let mut failures = Vec::new();
    let mut run = 0;
    for case in cases() {
        let tmp = project_for(&case);
        let before = everything_under(tmp.path());
        let dir = tmp.path().to_str().unwrap().to_string();
        let graph = format!("{dir}/graphs/case.ron");
        let out = format!("{dir}/out/out.png");
        let args: Vec<String> = case
            .args
            .clone()
            .unwrap_or_else(|| {
                ["render", "{graph}", "--size", "32x32", "-o", "{out}"]
                    .map(String::from)
                    .to_vec()
            })
            .into_iter()
            .map(|a| {
                a.replace("{graph}", &graph)
                    .replace("{out}", &out)
                    .replace("{dir}", &dir)
            })
            .collect();
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_atelier"))
            .args(&args)
            .current_dir(tmp.path())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        let mut problems = Vec::new();
        if o.status.success() {
            problems.push("exited 0".to_string());
        }
        if stderr.contains("panicked") {
            problems.push("panicked".to_string());
        }
        for e in &case.expect {
            if !stderr.contains(e.as_str()) {
                problems.push(format!("missing `{e}`"));
            }
        }
        // Anywhere in the project, not only out/: `-o out.bmp`, `--report DIR`, a temporary
        // file beside a graph.
        let left: Vec<_> = everything_under(tmp.path())
            .difference(&before)
            .cloned()
            .collect();
        if !left.is_empty() {
            problems.push(format!("left files behind: {left:?}"));
        }
        run += 1;
        if !problems.is_empty() {
            failures.push(format!(
                "{}: {}\n    stderr: {}",
                case.name,
                problems.join(", "),
                stderr.trim()
            ));
        }
    }
    // Every folder ran: a case cannot drop out unnoticed (there is no floor count to stay
    // above).
    assert_eq!(run, case_folders().len(), "cases run vs case folders");
    assert!(
        failures.is_empty(),
        "{} of {run} case(s) failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn every_bad_graph_fails_cleanly_through_the_library() {
    let mut renderer = Renderer::new_headless().unwrap();
    let mut failures = Vec::new();
    let mut checked = 0;
    for case in cases().into_iter().filter(|c| c.args.is_none()) {
        checked += 1;
        let tmp = project_for(&case);
        let project = Project::open(tmp.path()).unwrap();
        let notes: Vec<String> = project
            .registry
            .errors
            .iter()
            .map(|e| e.to_string())
            .collect();
        let message = match project.load_graph(tmp.path().join("graphs/case.ron")) {
            Err(e) => e.to_string(),
            Ok(graph) => {
                let request = RenderRequest {
                    width: 32,
                    height: 32,
                    ..Default::default()
                };
                match renderer.render(&project, &graph, &request) {
                    Ok(_) => {
                        failures.push(format!("{}: rendered without an error", case.name));
                        continue;
                    }
                    Err(e) => e.to_string(),
                }
            }
        };
        let all = format!("{message}\n{}", notes.join("\n"));
        for e in &case.expect {
            if !all.contains(e.as_str()) {
                failures.push(format!("{}: missing `{e}` in: {all}", case.name));
            }
        }
    }
    // Every case without CLI arguments went through the library.
    let without_args = cases().iter().filter(|c| c.args.is_none()).count();
    assert_eq!(checked, without_args, "library cases checked");
    assert!(checked > 0, "no case without args.txt");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

// Bad inputs that git cannot hold (FIFOs, device links, symlink loops) and `watch`, which
// never exits on its own: built at run time, each run under a time limit so that a hang fails
// the test instead of stalling the suite.

/// A run of the CLI: `None` status when it was killed at the time limit.
struct Run {
    status: Option<std::process::ExitStatus>,
    stdout: String,
    stderr: String,
}

impl Run {
    /// What is wrong with a run that must fail with `status` and name every one of `expect`.
    fn problems(&self, status: i32, expect: &[&str]) -> Vec<String> {
        let mut problems = Vec::new();
        match self.status.and_then(|s| s.code()) {
            None => problems.push("hung (killed at the time limit)".to_string()),
            Some(code) if code != status => problems.push(format!("exited {code}")),
            Some(_) => {}
        }
        if self.stderr.contains("panicked") {
            problems.push("panicked".to_string());
        }
        for e in expect {
            if !self.stderr.contains(e) {
                problems.push(format!("missing `{e}`"));
            }
        }
        problems
    }
}

/// Runs `atelier args…` in `dir`, killing it after `limit`. Output goes to files outside `dir`
/// (a pipe left unread could block the child).
fn run_cli(dir: &Path, args: &[&str], limit: std::time::Duration) -> Run {
    let logs = tempfile::tempdir().unwrap();
    let out_path = logs.path().join("stdout");
    let err_path = logs.path().join("stderr");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_atelier"))
        .args(args)
        .current_dir(dir)
        .stdout(std::fs::File::create(&out_path).unwrap())
        .stderr(std::fs::File::create(&err_path).unwrap())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break Some(s);
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    Run {
        status,
        stdout: std::fs::read_to_string(&out_path).unwrap_or_default(),
        stderr: std::fs::read_to_string(&err_path).unwrap_or_default(),
    }
}

const LIMIT: std::time::Duration = std::time::Duration::from_secs(60);

/// A project with the repository's kinds and shaders and an empty `graphs/` and `out/`.
fn small_project() -> tempfile::TempDir {
    let tmp = tempfile::tempdir().unwrap();
    for sub in ["nodes", "shaders"] {
        common::copy_dir(&common::root().join(sub), &tmp.path().join(sub));
    }
    std::fs::create_dir_all(tmp.path().join("graphs")).unwrap();
    std::fs::create_dir_all(tmp.path().join("out")).unwrap();
    tmp
}

#[cfg(unix)]
fn mkfifo(path: &Path) {
    let status = std::process::Command::new("mkfifo")
        .arg(path)
        .status()
        .expect("mkfifo runs");
    assert!(status.success(), "mkfifo {}", path.display());
}

/// A one-triangle glTF whose buffer (and, with `image`, base colour texture) are files.
fn gltf_with_files(buffer: &str, image: Option<&str>) -> String {
    let texture = match image {
        Some(uri) => format!(
            r#""materials": [{{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": 0}}}}}}],
            "textures": [{{"source": 0}}], "images": [{{"uri": "{uri}"}}],"#
        ),
        None => String::new(),
    };
    let material = if image.is_some() {
        r#", "material": 0"#
    } else {
        ""
    };
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
        "nodes": [{{"mesh": 0}}], {texture}
        "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}{material}}}]}}],
        "buffers": [{{"byteLength": 36, "uri": "{buffer}"}}],
        "bufferViews": [{{"buffer": 0, "byteLength": 36}}],
        "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
            "min": [0, 0, 0], "max": [1, 1, 0]}}]}}"#
    )
}

fn scene_graph(scene: &str) -> String {
    format!(
        r#"Graph(format: 1, scene: "{scene}", nodes: {{"scene": (kind: "scene"), "out": (kind: "output")}}, links: [("scene.color", "out.color")])"#
    )
}

/// One triangle's positions, little-endian f32: (0,0,0), (1,0,0), (0,1,0).
fn triangle_bytes() -> Vec<u8> {
    [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect()
}

/// A render of `graph` (written to graphs/case.ron) into out/, through the CLI.
fn render_case(dir: &Path, graph: &str, extra: &[&str]) -> Run {
    std::fs::write(dir.join("graphs/case.ron"), graph).unwrap();
    let mut args = vec![
        "render",
        "graphs/case.ron",
        "--size",
        "32x32",
        "-o",
        "out/out.png",
    ];
    args.extend_from_slice(extra);
    run_cli(dir, &args, LIMIT)
}

#[cfg(unix)]
#[test]
// A table of cases, one per place a FIFO can be named: longer reads as one list.
#[allow(clippy::too_many_lines)]
fn fifos_are_refused_without_being_opened() {
    type Setup = fn(&Path) -> Run;
    let cases: Vec<(&str, Setup, i32, Vec<&str>)> = vec![
        (
            "a shaders/lib module",
            |dir| {
                mkfifo(&dir.join("shaders/lib/fifo_module.wgsl"));
                std::fs::write(
                    dir.join("graphs/case.ron"),
                    r#"Graph(format: 1, nodes: {"ink": (kind: "constant"), "out": (kind: "output")}, links: [("ink.color", "out.color")])"#,
                )
                .unwrap();
                run_cli(dir, &["check", "graphs/case.ron"], LIMIT)
            },
            1,
            vec!["fifo_module.wgsl", "is not a regular file (a FIFO)"],
        ),
        (
            "the graph's scene",
            |dir| {
                mkfifo(&dir.join("graphs/fifo.gltf"));
                render_case(dir, &scene_graph("fifo.gltf"), &[])
            },
            1,
            vec![
                "fifo.gltf",
                "cannot read scene",
                "is not a regular file (a FIFO)",
            ],
        ),
        (
            "--scene",
            |dir| {
                mkfifo(&dir.join("graphs/fifo.gltf"));
                let graph = scene_graph("missing.gltf");
                render_case(dir, &graph, &["--scene", "graphs/fifo.gltf"])
            },
            1,
            vec!["fifo.gltf", "is not a regular file (a FIFO)"],
        ),
        (
            "a glTF buffer",
            |dir| {
                mkfifo(&dir.join("graphs/fifo.bin"));
                std::fs::write(dir.join("graphs/s.gltf"), gltf_with_files("fifo.bin", None))
                    .unwrap();
                render_case(dir, &scene_graph("s.gltf"), &[])
            },
            1,
            vec![
                "s.gltf",
                "buffer 0: cannot read",
                "fifo.bin",
                "is not a regular file",
            ],
        ),
        (
            "a glTF image",
            |dir| {
                mkfifo(&dir.join("graphs/fifo.png"));
                std::fs::write(dir.join("graphs/tri.bin"), triangle_bytes()).unwrap();
                std::fs::write(
                    dir.join("graphs/s.gltf"),
                    gltf_with_files("tri.bin", Some("fifo.png")),
                )
                .unwrap();
                render_case(dir, &scene_graph("s.gltf"), &[])
            },
            1,
            vec![
                "s.gltf",
                "image 0: cannot read",
                "fifo.png",
                "is not a regular file",
            ],
        ),
        (
            "an image node's path",
            |dir| {
                mkfifo(&dir.join("graphs/fifo.png"));
                let graph = r#"Graph(format: 1, nodes: {"img": (kind: "image", params: {"path": "fifo.png"}), "out": (kind: "output")}, links: [("img.color", "out.color")])"#;
                render_case(dir, graph, &[])
            },
            1,
            vec!["node `img`", "fifo.png", "is not a regular file (a FIFO)"],
        ),
        (
            "a paper file",
            |dir| {
                mkfifo(&dir.join("graphs/fifo.png"));
                let graph = r#"Graph(format: 1, nodes: {"out": (kind: "output"), "ink": (kind: "constant"), "paper": (kind: "substrate", params: {"paper": "fifo.png"}), "lit": (kind: "substrate_lighting")}, links: [("ink.color", "lit.color"), ("paper.substrate", "lit.substrate"), ("lit.color", "out.color")])"#;
                render_case(dir, graph, &[])
            },
            1,
            vec![
                "node `paper`: parameter `paper`",
                "fifo.png",
                "is not a regular file",
            ],
        ),
        (
            "a compare input",
            |dir| {
                mkfifo(&dir.join("fifo.png"));
                let white = image::RgbImage::from_pixel(4, 4, image::Rgb([255, 255, 255]));
                white.save(dir.join("white.png")).unwrap();
                run_cli(dir, &["compare", "fifo.png", "white.png"], LIMIT)
            },
            // `compare` exits 2 on input it cannot compare (1 means "the images differ").
            2,
            vec!["fifo.png", "is not a regular file (a FIFO)"],
        ),
    ];
    let mut failures = Vec::new();
    for (what, setup, status, expect) in cases {
        let tmp = small_project();
        let run = setup(tmp.path());
        let mut problems = run.problems(status, &expect);
        let left = files_in(&tmp.path().join("out"));
        if !left.is_empty() {
            problems.push(format!("left files behind: {left:?}"));
        }
        if !problems.is_empty() {
            failures.push(format!(
                "a FIFO as {what}: {}\n    stderr: {}",
                problems.join(", "),
                run.stderr.trim()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[cfg(unix)]
#[test]
fn devices_are_refused_without_being_read() {
    use std::os::unix::fs::symlink;
    type Setup = fn(&Path) -> Run;
    let cases: Vec<(&str, Setup, Vec<&str>)> = vec![
        (
            "the graph's scene (absolute)",
            |dir| render_case(dir, &scene_graph("/dev/zero"), &[]),
            vec!["/dev/zero", "is not a regular file (a device)"],
        ),
        (
            "a glTF buffer (linked)",
            |dir| {
                symlink("/dev/zero", dir.join("graphs/zero.bin")).unwrap();
                std::fs::write(dir.join("graphs/s.gltf"), gltf_with_files("zero.bin", None))
                    .unwrap();
                render_case(dir, &scene_graph("s.gltf"), &[])
            },
            vec![
                "buffer 0: cannot read",
                "zero.bin",
                "is not a regular file (a device)",
            ],
        ),
        (
            "a shaders/lib module (linked)",
            |dir| {
                symlink("/dev/zero", dir.join("shaders/lib/zero.wgsl")).unwrap();
                std::fs::write(
                    dir.join("graphs/case.ron"),
                    r#"Graph(format: 1, nodes: {"ink": (kind: "constant"), "out": (kind: "output")}, links: [("ink.color", "out.color")])"#,
                )
                .unwrap();
                run_cli(dir, &["check", "graphs/case.ron"], LIMIT)
            },
            vec!["zero.wgsl", "is not a regular file (a device)"],
        ),
    ];
    let mut failures = Vec::new();
    for (what, setup, expect) in cases {
        let tmp = small_project();
        let run = setup(tmp.path());
        let mut problems = run.problems(1, &expect);
        let left = files_in(&tmp.path().join("out"));
        if !left.is_empty() {
            problems.push(format!("left files behind: {left:?}"));
        }
        if !problems.is_empty() {
            failures.push(format!(
                "/dev/zero as {what}: {}\n    stderr: {}",
                problems.join(", "),
                run.stderr.trim()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[cfg(unix)]
#[test]
fn symlink_loops_in_nodes_and_shaders_are_walked_once() {
    use std::os::unix::fs::symlink;
    let tmp = small_project();
    let dir = tmp.path();
    // Each link points at the folder that holds it: following links blindly never ends.
    symlink(".", dir.join("nodes/loop_a")).unwrap();
    symlink(".", dir.join("nodes/loop_b")).unwrap();
    std::fs::create_dir_all(dir.join("shaders/lib/nested")).unwrap();
    symlink("..", dir.join("shaders/lib/nested/up")).unwrap();
    std::fs::write(
        dir.join("graphs/case.ron"),
        r#"Graph(format: 1, nodes: {"ink": (kind: "constant"), "out": (kind: "output")}, links: [("ink.color", "out.color")])"#,
    )
    .unwrap();
    let check = run_cli(dir, &["check", "graphs/case.ron"], LIMIT);
    let problems = check.problems(0, &[]);
    assert!(
        problems.is_empty(),
        "check: {}\n    stdout: {}\n    stderr: {}",
        problems.join(", "),
        check.stdout.trim(),
        check.stderr.trim()
    );
    // Every kind once: a kind found again through a link would be a duplicate.
    assert!(
        check.stdout.contains("ok: graphs/case.ron"),
        "{}",
        check.stdout
    );
    let render = render_case(
        dir,
        &std::fs::read_to_string(dir.join("graphs/case.ron")).unwrap(),
        &[],
    );
    assert!(
        render.problems(0, &[]).is_empty() && dir.join("out/out.png").is_file(),
        "render: {:?}\n    stderr: {}",
        render.problems(0, &[]),
        render.stderr.trim()
    );
}

/// `watch` walks the kinds once too; the file watcher (notify) then meets the same links and
/// stops with its own message naming them: a clean exit 1, not an endless walk.
#[cfg(unix)]
#[test]
fn watch_with_symlink_loops_in_nodes_does_not_hang() {
    use std::os::unix::fs::symlink;
    let tmp = small_project();
    let dir = tmp.path();
    symlink(".", dir.join("nodes/loop_a")).unwrap();
    symlink(".", dir.join("nodes/loop_b")).unwrap();
    std::fs::write(
        dir.join("graphs/case.ron"),
        r#"Graph(format: 1, nodes: {"ink": (kind: "constant"), "out": (kind: "output")}, links: [("ink.color", "out.color")])"#,
    )
    .unwrap();
    let logs = tempfile::tempdir().unwrap();
    let output = logs.path().join("watched.png");
    let run = run_cli(
        dir,
        &[
            "watch",
            "graphs/case.ron",
            "--size",
            "32x32",
            "-o",
            output.to_str().unwrap(),
        ],
        std::time::Duration::from_secs(20),
    );
    let all = format!("{}\n{}", run.stdout, run.stderr);
    assert!(
        all.contains("watching") && !all.contains("panicked"),
        "watch did not get past loading the kinds: {all}"
    );
    if let Some(status) = run.status {
        assert_eq!(status.code(), Some(1), "{all}");
        assert!(
            all.contains("symbolic link loop") && all.contains("loop_a"),
            "{all}"
        );
    }
}

/// `atelier watch -o` into a watched folder (the graph's, the scene's) must not take its own
/// output for an edit: before the fix it re-rendered 60–120 times in 6–10 s with no edits.
#[test]
fn watch_does_not_reload_on_its_own_output() {
    let tmp = small_project();
    let dir = tmp.path();
    std::fs::create_dir_all(dir.join("assets/scenes")).unwrap();
    std::fs::write(dir.join("assets/scenes/tri.bin"), triangle_bytes()).unwrap();
    std::fs::write(
        dir.join("assets/scenes/tri.gltf"),
        gltf_with_files("tri.bin", None),
    )
    .unwrap();
    std::fs::write(
        dir.join("graphs/case.ron"),
        scene_graph("../assets/scenes/tri.gltf"),
    )
    .unwrap();
    for output in ["graphs/watched.png", "assets/scenes/watched.png"] {
        let logs = tempfile::tempdir().unwrap();
        let log = logs.path().join("stdout");
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_atelier"))
            .args(["watch", "graphs/case.ron", "--size", "32x32", "-o", output])
            .current_dir(dir)
            .stdout(std::fs::File::create(&log).unwrap())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        let start = std::time::Instant::now();
        // `watching` is printed after the first render; then 3 s without edits, 60 debounce
        // intervals: a loop on its own output would have reloaded many times.
        let mut watching_since = None;
        let text = loop {
            let text = std::fs::read_to_string(&log).unwrap_or_default();
            if watching_since.is_none() && text.contains("watching") {
                watching_since = Some(std::time::Instant::now());
            }
            let done = watching_since.is_some_and(|t| t.elapsed().as_secs_f64() > 3.0);
            let exited = child.try_wait().unwrap().is_some();
            if done || exited || start.elapsed() > LIMIT {
                break text;
            }
            std::thread::sleep(std::time::Duration::from_millis(50));
        };
        let _ = child.kill();
        let _ = child.wait();
        assert!(
            text.contains("rendered") && text.contains("watching"),
            "-o {output}: watch did not start: {text}"
        );
        assert!(
            !text.contains("reload:"),
            "-o {output}: watch reloaded without an edit:\n{text}"
        );
    }
}

/// The editor opens graphs through [`atelier::reload::LiveSession::open`]: a position that is
/// not finite must stop it there, before egui-snarl is handed a node it cannot place.
#[test]
fn non_finite_positions_are_refused_where_the_editor_opens_a_graph() {
    let case = cases()
        .into_iter()
        .find(|c| c.name == "graph_position_nan")
        .expect("the corpus has graph_position_nan");
    let tmp = project_for(&case);
    let opened =
        atelier::reload::LiveSession::open(tmp.path(), &tmp.path().join("graphs/case.ron"), None);
    let message = match opened {
        Ok(_) => panic!("the editor's session opened a graph with NaN positions"),
        Err(e) => e.to_string(),
    };
    assert!(
        message.contains("node `ink`: position (NaN, NaN) is not a finite canvas position"),
        "{message}"
    );
}

/// `check --plan` reads the scene for its variant line; a channel aimed at a node that does
/// not exist is reported there (it used to panic inside the `gltf` crate).
#[test]
fn check_reports_an_animation_channel_aimed_at_a_missing_node() {
    for case in [
        "gltf_animation_scale_missing_node",
        "gltf_animation_weights_missing_node",
    ] {
        let case = cases()
            .into_iter()
            .find(|c| c.name == case)
            .expect("the corpus has the case");
        let tmp = project_for(&case);
        let run = run_cli(tmp.path(), &["check", "--plan", "graphs/case.ron"], LIMIT);
        let code = run.status.and_then(|s| s.code());
        assert!(
            code.is_some() && code != Some(101) && !run.stderr.contains("panicked"),
            "{}: exit {code:?}\n{}",
            case.name,
            run.stderr
        );
        assert!(
            run.stdout
                .contains("animation `grow` channel 0: target node 7 does not exist"),
            "{}: {}",
            case.name,
            run.stdout
        );
    }
}
