//! The bad-input corpus (`tests/bad_inputs/*/`): every case fails with a message naming what
//! and where, a non-zero exit, no panic and no output left behind — through the CLI and,
//! for cases without CLI arguments, through the library.
//!
//! A case folder holds `expect.txt` (substrings the error must contain, one per line),
//! optionally `graph.ron` (copied to `graphs/case.ron` of a temporary project), `args.txt`
//! (CLI arguments, one per line, with `{graph}`, `{out}` and `{dir}` placeholders; default
//! `render {graph} --size 32x32 -o {out}`) and `nodes/`, `shaders/`, `assets/`, `graphs/`
//! folders laid over the project's own.

mod common;

use atelier::project::Project;
use atelier::render::{RenderRequest, Renderer};
use std::path::Path;

struct Case {
    name: String,
    expect: Vec<String>,
    args: Option<Vec<String>>,
    dir: std::path::PathBuf,
}

fn cases() -> Vec<Case> {
    let root = common::root().join("tests/bad_inputs");
    let mut out = Vec::new();
    let mut dirs: Vec<_> = std::fs::read_dir(&root)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .collect();
    dirs.sort();
    for dir in dirs.into_iter().filter(|d| d.is_dir()) {
        let read_lines = |f: &str| {
            std::fs::read_to_string(dir.join(f)).ok().map(|t| {
                t.lines()
                    .filter(|l| !l.is_empty())
                    .map(String::from)
                    .collect::<Vec<_>>()
            })
        };
        out.push(Case {
            name: dir.file_name().unwrap().to_string_lossy().into_owned(),
            expect: read_lines("expect.txt").expect("every case has expect.txt"),
            args: read_lines("args.txt"),
            dir,
        });
    }
    out
}

/// A temporary project: the repository's folders with the case's overlays and graph.
fn project_for(case: &Case) -> tempfile::TempDir {
    let tmp = common::temp_project();
    for sub in ["nodes", "shaders", "assets", "graphs"] {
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

#[test]
fn corpus_has_enough_cases() {
    assert!(cases().len() >= 40, "{} cases", cases().len());
}

#[test]
fn every_bad_input_fails_cleanly_through_the_cli() {
    let mut failures = Vec::new();
    for case in cases() {
        let tmp = project_for(&case);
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
        let left = files_in(&tmp.path().join("out"));
        if !left.is_empty() {
            problems.push(format!("left files behind: {left:?}"));
        }
        if !problems.is_empty() {
            failures.push(format!(
                "{}: {}\n    stderr: {}",
                case.name,
                problems.join(", "),
                stderr.trim()
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} case(s) failed:\n{}",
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
        checked += 1;
    }
    assert!(checked >= 40, "{checked} library cases");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
