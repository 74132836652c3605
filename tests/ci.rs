//! `atelier compare` and `atelier ci`: exit codes, reports, approving a new look.

mod common;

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
    let sbs = image::open(report.join("bad/side_by_side.png")).unwrap();
    assert_eq!((sbs.width(), sbs.height()), (768, 256));
    let summary = std::fs::read_to_string(report.join("summary.md")).unwrap();
    assert!(summary.contains("| bad | **failed**"), "{summary}");

    let o = atelier(&["ci", s(&manifest), "--update"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(text(&o).contains("bad: reference updated"), "{}", text(&o));
    let o = atelier(&["ci", s(&manifest)]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
}

#[test]
fn ci_refuses_bad_manifests_and_reports_render_errors() {
    let dir = tempfile::tempdir().unwrap();
    let manifest = dir.path().join("m.ron");
    std::fs::write(&manifest, "Manifest(cases: [(name: \"x\", graph: \"g.ron\"").unwrap();
    let o = atelier(&["ci", s(&manifest)]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("malformed manifest"), "{}", text(&o));

    std::fs::write(
        &manifest,
        "Manifest(cases: [(name: \"missing\", graph: \"nowhere.ron\", reference: \"r.png\")])",
    )
    .unwrap();
    let report = dir.path().join("report");
    let o = atelier(&["ci", s(&manifest), "--report", s(&report)]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("missing: ERROR: graph"), "{}", text(&o));
    assert!(
        std::fs::read_to_string(report.join("junit.xml"))
            .unwrap()
            .contains("<error")
    );
}
