//! `atelier render`: one image, every target as one multi-layer EXR, or an image sequence of
//! the scene's animation.

use super::{FrameArgs, load, open_project, registry_notes};
use crate::graph::SocketRef;
use crate::preset::Preset;
use crate::project::{LoadedGraph, Project};
use crate::render::{RenderRequest, Renderer};
use crate::sequence::FrameRange;
use anyhow::{anyhow, bail};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `atelier render`.
#[derive(clap::Args, Debug)]
pub struct RenderArgs {
    /// The graph; may be left out with --preset (the preset names its graph).
    graph: Option<PathBuf>,
    /// Style preset: a name from assets/presets/ or a preset file; sets the graph's exposed
    /// parameters (and the graph, when GRAPH is left out).
    #[arg(long)]
    preset: Option<String>,
    /// glTF scene to render instead of the graph's own.
    #[arg(long)]
    scene: Option<PathBuf>,
    #[command(flatten)]
    frame: FrameArgs,
    /// Render this socket instead of the graph's output (NODE.SOCKET).
    #[arg(long, value_parser = SocketRef::parse, conflicts_with = "all_targets")]
    target: Option<SocketRef>,
    /// Write every target the graph computes as the layers of one multi-layer EXR
    /// (linear float, layers named NODE.SOCKET), for compositing.
    #[arg(long)]
    all_targets: bool,
    /// Render an image sequence of the scene's glTF animation: frames FIRST..LAST
    /// (inclusive), each at time frame / fps; the output names each frame with a run of #
    /// (out_####.png). Frames depend only on their number, so a farm can split the range.
    #[arg(long, value_parser = FrameRange::parse)]
    frames: Option<FrameRange>,
    /// The glTF animation that plays, by index or name (default: the first).
    #[arg(long)]
    animation: Option<String>,
    /// Frames per second of --frames.
    #[arg(long, default_value_t = 24.0, value_parser = parse_fps)]
    fps: f32,
    /// The output image; with --frames, a pattern such as out_####.png.
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
    /// Bits per sample of a PNG: 8, or 16 for print (EXR is always 32-bit float).
    #[arg(long, default_value_t = 8, value_parser = crate::image_io::parse_bits)]
    bit_depth: u8,
    /// The print resolution written into a PNG, in dots per inch (e.g. 300).
    #[arg(long, value_parser = crate::image_io::parse_dpi)]
    dpi: Option<f64>,
    /// Also write the scene's motion target (screen-space motion to the previous frame, in
    /// pixels) to this EXR; with --frames, a pattern such as motion_####.exr.
    #[arg(long, conflicts_with = "all_targets")]
    motion: Option<PathBuf>,
}

/// Parses a frame rate in (0, 1000].
fn parse_fps(text: &str) -> Result<f32, String> {
    match text.trim().parse::<f32>() {
        Ok(f) if f.is_finite() && f > 0.0 && f <= 1000.0 => Ok(f),
        _ => Err(format!(
            "`{text}` is not a frame rate; use a number of frames per second in (0, 1000]"
        )),
    }
}

pub(super) fn run(project: Option<&Path>, args: &RenderArgs) -> anyhow::Result<ExitCode> {
    check_output(args)?;
    // The project: above the graph, else above the current folder (a preset alone).
    let anchor = args.graph.clone().unwrap_or_else(|| PathBuf::from("."));
    let project = open_project(project, &anchor).map_err(anyhow::Error::msg)?;
    let preset = match &args.preset {
        Some(name) => Some(crate::preset::find(&project.root, name).map_err(anyhow::Error::msg)?),
        None => None,
    };
    let loaded = load(&project, &graph_path(args, preset.as_ref())?).map_err(anyhow::Error::msg)?;
    // `exists`, not `is_file`: a folder or FIFO is refused by the loader as what it is.
    if let Some(s) = &args.scene
        && !s.exists()
    {
        bail!("{}: scene file does not exist", s.display());
    }
    let request = RenderRequest {
        width: args.frame.size.0,
        height: args.frame.size.1,
        tier: args.frame.quality,
        target: args.target.clone(),
        scene: args.scene.clone(),
        exposed: preset.map(|(_, p)| p.values).unwrap_or_default(),
        frame_interval: 1.0 / args.fps,
        ..Default::default()
    };
    let mut renderer = Renderer::new_headless()?;
    renderer.set_animation(args.animation.clone());
    // Compile before anything is written so that graph errors leave no output behind.
    renderer
        .compile(&project, &loaded, &request)
        .map_err(|e| anyhow!("{e}{}", registry_notes(&project)))?;
    let job = Job {
        project: &project,
        loaded: &loaded,
        all_targets: args.all_targets,
        png: crate::image_io::PngOptions {
            bits: args.bit_depth,
            dpi: args.dpi,
        },
        motion: match &args.motion {
            Some(path) => Some((motion_target(&project, &loaded)?, path.clone())),
            None => None,
        },
    };
    match args.frames {
        Some(range) => {
            render_sequence(&mut renderer, &job, request, range, args.fps, &args.output)?
        }
        None => render_one(&mut renderer, &job, &request, &args.output)?,
    }
    Ok(ExitCode::SUCCESS)
}

