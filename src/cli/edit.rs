//! `atelier edit`: the node editor on a graph.

use crate::compile::Tier;
use crate::project::Project;
use anyhow::bail;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `atelier edit`.
#[derive(clap::Args, Debug)]
pub struct EditArgs {
    graph: Option<PathBuf>,
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Viewport render size, WxH.
    #[arg(long, default_value = "512x288", value_parser = super::parse_size)]
    size: (u32, u32),
    /// Quality tier of the viewport: draft, preview, final or reference.
    #[arg(long, default_value = "preview")]
    quality: Tier,
}

pub(super) fn run(project: Option<&Path>, args: &EditArgs) -> anyhow::Result<ExitCode> {
    let discover = |start: &Path| Project::discover(start).map_err(anyhow::Error::msg);
    let root = match (project, &args.graph) {
        (Some(p), _) => p.to_path_buf(),
        (None, Some(g)) => discover(g)?.root,
        (None, None) => discover(Path::new("."))?.root,
    };
    let graph = match &args.graph {
        Some(g) => g.clone(),
        None => {
            let watercolor = root.join("graphs/watercolor.ron");
            if watercolor.exists() {
                watercolor
            } else {
                root.join("graphs/framework.ron")
            }
        }
    };
    if !graph.exists() {
        bail!("{}: graph file does not exist", graph.display());
    }
    let (width, height) = args.size;
    if width == 0 || height == 0 || width > 8192 || height > 8192 {
        bail!("--size {width}x{height}: the viewport renders 1..=8192 pixels a side");
    }
    let mut options = crate::editor::EditorOptions::new(root, graph);
    options.scene = args.scene.clone();
    options.size = args.size;
    options.tier = args.quality;
    // The editor's own state (recovery files, layout, recent files) elsewhere, e.g. for CI.
    if let Some(dir) = std::env::var_os("ATELIER_RECOVERY_DIR") {
        let dir = PathBuf::from(dir);
        options.settings = Some(dir.join("editor.ron"));
        options.recovery_dir = Some(dir);
    }
    crate::editor::run(options).map_err(anyhow::Error::msg)?;
    Ok(ExitCode::SUCCESS)
}
