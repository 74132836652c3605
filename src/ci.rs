//! Saved graphs in CI: a manifest lists render cases, each is rendered and compared with its
//! approved reference image (FLIP + PSNR), and a report (Markdown, JUnit XML, images of the
//! failures) is written for CI systems to show. `atelier ci` and Atelier's own golden tests
//! (`tests/golden/manifest.ron`) both run through [`run`].
//!
//! ```ron
//! Manifest(cases: [
//!     (name: "framework", graph: "../../graphs/framework.ron", size: (256, 256),
//!      reference: "framework.png", max_mean_flip: 0.01, max_p99_flip: 0.1),
//! ])
//! ```

use crate::compare::{self, Comparison};
use crate::compile::{CompileError, Tier};
use crate::graph::{ParamValue, SocketRef};
use crate::project::{LoadedGraph, Project};
use crate::render::{RenderRequest, Renderer};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Default thresholds, calibrated in `tests/golden.rs`.
pub const DEFAULT_MAX_MEAN_FLIP: f32 = 0.01;
pub const DEFAULT_MAX_P99_FLIP: f32 = 0.1;

fn default_size() -> (u32, u32) {
    (256, 256)
}
fn default_mean() -> f32 {
    DEFAULT_MAX_MEAN_FLIP
}
fn default_p99() -> f32 {
    DEFAULT_MAX_P99_FLIP
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename = "Manifest", deny_unknown_fields)]
pub struct Manifest {
    pub cases: Vec<Case>,
}

/// One render compared with one reference. Paths are relative to the manifest's folder.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    pub name: String,
    pub graph: String,
    /// Scene instead of the graph's own.
    #[serde(default)]
    pub scene: Option<String>,
    #[serde(default = "default_size")]
    pub size: (u32, u32),
    #[serde(default)]
    pub quality: Tier,
    /// Style preset file (values for exposed parameters).
    #[serde(default)]
    pub preset: Option<String>,
    /// Exposed parameter values, applied after the preset's.
    #[serde(default)]
    pub exposed: BTreeMap<String, ParamValue>,
    /// `node.socket` to render instead of the graph's output.
    #[serde(default)]
    pub target: Option<String>,
    #[serde(default = "default_mean")]
    pub max_mean_flip: f32,
    #[serde(default = "default_p99")]
    pub max_p99_flip: f32,
    pub reference: String,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Passed,
    /// Over a threshold, or no reference to compare with.
    Failed(String),
    /// `--update` wrote the reference.
    Updated,
    /// The case could not be rendered (bad graph, missing file, …).
    Error(String),
}

/// Images kept for the report of a failing case (RGB8).
#[derive(Debug, Clone)]
pub struct CaseImages {
    pub width: u32,
    pub height: u32,
    pub reference: Option<Vec<u8>>,
    pub actual: Vec<u8>,
    pub diff: Option<Vec<u8>>,
}

#[derive(Debug, Clone)]
pub struct CaseResult {
    pub name: String,
    pub outcome: Outcome,
    pub comparison: Option<Comparison>,
    pub time: Duration,
    pub images: Option<CaseImages>,
}

impl CaseResult {
    pub fn passed(&self) -> bool {
        matches!(self.outcome, Outcome::Passed | Outcome::Updated)
    }

    /// One line for logs: `framework: ok (mean FLIP 0.0000, p99 0.0000, PSNR inf dB)`.
    pub fn line(&self) -> String {
        let metrics = self
            .comparison
            .as_ref()
            .map(|c| {
                format!(
                    " (mean FLIP {:.4}, p99 {:.4}, PSNR {:.1} dB)",
                    c.mean_flip, c.p99_flip, c.psnr
                )
            })
            .unwrap_or_default();
        match &self.outcome {
            Outcome::Passed => format!("{}: ok{metrics}", self.name),
            Outcome::Updated => format!("{}: reference updated{metrics}", self.name),
            Outcome::Failed(why) => format!("{}: FAILED: {why}{metrics}", self.name),
            Outcome::Error(why) => format!("{}: ERROR: {why}", self.name),
        }
    }
}

