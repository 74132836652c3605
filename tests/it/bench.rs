//! `atelier bench` and `--tradeoff` at a tiny size: well-formed output, no timing assertions.

use crate::common;

use std::process::Command;

fn atelier(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_atelier"))
        .args(args)
        .current_dir(common::root())
        .output()
        .unwrap()
}

fn finite(v: &serde_json::Value) -> bool {
    match v {
        serde_json::Value::Number(n) => n.as_f64().is_some_and(f64::is_finite),
        serde_json::Value::Array(a) => a.iter().all(finite),
        serde_json::Value::Object(o) => o.values().all(finite),
        _ => true,
    }
}

#[test]
fn bench_json_is_well_formed() {
    let o = atelier(&[
        "bench",
        "graphs/soft_glow.ron",
        "--size",
        "48x32",
        "--frames",
        "2",
        "--warmup",
        "1",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(finite(&v), "{v}");
    let passes = v["passes"].as_array().unwrap();
    let labels: Vec<&str> = passes.iter().map(|p| p["pass"].as_str().unwrap()).collect();
    assert_eq!(
        labels,
        ["scene/surface", "blur/horizontal", "blur/vertical", "glow"]
    );
    for key in [
        "frame",
        "trivial_pass",
        "memory_bytes",
        "memory_bytes_without_reuse",
        "memory_ratio",
        "frame_per_trivial_pass",
        "intermediate_ratio",
        "adapter",
    ] {
        assert!(!v[key].is_null(), "missing {key}: {v}");
    }
    assert_eq!(v["intermediate"], "scene.color");
    let ratio = v["memory_ratio"].as_f64().unwrap();
    assert!(ratio > 0.0 && ratio <= 1.0, "{ratio}");
}

#[test]
fn tradeoff_writes_ordered_tiers_and_reference_matches_itself() {
    let dir = tempfile::tempdir().unwrap();
    let o = atelier(&[
        "bench",
        "--tradeoff",
        "graphs/soft_glow.ron",
        "--size",
        "48x32",
        "--frames",
        "1",
        "--warmup",
        "0",
        "-o",
        dir.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.path().join("tradeoff.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let tiers: Vec<&str> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(tiers, ["draft", "preview", "final", "reference"]);
    for r in &rows {
        for v in &r[1..7] {
            assert!(v.parse::<f64>().is_ok_and(f64::is_finite), "{csv}");
        }
    }
    let reference = rows.last().unwrap();
    assert_eq!(
        reference[5].parse::<f64>().unwrap(),
        0.0,
        "reference vs itself: zero mean FLIP"
    );
    assert_eq!(reference[7], "inf", "reference vs itself: infinite PSNR");
    let md = std::fs::read_to_string(dir.path().join("tradeoff.md")).unwrap();
    assert!(md.contains("| reference |"), "{md}");
    // The plot: a PNG with ink on it (axes, labels, the four tiers), not a blank canvas.
    let plot = image::open(dir.path().join("tradeoff.png"))
        .expect("tradeoff.png is a readable image")
        .into_rgb8();
    assert_eq!(plot.dimensions(), (720, 440));
    let dark = plot
        .pixels()
        .filter(|p| p.0.iter().all(|c| *c < 100))
        .count();
    let blue = plot
        .pixels()
        .filter(|p| p.0[2] > 200 && p.0[0] < 60 && p.0[1] < 60)
        .count();
    assert!(dark > 2000, "axes and labels drawn ({dark} dark pixels)");
    assert!(blue > 4 * 50, "the tier points drawn ({blue} blue pixels)");
}
