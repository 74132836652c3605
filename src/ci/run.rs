//! Rendering the cases of a prepared manifest and comparing each with its reference.

use super::prepare::{Prepared, PreparedCase, prepare};
use super::{CaseImages, CaseResult, Outcome, RunOptions};
use crate::compare::{self, Comparison};
use crate::project::Project;
use crate::render::Renderer;
use std::path::Path;
use std::time::{Duration, Instant};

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

/// A render as RGB8 with its size.
type Rgb8 = (Vec<u8>, u32, u32);

fn render_case(
    renderer: &mut Renderer,
    project: &Project,
    prepared: &PreparedCase,
) -> Result<Rgb8, String> {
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

/// Renders one case, compares it with its reference, approves it with `--update`, and keeps
/// the images of a failure for the report.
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
        Some((data, rw, rh)) => {
            let (outcome, comparison) = judge(pc, data, (*rw, *rh), &actual, (w, h));
            result.outcome = outcome;
            if let Some(c) = comparison {
                diff = Some(compare::heatmap(&c));
                result.comparison = Some(c);
            }
        }
    }
    if options.update && matches!(result.outcome, Outcome::Failed(_)) {
        result.outcome = approve(&reference_path, &actual, w, h);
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

/// Compares a render with its reference against the case's thresholds: the outcome, and the
/// comparison when the images could be compared.
fn judge(
    pc: &PreparedCase,
    reference: &[u8],
    reference_size: (u32, u32),
    actual: &[u8],
    actual_size: (u32, u32),
) -> (Outcome, Option<Comparison>) {
    let case = &pc.case;
    match compare::compare_rgb8(reference, actual, reference_size, actual_size) {
        Ok(c) => {
            let outcome = if c.mean_flip > case.max_mean_flip || c.p99_flip > case.max_p99_flip {
                Outcome::Failed(format!(
                    "mean FLIP {:.4} (max {}) / p99 {:.4} (max {})",
                    c.mean_flip, case.max_mean_flip, c.p99_flip, case.max_p99_flip
                ))
            } else {
                Outcome::Passed
            };
            (outcome, Some(c))
        }
        Err(e) => (Outcome::Failed(e.to_string()), None),
    }
}

/// `--update`: writes the render as the case's reference.
fn approve(reference_path: &Path, actual: &[u8], width: u32, height: u32) -> Outcome {
    // A fresh repository has no reference folder yet.
    let written = match reference_path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => std::fs::create_dir_all(dir)
            .map_err(|e| format!("{}: cannot create folder: {e}", dir.display())),
        _ => Ok(()),
    }
    .and_then(|()| {
        compare::write_rgb_png(reference_path, actual, width, height).map_err(|e| e.to_string())
    });
    match written {
        Ok(()) => Outcome::Updated,
        Err(e) => Outcome::Error(e),
    }
}
