//! `atelier bench`: what a graph costs, or (`--tradeoff`) what each quality tier costs and
//! how far it is from `reference`.

use super::{FrameArgs, load, open_project};
use crate::graph::SocketRef;
use crate::project::{LoadedGraph, Project};
use crate::render::Renderer;
use anyhow::bail;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `atelier bench`.
#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    graph: PathBuf,
    #[command(flatten)]
    frame: FrameArgs,
    #[arg(long, value_parser = SocketRef::parse)]
    target: Option<SocketRef>,
    /// Timed frames (after the warm-up).
    #[arg(long, default_value_t = 20)]
    frames: usize,
    #[arg(long, default_value_t = 3)]
    warmup: usize,
    /// Render every tier, time it and compare it with `reference` (FLIP, PSNR).
    #[arg(long)]
    tradeoff: bool,
    /// With --tradeoff: write tradeoff.md, tradeoff.csv and tradeoff.png (time against
    /// error) here.
    #[arg(short = 'o', long = "output")]
    output: Option<PathBuf>,
    /// Print JSON instead of Markdown.
    #[arg(long)]
    json: bool,
    /// Memory bandwidth of the GPU in GB/s (e.g. 3350 for an H100): prints the plan's floor
    /// time (its bytes read and written at that bandwidth) and measured / floor.
    #[arg(long, value_name = "GBPS", value_parser = parse_bandwidth)]
    bandwidth: Option<f64>,
    /// Time a change of one number parameter (`node.param`) with the pass cache, as a slider
    /// in the editor: against the GPU time of the passes downstream of the node and against
    /// a whole frame.
    #[arg(long, value_name = "NODE.PARAM", value_parser = SocketRef::parse, conflicts_with = "tradeoff")]
    edit: Option<SocketRef>,
}

fn parse_bandwidth(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(b) if b.is_finite() && b > 0.0 && b <= 1e6 => Ok(b),
        _ => Err(format!(
            "`{text}`: give the GPU's memory bandwidth in GB/s, a number above 0 and at most 1000000"
        )),
    }
}

pub(super) fn run(project: Option<&Path>, args: &BenchArgs) -> anyhow::Result<ExitCode> {
    if args.frames == 0 || args.frames > 100_000 || args.warmup > 100_000 {
        bail!("--frames must be 1..=100000 and --warmup at most 100000");
    }

    let project = open_project(project, &args.graph).map_err(anyhow::Error::msg)?;
    let loaded = load(&project, &args.graph).map_err(anyhow::Error::msg)?;
    let mut renderer = Renderer::new_headless()?;
    if args.tradeoff {
        tradeoff(args, &mut renderer, &project, &loaded)?;
    } else if let Some(edit) = &args.edit {
        let request = crate::render::RenderRequest {
            width: args.frame.size.0,
            height: args.frame.size.1,
            tier: args.frame.quality,
            target: args.target.clone(),
            ..Default::default()
        };
        let report = crate::bench::bench_edit(
            &mut renderer,
            &project,
            &loaded,
            &request,
            edit,
            args.warmup,
            args.frames,
        )
        .map_err(anyhow::Error::msg)?;
        if args.json {
            println!("{}", serde_json::to_string(&report)?);
        } else {
            print!("{}", report.markdown());
        }
    } else {
        measure(args, &mut renderer, &project, &loaded)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// The benchmark of the graph at one tier, printed as Markdown or JSON.
fn measure(
    args: &BenchArgs,
    renderer: &mut Renderer,
    project: &Project,
    loaded: &LoadedGraph,
) -> anyhow::Result<()> {
    let options = crate::bench::BenchOptions {
        width: args.frame.size.0,
        height: args.frame.size.1,
        tier: args.frame.quality,
        warmup: args.warmup,
        frames: args.frames,
        target: args.target.clone(),
        bandwidth_gbps: args.bandwidth,
    };
    let report =
        crate::bench::bench(renderer, project, loaded, &options).map_err(anyhow::Error::msg)?;
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        print!("{}", report.markdown());
    }
    Ok(())
}

/// Every tier timed and compared with `reference`: printed, and with `-o` written as
/// Markdown, CSV and a plot.
fn tradeoff(
    args: &BenchArgs,
    renderer: &mut Renderer,
    project: &Project,
    loaded: &LoadedGraph,
) -> anyhow::Result<()> {
    let (width, height) = args.frame.size;
    let results = crate::bench::tradeoff(
        renderer,
        project,
        loaded,
        width,
        height,
        args.warmup,
        args.frames,
    )
    .map_err(anyhow::Error::msg)?;
    let md = crate::bench::tradeoff_markdown(
        &args.graph.display().to_string(),
        &renderer.ctx.adapter_name(),
        width,
        height,
        &results,
    );
    if let Some(dir) = &args.output {
        std::fs::create_dir_all(dir)
            .map_err(|e| anyhow::anyhow!("{}: cannot create folder: {e}", dir.display()))?;
        let csv = crate::bench::tradeoff_csv(&results);
        let title = format!(
            "{} at {width}x{height}: time against error per tier",
            args.graph.display()
        );
        let plot = crate::bench::tradeoff_plot(&title, &results).map_err(anyhow::Error::msg)?;
        for (name, bytes) in [
            ("tradeoff.md", md.as_bytes()),
            ("tradeoff.csv", csv.as_bytes()),
            ("tradeoff.png", plot.as_slice()),
        ] {
            crate::files::write_atomically(&dir.join(name), bytes)
                .map_err(|e| anyhow::anyhow!("{}: {e}", dir.join(name).display()))?;
        }
    }
    if args.json {
        println!("{}", serde_json::to_string(&results)?);
    } else {
        print!("{md}");
    }
    Ok(())
}