/// The output path is checked before anything loads: its format, the frame pattern of a
/// sequence, and the EXR that `--all-targets` needs.
fn check_output(args: &RenderArgs) -> anyhow::Result<()> {
    let output = &args.output;
    crate::image_io::check_output_path(output)?;
    if args.frames.is_some() {
        crate::sequence::check_pattern(output).map_err(anyhow::Error::msg)?;
    }
    let exr = output
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("exr"));
    if exr && (args.bit_depth != 8 || args.dpi.is_some()) {
        bail!(
            "{}: --bit-depth and --dpi are for PNG output (an EXR is 32-bit float and carries no print resolution); name a .png file",
            output.display()
        );
    }
    if args.all_targets && !exr {
        bail!(
            "{}: --all-targets writes the layers of one multi-layer EXR; name a .exr file",
            output.display()
        );
    }
    if let Some(motion) = &args.motion {
        crate::image_io::check_output_path(motion)?;
        if !motion
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("exr"))
        {
            bail!(
                "{}: --motion writes signed motion in pixels, which only an EXR keeps; name a .exr file",
                motion.display()
            );
        }
        if args.frames.is_some() {
            crate::sequence::check_pattern(motion).map_err(|e| anyhow!("--motion: {e}"))?;
        }
    }
    Ok(())
}

/// The `motion` socket of the graph's scene node (the first, by path, inside groups too).
fn motion_target(project: &Project, loaded: &LoadedGraph) -> anyhow::Result<SocketRef> {
    let flat = crate::graph::flatten(&loaded.graph, &project.groups).map_err(|errors| {
        let text: Vec<String> = errors.iter().map(ToString::to_string).collect();
        anyhow!("{}: {}", loaded.path.display(), text.join("; "))
    })?;
    flat.graph
        .nodes
        .iter()
        .find(|(_, n)| {
            project
                .registry
                .get(&n.kind)
                .is_some_and(|k| k.desc.builtin == Some(crate::registry::Builtin::Scene))
        })
        .map(|(id, _)| SocketRef::new(id.clone(), "motion"))
        .ok_or_else(|| {
            anyhow!(
                "--motion: {} has no scene node, so nothing in it moves",
                loaded.path.display()
            )
        })
}

/// The graph to render: GRAPH, else the one the preset names.
fn graph_path(args: &RenderArgs, preset: Option<&(PathBuf, Preset)>) -> anyhow::Result<PathBuf> {
    match (&args.graph, preset) {
        (Some(g), _) => Ok(g.clone()),
        (None, Some((file, p))) => p
            .graph_path(file)
            .ok_or_else(|| anyhow!("{}: the preset names no graph; give GRAPH", file.display())),
        (None, None) => bail!("give a GRAPH to render, or --preset NAME"),
    }
}

/// What every frame of a render shares.
struct Job<'a> {
    project: &'a Project,
    loaded: &'a LoadedGraph,
    /// Write every target as the layers of one EXR instead of the output alone.
    all_targets: bool,
    /// Bit depth and print resolution of PNG output.
    png: crate::image_io::PngOptions,
    /// The scene's motion target and where it goes beside each image (`--motion`).
    motion: Option<(SocketRef, PathBuf)>,
}

/// What [`render_to`] wrote.
enum Written {
    /// A multi-layer EXR, with its layer names.
    Layers(Vec<String>),
    Image(Box<crate::render::Rendered>),
}

/// Renders the request and writes it to `path`: every target as the layers of one EXR, or
/// the request's output as an image.
fn render_to(
    renderer: &mut Renderer,
    job: &Job,
    request: &RenderRequest,
    path: &Path,
) -> anyhow::Result<Written> {
    let (project, loaded) = (job.project, job.loaded);
    if job.all_targets {
        let targets = renderer
            .render_all_targets(project, loaded, request)
            .map_err(|e| anyhow!("{e}{}", registry_notes(project)))?;
        crate::image_io::write_multilayer_exr(path, &targets)?;
        return Ok(Written::Layers(
            targets.into_iter().map(|t| t.name).collect(),
        ));
    }
    let rendered = renderer
        .render(project, loaded, request)
        .map_err(|e| anyhow!("{e}{}", registry_notes(project)))?;
    crate::image_io::write_image_with(path, &rendered.image, rendered.socket_type, &job.png)?;
    Ok(Written::Image(Box::new(rendered)))
}

