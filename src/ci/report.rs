//! The report of a run for CI systems to show: `summary.md`, `junit.xml` and the images of
//! each failing case.

use super::{CaseImages, CaseResult, Outcome};
use crate::compare;
use std::path::Path;

/// Height of the caption strip above the panels of `side_by_side.png`.
const CAPTION_HEIGHT: u32 = 22;

/// The images `write_report` keeps for a failing case; removed when the case passes again, so
/// a report never shows images of an earlier failure.
const CASE_IMAGES: [&str; 4] = [
    "reference.png",
    "actual.png",
    "diff.png",
    "side_by_side.png",
];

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
        let images = write_case_images(dir, r)?;
        md.push_str(&summary_row(r, &images));
        suite.add_test_case(junit_case(r));
    }
    let mut report = quick_junit::Report::new("atelier ci");
    report.add_test_suite(suite);
    let xml = report
        .to_string()
        .map_err(|e| format!("cannot serialize JUnit report: {e}"))?;
    crate::files::write_atomically(&dir.join("junit.xml"), xml.as_bytes())
        .map_err(|e| format!("{}: {e}", dir.join("junit.xml").display()))?;
    crate::files::write_atomically(&dir.join("summary.md"), md.as_bytes())
        .map_err(|e| format!("{}: {e}", dir.join("summary.md").display()))?;
    Ok(())
}

/// Replaces the images of a case in `dir/NAME/` with those of this run (none when it passed)
/// and gives the summary's link to them (empty without images).
fn write_case_images(dir: &Path, r: &CaseResult) -> Result<String, String> {
    // The manifest refuses such names; a result built by other means must not write outside.
    if !super::manifest::is_folder_name(&r.name) {
        return Err(format!(
            "case name `{}` is not a plain folder name; its images would be written outside {}",
            r.name,
            dir.display()
        ));
    }
    let case_dir = dir.join(&r.name);
    // Images of an earlier run go first: a case keeps only what this run found.
    for f in CASE_IMAGES {
        let stale = case_dir.join(f);
        if stale.is_file() {
            std::fs::remove_file(&stale)
                .map_err(|e| format!("{}: cannot remove: {e}", stale.display()))?;
        }
    }
    let Some(img) = &r.images else {
        if case_dir.is_dir() {
            // Only an emptied folder goes; anything else in it is not ours.
            let _ = std::fs::remove_dir(&case_dir);
        }
        return Ok(String::new());
    };
    std::fs::create_dir_all(&case_dir).map_err(|e| format!("{}: {e}", case_dir.display()))?;
    let write = |name: &str, pixels: &[u8]| {
        compare::write_rgb_png(&case_dir.join(name), pixels, img.width, img.height)
    };
    write("actual.png", &img.actual)?;
    if let Some(reference) = &img.reference {
        write("reference.png", reference)?;
    }
    if let Some(diff) = &img.diff {
        write("diff.png", diff)?;
    }
    let (sbs, sw, sh) = side_by_side_of(img)?;
    compare::write_rgb_png(&case_dir.join("side_by_side.png"), &sbs, sw, sh)?;
    Ok(format!(
        "[reference \\| actual \\| diff]({}/side_by_side.png)",
        r.name
    ))
}

fn side_by_side_of(img: &CaseImages) -> Result<(Vec<u8>, u32, u32), String> {
    captioned_side_by_side(
        &[
            ("reference", img.reference.as_deref()),
            ("actual", Some(&img.actual)),
            ("diff", img.diff.as_deref()),
        ],
        img.width,
        img.height,
    )
}

fn xml_escape_md(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// The case's row of `summary.md`.
fn summary_row(r: &CaseResult, images: &str) -> String {
    let (status, detail) = match &r.outcome {
        Outcome::Passed => ("passed", ""),
        Outcome::Updated => ("updated", ""),
        Outcome::Failed(why) => ("**failed**", why.as_str()),
        Outcome::Error(why) => ("**error**", why.as_str()),
    };
    let (mean, p99, psnr) = match &r.comparison {
        Some(c) => (
            format!("{:.4}", c.mean_flip),
            format!("{:.4}", c.p99_flip),
            format!("{:.1}", c.psnr),
        ),
        None => ("–".into(), "–".into(), "–".into()),
    };
    format!(
        "| {} | {status}{} | {mean} | {p99} | {psnr} | {:.2} | {images} |\n",
        xml_escape_md(&r.name),
        if detail.is_empty() {
            String::new()
        } else {
            format!(": {}", xml_escape_md(detail))
        },
        r.time.as_secs_f64()
    )
}

/// The case as a JUnit test case: a failure for an image mismatch, an error for a render
/// that did not happen.
fn junit_case(r: &CaseResult) -> quick_junit::TestCase {
    let non_success = |kind, why: &String, what: &str| {
        let mut s = quick_junit::TestCaseStatus::non_success(kind);
        s.set_message(why.clone());
        s.set_type(what.to_string());
        s
    };
    let status = match &r.outcome {
        Outcome::Passed | Outcome::Updated => quick_junit::TestCaseStatus::success(),
        Outcome::Failed(why) => {
            non_success(quick_junit::NonSuccessKind::Failure, why, "image mismatch")
        }
        Outcome::Error(why) => non_success(quick_junit::NonSuccessKind::Error, why, "render error"),
    };
    let mut tc = quick_junit::TestCase::new(r.name.clone(), status);
    tc.set_classname("atelier.ci");
    tc.set_time(r.time);
    if let Some(c) = &r.comparison {
        tc.set_system_out(format!(
            "mean FLIP {:.6}, p99 FLIP {:.6}, PSNR {:.2} dB",
            c.mean_flip, c.p99_flip, c.psnr
        ));
    }
    tc
}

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
