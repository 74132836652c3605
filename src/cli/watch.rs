//! `atelier watch`: render a graph, then re-render on every change of its files, one line
//! per reload.

use super::FrameArgs;
use crate::graph::SocketRef;
use crate::project::Project;
use crate::reload::{LiveSession, ReloadReport};
use crate::render::{RenderRequest, Renderer};
use anyhow::bail;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// Arguments of `atelier watch`.
#[derive(clap::Args, Debug)]
pub struct WatchArgs {
    graph: PathBuf,
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
    #[arg(long, value_parser = SocketRef::parse)]
    target: Option<SocketRef>,
    #[arg(long)]
    scene: Option<PathBuf>,
    #[command(flatten)]
    frame: FrameArgs,
    /// Stop after this many reloads (for scripts and tests); default: until interrupted.
    #[arg(long)]
    max_reloads: Option<u64>,
}

pub(super) fn run(project: Option<&Path>, args: &WatchArgs) -> anyhow::Result<ExitCode> {
    let (graph, output) = (&args.graph, &args.output);
    crate::image_io::check_output_path(output)?;
    if !graph.exists() {
        bail!("{}: graph file does not exist", graph.display());
    }
    let root = match project {
        Some(p) => p.to_path_buf(),
        None => Project::discover(graph).map_err(anyhow::Error::msg)?.root,
    };
    let mut session =
        LiveSession::open(&root, graph, args.scene.clone()).map_err(anyhow::Error::msg)?;
    session.ignore_own_output(output);
    let mut watch = Watch {
        request: RenderRequest {
            width: args.frame.size.0,
            height: args.frame.size.1,
            tier: args.frame.quality,
            target: args.target.clone(),
            scene: session.scene.clone(),
            ..Default::default()
        },
        renderer: {
            // A saved edit re-runs only the passes it changes.
            let mut r = Renderer::new_headless()?;
            r.set_pass_cache(Some(crate::render::PASS_CACHE_BUDGET));
            r
        },
        session,
        output,
    };
    for e in &watch.session.project.registry.errors {
        println!("error: {e}");
    }
    match watch.render() {
        Ok(ms) => println!(
            "rendered {} in {ms:.1} ms → {}",
            graph.display(),
            output.display()
        ),
        Err(e) => println!("error: {e}"),
    }
    println!(
        "watching {} on {} (Ctrl+C to stop)",
        root.display(),
        watch.renderer.ctx.adapter_name()
    );
    let mut reloads = 0u64;
    while args.max_reloads.is_none_or(|m| reloads < m) {
        let changed = watch
            .session
            .wait(Duration::from_secs(3600))
            .map_err(anyhow::Error::msg)?;
        if changed.is_empty() {
            continue;
        }
        let seen = Instant::now();
        let report = watch.session.apply(&changed, &mut watch.renderer);
        reloads += 1;
        watch.print_reload(&report, seen);
    }
    Ok(ExitCode::SUCCESS)
}

/// A watched graph and where it renders to.
struct Watch<'a> {
    session: LiveSession,
    renderer: Renderer,
    request: RenderRequest,
    output: &'a Path,
}

impl Watch<'_> {
    /// Renders the session's graph to the output; the time it took in milliseconds.
    fn render(&mut self) -> anyhow::Result<f64> {
        let start = Instant::now();
        let r = self
            .renderer
            .render(&self.session.project, &self.session.graph, &self.request)?;
        crate::image_io::write_image(self.output, &r.image, r.socket_type)?;
        Ok(start.elapsed().as_secs_f64() * 1e3)
    }

    /// The lines of one reload: its errors, then what it replaced and, when the image can
    /// differ, the render (`seen`: when the change was seen).
    fn print_reload(&mut self, report: &ReloadReport, seen: Instant) {
        for e in &report.errors {
            for (i, line) in e.to_string().lines().enumerate() {
                if i == 0 {
                    println!("error: {line} (keeping the last good version)");
                } else {
                    println!("{line}");
                }
            }
        }
        let summary = report.summary(&self.session.project.root);
        if !report.needs_render() {
            println!("reload: {summary}");
            return;
        }
        match self.render() {
            Ok(ms) => println!(
                "reload: {summary}; rendered in {ms:.1} ms ({:.1} ms since the change was seen) → {}",
                seen.elapsed().as_secs_f64() * 1e3,
                self.output.display()
            ),
            Err(e) => {
                println!("reload: {summary}; render failed, keeping the previous image: {e}")
            }
        }
    }
}
