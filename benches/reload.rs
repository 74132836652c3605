//! Hot-reload latency: from a shader file write to the first frame rendered with the new
//! shader, for a one-pass kind (`blend`) at 512x512, including the watcher's debounce.
//!
//! `cargo bench --bench reload`; `docs/performance.md` records its output.

use atelier::reload::{DEBOUNCE, LiveSession};
use atelier::render::{RenderRequest, Renderer};
use std::path::Path;
use std::time::{Duration, Instant};

fn copy_dir(from: &Path, to: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(to)?;
    for entry in std::fs::read_dir(from)? {
        let entry = entry?;
        let dest = to.join(entry.file_name());
        if entry.path().is_dir() {
            copy_dir(&entry.path(), &dest)?;
        } else {
            std::fs::copy(entry.path(), dest)?;
        }
    }
    Ok(())
}

fn main() -> Result<(), String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join(format!("atelier-reload-bench-{}", std::process::id()));
    for sub in ["nodes", "shaders", "graphs", "assets"] {
        copy_dir(&root.join(sub), &dir.join(sub)).map_err(|e| e.to_string())?;
    }
    let mut session = LiveSession::open(&dir, &dir.join("graphs/soft_glow.ron"), None)
        .map_err(|e| e.to_string())?;
    let mut renderer = Renderer::new_headless().map_err(|e| e.to_string())?;
    let request = RenderRequest {
        width: 512,
        height: 512,
        ..Default::default()
    };
    let render = |s: &LiveSession, r: &mut Renderer| -> Result<(), String> {
        r.render(&s.project, &s.graph, &request)
            .map(|_| ())
            .map_err(|e| e.to_string())
    };
    render(&session, &mut renderer)?;
    let shader = dir.join("shaders/util/blend.wgsl");
    let original = std::fs::read_to_string(&shader).map_err(|e| e.to_string())?;
    let mut latencies = Vec::new();
    for i in 0..12 {
        std::thread::sleep(Duration::from_millis(300));
        let text = original.replace(
            "combined = 1.0 - (1.0 - a.rgb) * (1.0 - b.rgb);",
            &format!(
                "combined = 1.0 - (1.0 - a.rgb) * (1.0 - b.rgb) * {:.2};",
                0.5 + i as f32 * 0.01
            ),
        );
        let t0 = Instant::now();
        std::fs::write(&shader, text).map_err(|e| e.to_string())?;
        let changed = loop {
            let c = session
                .wait(Duration::from_secs(5))
                .map_err(|e| e.to_string())?;
            if !c.is_empty() {
                break c;
            }
        };
        let report = session.apply(&changed, &mut renderer);
        if report.kinds != ["blend"] {
            return Err(format!("unexpected reload: {report:?}"));
        }
        render(&session, &mut renderer)?;
        latencies.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    let _ = std::fs::remove_dir_all(&dir);
    latencies.sort_by(f64::total_cmp);
    println!(
        "adapter: {}; debounce {} ms; 512x512 soft_glow graph, change to `blend`",
        renderer.context().adapter_name(),
        DEBOUNCE.as_millis()
    );
    println!("| runs | median (ms) | min (ms) | max (ms) |");
    println!("|---:|---:|---:|---:|");
    println!(
        "| {} | {:.1} | {:.1} | {:.1} |",
        latencies.len(),
        latencies[latencies.len() / 2],
        latencies[0],
        latencies[latencies.len() - 1]
    );
    Ok(())
}