pub fn load_manifest(path: &Path) -> Result<Manifest, String> {
    let text = crate::input_file::read_to_string(path)
        .map_err(|e| format!("{}: cannot read manifest: {e}", path.display()))?;
    let options =
        ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
    let manifest: Manifest = options.from_str(&text).map_err(|e| {
        format!(
            "{}:{}:{}: malformed manifest: {}",
            path.display(),
            e.span.start.line,
            e.span.start.col,
            e.code
        )
    })?;
    let mut names = std::collections::BTreeSet::new();
    for case in &manifest.cases {
        if !names.insert(case.name.as_str()) {
            return Err(format!(
                "{}: case `{}` appears twice",
                path.display(),
                case.name
            ));
        }
        if case.name.is_empty() || case.name.contains(['/', '\\']) {
            return Err(format!(
                "{}: case name `{}` must be non-empty and contain no path separator",
                path.display(),
                case.name
            ));
        }
        let (w, h) = case.size;
        if w == 0 || h == 0 || w > crate::compile::MAX_SIZE || h > crate::compile::MAX_SIZE {
            return Err(format!(
                "{}: case `{}`: size {w}x{h} is not renderable",
                path.display(),
                case.name
            ));
        }
        if !(case.max_mean_flip.is_finite() && case.max_p99_flip.is_finite()) {
            return Err(format!(
                "{}: case `{}`: thresholds must be finite",
                path.display(),
                case.name
            ));
        }
    }
    Ok(manifest)
}

#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Rewrite the references of failing or missing cases with the new renders.
    pub update: bool,
    /// Show an interactive progress bar (else one plain line per case on stderr).
    pub progress_bar: bool,
    /// Print a line per case.
    pub verbose: bool,
    /// The project of every case (`--project`); default: the nearest one above each graph.
    pub project: Option<PathBuf>,
}

/// A case checked against the files it names, ready to render.
struct PreparedCase {
    case: Case,
    /// Index into [`Prepared::projects`].
    project: usize,
    /// The graph, or why it does not load (a failure of the case, not of the manifest).
    graph: Result<LoadedGraph, String>,
    request: RenderRequest,
}

/// A manifest whose cases all name files that exist and requests that fit their graphs.
pub struct Prepared {
    manifest_path: PathBuf,
    folder: PathBuf,
    projects: Vec<Project>,
    cases: Vec<PreparedCase>,
}

impl Prepared {
    pub fn len(&self) -> usize {
        self.cases.len()
    }

    pub fn is_empty(&self) -> bool {
        self.cases.is_empty()
    }
}

/// Errors a case's own `target` and `exposed` values cause in its graph (found by compiling on
/// the CPU with and without them), as opposed to problems of the graph itself.
fn request_errors(project: &Project, graph: &LoadedGraph, request: &RenderRequest) -> Vec<String> {
    let bare = crate::compile::Request {
        tier: request.tier,
        width: request.width,
        height: request.height,
        ..Default::default()
    };
    let with_case = crate::compile::Request {
        outputs: request.target.iter().cloned().collect(),
        exposed: request.exposed.clone(),
        ..bare.clone()
    };
    let errors_of = |r: &crate::compile::Request| {
        crate::compile::compile(&graph.graph, &project.registry, r)
            .err()
            .map(|e| e.0)
            .unwrap_or_default()
    };
    let own = errors_of(&bare);
    errors_of(&with_case)
        .into_iter()
        .filter(|e| {
            matches!(
                e,
                CompileError::Exposed { .. } | CompileError::UnknownTarget { .. }
            ) && !own.contains(e)
        })
        .map(|e| e.to_string())
        .collect()
}

