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
use crate::compile::Tier;
use crate::graph::{ParamValue, SocketRef};
use crate::project::Project;
use crate::render::{RenderRequest, Renderer};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;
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
    let text = std::fs::read_to_string(path)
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
}

fn render_case(
    renderer: &mut Renderer,
    folder: &Path,
    case: &Case,
) -> Result<(Vec<u8>, u32, u32), String> {
    let graph_path = folder.join(&case.graph);
    if !graph_path.is_file() {
        return Err(format!("graph {} does not exist", graph_path.display()));
    }
    let project = Project::discover(&graph_path)?;
    let loaded = project.load_graph(&graph_path).map_err(|e| e.to_string())?;
    let mut exposed = BTreeMap::new();
    if let Some(p) = &case.preset {
        exposed.extend(crate::preset::load(&folder.join(p))?.values);
    }
    exposed.extend(case.exposed.clone());
    let target = match &case.target {
        Some(t) => Some(SocketRef::parse(t)?),
        None => None,
    };
    let request = RenderRequest {
        width: case.size.0,
        height: case.size.1,
        tier: case.quality,
        target,
        scene: case.scene.as_ref().map(|s| folder.join(s)),
        exposed,
        ..Default::default()
    };
    let r = renderer
        .render(&project, &loaded, &request)
        .map_err(|e| e.to_string())?;
    let rgb = compare::rgba_to_rgb(&crate::image_io::to_rgba8(&r.image, r.socket_type));
    Ok((rgb, r.image.width, r.image.height))
}

fn run_case(
    renderer: &mut Renderer,
    folder: &Path,
    case: &Case,
    options: &RunOptions,
) -> CaseResult {
    let start = Instant::now();
    let mut result = CaseResult {
        name: case.name.clone(),
        outcome: Outcome::Passed,
        comparison: None,
        time: Duration::ZERO,
        images: None,
    };
    let (actual, w, h) = match render_case(renderer, folder, case) {
        Ok(r) => r,
        Err(why) => {
            result.outcome = Outcome::Error(why);
            result.time = start.elapsed();
            return result;
        }
    };
    let reference_path = folder.join(&case.reference);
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
                "reference {} does not exist; run `atelier ci --update` to approve this look",
                reference_path.display()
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
        match compare::write_rgb_png(&reference_path, &actual, w, h) {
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

/// Renders and compares every case of a manifest.
pub fn run(
    manifest_path: &Path,
    renderer: &mut Renderer,
    options: &RunOptions,
) -> Result<Vec<CaseResult>, String> {
    let manifest = load_manifest(manifest_path)?;
    let folder = manifest_path
        .parent()
        .unwrap_or(Path::new("."))
        .to_path_buf();
    let bar = if options.progress_bar {
        let bar = indicatif::ProgressBar::new(manifest.cases.len() as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}") {
            bar.set_style(style);
        }
        Some(bar)
    } else {
        None
    };
    let mut results = Vec::new();
    for (i, case) in manifest.cases.iter().enumerate() {
        if let Some(b) = &bar {
            b.set_message(case.name.clone());
        }
        let r = run_case(renderer, &folder, case, options);
        match &bar {
            Some(b) => {
                if !r.passed() {
                    b.println(r.line());
                }
                b.inc(1);
            }
            None if options.verbose => {
                eprintln!("[{}/{}] {}", i + 1, manifest.cases.len(), r.line())
            }
            None => {}
        }
        results.push(r);
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(results)
}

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
        if let Some(img) = &r.images {
            let case_dir = dir.join(&r.name);
            std::fs::create_dir_all(&case_dir)
                .map_err(|e| format!("{}: {e}", case_dir.display()))?;
            compare::write_rgb_png(
                &case_dir.join("actual.png"),
                &img.actual,
                img.width,
                img.height,
            )?;
            let blank = vec![0u8; img.actual.len()];
            let reference = img.reference.as_deref().unwrap_or(&blank);
            let diff = img.diff.as_deref().unwrap_or(&blank);
            if let Some(r) = &img.reference {
                compare::write_rgb_png(&case_dir.join("reference.png"), r, img.width, img.height)?;
            }
            if let Some(d) = &img.diff {
                compare::write_rgb_png(&case_dir.join("diff.png"), d, img.width, img.height)?;
            }
            let sbs = compare::side_by_side(&[reference, &img.actual, diff], img.width, img.height);
            compare::write_rgb_png(
                &case_dir.join("side_by_side.png"),
                &sbs,
                img.width * 3,
                img.height,
            )?;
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
