//! Style presets (thesis 6.1.1): every shipped preset names a graph that compiles with its
//! values, its thumbnail is what it renders, each style has at least two, and
//! `atelier render --preset` applies one.

use crate::common;

use atelier::compare::{compare_rgb8, read_rgb8, rgba_to_rgb};
use atelier::render::{RenderRequest, Renderer};
use std::process::Command;

#[test]
fn shipped_presets_render_their_thumbnails() {
    let project = common::project();
    let mut renderer = Renderer::new_headless().unwrap();
    let names = atelier::preset::names(&project.root);
    let mut per_graph = std::collections::BTreeMap::<String, usize>::new();
    for name in &names {
        let (file, preset) = atelier::preset::find(&project.root, name).unwrap();
        let graph = preset
            .graph_path(&file)
            .unwrap_or_else(|| panic!("{name} names no graph"));
        let stem = graph.file_stem().unwrap().to_string_lossy().to_string();
        *per_graph.entry(stem).or_default() += 1;
        let loaded = project.load_graph(&graph).unwrap();
        let thumb = preset
            .thumbnail_path(&file)
            .unwrap_or_else(|| panic!("{name} has no thumbnail"));
        let (reference, w, h) = read_rgb8(&thumb).unwrap_or_else(|e| panic!("{name}: {e}"));
        let request = RenderRequest {
            width: w,
            height: h,
            exposed: preset.values.clone(),
            ..Default::default()
        };
        let r = renderer
            .render(&project, &loaded, &request)
            .unwrap_or_else(|e| panic!("preset {name}: {e}"));
        let test = rgba_to_rgb(&atelier::image_io::to_rgba8(&r.image, r.socket_type));
        let c = compare_rgb8(&reference, &test, (w, h), (w, h)).unwrap();
        assert!(
            c.mean_flip <= atelier::ci::DEFAULT_MAX_MEAN_FLIP,
            "{name}: thumbnail is stale (mean FLIP {}); run `bash assets/presets/render_thumbnails.sh`",
            c.mean_flip
        );
    }
    for style in ["watercolor", "oil", "charcoal"] {
        let n = per_graph.get(style).copied().unwrap_or(0);
        assert!(n >= 2, "{style} has {n} preset(s)");
    }
}

#[test]
fn render_applies_a_preset_by_name_and_refuses_unknown_ones() {
    let out = tempfile::tempdir().unwrap();
    let png = out.path().join("wet.png");
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_atelier"))
            .args(args)
            .current_dir(common::root())
            .output()
            .unwrap()
    };
    let ok = run(&[
        "render",
        "--preset",
        "watercolor_wet",
        "--size",
        "96x54",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    assert!(png.is_file());
    let bad = run(&[
        "render",
        "--preset",
        "aquarelle",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(1));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("preset `aquarelle` not found") && err.contains("watercolor_wet"),
        "{err}"
    );
    // A preset value for a parameter the graph does not expose is named.
    let file = out.path().join("odd.ron");
    std::fs::write(&file, r#"Preset(name: "odd", values: {"wetness": 1.0})"#).unwrap();
    let odd = run(&[
        "render",
        "graphs/watercolor.ron",
        "--preset",
        file.to_str().unwrap(),
        "--size",
        "32x32",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_eq!(odd.status.code(), Some(1));
    let err = String::from_utf8_lossy(&odd.stderr);
    assert!(
        err.contains("`wetness`") && err.contains("not an exposed parameter"),
        "{err}"
    );
}

/// A preset that is not there, or not RON, is refused with the file and (for a malformed one)
/// the line and column, as fields as well as in the message.
#[test]
fn preset_errors_carry_the_file_and_position() {
    use atelier::preset::{self, PresetError};
    let project = common::project();
    match preset::find(&project.root, "aquarelle") {
        Err(PresetError::NotFound { name, path, known }) => {
            assert_eq!(name, "aquarelle");
            assert!(path.ends_with("assets/presets/aquarelle.ron"), "{path:?}");
            assert!(known.iter().any(|k| k == "watercolor_wet"), "{known:?}");
        }
        other => panic!("{other:?}"),
    }
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("odd.ron");
    // Line 2 holds a value where a map key belongs.
    std::fs::write(&file, "Preset(\n    values: [1.0],\n)").unwrap();
    let e = preset::load(&file).expect_err("values is a map");
    match &e {
        PresetError::Malformed { path, line, .. } => {
            assert_eq!(path, &file);
            assert_eq!(*line, 2, "{e}");
        }
        other => panic!("{other:?}"),
    }
    assert!(
        e.to_string().starts_with(&format!("{}:2:", file.display())),
        "{e}"
    );
    assert!(e.to_string().contains(": malformed preset: "), "{e}");
}
