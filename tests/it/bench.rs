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

#[test]
fn bench_edit_runs_only_the_downstream_passes_and_names_a_bad_parameter() {
    let o = atelier(&[
        "bench",
        "graphs/watercolor.ron",
        "--size",
        "48x32",
        "--frames",
        "2",
        "--warmup",
        "0",
        "--edit",
        "darken.intensity",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(finite(&v), "{v}");
    // edge darkening → gaps → application → distortion → aa → lighting
    let downstream: Vec<&str> = v["downstream"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect();
    assert_eq!(
        downstream,
        [
            "darken",
            "gaps",
            "application",
            "distortion",
            "aa",
            "lighting"
        ]
    );
    assert_eq!(v["passes_run"], 6, "{v}");
    assert_eq!(v["passes_total"], 15, "{v}");
    assert_eq!(v["set_through"], "exposed parameter `edge_darkening`");
    assert!(v["latency"]["median_ms"].as_f64().unwrap() > 0.0);

    let bad = atelier(&[
        "bench",
        "graphs/watercolor.ron",
        "--size",
        "48x32",
        "--edit",
        "darken.width",
    ]);
    assert!(!bad.status.success());
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("--edit darken.width: kind `edge_darkening` has no parameter `width`"),
        "{err}"
    );
}

/// docs/performance.md: every figure sits in a generated block that is a verbatim copy of its
/// file, and every such file names the commit, machine and adapter it was measured on; the
/// prose outside the blocks cites no measured figure (only goals, written with ≤ or ≥).
#[test]
fn the_performance_page_cites_figures_only_from_generated_files() {
    let root = common::root();
    let page = std::fs::read_to_string(root.join("docs/performance.md")).unwrap();
    let mut prose = Vec::new();
    let mut lines = page.lines().enumerate();
    let mut in_code = false;
    let mut blocks = 0;
    while let Some((n, line)) = lines.next() {
        if line.starts_with("```") {
            in_code = !in_code;
            continue;
        }
        if let Some(file) = line
            .strip_prefix("<!-- generated: ")
            .and_then(|l| l.strip_suffix(" -->"))
        {
            blocks += 1;
            let mut body = Vec::new();
            for (_, l) in lines.by_ref() {
                if l == "<!-- end generated -->" {
                    break;
                }
                body.push(l);
            }
            let path = root.join(file);
            let text = std::fs::read_to_string(&path)
                .unwrap_or_else(|e| panic!("line {}: {file}: {e}", n + 1));
            // One commit, or several (a partial remeasurement), each named.
            let named = text.starts_with("Measured at commit `")
                || (text.starts_with("Rows measured at different commits")
                    && text
                        .lines()
                        .skip(2)
                        .take_while(|l| !l.is_empty())
                        .all(|l| l.starts_with("- Measured at commit `")));
            assert!(
                named,
                "{file} does not name its commit, machine and adapter"
            );
            assert_eq!(
                body.join("\n").trim_end(),
                text.trim_end(),
                "docs/performance.md line {}: the block of {file} is not the file (run benchmarks/report.sh)",
                n + 1
            );
            continue;
        }
        if !in_code {
            prose.push((n + 1, line));
        }
    }
    assert!(blocks >= 6, "{blocks} generated blocks");
    let units = ["ms", "fps", "µs", "MB", "MiB", "GB", "%", "×"];
    for (n, line) in prose {
        let chars: Vec<char> = line.chars().collect();
        let mut i = 0;
        while i < chars.len() {
            if !chars[i].is_ascii_digit() || (i > 0 && chars[i - 1].is_alphanumeric()) {
                i += 1;
                continue;
            }
            let start = i;
            while i < chars.len()
                && (chars[i].is_ascii_digit() || chars[i] == '.' || chars[i] == ' ')
            {
                i += 1;
            }
            let rest: String = chars[i..].iter().take(3).collect();
            let is_figure = units.iter().any(|u| {
                rest.starts_with(u) && !rest[u.len()..].starts_with(|c: char| c.is_alphabetic())
            });
            let before: String = chars[start.saturating_sub(4)..start].iter().collect();
            let is_goal = ["≤", "≥", "<=", ">="].iter().any(|g| before.contains(g));
            assert!(
                !is_figure || is_goal,
                "docs/performance.md line {n}: a measured figure outside a generated block: {line}"
            );
        }
    }
}
