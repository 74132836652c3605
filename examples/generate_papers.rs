//! Regenerates the shipped papers only: `cargo run --release --example generate_papers`.
//! Writes `assets/substrates/{rough,cold_press,smooth,canvas}.png` (1024², seamless, 16-bit
//! height; `generate_assets` writes the same files along with the scenes and graphs) and prints
//! each paper's percentiles at the `substrate` node's default relief next to those of MNPR's
//! scanned paper (`assets/substrates/mnpr_rough.jpg`), which the generated papers are
//! calibrated to.

use atelier::substrate::{Paper, RELIEF, ReliefStats, Spread, generate, relief_stats};
use std::process::ExitCode;

fn line(name: &str, s: &ReliefStats) -> String {
    let p = |c: &Spread| format!("{:.3} / {:.3} / {:.3}", c.p1, c.p50, c.p99);
    format!(
        "{name:>10}  height {}   U {}   V {}",
        p(&s.height),
        p(&s.u),
        p(&s.v)
    )
}

fn main() -> ExitCode {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let substrates = root.join("assets/substrates");
    let scan_path = substrates.join("mnpr_rough.jpg");
    let scan = match atelier::image_io::read_data(&scan_path) {
        Ok(img) => img,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    let channel =
        |c: usize| -> Vec<f64> { scan.data.chunks_exact(4).map(|p| f64::from(p[c])).collect() };
    let scan_stats = ReliefStats {
        u: Spread::of(channel(0)),
        v: Spread::of(channel(1)),
        height: Spread::of(channel(2)),
    };
    println!("1st / 50th / 99th percentiles, inclinations at relief {RELIEF}");
    println!("{}", line("MNPR scan", &scan_stats));
    for paper in Paper::ALL {
        let map = generate(paper, 1024, 1);
        let path = substrates.join(format!("{}.png", paper.name()));
        if let Err(e) = map.save_png(&path) {
            eprintln!("error: {}: {e}", path.display());
            return ExitCode::FAILURE;
        }
        println!("{}", line(paper.name(), &relief_stats(&map, RELIEF)));
    }
    ExitCode::SUCCESS
}
