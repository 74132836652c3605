//! Regenerates the project's generated files: `cargo run --example generate_assets`.
//! - `assets/scenes/still_life.gltf` from the scene generator (`tests/assets.rs` checks the
//!   shipped file equals the generator's output);
//! - `graphs/*.ron` rewritten in canonical form (sorted, one node per line).

use std::process::ExitCode;

fn main() -> ExitCode {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let scene = root.join("assets/scenes/still_life.gltf");
    if let Err(e) = atelier::graph::write_atomically(
        &scene,
        atelier::scene::generate::still_life_gltf().as_bytes(),
    ) {
        eprintln!("error: {}: {e}", scene.display());
        return ExitCode::FAILURE;
    }
    println!("wrote {}", scene.display());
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