/// Writes the scene's motion target of `request` to `path`, when `--motion` asks for it.
fn write_motion(
    renderer: &mut Renderer,
    job: &Job,
    request: &RenderRequest,
    path: &Path,
) -> anyhow::Result<()> {
    let Some((target, _)) = &job.motion else {
        return Ok(());
    };
    let asked = RenderRequest {
        target: Some(target.clone()),
        ..request.clone()
    };
    let motion = renderer
        .render(job.project, job.loaded, &asked)
        .map_err(|e| anyhow!("{e}{}", registry_notes(job.project)))?;
    crate::image_io::write_image_with(
        path,
        &motion.image,
        motion.socket_type,
        &crate::image_io::PngOptions::default(),
    )?;
    Ok(())
}

/// One image (or multi-layer EXR), then a line saying what was rendered where.
fn render_one(
    renderer: &mut Renderer,
    job: &Job,
    request: &RenderRequest,
    output: &Path,
) -> anyhow::Result<()> {
    let written = render_to(renderer, job, request, output)?;
    if let Some((_, motion)) = &job.motion {
        write_motion(renderer, job, request, motion)?;
    }
    let rendered = match written {
        Written::Layers(names) => {
            eprintln!(
                "wrote {} ({} layers: {})",
                output.display(),
                names.len(),
                names.join(", ")
            );
            return Ok(());
        }
        Written::Image(rendered) => rendered,
    };
    for w in &renderer.warnings {
        eprintln!("warning: {w}");
    }
    eprintln!(
        "rendered {} ({}) at {}x{} [{}] on {} in {:.1} ms: {} pass(es), {} culled → {}",
        job.loaded.path.display(),
        rendered
            .plan
            .outputs
            .first()
            .map(|o| o.socket.clone())
            .unwrap_or_default(),
        request.width,
        request.height,
        request.tier,
        renderer.ctx.adapter_name(),
        rendered.stats.total_ms,
        rendered.plan.passes.len(),
        rendered.plan.culled.len(),
        output.display()
    );
    if let Some((target, motion)) = &job.motion {
        eprintln!(
            "wrote {} ({target}: pixels to the previous frame)",
            motion.display()
        );
    }
    Ok(())
}

/// `render --frames`: one image (or multi-layer EXR) per frame, each written atomically, with
/// a progress bar on a terminal. A failing frame stops the sequence and names the frame; the
/// frames before it are complete files.
fn render_sequence(
    renderer: &mut Renderer,
    job: &Job,
    mut request: RenderRequest,
    range: FrameRange,
    fps: f32,
    pattern: &Path,
) -> anyhow::Result<()> {
    let bar = indicatif::ProgressBar::new(u64::from(range.len()));
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} frames, {eta} left {msg}")
    {
        bar.set_style(style);
    }
    // Passes that depend on neither time nor the scene (the paper) run once.
    renderer.set_pass_cache(Some(crate::render::PASS_CACHE_BUDGET));
    let started = std::time::Instant::now();
    for frame in range.frames() {
        let path = crate::sequence::frame_path(pattern, frame);
        request.time = crate::sequence::time_of(frame, fps);
        render_to(renderer, job, &request, &path)
            .map_err(|e| anyhow!("frame {frame} ({}): {e}", path.display()))?;
        if let Some((_, pattern)) = &job.motion {
            let motion = crate::sequence::frame_path(pattern, frame);
            write_motion(renderer, job, &request, &motion)
                .map_err(|e| anyhow!("frame {frame} ({}): {e}", motion.display()))?;
        }
        bar.set_message(path.display().to_string());
        bar.inc(1);
    }
    bar.finish_and_clear();
    for w in &renderer.warnings {
        eprintln!("warning: {w}");
    }
    let scene_note = match request.scene.clone().or_else(|| job.loaded.scene_path()) {
        Some(scene) => match renderer.scene_duration(&scene) {
            Some(d) if d > 0.0 => format!("animation {d:.2} s"),
            Some(_) => "the scene is not animated: every frame is the same image".to_string(),
            None => "no scene".to_string(),
        },
        None => "no scene".to_string(),
    };
    eprintln!(
        "rendered frames {}..{} of {} at {} fps ({scene_note}) at {}x{} [{}] on {} in {:.1} s → {} .. {}",
        range.first,
        range.last,
        job.loaded.path.display(),
        fps,
        request.width,
        request.height,
        request.tier,
        renderer.ctx.adapter_name(),
        started.elapsed().as_secs_f64(),
        crate::sequence::frame_path(pattern, range.first).display(),
        crate::sequence::frame_path(pattern, range.last).display(),
    );
    Ok(())
}