/// Reads the manifest and checks every case before anything renders: the files it names
/// exist, its target parses and names a socket of the graph, its exposed values fit the graph,
/// and a project holds the node kinds. Every problem is listed (bad input: `atelier ci` exits
/// 2). A graph that exists but does not load is the case's failure, reported when it runs.
pub fn prepare(manifest_path: &Path, options: &RunOptions) -> Result<Prepared, String> {
    let manifest = load_manifest(manifest_path)?;
    let folder = manifest_path
        .parent()
        .unwrap_or(Path::new("."))
        .to_path_buf();
    let mut projects: Vec<Project> = Vec::new();
    // Cases of one project share its loaded node kinds.
    let project_for = |projects: &mut Vec<Project>, root: PathBuf| -> Result<usize, String> {
        if let Some(i) = projects.iter().position(|p| p.root == root) {
            return Ok(i);
        }
        projects.push(Project::open(&root)?);
        Ok(projects.len() - 1)
    };
    let mut problems = Vec::new();
    let mut cases = Vec::new();
    for case in &manifest.cases {
        let mut problem = |why: String| problems.push(format!("case `{}`: {why}", case.name));
        let graph_path = folder.join(&case.graph);
        let mut ok = true;
        if !graph_path.is_file() {
            problem(format!("graph {} does not exist", graph_path.display()));
            ok = false;
        }
        let scene = case.scene.as_ref().map(|s| folder.join(s));
        if let Some(s) = &scene
            && !s.is_file()
        {
            problem(format!("scene {} does not exist", s.display()));
            ok = false;
        }
        let mut exposed = BTreeMap::new();
        if let Some(p) = &case.preset {
            match crate::preset::load(&folder.join(p)) {
                Ok(preset) => exposed.extend(preset.values),
                Err(e) => {
                    problem(format!("preset: {e}"));
                    ok = false;
                }
            }
        }
        exposed.extend(case.exposed.clone());
        let target = match case.target.as_deref().map(SocketRef::parse) {
            Some(Ok(t)) => Some(t),
            Some(Err(e)) => {
                problem(format!("target: {e}"));
                ok = false;
                None
            }
            None => None,
        };
        if !ok {
            continue;
        }
        let root = match &options.project {
            Some(p) => p.clone(),
            None => match Project::find_root(&graph_path) {
                Ok(r) => r,
                Err(e) => {
                    problem(e);
                    continue;
                }
            },
        };
        let project = match project_for(&mut projects, root) {
            Ok(i) => i,
            Err(e) => {
                problem(e);
                continue;
            }
        };
        let request = RenderRequest {
            width: case.size.0,
            height: case.size.1,
            tier: case.quality,
            target,
            scene,
            exposed,
            ..Default::default()
        };
        let graph = projects[project]
            .load_graph(&graph_path)
            .map_err(|e| e.to_string());
        if let Ok(g) = &graph {
            for e in request_errors(&projects[project], g, &request) {
                problem(e);
            }
        }
        cases.push(PreparedCase {
            case: case.clone(),
            project,
            graph,
            request,
        });
    }
    if !problems.is_empty() {
        return Err(format!(
            "{}: {} problem(s) in the manifest; nothing was rendered:\n{}",
            manifest_path.display(),
            problems.len(),
            problems.join("\n")
        ));
    }
    Ok(Prepared {
        manifest_path: manifest_path.to_path_buf(),
        folder,
        projects,
        cases,
    })
}

fn render_case(
    renderer: &mut Renderer,
    project: &Project,
    prepared: &PreparedCase,
) -> Result<(Vec<u8>, u32, u32), String> {
    let graph = prepared.graph.as_ref().map_err(Clone::clone)?;
    let r = renderer
        .render(project, graph, &prepared.request)
        .map_err(|e| e.to_string())?;
    let rgb = compare::rgba_to_rgb(&crate::image_io::to_rgba8(&r.image, r.socket_type));
    Ok((rgb, r.image.width, r.image.height))
}

/// The command that approves a case's look, as the user would type it.
fn update_command(prepared: &Prepared, options: &RunOptions) -> String {
    let project = options
        .project
        .as_ref()
        .map(|p| format!(" --project {}", p.display()))
        .unwrap_or_default();
    format!(
        "atelier ci {} --update{project}",
        prepared.manifest_path.display()
    )
}

