//! Regenerates the project's generated files: `cargo run --example generate_assets`.
//! - `assets/scenes/*.gltf` from the scene generator, and the teapot's art-direction sidecar
//!   (`tests/it/scene.rs` checks the shipped files equal the generator's output);
//! - `assets/substrates/*.png`: the shipped papers (1024², seamless, 16-bit height);
//! - `graphs/*.ron` and `groups/**/*.ron` rewritten in canonical form (sorted, one node per
//!   line).
//!
//! `cargo run --example generate_assets -- scenes` writes the scenes only.

use std::process::ExitCode;

fn main() -> ExitCode {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenes_only = std::env::args().nth(1).as_deref() == Some("scenes");
    let teapot = match atelier::scene::generate::teapot_gltf() {
        Ok(text) => text,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    let scenes = [
        (
            "assets/scenes/still_life.gltf",
            atelier::scene::generate::still_life_gltf(),
        ),
        (
            "assets/scenes/still_life_animated.gltf",
            atelier::scene::generate::still_life_animated_gltf(),
        ),
        (
            "assets/scenes/sphere_study.gltf",
            atelier::scene::generate::sphere_study_asset(),
        ),
        ("assets/scenes/teapot.gltf", teapot),
        (
            "assets/scenes/teapot.art.json",
            atelier::scene::generate::teapot_art_json(),
        ),
    ];
    for (rel, text) in scenes {
        let path = root.join(rel);
        if let Err(e) = atelier::files::write_atomically(&path, text.as_bytes()) {
            eprintln!("error: {}: {e}", path.display());
            return ExitCode::FAILURE;
        }
        println!("wrote {}", path.display());
    }
    if scenes_only {
        return ExitCode::SUCCESS;
    }
    let substrates = root.join("assets/substrates");
    if let Err(e) = std::fs::create_dir_all(&substrates) {
        eprintln!("error: {}: {e}", substrates.display());
        return ExitCode::FAILURE;
    }
    for paper in atelier::substrate::Paper::ALL {
        let map = atelier::substrate::generate(paper, 1024, 1);
        let path = substrates.join(format!("{}.png", paper.name()));
        if let Err(e) = map.save_png(&path) {
            eprintln!("error: {}: {e}", path.display());
            return ExitCode::FAILURE;
        }
        let relief = atelier::substrate::RELIEF;
        let (lo, hi) = atelier::substrate::inclination_percentiles(&map, relief);
        println!(
            "wrote {} (U inclination 1-99 %: {lo:.3}..{hi:.3} at relief {relief})",
            path.display()
        );
    }
    let mut graphs = Vec::new();
    atelier::files::collect_files(&root.join("graphs"), "ron", &mut graphs);
    for path in graphs {
        match atelier::graph::load(&path).and_then(|g| atelier::graph::save(&g, &path)) {
            Ok(()) => println!("canonical {}", path.display()),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    let mut groups = Vec::new();
    atelier::files::collect_files(&root.join("groups"), "ron", &mut groups);
    for path in groups {
        let group = atelier::graph::group::load_group(&path);
        match group.and_then(|g| atelier::graph::group::save_group(&g, &path)) {
            Ok(()) => println!("canonical {}", path.display()),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    ExitCode::SUCCESS
}
