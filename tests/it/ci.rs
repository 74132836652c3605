//! `atelier compare` and `atelier ci`: exit codes, reports, approving a new look.

use crate::common;

use std::path::Path;
use std::process::{Command, Output};

fn atelier(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_atelier"))
        .args(args)
        .current_dir(common::root())
        .output()
        .expect("run atelier")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn compare_exit_codes() {
    let dir = tempfile::tempdir().unwrap();
    let reference = common::root().join("tests/golden/framework.png");
    // Identical → zero error, exit 0.
    let o = atelier(&["compare", s(&reference), s(&reference)]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(text(&o).contains("mean FLIP 0.0000"), "{}", text(&o));
    assert!(text(&o).contains("PSNR inf dB"), "{}", text(&o));

    // Shifted by 3 pixels → over the threshold, exit 1, heat map written.
    let img = image::open(&reference).unwrap().to_rgb8();
    let (w, h) = img.dimensions();
    let shifted = image::RgbImage::from_fn(w, h, |x, y| *img.get_pixel((x + 3).min(w - 1), y));
    let shifted_path = dir.path().join("shifted.png");
    shifted.save(&shifted_path).unwrap();
    let diff = dir.path().join("diff.png");
    let o = atelier(&[
        "compare",
        s(&reference),
        s(&shifted_path),
        "--diff",
        s(&diff),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("OVER THRESHOLD"), "{}", text(&o));
    let heat = image::open(&diff).unwrap();
    assert_eq!((heat.width(), heat.height()), (w, h));

    // Size mismatch and unreadable files → exit 2 with a message.
    let small = dir.path().join("small.png");
    image::RgbImage::new(10, 10).save(&small).unwrap();
    let o = atelier(&["compare", s(&reference), s(&small)]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("size mismatch: reference is 256x256, test image is 10x10"),
        "{}",
        text(&o)
    );
    let o = atelier(&["compare", s(&reference), "/nonexistent.png"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("/nonexistent.png: cannot read image"),
        "{}",
        text(&o)
    );
}

#[test]
fn ci_reports_failures_and_update_approves_them() {
    let dir = tempfile::tempdir().unwrap();
    let graph = common::root().join("graphs/framework.ron");
    // One passing case (a copy of the shipped reference) and one whose reference is a
    // different look (the normals image at the same size).
    std::fs::copy(
        common::root().join("tests/golden/framework.png"),
        dir.path().join("good.png"),
    )
    .unwrap();
    let wrong = image::open(common::root().join("tests/golden/framework_normals.png"))
        .unwrap()
        .resize_exact(256, 256, image::imageops::FilterType::Triangle)
        .to_rgb8();
    wrong.save(dir.path().join("bad.png")).unwrap();
    let manifest = dir.path().join("manifest.ron");
    std::fs::write(
        &manifest,
        format!(
            "Manifest(cases: [\n  (name: \"good\", graph: {g:?}, size: (256, 256), reference: \"good.png\"),\n  (name: \"bad\", graph: {g:?}, size: (256, 256), reference: \"bad.png\"),\n])\n",
            g = graph.display().to_string()
        ),
    )
    .unwrap();
    let report = dir.path().join("report");
    let o = atelier(&["ci", s(&manifest), "--report", s(&report)]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("bad: FAILED"), "{}", text(&o));
    assert!(
        text(&o).contains("2 case(s): 1 passed, 1 failed"),
        "{}",
        text(&o)
    );
    let junit = std::fs::read_to_string(report.join("junit.xml")).unwrap();
    assert!(junit.contains("tests=\"2\""), "{junit}");
    assert!(junit.contains("failures=\"1\""), "{junit}");
    assert_eq!(junit.matches("<failure").count(), 1, "{junit}");
    for f in [
        "reference.png",
        "actual.png",
        "diff.png",
        "side_by_side.png",
    ] {
        assert!(report.join("bad").join(f).is_file(), "missing {f}");
    }
    assert!(!report.join("good").exists(), "passing cases get no images");
    // Three captioned panels: the caption strip on top, the images below it unchanged.
    let sbs = image::open(report.join("bad/side_by_side.png"))
        .unwrap()
        .to_rgb8();
    assert_eq!(sbs.width(), 768);
    let caption = sbs.height() - 256;
    assert!(caption > 0, "side_by_side.png has no caption strip");
    let reference = image::open(report.join("bad/reference.png"))
        .unwrap()
        .to_rgb8();
    let actual = image::open(report.join("bad/actual.png"))
        .unwrap()
        .to_rgb8();
    for (x, y) in [(0, 0), (100, 37), (255, 255)] {
        assert_eq!(sbs.get_pixel(x, y + caption), reference.get_pixel(x, y));
        assert_eq!(sbs.get_pixel(256 + x, y + caption), actual.get_pixel(x, y));
    }
    let summary = std::fs::read_to_string(report.join("summary.md")).unwrap();
    assert!(summary.contains("| bad | **failed**"), "{summary}");

    let o = atelier(&["ci", s(&manifest), "--update"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(text(&o).contains("bad: reference updated"), "{}", text(&o));
    // Passing again, into the same report folder: the old failure's images go.
    let o = atelier(&["ci", s(&manifest), "--report", s(&report)]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(
        !report.join("bad").exists(),
        "a case that passes again keeps no images of its earlier failure"
    );
}

#[test]
fn ci_refuses_bad_manifests_and_reports_render_errors() {
    let dir = tempfile::tempdir().unwrap();
    let manifest = dir.path().join("m.ron");
    std::fs::write(&manifest, "Manifest(cases: [(name: \"x\", graph: \"g.ron\"").unwrap();
    let o = atelier(&["ci", s(&manifest)]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("malformed manifest"), "{}", text(&o));

    // A graph that exists but does not parse is the case's failure (exit 1, in the report).
    std::fs::write(dir.path().join("broken.ron"), "Graph(format: 1, nodes: {").unwrap();
    std::fs::write(
        &manifest,
        "Manifest(cases: [(name: \"broken\", graph: \"broken.ron\", reference: \"r.png\")])",
    )
    .unwrap();
    let report = dir.path().join("report");
    let o = atelier(&["ci", s(&manifest), "--report", s(&report)]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("broken: ERROR: "), "{}", text(&o));
    assert!(text(&o).contains("malformed graph file"), "{}", text(&o));
    assert!(
        std::fs::read_to_string(report.join("junit.xml"))
            .unwrap()
            .contains("<error")
    );
}

/// A manifest written into `dir` with one line per case.
fn write_manifest(dir: &Path, cases: &[String]) -> std::path::PathBuf {
    let manifest = dir.join("manifest.ron");
    std::fs::write(
        &manifest,
        format!("Manifest(cases: [\n{}\n])\n", cases.join(",\n")),
    )
    .unwrap();
    manifest
}

#[test]
fn cases_naming_what_does_not_exist_are_bad_input_listed_before_rendering() {
    let dir = tempfile::tempdir().unwrap();
    let graph = common::root().join("graphs/framework.ron");
    let g = format!("{:?}", graph.display().to_string());
    let manifest = write_manifest(
        dir.path(),
        &[
            r#"(name: "no_graph", graph: "nowhere.ron", reference: "a.png")"#.to_string(),
            format!(r#"(name: "no_scene", graph: {g}, scene: "nowhere.gltf", reference: "b.png")"#),
            format!(
                r#"(name: "no_preset", graph: {g}, preset: "nowhere.ron", reference: "c.png")"#
            ),
            format!(r#"(name: "target_syntax", graph: {g}, target: "scene", reference: "d.png")"#),
            format!(
                r#"(name: "target_socket", graph: {g}, target: "scene.nope", reference: "e.png")"#
            ),
            format!(
                r#"(name: "exposed_name", graph: {g}, exposed: {{"ambiance": 0.3}}, reference: "f.png")"#
            ),
            format!(
                r#"(name: "exposed_value", graph: {g}, exposed: {{"ambient": "bright"}}, reference: "g.png")"#
            ),
            format!(r#"(name: "fine", graph: {g}, size: (16, 16), reference: "h.png")"#),
        ],
    );
    let report = dir.path().join("report");
    let o = atelier(&["ci", s(&manifest), "--report", s(&report)]);
    let out = text(&o);
    assert_eq!(o.status.code(), Some(2), "{out}");
    assert!(
        out.contains("7 problem(s) in the manifest; nothing was rendered"),
        "{out}"
    );
    for expected in [
        "case `no_graph`: graph ",
        "nowhere.ron does not exist",
        "case `no_scene`: scene ",
        "case `no_preset`: preset: ",
        "case `target_syntax`: target: ",
        "case `target_socket`: target `scene.nope`: kind `scene` has outputs [",
        "case `exposed_name`: exposed parameter `ambiance` is not an exposed parameter of this graph",
        "case `exposed_value`: exposed parameter `ambient` ",
    ] {
        assert!(out.contains(expected), "missing `{expected}` in:\n{out}");
    }
    assert!(!out.contains("case `fine`"), "{out}");
    assert!(!report.exists(), "nothing rendered, no report");
}

#[test]
fn first_run_on_a_fresh_repository_prints_the_update_command_that_works() {
    let dir = tempfile::tempdir().unwrap();
    let graph = common::root().join("graphs/framework.ron");
    let manifest = write_manifest(
        dir.path(),
        &[format!(
            r#"(name: "first", graph: {:?}, size: (64, 48), reference: "refs/looks/first.png")"#,
            graph.display().to_string()
        )],
    );
    let report = dir.path().join("report");
    let o = atelier(&["ci", s(&manifest), "--report", s(&report)]);
    let out = text(&o);
    assert_eq!(o.status.code(), Some(1), "{out}");
    // The hint is a command that runs as printed.
    let hint = format!(
        "approve this look with `atelier ci {} --update`",
        manifest.display()
    );
    assert!(out.contains(&hint), "missing `{hint}` in:\n{out}");

    // The side-by-side of a missing reference: captions over every panel, and grey (not
    // black) where there is no reference and so no diff.
    let sbs = image::open(report.join("first/side_by_side.png"))
        .unwrap()
        .to_rgb8();
    assert_eq!(sbs.width(), 3 * 64);
    let caption = sbs.height() - 48;
    assert!(caption > 0);
    for panel in 0..3 {
        let text_pixels = (0..64)
            .flat_map(|x| (0..caption).map(move |y| (panel * 64 + x, y)))
            .filter(|&(x, y)| sbs.get_pixel(x, y)[0] > 128)
            .count();
        assert!(text_pixels >= 5, "panel {panel} has no caption");
    }
    for panel in [0, 2] {
        let p = sbs.get_pixel(panel * 64 + 32, caption + 2);
        assert!(
            p[0] > 40 && p[0] == p[1] && p[1] == p[2],
            "panel {panel}: {p:?}"
        );
    }

    let o = atelier(&["ci", s(&manifest), "--update"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let reference = image::open(dir.path().join("refs/looks/first.png")).unwrap();
    assert_eq!((reference.width(), reference.height()), (64, 48));
    let o = atelier(&["ci", s(&manifest)]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
}

const CONSTANT_GRAPH: &str = r#"Graph(format: 1, nodes: {"c": (kind: "constant", params: {"value": [0.5, 0.25, 0.125, 1.0]}), "out": (kind: "output")}, links: [("c.color", "out.color")])"#;

#[test]
fn a_repository_of_looks_needs_a_project_or_project_flag() {
    // Graph and manifest outside any project, run from outside one.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("look.ron"), CONSTANT_GRAPH).unwrap();
    write_manifest(
        dir.path(),
        &[
            r#"(name: "look", graph: "look.ron", size: (16, 16), reference: "refs/look.png")"#
                .to_string(),
        ],
    );
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_atelier"))
            .args(args)
            .current_dir(dir.path())
            .output()
            .expect("run atelier")
    };
    let o = run(&["ci", "manifest.ron", "--update"]);
    let out = text(&o);
    assert_eq!(o.status.code(), Some(2), "{out}");
    assert!(out.contains("case `look`: no Atelier project for"), "{out}");
    assert!(out.contains("--project DIR"), "{out}");

    let project = common::root();
    let o = run(&["ci", "manifest.ron", "--project", s(&project)]);
    let out = text(&o);
    assert_eq!(o.status.code(), Some(1), "{out}");
    // The printed command carries --project, so it runs as printed.
    let hint = format!(
        "atelier ci manifest.ron --update --project {}",
        project.display()
    );
    assert!(out.contains(&hint), "{out}");
    let o = run(&["ci", "manifest.ron", "--update", "--project", s(&project)]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let o = run(&["ci", "manifest.ron", "--project", s(&project)]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
}

#[test]
fn no_usable_adapter_is_bad_input_for_ci() {
    let dir = tempfile::tempdir().unwrap();
    let graph = common::root().join("graphs/framework.ron");
    let manifest = write_manifest(
        dir.path(),
        &[format!(
            r#"(name: "x", graph: {:?}, size: (16, 16), reference: "x.png")"#,
            graph.display().to_string()
        )],
    );
    let o = Command::new(env!("CARGO_BIN_EXE_atelier"))
        .args(["ci", s(&manifest)])
        .current_dir(common::root())
        .env("WGPU_ADAPTER_NAME", "no-such-adapter")
        .output()
        .unwrap();
    let out = text(&o);
    assert_eq!(o.status.code(), Some(2), "{out}");
    assert!(
        out.contains("WGPU_ADAPTER_NAME=`no-such-adapter` matches no adapter"),
        "{out}"
    );
    assert!(
        out.contains("llvmpipe"),
        "the available adapters are listed: {out}"
    );
}

/// The YAML code blocks of a document, parsed.
fn yaml_blocks(doc: &str) -> Vec<serde_yaml_ng::Value> {
    let text = std::fs::read_to_string(common::root().join(doc)).unwrap();
    let mut blocks = Vec::new();
    let mut current: Option<String> = None;
    for line in text.lines() {
        match &mut current {
            None if line.trim_start() == "```yaml" => current = Some(String::new()),
            Some(body) if line.trim_start() == "```" => {
                let value = serde_yaml_ng::from_str(body)
                    .unwrap_or_else(|e| panic!("{doc}: a YAML block does not parse: {e}\n{body}"));
                blocks.push(value);
                current = None;
            }
            Some(body) => {
                body.push_str(line);
                body.push('\n');
            }
            None => {}
        }
    }
    blocks
}

fn text_at<'a>(v: &'a serde_yaml_ng::Value, path: &[&str]) -> &'a str {
    let mut at = v;
    for key in path {
        at = &at[*key];
    }
    at.as_str()
        .unwrap_or_else(|| panic!("no text at {path:?} in {v:?}"))
}

/// Every command line of a GitHub job's `run` steps or a GitLab job's scripts.
fn commands(job: &serde_yaml_ng::Value) -> Vec<String> {
    let mut out = Vec::new();
    if let Some(steps) = job["steps"].as_sequence() {
        for step in steps {
            if let Some(run) = step["run"].as_str() {
                out.extend(run.lines().map(String::from));
            }
        }
    }
    for key in ["before_script", "script"] {
        if let Some(lines) = job[key].as_sequence() {
            out.extend(lines.iter().filter_map(|l| l.as_str()).map(String::from));
        }
    }
    out
}

#[test]
fn ci_recipes_in_the_docs_parse_and_agree() {
    let blocks = yaml_blocks("docs/ci.md");
    assert_eq!(
        blocks.len(),
        3,
        "GitHub Actions, GitLab CI and the worker-image job"
    );
    let github = blocks
        .iter()
        .find(|b| b.get("on").is_some())
        .expect("a GitHub workflow");
    let gitlab = blocks
        .iter()
        .find(|b| b.get("render-check").is_some())
        .expect("a GitLab pipeline");
    let fast = blocks
        .iter()
        .find(|b| b.get("jobs").is_some() && b.get("on").is_none())
        .expect("the worker-image job");

    // One pinned Atelier version, never a moving branch.
    let rev = text_at(github, &["env", "ATELIER_REV"]);
    assert_eq!(rev, text_at(gitlab, &["variables", "ATELIER_REV"]));
    assert!(!["main", "master", "HEAD", ""].contains(&rev), "{rev}");
    // One image, hence one Mesa, in both.
    let gh_job = &github["jobs"]["render-check"];
    let gl_job = &gitlab["render-check"];
    let image = text_at(gh_job, &["container"]);
    assert_eq!(image, text_at(gl_job, &["image"]));
    // The JUnit reporter needs to write checks.
    assert_eq!(text_at(github, &["permissions", "checks"]), "write");
    let fast_job = &fast["jobs"]["render-check"];
    assert_eq!(text_at(fast_job, &["permissions", "checks"]), "write");
    assert!(
        text_at(fast_job, &["container"]).ends_with(&format!(":{rev}")),
        "the worker image is tagged with the pinned version"
    );
    // The builds are cached by the version and installed from the lock file.
    let gh_cache = gh_job["steps"]
        .as_sequence()
        .unwrap()
        .iter()
        .find(|s| {
            s["uses"]
                .as_str()
                .is_some_and(|u| u.starts_with("actions/cache"))
        })
        .expect("a cache step");
    assert!(text_at(gh_cache, &["with", "key"]).contains("env.ATELIER_REV"));
    assert!(text_at(gl_job, &["cache", "key"]).contains("$ATELIER_REV"));
    for job in [gh_job, gl_job] {
        let lines = commands(job);
        let install = lines
            .iter()
            .find(|l| l.contains("cargo install"))
            .expect("an install step");
        assert!(install.contains("--locked"), "{install}");
        assert!(
            lines.iter().any(|l| l.contains("mesa-vulkan-drivers")),
            "{lines:?}"
        );
    }
    // Every check names the project it renders with.
    for job in [gh_job, gl_job, fast_job] {
        let runs: Vec<String> = commands(job)
            .into_iter()
            .filter(|l| l.contains("atelier ci "))
            .collect();
        assert!(!runs.is_empty(), "{job:?}");
        for run in runs {
            assert!(run.contains("--project "), "{run}");
        }
    }

    // The farm's Job runs the same worker image.
    let farm = yaml_blocks("docs/farm.md");
    let containers = &farm[0]["spec"]["template"]["spec"]["containers"][0];
    assert_eq!(
        text_at(containers, &["image"]),
        text_at(fast_job, &["container"])
    );
}

#[test]
fn the_worker_image_recipe_copies_what_exists_and_is_documented() {
    let root = common::root();
    let dockerfile = std::fs::read_to_string(root.join("Dockerfile")).unwrap();
    let mut copied = Vec::new();
    for line in dockerfile.lines() {
        let Some(rest) = line.strip_prefix("COPY ") else {
            continue;
        };
        if rest.starts_with("--from") {
            continue;
        }
        let source = rest.split_whitespace().next().unwrap();
        assert!(
            root.join(source).exists(),
            "Dockerfile copies missing `{source}`"
        );
        copied.push(source.to_string());
    }
    for needed in ["nodes", "shaders", "assets", "scripts"] {
        assert!(
            copied.iter().any(|c| c == needed),
            "the image lacks {needed}/"
        );
    }
    for package in ["mesa-vulkan-drivers", "libvulkan1"] {
        assert!(dockerfile.contains(package), "the image lacks {package}");
    }
    // The image builds on the Debian release of the CI examples (the same Mesa).
    let blocks = yaml_blocks("docs/ci.md");
    let github = blocks.iter().find(|b| b.get("on").is_some()).unwrap();
    let image = text_at(&github["jobs"]["render-check"], &["container"]);
    assert!(
        dockerfile.contains(&format!("ARG RUST_IMAGE={image}")),
        "the Dockerfile builds on {image}"
    );
    for doc in ["docs/farm.md", "docs/ci.md"] {
        let text = std::fs::read_to_string(root.join(doc)).unwrap();
        assert!(
            text.contains("Dockerfile"),
            "{doc} does not point at the Dockerfile"
        );
    }
}

/// The global `--project`, given before the subcommand too, overrides the project found above
/// the manifest's graphs: here a project of its own without the `constant` kind, where the
/// case fails to render (exit 1).
#[test]
fn ci_honours_the_global_project_over_the_one_found() {
    let dir = tempfile::tempdir().unwrap();
    for sub in ["nodes", "shaders"] {
        std::fs::create_dir_all(dir.path().join(sub)).unwrap();
    }
    std::fs::write(dir.path().join("look.ron"), CONSTANT_GRAPH).unwrap();
    let manifest = write_manifest(
        dir.path(),
        &[
            r#"(name: "look", graph: "look.ron", size: (16, 16), reference: "refs/look.png")"#
                .to_string(),
        ],
    );
    let o = atelier(&["ci", s(&manifest)]);
    let out = text(&o);
    assert_eq!(o.status.code(), Some(1), "{out}");
    assert!(out.contains("unknown node kind `constant`"), "{out}");
    let project = common::root();
    for args in [
        vec!["--project", s(&project), "ci", s(&manifest), "--update"],
        vec!["ci", s(&manifest), "--project", s(&project)],
    ] {
        let o = atelier(&args);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", text(&o));
    }
}