fn run_case(
    renderer: &mut Renderer,
    prepared: &Prepared,
    index: usize,
    options: &RunOptions,
) -> CaseResult {
    let start = Instant::now();
    let pc = &prepared.cases[index];
    let case = &pc.case;
    let mut result = CaseResult {
        name: case.name.clone(),
        outcome: Outcome::Passed,
        comparison: None,
        time: Duration::ZERO,
        images: None,
    };
    let (actual, w, h) = match render_case(renderer, &prepared.projects[pc.project], pc) {
        Ok(r) => r,
        Err(why) => {
            result.outcome = Outcome::Error(why);
            result.time = start.elapsed();
            return result;
        }
    };
    let reference_path = prepared.folder.join(&case.reference);
    let reference = if reference_path.is_file() {
        match compare::read_rgb8(&reference_path) {
            Ok(r) => Some(r),
            Err(e) => {
                result.outcome = Outcome::Error(e.to_string());
                None
            }
        }
    } else {
        None
    };
    let mut diff = None;
    match &reference {
        None if matches!(result.outcome, Outcome::Error(_)) => {}
        None => {
            result.outcome = Outcome::Failed(format!(
                "reference {} does not exist; approve this look with `{}`",
                reference_path.display(),
                update_command(prepared, options)
            ))
        }
        Some((data, rw, rh)) => match compare::compare_rgb8(data, &actual, (*rw, *rh), (w, h)) {
            Ok(c) => {
                if c.mean_flip > case.max_mean_flip || c.p99_flip > case.max_p99_flip {
                    result.outcome = Outcome::Failed(format!(
                        "mean FLIP {:.4} (max {}) / p99 {:.4} (max {})",
                        c.mean_flip, case.max_mean_flip, c.p99_flip, case.max_p99_flip
                    ));
                }
                diff = Some(compare::heatmap(&c));
                result.comparison = Some(c);
            }
            Err(e) => result.outcome = Outcome::Failed(e.to_string()),
        },
    }
    if options.update && matches!(result.outcome, Outcome::Failed(_)) {
        // A fresh repository has no reference folder yet.
        let written = match reference_path.parent() {
            Some(dir) if !dir.as_os_str().is_empty() => std::fs::create_dir_all(dir)
                .map_err(|e| format!("{}: cannot create folder: {e}", dir.display())),
            _ => Ok(()),
        }
        .and_then(|()| compare::write_rgb_png(&reference_path, &actual, w, h));
        match written {
            Ok(()) => result.outcome = Outcome::Updated,
            Err(e) => result.outcome = Outcome::Error(e),
        }
    }
    if !result.passed() {
        let same_size = reference
            .as_ref()
            .is_some_and(|(_, rw, rh)| (*rw, *rh) == (w, h));
        result.images = Some(CaseImages {
            width: w,
            height: h,
            reference: reference.filter(|_| same_size).map(|(d, _, _)| d),
            actual,
            diff,
        });
    }
    result.time = start.elapsed();
    result
}

/// Renders and compares every case of a manifest ([`prepare`], then [`run_prepared`]).
pub fn run(
    manifest_path: &Path,
    renderer: &mut Renderer,
    options: &RunOptions,
) -> Result<Vec<CaseResult>, String> {
    let prepared = prepare(manifest_path, options)?;
    Ok(run_prepared(&prepared, renderer, options))
}

/// Renders and compares every case of a prepared manifest.
pub fn run_prepared(
    prepared: &Prepared,
    renderer: &mut Renderer,
    options: &RunOptions,
) -> Vec<CaseResult> {
    let count = prepared.cases.len();
    let bar = if options.progress_bar {
        let bar = indicatif::ProgressBar::new(count as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}") {
            bar.set_style(style);
        }
        Some(bar)
    } else {
        None
    };
    let mut results = Vec::new();
    for i in 0..count {
        if let Some(b) = &bar {
            b.set_message(prepared.cases[i].case.name.clone());
        }
        let r = run_case(renderer, prepared, i, options);
        match &bar {
            Some(b) => {
                if !r.passed() {
                    b.println(r.line());
                }
                b.inc(1);
            }
            None if options.verbose => eprintln!("[{}/{count}] {}", i + 1, r.line()),
            None => {}
        }
        results.push(r);
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    results
}

