//! Regenerates the project's generated files: `cargo run --example generate_assets`.
//! - `assets/scenes/*.gltf` from the scene generator (`tests/scene.rs` checks the shipped
//!   files equal the generator's output);
//! - `graphs/*.ron` rewritten in canonical form (sorted, one node per line).

use std::process::ExitCode;

fn main() -> ExitCode {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenes = [
        (
            "assets/scenes/still_life.gltf",
            atelier::scene::generate::still_life_gltf(),
        ),
        (
            "assets/scenes/sphere_study.gltf",
            atelier::scene::generate::sphere_study_asset(),
        ),
    ];
    for (rel, text) in scenes {
        let path = root.join(rel);
        if let Err(e) = atelier::graph::write_atomically(&path, text.as_bytes()) {
            eprintln!("error: {}: {e}", path.display());
            return ExitCode::FAILURE;
        }
        println!("wrote {}", path.display());
    }
    let mut graphs = Vec::new();
    atelier::registry::collect_files(&root.join("graphs"), "ron", &mut graphs);
    for path in graphs {
        match atelier::graph::load(&path).and_then(|g| atelier::graph::save(&g, &path)) {
            Ok(()) => println!("canonical {}", path.display()),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    ExitCode::SUCCESS
}