/// Height of the caption strip above the panels of `side_by_side.png`.
const CAPTION_HEIGHT: u32 = 22;

/// The report's side-by-side image: captioned panels in a row; a missing panel (no reference
/// yet, so no diff) is grey with a caption saying why instead of black.
fn captioned_side_by_side(
    panels: &[(&str, Option<&[u8]>)],
    width: u32,
    height: u32,
) -> Result<(Vec<u8>, u32, u32), String> {
    use plotters::prelude::*;
    crate::bench::register_plot_font()?;
    let total_w = width * panels.len() as u32;
    let total_h = height + CAPTION_HEIGHT;
    let row = width as usize * 3;
    let mut buf = vec![0u8; total_w as usize * 3 * total_h as usize];
    // Panels first, under the caption strip.
    for (p, (_, pixels)) in panels.iter().enumerate() {
        for y in 0..height as usize {
            let at = ((y + CAPTION_HEIGHT as usize) * total_w as usize + p * width as usize) * 3;
            match pixels.and_then(|px| px.get(y * row..(y + 1) * row)) {
                Some(line) => buf[at..at + row].copy_from_slice(line),
                None => buf[at..at + row].fill(96),
            }
        }
    }
    {
        let fail = |e: &dyn std::fmt::Display| format!("cannot caption side_by_side.png: {e}");
        let root = BitMapBackend::with_buffer(&mut buf, (total_w, total_h)).into_drawing_area();
        let size = (CAPTION_HEIGHT as f64 * 0.65)
            .min(width as f64 / 6.0)
            .max(6.0);
        let style = ("sans-serif", size).into_font().color(&WHITE);
        for (p, (caption, pixels)) in panels.iter().enumerate() {
            let x = (p as u32 * width) as i32;
            root.draw(&Rectangle::new(
                [(x, 0), (x + width as i32 - 1, CAPTION_HEIGHT as i32 - 1)],
                RGBColor(32, 32, 32).filled(),
            ))
            .map_err(|e| fail(&e))?;
            root.draw(&Text::new(caption.to_string(), (x + 4, 4), style.clone()))
                .map_err(|e| fail(&e))?;
            if pixels.is_none() {
                root.draw(&Text::new(
                    format!("no {caption}"),
                    (x + 4, (CAPTION_HEIGHT + height / 2) as i32),
                    style.clone(),
                ))
                .map_err(|e| fail(&e))?;
            }
        }
        root.present().map_err(|e| fail(&e))?;
    }
    Ok((buf, total_w, total_h))
}

/// The images `write_report` keeps for a failing case; removed when the case passes again, so
/// a report never shows images of an earlier failure.
const CASE_IMAGES: [&str; 4] = [
    "reference.png",
    "actual.png",
    "diff.png",
    "side_by_side.png",
];

fn xml_escape_md(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// Writes `summary.md`, `junit.xml` and, per failing case, `NAME/reference.png`,
/// `NAME/actual.png`, `NAME/diff.png` and `NAME/side_by_side.png`.
pub fn write_report(
    dir: &Path,
    manifest_path: &Path,
    results: &[CaseResult],
) -> Result<(), String> {
    std::fs::create_dir_all(dir)
        .map_err(|e| format!("{}: cannot create report folder: {e}", dir.display()))?;
    let suite_name = manifest_path.display().to_string();
    let failures = results.iter().filter(|r| !r.passed()).count();
    let mut md = format!(
        "# Atelier render check: {suite_name}\n\n{} case(s), {} passed, {failures} failed.\n\n| case | result | mean FLIP | p99 FLIP | PSNR (dB) | time (s) | images |\n|---|---|---:|---:|---:|---:|---|\n",
        results.len(),
        results.len() - failures
    );
    let mut suite = quick_junit::TestSuite::new(suite_name.clone());
    for r in results {
        let (status, detail) = match &r.outcome {
            Outcome::Passed => ("passed".to_string(), String::new()),
            Outcome::Updated => ("updated".to_string(), String::new()),
            Outcome::Failed(why) => ("**failed**".to_string(), why.clone()),
            Outcome::Error(why) => ("**error**".to_string(), why.clone()),
        };
        let mut images = String::new();
        let case_dir = dir.join(&r.name);
        // Images of an earlier run go first: a case keeps only what this run found.
        for f in CASE_IMAGES {
            let stale = case_dir.join(f);
            if stale.is_file() {
                std::fs::remove_file(&stale)
                    .map_err(|e| format!("{}: cannot remove: {e}", stale.display()))?;
            }
        }
        if r.images.is_none() && case_dir.is_dir() {
            // Only an emptied folder goes; anything else in it is not ours.
            let _ = std::fs::remove_dir(&case_dir);
        }
        if let Some(img) = &r.images {
            std::fs::create_dir_all(&case_dir)
                .map_err(|e| format!("{}: {e}", case_dir.display()))?;
            compare::write_rgb_png(
                &case_dir.join("actual.png"),
                &img.actual,
                img.width,
                img.height,
            )?;
            if let Some(r) = &img.reference {
                compare::write_rgb_png(&case_dir.join("reference.png"), r, img.width, img.height)?;
            }
            if let Some(d) = &img.diff {
                compare::write_rgb_png(&case_dir.join("diff.png"), d, img.width, img.height)?;
            }
            let (sbs, sw, sh) = captioned_side_by_side(
                &[
                    ("reference", img.reference.as_deref()),
                    ("actual", Some(&img.actual)),
                    ("diff", img.diff.as_deref()),
                ],
                img.width,
                img.height,
            )?;
            compare::write_rgb_png(&case_dir.join("side_by_side.png"), &sbs, sw, sh)?;
            images = format!(
                "[reference \\| actual \\| diff]({}/side_by_side.png)",
                r.name
            );
        }
        let (mean, p99, psnr) = match &r.comparison {
            Some(c) => (
                format!("{:.4}", c.mean_flip),
                format!("{:.4}", c.p99_flip),
                format!("{:.1}", c.psnr),
            ),
            None => ("–".into(), "–".into(), "–".into()),
        };
        md.push_str(&format!(
            "| {} | {status}{} | {mean} | {p99} | {psnr} | {:.2} | {images} |\n",
            xml_escape_md(&r.name),
            if detail.is_empty() {
                String::new()
            } else {
                format!(": {}", xml_escape_md(&detail))
            },
            r.time.as_secs_f64()
        ));
        let junit_status = match &r.outcome {
            Outcome::Passed | Outcome::Updated => quick_junit::TestCaseStatus::success(),
            Outcome::Failed(why) => {
                let mut s =
                    quick_junit::TestCaseStatus::non_success(quick_junit::NonSuccessKind::Failure);
                s.set_message(why.clone());
                s.set_type("image mismatch");
                s
            }
            Outcome::Error(why) => {
                let mut s =
                    quick_junit::TestCaseStatus::non_success(quick_junit::NonSuccessKind::Error);
                s.set_message(why.clone());
                s.set_type("render error");
                s
            }
        };
        let mut tc = quick_junit::TestCase::new(r.name.clone(), junit_status);
        tc.set_classname("atelier.ci");
        tc.set_time(r.time);
        if let Some(c) = &r.comparison {
            tc.set_system_out(format!(
                "mean FLIP {:.6}, p99 FLIP {:.6}, PSNR {:.2} dB",
                c.mean_flip, c.p99_flip, c.psnr
            ));
        }
        suite.add_test_case(tc);
    }
    let mut report = quick_junit::Report::new("atelier ci");
    report.add_test_suite(suite);
    let xml = report
        .to_string()
        .map_err(|e| format!("cannot serialize JUnit report: {e}"))?;
    crate::graph::write_atomically(&dir.join("junit.xml"), xml.as_bytes())
        .map_err(|e| format!("{}: {e}", dir.join("junit.xml").display()))?;
    crate::graph::write_atomically(&dir.join("summary.md"), md.as_bytes())
        .map_err(|e| format!("{}: {e}", dir.join("summary.md").display()))?;
    Ok(())
}
